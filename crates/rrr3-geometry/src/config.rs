//! Poses, working modes and configurations.

use std::fmt;
use std::str::FromStr;

use nalgebra::{SVector, Vector3, Vector4};

use crate::GeometryError;

/// `2π/3`, the angle between consecutive platform edges (eqs. 3–4).
pub const TWO_PI_3: f64 = 2.0 * std::f64::consts::FRAC_PI_3;

/// `sin(2π/3) = √3/2`.
pub const SIN_TWO_PI_3: f64 = 0.866_025_403_784_438_6;

/// A platform pose: the centroid `pc = (x, y)` and the orientation `α` of edge p1→p2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// x of the platform centroid, metres.
    pub x_m: f64,
    /// y of the platform centroid, metres.
    pub y_m: f64,
    /// Orientation α of the platform (direction of p1→p2), radians.
    pub alpha_rad: f64,
}

/// The sign of `sin(φ_i − θ_i)` for one leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sign {
    /// `+`: the passive link turns counter-clockwise from the active link.
    Plus,
    /// `−`: the passive link turns clockwise from the active link.
    Minus,
}

impl Sign {
    /// `+1.0` or `−1.0`.
    #[inline]
    pub fn value(self) -> f64 {
        match self {
            Sign::Plus => 1.0,
            Sign::Minus => -1.0,
        }
    }
    /// The sign of `x` (`+` for `x ≥ 0`).
    #[inline]
    pub fn of(x: f64) -> Self {
        if x >= 0.0 { Sign::Plus } else { Sign::Minus }
    }
    fn symbol(self) -> char {
        match self {
            Sign::Plus => '+',
            Sign::Minus => '-',
        }
    }
}

/// One of the three legs. Displayed 1-based, as in the paper (`leg 1`); [`Leg::index`] is
/// the 0-based index into per-leg arrays. A leg number from outside (a file, Python) goes
/// through [`Leg::from_number`], which says `None` instead of clamping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Leg {
    /// Leg 1 (index 0), from base pivot b1.
    One,
    /// Leg 2 (index 1), from base pivot b2.
    Two,
    /// Leg 3 (index 2), from base pivot b3.
    Three,
}

impl Leg {
    /// The three legs, in order.
    pub const ALL: [Leg; 3] = [Leg::One, Leg::Two, Leg::Three];

    /// The leg of 0-based index `i`, or `None` unless `i < 3`.
    #[inline]
    pub fn from_index(i: usize) -> Option<Leg> {
        Leg::ALL.get(i).copied()
    }

    /// The leg of 1-based number `n`, or `None` unless `n` is 1, 2 or 3.
    #[inline]
    pub fn from_number(n: usize) -> Option<Leg> {
        n.checked_sub(1).and_then(Leg::from_index)
    }

    /// The 0-based index into per-leg arrays.
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The 1-based number, as in the paper.
    #[inline]
    pub fn number(self) -> usize {
        self as usize + 1
    }
}

impl fmt::Display for Leg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.number())
    }
}

/// The working mode: one [`Sign`] per leg (`docs/model.md` §2.2). Written `+-+` or `+,-,+`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct WorkingMode(pub [Sign; 3]);

impl WorkingMode {
    /// The paper preset's mode `(+, −, +)` (why this one: `docs/conventions.md`).
    pub const PAPER: WorkingMode = WorkingMode([Sign::Plus, Sign::Minus, Sign::Plus]);

    /// All eight working modes, `+++` first.
    pub fn all() -> [WorkingMode; 8] {
        let mut out = [WorkingMode([Sign::Plus; 3]); 8];
        for (k, m) in out.iter_mut().enumerate() {
            for i in 0..3 {
                if (k >> (2 - i)) & 1 == 1 {
                    m.0[i] = Sign::Minus;
                }
            }
        }
        out
    }

    /// The sign of `leg`.
    #[inline]
    pub fn sign(self, leg: Leg) -> Sign {
        self.0[leg.index()]
    }

    /// The legs whose sign differs between `self` and `other`, in order (the legs that passed
    /// a type-I singularity between the two).
    pub fn legs_differing(self, other: WorkingMode) -> impl Iterator<Item = Leg> {
        Leg::ALL
            .into_iter()
            .filter(move |&l| self.sign(l) != other.sign(l))
    }

    /// The working mode from cached cosines and sines: `sign(sin(φ_i − θ_i))`.
    #[inline]
    pub fn of_trig(t: &Trig) -> Self {
        let mut s = [Sign::Plus; 3];
        for i in 0..3 {
            s[i] = Sign::of(t.s[3 + i] * t.c[i] - t.c[3 + i] * t.s[i]);
        }
        WorkingMode(s)
    }

    /// The working mode of a configuration: `sign(sin(φ_i − θ_i))`.
    pub fn of(q: &Configuration) -> Self {
        let mut s = [Sign::Plus; 3];
        for i in 0..3 {
            s[i] = Sign::of((q.phi[i] - q.theta[i]).sin());
        }
        WorkingMode(s)
    }
}

impl fmt::Display for WorkingMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for s in self.0 {
            write!(f, "{}", s.symbol())?;
        }
        Ok(())
    }
}

impl FromStr for WorkingMode {
    type Err = GeometryError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || GeometryError::BadWorkingMode {
            text: text.to_string(),
        };
        let signs: Vec<char> = text
            .chars()
            .filter(|c| !c.is_whitespace() && *c != ',' && *c != '(' && *c != ')')
            .collect();
        // With commas, every comma-separated item must be exactly one sign.
        if text.contains(',')
            && text
                .split(',')
                .any(|p| p.trim().trim_matches(['(', ')']).chars().count() != 1)
        {
            return Err(bad());
        }
        if signs.len() != 3 {
            return Err(bad());
        }
        let mut out = [Sign::Plus; 3];
        for (i, c) in signs.iter().enumerate() {
            out[i] = match c {
                '+' => Sign::Plus,
                '-' | '\u{2212}' => Sign::Minus,
                _ => return Err(bad()),
            };
        }
        Ok(WorkingMode(out))
    }
}

/// A configuration `q = (θ1, θ2, θ3, φ1, φ2, φ3, α)` (`docs/model.md` §1.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Configuration {
    /// Active joint angles θ (absolute), radians.
    pub theta: Vector3<f64>,
    /// Passive link angles φ1..φ3 (absolute), radians.
    pub phi: Vector3<f64>,
    /// Platform orientation α, radians.
    pub alpha: f64,
}

impl Configuration {
    /// The 7-vector q.
    pub fn q(&self) -> SVector<f64, 7> {
        SVector::<f64, 7>::from_column_slice(&[
            self.theta[0],
            self.theta[1],
            self.theta[2],
            self.phi[0],
            self.phi[1],
            self.phi[2],
            self.alpha,
        ])
    }
    /// Builds a configuration from a 7-vector q.
    pub fn from_q(q: &SVector<f64, 7>) -> Self {
        Self {
            theta: Vector3::new(q[0], q[1], q[2]),
            phi: Vector3::new(q[3], q[4], q[5]),
            alpha: q[6],
        }
    }
    /// The passive 4-vector `φ_p = (φ1, φ2, φ3, α)`.
    pub fn phi_p(&self) -> Vector4<f64> {
        Vector4::new(self.phi[0], self.phi[1], self.phi[2], self.alpha)
    }
    /// Replaces the passive part with `φ_p`.
    pub fn with_phi_p(&self, p: &Vector4<f64>) -> Self {
        Self {
            theta: self.theta,
            phi: Vector3::new(p[0], p[1], p[2]),
            alpha: p[3],
        }
    }
}

/// Cosines and sines of every angle of q, computed once and shared by all formulas.
///
/// Index order is q's: `0..3` θ, `3..6` φ, `6` α.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trig {
    /// `cos q_k`.
    pub c: [f64; 7],
    /// `sin q_k`.
    pub s: [f64; 7],
}

impl Trig {
    /// Evaluates all seven `sin_cos`.
    #[inline]
    pub fn new(q: &Configuration) -> Self {
        let mut c = [0.0; 7];
        let mut s = [0.0; 7];
        for i in 0..3 {
            (s[i], c[i]) = q.theta[i].sin_cos();
            (s[3 + i], c[3 + i]) = q.phi[i].sin_cos();
        }
        (s[6], c[6]) = q.alpha.sin_cos();
        Self { c, s }
    }
    /// Rotates the cached `(cos, sin)` of angle `k` by a small increment `d`, exactly to
    /// rounding for `|d| ≤ 1e-2`; larger increments fall back to `sin_cos`. The Taylor series
    /// of `sin d` and `cos d` is cut where its first omitted term falls below rounding
    /// (relative 1e-17, against ε = 1.1e-16), in three tiers:
    /// - `|d| ≤ 1e-8` (a Newton correction): `sin d = d` (omitted `d²/6 ≤ 1.7e-17`),
    ///   `cos d = 1 − d²/2` (omitted `d⁴/24 ≤ 4e-34`);
    /// - `|d| ≤ 1e-4` (a step's increment): to `d³/6` and `d⁴/24` (omitted `d⁴/120 ≤ 8e-19`,
    ///   `d⁶/720 ≤ 1.4e-27`);
    /// - `|d| ≤ 1e-2`: to 7th order (omitted `d⁸/8! ≤ 2.5e-21`).
    #[inline]
    pub fn rotate(&mut self, k: usize, angle: f64, d: f64) {
        let ad = d.abs();
        let d2 = d * d;
        let (sd, cd) = if ad <= 1e-8 {
            (d, 1.0 - 0.5 * d2)
        } else if ad <= 1e-4 {
            (
                d * (1.0 - d2 * (1.0 / 6.0)),
                1.0 - d2 * (0.5 - d2 * (1.0 / 24.0)),
            )
        } else if ad <= 1e-2 {
            (
                d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0))),
                1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0)),
            )
        } else {
            (self.s[k], self.c[k]) = angle.sin_cos();
            return;
        };
        let (c, s) = (self.c[k], self.s[k]);
        self.c[k] = c * cd - s * sd;
        self.s[k] = s * cd + c * sd;
    }

    /// `e(q_k) = (cos, sin)`.
    #[inline]
    pub fn e(&self, k: usize) -> [f64; 2] {
        [self.c[k], self.s[k]]
    }
    /// `e(α + 2π/3)`, from the cached α by a fixed rotation.
    #[inline]
    pub fn e_alpha_2pi3(&self) -> [f64; 2] {
        // cos(2π/3) = −1/2, sin(2π/3) = √3/2
        let (s0, c0) = (SIN_TWO_PI_3, -0.5);
        [
            self.c[6] * c0 - self.s[6] * s0,
            self.s[6] * c0 + self.c[6] * s0,
        ]
    }
}

/// Wraps an angle to `(−π, π]`.
#[inline]
pub fn wrap_angle(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // The common case (a step's increment) is already in range: returned exactly, without
    // the `fmod` of `rem_euclid` (and without its rounding of x + 2π − 2π for x < 0).
    if x > -PI && x <= PI {
        return x;
    }
    let mut y = x.rem_euclid(TAU);
    if y > PI {
        y -= TAU;
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn working_mode_parses_both_spellings_and_round_trips() {
        let a: WorkingMode = "+-+".parse().unwrap();
        let b: WorkingMode = "+,-,+".parse().unwrap();
        assert_eq!(a, WorkingMode::PAPER);
        assert_eq!(b, WorkingMode::PAPER);
        for m in WorkingMode::all() {
            assert_eq!(m.to_string().parse::<WorkingMode>().unwrap(), m);
        }
        for bad in ["", "++", "++++", "+x+", "+,-+", "abc"] {
            assert!(bad.parse::<WorkingMode>().is_err(), "{bad}");
        }
    }

    #[test]
    fn small_rotations_match_sin_cos_to_rounding() {
        let q = Configuration {
            theta: nalgebra::Vector3::new(0.3, -2.0, 3.1),
            phi: nalgebra::Vector3::new(1.0, -0.5, 2.5),
            alpha: -1.2,
        };
        for d in [1e-9, -3e-6, 4e-4, -9e-3, 0.2] {
            let mut t = Trig::new(&q);
            let mut q2 = q;
            q2.phi[1] += d;
            t.rotate(4, q2.phi[1], d);
            let exact = Trig::new(&q2);
            // A few ulps of a value ≤ 1: the rotation's own rounding.
            assert!((t.c[4] - exact.c[4]).abs() < 4.0 * f64::EPSILON, "{d}");
            assert!((t.s[4] - exact.s[4]).abs() < 4.0 * f64::EPSILON, "{d}");
        }
    }

    #[test]
    fn legs_number_one_based_and_reject_out_of_range() {
        for (i, l) in Leg::ALL.into_iter().enumerate() {
            assert_eq!(l.index(), i);
            assert_eq!(Leg::from_index(i), Some(l));
            assert_eq!(Leg::from_number(i + 1), Some(l));
            assert_eq!(l.to_string(), (i + 1).to_string());
        }
        assert_eq!(Leg::from_index(3), None);
        assert_eq!(Leg::from_number(0), None);
        assert_eq!(Leg::from_number(4), None);
        let a: WorkingMode = "+-+".parse().unwrap();
        let b: WorkingMode = "--+".parse().unwrap();
        assert_eq!(a.legs_differing(b).collect::<Vec<_>>(), vec![Leg::One]);
        assert_eq!(a.legs_differing(a).count(), 0);
    }

    #[test]
    fn all_modes_are_distinct() {
        let all = WorkingMode::all();
        for i in 0..8 {
            for j in 0..i {
                assert_ne!(all[i], all[j]);
            }
        }
    }
}
