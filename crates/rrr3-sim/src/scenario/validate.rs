//! The checks of a scenario's values that its types do not make (ranges, the base, the
//! paths), each error naming the key.

use super::*;

pub(super) fn range_err(
    key: &str,
    value: impl std::fmt::Display,
    allowed: &'static str,
) -> SimError {
    SimError::OutOfRange {
        key: key.to_string(),
        value: value.to_string(),
        allowed,
    }
}

pub(super) fn positive(key: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(range_err(key, v, "a finite number > 0"))
    }
}

pub(super) fn finite(key: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(range_err(key, v, "a finite number"))
    }
}

impl Scenario {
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
        positive("plant.platform_mass_scale", self.plant.platform_mass_scale)?;
        positive("plant.link_mass_scale", self.plant.link_mass_scale)?;
        self.validate_robustness()
    }

    pub(super) fn validate_base(&self) -> Result<(), SimError> {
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
}
