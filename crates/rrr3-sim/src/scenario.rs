//! Scenario files (TOML): manipulator, working mode, path, time scaling, controller and
//! gains, integrator, control rate, duration. Omitted keys take the paper's values
//! ([`Scenario::paper`]); an unknown key, a wrong type or an out-of-range value is an error
//! naming the key's dotted path.

use std::path::Path;

use nalgebra::Vector3;
use rrr3_analysis::{Corridor, CorridorGrid, CorridorOptions, corridor_grid, plan_from_profile};
use rrr3_control::{
    AlphaPlan, Controller, FixedOrientation, Gains, LogBarrier, MinimumNorm, Planned, Primitive,
    Reference, Segment, Servo, Spline, TaskPriority, TimeScaling, paper,
};
use rrr3_dynamics::Model;
use rrr3_geometry::{Body, Manipulator, ManipulatorSpec, Pose, PotentialScale, WorkingMode};
use serde::{Deserialize, Serialize};

use crate::{
    Actuators, ControlTiming, Integrator, MIN_STEP_S, Robustness, RunSettings, Sensors, SimError,
    Simulation, plant_start,
};

/// A complete scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// A name for titles and summaries.
    pub name: String,
    /// The mechanism.
    pub manipulator: ManipulatorConfig,
    /// Start state.
    pub start: StartConfig,
    /// Reference path and its timing.
    pub path: PathConfig,
    /// Control law and gains.
    pub controller: ControllerConfig,
    /// Time integration.
    pub integrator: IntegratorConfig,
    /// Run length, control rate, stop threshold, recording.
    pub run: RunConfig,
    /// Plant parameters differing from the controller's model (robustness studies).
    pub plant: PlantConfig,
    /// Sensor noise and quantisation (robustness studies; off by default).
    pub sensors: SensorsConfig,
    /// Torque limits and control delay (robustness studies; off by default).
    pub actuators: ActuatorsConfig,
    /// The orientation corridor (for `rrr3 corridor` and the `planned` controller).
    pub corridor: CorridorConfig,
}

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

/// Kinds of path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathKind {
    /// Full circle(s): `centre_m`, `radius_m`, `start_angle_rad`, `clockwise`, `turns`.
    Circle,
    /// Arc: `centre_m`, `radius_m`, `start_angle_rad`, `sweep_rad`.
    Arc,
    /// Segment: `from_m`, `to_m`.
    Line,
    /// Polyline through `points_m`, each segment rest-to-rest.
    Polyline,
    /// C² spline through `points_m`.
    Spline,
    /// C² spline through the points of a CSV file `file` (`x_m,y_m` per line).
    Csv,
}

/// Kinds of time scaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScalingKind {
    /// `3u² − 2u³` (the paper).
    Cubic,
    /// `10u³ − 15u⁴ + 6u⁵`.
    Quintic,
    /// Trapezoidal speed with `accel_fraction`.
    Trapezoidal,
    /// Constant speed.
    Linear,
}

/// The reference path: its geometry ([`PathShape`], one variant per `kind` with exactly
/// that kind's keys) and its timing.
///
/// Without a `[path]` table the path is the paper's circle. A `[path]` table that is given
/// does not inherit the circle's geometry (`centre_m`, `radius_m`, `start_angle_rad`,
/// `clockwise`, `turns`): otherwise a `line` would arrive with a circle's keys set, and a
/// circle without a radius would silently get the paper's. `time_scaling` and
/// `mean_speed_m_s` do default to the paper's.
///
/// The file is parsed once into this type: a key the kind does not use, or a key it needs
/// and lacks, is an error naming `path.<key>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PathFile", into = "PathFile")]
pub struct PathConfig {
    /// The path's geometry.
    pub shape: PathShape,
    /// Time scaling.
    pub time_scaling: ScalingKind,
    /// Fraction of the time spent accelerating (trapezoidal only), in (0, 0.5]; `None`: 0.25.
    pub accel_fraction: Option<f64>,
    /// Duration of the motion, seconds; `None`: length / `mean_speed_m_s`.
    pub duration_s: Option<f64>,
    /// Mean speed, m/s (the paper: 0.2), used when `duration_s` is `None`.
    pub mean_speed_m_s: Option<f64>,
}

/// The geometry of a path, one variant per `kind` of the file.
#[derive(Debug, Clone, PartialEq)]
pub enum PathShape {
    /// `kind = "circle"`: full circle(s).
    Circle {
        /// Centre, metres.
        centre_m: [f64; 2],
        /// Radius, metres.
        radius_m: f64,
        /// Angle of the start point seen from the centre, radians (default π: leftmost).
        start_angle_rad: f64,
        /// Direction (default `true`, as the paper).
        clockwise: bool,
        /// Number of turns (default 1).
        turns: f64,
    },
    /// `kind = "arc"`.
    Arc {
        /// Centre, metres.
        centre_m: [f64; 2],
        /// Radius, metres.
        radius_m: f64,
        /// Angle of the start point seen from the centre, radians.
        start_angle_rad: f64,
        /// Swept angle, radians, negative clockwise.
        sweep_rad: f64,
    },
    /// `kind = "line"`: a segment.
    Line {
        /// Start point, metres.
        from_m: [f64; 2],
        /// End point, metres.
        to_m: [f64; 2],
    },
    /// `kind = "polyline"`: through `points_m`, each segment rest-to-rest.
    Polyline {
        /// The points, metres.
        points_m: Vec<[f64; 2]>,
    },
    /// `kind = "spline"`: a C² spline through `points_m`.
    Spline {
        /// The points, metres.
        points_m: Vec<[f64; 2]>,
    },
    /// `kind = "csv"`: a C² spline through the points of a CSV file (`x_m,y_m` per line).
    Csv {
        /// The file, relative to the scenario file.
        file: String,
    },
}

impl PathShape {
    /// The `kind` of the file.
    pub fn kind(&self) -> PathKind {
        match self {
            PathShape::Circle { .. } => PathKind::Circle,
            PathShape::Arc { .. } => PathKind::Arc,
            PathShape::Line { .. } => PathKind::Line,
            PathShape::Polyline { .. } => PathKind::Polyline,
            PathShape::Spline { .. } => PathKind::Spline,
            PathShape::Csv { .. } => PathKind::Csv,
        }
    }
}

/// `[path]` as written in a file: every key of every kind, typed (so a wrong type names its
/// key), turned into a [`PathConfig`] by `TryFrom`, which takes each kind's keys and refuses
/// the others.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct PathFile {
    kind: PathKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    centre_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start_angle_rad: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    clockwise: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    turns: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sweep_rad: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    from_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    to_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points_m: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    time_scaling: ScalingKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    accel_fraction: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    duration_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mean_speed_m_s: Option<f64>,
}

impl Default for PathFile {
    /// A `[path]` table's defaults: a circle with no geometry, the paper's timing.
    fn default() -> Self {
        Self {
            kind: PathKind::Circle,
            centre_m: None,
            radius_m: None,
            start_angle_rad: None,
            clockwise: None,
            turns: None,
            sweep_rad: None,
            from_m: None,
            to_m: None,
            points_m: None,
            file: None,
            time_scaling: ScalingKind::Cubic,
            accel_fraction: None,
            duration_s: None,
            mean_speed_m_s: Some(paper::MEAN_SPEED_M_S),
        }
    }
}

/// A key of `[path]` missing, or set where its kind does not use it.
#[derive(Debug, Clone, PartialEq, Eq)]
struct PathKeyError {
    key: &'static str,
    missing: bool,
    kind: PathKind,
}

impl std::fmt::Display for PathKeyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match self.kind {
            PathKind::Circle => "circle",
            PathKind::Arc => "arc",
            PathKind::Line => "line",
            PathKind::Polyline => "polyline",
            PathKind::Spline => "spline",
            PathKind::Csv => "csv",
        };
        if self.missing {
            write!(f, "`path.{}` is required by kind \"{kind}\"", self.key)
        } else {
            write!(
                f,
                "`path.{}` is not used by kind \"{kind}\"; remove it",
                self.key
            )
        }
    }
}

impl TryFrom<PathFile> for PathConfig {
    type Error = PathKeyError;

    fn try_from(p: PathFile) -> Result<Self, PathKeyError> {
        let kind = p.kind;
        let missing = |key: &'static str| PathKeyError {
            key,
            missing: true,
            kind,
        };
        // The keys this kind does not use must be absent.
        let used: &[&str] = match kind {
            PathKind::Circle => &[
                "centre_m",
                "radius_m",
                "start_angle_rad",
                "clockwise",
                "turns",
            ],
            PathKind::Arc => &["centre_m", "radius_m", "start_angle_rad", "sweep_rad"],
            PathKind::Line => &["from_m", "to_m"],
            PathKind::Polyline | PathKind::Spline => &["points_m"],
            PathKind::Csv => &["file"],
        };
        for (key, given) in [
            ("centre_m", p.centre_m.is_some()),
            ("radius_m", p.radius_m.is_some()),
            ("start_angle_rad", p.start_angle_rad.is_some()),
            ("clockwise", p.clockwise.is_some()),
            ("turns", p.turns.is_some()),
            ("sweep_rad", p.sweep_rad.is_some()),
            ("from_m", p.from_m.is_some()),
            ("to_m", p.to_m.is_some()),
            ("points_m", p.points_m.is_some()),
            ("file", p.file.is_some()),
        ] {
            if given && !used.contains(&key) {
                return Err(PathKeyError {
                    key,
                    missing: false,
                    kind,
                });
            }
        }
        let shape = match kind {
            PathKind::Circle => PathShape::Circle {
                centre_m: p.centre_m.ok_or_else(|| missing("centre_m"))?,
                radius_m: p.radius_m.ok_or_else(|| missing("radius_m"))?,
                start_angle_rad: p.start_angle_rad.unwrap_or(std::f64::consts::PI),
                clockwise: p.clockwise.unwrap_or(true),
                turns: p.turns.unwrap_or(1.0),
            },
            PathKind::Arc => PathShape::Arc {
                centre_m: p.centre_m.ok_or_else(|| missing("centre_m"))?,
                radius_m: p.radius_m.ok_or_else(|| missing("radius_m"))?,
                start_angle_rad: p
                    .start_angle_rad
                    .ok_or_else(|| missing("start_angle_rad"))?,
                sweep_rad: p.sweep_rad.ok_or_else(|| missing("sweep_rad"))?,
            },
            PathKind::Line => PathShape::Line {
                from_m: p.from_m.ok_or_else(|| missing("from_m"))?,
                to_m: p.to_m.ok_or_else(|| missing("to_m"))?,
            },
            PathKind::Polyline => PathShape::Polyline {
                points_m: p.points_m.ok_or_else(|| missing("points_m"))?,
            },
            PathKind::Spline => PathShape::Spline {
                points_m: p.points_m.ok_or_else(|| missing("points_m"))?,
            },
            PathKind::Csv => PathShape::Csv {
                file: p.file.ok_or_else(|| missing("file"))?,
            },
        };
        Ok(PathConfig {
            shape,
            time_scaling: p.time_scaling,
            accel_fraction: p.accel_fraction,
            duration_s: p.duration_s,
            mean_speed_m_s: p.mean_speed_m_s,
        })
    }
}

impl From<PathConfig> for PathFile {
    fn from(p: PathConfig) -> Self {
        let mut f = PathFile {
            kind: p.shape.kind(),
            time_scaling: p.time_scaling,
            accel_fraction: p.accel_fraction,
            duration_s: p.duration_s,
            mean_speed_m_s: p.mean_speed_m_s,
            ..PathFile::default()
        };
        match p.shape {
            PathShape::Circle {
                centre_m,
                radius_m,
                start_angle_rad,
                clockwise,
                turns,
            } => {
                f.centre_m = Some(centre_m);
                f.radius_m = Some(radius_m);
                f.start_angle_rad = Some(start_angle_rad);
                f.clockwise = Some(clockwise);
                f.turns = Some(turns);
            }
            PathShape::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => {
                f.centre_m = Some(centre_m);
                f.radius_m = Some(radius_m);
                f.start_angle_rad = Some(start_angle_rad);
                f.sweep_rad = Some(sweep_rad);
            }
            PathShape::Line { from_m, to_m } => {
                f.from_m = Some(from_m);
                f.to_m = Some(to_m);
            }
            PathShape::Polyline { points_m } | PathShape::Spline { points_m } => {
                f.points_m = Some(points_m);
            }
            PathShape::Csv { file } => f.file = Some(file),
        }
        f
    }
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
    /// RK4 only, kept for files written before the output grid: when given, write every
    /// n-th step and ignore `integrator.output_interval_s` (so an old file's
    /// `record_every = 1` still writes every step). Omitted: the output grid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub record_every: Option<usize>,
}

/// One value for each of the three legs, or one for all of them: `x = 0.01` or
/// `x = [0.01, -0.02, 0.0]` in a file (so a sweep can set all three with one number).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerLeg {
    /// The same value for every leg.
    All(f64),
    /// One value per leg, legs 1, 2, 3.
    Each([f64; 3]),
}

impl PerLeg {
    /// The three values.
    pub fn values(self) -> [f64; 3] {
        match self {
            PerLeg::All(v) => [v; 3],
            PerLeg::Each(v) => v,
        }
    }

    /// The key of leg `i` (0-based) for an error message: `key[i]`, or `key` for one value.
    fn key(self, key: &str, i: usize) -> String {
        match self {
            PerLeg::All(_) => key.to_string(),
            PerLeg::Each(_) => format!("{key}[{i}]"),
        }
    }
}

/// The plant's parameters relative to the controller's model (1.0 and 0.0: the exact model,
/// the paper's assumption). The scales multiply: a passive link's plant mass is the model's
/// times `link_mass_scale` times `passive_mass_scale`. The length errors make the plant's
/// geometry its own (kinematic calibration error): it then has its own FK and loop closure,
/// while the controller keeps the model's (`docs/model.md` §9.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Multiplier on the platform's mass and inertia (a payload, say).
    pub platform_mass_scale: f64,
    /// Multiplier on every link's mass and inertia.
    pub link_mass_scale: f64,
    /// Multiplier on each active link's mass (not its inertia).
    pub active_mass_scale: PerLeg,
    /// Multiplier on each active link's inertia.
    pub active_inertia_scale: PerLeg,
    /// Multiplier on each passive link's mass (not its inertia).
    pub passive_mass_scale: PerLeg,
    /// Multiplier on each passive link's inertia.
    pub passive_inertia_scale: PerLeg,
    /// Multiplier on the platform's inertia (on top of `platform_mass_scale`).
    pub platform_inertia_scale: f64,
    /// Plant's active link length minus the model's, per leg, metres.
    pub active_length_error_m: PerLeg,
    /// Plant's passive link length minus the model's, per leg, metres.
    pub passive_length_error_m: PerLeg,
    /// Plant's platform side minus the model's, metres.
    pub platform_side_error_m: f64,
}

/// The sensors between the plant and the controller: what it measures of θ and θ̇.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsConfig {
    /// Standard deviation of the Gaussian noise on each measured θ_i, radians (0: none).
    /// Drawn once per control sample, so it needs `run.control_rate_hz > 0`.
    pub noise_std_rad: f64,
    /// Standard deviation of the Gaussian noise on each measured θ̇_i, rad/s (0: none);
    /// needs `run.control_rate_hz > 0`.
    pub rate_noise_std_rad_s: f64,
    /// Seed of the noise (the same seed gives the same run bit for bit).
    pub seed: u64,
    /// Encoder counts per revolution: the measured θ is rounded to the encoder's grid
    /// (0: no quantisation).
    pub counts_per_rev: u32,
}

/// The motors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorsConfig {
    /// Largest |τ_i| each motor gives, N·m, per leg or one for all (0: no limit); larger
    /// commands saturate. The summary reports the time each joint spent saturated.
    pub torque_limit_nm: PerLeg,
    /// The controller's output reaches the motors this many control samples late (0: at
    /// once); needs `run.control_rate_hz > 0`.
    pub delay_samples: usize,
}

impl Default for SensorsConfig {
    fn default() -> Self {
        Self {
            noise_std_rad: 0.0,
            rate_noise_std_rad_s: 0.0,
            seed: 0,
            counts_per_rev: 0,
        }
    }
}

impl Default for ActuatorsConfig {
    fn default() -> Self {
        Self {
            torque_limit_nm: PerLeg::All(0.0),
            delay_samples: 0,
        }
    }
}

impl Default for Scenario {
    fn default() -> Self {
        Self::paper()
    }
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

impl Default for PathConfig {
    /// The paper's circle (`rrr3_control::paper`).
    fn default() -> Self {
        Self {
            shape: PathShape::Circle {
                centre_m: paper::CIRCLE_CENTRE_M,
                radius_m: paper::CIRCLE_RADIUS_M,
                start_angle_rad: paper::CIRCLE_START_ANGLE_RAD,
                clockwise: true,
                turns: 1.0,
            },
            time_scaling: ScalingKind::Cubic,
            accel_fraction: None,
            duration_s: None,
            mean_speed_m_s: Some(paper::MEAN_SPEED_M_S),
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
            record_every: None,
        }
    }
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            platform_mass_scale: 1.0,
            link_mass_scale: 1.0,
            active_mass_scale: PerLeg::All(1.0),
            active_inertia_scale: PerLeg::All(1.0),
            passive_mass_scale: PerLeg::All(1.0),
            passive_inertia_scale: PerLeg::All(1.0),
            platform_inertia_scale: 1.0,
            active_length_error_m: PerLeg::All(0.0),
            passive_length_error_m: PerLeg::All(0.0),
            platform_side_error_m: 0.0,
        }
    }
}

fn range_err(key: &str, value: impl std::fmt::Display, allowed: &'static str) -> SimError {
    SimError::OutOfRange {
        key: key.to_string(),
        value: value.to_string(),
        allowed,
    }
}

fn positive(key: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(range_err(key, v, "a finite number > 0"))
    }
}

fn finite(key: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(range_err(key, v, "a finite number"))
    }
}

/// The dotted key written at byte `at` of a TOML text, and its line (1-based): the table
/// header in force there and the bare key at `at` (`controller.kp`), or the header itself when
/// `at` is on one (`run`). A syntax error has only a position; this names the key for it (a
/// doubled key or table, say). `.` when no key is there.
fn key_at(text: &str, at: usize) -> (String, usize) {
    let at = at.min(text.len());
    let before = text.get(..at).unwrap_or("");
    let line_no = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    let line = text[line_start..].lines().next().unwrap_or("").trim();
    let bare = |k: &str| {
        let k = k.trim();
        (!k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c)))
        .then(|| k.to_string())
    };
    let header = |l: &str| {
        l.trim()
            .strip_prefix('[')
            .and_then(|h| h.trim_start_matches('[').split(']').next())
            .and_then(bare)
    };
    if let Some(h) = header(line) {
        return (h, line_no);
    }
    let table = text[..line_start].lines().rev().find_map(header);
    let key = line.split_once('=').and_then(|(k, _)| bare(k));
    let dotted = match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (None, Some(k)) => k,
        (_, None) => ".".into(),
    };
    (dotted, line_no)
}

impl Scenario {
    /// The paper's section-5 scenario (`docs/model.md` §10).
    pub fn paper() -> Self {
        Self {
            name: "paper-circle".into(),
            manipulator: ManipulatorConfig::default(),
            start: StartConfig::default(),
            path: PathConfig::default(),
            controller: ControllerConfig::default(),
            integrator: IntegratorConfig::default(),
            run: RunConfig::default(),
            plant: PlantConfig::default(),
            sensors: SensorsConfig::default(),
            actuators: ActuatorsConfig::default(),
            corridor: CorridorConfig::default(),
        }
    }

    /// Parses TOML text.
    ///
    /// # Errors
    /// [`SimError::Parse`] naming the key path for syntax errors, unknown keys and wrong types;
    /// the range checks of [`Scenario::validate`] as [`SimError::OutOfRange`].
    pub fn from_toml(text: &str) -> Result<Self, SimError> {
        let de = toml::Deserializer::parse(text).map_err(|e| {
            let (key, line) = e
                .span()
                .map_or((".".to_string(), 0), |span| key_at(text, span.start));
            SimError::Parse {
                key,
                message: if line > 0 {
                    format!("{} (line {line})", e.message())
                } else {
                    e.message().to_string()
                },
            }
        })?;
        let sc: Scenario = serde_path_to_error::deserialize(de).map_err(|e| SimError::Parse {
            key: e.path().to_string(),
            message: e.inner().message().to_string(),
        })?;
        let mut sc = sc;
        let m = &mut sc.manipulator;
        if m.base_m.is_none() && m.base_side_m.is_none() {
            // Neither form of the base: the paper's, as for any other omitted key.
            m.base_m = ManipulatorConfig::default().base_m;
        }
        sc.validate()?;
        Ok(sc)
    }

    /// Reads and parses a TOML file.
    ///
    /// # Errors
    /// [`SimError::Io`] and those of [`Scenario::from_toml`].
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text)
    }

    /// The scenario as TOML (no comments; see [`PAPER_TEMPLATE`] for the commented one).
    ///
    /// # Errors
    /// [`SimError::Serialize`].
    pub fn to_toml(&self) -> Result<String, SimError> {
        toml::to_string(self).map_err(|e| SimError::Serialize {
            what: "scenario TOML",
            message: e.to_string(),
        })
    }

    /// Range checks, each naming the key.
    ///
    /// # Errors
    /// [`SimError::OutOfRange`].
    pub fn validate(&self) -> Result<(), SimError> {
        let m = &self.manipulator;
        self.validate_base()?;
        for i in 0..3 {
            positive(
                &format!("manipulator.active_length_m[{i}]"),
                m.active_length_m[i],
            )?;
            positive(
                &format!("manipulator.passive_length_m[{i}]"),
                m.passive_length_m[i],
            )?;
            positive(
                &format!("manipulator.active_mass_kg[{i}]"),
                m.active_mass_kg[i],
            )?;
            positive(
                &format!("manipulator.active_inertia_kg_m2[{i}]"),
                m.active_inertia_kg_m2[i],
            )?;
            positive(
                &format!("manipulator.passive_mass_kg[{i}]"),
                m.passive_mass_kg[i],
            )?;
            positive(
                &format!("manipulator.passive_inertia_kg_m2[{i}]"),
                m.passive_inertia_kg_m2[i],
            )?;
        }
        positive("manipulator.platform_side_m", m.platform_side_m)?;
        positive("manipulator.platform_mass_kg", m.platform_mass_kg)?;
        positive(
            "manipulator.platform_inertia_kg_m2",
            m.platform_inertia_kg_m2,
        )?;
        finite("start.alpha_rad", self.start.alpha_rad)?;
        if let Some(p) = self.start.position_m {
            finite("start.position_m[0]", p[0])?;
            finite("start.position_m[1]", p[1])?;
        }
        for (i, v) in self.start.theta_dot_rad_s.iter().enumerate() {
            finite(&format!("start.theta_dot_rad_s[{i}]"), *v)?;
        }
        self.validate_path()?;
        let c = &self.controller;
        positive("controller.kp", c.kp)?;
        if let Some(kv) = c.kv {
            positive("controller.kv", kv)?;
        }
        if !(c.k_nm.is_finite() && c.k_nm >= 0.0) {
            return Err(range_err("controller.k_nm", c.k_nm, "a finite number >= 0"));
        }
        if let Some(a) = c.alpha_ref_rad {
            finite("controller.alpha_ref_rad", a)?;
        }
        if let Some(d) = c.null_damping_per_s
            && !(d.is_finite() && d >= 0.0)
        {
            return Err(range_err(
                "controller.null_damping_per_s",
                d,
                "a finite number >= 0 (1/s)",
            ));
        }
        positive("controller.alpha_rate_max_rad_s", c.alpha_rate_max_rad_s)?;
        if !(8..=100_000).contains(&c.scan_points) {
            return Err(range_err(
                "controller.scan_points",
                c.scan_points,
                "an integer in 8 ..= 100000",
            ));
        }
        let k = &self.corridor;
        positive("corridor.max_turn_rad_per_m", k.max_turn_rad_per_m)?;
        if let Some([lo, hi]) = k.alpha_range_rad
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(range_err(
                "corridor.alpha_range_rad",
                format!("[{lo}, {hi}]"),
                "[lo, hi] with finite lo < hi, radians",
            ));
        }
        if !(2..=4000).contains(&k.path_samples) {
            return Err(range_err(
                "corridor.path_samples",
                k.path_samples,
                "an integer in 2 ..= 4000",
            ));
        }
        if !(64..=8000).contains(&k.alpha_samples) {
            return Err(range_err(
                "corridor.alpha_samples",
                k.alpha_samples,
                "an integer in 64 ..= 8000",
            ));
        }
        let g = &self.integrator;
        // The lower bounds keep a run finite: a step or an output interval of 1e-300 s would
        // never reach the end.
        if !(g.dt_s >= MIN_STEP_S && g.dt_s <= 0.01) {
            return Err(range_err(
                "integrator.dt_s",
                g.dt_s,
                "1e-7 <= dt_s <= 0.01 s",
            ));
        }
        if !(g.rtol > 0.0 && g.rtol < 1.0) {
            return Err(range_err("integrator.rtol", g.rtol, "0 < rtol < 1"));
        }
        if !(g.atol > 0.0 && g.atol.is_finite()) {
            return Err(range_err("integrator.atol", g.atol, "a finite number > 0"));
        }
        if !(g.max_step_s >= MIN_STEP_S && g.max_step_s.is_finite()) {
            return Err(range_err(
                "integrator.max_step_s",
                g.max_step_s,
                "a finite number >= 1e-7 s",
            ));
        }
        if !(g.output_interval_s >= MIN_STEP_S && g.output_interval_s.is_finite()) {
            return Err(range_err(
                "integrator.output_interval_s",
                g.output_interval_s,
                "a finite number >= 1e-7 s",
            ));
        }
        let r = &self.run;
        if !(r.duration_s.is_finite() && r.duration_s > 0.0 && r.duration_s <= 3600.0) {
            return Err(range_err(
                "run.duration_s",
                r.duration_s,
                "0 < duration_s <= 3600 s",
            ));
        }
        if !(r.control_rate_hz >= 0.0 && r.control_rate_hz <= 1.0 / MIN_STEP_S) {
            return Err(range_err(
                "run.control_rate_hz",
                r.control_rate_hz,
                "0 (continuous) or a rate > 0 Hz, at most 1e7 Hz",
            ));
        }
        if r.control_rate_hz > 0.0 && self.integrator.kind == IntegratorKind::Rk4 {
            let steps = 1.0 / (r.control_rate_hz * g.dt_s);
            if (steps - steps.round()).abs() > 1e-6 || steps.round() < 1.0 {
                return Err(range_err(
                    "run.control_rate_hz",
                    r.control_rate_hz,
                    "a rate whose period is a whole number of integrator.dt_s steps",
                ));
            }
        }
        if !(r.s_stop.is_finite() && r.s_stop > 0.0 && r.s_stop < 1.0) {
            return Err(range_err("run.s_stop", r.s_stop, "0 < s_stop < 1"));
        }
        if r.record_every == Some(0) {
            return Err(range_err("run.record_every", 0, "an integer >= 1"));
        }
        positive("plant.platform_mass_scale", self.plant.platform_mass_scale)?;
        positive("plant.link_mass_scale", self.plant.link_mass_scale)?;
        self.validate_robustness()
    }

    /// The range checks of `[plant]`'s errors, `[sensors]`, `[actuators]` and the start
    /// offset.
    fn validate_robustness(&self) -> Result<(), SimError> {
        let p = &self.plant;
        for (key, v) in [
            ("plant.active_mass_scale", p.active_mass_scale),
            ("plant.active_inertia_scale", p.active_inertia_scale),
            ("plant.passive_mass_scale", p.passive_mass_scale),
            ("plant.passive_inertia_scale", p.passive_inertia_scale),
        ] {
            for (i, x) in v.values().into_iter().enumerate() {
                positive(&v.key(key, i), x)?;
            }
        }
        positive("plant.platform_inertia_scale", p.platform_inertia_scale)?;
        let m = &self.manipulator;
        for (key, v, lengths) in [
            (
                "plant.active_length_error_m",
                p.active_length_error_m,
                m.active_length_m,
            ),
            (
                "plant.passive_length_error_m",
                p.passive_length_error_m,
                m.passive_length_m,
            ),
        ] {
            for (i, x) in v.values().into_iter().enumerate() {
                if !(x.is_finite() && x.abs() < 0.5 * lengths[i]) {
                    return Err(range_err(
                        &v.key(key, i),
                        x,
                        "a finite error, smaller in size than half the link's length, m",
                    ));
                }
            }
        }
        let e = p.platform_side_error_m;
        if !(e.is_finite() && e.abs() < 0.5 * m.platform_side_m) {
            return Err(range_err(
                "plant.platform_side_error_m",
                e,
                "a finite error, smaller in size than half the platform side, m",
            ));
        }
        let sampled = self.run.control_rate_hz > 0.0;
        let s = &self.sensors;
        for (key, v) in [
            ("sensors.noise_std_rad", s.noise_std_rad),
            ("sensors.rate_noise_std_rad_s", s.rate_noise_std_rad_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(range_err(key, v, "a finite number >= 0"));
            }
            if v > 0.0 && !sampled {
                return Err(range_err(
                    key,
                    v,
                    "0 under continuous control: noise is drawn once per control sample, \
                     so set run.control_rate_hz > 0",
                ));
            }
        }
        if s.seed > i64::MAX as u64 {
            return Err(range_err(
                "sensors.seed",
                s.seed,
                "an integer in 0 ..= 2^63 - 1",
            ));
        }
        if s.counts_per_rev != 0 && s.counts_per_rev < 4 {
            return Err(range_err(
                "sensors.counts_per_rev",
                s.counts_per_rev,
                "0 (no quantisation) or an integer >= 4",
            ));
        }
        let a = &self.actuators;
        let lim = a.torque_limit_nm;
        for (i, x) in lim.values().into_iter().enumerate() {
            if !(x.is_finite() && x >= 0.0) {
                return Err(range_err(
                    &lim.key("actuators.torque_limit_nm", i),
                    x,
                    "a finite number >= 0, N·m (0: no limit)",
                ));
            }
        }
        if a.delay_samples > 10_000 {
            return Err(range_err(
                "actuators.delay_samples",
                a.delay_samples,
                "an integer in 0 ..= 10000",
            ));
        }
        if a.delay_samples > 0 && !sampled {
            return Err(range_err(
                "actuators.delay_samples",
                a.delay_samples,
                "0 under continuous control: a delay counts control samples, so set \
                 run.control_rate_hz > 0",
            ));
        }
        for (i, v) in self.start.offset_m.iter().enumerate() {
            finite(&format!("start.offset_m[{i}]"), *v)?;
        }
        finite("start.offset_alpha_rad", self.start.offset_alpha_rad)?;
        Ok(())
    }

    /// The sensors and actuators of the run ([`Simulation::robustness`]).
    pub fn robustness(&self) -> Robustness {
        let s = &self.sensors;
        Robustness {
            sensors: Sensors {
                noise_std_rad: s.noise_std_rad,
                rate_noise_std_rad_s: s.rate_noise_std_rad_s,
                seed: s.seed,
                counts_per_rev: s.counts_per_rev,
            },
            actuators: Actuators {
                torque_limit_nm: self
                    .actuators
                    .torque_limit_nm
                    .values()
                    .map(|l| if l > 0.0 { l } else { f64::INFINITY }),
                delay_samples: self.actuators.delay_samples,
            },
        }
    }

    /// The plant's mechanism: the scenario's with `[plant]`'s scales and errors applied;
    /// `None` when they are all exact (the plant is the model).
    ///
    /// # Errors
    /// [`SimError::Geometry`] if the changed mechanism is not valid.
    pub fn plant_manipulator(&self) -> Result<Option<Manipulator>, SimError> {
        let pl = &self.plant;
        let mut spec = self.manipulator_spec()?;
        let nominal = spec.clone();
        let (am, ai) = (
            pl.active_mass_scale.values(),
            pl.active_inertia_scale.values(),
        );
        let (pm, pi) = (
            pl.passive_mass_scale.values(),
            pl.passive_inertia_scale.values(),
        );
        let (al, plen) = (
            pl.active_length_error_m.values(),
            pl.passive_length_error_m.values(),
        );
        for i in 0..3 {
            let b = &mut spec.active_body[i];
            b.mass_kg *= pl.link_mass_scale * am[i];
            b.inertia_kg_m2 *= pl.link_mass_scale * ai[i];
            let b = &mut spec.passive_body[i];
            b.mass_kg *= pl.link_mass_scale * pm[i];
            b.inertia_kg_m2 *= pl.link_mass_scale * pi[i];
            spec.active_length_m[i] += al[i];
            spec.passive_length_m[i] += plen[i];
        }
        spec.platform_body.mass_kg *= pl.platform_mass_scale;
        spec.platform_body.inertia_kg_m2 *= pl.platform_mass_scale * pl.platform_inertia_scale;
        spec.platform_side_m += pl.platform_side_error_m;
        if spec == nominal {
            return Ok(None);
        }
        Ok(Some(Manipulator::new(spec)?))
    }

    fn validate_base(&self) -> Result<(), SimError> {
        let m = &self.manipulator;
        match (m.base_m, m.base_side_m) {
            (Some(_), Some(b)) => {
                return Err(range_err(
                    "manipulator.base_side_m",
                    b,
                    "not together with manipulator.base_m: give one of manipulator.base_m \
                     (the three pivots) and manipulator.base_side_m (an equilateral base)",
                ));
            }
            (None, None) => {
                return Err(range_err(
                    "manipulator.base_m",
                    "nothing",
                    "the three pivots, or manipulator.base_side_m for an equilateral base",
                ));
            }
            (Some(base), None) => {
                for (i, p) in base.iter().enumerate() {
                    for (c, v) in p.iter().enumerate() {
                        finite(&format!("manipulator.base_m[{i}][{c}]"), *v)?;
                    }
                }
                if let Some(c) = m.base_centre_m {
                    return Err(range_err(
                        "manipulator.base_centre_m",
                        format!("[{}, {}]", c[0], c[1]),
                        "only with manipulator.base_side_m (base_m places the pivots itself)",
                    ));
                }
            }
            (None, Some(b)) => {
                positive("manipulator.base_side_m", b)?;
                match m.base_centre_m {
                    Some(c) => {
                        finite("manipulator.base_centre_m[0]", c[0])?;
                        finite("manipulator.base_centre_m[1]", c[1])?;
                    }
                    None if self.path.shape.kind() == PathKind::Csv => {
                        return Err(range_err(
                            "manipulator.base_centre_m",
                            "nothing",
                            "required with manipulator.base_side_m on a csv path (the default, \
                             the path's centroid, is taken only from a path given by its keys)",
                        ));
                    }
                    None => {}
                }
            }
        }
        Ok(())
    }

    /// The base pivots b1, b2, b3, metres: `manipulator.base_m`, or the equilateral base of
    /// side `manipulator.base_side_m` centred at `manipulator.base_centre_m` (by default the
    /// path's centroid: the mean of 1,000 points equally spaced along the path).
    ///
    /// ```
    /// let sc = rrr3_sim::Scenario::from_toml("[manipulator]\nbase_side_m = 0.54\n")?;
    /// let b = sc.base_pivots()?;
    /// let side = (b[1][0] - b[0][0]).hypot(b[1][1] - b[0][1]);
    /// assert!((side - 0.54).abs() < 1e-12);
    /// // The paper's circle is centred on (0.3, 0.2): so is the base.
    /// let c = [(b[0][0] + b[1][0] + b[2][0]) / 3.0, (b[0][1] + b[1][1] + b[2][1]) / 3.0];
    /// assert!((c[0] - 0.3).abs() < 1e-9 && (c[1] - 0.2).abs() < 1e-9);
    /// # Ok::<(), rrr3_sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// The range checks of the base ([`SimError::OutOfRange`]), and a bad path when the
    /// centre is the path's centroid.
    pub fn base_pivots(&self) -> Result<[[f64; 2]; 3], SimError> {
        self.validate_base()?;
        let m = &self.manipulator;
        if let Some(base) = m.base_m {
            return Ok(base);
        }
        let b = m.base_side_m.unwrap_or(0.0);
        let c = match m.base_centre_m {
            Some(c) => c,
            None => self.path_centroid()?,
        };
        let (h, d) = (b / 3f64.sqrt(), 0.5 * b / 3f64.sqrt());
        Ok([
            [c[0] - 0.5 * b, c[1] - d],
            [c[0] + 0.5 * b, c[1] - d],
            [c[0], c[1] + h],
        ])
    }

    /// The path's centroid: the mean of the midpoints of 999 equal pieces of the path.
    fn path_centroid(&self) -> Result<[f64; 2], SimError> {
        let pts = rrr3_analysis::path::path_points_uniform(&self.reference(Path::new("."))?, 1000);
        let n = (pts.len() - 1) as f64;
        let (mut x, mut y) = (0.0, 0.0);
        for w in pts.windows(2) {
            x += 0.5 * (w[0].xy[0] + w[1].xy[0]);
            y += 0.5 * (w[0].xy[1] + w[1].xy[1]);
        }
        Ok([x / n, y / n])
    }

    fn validate_path(&self) -> Result<(), SimError> {
        let p = &self.path;
        match &p.shape {
            PathShape::Circle {
                centre_m,
                radius_m,
                start_angle_rad,
                turns,
                ..
            } => {
                finite("path.centre_m[0]", centre_m[0])?;
                finite("path.centre_m[1]", centre_m[1])?;
                positive("path.radius_m", *radius_m)?;
                finite("path.start_angle_rad", *start_angle_rad)?;
                positive("path.turns", *turns)?;
            }
            PathShape::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => {
                finite("path.centre_m[0]", centre_m[0])?;
                finite("path.centre_m[1]", centre_m[1])?;
                positive("path.radius_m", *radius_m)?;
                finite("path.start_angle_rad", *start_angle_rad)?;
                finite("path.sweep_rad", *sweep_rad)?;
            }
            PathShape::Line { from_m, to_m } => {
                for c in 0..2 {
                    finite(&format!("path.from_m[{c}]"), from_m[c])?;
                    finite(&format!("path.to_m[{c}]"), to_m[c])?;
                }
            }
            PathShape::Polyline { points_m } | PathShape::Spline { points_m } => {
                if points_m.len() < 2 {
                    return Err(range_err(
                        "path.points_m",
                        points_m.len(),
                        "at least 2 points",
                    ));
                }
            }
            PathShape::Csv { .. } => {}
        }
        if let Some(f) = p.accel_fraction
            && !(f > 0.0 && f <= 0.5)
        {
            return Err(range_err(
                "path.accel_fraction",
                f,
                "0 < accel_fraction <= 0.5",
            ));
        }
        if p.accel_fraction.is_some() && p.time_scaling != ScalingKind::Trapezoidal {
            return Err(range_err(
                "path.accel_fraction",
                "(set)",
                "used only with time_scaling = \"trapezoidal\"",
            ));
        }
        match (p.duration_s, p.mean_speed_m_s) {
            (Some(d), _) => positive("path.duration_s", d)?,
            (None, Some(v)) => positive("path.mean_speed_m_s", v)?,
            (None, None) => {
                return Err(range_err(
                    "path.duration_s",
                    "(missing)",
                    "give duration_s or mean_speed_m_s",
                ));
            }
        }
        Ok(())
    }

    /// The scenario's mechanism as a (not yet validated) specification; see
    /// [`Scenario::manipulator`] for the validated one.
    ///
    /// # Errors
    /// Those of [`Scenario::base_pivots`].
    pub fn manipulator_spec(&self) -> Result<ManipulatorSpec, SimError> {
        let m = &self.manipulator;
        let body = |mass: f64, inertia: f64| Body {
            mass_kg: mass,
            inertia_kg_m2: inertia,
        };
        Ok(ManipulatorSpec {
            base_m: self.base_pivots()?,
            platform_side_m: m.platform_side_m,
            active_length_m: m.active_length_m,
            passive_length_m: m.passive_length_m,
            active_body: std::array::from_fn(|i| {
                body(m.active_mass_kg[i], m.active_inertia_kg_m2[i])
            }),
            passive_body: std::array::from_fn(|i| {
                body(m.passive_mass_kg[i], m.passive_inertia_kg_m2[i])
            }),
            platform_body: body(m.platform_mass_kg, m.platform_inertia_kg_m2),
        })
    }

    /// The validated manipulator.
    ///
    /// # Errors
    /// [`SimError::Geometry`].
    pub fn manipulator(&self) -> Result<Manipulator, SimError> {
        Ok(Manipulator::new(self.manipulator_spec()?)?)
    }

    /// The working mode (parsed with the file: a bad mode is a [`SimError::Parse`] at
    /// `manipulator.working_mode`).
    ///
    /// # Errors
    /// None today; kept fallible for the callers written when the mode was a string.
    pub fn working_mode(&self) -> Result<WorkingMode, SimError> {
        Ok(self.manipulator.working_mode)
    }

    /// The reference trajectory. `base_dir` resolves a relative CSV file.
    ///
    /// # Errors
    /// [`SimError::Control`], [`SimError::Io`].
    pub fn reference(&self, base_dir: &Path) -> Result<Reference, SimError> {
        let p = &self.path;
        let scaling = match p.time_scaling {
            ScalingKind::Cubic => TimeScaling::Cubic,
            ScalingKind::Quintic => TimeScaling::Quintic,
            ScalingKind::Linear => TimeScaling::Linear,
            ScalingKind::Trapezoidal => TimeScaling::Trapezoidal {
                accel_fraction: p.accel_fraction.unwrap_or(0.25),
            },
        };
        let speed = p.mean_speed_m_s.unwrap_or(0.2);
        let one = |path: Primitive| -> Result<Reference, SimError> {
            let duration_s = p.duration_s.unwrap_or_else(|| path.length() / speed);
            Ok(Reference::new(vec![Segment {
                path,
                scaling,
                duration_s,
            }])?)
        };
        match &p.shape {
            PathShape::Circle {
                centre_m,
                radius_m,
                start_angle_rad,
                clockwise,
                turns,
            } => {
                let dir = if *clockwise { -1.0 } else { 1.0 };
                one(Primitive::Arc {
                    centre: *centre_m,
                    radius: *radius_m,
                    start_angle: *start_angle_rad,
                    sweep: dir * std::f64::consts::TAU * turns,
                })
            }
            PathShape::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => one(Primitive::Arc {
                centre: *centre_m,
                radius: *radius_m,
                start_angle: *start_angle_rad,
                sweep: *sweep_rad,
            }),
            PathShape::Line { from_m, to_m } => one(Primitive::Line {
                from: *from_m,
                to: *to_m,
            }),
            PathShape::Polyline { points_m } => {
                let r = Reference::polyline(points_m, scaling, speed)?;
                match p.duration_s {
                    // Stretch the segments to the requested total duration.
                    Some(d) => {
                        let total = r.duration_s();
                        let segs = r
                            .segments()
                            .iter()
                            .map(|s| Segment {
                                duration_s: s.duration_s * d / total,
                                ..s.clone()
                            })
                            .collect();
                        Ok(Reference::new(segs)?)
                    }
                    None => Ok(r),
                }
            }
            PathShape::Spline { points_m } => one(Primitive::Spline(Spline::new(points_m)?)),
            PathShape::Csv { file } => {
                let file = base_dir.join(file);
                let text = std::fs::read_to_string(&file).map_err(|source| SimError::Io {
                    path: file.display().to_string(),
                    source,
                })?;
                let pts = Reference::read_csv_points(&text)?;
                one(Primitive::Spline(Spline::new(&pts)?))
            }
        }
    }

    /// The run settings.
    pub fn settings(&self) -> RunSettings {
        let g = &self.integrator;
        RunSettings {
            integrator: match g.kind {
                IntegratorKind::Rk4 => Integrator::Rk4 { dt_s: g.dt_s },
                IntegratorKind::Dopri5 => Integrator::DormandPrince {
                    rtol: g.rtol,
                    atol: g.atol,
                    max_step_s: g.max_step_s,
                },
            },
            duration_s: self.run.duration_s,
            control: if self.run.control_rate_hz > 0.0 {
                ControlTiming::Sampled {
                    rate_hz: self.run.control_rate_hz,
                }
            } else {
                ControlTiming::Continuous
            },
            s_stop: self.run.s_stop,
            output_interval_s: g.output_interval_s,
            record_every: self.run.record_every,
            potential: self.potential_scale(),
            branch: rrr3_geometry::BranchOptions::default(),
        }
    }

    fn potential_scale(&self) -> PotentialScale {
        match self.controller.potential {
            PotentialKind::Det => PotentialScale::DetJEtaPhi,
            PotentialKind::S => PotentialScale::S,
        }
    }

    /// The controller. For `planned` see [`Scenario::controller_with`]: without a plan it
    /// holds the start orientation.
    pub fn controller(&self) -> Box<dyn Controller> {
        self.controller_with(None)
    }

    /// The controller, with the orientation plan that `planned` follows ([`Scenario::build`]
    /// makes it from the corridor; ignored by the other kinds; `None`: hold the start α).
    pub fn controller_with(&self, plan: Option<AlphaPlan>) -> Box<dyn Controller> {
        let c = &self.controller;
        let gains = Gains {
            kp: c.kp,
            kv: c.kv.unwrap_or(2.0 * c.kp.sqrt()),
        };
        match c.kind {
            ControllerKind::Paper => Box::new(TaskPriority {
                gains,
                k_nm: c.k_nm,
                scale: self.potential_scale(),
                null_damping_per_s: c.null_damping_per_s.unwrap_or(0.0),
            }),
            ControllerKind::Barrier => Box::new(LogBarrier {
                gains,
                k_nm: c.k_nm,
                scale: self.potential_scale(),
                null_damping_per_s: c.null_damping_per_s.unwrap_or(BARRIER_NULL_DAMPING_PER_S),
            }),
            ControllerKind::Servo => Box::new(Servo {
                gains,
                k_nm: c.k_nm,
                alpha_rate_max_rad_s: c.alpha_rate_max_rad_s,
                scan_points: c.scan_points,
            }),
            ControllerKind::NoAvoidance => Box::new(MinimumNorm { gains }),
            ControllerKind::FixedOrientation => Box::new(FixedOrientation {
                gains,
                alpha_ref_rad: c.alpha_ref_rad.unwrap_or(self.start.alpha_rad),
            }),
            ControllerKind::Planned => Box::new(Planned {
                gains,
                plan: plan.unwrap_or_else(|| AlphaPlan::constant(self.start.alpha_rad)),
            }),
        }
    }

    /// The corridor options of this scenario (start α, `[corridor]`).
    pub fn corridor_options(&self) -> CorridorOptions {
        let k = &self.corridor;
        CorridorOptions {
            start_alpha_rad: self.start.alpha_rad,
            max_turn_rad_per_m: k.max_turn_rad_per_m,
            alpha_range_rad: k.alpha_range_rad.map(|[lo, hi]| (lo, hi)),
            path_samples: k.path_samples,
            alpha_samples: k.alpha_samples,
        }
    }

    /// The orientation corridor of this scenario's path, at its grid and checked at twice
    /// the resolution (`rrr3 corridor`).
    ///
    /// # Errors
    /// Validation errors, a bad path, [`SimError::Analysis`].
    pub fn corridor(&self, base_dir: &Path) -> Result<Corridor, SimError> {
        self.validate()?;
        Ok(rrr3_analysis::corridor(
            &self.manipulator()?,
            self.working_mode()?,
            &self.reference(base_dir)?,
            &self.corridor_options(),
        )?)
    }

    /// The orientation corridor at this scenario's grid alone, without the check at twice
    /// the resolution: the `coarse` part of [`Scenario::corridor`], bit for bit, at a fifth of
    /// its cost (the design search scores designs by it).
    ///
    /// # Errors
    /// Validation errors, a bad path, [`SimError::Analysis`].
    pub fn corridor_grid(&self, base_dir: &Path) -> Result<CorridorGrid, SimError> {
        self.validate()?;
        Ok(corridor_grid(
            &self.manipulator()?,
            self.working_mode()?,
            &self.reference(base_dir)?,
            &self.corridor_options(),
        )?)
    }

    /// Builds the simulation. `base_dir` resolves relative files.
    ///
    /// For the `planned` controller this computes the corridor at the scenario's grid and
    /// hands its smoothed profile to the controller as an [`AlphaPlan`]; without a corridor
    /// the simulation is built all the same, with [`Simulation::blocked`] set to
    /// [`crate::StopReason::NoCorridor`], so that the run records t = 0 and stops.
    ///
    /// # Errors
    /// Validation errors, an unreachable start pose ([`SimError::Geometry`]), a bad path.
    pub fn build(&self, base_dir: &Path) -> Result<Simulation, SimError> {
        self.validate()?;
        let manip = self.manipulator()?;
        let mode = self.working_mode()?;
        let reference = self.reference(base_dir)?;
        let start_xy = self.start.position_m.unwrap_or_else(|| {
            let r = reference.at(0.0).r;
            [r[0], r[1]]
        });
        let pose = Pose {
            x_m: start_xy[0] + self.start.offset_m[0],
            y_m: start_xy[1] + self.start.offset_m[1],
            alpha_rad: self.start.alpha_rad + self.start.offset_alpha_rad,
        };
        let fixed_alpha = (self.controller.kind == ControllerKind::FixedOrientation).then(|| {
            self.controller
                .alpha_ref_rad
                .unwrap_or(self.start.alpha_rad)
        });
        let mut blocked = None;
        let mut plan = None;
        if self.controller.kind == ControllerKind::Planned {
            let grid = corridor_grid(&manip, mode, &reference, &self.corridor_options())?;
            if grid.feasible {
                plan = Some(plan_from_profile(&manip, mode, &reference, &grid)?.0);
            } else {
                let b = grid.bottleneck;
                blocked = Some(crate::StopReason::NoCorridor {
                    s_m: b.s_m,
                    t_s: b.t_s,
                    point_m: [b.x_m, b.y_m],
                    alpha_rad: b.alpha_rad,
                });
            }
        }
        let model = Model::new(manip.clone());
        let mut builder =
            Simulation::builder(model, self.controller_with(plan), reference, mode, pose)
                .theta_dot0(Vector3::from(self.start.theta_dot_rad_s))
                .settings(self.settings())
                .robustness(self.robustness());
        if let Some(a) = fixed_alpha {
            builder = builder.fixed_alpha(a);
        }
        if let Some(stop) = blocked {
            builder = builder.blocked(stop);
        }
        // The start configuration, as the builder finds it: an unreachable start pose is
        // reported before the plant's errors.
        let start = rrr3_geometry::inverse_kinematics(&manip, &pose, mode)?;
        if let Some(plant) = self.plant_manipulator()? {
            if plant_start(&plant, &start, mode).is_none() {
                return Err(range_err(
                    "plant.active_length_error_m",
                    "(these length errors)",
                    "a plant that can be assembled in the working mode at the start angles",
                ));
            }
            builder = builder.plant(Model::new(plant));
        }
        let sim = builder.build()?;
        Ok(sim)
    }
}

/// `WorkingMode` as its text in a scenario file: written `"+-+"`, read by its `FromStr`
/// (so an error names `manipulator.working_mode` and quotes the text).
mod working_mode_text {
    use rrr3_geometry::WorkingMode;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(mode: &WorkingMode, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(mode)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<WorkingMode, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// The paper's scenario as a commented TOML file (what `rrr3 init` writes). Parsing it gives
/// [`Scenario::paper`] exactly (tested).
pub const PAPER_TEMPLATE: &str = include_str!("paper_scenario.toml");

#[cfg(test)]
mod base_tests {
    use super::*;

    #[test]
    fn the_paper_base_is_unchanged_whether_given_or_omitted() {
        let given = Scenario::from_toml(PAPER_TEMPLATE).unwrap();
        let omitted = Scenario::from_toml("").unwrap();
        assert_eq!(given, Scenario::paper());
        assert_eq!(omitted, Scenario::paper());
        assert_eq!(
            Scenario::paper().base_pivots().unwrap(),
            ManipulatorSpec::paper().base_m
        );
    }

    #[test]
    fn base_m_and_base_side_m_together_is_an_error_naming_both() {
        let text =
            "[manipulator]\nbase_m = [[0.0, 0.0], [0.54, 0.0], [0.27, 0.46]]\nbase_side_m = 0.5\n";
        let e = Scenario::from_toml(text).unwrap_err().to_string();
        assert!(
            e.contains("manipulator.base_m") && e.contains("manipulator.base_side_m"),
            "{e}"
        );
        let e = Scenario::paper()
            .with_set("manipulator.base_side_m", toml::Value::Float(0.5))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("manipulator.base_m") && e.contains("manipulator.base_side_m"),
            "{e}"
        );
        let e = Scenario::paper()
            .with_set(
                "manipulator.base_centre_m",
                toml::Value::try_from([0.3, 0.2]).unwrap(),
            )
            .unwrap_err()
            .to_string();
        assert!(e.contains("manipulator.base_centre_m"), "{e}");
        for (text, key) in [
            (
                "[manipulator]\nbase_side_m = -0.5\n",
                "manipulator.base_side_m",
            ),
            (
                "[manipulator]\nbase_side_m = 0.5\n[path]\nkind = \"csv\"\nfile = \"p.csv\"\n",
                "manipulator.base_centre_m",
            ),
        ] {
            let e = Scenario::from_toml(text).unwrap_err().to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
    }

    #[test]
    fn an_equilateral_base_is_centred_where_asked_and_round_trips() {
        let text = "[manipulator]\nbase_side_m = 0.6\nbase_centre_m = [0.25, 0.1]\n";
        let sc = Scenario::from_toml(text).unwrap();
        let b = sc.base_pivots().unwrap();
        let d = |i: usize, j: usize| (b[i][0] - b[j][0]).hypot(b[i][1] - b[j][1]);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            assert!((d(i, j) - 0.6).abs() < 1e-12, "side {i}{j}: {}", d(i, j));
        }
        let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
        assert!((c[0] - 0.25).abs() < 1e-12 && (c[1] - 0.1).abs() < 1e-12);
        // Ordered as the paper's: b1 → b2 along +x, b3 above.
        assert!(b[1][0] > b[0][0] && b[0][1] == b[1][1] && b[2][1] > b[0][1]);
        let again = Scenario::from_toml(&sc.to_toml().unwrap()).unwrap();
        assert_eq!(again, sc);
        assert_eq!(again.manipulator.base_m, None);
        // The default centre: the path's centroid (a line's midpoint).
        let text = "[manipulator]\nbase_side_m = 0.6\n[path]\nkind = \"line\"\nfrom_m = [0.2, 0.1]\nto_m = [0.4, 0.3]\n";
        let b = Scenario::from_toml(text).unwrap().base_pivots().unwrap();
        let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
        assert!(
            (c[0] - 0.3).abs() < 1e-12 && (c[1] - 0.2).abs() < 1e-12,
            "{c:?}"
        );
    }
}
