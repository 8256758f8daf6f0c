//! The checks of a scenario's values that its types do not make, in one place: the bound of
//! every key (the constants below), the list of checks in the order they run
//! ([`Scenario::checks`]), and the few rules across keys that no bound of one key can say.
//! Every error names its key; the first check that fails is the error.

use super::bound::{
    Bound,
    Edge::{Closed, Open, Unbounded},
    Key, Number,
};
use super::*;

// The bounds. Each one's text is what `SimError::OutOfRange::allowed` says.

const POSITIVE: Bound = Bound::real(Open(0.0), Unbounded, "a finite number > 0");
const NON_NEGATIVE: Bound = Bound::real(Closed(0.0), Unbounded, "a finite number >= 0");
const FINITE: Bound = Bound::real(Unbounded, Unbounded, "a finite number");
const POINTS: Bound = Bound::int(2, u64::MAX, "at least 2 points");
const ACCEL_FRACTION: Bound = Bound::real(Open(0.0), Closed(0.5), "0 < accel_fraction <= 0.5");
const NULL_DAMPING_PER_S: Bound = Bound::real(Closed(0.0), Unbounded, "a finite number >= 0 (1/s)");
const SCAN_POINTS: Bound = Bound::int(8, 100_000, "an integer in 8 ..= 100000");
const PATH_SAMPLES: Bound = Bound::int(2, 4000, "an integer in 2 ..= 4000");
const ALPHA_SAMPLES: Bound = Bound::int(64, 8000, "an integer in 64 ..= 8000");
// The lower bounds of the step and the output interval keep a run finite: a step or an
// output interval of 1e-300 s would never reach the end.
const DT_S: Bound = Bound::real(Closed(MIN_STEP_S), Closed(0.01), "1e-7 <= dt_s <= 0.01 s");
const STEP_S: Bound = Bound::real(Closed(MIN_STEP_S), Unbounded, "a finite number >= 1e-7 s");
const RTOL: Bound = Bound::real(Open(0.0), Open(1.0), "0 < rtol < 1");
const RUN_DURATION_S: Bound = Bound::real(Open(0.0), Closed(3600.0), "0 < duration_s <= 3600 s");
const CONTROL_RATE_HZ: Bound = Bound::real(
    Closed(0.0),
    Closed(1.0 / MIN_STEP_S),
    "0 (continuous) or a rate > 0 Hz, at most 1e7 Hz",
);
const S_STOP: Bound = Bound::real(Open(0.0), Open(1.0), "0 < s_stop < 1");
const SEED: Bound = Bound::int(0, i64::MAX as u64, "an integer in 0 ..= 2^63 - 1");
const COUNTS_PER_REV: Bound =
    Bound::zero_or_int(4, u64::MAX, "0 (no quantisation) or an integer >= 4");
const TORQUE_LIMIT_NM: Bound = Bound::real(
    Closed(0.0),
    Unbounded,
    "a finite number >= 0, N·m (0: no limit)",
);
const DELAY_SAMPLES: Bound = Bound::int(0, 10_000, "an integer in 0 ..= 10000");
/// Noise under continuous control (after the noise's own bound).
const NOISE_UNSAMPLED: Bound = Bound::real(
    Closed(0.0),
    Closed(0.0),
    "0 under continuous control: noise is drawn once per control sample, so set \
     run.control_rate_hz > 0",
);
/// A delay under continuous control (after the delay's own bound).
const DELAY_UNSAMPLED: Bound = Bound::int(
    0,
    0,
    "0 under continuous control: a delay counts control samples, so set \
     run.control_rate_hz > 0",
);

/// The plant's error of a link of length `length_m`: smaller in size than half of it.
fn length_error(length_m: f64) -> Bound {
    let h = 0.5 * length_m;
    Bound::real(
        Open(-h),
        Open(h),
        "a finite error, smaller in size than half the link's length, m",
    )
}

/// The plant's error of the platform side `side_m`: smaller in size than half of it.
fn side_error(side_m: f64) -> Bound {
    let h = 0.5 * side_m;
    Bound::real(
        Open(-h),
        Open(h),
        "a finite error, smaller in size than half the platform side, m",
    )
}

/// One check of a scenario.
#[derive(Debug, Clone, Copy)]
pub(super) enum Check {
    /// The number at `key` must lie in `bound`.
    Range {
        /// The key, with its index into an array.
        key: Key,
        /// The scenario's number there.
        value: Number,
        /// What the key admits.
        bound: Bound,
    },
    /// A rule across keys (the base given once, a control period of whole steps, …).
    Rule(fn(&Scenario) -> Result<(), SimError>),
}

/// The checks of a scenario, in the order they run.
#[derive(Debug, Default)]
pub(super) struct Checks(pub(super) Vec<Check>);

impl Checks {
    fn range(&mut self, key: Key, value: impl Into<Number>, bound: Bound) {
        self.0.push(Check::Range {
            key,
            value: value.into(),
            bound,
        });
    }

    fn one(&mut self, name: &'static str, value: impl Into<Number>, bound: Bound) {
        self.range(Key::new(name), value, bound);
    }

    /// `name[i]` of an array, for every `i`.
    fn each(&mut self, name: &'static str, values: &[f64], bound: Bound) {
        for (i, &v) in values.iter().enumerate() {
            self.range(Key::new(name).at(i), v, bound);
        }
    }

    /// A per-leg key, leg `i` against `bound(i)`: named `name` when one value is given for
    /// all legs, `name[i]` when each leg has its own.
    fn per_leg(&mut self, name: &'static str, v: PerLeg, bound: impl Fn(usize) -> Bound) {
        for (i, x) in v.values().into_iter().enumerate() {
            self.range(v.key(name, i), x, bound(i));
        }
    }

    fn rule(&mut self, rule: fn(&Scenario) -> Result<(), SimError>) {
        self.0.push(Check::Rule(rule));
    }

    /// The first check that fails, as its error.
    fn run(&self, sc: &Scenario) -> Result<(), SimError> {
        for check in &self.0 {
            match check {
                Check::Range { key, value, bound } => bound.check(*key, *value)?,
                Check::Rule(rule) => rule(sc)?,
            }
        }
        Ok(())
    }
}

impl Scenario {
    /// Range checks, each naming the key, and the rules across keys (the base given one
    /// way, a control period of whole RK4 steps, noise and delays only with sampled
    /// control, …). The first that fails is the error.
    ///
    /// # Errors
    /// [`SimError::OutOfRange`].
    pub fn validate(&self) -> Result<(), SimError> {
        self.checks().run(self)
    }

    /// The checks of the base alone ([`Scenario::base_pivots`] runs them).
    pub(super) fn validate_base(&self) -> Result<(), SimError> {
        let mut c = Checks::default();
        self.base_checks(&mut c);
        c.run(self)
    }

    /// Every check of the scenario, in the order [`Scenario::validate`] runs them.
    pub(super) fn checks(&self) -> Checks {
        let mut c = Checks::default();
        self.base_checks(&mut c);
        self.manipulator_checks(&mut c);
        self.start_checks(&mut c);
        self.path_checks(&mut c);
        self.controller_checks(&mut c);
        self.corridor_checks(&mut c);
        self.integrator_checks(&mut c);
        self.run_checks(&mut c);
        self.plant_checks(&mut c);
        self.sensor_and_actuator_checks(&mut c);
        c.each("start.offset_m", &self.start.offset_m, FINITE);
        c.one(
            "start.offset_alpha_rad",
            self.start.offset_alpha_rad,
            FINITE,
        );
        c
    }

    fn base_checks(&self, c: &mut Checks) {
        let m = &self.manipulator;
        c.rule(base_given_once);
        if let Some(base) = m.base_m {
            for (i, p) in base.iter().enumerate() {
                for (j, &v) in p.iter().enumerate() {
                    c.range(Key::new("manipulator.base_m").at(i).at(j), v, FINITE);
                }
            }
        }
        c.rule(centre_only_with_side);
        if let Some(b) = m.base_side_m {
            c.one("manipulator.base_side_m", b, POSITIVE);
        }
        if let Some(centre) = m.base_centre_m {
            c.each("manipulator.base_centre_m", &centre, FINITE);
        }
        c.rule(centre_given_on_csv);
    }

    fn manipulator_checks(&self, c: &mut Checks) {
        let m = &self.manipulator;
        for i in 0..3 {
            for (name, v) in [
                ("manipulator.active_length_m", m.active_length_m),
                ("manipulator.passive_length_m", m.passive_length_m),
                ("manipulator.active_mass_kg", m.active_mass_kg),
                ("manipulator.active_inertia_kg_m2", m.active_inertia_kg_m2),
                ("manipulator.passive_mass_kg", m.passive_mass_kg),
                ("manipulator.passive_inertia_kg_m2", m.passive_inertia_kg_m2),
            ] {
                c.range(Key::new(name).at(i), v[i], POSITIVE);
            }
        }
        c.one("manipulator.platform_side_m", m.platform_side_m, POSITIVE);
        c.one("manipulator.platform_mass_kg", m.platform_mass_kg, POSITIVE);
        c.one(
            "manipulator.platform_inertia_kg_m2",
            m.platform_inertia_kg_m2,
            POSITIVE,
        );
    }

    fn start_checks(&self, c: &mut Checks) {
        let s = &self.start;
        c.one("start.alpha_rad", s.alpha_rad, FINITE);
        if let Some(p) = s.position_m {
            c.each("start.position_m", &p, FINITE);
        }
        c.each("start.theta_dot_rad_s", &s.theta_dot_rad_s, FINITE);
    }

    fn path_checks(&self, c: &mut Checks) {
        let p = &self.path;
        match &p.shape {
            PathShape::Circle {
                centre_m,
                radius_m,
                start_angle_rad,
                turns,
                ..
            } => {
                c.each("path.centre_m", centre_m, FINITE);
                c.one("path.radius_m", *radius_m, POSITIVE);
                c.one("path.start_angle_rad", *start_angle_rad, FINITE);
                c.one("path.turns", *turns, POSITIVE);
            }
            PathShape::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => {
                c.each("path.centre_m", centre_m, FINITE);
                c.one("path.radius_m", *radius_m, POSITIVE);
                c.one("path.start_angle_rad", *start_angle_rad, FINITE);
                c.one("path.sweep_rad", *sweep_rad, FINITE);
            }
            PathShape::Line { from_m, to_m } => {
                for i in 0..2 {
                    c.range(Key::new("path.from_m").at(i), from_m[i], FINITE);
                    c.range(Key::new("path.to_m").at(i), to_m[i], FINITE);
                }
            }
            PathShape::Polyline { points_m } | PathShape::Spline { points_m } => {
                c.one("path.points_m", points_m.len(), POINTS);
            }
            PathShape::Csv { .. } => {}
        }
        if let Some(f) = p.accel_fraction {
            c.one("path.accel_fraction", f, ACCEL_FRACTION);
        }
        c.rule(accel_fraction_only_trapezoidal);
        // A duration, when given, wins over the speed (which is then not used).
        if let Some(d) = p.duration_s {
            c.one("path.duration_s", d, POSITIVE);
        } else if let Some(v) = p.mean_speed_m_s {
            c.one("path.mean_speed_m_s", v, POSITIVE);
        }
        c.rule(duration_or_speed);
    }

    fn controller_checks(&self, c: &mut Checks) {
        let k = &self.controller;
        c.one("controller.kp", k.kp, POSITIVE);
        if let Some(kv) = k.kv {
            c.one("controller.kv", kv, POSITIVE);
        }
        c.one("controller.k_nm", k.k_nm, NON_NEGATIVE);
        if let Some(a) = k.alpha_ref_rad {
            c.one("controller.alpha_ref_rad", a, FINITE);
        }
        if let Some(d) = k.null_damping_per_s {
            c.one("controller.null_damping_per_s", d, NULL_DAMPING_PER_S);
        }
        c.one(
            "controller.alpha_rate_max_rad_s",
            k.alpha_rate_max_rad_s,
            POSITIVE,
        );
        c.one("controller.scan_points", k.scan_points, SCAN_POINTS);
    }

    fn corridor_checks(&self, c: &mut Checks) {
        let k = &self.corridor;
        c.one(
            "corridor.max_turn_rad_per_m",
            k.max_turn_rad_per_m,
            POSITIVE,
        );
        c.rule(alpha_range_ordered);
        c.one("corridor.path_samples", k.path_samples, PATH_SAMPLES);
        c.one("corridor.alpha_samples", k.alpha_samples, ALPHA_SAMPLES);
    }

    fn integrator_checks(&self, c: &mut Checks) {
        let g = &self.integrator;
        c.one("integrator.dt_s", g.dt_s, DT_S);
        c.one("integrator.rtol", g.rtol, RTOL);
        c.one("integrator.atol", g.atol, POSITIVE);
        c.one("integrator.max_step_s", g.max_step_s, STEP_S);
        c.one("integrator.first_step_s", g.first_step_s, POSITIVE);
        c.one("integrator.min_step_s", g.min_step_s, POSITIVE);
        c.rule(min_step_at_most_max_step);
        c.one("integrator.output_interval_s", g.output_interval_s, STEP_S);
    }

    fn run_checks(&self, c: &mut Checks) {
        let r = &self.run;
        c.one("run.duration_s", r.duration_s, RUN_DURATION_S);
        c.one("run.control_rate_hz", r.control_rate_hz, CONTROL_RATE_HZ);
        c.rule(control_period_whole_steps);
        c.one("run.s_stop", r.s_stop, S_STOP);
    }

    fn plant_checks(&self, c: &mut Checks) {
        let (p, m) = (&self.plant, &self.manipulator);
        c.one("plant.platform_mass_scale", p.platform_mass_scale, POSITIVE);
        c.one("plant.link_mass_scale", p.link_mass_scale, POSITIVE);
        for (name, v) in [
            ("plant.active_mass_scale", p.active_mass_scale),
            ("plant.active_inertia_scale", p.active_inertia_scale),
            ("plant.passive_mass_scale", p.passive_mass_scale),
            ("plant.passive_inertia_scale", p.passive_inertia_scale),
        ] {
            c.per_leg(name, v, |_| POSITIVE);
        }
        c.one(
            "plant.platform_inertia_scale",
            p.platform_inertia_scale,
            POSITIVE,
        );
        c.per_leg(
            "plant.active_length_error_m",
            p.active_length_error_m,
            |i| length_error(m.active_length_m[i]),
        );
        c.per_leg(
            "plant.passive_length_error_m",
            p.passive_length_error_m,
            |i| length_error(m.passive_length_m[i]),
        );
        c.one(
            "plant.platform_side_error_m",
            p.platform_side_error_m,
            side_error(m.platform_side_m),
        );
    }

    fn sensor_and_actuator_checks(&self, c: &mut Checks) {
        let sampled = self.run.control_rate_hz > 0.0;
        let s = &self.sensors;
        for (name, v) in [
            ("sensors.noise_std_rad", s.noise_std_rad),
            ("sensors.rate_noise_std_rad_s", s.rate_noise_std_rad_s),
        ] {
            c.one(name, v, NON_NEGATIVE);
            if !sampled {
                c.one(name, v, NOISE_UNSAMPLED);
            }
        }
        c.one("sensors.seed", s.seed, SEED);
        c.one("sensors.counts_per_rev", s.counts_per_rev, COUNTS_PER_REV);
        let a = &self.actuators;
        c.per_leg("actuators.torque_limit_nm", a.torque_limit_nm, |_| {
            TORQUE_LIMIT_NM
        });
        c.one("actuators.delay_samples", a.delay_samples, DELAY_SAMPLES);
        if !sampled {
            c.one("actuators.delay_samples", a.delay_samples, DELAY_UNSAMPLED);
        }
    }
}

// The rules across keys. Each states its rule whole (not relying on where it stands in the
// list), so that it is right on its own; where it stands decides only which error comes first.

/// One form of the base: `manipulator.base_m` or `manipulator.base_side_m`.
fn base_given_once(sc: &Scenario) -> Result<(), SimError> {
    let m = &sc.manipulator;
    match (m.base_m, m.base_side_m) {
        (Some(_), Some(b)) => Err(range_err(
            "manipulator.base_side_m",
            b,
            "not together with manipulator.base_m: give one of manipulator.base_m \
             (the three pivots) and manipulator.base_side_m (an equilateral base)",
        )),
        (None, None) => Err(range_err(
            "manipulator.base_m",
            "nothing",
            "the three pivots, or manipulator.base_side_m for an equilateral base",
        )),
        _ => Ok(()),
    }
}

/// `manipulator.base_centre_m` places an equilateral base only.
fn centre_only_with_side(sc: &Scenario) -> Result<(), SimError> {
    let m = &sc.manipulator;
    match m.base_centre_m {
        Some(c) if m.base_side_m.is_none() => Err(range_err(
            "manipulator.base_centre_m",
            format!("[{}, {}]", c[0], c[1]),
            "only with manipulator.base_side_m (base_m places the pivots itself)",
        )),
        _ => Ok(()),
    }
}

/// An equilateral base on a `csv` path needs its centre (the default is the centroid of a
/// path given by its keys).
fn centre_given_on_csv(sc: &Scenario) -> Result<(), SimError> {
    let m = &sc.manipulator;
    if m.base_side_m.is_some() && m.base_centre_m.is_none() && sc.path.shape.kind() == PathKind::Csv
    {
        return Err(range_err(
            "manipulator.base_centre_m",
            "nothing",
            "required with manipulator.base_side_m on a csv path (the default, \
             the path's centroid, is taken only from a path given by its keys)",
        ));
    }
    Ok(())
}

/// `path.accel_fraction` belongs to the trapezoidal time scaling.
fn accel_fraction_only_trapezoidal(sc: &Scenario) -> Result<(), SimError> {
    let p = &sc.path;
    if p.accel_fraction.is_some() && p.time_scaling != ScalingKind::Trapezoidal {
        return Err(range_err(
            "path.accel_fraction",
            "(set)",
            "used only with time_scaling = \"trapezoidal\"",
        ));
    }
    Ok(())
}

/// The path's timing: a duration or a mean speed.
fn duration_or_speed(sc: &Scenario) -> Result<(), SimError> {
    let p = &sc.path;
    if p.duration_s.is_none() && p.mean_speed_m_s.is_none() {
        return Err(range_err(
            "path.duration_s",
            "(missing)",
            "give duration_s or mean_speed_m_s",
        ));
    }
    Ok(())
}

/// `corridor.alpha_range_rad`, when given, is a finite interval `lo < hi`.
fn alpha_range_ordered(sc: &Scenario) -> Result<(), SimError> {
    match sc.corridor.alpha_range_rad {
        Some([lo, hi]) if !(lo.is_finite() && hi.is_finite() && lo < hi) => Err(range_err(
            "corridor.alpha_range_rad",
            format!("[{lo}, {hi}]"),
            "[lo, hi] with finite lo < hi, radians",
        )),
        _ => Ok(()),
    }
}

/// Dormand–Prince's smallest step is at most its largest.
fn min_step_at_most_max_step(sc: &Scenario) -> Result<(), SimError> {
    let g = &sc.integrator;
    if g.min_step_s <= g.max_step_s {
        Ok(())
    } else {
        Err(range_err(
            "integrator.min_step_s",
            g.min_step_s,
            "a number > 0 and <= integrator.max_step_s",
        ))
    }
}

/// A sampled controller on RK4 holds its output for a whole number of steps.
fn control_period_whole_steps(sc: &Scenario) -> Result<(), SimError> {
    let (rate, dt) = (sc.run.control_rate_hz, sc.integrator.dt_s);
    if rate > 0.0 && sc.integrator.kind == IntegratorKind::Rk4 {
        let steps = 1.0 / (rate * dt);
        if (steps - steps.round()).abs() > 1e-6 || steps.round() < 1.0 {
            return Err(range_err(
                "run.control_rate_hz",
                rate,
                "a rate whose period is a whole number of integrator.dt_s steps",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scenarios that between them take every branch of the list: both forms of the base,
    /// every kind of path, every optional key set, per-leg values one and three, continuous
    /// and sampled control.
    fn scenarios() -> Vec<Scenario> {
        let sampled = "[manipulator]\nbase_side_m = 0.6\nbase_centre_m = [0.3, 0.2]\n\
            [start]\nposition_m = [0.23, 0.2]\n\
            [path]\nkind = \"arc\"\ncentre_m = [0.3, 0.2]\nradius_m = 0.07\n\
            start_angle_rad = 3.0\nsweep_rad = -2.0\ntime_scaling = \"trapezoidal\"\n\
            accel_fraction = 0.3\nduration_s = 2.0\n\
            [controller]\nkv = 50.0\nalpha_ref_rad = 0.1\nnull_damping_per_s = 1.5\n\
            [corridor]\nalpha_range_rad = [-2.0, 2.0]\n\
            [run]\ncontrol_rate_hz = 1000.0\n\
            [plant]\nactive_mass_scale = [1.1, 1.2, 1.3]\nactive_inertia_scale = [1.4, 1.5, 1.6]\n\
            passive_mass_scale = [0.9, 0.8, 0.7]\npassive_inertia_scale = [0.6, 0.5, 0.4]\n\
            active_length_error_m = [0.001, -0.002, 0.003]\n\
            passive_length_error_m = [-0.001, 0.002, -0.003]\n\
            [sensors]\nnoise_std_rad = 1e-4\nrate_noise_std_rad_s = 1e-3\ncounts_per_rev = 4096\n\
            [actuators]\ntorque_limit_nm = [5.0, 6.0, 7.0]\ndelay_samples = 2\n";
        let paths = [
            "kind = \"line\"\nfrom_m = [0.2, 0.1]\nto_m = [0.4, 0.3]\n",
            "kind = \"polyline\"\npoints_m = [[0.2, 0.1], [0.3, 0.2], [0.4, 0.2]]\nduration_s = 3.0\n",
            "kind = \"spline\"\npoints_m = [[0.2, 0.1], [0.3, 0.2], [0.4, 0.2]]\n",
        ];
        let mut out = vec![Scenario::paper(), Scenario::from_toml(sampled).unwrap()];
        for p in paths {
            out.push(Scenario::from_toml(&format!("[path]\n{p}")).unwrap());
        }
        let mut csv = out[1].clone();
        csv.path.shape = PathShape::Csv {
            file: "points.csv".into(),
        };
        out.push(csv);
        out
    }

    fn ranges(sc: &Scenario) -> Vec<(Key, Number, Bound)> {
        sc.checks()
            .0
            .into_iter()
            .filter_map(|c| match c {
                Check::Range { key, value, bound } => Some((key, value, bound)),
                Check::Rule(_) => None,
            })
            .collect()
    }

    /// The TOML value at `key`, its indices followed into the arrays.
    fn at(sc: &Scenario, key: Key) -> Option<toml::Value> {
        let mut v = sc.get(key.name).unwrap()?;
        for i in key.at.into_iter().flatten() {
            v = v.as_array()?.get(i)?.clone();
        }
        Some(v)
    }

    /// The scenario with the number at `key` replaced by `n` through `Scenario::with_set`, as
    /// a file would say it; `None` where TOML cannot hold `n` (an integer beyond i64).
    fn set(sc: &Scenario, key: Key, n: Number) -> Option<Result<Scenario, SimError>> {
        let new = match (n, at(sc, key)?) {
            (Number::Real(x), _) => toml::Value::Float(x),
            // A count of points: that many copies of the first point.
            (Number::Int(k), toml::Value::Array(points)) => {
                toml::Value::Array(vec![points[0].clone(); usize::try_from(k).ok()?])
            }
            (Number::Int(k), _) => toml::Value::Integer(i64::try_from(k).ok()?),
        };
        let mut whole = new;
        let indices: Vec<usize> = key.at.into_iter().flatten().collect();
        for depth in (0..indices.len()).rev() {
            let outer = Key {
                at: [0, 1].map(|d| if d < depth { key.at[d] } else { None }),
                ..key
            };
            let mut arr = at(sc, outer)?.as_array()?.clone();
            arr[indices[depth]] = whole;
            whole = toml::Value::Array(arr);
        }
        Some(sc.with_set(key.name, whole))
    }

    #[test]
    fn every_checked_key_is_the_files_key_and_holds_the_checked_number() {
        for sc in scenarios() {
            assert!(sc.validate().is_ok(), "{sc:?}");
            for (key, value, _) in ranges(&sc) {
                let v = at(&sc, key).unwrap_or_else(|| panic!("{key} is not a key of the file"));
                let read = match v {
                    toml::Value::Float(x) => Number::Real(x),
                    toml::Value::Integer(k) => Number::Int(k as u64),
                    toml::Value::Array(a) => Number::Int(a.len() as u64),
                    other => panic!("{key}: {other}"),
                };
                assert_eq!(read, value, "{key}");
            }
        }
    }

    #[test]
    fn a_value_just_outside_each_bound_is_refused_naming_its_key() {
        let mut tried = 0;
        for sc in scenarios() {
            let list = ranges(&sc);
            for &(key, _, bound) in &list {
                for n in bound.refused_examples() {
                    let Some(result) = set(&sc, key, n) else {
                        continue;
                    };
                    // The first bound of this key that refuses the value speaks (a key may
                    // have two: noise >= 0, then 0 under continuous control).
                    let first = list
                        .iter()
                        .find(|(k, _, b)| *k == key && !b.admits(n))
                        .map(|(_, _, b)| b.allowed);
                    match result {
                        Err(SimError::OutOfRange {
                            key: named,
                            allowed,
                            ..
                        }) => {
                            assert_eq!(named, key.to_string(), "{key} = {n}");
                            assert_eq!(Some(allowed), first, "{key} = {n}");
                        }
                        Ok(_) => panic!("{key} = {n} is accepted"),
                        Err(e) => panic!("{key} = {n}: {e}"),
                    }
                    tried += 1;
                }
            }
        }
        assert!(tried > 300, "{tried}");
    }

    #[test]
    fn each_rule_names_its_key() {
        type Edit = fn(&mut Scenario);
        let cases: [(Edit, &str, &str); 11] = [
            (
                |sc| sc.manipulator.base_side_m = Some(0.5),
                "manipulator.base_side_m",
                "not together with manipulator.base_m",
            ),
            (
                |sc| sc.manipulator.base_m = None,
                "manipulator.base_m",
                "the three pivots",
            ),
            (
                |sc| sc.manipulator.base_centre_m = Some([0.3, 0.2]),
                "manipulator.base_centre_m",
                "only with manipulator.base_side_m",
            ),
            (
                |sc| {
                    sc.manipulator.base_m = None;
                    sc.manipulator.base_side_m = Some(0.5);
                    sc.path.shape = PathShape::Csv {
                        file: "p.csv".into(),
                    };
                },
                "manipulator.base_centre_m",
                "required with manipulator.base_side_m on a csv path",
            ),
            (
                |sc| sc.path.accel_fraction = Some(0.3),
                "path.accel_fraction",
                "used only with time_scaling",
            ),
            (
                |sc| sc.path.mean_speed_m_s = None,
                "path.duration_s",
                "give duration_s or mean_speed_m_s",
            ),
            (
                |sc| sc.corridor.alpha_range_rad = Some([1.0, -1.0]),
                "corridor.alpha_range_rad",
                "finite lo < hi",
            ),
            (
                |sc| sc.integrator.min_step_s = 0.02,
                "integrator.min_step_s",
                "<= integrator.max_step_s",
            ),
            (
                |sc| sc.run.control_rate_hz = 3000.0,
                "run.control_rate_hz",
                "a whole number of integrator.dt_s steps",
            ),
            (
                |sc| sc.sensors.noise_std_rad = 0.1,
                "sensors.noise_std_rad",
                "0 under continuous control",
            ),
            (
                |sc| sc.actuators.delay_samples = 1,
                "actuators.delay_samples",
                "0 under continuous control",
            ),
        ];
        for (edit, key, words) in cases {
            let mut sc = Scenario::paper();
            edit(&mut sc);
            match sc.validate() {
                Err(SimError::OutOfRange {
                    key: named,
                    allowed,
                    ..
                }) => {
                    assert_eq!(named, key);
                    assert!(allowed.contains(words), "{key}: {allowed}");
                }
                other => panic!("{key}: {other:?}"),
            }
        }
        // Sampled, the noise and the delay are fine; so is a period of whole steps.
        let mut sc = Scenario::paper();
        sc.run.control_rate_hz = 2500.0;
        sc.sensors.noise_std_rad = 0.1;
        sc.actuators.delay_samples = 1;
        assert!(sc.validate().is_ok());
    }
}
