//! Robustness options: what stands between the controller and the plant
//! (`docs/model.md` §9.3, `docs/robustness.md`).
//!
//! - **Sensors** ([`Sensors`]): Gaussian noise on the measured θ and θ̇, drawn once per
//!   control sample from a counter-based generator (the same seed and sample index give the
//!   same draw, whatever the integrator does between samples), and encoder quantisation of θ.
//! - **Actuators** ([`Actuators`]): a torque limit per joint (saturation) and a delay of a
//!   whole number of control samples.
//!
//! Plant errors (masses, inertias, link lengths) are the plant's own [`rrr3_dynamics::Model`]
//! ([`crate::Simulation::plant`]); the start offset is where [`crate::Scenario::build`] puts
//! the start configuration. None of these touches the controller's model.

use std::collections::VecDeque;

use nalgebra::Vector3;
use rrr3_control::ControlOutput;
use rrr3_geometry::{Configuration, Manipulator, WorkingMode, forward_kinematics_all};

/// The sensors between the plant and the controller. [`Sensors::EXACT`] (the default) passes
/// θ and θ̇ through untouched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Standard deviation of the Gaussian noise added to each measured θ_i, radians (0: none).
    /// Drawn at each control sample; ignored under continuous control (the scenario rejects
    /// that combination).
    pub noise_std_rad: f64,
    /// Standard deviation of the Gaussian noise added to each measured θ̇_i, rad/s (0: none),
    /// drawn as `noise_std_rad`.
    pub rate_noise_std_rad_s: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Encoder resolution, counts per revolution (0: no quantisation): the measured θ is
    /// rounded to the nearest multiple of `2π / counts_per_rev`, after the noise is added.
    pub counts_per_rev: u32,
}

impl Sensors {
    /// Perfect sensors: the controller sees the plant's θ and θ̇.
    pub const EXACT: Sensors = Sensors {
        noise_std_rad: 0.0,
        rate_noise_std_rad_s: 0.0,
        seed: 0,
        counts_per_rev: 0,
    };

    /// Whether the measurement equals the plant's state.
    pub fn is_exact(&self) -> bool {
        self.noise_std_rad == 0.0 && self.rate_noise_std_rad_s == 0.0 && self.counts_per_rev == 0
    }

    /// The measured `(θ, θ̇)` at control sample `sample` (the index of the sample instant,
    /// `round(t·rate)`; continuous control passes `None` and gets no noise).
    pub fn measure(
        &self,
        sample: Option<u64>,
        theta: &Vector3<f64>,
        theta_dot: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let mut th = *theta;
        let mut thd = *theta_dot;
        if let Some(k) = sample
            && (self.noise_std_rad > 0.0 || self.rate_noise_std_rad_s > 0.0)
        {
            let z = normal6(self.seed, k);
            for j in 0..3 {
                th[j] += self.noise_std_rad * z[j];
                thd[j] += self.rate_noise_std_rad_s * z[3 + j];
            }
        }
        if self.counts_per_rev > 0 {
            th = th.map(|v| quantise(v, self.counts_per_rev));
        }
        (th, thd)
    }
}

impl Default for Sensors {
    fn default() -> Self {
        Self::EXACT
    }
}

/// The actuators between the controller and the plant. [`Actuators::IDEAL`] (the default)
/// applies every commanded torque at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuators {
    /// Largest |τ_i| each motor gives, N·m (`f64::INFINITY`: no limit); a larger command is
    /// clipped to ±limit.
    pub torque_limit_nm: [f64; 3],
    /// The controller's output reaches the motors this many control samples late (0: at
    /// once). Before the first output arrives the motors give no torque. Ignored under
    /// continuous control (the scenario rejects that combination).
    pub delay_samples: usize,
}

impl Actuators {
    /// No limit, no delay.
    pub const IDEAL: Actuators = Actuators {
        torque_limit_nm: [f64::INFINITY; 3],
        delay_samples: 0,
    };

    /// The applied torque of a command, and which joints were clipped.
    #[inline]
    pub fn saturate(&self, tau: &Vector3<f64>) -> (Vector3<f64>, [bool; 3]) {
        let mut out = *tau;
        let mut sat = [false; 3];
        for j in 0..3 {
            let lim = self.torque_limit_nm[j];
            if out[j].abs() > lim {
                out[j] = lim.copysign(out[j]);
                sat[j] = true;
            }
        }
        (out, sat)
    }
}

impl Default for Actuators {
    fn default() -> Self {
        Self::IDEAL
    }
}

/// Everything between the controller and the plant ([`crate::Simulation::robustness`]);
/// the default is the paper's ideal loop.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Robustness {
    /// What the controller measures.
    pub sensors: Sensors,
    /// What the motors apply.
    pub actuators: Actuators,
}

/// `θ` rounded to the nearest count of an encoder with `counts` counts per revolution.
#[inline]
pub(crate) fn quantise(theta: f64, counts: u32) -> f64 {
    let step = std::f64::consts::TAU / f64::from(counts);
    (theta / step).round() * step
}

/// SplitMix64's output function (Steele, Lea & Flood 2014).
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// Six independent standard normal draws for sample `k` of the stream `seed`: a SplitMix64
/// stream started at a mix of `(seed, k)`, three Box–Muller pairs. A pure function of
/// `(seed, k)`, so a run's noise does not depend on how many stages the integrator evaluates.
pub(crate) fn normal6(seed: u64, k: u64) -> [f64; 6] {
    let mut state = mix64(seed ^ mix64(k.wrapping_add(GOLDEN_GAMMA)));
    let mut next = || {
        state = state.wrapping_add(GOLDEN_GAMMA);
        mix64(state)
    };
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    let mut z = [0.0; 6];
    for p in 0..3 {
        // u1 in (0, 1] (so ln u1 is finite), u2 in [0, 1).
        let u1 = ((next() >> 11) + 1) as f64 * SCALE;
        let u2 = (next() >> 11) as f64 * SCALE;
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        z[2 * p] = r * c;
        z[2 * p + 1] = r * s;
    }
    z
}

/// The controller's outputs on their way to the motors, `delay_samples` deep.
#[derive(Debug, Clone)]
pub(crate) struct DelayLine(VecDeque<ControlOutput>);

impl DelayLine {
    /// A line `n ≥ 1` deep whose first `n − 1` outputs are zero torque and whose last is
    /// `first`, the output of sample 0 (which reaches the motors at sample n).
    pub(crate) fn new(n: usize, first: ControlOutput) -> Self {
        let mut q = VecDeque::with_capacity(n + 1);
        q.extend(std::iter::repeat_n(ControlOutput::default(), n - 1));
        q.push_back(first);
        Self(q)
    }

    /// The output that reaches the motors at the next sample.
    pub(crate) fn front(&self) -> &ControlOutput {
        self.0.front().expect("a delay line is never empty")
    }

    /// At a sample: the front went to the motors; `fresh`, computed now, joins the back.
    pub(crate) fn advance(&mut self, fresh: ControlOutput) {
        self.0.pop_front();
        self.0.push_back(fresh);
    }
}

/// Whether two manipulators have the same geometry (base, platform, link lengths), so that
/// the same θ gives the same configuration.
pub(crate) fn same_geometry(a: &Manipulator, b: &Manipulator) -> bool {
    let (a, b) = (a.spec(), b.spec());
    a.base_m == b.base_m
        && a.platform_side_m == b.platform_side_m
        && a.active_length_m == b.active_length_m
        && a.passive_length_m == b.passive_length_m
}

/// The plant's own configuration at the active angles of `nominal` (a configuration of the
/// controller's model): of the plant's assembly modes in `mode`, the one nearest to
/// `nominal` in (φ, α). `None` if the plant cannot be assembled there in that mode.
pub(crate) fn plant_start(
    plant: &Manipulator,
    nominal: &Configuration,
    mode: WorkingMode,
) -> Option<Configuration> {
    let (sols, _) = forward_kinematics_all(plant, &nominal.theta).ok()?;
    let wrap = |d: f64| {
        (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    let dist = |q: &Configuration| {
        (0..3)
            .map(|i| wrap(q.phi[i] - nominal.phi[i]).powi(2))
            .sum::<f64>()
            + wrap(q.alpha - nominal.alpha).powi(2)
    };
    sols.into_iter()
        .filter(|s| s.mode == mode)
        .map(|s| s.config)
        .min_by(|a, b| dist(a).total_cmp(&dist(b)))
        .map(|mut q| {
            // Continuous angles: the nearest representative of the nominal's.
            for i in 0..3 {
                q.phi[i] = nominal.phi[i] + wrap(q.phi[i] - nominal.phi[i]);
            }
            q.alpha = nominal.alpha + wrap(q.alpha - nominal.alpha);
            q
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_are_deterministic_and_standard() {
        assert_eq!(normal6(7, 42), normal6(7, 42));
        assert_ne!(normal6(7, 42), normal6(8, 42));
        assert_ne!(normal6(7, 42), normal6(7, 43));
        // 6·N draws: the sample mean has standard error 1/√(6N), the sample variance
        // √(2/(6N)); 5 standard errors is a false-alarm rate below 1e-6.
        let n = 50_000u64;
        let (mut s1, mut s2) = (0.0, 0.0);
        for k in 0..n {
            for z in normal6(1, k) {
                s1 += z;
                s2 += z * z;
            }
        }
        let m = (6 * n) as f64;
        let mean = s1 / m;
        let var = s2 / m - mean * mean;
        assert!(mean.abs() < 5.0 / m.sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / m).sqrt(), "variance {var}");
    }

    #[test]
    fn quantisation_rounds_to_the_encoder_grid() {
        let counts = 4096;
        let step = std::f64::consts::TAU / 4096.0;
        for i in 0..1000 {
            let th = -3.0 + 0.006_123 * i as f64;
            let q = quantise(th, counts);
            let n = q / step;
            // On the grid to rounding, and the nearest grid point (half a count away at most).
            assert!((n - n.round()).abs() < 1e-9, "{th}: {n}");
            assert!((q - th).abs() <= 0.5 * step * (1.0 + 1e-12), "{th}: {q}");
        }
        assert_eq!(quantise(0.4 * step, counts), 0.0);
        assert_eq!(quantise(0.6 * step, counts), step);
        assert_eq!(quantise(-0.6 * step, counts), -step);
    }

    #[test]
    fn saturation_clips_to_the_limit_with_the_sign() {
        let a = Actuators {
            torque_limit_nm: [1.0, 2.0, f64::INFINITY],
            delay_samples: 0,
        };
        let (t, s) = a.saturate(&Vector3::new(-3.0, 1.5, 1e9));
        assert_eq!(t, Vector3::new(-1.0, 1.5, 1e9));
        assert_eq!(s, [true, false, false]);
    }

    #[test]
    fn a_delay_line_shifts_by_its_depth() {
        let out = |v: f64| ControlOutput {
            tau: Vector3::repeat(v),
            ..ControlOutput::default()
        };
        let n = 3;
        let mut line = DelayLine::new(n, out(0.5));
        let mut applied = Vec::new();
        for k in 1..10 {
            applied.push(line.front().tau[0]);
            line.advance(out(k as f64 + 0.5));
        }
        // Sample k applies the output of sample k − n; zero before sample n.
        assert_eq!(applied, [0.0, 0.0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5]);
    }
}
