//! `S` at one centroid over many orientations in one pass: the kernel of the corridor.
//!
//! [`SField`](crate::SField) fixes α and moves the centroid; the corridor asks the other way
//! round, `|S|` at one path point for a whole column of orientations. What depends on α alone
//! (the vertex offsets `R(α)(v_i − g)`, `e(α)`, `e(α + 2π/3)`) is laid out once per
//! orientation as a structure of arrays; what depends on the point alone (its coordinates,
//! and each leg's base, lengths and mode sign) is held in scalars. The loop over the column is
//! then straight-line arithmetic with selects instead of branches, which the compiler
//! vectorises (two lanes of SSE2 on baseline x86-64).
//!
//! The reach test is [`SField::at`](crate::SField::at)'s, on the same `|d|` with the same
//! [`REACH_SLACK_M`], so a cell is blocked here exactly where IK refuses it. The value of S
//! takes a shorter road than the scalar kernel (no angles, no unit vectors: the passive link
//! vectors of length `r_i`, and eq. 37 divided by `r1 r2 r3`), so it agrees with
//! [`SField::at`](crate::SField::at) to rounding, not bit for bit: a test holds the two to
//! `1e-13·(1 + |S|)` on random points and orientations, reachable and not, in every mode. The
//! corridor reports the margin of its profile re-evaluated by IK, never a value of this kernel.

use rrr3_geometry::{Manipulator, OrientationIk, REACH_SLACK_M, Trig, WorkingMode};

/// One leg's constants.
#[derive(Debug, Clone, Copy)]
struct LegConst {
    base: [f64; 2],
    /// `l²`, `r²`, `2 l`.
    ll: f64,
    rr: f64,
    l2: f64,
    /// The reach test's bounds, `|l − r| − slack` (at least the smallest positive f64, so
    /// that `dist ≥ lo` also refuses a vertex on its base pivot) and `l + r + slack`.
    lo: f64,
    hi: f64,
    sign: f64,
}

/// The orientation-dependent data of a column of orientations, structure of arrays.
#[derive(Debug, Clone)]
pub struct AlphaColumn {
    alphas: Vec<f64>,
    /// `off[leg][axis][j]`: `R(α_j)(v_leg − g)`.
    off: [[Vec<f64>; 2]; 3],
    /// `e(α_j)` and `e(α_j + 2π/3)`.
    ea: [Vec<f64>; 2],
    ea2: [Vec<f64>; 2],
    legs: [LegConst; 3],
    /// `1/(r1 r2 r3)`.
    inv_r123: f64,
}

impl AlphaColumn {
    /// The column of orientations `alphas` (radians, each finite) in `mode`.
    ///
    /// # Panics
    /// If an orientation is not finite (a bug of the caller: the corridor builds them).
    pub fn new(m: &Manipulator, mode: WorkingMode, alphas: &[f64]) -> Self {
        let n = alphas.len();
        let mut off: [[Vec<f64>; 2]; 3] = Default::default();
        let mut ea: [Vec<f64>; 2] = Default::default();
        let mut ea2: [Vec<f64>; 2] = Default::default();
        for v in off.iter_mut().flatten().chain(&mut ea).chain(&mut ea2) {
            v.reserve_exact(n);
        }
        for &a in alphas {
            assert!(a.is_finite(), "AlphaColumn: orientation {a} is not finite");
            let ik = OrientationIk::new(m, mode, a);
            for (leg, o) in ik.vertex_offsets().iter().enumerate() {
                off[leg][0].push(o[0]);
                off[leg][1].push(o[1]);
            }
            // e(α) exactly as OrientationIk holds it, e(α + 2π/3) as Trig forms it.
            let (s, c) = a.sin_cos();
            let mut t = Trig {
                c: [0.0; 7],
                s: [0.0; 7],
            };
            (t.c[6], t.s[6]) = (c, s);
            let e2 = t.e_alpha_2pi3();
            ea[0].push(c);
            ea[1].push(s);
            ea2[0].push(e2[0]);
            ea2[1].push(e2[1]);
        }
        let legs = std::array::from_fn(|i| {
            let (l, r) = (m.l(i), m.r(i));
            LegConst {
                base: m.base(i),
                ll: l * l,
                rr: r * r,
                l2: 2.0 * l,
                lo: ((l - r).abs() - REACH_SLACK_M).max(f64::from_bits(1)),
                hi: (l + r) + REACH_SLACK_M,
                sign: mode.0[i].value(),
            }
        });
        Self {
            alphas: alphas.to_vec(),
            off,
            ea,
            ea2,
            legs,
            inv_r123: 1.0 / (m.r(0) * m.r(1) * m.r(2)),
        }
    }

    /// The orientations, radians.
    pub fn alphas(&self) -> &[f64] {
        &self.alphas
    }

    /// Number of orientations.
    pub fn len(&self) -> usize {
        self.alphas.len()
    }

    /// Whether the column is empty.
    pub fn is_empty(&self) -> bool {
        self.alphas.is_empty()
    }

    /// `|S|` at centroid `(x, y)` for the orientations `range` of the column, into `out`
    /// (`out.len() == range.len()`): `|S|` where every leg reaches and `S·sign > 0`, `−∞`
    /// elsewhere (unreachable, the other sign, or a non-finite point).
    pub fn abs_s_signed(
        &self,
        x: f64,
        y: f64,
        sign: f64,
        range: std::ops::Range<usize>,
        out: &mut [f64],
    ) {
        assert_eq!(out.len(), range.len(), "AlphaColumn: output length");
        if !(x.is_finite() && y.is_finite()) {
            out.fill(f64::NEG_INFINITY);
            return;
        }
        let r = range;
        let [l0, l1, l2] = &self.legs;
        let (o0x, o0y) = (&self.off[0][0][r.clone()], &self.off[0][1][r.clone()]);
        let (o1x, o1y) = (&self.off[1][0][r.clone()], &self.off[1][1][r.clone()]);
        let (o2x, o2y) = (&self.off[2][0][r.clone()], &self.off[2][1][r.clone()]);
        let (eac, eas) = (&self.ea[0][r.clone()], &self.ea[1][r.clone()]);
        let (e2c, e2s) = (&self.ea2[0][r.clone()], &self.ea2[1][r.clone()]);
        let n = out.len();
        // Equal lengths up front, so that the loop below carries no bounds checks.
        let (o0x, o0y, o1x, o1y) = (&o0x[..n], &o0y[..n], &o1x[..n], &o1y[..n]);
        let (o2x, o2y, eac, eas, e2c, e2s) = (
            &o2x[..n],
            &o2y[..n],
            &eac[..n],
            &eas[..n],
            &e2c[..n],
            &e2s[..n],
        );
        let inv_r = self.inv_r123;
        for j in 0..n {
            let (ok0, u0) = passive_vec(l0, x, y, o0x[j], o0y[j]);
            let (ok1, u1) = passive_vec(l1, x, y, o1x[j], o1y[j]);
            let (ok2, u2) = passive_vec(l2, x, y, o2x[j], o2y[j]);
            // eq. 37 on the passive vectors, each of length r_i: S is linear in each unit
            // direction, so S = S(w1, w2, w3)/(r1 r2 r3).
            let s1a = u0[1] * eac[j] - u0[0] * eas[j];
            let s23 = u1[1] * u2[0] - u1[0] * u2[1];
            let s12 = u0[1] * u1[0] - u0[0] * u1[1];
            let sa3 = e2s[j] * u2[0] - e2c[j] * u2[1];
            let s = (s1a * s23 + s12 * sa3) * inv_r;
            let ok = ok0 & ok1 & ok2 & (s * sign > 0.0);
            out[j] = if ok { s.abs() } else { f64::NEG_INFINITY };
        }
    }
}

/// One leg of [`OrientationIk::trig_at`] without branches: whether the vertex is within
/// reach (the same test, on the same `|d|`), and the passive link's vector
/// `w = p_i − b_i − l·e(θ_i)`, of length `r` (garbage where out of reach).
///
/// With `k = l² + |d|² − r²` and `cos γ = k/(2 l |d|)`, `l·e(θ) = A·d + B·d⊥` where
/// `d⊥ = (d_y, −d_x)`,
/// `A = l cos γ/|d| = k/(2|d|²)` and `B = m·l sin γ/|d| = m·√((2l|d| − k)(2l|d| + k))/(2|d|²)`
/// (the factored difference of squares, exact near a stretched or folded leg, where the
/// scalar kernel's clamp of `cos γ` becomes `max(·, 0)`); so `w = (1 − A)·d − B·d⊥`.
#[inline(always)]
fn passive_vec(leg: &LegConst, x: f64, y: f64, ox: f64, oy: f64) -> (bool, [f64; 2]) {
    let p = [x + ox, y + oy];
    let d = [p[0] - leg.base[0], p[1] - leg.base[1]];
    let dist2 = d[0] * d[0] + d[1] * d[1];
    let dist = dist2.sqrt();
    // `lo` is at least the smallest positive f64, so this also refuses `dist = 0`.
    let ok = (dist >= leg.lo) & (dist <= leg.hi);
    let k = leg.ll + dist2 - leg.rr;
    let half_inv = 0.5 / dist2;
    let a = k * half_inv;
    let t = leg.l2 * dist;
    let disc = (t - k) * (t + k);
    let disc = if disc > 0.0 { disc } else { 0.0 };
    let b = leg.sign * disc.sqrt() * half_inv;
    let one_a = 1.0 - a;
    (ok, [one_a * d[0] - b * d[1], one_a * d[1] + b * d[0]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SField;

    #[test]
    fn the_column_blocks_what_ik_refuses_and_agrees_with_the_scalar_field() {
        let m = Manipulator::paper();
        let alphas: Vec<f64> = (0..97).map(|k| -3.2 + 0.066 * k as f64).collect();
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut reachable, mut blocked, mut worst, mut near_zero) = (0, 0, 0.0f64, 0);
        for mode in WorkingMode::all() {
            let col = AlphaColumn::new(&m, mode, &alphas);
            let mut out = vec![0.0; alphas.len()];
            for _ in 0..40 {
                let (x, y) = (-0.05 + 0.5 * rnd(), -0.05 + 0.5 * rnd());
                for sign in [1.0, -1.0] {
                    col.abs_s_signed(x, y, sign, 0..alphas.len(), &mut out);
                    for (j, &a) in alphas.iter().enumerate() {
                        let want = SField::new(&m, mode, a)
                            .at(x, y)
                            .filter(|s| s * sign > 0.0)
                            .map_or(f64::NEG_INFINITY, f64::abs);
                        // The same cells blocked (reach is the same test; the sign of S can
                        // differ only where |S| is at rounding level); the values to rounding.
                        let reach = SField::new(&m, mode, a).at(x, y);
                        if out[j].is_finite() != want.is_finite() {
                            let s = reach.expect("the same reach test");
                            assert!(s.abs() < 1e-13, "({x}, {y}, {a}) {mode}: S = {s:e}");
                            near_zero += 1;
                        } else if want.is_finite() {
                            let err = (out[j] - want).abs();
                            assert!(
                                err <= 1e-13 * (1.0 + want),
                                "({x}, {y}, {a}) {mode}: {err:e}"
                            );
                            worst = worst.max(err / (1.0 + want));
                        }
                        if want.is_finite() {
                            reachable += 1;
                        } else {
                            blocked += 1;
                        }
                    }
                }
            }
        }
        // Both kinds of cell are exercised.
        assert!(
            reachable > 1000 && blocked > 1000,
            "{reachable} / {blocked}"
        );
        eprintln!(
            "largest difference from SField::at: {worst:e} (relative to 1 + |S|); \
             {near_zero} cells at S = 0 to rounding"
        );
        // A sub-range gives the same values as the whole column.
        let col = AlphaColumn::new(&m, WorkingMode::PAPER, &alphas);
        let (mut all, mut part) = (vec![0.0; alphas.len()], vec![0.0; 30]);
        col.abs_s_signed(0.23, 0.2, 1.0, 0..alphas.len(), &mut all);
        col.abs_s_signed(0.23, 0.2, 1.0, 40..70, &mut part);
        assert_eq!(&all[40..70], &part[..]);
        // A non-finite point is blocked everywhere.
        col.abs_s_signed(f64::NAN, 0.2, 1.0, 0..30, &mut part);
        assert!(part.iter().all(|v| *v == f64::NEG_INFINITY));
    }
}
