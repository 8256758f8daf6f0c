//! The controllers beyond the paper: the servo imposes its α̈ exactly without touching the
//! tracking task, the log barrier's gradient is the derivative of log|det Jηφ|, the planned
//! controller follows its plan and says `no_corridor` where there is none, and their TOML
//! round-trips.

use std::path::Path;

use nalgebra::{Vector2, Vector3};
use rrr3::control::{
    AlphaPlan, ControlInput, Controller, Gains, LogBarrier, Planned, RefPoint, Servo, nearest_ridge,
};
use rrr3::dynamics::Model;
use rrr3::geometry::{
    BranchOptions, Configuration, Manipulator, Pose, PotentialScale, WorkingMode, closure,
    follow_branch, inverse_kinematics,
};
use rrr3::sim::{ControllerKind, Scenario};

/// States near the paper's start: the start pose turned by `dalpha` and moved by `dxy`, with
/// seeded rates.
fn states() -> Vec<(Configuration, Vector3<f64>)> {
    let m = Manipulator::paper();
    let mut out = Vec::new();
    for k in 0..12 {
        let f = k as f64;
        let pose = Pose {
            x_m: 0.23 + 0.01 * (0.7 * f).sin(),
            y_m: 0.20 + 0.01 * (1.3 * f).cos(),
            alpha_rad: 0.3 * (0.9 * f).sin(),
        };
        let q = inverse_kinematics(&m, &pose, WorkingMode::PAPER).unwrap();
        out.push((q, rrr3::reference::seeded_dtheta(k as u64 + 1, 0.8)));
    }
    out
}

/// FK, velocity set and reduced model at a state (its own start as the FK predictor).
fn evaluated(model: &Model, q: &Configuration, td: &Vector3<f64>) -> rrr3::dynamics::StepEval {
    model
        .evaluate(
            q,
            &q.theta,
            td,
            PotentialScale::DetJEtaPhi,
            &BranchOptions::default(),
        )
        .expect("a regular state")
}

/// The controller's view of state `k` of [`states`] at time `t_s`.
fn input<'a>(
    model: &'a Model,
    eval: &'a rrr3::dynamics::StepEval,
    td: &'a Vector3<f64>,
    k: usize,
    t_s: f64,
) -> ControlInput<'a> {
    ControlInput {
        model,
        eval,
        theta_dot: td,
        reference: reference_point(k),
        t_s,
    }
}

fn reference_point(k: usize) -> RefPoint {
    let f = k as f64;
    RefPoint {
        r: Vector2::new(0.231 + 0.002 * f.sin(), 0.199),
        v: Vector2::new(0.05 * f.cos(), -0.03),
        a: Vector2::new(0.4, -0.2 * f),
    }
}

#[test]
fn servo_imposes_its_alpha_acceleration_exactly_and_leaves_tracking_untouched() {
    let model = Model::paper();
    let m = model.manipulator().clone();
    let servo = Servo {
        gains: Gains::paper(),
        k_nm: 115.0,
        alpha_rate_max_rad_s: 5.0,
        scan_points: 720,
    };
    for (k, (q, td)) in states().into_iter().enumerate() {
        let eval = evaluated(&model, &q, &td);
        let input = input(&model, &eval, &td, k, 0.0);
        let out = servo.compute(&input).unwrap();
        let vel = &eval.vel;
        // The achieved α̈ = Jα·θ̈ + [J̇qθ·θ̇]α against the command, rebuilt here from the law.
        let j_alpha = vel.kin.j_phi_theta().row(3);
        let alpha_ddot = (j_alpha * out.theta_ddot)[0] + vel.rates.jdot_q_theta_theta_dot[6];
        let alpha_dot = (j_alpha * td)[0];
        let pc = model.centroid().position(vel.kin.trig());
        let ridge = nearest_ridge(
            &m,
            WorkingMode::PAPER,
            pc,
            q.alpha,
            vel.kin.s().signum(),
            720,
        )
        .unwrap();
        let rate_cmd =
            (servo.ka() * rrr3::geometry::wrap_angle(ridge.alpha_rad - q.alpha)).clamp(-5.0, 5.0);
        let cmd = servo.kd() * (rate_cmd - alpha_dot);
        // Rounding of a 3×3 solve scaled by |θ̈|: far below 1e-9.
        assert!(
            (alpha_ddot - cmd).abs() <= 1e-9,
            "state {k}: {alpha_ddot} vs {cmd}"
        );
        // The tracking task: J1·θ̈ = h1 (eq. 34), as the minimum-norm law gets it.
        let (e, ed) = {
            let e = Vector2::new(pc[0], pc[1]) - input.reference.r;
            (e, vel.j1 * td - input.reference.v)
        };
        let g = Gains::paper();
        let h1 = input.reference.a - ed * g.kv - e * g.kp - vel.j1_dot_theta_dot;
        let got = vel.j1 * out.theta_ddot;
        assert!((got - h1).norm() <= 1e-9 * h1.norm().max(1.0), "state {k}");
        // The orientation torque lies along Mθ·n with J1·n = 0.
        let n = eval.reduced.m_theta().try_inverse().unwrap() * out.tau_s;
        assert!((vel.j1 * n).norm() <= 1e-12 * n.norm().max(1e-300) * vel.j1.norm());
        // τ = Mθ·θ̈ + Cθ·θ̇.
        let tau = eval.reduced.inverse(&out.theta_ddot);
        assert!((tau - out.tau).norm() <= 1e-12 * tau.norm());
    }
}

#[test]
fn servo_at_k_zero_freezes_the_orientation() {
    let model = Model::paper();
    let servo = Servo {
        gains: Gains::paper(),
        k_nm: 0.0,
        alpha_rate_max_rad_s: 5.0,
        scan_points: 720,
    };
    for (k, (q, td)) in states().into_iter().enumerate() {
        let eval = evaluated(&model, &q, &td);
        let out = servo.compute(&input(&model, &eval, &td, k, 0.0)).unwrap();
        let vel = &eval.vel;
        let a = (vel.kin.j_phi_theta().row(3) * out.theta_ddot)[0]
            + vel.rates.jdot_q_theta_theta_dot[6];
        assert!(a.abs() <= 1e-9, "state {k}: α̈ = {a}");
    }
}

#[test]
fn nearest_ridge_is_a_local_maximum_of_abs_s_on_the_fibre() {
    let m = Manipulator::paper();
    let s_at = |x: f64, y: f64, a: f64| {
        inverse_kinematics(
            &m,
            &Pose {
                x_m: x,
                y_m: y,
                alpha_rad: a,
            },
            WorkingMode::PAPER,
        )
        .map(|q| closure::singularity_s(&rrr3::geometry::Trig::new(&q)))
        .ok()
    };
    for (k, (q, _)) in states().into_iter().enumerate() {
        let pc = closure::centroid(&m, &rrr3::geometry::Trig::new(&q));
        let s0 = s_at(pc[0], pc[1], q.alpha).unwrap();
        let r = nearest_ridge(&m, WorkingMode::PAPER, pc, q.alpha, s0.signum(), 720).unwrap();
        let at = |a: f64| s_at(pc[0], pc[1], a).map_or(0.0, f64::abs);
        let peak = at(r.alpha_rad);
        // Uphill from the start and a maximum within half a grid step either side.
        assert!(peak >= s0.abs() - 1e-12, "state {k}");
        let h = std::f64::consts::TAU / 720.0;
        assert!(
            peak >= at(r.alpha_rad + h) - 1e-9 && peak >= at(r.alpha_rad - h) - 1e-9,
            "state {k}"
        );
        // |S| increases monotonically on the way (no valley crossed), on the walk's grid.
        let steps = r.steps.unsigned_abs() as usize;
        let dir = r.steps.signum() as f64;
        for j in 0..steps {
            let a = at(q.alpha + dir * h * j as f64);
            let b = at(q.alpha + dir * h * (j + 1) as f64);
            assert!(b > a, "state {k}, step {j}");
        }
    }
}

#[test]
fn log_barrier_torque_is_the_gradient_of_log_det_by_finite_differences() {
    let model = Model::paper();
    let m = model.manipulator().clone();
    let k_nm = 7.0;
    let barrier = LogBarrier {
        gains: Gains::paper(),
        k_nm,
        scale: PotentialScale::DetJEtaPhi,
        null_damping_per_s: 0.0,
    };
    let opts = BranchOptions::default();
    for (k, (q, td)) in states().into_iter().enumerate() {
        let eval = evaluated(&model, &q, &td);
        let out = barrier.compute(&input(&model, &eval, &td, k, 0.0)).unwrap();
        let grad = out.tau_s / (k_nm * m.det_scale());
        // log|det Jηφ| along the constraint manifold, by central differences in θ.
        let logdet = |theta: &Vector3<f64>| {
            let (qq, _) = follow_branch(&m, &q, theta, &opts).unwrap();
            let t = rrr3::geometry::Trig::new(&qq);
            (m.det_scale() * closure::singularity_s(&t)).abs().ln()
        };
        let h = 1e-5;
        for i in 0..3 {
            let mut tp = q.theta;
            let mut tm = q.theta;
            tp[i] += h;
            tm[i] -= h;
            let fd = (logdet(&tp) - logdet(&tm)) / (2.0 * h);
            // truncation O(h²·P''') plus rounding O(ε·|P|/h) with FK solved to 1e-13
            assert!(
                (grad[i] - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                "state {k}, θ{}: {} vs {fd}",
                i + 1,
                grad[i]
            );
        }
    }
}

#[test]
fn planned_follows_its_plan_on_the_full_task() {
    let model = Model::paper();
    let times: Vec<f64> = (0..20).map(|i| 0.1 * i as f64).collect();
    let alphas: Vec<f64> = times.iter().map(|t| 0.3 * (2.0 * t).sin()).collect();
    let plan = AlphaPlan::new(&times, &alphas).unwrap();
    let ctl = Planned {
        gains: Gains::paper(),
        plan: plan.clone(),
    };
    for (k, (q, td)) in states().into_iter().enumerate() {
        let eval = evaluated(&model, &q, &td);
        let t = 0.137 * k as f64;
        let out = ctl.compute(&input(&model, &eval, &td, k, t)).unwrap();
        let vel = &eval.vel;
        let j_alpha = vel.kin.j_phi_theta().row(3);
        let a = plan.at(t);
        let g = Gains::paper();
        let want = a.accel_rad_s2
            - g.kv * ((j_alpha * td)[0] - a.rate_rad_s)
            - g.kp * (q.alpha - a.alpha_rad);
        let got = (j_alpha * out.theta_ddot)[0] + vel.rates.jdot_q_theta_theta_dot[6];
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "state {k}"
        );
    }
}

#[test]
fn each_new_controller_completes_the_paper_circle_from_the_scenario() {
    for (kind, min_s) in [
        (ControllerKind::Servo, 0.62),
        (ControllerKind::Barrier, 0.05),
        (ControllerKind::Planned, 0.57),
    ] {
        let mut sc = Scenario::paper();
        sc.controller.kind = kind;
        sc.integrator.dt_s = 2e-4;
        let run = sc.build(Path::new(".")).unwrap().run();
        assert_eq!(run.stop, rrr3::sim::StopReason::Completed, "{kind:?}");
        let s = run
            .records
            .iter()
            .map(|r| r.s.abs())
            .fold(f64::INFINITY, f64::min);
        assert!(s >= min_s, "{kind:?}: min |S| = {s}");
    }
}

#[test]
fn planned_on_an_infeasible_path_stops_with_no_corridor_at_t0() {
    let text = r#"
[path]
kind = "line"
from_m = [0.23, 0.20]
to_m = [0.23, 0.90]
[controller]
kind = "planned"
"#;
    let sc = Scenario::from_toml(text).unwrap();
    let run = sc.build(Path::new(".")).unwrap().run();
    assert_eq!(run.stop.tag(), "no_corridor");
    assert_eq!(run.records.len(), 1);
    assert_eq!(run.records[0].t_s, 0.0);
    match run.stop {
        rrr3::sim::StopReason::NoCorridor { s_m, point_m, .. } => {
            assert!(s_m > 0.0 && s_m < 0.7);
            assert!((point_m[0] - 0.23).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn new_controller_keys_round_trip_and_bad_values_name_the_key() {
    for kind in ["servo", "barrier", "planned"] {
        let text = format!(
            "[controller]\nkind = \"{kind}\"\nk_nm = 150.0\nnull_damping_per_s = 3.0\nalpha_rate_max_rad_s = 4.0\nscan_points = 360\n[corridor]\nmax_turn_rad_per_m = 20.0\nalpha_range_rad = [-2.0, 2.0]\npath_samples = 300\nalpha_samples = 540\n"
        );
        let sc = Scenario::from_toml(&text).unwrap();
        assert_eq!(sc.controller.kind.as_str(), kind);
        let back = Scenario::from_toml(&sc.to_toml().unwrap()).unwrap();
        assert_eq!(back, sc);
    }
    for (text, key) in [
        (
            "[controller]\nkind = \"servo\"\nalpha_rate_max_rad_s = -1.0\n",
            "controller.alpha_rate_max_rad_s",
        ),
        (
            "[controller]\nkind = \"servo\"\nscan_points = 3\n",
            "controller.scan_points",
        ),
        (
            "[controller]\nkind = \"barrier\"\nnull_damping_per_s = -2.0\n",
            "controller.null_damping_per_s",
        ),
        ("[controller]\nkind = \"serv\"\n", "controller.kind"),
        (
            "[corridor]\nmax_turn_rad_per_m = 0.0\n",
            "corridor.max_turn_rad_per_m",
        ),
        (
            "[corridor]\nalpha_range_rad = [1.0, -1.0]\n",
            "corridor.alpha_range_rad",
        ),
        ("[corridor]\npath_samples = 1\n", "corridor.path_samples"),
        ("[corridor]\nalpha_samples = 1\n", "corridor.alpha_samples"),
        ("[corridor]\nwidth = 1\n", "corridor"),
    ] {
        let err = Scenario::from_toml(text).unwrap_err().to_string();
        assert!(err.contains(key), "{text:?}: {err}");
    }
}

/// Three rows of `docs/corridor_reference.csv` (written by `cargo run --release --example
/// corridor_reference`, whose fine solves take a minute): the default grid's margin agrees
/// with the reference solved on a grid six times finer to 0.005 (the corridor's accuracy
/// target), and the file is current (the default margin it holds is today's, to rounding).
#[test]
fn the_corridor_agrees_with_the_fine_reference_at_slow_and_fast_turns() {
    use rrr3::analysis::corridor::{CorridorOptions, corridor};
    let csv = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/corridor_reference.csv"),
    )
    .expect("docs/corridor_reference.csv (cargo run --release --example corridor_reference)");
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (c_mode, c_rho, c_m, c_ref) = (
        col("mode"),
        col("rho_rad_per_m"),
        col("margin"),
        col("margin_reference"),
    );
    let mut checked = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (mode, rho): (WorkingMode, f64) =
            (f[c_mode].parse().unwrap(), f[c_rho].parse().unwrap());
        let pick = matches!(
            (f[c_mode], f[c_rho]),
            ("+-+", "3") | ("+++", "1") | ("-++", "30")
        );
        if !pick {
            continue;
        }
        let reference: f64 = f[c_ref].parse().unwrap();
        let written: f64 = f[c_m].parse().unwrap();
        let mut o = CorridorOptions::new(0.0);
        o.max_turn_rad_per_m = rho;
        let c = corridor(
            &Manipulator::paper(),
            mode,
            &rrr3::control::Reference::paper_circle(),
            &o,
        )
        .unwrap();
        assert!(
            (c.margin() - reference).abs() <= 0.005,
            "{mode} ρ {rho}: {} vs reference {reference}",
            c.margin()
        );
        assert!(
            (c.margin() - written).abs() <= 1e-12,
            "{mode} ρ {rho}: {} vs the file's {written}: regenerate it",
            c.margin()
        );
        checked += 1;
    }
    assert_eq!(checked, 3);
}
