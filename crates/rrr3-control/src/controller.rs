//! Control laws behind one trait (`docs/model.md` §6).

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
use rrr3_dynamics::{Model, StepEval};
use rrr3_geometry::PotentialScale;

use crate::{AlphaPlan, AlphaRef, ControlError, RefPoint};

/// PD gains of the task-space error dynamics `ë + Kv·ė + Kp·e = 0` (eq. 32), with
/// `Kp = kp·I`, `Kv = kv·I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Proportional gain `kp`, 1/s². The paper uses 1000.
    pub kp: f64,
    /// Velocity gain `kv`, 1/s. The paper uses `2√kp` (critical damping), ≈ 63.2.
    pub kv: f64,
}

impl Gains {
    /// The paper's gains: `kp = 1000`, `kv = 2√kp`.
    pub fn paper() -> Self {
        Self::critically_damped(crate::paper::KP)
    }
    /// `kv = 2√kp`.
    pub fn critically_damped(kp: f64) -> Self {
        Self {
            kp,
            kv: 2.0 * kp.sqrt(),
        }
    }
}

/// What a controller sees at one instant.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// The dynamic model (for the manipulator and the task point).
    pub model: &'a Model,
    /// FK, velocity set and reduced model at the current state.
    pub eval: &'a StepEval,
    /// Active rates θ̇, rad/s.
    pub theta_dot: &'a Vector3<f64>,
    /// The reference at this instant.
    pub reference: RefPoint,
    /// The time, seconds (for controllers that follow a plan in time).
    pub t_s: f64,
}

/// A controller's output and its parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// Applied torque τ, N·m.
    pub tau: Vector3<f64>,
    /// The second task's torque τs = k·∂P/∂θ (eq. 39), N·m (zero without avoidance).
    pub tau_s: Vector3<f64>,
    /// The commanded joint acceleration θ̈ (eq. 42), rad/s².
    pub theta_ddot: Vector3<f64>,
    /// Tracking error `e = r1 − r1d`, metres.
    pub error: Vector2<f64>,
    /// Its rate `ė`, m/s.
    pub error_rate: Vector2<f64>,
}

/// A control law: torques from the state and the reference.
pub trait Controller: Send + Sync {
    /// A short name (`paper`, `no-avoidance`, `fixed-orientation`).
    fn name(&self) -> &'static str;
    /// The torque at one instant.
    ///
    /// # Errors
    /// [`ControlError`] when a Jacobian or Mθ cannot be inverted.
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError>;
}

pub(crate) fn tracking_terms(input: &ControlInput<'_>) -> (Vector2<f64>, Vector2<f64>) {
    let pc = input.model.centroid().position(input.eval.vel.kin.trig());
    let e = Vector2::new(pc[0], pc[1]) - input.reference.r;
    let ed = input.eval.vel.j1 * input.theta_dot - input.reference.v;
    (e, ed)
}

/// The tracking task's pieces (eq. 34).
pub(crate) struct Tracking {
    /// `J1`.
    pub(crate) j1: Matrix2x3<f64>,
    /// `J1# = J1ᵀ (J1 J1ᵀ)⁻¹`.
    pub(crate) pinv: nalgebra::Matrix3x2<f64>,
    /// `θ̈t = J1#·h1`.
    pub(crate) acc: Vector3<f64>,
    /// `e`.
    pub(crate) e: Vector2<f64>,
    /// `ė`.
    pub(crate) ed: Vector2<f64>,
}

/// `J1# = J1ᵀ (J1 J1ᵀ)⁻¹` (Moore–Penrose) and `θ̈t = J1#·h1` of eq. 34.
pub(crate) fn tracking_acceleration(
    input: &ControlInput<'_>,
    gains: &Gains,
) -> Result<Tracking, ControlError> {
    let j1 = input.eval.vel.j1;
    let (e, ed) = tracking_terms(input);
    let h1 = input.reference.a - ed * gains.kv - e * gains.kp - input.eval.vel.j1_dot_theta_dot;
    let jjt: Matrix2<f64> = j1 * j1.transpose();
    let det = jjt.determinant();
    let scale = jjt.amax().powi(2);
    let inv = jjt
        .try_inverse()
        .filter(|_| det.abs() > 1e-14 * scale)
        .ok_or(ControlError::TaskSingular {
            det,
            s_value: input.eval.vel.kin.s(),
        })?;
    let pinv = j1.transpose() * inv;
    Ok(Tracking {
        j1,
        pinv,
        acc: pinv * h1,
        e,
        ed,
    })
}

/// The paper's task-priority law with singularity avoidance (eqs. 34, 39, 41, 42) and
/// computed torque: `θ̈ = J1#·h1 + (I − J1#·J1)·Mθ⁻¹(k·∂P/∂θ − Cθ·θ̇)`, `τ = Mθ·θ̈ + Cθ·θ̇`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskPriority {
    /// Tracking gains.
    pub gains: Gains,
    /// Avoidance gain `k`, N·m (the paper: 115, with `P = |det Jηφ|`).
    pub k_nm: f64,
    /// Scale of the potential P.
    pub scale: PotentialScale,
    /// Null-space damping `c`, 1/s (not in the paper; 0 gives the paper's law). The second
    /// task's acceleration becomes `Mθ⁻¹(τs − Cθθ̇) − c·θ̇`, so the self-motion that eq. 42
    /// leaves undamped decays; the tracking task is untouched (it is projected out).
    pub null_damping_per_s: f64,
}

impl TaskPriority {
    /// The paper preset: kp = 1000, kv = 2√kp, k = 115 N·m, `P = |det Jηφ|` (`docs/model.md` §6.2, §4.4).
    pub fn paper() -> Self {
        Self {
            gains: Gains::paper(),
            k_nm: crate::paper::K_NM,
            scale: PotentialScale::DetJEtaPhi,
            null_damping_per_s: 0.0,
        }
    }
}

impl Controller for TaskPriority {
    fn name(&self) -> &'static str {
        "paper"
    }
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError> {
        let tau_s = input.eval.vel.dp_dtheta.transpose() * self.k_nm;
        task_priority(input, &self.gains, tau_s, self.null_damping_per_s)
    }
}

/// Eq. 42 with computed torque for a given second-task torque τs:
/// `θ̈ = J1#·h1 + (I − J1#·J1)·(Mθ⁻¹(τs − Cθ·θ̇) − c·θ̇)`, `τ = Mθ·θ̈ + Cθ·θ̇`.
fn task_priority(
    input: &ControlInput<'_>,
    gains: &Gains,
    tau_s: Vector3<f64>,
    null_damping_per_s: f64,
) -> Result<ControlOutput, ControlError> {
    let Tracking {
        j1,
        pinv,
        acc: acc_t,
        e,
        ed,
    } = tracking_acceleration(input, gains)?;
    let red = &input.eval.reduced;
    let acc_s = red.forward(&tau_s)? - input.theta_dot * null_damping_per_s;
    let null = Matrix3::identity() - pinv * j1;
    let theta_ddot = acc_t + null * acc_s;
    Ok(ControlOutput {
        tau: red.inverse(&theta_ddot),
        tau_s,
        theta_ddot,
        error: e,
        error_rate: ed,
    })
}

/// The paper's task-priority structure (eq. 42) with a logarithmic barrier as the second
/// task's potential: `P = log|det Jηφ|`, whose gradient is `∂P/∂θ = (∂S/∂θ)/S`. It grows
/// without bound as `S → 0`, where the paper's `|det Jηφ|` has a gradient that stays finite.
///
/// The torque is `τs = k·f·(∂S/∂θ)/S` with `f` the factor of the chosen
/// [`PotentialScale`] (`a·r³` for `P = |det Jηφ|`), so that at `|S| = 1` it equals the
/// paper's `k·∂P/∂θ` and the same k means the same thing. Null-space damping is on by
/// default (2 /s in the scenario presets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogBarrier {
    /// Tracking gains.
    pub gains: Gains,
    /// Barrier gain `k`, N·m (at |S| = 1 the same torque as the paper's law at this k).
    pub k_nm: f64,
    /// Scale factor of the gradient (the paper's `|det Jηφ|` scale gives `a·r³`).
    pub scale: PotentialScale,
    /// Null-space damping `c`, 1/s.
    pub null_damping_per_s: f64,
}

impl Controller for LogBarrier {
    fn name(&self) -> &'static str {
        "barrier"
    }
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError> {
        let kin = &input.eval.vel.kin;
        let grad = kin.ds_dtheta() / kin.s();
        let tau_s = grad.transpose() * (self.k_nm * self.scale.factor(input.model.manipulator()));
        task_priority(input, &self.gains, tau_s, self.null_damping_per_s)
    }
}

/// Tracking only, minimum-norm: `θ̈ = J1#·h1`, no null-space term (τs = 0). This is the
/// "without the second task" baseline. (The paper's law with `k = 0` is different: it keeps
/// the null-space term `−(I − J1#J1)·Mθ⁻¹·Cθ·θ̇`; use [`TaskPriority`] with `k_nm = 0`.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimumNorm {
    /// Tracking gains.
    pub gains: Gains,
}

impl Controller for MinimumNorm {
    fn name(&self) -> &'static str {
        "no-avoidance"
    }
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError> {
        let Tracking {
            acc: acc_t, e, ed, ..
        } = tracking_acceleration(input, &self.gains)?;
        Ok(ControlOutput {
            tau: input.eval.reduced.inverse(&acc_t),
            tau_s: Vector3::zeros(),
            theta_ddot: acc_t,
            error: e,
            error_rate: ed,
        })
    }
}

/// Computed-torque tracking of `(x, y, α0)`: the orientation is held, as a user without the
/// redundancy idea would do. Task Jacobian `[J1; ∂α/∂θ]` (3×3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedOrientation {
    /// Gains (the same kp, kv on x, y and α).
    pub gains: Gains,
    /// The held orientation α0, radians.
    pub alpha_ref_rad: f64,
}

impl Controller for FixedOrientation {
    fn name(&self) -> &'static str {
        "fixed-orientation"
    }
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError> {
        orientation_task(
            input,
            &self.gains,
            &AlphaRef {
                alpha_rad: self.alpha_ref_rad,
                ..AlphaRef::default()
            },
        )
    }
}

/// Computed-torque tracking of `(x, y, α_plan(t))` on the full 3×3 task `[J1; Jα]`, with the
/// plan's α̇ and α̈ fed forward: the controller with look-ahead. The plan is data (an
/// [`AlphaPlan`]); where it comes from (the corridor of `rrr3-analysis`) is the caller's
/// business.
///
/// τs is reported as the torque of the orientation task, `Mθ·(θ̈ − J1#·h1)`: the part of the
/// acceleration beyond minimum-norm tracking, which lies in the null space of J1.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Gains (the same kp, kv on x, y and α).
    pub gains: Gains,
    /// The orientation plan α(t).
    pub plan: AlphaPlan,
}

impl Controller for Planned {
    fn name(&self) -> &'static str {
        "planned"
    }
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError> {
        let mut out = orientation_task(input, &self.gains, &self.plan.at(input.t_s))?;
        let t = tracking_acceleration(input, &self.gains)?;
        out.tau_s = input.eval.reduced.m_theta() * (out.theta_ddot - t.acc);
        Ok(out)
    }
}

/// The 3×3 task `[J1; Jα]·θ̈ = h` with `h = (r̈d, α̈ref) − Kv·ė − Kp·e − bias`.
fn orientation_task(
    input: &ControlInput<'_>,
    g: &Gains,
    aref: &AlphaRef,
) -> Result<ControlOutput, ControlError> {
    let vel = &input.eval.vel;
    let (e, ed) = tracking_terms(input);
    let j_alpha = vel.kin.j_phi_theta().row(3);
    let mut j = Matrix3::zeros();
    j.fixed_view_mut::<2, 3>(0, 0).copy_from(&vel.j1);
    j.row_mut(2).copy_from(&j_alpha);
    let ea = input.eval.config.alpha - aref.alpha_rad;
    let ead = (j_alpha * input.theta_dot)[0] - aref.rate_rad_s;
    let bias = Vector3::new(
        vel.j1_dot_theta_dot[0],
        vel.j1_dot_theta_dot[1],
        vel.rates.jdot_q_theta_theta_dot[6],
    );
    let h = Vector3::new(
        input.reference.a[0] - g.kv * ed[0] - g.kp * e[0],
        input.reference.a[1] - g.kv * ed[1] - g.kp * e[1],
        aref.accel_rad_s2 - g.kv * ead - g.kp * ea,
    ) - bias;
    let det = j.determinant();
    let theta_ddot = j
        .lu()
        .solve(&h)
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .ok_or(ControlError::TaskSingular {
            det,
            s_value: vel.kin.s(),
        })?;
    Ok(ControlOutput {
        tau: input.eval.reduced.inverse(&theta_ddot),
        tau_s: Vector3::zeros(),
        theta_ddot,
        error: e,
        error_rate: ed,
    })
}
