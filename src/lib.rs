//! # rrr3: the planar 3-RRR parallel manipulator, modelled, simulated and controlled
//!
//! This umbrella crate re-exports the layers, bottom to top:
//!
//! | layer | crate | what it does |
//! |---|---|---|
//! | geometry | [`geometry`] | mechanism, IK, loop closure, FK (all modes, branch following), S |
//! | velocity | [`velocity`] | Jacobians, J̇ terms, point Jacobians, ∂S/∂θ, ∂P/∂θ |
//! | dynamics | [`dynamics`] | M, C·q̇, reduced model, multipliers and joint forces |
//! | control | [`control`] | references (paths × time scalings) and the three control laws |
//! | analysis | [`analysis`] | maps of S: the atlas over the workspace, S over (path, α), contours |
//! | sim | [`sim`] | RK4 / Dormand–Prince runner, ZOH control, scenarios, CSV/JSON outputs |
//! | plot | [`plot`] | run figures (the paper's figs. 2, 4–10), atlas figures, GIF animation |
//!
//! and [`reference`](mod@reference) holds the reference problems (the paper's manipulator, start pose and
//! circle) that the tests, examples and benches share.
//!
//! ```
//! let (m, q) = rrr3::reference::paper_start();
//! assert!(rrr3::geometry::closure::loop_residual(&m, &q) < 1e-15);
//! ```

pub use rrr3_analysis as analysis;
pub use rrr3_control as control;
pub use rrr3_dynamics as dynamics;
pub use rrr3_geometry as geometry;
pub use rrr3_plot as plot;
pub use rrr3_sim as sim;
pub use rrr3_velocity as velocity;

/// Reference problems shared by tests, examples and benches (SPEC §8).
pub mod reference {
    use rrr3_geometry::{Configuration, Manipulator, Pose, WorkingMode, inverse_kinematics};

    /// The paper's start pose: `(0.23, 0.20, α = 0)` (SPEC §8).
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
