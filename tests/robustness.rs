//! The robustness options of a scenario (issue 13, item 2; `docs/model.md` §9.3): sensor
//! noise and quantisation, torque limits and a control delay, a plant with its own masses
//! and geometry, a start offset, and their range checks.
//!
//! Runs are short (≤ 0.6 s of the paper's circle) at dt = 1e-3 s, whose 1 ms step is also the
//! 1 kHz control period: every record is a control sample.
//!
//! # Tolerances
//! Each bound is given with its justification and the value measured when it was written
//! (x86-64, test profile).

use std::path::Path;

use rrr3::geometry::{Trig, closure};
use rrr3::sim::{CsvWriter, Record, RunResult, Scenario, SimError, Summary, summary_json};

/// RK4 step and control period of these tests, seconds.
const DT_S: f64 = 1e-3;

/// The paper's scenario, `duration_s` long, at dt = 1e-3 s, recording every step; `rate_hz`
/// 0 for continuous control.
fn scenario(duration_s: f64, rate_hz: f64) -> Scenario {
    let mut sc = Scenario::paper();
    sc.run.duration_s = duration_s;
    sc.run.control_rate_hz = rate_hz;
    sc.integrator.dt_s = DT_S;
    sc.integrator.output_interval_s = DT_S;
    sc
}

fn run(sc: &Scenario) -> RunResult {
    sc.build(Path::new(".")).expect("scenario builds").run()
}

fn rows(r: &RunResult) -> Vec<[f64; 27]> {
    r.records.iter().map(Record::csv_row).collect()
}

fn noisy(seed: u64) -> Scenario {
    let mut sc = scenario(0.3, 1000.0);
    sc.sensors.noise_std_rad = 1e-4;
    sc.sensors.rate_noise_std_rad_s = 1e-2;
    sc.sensors.seed = seed;
    sc
}

#[test]
fn the_same_seed_gives_the_same_noisy_run_bit_for_bit() {
    let a = run(&noisy(7));
    let b = run(&noisy(7));
    let c = run(&noisy(8));
    let exact = run(&scenario(0.3, 1000.0));
    assert_eq!(a.stop.tag(), "completed");
    assert_eq!(a.records.len(), 301);
    // Bit for bit: f64 equality of every CSV value of every record.
    assert_eq!(rows(&a), rows(&b));
    assert_ne!(rows(&a), rows(&c), "another seed, another run");
    assert_ne!(rows(&a), rows(&exact), "the noise reaches the plant");
    // The noise is drawn per control sample, not per integrator stage: with two RK4 steps
    // per sample the run sees the same draws, so it differs from the one-step run only by
    // the integration error, far less than another seed's noise moves it.
    let mut fine = noisy(7);
    fine.integrator.dt_s = DT_S / 2.0;
    let f = run(&fine);
    let at = |r: &RunResult, t: f64| {
        r.records
            .iter()
            .find(|x| (x.t_s - t).abs() < 1e-9)
            .expect("a record at t")
            .config
            .theta
    };
    let d_step = (at(&a, 0.3) - at(&f, 0.3)).amax();
    let d_seed = (at(&a, 0.3) - at(&c, 0.3)).amax();
    // Measured: d_step 1.6e-14 rad, d_seed 1.1e-4 rad. A different draw per stage would move
    // θ by the noise's effect (d_seed's order), so a 100× gap is the property.
    assert!(
        d_step * 100.0 < d_seed,
        "dt/2: {d_step:e}, other seed: {d_seed:e}"
    );
}

#[test]
fn a_torque_limit_is_never_exceeded_and_saturation_time_is_reported() {
    // Over the first 0.6 s the 1 kHz run's torques stay below 0.086 N·m (measured: joint
    // maxima 0.084, 0.011, 0.085 N·m); a 0.05 N·m limit clips them, and the
    // error it lets grow makes every joint's command exceed it (measured: saturated 0.595,
    // 0.600 and 0.420 s of the 0.6 s).
    let limit = 0.05;
    let mut sc = scenario(0.6, 1000.0);
    sc.actuators.torque_limit_nm = rrr3::sim::PerLeg::All(limit);
    let sim = sc.build(Path::new(".")).unwrap();
    let mut csv = CsvWriter::new(Vec::new(), "memory").unwrap();
    let res = sim
        .run_with(rrr3::sim::RunOptions {
            sink: Some(&mut csv),
            ..rrr3::sim::RunOptions::keep_all()
        })
        .unwrap();
    let text = String::from_utf8(csv.finish().unwrap()).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let cols: Vec<usize> = ["tau1_nm", "tau2_nm", "tau3_nm"]
        .iter()
        .map(|c| header.iter().position(|h| h == c).unwrap())
        .collect();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for &c in &cols {
            // Clipping writes ±limit exactly, so no tolerance.
            assert!(v[c].abs() <= limit, "{line}");
        }
    }
    // The applied torque is the clipped command, joint by joint.
    let mut expected = [0.0; 3];
    for (i, r) in res.records.iter().enumerate() {
        for j in 0..3 {
            let clipped = r.tau_cmd[j].clamp(-limit, limit);
            assert_eq!(r.tau[j], clipped);
            assert_eq!(r.saturated[j], r.tau_cmd[j].abs() > limit);
            // The torque of record i is held until record i + 1 (ZOH at every record).
            if r.saturated[j] && i + 1 < res.records.len() {
                expected[j] += res.records[i + 1].t_s - r.t_s;
            }
        }
    }
    let summary = Summary::of(&res);
    assert!(
        expected.iter().any(|&t| t > 0.01),
        "the limit must bite: {expected:?}"
    );
    for j in 0..3 {
        // Sums of the same 1 ms intervals in another order: a few ulps of the total.
        assert!(
            (summary.stats.saturated_time_s[j] - expected[j]).abs() < 1e-12,
            "joint {}: {} vs {}",
            j + 1,
            summary.stats.saturated_time_s[j],
            expected[j]
        );
    }
    // And the summary file says so, with the limit echoed under the scenario.
    let json = summary_json(&summary, &sc).unwrap();
    assert_eq!(json["scenario"]["actuators"]["torque_limit_nm"], limit);
    assert!(json["saturated_time_s"][0].as_f64().is_some());
}

#[test]
fn a_delay_of_n_samples_shifts_the_torque_by_n_samples() {
    let n = 3;
    let mut sc = scenario(0.3, 1000.0);
    sc.actuators.delay_samples = n;
    let res = run(&sc);
    assert_eq!(res.stop.tag(), "completed");
    let r = &res.records;
    for i in 0..r.len() {
        if i < n {
            // Nothing reaches the motors before the first output.
            assert_eq!(r[i].tau, nalgebra::Vector3::zeros(), "record {i}");
        } else {
            // Bit for bit: the same numbers, n samples later.
            assert_eq!(r[i].tau, r[i - n].tau_cmd, "record {i}");
        }
    }
    // The command of the first sample is the undelayed run's (the same state at t = 0).
    let undelayed = run(&scenario(0.01, 1000.0));
    assert_eq!(r[0].tau_cmd, undelayed.records[0].tau);
}

#[test]
fn a_plant_with_link_length_errors_closes_its_own_loops() {
    // About 1 % of every length, with mixed signs.
    let mut sc = scenario(0.5, 0.0);
    sc.plant.active_length_error_m = rrr3::sim::PerLeg::Each([0.0025, -0.0025, 0.00125]);
    sc.plant.passive_length_error_m = rrr3::sim::PerLeg::Each([-0.00167, 0.00167, 0.0]);
    sc.plant.platform_side_error_m = 0.00135;
    let sim = sc.build(Path::new(".")).unwrap();
    let plant = sim.plant().expect("a plant of its own");
    assert_ne!(
        plant.manipulator().spec().active_length_m,
        sim.model().manipulator().spec().active_length_m
    );
    let res = sim.run();
    assert_eq!(res.stop.tag(), "completed");
    let mut nominal_min = f64::INFINITY;
    let mut apart_max: f64 = 0.0;
    for r in &res.records {
        let trig = Trig::new(&r.config);
        // The recorded configuration is the plant's: it closes the plant's loops to the
        // branch follower's 1e-13 m (measured 1.0e-13 m at most) …
        let own = closure::eta(plant.manipulator(), &trig).amax();
        assert!(own <= 1e-12, "t = {}: |η_plant| = {own:e}", r.t_s);
        assert!(r.loop_residual_m <= 1e-12);
        // … and not the model's: millimetre length errors leave millimetre residuals.
        nominal_min = nominal_min.min(closure::eta(sim.model().manipulator(), &trig).amax());
        let d = [
            r.error_m[0] - r.error_est_m[0],
            r.error_m[1] - r.error_est_m[1],
        ];
        apart_max = apart_max.max(d[0].hypot(d[1]));
    }
    // Measured: min |η_model| 3.0e-3 m over the run; the true and estimated errors apart by
    // up to 1.6e-3 m. 1e-4 m is a tenth of the smallest length error.
    assert!(nominal_min > 1e-4, "|η_model| min {nominal_min:e}");
    assert!(apart_max > 1e-4, "true vs estimated error {apart_max:e}");
}

/// Critically damped error dynamics `ë + kv·ė + kp·e = 0` with `kv = 2√kp`, from `e(0) = e0`
/// and `ė(0) = 0`: `e(t) = e0·(1 + ωt)·e^(−ωt)`, `ω = √kp`.
fn envelope(e0: f64, kp: f64, t: f64) -> f64 {
    let w = kp.sqrt();
    e0 * (1.0 + w * t) * (-w * t).exp()
}

#[test]
fn a_start_offset_converges_at_the_rate_set_by_the_gains() {
    // The fixed-orientation law tracks x, y and α, so all three offsets have a target.
    let mut sc = scenario(0.5, 0.0);
    sc.controller.kind = rrr3::sim::ControllerKind::FixedOrientation;
    sc.start.offset_m = [0.004, -0.003];
    sc.start.offset_alpha_rad = 0.02;
    let kp = sc.controller.kp;
    let res = run(&sc);
    assert_eq!(res.stop.tag(), "completed");
    let e0 = res.records[0].error_m;
    assert!((e0[0] - 0.004).abs() < 1e-12 && (e0[1] + 0.003).abs() < 1e-12);
    let alpha0 = sc.start.alpha_rad;
    // Computed torque with the exact model makes the error dynamics exactly linear, so the
    // only departure from the envelope is RK4's: for the oscillator at ω·dt = 0.032 its
    // global relative error is about (ωt)·(ω·dt)⁴/120 ≤ 1.4e-7 over ωt ≤ 16. The bound,
    // 1e-6 of the offset, is seven times that. Measured: 4.0e-11 m (x), 2.5e-11 m (y),
    // 2.0e-10 rad (α): RK4 does better than the estimate.
    let mut worst = [0.0f64; 3];
    for r in &res.records {
        let want = [
            envelope(0.004, kp, r.t_s),
            envelope(-0.003, kp, r.t_s),
            envelope(0.02, kp, r.t_s),
        ];
        let got = [r.error_m[0], r.error_m[1], r.config.alpha - alpha0];
        for c in 0..3 {
            worst[c] = worst[c].max((got[c] - want[c]).abs());
        }
    }
    assert!(worst[0] <= 1e-6 * 0.004, "x: {:e}", worst[0]);
    assert!(worst[1] <= 1e-6 * 0.004, "y: {:e}", worst[1]);
    assert!(worst[2] <= 1e-6 * 0.02, "α: {:e}", worst[2]);
    // And it has converged: after 0.5 s (ωt = 15.8) the envelope is 5e-6 of the offset.
    let last = res.records.last().unwrap();
    assert!(last.error_m[0].hypot(last.error_m[1]) < 1e-7);
}

#[test]
fn bad_values_are_typed_errors_naming_the_key() {
    use toml::Value;
    let sampled = {
        let mut sc = Scenario::paper();
        sc.integrator.dt_s = DT_S;
        sc.run.control_rate_hz = 1000.0;
        sc
    };
    let continuous = Scenario::paper();
    let arr = |v: [f64; 3]| Value::try_from(v).unwrap();
    let cases: Vec<(&Scenario, &str, Value, &str)> = vec![
        (
            &sampled,
            "sensors.noise_std_rad",
            Value::Float(-1e-3),
            "sensors.noise_std_rad",
        ),
        (
            &continuous,
            "sensors.noise_std_rad",
            Value::Float(1e-3),
            "sensors.noise_std_rad",
        ),
        (
            &continuous,
            "sensors.rate_noise_std_rad_s",
            Value::Float(1e-3),
            "sensors.rate_noise_std_rad_s",
        ),
        (
            &sampled,
            "sensors.rate_noise_std_rad_s",
            Value::Float(f64::NAN),
            "sensors.rate_noise_std_rad_s",
        ),
        (&sampled, "sensors.seed", Value::Integer(-1), "sensors.seed"),
        (
            &sampled,
            "sensors.counts_per_rev",
            Value::Integer(2),
            "sensors.counts_per_rev",
        ),
        (
            &sampled,
            "sensors.counts_per_rev",
            Value::Float(4096.5),
            "sensors.counts_per_rev",
        ),
        (
            &sampled,
            "actuators.torque_limit_nm",
            Value::Float(-1.0),
            "actuators.torque_limit_nm",
        ),
        (
            &sampled,
            "actuators.torque_limit_nm",
            arr([1.0, -1.0, 0.0]),
            "actuators.torque_limit_nm[1]",
        ),
        (
            &sampled,
            "actuators.delay_samples",
            Value::Integer(-1),
            "actuators.delay_samples",
        ),
        (
            &sampled,
            "actuators.delay_samples",
            Value::Integer(20_000),
            "actuators.delay_samples",
        ),
        (
            &continuous,
            "actuators.delay_samples",
            Value::Integer(2),
            "actuators.delay_samples",
        ),
        (
            &sampled,
            "plant.active_mass_scale",
            Value::Float(0.0),
            "plant.active_mass_scale",
        ),
        (
            &sampled,
            "plant.passive_inertia_scale",
            arr([1.0, 1.0, -2.0]),
            "plant.passive_inertia_scale[2]",
        ),
        (
            &sampled,
            "plant.platform_inertia_scale",
            Value::Float(-1.0),
            "plant.platform_inertia_scale",
        ),
        (
            &sampled,
            "plant.active_length_error_m",
            Value::Float(0.2),
            "plant.active_length_error_m",
        ),
        (
            &sampled,
            "plant.passive_length_error_m",
            arr([0.0, f64::INFINITY, 0.0]),
            "plant.passive_length_error_m[1]",
        ),
        (
            &sampled,
            "plant.platform_side_error_m",
            Value::Float(-0.1),
            "plant.platform_side_error_m",
        ),
        (
            &sampled,
            "start.offset_alpha_rad",
            Value::Float(f64::NAN),
            "start.offset_alpha_rad",
        ),
        (
            &sampled,
            "start.offset_m",
            Value::try_from([0.0, f64::INFINITY]).unwrap(),
            "start.offset_m[1]",
        ),
        (
            &sampled,
            "sensors.noise",
            Value::Float(1.0),
            "sensors.noise",
        ),
    ];
    for (base, key, value, named) in cases {
        let err = base.with_set(key, value.clone()).unwrap_err();
        assert!(
            matches!(err, SimError::OutOfRange { .. } | SimError::Parse { .. }),
            "{key} = {value}: {err:?}"
        );
        let msg = err.to_string();
        assert!(msg.contains(named), "{key} = {value}: {msg}");
    }
    // Each option at a working value parses, and one value sets every leg.
    let sc = sampled
        .with_set("sensors.noise_std_rad", Value::Float(1e-4))
        .and_then(|s| s.with_set("actuators.torque_limit_nm", Value::Integer(2)))
        .and_then(|s| s.with_set("plant.active_length_error_m", arr([0.001, 0.0, -0.001])))
        .unwrap();
    assert_eq!(sc.robustness().actuators.torque_limit_nm, [2.0; 3]);
    // A start offset out of reach is the geometry's typed error.
    let mut far = Scenario::paper();
    far.start.offset_m = [-0.5, 0.0];
    assert!(matches!(
        far.build(Path::new(".")),
        Err(SimError::Geometry(_))
    ));
}

#[test]
fn the_options_are_off_by_default_and_echoed_in_the_summary() {
    let sc = Scenario::paper();
    let r = sc.robustness();
    assert!(r.sensors.is_exact());
    assert_eq!(r.actuators, rrr3::sim::Actuators::IDEAL);
    assert!(sc.plant_manipulator().unwrap().is_none());
    let res = run(&scenario(0.05, 0.0));
    let s = Summary::of(&res);
    assert_eq!(s.stats.saturated_time_s, [0.0; 3]);
    assert_eq!(
        s.stats.e_est_max_m, s.stats.e_max_m,
        "exact sensors, exact geometry"
    );
    let json = summary_json(&s, &sc).unwrap();
    for key in ["plant", "sensors", "actuators"] {
        assert!(json["scenario"][key].is_object(), "{key}");
    }
    assert_eq!(json["scenario"]["start"]["offset_m"][0], 0.0);
    let _: &Record = &res.records[0];
}
