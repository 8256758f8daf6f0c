//! The bench cases shared by the criterion benches and `benches/instructions.rs` (which counts
//! their instructions under callgrind): one setup per case, so that the wall-time and the
//! instruction figures of benches/README.md measure the same call on the same input.
#![allow(
    dead_code,
    reason = "each bench target uses the cases of its own group"
)]

use std::hint::black_box;
use std::path::Path;

use nalgebra::Vector3;
use rrr3::dynamics::{Model, StepEval};
use rrr3::geometry::{
    BranchOptions, Configuration, Manipulator, PotentialScale, follow_branch,
    forward_kinematics_all,
};
use rrr3::sim::{
    Grid, GridAxis, Integrator, RunResult, Scenario, Shard, Simulation, Stage, State, StopReason,
    run_grid,
};
use rrr3::velocity::{Kinematics, PointChain, VelocitySet};

/// Active rates of the velocity and dynamics cases, rad/s.
pub const THETA_DOT: [f64; 3] = [0.3, -0.2, 0.5];
/// Seed of the branch-following step's Δθ (geometry group).
pub const FK_SEED: u64 = 0x4B1_5EED;
/// Seed of the step's Δθ (step group).
pub const STEP_SEED: u64 = 0x3_5EED;
/// Size of a step's Δθ per component, rad (1e-4 s at ~1 rad/s).
pub const DTHETA_RAD: f64 = 1e-4;
/// Torque of the dynamics cases, N·m.
pub const TAU: [f64; 3] = [0.1, 0.0, -0.1];
/// Time of the paper run at which the closed-loop step is measured, seconds.
pub const STEP_AT_S: f64 = 0.5;

/// `geometry/fk_branch_follow` and `geometry/fk_all_modes`: the paper's start configuration
/// and a seeded step from it.
pub struct Geometry {
    pub m: Manipulator,
    pub q: Configuration,
    pub theta: Vector3<f64>,
    pub opts: BranchOptions,
}

impl Geometry {
    pub fn new() -> Self {
        let (m, q) = rrr3::reference::paper_start();
        let theta = q.theta + rrr3::reference::seeded_dtheta(FK_SEED, DTHETA_RAD);
        let opts = BranchOptions::default();
        let (_, info) = follow_branch(&m, &q, &theta, &opts).expect("a 1e-4 rad step follows");
        assert_eq!(info.halvings, 0, "the measured step does not halve");
        let (sols, _) = forward_kinematics_all(&m, &q.theta).expect("FK at the start θ");
        assert_eq!(sols.len(), 2, "two assembly modes at the start");
        Self { m, q, theta, opts }
    }

    #[inline]
    pub fn fk_branch_follow(&self) -> Configuration {
        follow_branch(
            black_box(&self.m),
            black_box(&self.q),
            black_box(&self.theta),
            black_box(&self.opts),
        )
        .expect("a regular step")
        .0
    }

    #[inline]
    pub fn fk_all_modes(&self) -> usize {
        forward_kinematics_all(black_box(&self.m), black_box(&self.q.theta))
            .expect("FK at the start θ")
            .0
            .len()
    }
}

/// `velocity/velocity_all`: the velocity set at the start configuration.
pub struct Velocity {
    pub m: Manipulator,
    pub q: Configuration,
    pub centroid: PointChain,
    pub theta_dot: Vector3<f64>,
}

impl Velocity {
    pub fn new() -> Self {
        let (m, q) = rrr3::reference::paper_start();
        let centroid = PointChain::centroid(&m);
        Self {
            m,
            q,
            centroid,
            theta_dot: Vector3::from(THETA_DOT),
        }
    }

    #[inline]
    pub fn velocity_all(&self) -> VelocitySet {
        VelocitySet::new(
            black_box(&self.m),
            black_box(&self.centroid),
            black_box(&self.q),
            black_box(&self.theta_dot),
            black_box(PotentialScale::DetJEtaPhi),
        )
        .expect("the start is regular")
    }
}

/// `step/step_fk_dynamics` and `step/step_fk_dynamics_from`: the per-step hot path without
/// the control law, from the start configuration to θ + Δθ.
pub struct Step {
    pub model: Model,
    pub q0: Configuration,
    pub kin0: Kinematics,
    pub theta: Vector3<f64>,
    pub theta_dot: Vector3<f64>,
    pub tau: Vector3<f64>,
    pub opts: BranchOptions,
    pub scale: PotentialScale,
    /// Where `step_fk_dynamics_from` builds its evaluation.
    pub out: StepEval,
}

impl Step {
    pub fn new() -> Self {
        let (m, q0) = rrr3::reference::paper_start();
        let model = Model::new(m);
        let kin0 = Kinematics::new(model.manipulator(), &q0).expect("regular start");
        let theta_dot = Vector3::from(THETA_DOT);
        let opts = BranchOptions::default();
        let scale = PotentialScale::default();
        let out = model
            .evaluate_from(&kin0, &q0.theta, &theta_dot, scale, &opts)
            .expect("the start is regular");
        let mut s = Self {
            theta: q0.theta + rrr3::reference::seeded_dtheta(STEP_SEED, DTHETA_RAD),
            model,
            q0,
            kin0,
            theta_dot,
            tau: Vector3::from(TAU),
            opts,
            scale,
            out,
        };
        // The step must succeed (an error would be measured as a fast no-op).
        s.step_fk_dynamics();
        s.step_fk_dynamics_from();
        s
    }

    #[inline]
    pub fn step_fk_dynamics(&self) -> Vector3<f64> {
        let ev = self
            .model
            .evaluate(
                black_box(&self.q0),
                black_box(&self.theta),
                black_box(&self.theta_dot),
                self.scale,
                &self.opts,
            )
            .expect("regular step");
        ev.reduced
            .forward(black_box(&self.tau))
            .expect("regular step")
    }

    /// The runner's call: [`Model::evaluate_from_into`], building the evaluation in place.
    #[inline]
    pub fn step_fk_dynamics_from(&mut self) -> Vector3<f64> {
        self.model
            .evaluate_from_into(
                black_box(&self.kin0),
                black_box(&self.theta),
                black_box(&self.theta_dot),
                self.scale,
                &self.opts,
                black_box(&mut self.out),
            )
            .expect("regular step");
        self.out
            .reduced
            .forward(black_box(&self.tau))
            .expect("regular step")
    }
}

/// The state `(θ, θ̇, W)` of a record.
pub fn state_of(theta: &Vector3<f64>, theta_dot: &Vector3<f64>, work_j: f64) -> State {
    State::from_column_slice(&[
        theta[0],
        theta[1],
        theta[2],
        theta_dot[0],
        theta_dot[1],
        theta_dot[2],
        work_j,
    ])
}

/// `sim/closed_loop_step_rk4` and `sim/paper_scenario`: the paper's scenario, built once, and
/// its state at [`STEP_AT_S`].
pub struct ClosedLoop {
    pub sim: Simulation,
    pub dt_s: f64,
    pub t_s: f64,
    pub y: State,
    pub start: Stage,
    /// Where each call builds the step's end (the runner alternates two stages).
    pub end: Stage,
}

impl ClosedLoop {
    pub fn new() -> Self {
        let sc = Scenario::paper();
        let sim = sc
            .build(Path::new("."))
            .expect("the paper's scenario builds");
        let Integrator::Rk4 { dt_s } = sim.settings().integrator else {
            panic!("the paper's scenario integrates with RK4");
        };
        // `Simulation::step` is the run's own step bit for bit: tests/sim.rs
        // (`the_public_step_is_the_runs_step_bit_for_bit`) checks it under `cargo test`.
        // The state at STEP_AT_S of the paper's run.
        let mut part = sc.clone();
        part.run.duration_s = STEP_AT_S;
        let run = part.build(Path::new(".")).expect("builds").run();
        assert_eq!(run.stop, StopReason::Completed);
        let last = run.records.last().expect("records");
        let y = state_of(&last.config.theta, &last.theta_dot, last.work_j);
        let q = Kinematics::new(sim.model().manipulator(), &last.config).expect("regular");
        let start = sim.evaluate(last.t_s, &y, &q).expect("regular");
        Self {
            sim,
            dt_s,
            t_s: last.t_s,
            y,
            end: start.clone(),
            start,
        }
    }

    #[inline]
    pub fn closed_loop_step_rk4(&mut self) -> State {
        self.sim
            .step(
                black_box(self.t_s),
                self.dt_s,
                black_box(&self.y),
                black_box(&self.start),
                black_box(&mut self.end),
            )
            .expect("a regular step")
    }

    #[inline]
    pub fn paper_scenario(&self) -> RunResult {
        let r = black_box(&self.sim).run();
        assert_eq!(r.stop, StopReason::Completed);
        r
    }
}

/// `sim/sweep_100`: issue 13's sweep target, `run_grid` of the paper's scenario over
/// `controller.k_nm` = 0, 10, …, 990 at `integrator.dt_s` = 1e-3 s, on all cores, no files.
pub struct Sweep {
    pub base: Scenario,
    pub grid: Grid,
}

impl Sweep {
    pub fn new() -> Self {
        let k: Vec<f64> = (0..100).map(|i| 10.0 * i as f64).collect();
        let grid = Grid::new(vec![
            GridAxis::floats("controller.k_nm", &k),
            GridAxis::floats("integrator.dt_s", &[1e-3]),
        ])
        .expect("a valid grid");
        Self {
            base: Scenario::paper(),
            grid,
        }
    }

    /// Sets the keys through the scenario parser, builds the 100 simulations and runs them,
    /// threads taking the next run as they finish one.
    #[inline]
    pub fn sweep_100(&self) -> usize {
        let rows = run_grid(
            black_box(&self.base),
            Path::new("."),
            black_box(&self.grid),
            Shard::ALL,
            0,
        )
        .expect("runs");
        assert_eq!(rows.len(), 100);
        rows.len()
    }
}

/// `analysis/corridor_*`: the orientation corridor of the paper's circle at ρ = 2/R
/// (28.6 rad/m) and the default grid (400 path samples, cells of at most 0.5°).
pub struct CorridorCase {
    pub manipulator: rrr3::geometry::Manipulator,
    pub reference: rrr3::control::Reference,
    pub opts: rrr3::analysis::CorridorOptions,
}

impl CorridorCase {
    pub fn new() -> Self {
        let mut opts = rrr3::analysis::CorridorOptions::new(0.0);
        opts.max_turn_rad_per_m = 2.0 / 0.07;
        Self {
            manipulator: rrr3::geometry::Manipulator::paper(),
            reference: rrr3::control::Reference::paper_circle(),
            opts,
        }
    }

    /// One solve with its profile (`corridor_grid`).
    #[inline]
    pub fn corridor_paper(&self) -> f64 {
        rrr3::analysis::corridor_grid(
            black_box(&self.manipulator),
            rrr3::geometry::WorkingMode::PAPER,
            black_box(&self.reference),
            black_box(&self.opts),
        )
        .expect("valid options")
        .margin
    }

    /// The solve and its check on the finer grid (`corridor`, what `rrr3 corridor` runs).
    #[inline]
    pub fn corridor_paper_checked(&self) -> f64 {
        rrr3::analysis::corridor(
            black_box(&self.manipulator),
            rrr3::geometry::WorkingMode::PAPER,
            black_box(&self.reference),
            black_box(&self.opts),
        )
        .expect("valid options")
        .margin_fine
    }

    /// The margin alone (`corridor_margin`: the value pass, no profile), what a design
    /// study asks thousands of times.
    #[inline]
    pub fn corridor_margin_paper(&self) -> f64 {
        rrr3::analysis::corridor_margin(
            black_box(&self.manipulator),
            rrr3::geometry::WorkingMode::PAPER,
            black_box(&self.reference),
            black_box(&self.opts),
        )
        .expect("valid options")
    }
}
