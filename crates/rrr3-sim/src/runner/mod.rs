//! The simulation loop: fixed-step RK4 or adaptive Dormand–Prince 5(4) on the state
//! `(θ, θ̇, W)`, with branch-following FK at every stage (`docs/model.md` §9).
//!
//! `W = ∫τ·θ̇ dt` is integrated with the state so that the energy balance `ΔT = W` can be
//! checked to integration accuracy.
//!
//! Both integrators write records on one output grid ([`RunSettings::output_interval_s`]);
//! the summary's aggregates ([`RunStats`]) are accumulated at every step. Written records go
//! to a [`RecordSink`] as the run goes (the CLI streams them to `timeseries.csv`), and
//! [`RunResult::records`] keeps what [`RunOptions::keep`] asks for, so that a run's memory
//! does not grow with its length unless the caller keeps every record.
//!
//! Files: `settings.rs` (what a run is set to), `stop.rs` (why it stopped), `record.rs` (what
//! it writes and keeps), `stage.rs` (one evaluation of the closed loop), `rk4.rs` and
//! `dopri.rs` (the integrators), `sampler.rs` (the zero-order hold both
//! share), `run.rs` (the entry points and the shared loop).

mod dopri;
mod record;
mod rk4;
mod run;
mod sampler;
mod settings;
mod stage;
mod stop;

pub use record::*;
pub use settings::*;
pub use stage::*;
pub use stop::*;

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{SVector, Vector3};
use rrr3_control::{
    ControlError, ControlInput, ControlOutput, Controller, RefPoint, Reference, Side,
};
use rrr3_dynamics::{DynamicsError, Model, StepEval};
use rrr3_geometry::{
    BranchJumpKind, BranchOptions, Configuration, GeometryError, Leg, OrientationIk, Pose,
    PotentialScale, WorkingMode, inverse_kinematics,
};
use rrr3_velocity::{Kinematics, VelocityError};

use crate::robust::{DelayLine, Robustness, plant_start, same_geometry};
use crate::{RunStats, SimError};
use dopri::DopriParams;
use sampler::Sampler;

/// The integrated state `(θ, θ̇, W)`.
pub type State = SVector<f64, 7>;

/// A ready-to-run simulation, made by [`Simulation::builder`] (or [`crate::Scenario::build`]).
///
/// Its parts are read-only (the accessors below): the builder checks them together, so none
/// can be changed alone afterwards.
pub struct Simulation {
    model: Model,
    plant: Option<Model>,
    robustness: Robustness,
    controller: Box<dyn Controller>,
    reference: Reference,
    mode: WorkingMode,
    start: Configuration,
    theta_dot0: Vector3<f64>,
    fixed_alpha: Option<f64>,
    settings: RunSettings,
    blocked: Option<StopReason>,
}

/// The parts of a [`Simulation`] before it is built ([`Simulation::builder`]): the five
/// without a default are the builder's arguments, the rest have the defaults named on their
/// setters.
#[must_use = "a builder does nothing until `build` is called"]
pub struct SimulationBuilder {
    model: Model,
    controller: Box<dyn Controller>,
    reference: Reference,
    mode: WorkingMode,
    start_pose: Pose,
    theta_dot0: Vector3<f64>,
    fixed_alpha: Option<f64>,
    settings: RunSettings,
    plant: Option<Model>,
    robustness: Robustness,
    blocked: Option<StopReason>,
}

impl SimulationBuilder {
    /// The start rates θ̇(0), rad/s (default: at rest).
    pub fn theta_dot0(mut self, theta_dot0: Vector3<f64>) -> Self {
        self.theta_dot0 = theta_dot0;
        self
    }

    /// The orientation the controller holds, radians (then reachability is checked at that
    /// α); default: none (the controller moves α).
    pub fn fixed_alpha(mut self, alpha_rad: f64) -> Self {
        self.fixed_alpha = Some(alpha_rad);
        self
    }

    /// The run's settings (default: [`RunSettings::paper`]), checked by
    /// [`SimulationBuilder::build`].
    pub fn settings(mut self, settings: RunSettings) -> Self {
        self.settings = settings;
        self
    }

    /// A different plant for robustness studies (model mismatch); default: the plant is the
    /// controller's model. If its geometry differs (link-length errors), the plant has its
    /// own FK and loop closure: the records show its true configuration, while the
    /// controller computes from its own FK of the measured θ (`docs/model.md` §9.3).
    pub fn plant(mut self, plant: Model) -> Self {
        self.plant = Some(plant);
        self
    }

    /// Sensors and actuators between the controller and the plant (default: the ideal
    /// loop).
    pub fn robustness(mut self, robustness: Robustness) -> Self {
        self.robustness = robustness;
        self
    }

    /// A stop known before the run starts (the `planned` controller without a corridor):
    /// the run records t = 0 and stops with it. Default: none.
    pub fn blocked(mut self, stop: StopReason) -> Self {
        self.blocked = Some(stop);
        self
    }

    /// The simulation, its start configuration the IK of the start pose in the working mode.
    ///
    /// # Errors
    /// [`SimError::InvalidSettings`] for settings that would not give a finite run
    /// ([`RunSettings::validate`]); [`SimError::Geometry`] with
    /// [`GeometryError::Unreachable`] if the start pose is out of reach.
    pub fn build(self) -> Result<Simulation, SimError> {
        self.settings.validate()?;
        let start = inverse_kinematics(self.model.manipulator(), &self.start_pose, self.mode)?;
        Ok(Simulation {
            model: self.model,
            plant: self.plant,
            robustness: self.robustness,
            controller: self.controller,
            reference: self.reference,
            mode: self.mode,
            start,
            theta_dot0: self.theta_dot0,
            fixed_alpha: self.fixed_alpha,
            settings: self.settings,
            blocked: self.blocked,
        })
    }
}

impl Simulation {
    /// A simulation of `model` under `controller` tracking `reference` in working mode
    /// `mode`, from `start_pose`; the other parts have defaults ([`SimulationBuilder`]).
    pub fn builder(
        model: Model,
        controller: Box<dyn Controller>,
        reference: Reference,
        mode: WorkingMode,
        start_pose: Pose,
    ) -> SimulationBuilder {
        SimulationBuilder {
            model,
            controller,
            reference,
            mode,
            start_pose,
            theta_dot0: Vector3::zeros(),
            fixed_alpha: None,
            settings: RunSettings::paper(),
            plant: None,
            robustness: Robustness::default(),
            blocked: None,
        }
    }

    /// The controller's dynamic model (and the plant's, unless [`Simulation::plant`] is set:
    /// the paper's exact-model assumption).
    #[inline]
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The plant, when it differs from the controller's model ([`SimulationBuilder::plant`]).
    #[inline]
    pub fn plant(&self) -> Option<&Model> {
        self.plant.as_ref()
    }

    /// Sensors and actuators between the controller and the plant.
    #[inline]
    pub fn robustness(&self) -> &Robustness {
        &self.robustness
    }

    /// The control law.
    #[inline]
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }

    /// The reference trajectory.
    #[inline]
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The working mode.
    #[inline]
    pub fn mode(&self) -> WorkingMode {
        self.mode
    }

    /// The start configuration (the IK of the start pose).
    #[inline]
    pub fn start(&self) -> &Configuration {
        &self.start
    }

    /// The start rates θ̇(0), rad/s.
    #[inline]
    pub fn theta_dot0(&self) -> &Vector3<f64> {
        &self.theta_dot0
    }

    /// The orientation the controller holds, if it holds one, radians.
    #[inline]
    pub fn fixed_alpha(&self) -> Option<f64> {
        self.fixed_alpha
    }

    /// The run's settings.
    #[inline]
    pub fn settings(&self) -> &RunSettings {
        &self.settings
    }

    /// The stop known before the run starts, if any ([`SimulationBuilder::blocked`]).
    #[inline]
    pub fn blocked(&self) -> Option<&StopReason> {
        self.blocked.as_ref()
    }
}

/// What an integration counted: accepted steps, rejected steps (adaptive: a step whose
/// error was too large, or one whose stage failed and was retried smaller), and derivative
/// evaluations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct StepCounts {
    accepted: usize,
    rejected: usize,
    evaluations: usize,
}

/// The integration's wall clock. `std::time::Instant::now` panics on
/// wasm32-unknown-unknown, which has no clock in std: without the `wall-clock` feature (on by
/// default; the WebAssembly build leaves it off and times the run in JavaScript) nothing is
/// measured and the time reads NaN.
#[derive(Clone, Copy)]
struct WallClock {
    #[cfg(feature = "wall-clock")]
    start: std::time::Instant,
}

impl WallClock {
    fn start() -> Self {
        Self {
            #[cfg(feature = "wall-clock")]
            start: std::time::Instant::now(),
        }
    }

    fn elapsed_s(&self) -> f64 {
        #[cfg(feature = "wall-clock")]
        let t = self.start.elapsed().as_secs_f64();
        #[cfg(not(feature = "wall-clock"))]
        let t = f64::NAN;
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`StopReason::TAGS`] is every variant's tag, in order. The match has no wildcard, so a
    /// new reason does not compile until it is listed here (and in `TAGS`).
    #[test]
    fn tags_lists_every_reason() {
        let pose = Pose {
            x_m: 0.0,
            y_m: 0.0,
            alpha_rad: 0.0,
        };
        let mode = WorkingMode::PAPER;
        let reasons = [
            StopReason::Completed,
            StopReason::Singularity {
                t_s: 0.0,
                s: 0.0,
                pose,
            },
            StopReason::FkNotConverged {
                t_s: 0.0,
                iterations: 0,
                residual_m: 0.0,
            },
            StopReason::TypeISingularity {
                t_s: 0.0,
                legs: Vec::new(),
                modes_before: mode,
                modes_after: mode,
                pose,
            },
            StopReason::BranchJump {
                t_s: 0.0,
                mode,
                correction_rad: 0.0,
            },
            StopReason::ReferenceOutOfReach {
                t_s: 0.0,
                point_m: [0.0; 2],
            },
            StopReason::TaskSingular { t_s: 0.0, det: 0.0 },
            StopReason::NonFiniteState { t_s: 0.0 },
            StopReason::Failed {
                t_s: 0.0,
                error: ControlError::Dynamics(DynamicsError::NonFiniteInput { what: "theta" }),
            },
            StopReason::StepSizeTooSmall { t_s: 0.0, h_s: 0.0 },
            StopReason::NoCorridor {
                s_m: 0.0,
                t_s: 0.0,
                point_m: [0.0; 2],
                alpha_rad: 0.0,
            },
            StopReason::Interrupted { t_s: 0.0 },
        ];
        for r in &reasons {
            match r {
                StopReason::Completed
                | StopReason::Singularity { .. }
                | StopReason::FkNotConverged { .. }
                | StopReason::TypeISingularity { .. }
                | StopReason::BranchJump { .. }
                | StopReason::ReferenceOutOfReach { .. }
                | StopReason::TaskSingular { .. }
                | StopReason::NonFiniteState { .. }
                | StopReason::Failed { .. }
                | StopReason::StepSizeTooSmall { .. }
                | StopReason::NoCorridor { .. }
                | StopReason::Interrupted { .. } => {}
            }
        }
        let tags: Vec<&str> = reasons.iter().map(StopReason::tag).collect();
        assert_eq!(tags, StopReason::TAGS);
    }
}
