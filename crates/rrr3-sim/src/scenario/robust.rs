//! `[plant]`, `[sensors]`, `[actuators]`: the robustness options and the plant's mechanism
//! (their checks are in `validate.rs`).

use super::bound::Key;
use super::*;

/// One value for each of the three legs, or one for all of them: `x = 0.01` or
/// `x = [0.01, -0.02, 0.0]` in a file (so a sweep can set all three with one number).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerLeg {
    /// The same value for every leg.
    All(f64),
    /// One value per leg, legs 1, 2, 3.
    Each([f64; 3]),
}

impl PerLeg {
    /// The three values.
    pub fn values(self) -> [f64; 3] {
        match self {
            PerLeg::All(v) => [v; 3],
            PerLeg::Each(v) => v,
        }
    }

    /// The key of leg `i` (0-based) for an error message: `key[i]`, or `key` for one value.
    pub(super) fn key(self, name: &'static str, i: usize) -> Key {
        match self {
            PerLeg::All(_) => Key::new(name),
            PerLeg::Each(_) => Key::new(name).at(i),
        }
    }
}

/// The plant's parameters relative to the controller's model (1.0 and 0.0: the exact model,
/// the paper's assumption). The scales multiply: a passive link's plant mass is the model's
/// times `link_mass_scale` times `passive_mass_scale`. The length errors make the plant's
/// geometry its own (kinematic calibration error): it then has its own FK and loop closure,
/// while the controller keeps the model's (`docs/model.md` §9.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Multiplier on the platform's mass and inertia (a payload, say).
    pub platform_mass_scale: f64,
    /// Multiplier on every link's mass and inertia.
    pub link_mass_scale: f64,
    /// Multiplier on each active link's mass (not its inertia).
    pub active_mass_scale: PerLeg,
    /// Multiplier on each active link's inertia.
    pub active_inertia_scale: PerLeg,
    /// Multiplier on each passive link's mass (not its inertia).
    pub passive_mass_scale: PerLeg,
    /// Multiplier on each passive link's inertia.
    pub passive_inertia_scale: PerLeg,
    /// Multiplier on the platform's inertia (on top of `platform_mass_scale`).
    pub platform_inertia_scale: f64,
    /// Plant's active link length minus the model's, per leg, metres.
    pub active_length_error_m: PerLeg,
    /// Plant's passive link length minus the model's, per leg, metres.
    pub passive_length_error_m: PerLeg,
    /// Plant's platform side minus the model's, metres.
    pub platform_side_error_m: f64,
}

/// The sensors between the plant and the controller: what it measures of θ and θ̇.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsConfig {
    /// Standard deviation of the Gaussian noise on each measured θ_i, radians (0: none).
    /// Drawn once per control sample, so it needs `run.control_rate_hz > 0`.
    pub noise_std_rad: f64,
    /// Standard deviation of the Gaussian noise on each measured θ̇_i, rad/s (0: none);
    /// needs `run.control_rate_hz > 0`.
    pub rate_noise_std_rad_s: f64,
    /// Seed of the noise (the same seed gives the same run bit for bit).
    pub seed: u64,
    /// Encoder counts per revolution: the measured θ is rounded to the encoder's grid
    /// (0: no quantisation).
    pub counts_per_rev: u32,
}

/// The motors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorsConfig {
    /// Largest |τ_i| each motor gives, N·m, per leg or one for all (0: no limit); larger
    /// commands saturate. The summary reports the time each joint spent saturated.
    pub torque_limit_nm: PerLeg,
    /// The controller's output reaches the motors this many control samples late (0: at
    /// once); needs `run.control_rate_hz > 0`.
    pub delay_samples: usize,
}

impl Default for SensorsConfig {
    fn default() -> Self {
        Self {
            noise_std_rad: 0.0,
            rate_noise_std_rad_s: 0.0,
            seed: 0,
            counts_per_rev: 0,
        }
    }
}

impl Default for ActuatorsConfig {
    fn default() -> Self {
        Self {
            torque_limit_nm: PerLeg::All(0.0),
            delay_samples: 0,
        }
    }
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            platform_mass_scale: 1.0,
            link_mass_scale: 1.0,
            active_mass_scale: PerLeg::All(1.0),
            active_inertia_scale: PerLeg::All(1.0),
            passive_mass_scale: PerLeg::All(1.0),
            passive_inertia_scale: PerLeg::All(1.0),
            platform_inertia_scale: 1.0,
            active_length_error_m: PerLeg::All(0.0),
            passive_length_error_m: PerLeg::All(0.0),
            platform_side_error_m: 0.0,
        }
    }
}

impl Scenario {
    /// The sensors and actuators of the run ([`Simulation::robustness`]).
    pub fn robustness(&self) -> Robustness {
        let s = &self.sensors;
        Robustness {
            sensors: Sensors {
                noise_std_rad: s.noise_std_rad,
                rate_noise_std_rad_s: s.rate_noise_std_rad_s,
                seed: s.seed,
                counts_per_rev: s.counts_per_rev,
            },
            actuators: Actuators {
                torque_limit_nm: self
                    .actuators
                    .torque_limit_nm
                    .values()
                    .map(|l| if l > 0.0 { l } else { f64::INFINITY }),
                delay_samples: self.actuators.delay_samples,
            },
        }
    }

    /// The plant's mechanism: the scenario's with `[plant]`'s scales and errors applied;
    /// `None` when they are all exact (the plant is the model).
    ///
    /// # Errors
    /// [`SimError::Plant`] if the changed mechanism is not valid.
    pub fn plant_manipulator(&self) -> Result<Option<Manipulator>, SimError> {
        let pl = &self.plant;
        let mut spec = self.manipulator_spec()?;
        let nominal = spec.clone();
        let (am, ai) = (
            pl.active_mass_scale.values(),
            pl.active_inertia_scale.values(),
        );
        let (pm, pi) = (
            pl.passive_mass_scale.values(),
            pl.passive_inertia_scale.values(),
        );
        let (al, plen) = (
            pl.active_length_error_m.values(),
            pl.passive_length_error_m.values(),
        );
        for i in 0..3 {
            let b = &mut spec.active_body[i];
            b.mass_kg *= pl.link_mass_scale * am[i];
            b.inertia_kg_m2 *= pl.link_mass_scale * ai[i];
            let b = &mut spec.passive_body[i];
            b.mass_kg *= pl.link_mass_scale * pm[i];
            b.inertia_kg_m2 *= pl.link_mass_scale * pi[i];
            spec.active_length_m[i] += al[i];
            spec.passive_length_m[i] += plen[i];
        }
        spec.platform_body.mass_kg *= pl.platform_mass_scale;
        spec.platform_body.inertia_kg_m2 *= pl.platform_mass_scale * pl.platform_inertia_scale;
        spec.platform_side_m += pl.platform_side_error_m;
        if spec == nominal {
            return Ok(None);
        }
        Ok(Some(Manipulator::new(spec).map_err(SimError::Plant)?))
    }
}
