//! One evaluation of the closed loop at a state (a [`Stage`]): FK, the control law (held or
//! continuous, with the robustness options between plant and controller), the reduced
//! dynamics, and the record of it.

use super::*;

/// The closed loop evaluated at one instant: the plant's branch-following FK, velocity set
/// and reduced model, the controller's output and what the actuators applied, and the
/// derivative of the state. Made by [`Simulation::evaluate`] and [`Simulation::step`].
#[derive(Debug, Clone)]
pub struct Stage {
    /// The plant's evaluation (its true configuration).
    pub(super) eval: StepEval,
    /// Everything else: the controller's output, what the actuators applied, the derivative.
    pub(super) parts: StageParts,
}

/// A stage's parts besides the plant's evaluation (which is built where it lives).
#[derive(Debug, Clone)]
pub(super) struct StageParts {
    /// The controller's output being applied (before saturation).
    pub(super) ctrl: ControlOutput,
    /// The controller's latest output (`ctrl` unless the actuators delay it).
    pub(super) cmd: ControlOutput,
    /// Whether the controller ran at this stage (then `cmd` is its output).
    pub(super) fresh: bool,
    /// The applied torque (after saturation) and the clipped joints.
    pub(super) tau: Vector3<f64>,
    pub(super) saturated: [bool; 3],
    /// The controller's own kinematics at its latest evaluation, when it differs from the
    /// plant's (sensor errors or another geometry): the hint of its next FK. Boxed, so that
    /// the ideal loop does not move it around with every stage (at the cost of one
    /// allocation per step when the estimate is apart).
    pub(super) est_kin: Option<Box<Kinematics>>,
    pub(super) deriv: State,
    pub(super) kinetic_energy_j: f64,
}

impl Stage {
    /// A stage to build in: the evaluation is `kin`'s at rest, everything else zero. Its
    /// contents are never read before a stage is built into it.
    pub(super) fn empty(kin: &Kinematics) -> Self {
        Stage {
            eval: StepEval::buffer(kin),
            parts: StageParts {
                ctrl: ControlOutput::default(),
                cmd: ControlOutput::default(),
                fresh: false,
                tau: Vector3::zeros(),
                saturated: [false; 3],
                est_kin: None,
                deriv: State::zeros(),
                kinetic_energy_j: 0.0,
            },
        }
    }

    pub(super) fn hint(&self) -> Hint<'_> {
        Hint {
            plant: &self.eval.vel.kin,
            est: self.parts.est_kin.as_deref(),
        }
    }

    pub(super) fn held(&self) -> Held {
        Held {
            out: self.parts.ctrl,
            cmd: self.parts.cmd,
        }
    }
}

/// Where the branch-following FK of a stage starts: the plant's and the controller's.
#[derive(Clone, Copy)]
pub(super) struct Hint<'a> {
    pub(super) plant: &'a Kinematics,
    pub(super) est: Option<&'a Kinematics>,
}

/// A held (zero-order-hold) output: the one applied, and the controller's latest.
#[derive(Clone, Copy)]
pub(super) struct Held {
    pub(super) out: ControlOutput,
    pub(super) cmd: ControlOutput,
}

/// What drives the plant at a stage.
#[derive(Clone, Copy)]
pub(super) enum Drive<'a> {
    /// Evaluate the controller and apply its output.
    Control,
    /// Apply a held output; the controller does not run.
    Hold(&'a Held),
    /// A control sample with a delay: apply this (older) output, and evaluate the controller
    /// for the delay line.
    Delayed(&'a ControlOutput),
}

impl<'a> Drive<'a> {
    pub(super) fn of(held: Option<&'a Held>) -> Self {
        held.map_or(Drive::Control, Drive::Hold)
    }
}

/// Where a stage's controller takes the reference from.
#[derive(Clone, Copy)]
pub(super) enum Target<'a> {
    /// The reference at the stage's time, from this side of a jump of r̈1d.
    At(Side),
    /// Already known (RK4's k2 and k3 share their time exactly).
    Known(&'a RefPoint),
}

impl Simulation {
    /// Checks, at 400 instants, that the reference can be reached in the working mode:
    /// at the held α for a fixed-orientation controller, at some α otherwise.
    pub fn check_reference(&self) -> Option<StopReason> {
        let m = self.model.manipulator();
        let dur = self.reference.duration_s().min(self.settings.duration_s);
        let n = 400;
        // Orientations tried for a free-α controller: 720 values, scanned outward from the
        // last one that worked (neighbouring path points are usually reachable at the same α).
        const N_ALPHA: usize = 720;
        let alpha_of =
            |j: usize| -std::f64::consts::PI + j as f64 * std::f64::consts::TAU / N_ALPHA as f64;
        let mut last_ok = ((self.start.alpha + std::f64::consts::PI) / std::f64::consts::TAU
            * N_ALPHA as f64)
            .round()
            .rem_euclid(N_ALPHA as f64) as usize;
        // The IK kernel of every orientation tried, built once (vertex offsets per α).
        let held = self
            .fixed_alpha
            .map(|a| OrientationIk::new(m, self.mode, a));
        let scan: Vec<OrientationIk> = if held.is_some() {
            Vec::new()
        } else {
            (0..N_ALPHA)
                .map(|j| OrientationIk::new(m, self.mode, alpha_of(j)))
                .collect()
        };
        for k in 0..=n {
            let t = dur * k as f64 / n as f64;
            let r = self.reference.at(t).r;
            let reachable = |ik: &OrientationIk| ik.trig_at(r[0], r[1]).is_ok();
            let ok = match &held {
                Some(ik) => reachable(ik),
                None => {
                    let found = (0..N_ALPHA).find_map(|d| {
                        let j = (last_ok
                            + if d % 2 == 0 {
                                d / 2
                            } else {
                                N_ALPHA - d.div_ceil(2)
                            })
                            % N_ALPHA;
                        reachable(&scan[j]).then_some(j)
                    });
                    if let Some(j) = found {
                        last_ok = j;
                    }
                    found.is_some()
                }
            };
            if !ok {
                return Some(StopReason::ReferenceOutOfReach {
                    t_s: t,
                    point_m: [r[0], r[1]],
                });
            }
        }
        None
    }

    /// The closed loop at `(t_s, y)`, FK followed from `hint` (a configuration near `y`'s, on
    /// the branch to stay on: the last accepted one), with the controller computing afresh.
    /// The first stage of a run is `evaluate(0.0, &y0, &Kinematics::new(m, &sim.start)?)`.
    ///
    /// # Errors
    /// The [`StopReason`] the run would stop with here.
    pub fn evaluate(&self, t_s: f64, y: &State, hint: &Kinematics) -> Result<Stage, StopReason> {
        self.stage(
            t_s,
            y,
            Hint {
                plant: hint,
                est: None,
            },
            Drive::Control,
        )
    }

    /// One RK4 step of size `dt_s` from `(t_s, y)`, whose evaluation is `start`, exactly as
    /// [`Simulation::run`] takes it under continuous control: three inner stages, a split at
    /// a jump of the reference's acceleration inside the step, and the evaluation at the
    /// step's end, written into `end` (the next step's `start`; the run alternates two
    /// stages, so that no evaluation is moved). Returns the state at the step's end. `end`
    /// may hold any earlier stage; after an error its contents are unspecified. Exposed so
    /// that benchmarks and tests time and check the runner's own step rather than a copy of
    /// it.
    ///
    /// # Errors
    /// The [`StopReason`] the run would stop with in this step.
    pub fn step(
        &self,
        t_s: f64,
        dt_s: f64,
        y: &State,
        start: &Stage,
        end: &mut Stage,
    ) -> Result<State, StopReason> {
        self.rk4_advance(t_s, t_s + dt_s, y, start, None, Drive::Control, false, end)
            .map(|(y1, _)| y1)
    }

    /// The derivative `(θ̇, θ̈, τ·θ̇)` at a stage.
    pub fn derivative_of(stage: &Stage) -> &State {
        &stage.parts.deriv
    }

    /// The derivative only, for inner integrator stages, where nothing else is kept: the
    /// evaluation is built in `scratch`.
    #[inline]
    #[allow(
        clippy::too_many_arguments,
        reason = "internal: one inner stage's inputs"
    )]
    pub(super) fn derivative(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        held: Option<&Held>,
        target: Target<'_>,
        scratch: &mut StepEval,
    ) -> Result<State, StopReason> {
        self.stage_core(t, y, hint, Drive::of(held), true, true, target, scratch)
            .map(|parts| parts.deriv)
    }

    /// A stage, as a new value (the first of a run, and the rare ones off the step pattern).
    #[inline]
    pub(super) fn stage(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        drive: Drive<'_>,
    ) -> Result<Stage, StopReason> {
        // Any value of the type will do as the space to build in: the hint's own evaluation
        // is at hand only as kinematics, so start from an empty stage of it.
        let mut out = Stage::empty(hint.plant);
        self.stage_into(t, y, hint, drive, false, Target::At(Side::Right), &mut out)?;
        Ok(out)
    }

    /// The model the plant's configuration comes from: the plant's own if its geometry
    /// differs from the controller's model, else the controller's (the same FK).
    #[inline]
    pub(super) fn truth_model(&self) -> &Model {
        match &self.plant {
            Some(p) if !same_geometry(p.manipulator(), self.model.manipulator()) => p,
            _ => &self.model,
        }
    }

    /// Whether the controller's view differs from the plant's configuration (sensor errors,
    /// or a plant of another geometry): then it runs its own FK of the measured θ.
    #[inline]
    pub(super) fn estimates_apart(&self) -> bool {
        !self.robustness.sensors.is_exact() || !std::ptr::eq(self.truth_model(), &self.model)
    }

    /// The actuators' delay in control samples (0 under continuous control).
    pub(super) fn delay_samples(&self) -> usize {
        match self.settings.control {
            ControlTiming::Continuous => 0,
            ControlTiming::Sampled { .. } => self.robustness.actuators.delay_samples,
        }
    }

    /// The delay line of a run whose first stage is `first`, if the actuators delay.
    pub(super) fn delay_line(&self, first: &Stage) -> Option<DelayLine> {
        let n = self.delay_samples();
        (n > 0).then(|| DelayLine::new(n, first.parts.cmd))
    }

    /// The controller at one instant: the measurement of the plant's `(θ, θ̇)`, the
    /// controller's own evaluation of it when it differs from the plant's (`est_hint` starts
    /// its FK), and the law. Returns the output and the controller's kinematics (when apart).
    #[allow(
        clippy::too_many_arguments,
        reason = "internal: one controller evaluation's inputs"
    )]
    #[inline(always)]
    pub(super) fn control(
        &self,
        t: f64,
        theta: &Vector3<f64>,
        theta_dot: &Vector3<f64>,
        eval: &StepEval,
        est_hint: Option<&Kinematics>,
        branch: &BranchOptions,
        target: Target<'_>,
    ) -> Result<(ControlOutput, Option<Box<Kinematics>>), StopReason> {
        let est_eval;
        let mut theta_dot_m = *theta_dot;
        let est = if self.estimates_apart() {
            let sample = match self.settings.control {
                ControlTiming::Sampled { rate_hz } => Some((t * rate_hz).round() as u64),
                ControlTiming::Continuous => None,
            };
            let (theta_m, td) = self.robustness.sensors.measure(sample, theta, theta_dot);
            theta_dot_m = td;
            let hint = est_hint.unwrap_or(&eval.vel.kin);
            est_eval = self
                .model
                .evaluate_from(
                    hint,
                    &theta_m,
                    &theta_dot_m,
                    self.settings.potential,
                    branch,
                )
                .map_err(|e| stop_from_dynamics(&e, t, hint.config(), &self.model))?;
            if est_eval.vel.kin.s().abs() < self.settings.s_stop {
                return Err(StopReason::Singularity {
                    t_s: t,
                    s: est_eval.vel.kin.s(),
                    pose: rrr3_geometry::closure::pose_of(
                        self.model.manipulator(),
                        &est_eval.config,
                    ),
                });
            }
            Some(&est_eval)
        } else {
            None
        };
        let input = ControlInput {
            model: &self.model,
            eval: est.unwrap_or(eval),
            theta_dot: &theta_dot_m,
            reference: match target {
                Target::At(side) => self.reference.at_side(t, side),
                Target::Known(r) => *r,
            },
            t_s: t,
        };
        let out = self.controller.compute(&input).map_err(|e| match e {
            ControlError::TaskSingular { det, .. } => StopReason::TaskSingular { t_s: t, det },
            ControlError::Dynamics(d) => stop_from_dynamics(&d, t, &input.eval.config, &self.model),
            error => StopReason::Failed { t_s: t, error },
        })?;
        Ok((out, est.map(|e| Box::new(e.vel.kin.clone()))))
    }

    /// A stage built in `out`; `incremental_trig` lets its FK rotate the hint's cosines and
    /// sines instead of calling `sin_cos` (if [`RunSettings::branch`] allows it); `target`
    /// is where its controller takes the reference from.
    #[allow(clippy::too_many_arguments, reason = "internal: one stage's inputs")]
    #[inline(always)]
    pub(super) fn stage_into(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        drive: Drive<'_>,
        incremental_trig: bool,
        target: Target<'_>,
        out: &mut Stage,
    ) -> Result<(), StopReason> {
        let parts = self.stage_core(
            t,
            y,
            hint,
            drive,
            false,
            incremental_trig,
            target,
            &mut out.eval,
        )?;
        out.parts = parts;
        Ok(())
    }

    /// The plant's part of a stage: `(θ, θ̇)` of the state, the plant's evaluation there
    /// (branch-following FK from `hint.plant`, built in `eval`) and the singularity check.
    /// Returns `(θ, θ̇)` and the FK options the stage used (the controller's FK uses them
    /// too).
    #[inline(always)]
    fn plant_into(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        incremental_trig: bool,
        eval: &mut StepEval,
    ) -> Result<(Vector3<f64>, Vector3<f64>, BranchOptions), StopReason> {
        if !y.iter().all(|v| v.is_finite()) {
            return Err(StopReason::NonFiniteState { t_s: t });
        }
        let theta = Vector3::new(y[0], y[1], y[2]);
        let theta_dot = Vector3::new(y[3], y[4], y[5]);
        let mut branch = self.settings.branch;
        branch.incremental_trig &= incremental_trig;
        let truth = self.truth_model();
        truth
            .evaluate_from_into(
                hint.plant,
                &theta,
                &theta_dot,
                self.settings.potential,
                &branch,
                eval,
            )
            .map_err(|e| stop_from_dynamics(&e, t, hint.plant.config(), truth))?;
        if eval.vel.kin.s().abs() < self.settings.s_stop {
            return Err(StopReason::Singularity {
                t_s: t,
                s: eval.vel.kin.s(),
                pose: rrr3_geometry::closure::pose_of(truth.manipulator(), &eval.config),
            });
        }
        Ok((theta, theta_dot, branch))
    }

    /// The body of a stage: the plant's evaluation, built in `eval`, and the rest of the
    /// stage's parts; `inner` marks an integrator's inner stage (discarded after its
    /// derivative: it needs no hint for a next FK, nor its kinetic energy).
    #[allow(clippy::too_many_arguments, reason = "internal: one stage's inputs")]
    #[inline(always)]
    pub(super) fn stage_core(
        &self,
        t: f64,
        y: &State,
        hint: Hint<'_>,
        drive: Drive<'_>,
        inner: bool,
        incremental_trig: bool,
        target: Target<'_>,
        eval: &mut StepEval,
    ) -> Result<StageParts, StopReason> {
        let (theta, theta_dot, branch) = self.plant_into(t, y, hint, incremental_trig, eval)?;
        let eval = &*eval;
        let truth = self.truth_model();
        let (ctrl, cmd, fresh, est_kin) = match drive {
            Drive::Hold(h) => (
                h.out,
                h.cmd,
                false,
                hint.est.filter(|_| !inner).map(|k| Box::new(k.clone())),
            ),
            Drive::Control | Drive::Delayed(_) => {
                let (out, k) =
                    self.control(t, &theta, &theta_dot, eval, hint.est, &branch, target)?;
                let applied = match drive {
                    Drive::Delayed(d) => *d,
                    _ => out,
                };
                (applied, out, true, k)
            }
        };
        let (tau, saturated) = self.robustness.actuators.saturate(&ctrl.tau);
        let own_reduced;
        let plant_reduced = match &self.plant {
            Some(p) if std::ptr::eq(truth, &self.model) => {
                own_reduced = p.reduced(&eval.vel.kin, &eval.vel.rates);
                &own_reduced
            }
            _ => &eval.reduced,
        };
        let acc = plant_reduced
            .forward(&tau)
            .map_err(|e| stop_from_dynamics(&e, t, &eval.config, truth))?;
        let power = tau.dot(&theta_dot);
        let deriv = State::from_column_slice(&[
            theta_dot[0],
            theta_dot[1],
            theta_dot[2],
            acc[0],
            acc[1],
            acc[2],
            power,
        ]);
        if !deriv.iter().all(|v| v.is_finite()) {
            return Err(StopReason::NonFiniteState { t_s: t });
        }
        let kinetic_energy_j = if inner {
            0.0
        } else {
            plant_reduced.kinetic_energy(&theta_dot)
        };
        Ok(StageParts {
            ctrl,
            cmd,
            fresh,
            tau,
            saturated,
            est_kin,
            deriv,
            kinetic_energy_j,
        })
    }

    pub(super) fn record(&self, t: f64, y: &State, st: &Stage) -> Record {
        let truth = self.truth_model();
        let m = truth.manipulator();
        let kin = &st.eval.vel.kin;
        let pc = truth.centroid().position(kin.trig());
        let rp = self.reference.at(t);
        let theta_dot = Vector3::new(y[3], y[4], y[5]);
        Record {
            t_s: t,
            config: st.eval.config,
            theta_dot,
            position_m: pc,
            reference_m: [rp.r[0], rp.r[1]],
            error_m: [pc[0] - rp.r[0], pc[1] - rp.r[1]],
            s: kin.s(),
            det_j_eta_phi: -m.det_scale() * kin.s(),
            tau: st.parts.tau,
            tau_s: st.parts.ctrl.tau_s,
            tau_cmd: st.parts.cmd.tau,
            saturated: st.parts.saturated,
            error_est_m: [st.parts.cmd.error[0], st.parts.cmd.error[1]],
            loop_residual_m: rrr3_geometry::closure::eta(m, kin.trig()).amax(),
            kinetic_energy_j: st.parts.kinetic_energy_j,
            work_j: y[6],
        }
    }

    pub(super) fn initial_state(&self) -> State {
        let q = &self.start;
        State::from_column_slice(&[
            q.theta[0],
            q.theta[1],
            q.theta[2],
            self.theta_dot0[0],
            self.theta_dot0[1],
            self.theta_dot0[2],
            0.0,
        ])
    }
}
