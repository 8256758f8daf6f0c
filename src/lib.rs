//! # rrr3: the planar 3-RRR parallel manipulator, modelled, simulated and controlled
//!
//! Exact modelling, simulation and control of the planar 3-RRR parallel manipulator, and the
//! reproduction of Nasa & Bandyopadhyay, *Trajectory-tracking control of a planar 3-RRR
//! parallel manipulator with singularity avoidance*. This umbrella crate re-exports the
//! layers, bottom to top; each is also a crate of its own, for a dependent that needs one
//! layer alone:
//!
//! | layer | module | crate | what it does |
//! |---|---|---|---|
//! | geometry | [`geometry`] | [`rrr3-geometry`](https://docs.rs/rrr3-geometry) | mechanism, IK, loop closure, FK (all modes, branch following), S |
//! | velocity | [`velocity`] | [`rrr3-velocity`](https://docs.rs/rrr3-velocity) | Jacobians, J̇ terms, point Jacobians, ∂S/∂θ, ∂P/∂θ |
//! | dynamics | [`dynamics`] | [`rrr3-dynamics`](https://docs.rs/rrr3-dynamics) | M, C·q̇, reduced model, multipliers and joint forces |
//! | control | [`control`] | [`rrr3-control`](https://docs.rs/rrr3-control) | references (paths × time scalings); the paper's control law, two baselines and three laws beyond the paper |
//! | analysis | [`analysis`] | [`rrr3-analysis`](https://docs.rs/rrr3-analysis) | maps of S: the atlas over the workspace, S over (path, α), contours, the orientation corridor |
//! | sim | [`sim`] | [`rrr3-sim`](https://docs.rs/rrr3-sim) | RK4 / Dormand–Prince runner, ZOH control, scenarios, CSV/JSON outputs, sweeps |
//! | design | [`design`] | [`rrr3-design`](https://docs.rs/rrr3-design) | dimensional synthesis: the geometry that widens a task's corridor, Pareto fronts |
//! | plot | `plot` | [`rrr3-plot`](https://docs.rs/rrr3-plot) | run figures (the paper's figs. 2, 4–10), atlas figures, GIF animation; the default feature `plot` (`default-features = false` builds without plotters, png and gif) |
//!
//! The command `rrr3` is the crate `rrr3-cli`. [`reference`](mod@reference) holds the reference
//! problems (the paper's manipulator, start pose and a seeded step) that the tests, examples
//! and benches share.
//!
//! ```
//! let (m, q) = rrr3::reference::paper_start();
//! assert!(rrr3::geometry::closure::loop_residual(&m, &q) < 1e-15);
//! ```
//!
//! The equations, with the paper's equation numbers, are in `docs/model.md` of the
//! repository, the choices where the paper is silent in `docs/conventions.md`, and the
//! comparison with the paper in `docs/reproduction.md`.

// The README's example is compiled and run as a doctest, without putting the README (which is
// written for the repository, with its commands and relative links) into these docs.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

pub use rrr3_analysis as analysis;
pub use rrr3_control as control;
pub use rrr3_design as design;
pub use rrr3_dynamics as dynamics;
pub use rrr3_geometry as geometry;
#[cfg(feature = "plot")]
pub use rrr3_plot as plot;
pub use rrr3_sim as sim;
pub use rrr3_velocity as velocity;

/// Reference problems shared by tests, examples and benches (`docs/model.md` §10).
pub mod reference {
    use rrr3_geometry::{Configuration, Manipulator, Pose, WorkingMode, inverse_kinematics};

    /// The paper's start pose: `(0.23, 0.20, α = 0)` (`docs/model.md` §10).
    pub const PAPER_START_POSE: Pose = Pose {
        x_m: 0.23,
        y_m: 0.20,
        alpha_rad: 0.0,
    };

    /// A seeded active-angle step with components in `±size_rad` (SplitMix64, so no extra
    /// dependency): the Δθ of one simulation step, for benches that must not depend on a
    /// random generator's version.
    pub fn seeded_dtheta(seed: u64, size_rad: f64) -> nalgebra::Vector3<f64> {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        nalgebra::Vector3::new(next(), next(), next()) * size_rad
    }

    /// The paper's manipulator and its start configuration (IK of [`PAPER_START_POSE`] in the
    /// preset working mode `+-+`).
    pub fn paper_start() -> (Manipulator, Configuration) {
        let m = Manipulator::paper();
        // The start pose is reachable in every mode (tested in rrr3-geometry).
        let q = inverse_kinematics(&m, &PAPER_START_POSE, WorkingMode::PAPER)
            .expect("the paper's start pose is reachable");
        (m, q)
    }
}
