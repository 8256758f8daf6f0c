//! The scenario's sections other than the path and the robustness options: `[manipulator]`,
//! `[start]`, `[controller]`, `[corridor]`, `[integrator]`, `[run]`, with their defaults (the
//! paper's values).

use super::*;

/// The mechanism (`docs/model.md` §1.2). Defaults: the paper's manipulator with the equilateral base.
///
/// The base is given one of two ways: its three pivots (`base_m`), or an equilateral base of
/// side `base_side_m` (b1, b2 along +x, b3 above them, as the paper's) whose centroid is at
/// `base_centre_m`, by default the centroid of the path (the mean of 1,000 points equally
/// spaced along it; a `csv` path needs `base_centre_m`). Giving both `base_m` and
/// `base_side_m` is an error naming both; giving neither is the paper's base. See
/// [`Scenario::base_pivots`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ManipulatorConfig {
    /// Base pivots b1, b2, b3, metres (`None` with `base_side_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_m: Option<[[f64; 2]; 3]>,
    /// Side of an equilateral base, metres (instead of `base_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_side_m: Option<f64>,
    /// Centroid of the equilateral base of `base_side_m`, metres; `None`: the path's centroid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_centre_m: Option<[f64; 2]>,
    /// Platform side a, metres.
    pub platform_side_m: f64,
    /// Active link lengths l_i, metres.
    pub active_length_m: [f64; 3],
    /// Passive link lengths r_i, metres.
    pub passive_length_m: [f64; 3],
    /// Active link masses, kg.
    pub active_mass_kg: [f64; 3],
    /// Active link inertias about their mass centres, kg·m².
    pub active_inertia_kg_m2: [f64; 3],
    /// Passive link masses, kg.
    pub passive_mass_kg: [f64; 3],
    /// Passive link inertias, kg·m².
    pub passive_inertia_kg_m2: [f64; 3],
    /// Platform mass, kg.
    pub platform_mass_kg: f64,
    /// Platform inertia about its centroid, kg·m².
    pub platform_inertia_kg_m2: f64,
    /// Working mode, written `"+-+"` or `"+,-,+"` in the file (`docs/model.md` §2.2).
    #[serde(with = "working_mode_text")]
    pub working_mode: WorkingMode,
}

/// The start state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartConfig {
    /// Start orientation α, radians (the paper: 0).
    pub alpha_rad: f64,
    /// Start position of the centroid, metres; omitted: the path's start point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 2]>,
    /// Start active rates, rad/s (the paper: at rest).
    pub theta_dot_rad_s: [f64; 3],
    /// Offset of the start centroid from the start position, metres (robustness: the
    /// controller has to converge onto the path). Default `[0, 0]`.
    pub offset_m: [f64; 2],
    /// Offset of the start orientation from `alpha_rad`, radians. Default 0.
    pub offset_alpha_rad: f64,
}

/// Kinds of controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The paper's task-priority law with singularity avoidance.
    Paper,
    /// Tracking only, minimum-norm (no second task).
    NoAvoidance,
    /// Computed-torque tracking of (x, y, α0).
    FixedOrientation,
    /// Beyond the paper: the orientation servo toward the nearest ridge of |S| (reactive).
    Servo,
    /// Beyond the paper: eq. 42 with the log barrier `P = log|det Jηφ|` and null-space damping.
    Barrier,
    /// Beyond the paper: tracks the corridor's orientation plan (look-ahead).
    Planned,
}

impl ControllerKind {
    /// The kebab-case name used in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerKind::Paper => "paper",
            ControllerKind::NoAvoidance => "no-avoidance",
            ControllerKind::FixedOrientation => "fixed-orientation",
            ControllerKind::Servo => "servo",
            ControllerKind::Barrier => "barrier",
            ControllerKind::Planned => "planned",
        }
    }

    /// Whether the law uses the gain `k_nm`.
    pub fn uses_k(self) -> bool {
        matches!(
            self,
            ControllerKind::Paper | ControllerKind::Servo | ControllerKind::Barrier
        )
    }
}

/// Scale of the potential.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PotentialKind {
    /// `P = |det Jηφ|` (the preset; consistent with the paper's figures).
    Det,
    /// `P = |S|` (eq. 38 as printed).
    S,
}

/// The control law and its gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// Which law.
    pub kind: ControllerKind,
    /// Proportional gain kp, 1/s² (the paper: 1000).
    pub kp: f64,
    /// Velocity gain kv, 1/s; omitted: `2√kp`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kv: Option<f64>,
    /// Avoidance gain k, N·m (the paper: 115).
    pub k_nm: f64,
    /// Scale of the potential P.
    pub potential: PotentialKind,
    /// Held orientation for `fixed-orientation`, radians; omitted: the start α.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_ref_rad: Option<f64>,
    /// Null-space damping for `paper` and `barrier`, 1/s (beyond the paper); omitted: 0 for
    /// `paper` (the paper's law), 2 for `barrier`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub null_damping_per_s: Option<f64>,
    /// Largest commanded α̇ of the `servo`, rad/s.
    pub alpha_rate_max_rad_s: f64,
    /// Orientations per turn of the `servo`'s fibre scan (a grid of 360°/scan_points).
    pub scan_points: usize,
}

/// Default null-space damping of the `barrier` controller, 1/s.
pub const BARRIER_NULL_DAMPING_PER_S: f64 = 2.0;

/// The orientation corridor (`rrr3 corridor` and the `planned` controller).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CorridorConfig {
    /// Largest platform turn per metre of path, rad/m (`|dα/ds| ≤ ρ`).
    pub max_turn_rad_per_m: f64,
    /// Optional confinement of α, radians `[lo, hi]`; omitted: α is free (periodic).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_range_rad: Option<[f64; 2]>,
    /// Path samples of the grid.
    pub path_samples: usize,
    /// The coarsest orientation cell of the grid, as cells per turn (the cell is sized from
    /// the slope bound, at most `2π/alpha_samples`).
    pub alpha_samples: usize,
}

impl Default for CorridorConfig {
    fn default() -> Self {
        Self {
            max_turn_rad_per_m: 30.0,
            alpha_range_rad: None,
            path_samples: 400,
            alpha_samples: 720,
        }
    }
}

/// Integrator kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Fixed-step RK4.
    Rk4,
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
}

/// Time integration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorConfig {
    /// Which integrator.
    pub kind: IntegratorKind,
    /// RK4 step, seconds.
    pub dt_s: f64,
    /// Dormand–Prince relative tolerance.
    pub rtol: f64,
    /// Dormand–Prince absolute tolerance.
    pub atol: f64,
    /// Dormand–Prince largest step, seconds.
    pub max_step_s: f64,
    /// Dormand–Prince first trial step, seconds (default 1e-4; at most `max_step_s`).
    pub first_step_s: f64,
    /// Dormand–Prince smallest step, seconds (default 1e-12): a run whose error control
    /// asks for less stops with `step_size_too_small`.
    pub min_step_s: f64,
    /// The output grid of both integrators, seconds (default 1e-3): RK4 writes a record every
    /// `round(output_interval_s / dt_s)` steps (at least every step), Dormand–Prince clips
    /// its steps to land on it. The summary's extrema are taken over every step all the same.
    pub output_interval_s: f64,
}

/// Run settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Simulated time, seconds (the paper: 2.5).
    pub duration_s: f64,
    /// Control rate, Hz, with a zero-order hold; 0: continuous (inside every stage).
    pub control_rate_hz: f64,
    /// Stop when |S| falls below this.
    pub s_stop: f64,
}

impl Default for ManipulatorConfig {
    fn default() -> Self {
        let s = ManipulatorSpec::paper();
        Self {
            base_m: Some(s.base_m),
            base_side_m: None,
            base_centre_m: None,
            platform_side_m: s.platform_side_m,
            active_length_m: s.active_length_m,
            passive_length_m: s.passive_length_m,
            active_mass_kg: s.active_body.map(|b| b.mass_kg),
            active_inertia_kg_m2: s.active_body.map(|b| b.inertia_kg_m2),
            passive_mass_kg: s.passive_body.map(|b| b.mass_kg),
            passive_inertia_kg_m2: s.passive_body.map(|b| b.inertia_kg_m2),
            platform_mass_kg: s.platform_body.mass_kg,
            platform_inertia_kg_m2: s.platform_body.inertia_kg_m2,
            working_mode: WorkingMode::PAPER,
        }
    }
}

impl Default for StartConfig {
    fn default() -> Self {
        Self {
            alpha_rad: 0.0,
            position_m: None,
            theta_dot_rad_s: [0.0; 3],
            offset_m: [0.0; 2],
            offset_alpha_rad: 0.0,
        }
    }
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            kind: ControllerKind::Paper,
            kp: paper::KP,
            kv: None,
            k_nm: paper::K_NM,
            potential: PotentialKind::Det,
            alpha_ref_rad: None,
            null_damping_per_s: None,
            alpha_rate_max_rad_s: 5.0,
            scan_points: 720,
        }
    }
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        Self {
            kind: IntegratorKind::Rk4,
            dt_s: crate::PAPER_DT_S,
            rtol: 1e-10,
            atol: 1e-12,
            max_step_s: 1e-2,
            first_step_s: crate::DOPRI_FIRST_STEP_S,
            min_step_s: crate::DOPRI_MIN_STEP_S,
            output_interval_s: crate::DEFAULT_OUTPUT_INTERVAL_S,
        }
    }
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            duration_s: crate::PAPER_DURATION_S,
            control_rate_hz: 0.0,
            s_stop: crate::DEFAULT_S_STOP,
        }
    }
}
