//! Points of the mechanism's bodies and their Jacobians `Jpq` (eq. 15).
//!
//! Every point of every body is `base + Σ_k L_k·e(q_{c_k} + δ_k)`: a fixed base point plus at
//! most three rotating terms, each depending on a single coordinate of q. So column `c_k` of
//! `Jpq` is `L_k·e'(q_{c_k} + δ_k)` and the acceleration bias is
//! `J̇pq·q̇ = −Σ_k L_k·e(q_{c_k} + δ_k)·q̇_{c_k}²`.

use nalgebra::{SMatrix, SVector, Vector2};
use rrr3_geometry::{Leg, Manipulator, Trig};

/// The seven rigid bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyId {
    /// Active link of a leg, frame at its base pivot `b_i`, x axis along `e(θ_i)`.
    Active(Leg),
    /// Passive link of a leg, frame at its elbow, x axis along `e(φ_i)`.
    Passive(Leg),
    /// The platform, frame at `p1`, x axis along `e(α)` (p1→p2).
    Platform,
}

impl BodyId {
    /// Index in q of the body's rotation angle.
    pub fn angle_index(self) -> usize {
        match self {
            BodyId::Active(l) => l.index(),
            BodyId::Passive(l) => 3 + l.index(),
            BodyId::Platform => 6,
        }
    }
}

/// One rotating term `L·e(q_c + δ)` of a point's position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainTerm {
    /// Index of the coordinate in q.
    pub coord: usize,
    /// Length `L`, metres.
    pub length_m: f64,
    /// `cos δ`.
    pub cos_off: f64,
    /// `sin δ`.
    pub sin_off: f64,
}

impl ChainTerm {
    fn new(coord: usize, local: [f64; 2]) -> Self {
        let len = local[0].hypot(local[1]);
        let (c, s) = if len > 0.0 {
            (local[0] / len, local[1] / len)
        } else {
            (1.0, 0.0)
        };
        Self {
            coord,
            length_m: len,
            cos_off: c,
            sin_off: s,
        }
    }
    /// `L·e(q_c + δ)`.
    #[inline]
    pub fn vector(&self, t: &Trig) -> [f64; 2] {
        let (c, s) = (t.c[self.coord], t.s[self.coord]);
        [
            self.length_m * (c * self.cos_off - s * self.sin_off),
            self.length_m * (s * self.cos_off + c * self.sin_off),
        ]
    }
}

/// A point fixed in one body, written as a chain from a base pivot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointChain {
    /// The base pivot the chain starts from.
    pub base_m: [f64; 2],
    terms: [ChainTerm; 3],
    n: usize,
}

impl PointChain {
    /// The point at `local` (metres, in the body's frame, see [`BodyId`]) of `body`.
    /// Platform points are written through leg `through_leg`: on the constraint manifold
    /// every leg gives the same point and the same `Jpq·Jqθ`.
    pub fn new(m: &Manipulator, body: BodyId, local: [f64; 2], through_leg: Leg) -> Self {
        let z = ChainTerm::new(0, [0.0, 0.0]);
        match body {
            BodyId::Active(leg) => {
                let i = leg.index();
                Self {
                    base_m: m.base(i),
                    terms: [ChainTerm::new(i, local), z, z],
                    n: 1,
                }
            }
            BodyId::Passive(leg) => {
                let i = leg.index();
                Self {
                    base_m: m.base(i),
                    terms: [
                        ChainTerm::new(i, [m.l(i), 0.0]),
                        ChainTerm::new(3 + i, local),
                        z,
                    ],
                    n: 2,
                }
            }
            BodyId::Platform => {
                let j = through_leg.index();
                let v = m.vertex(j);
                Self {
                    base_m: m.base(j),
                    terms: [
                        ChainTerm::new(j, [m.l(j), 0.0]),
                        ChainTerm::new(3 + j, [m.r(j), 0.0]),
                        ChainTerm::new(6, [local[0] - v[0], local[1] - v[1]]),
                    ],
                    n: 3,
                }
            }
        }
    }

    /// The platform centroid, the tracked point of the task (`docs/model.md` §1.2), through leg 1.
    pub fn centroid(m: &Manipulator) -> Self {
        Self::new(m, BodyId::Platform, m.centroid_local(), Leg::One)
    }

    /// The rotating terms.
    #[inline]
    pub fn terms(&self) -> &[ChainTerm] {
        &self.terms[..self.n]
    }

    /// Position of the point.
    #[inline]
    pub fn position(&self, t: &Trig) -> [f64; 2] {
        let mut p = self.base_m;
        for term in self.terms() {
            let v = term.vector(t);
            p[0] += v[0];
            p[1] += v[1];
        }
        p
    }

    /// `Jpq = ∂p/∂q` (2×7, eq. 15).
    #[inline]
    pub fn jacobian(&self, t: &Trig) -> SMatrix<f64, 2, 7> {
        let mut j = SMatrix::<f64, 2, 7>::zeros();
        for term in self.terms() {
            let v = term.vector(t);
            j[(0, term.coord)] += -v[1];
            j[(1, term.coord)] += v[0];
        }
        j
    }

    /// `J̇pq·q̇ = −Σ L·e(·)·q̇_c²`.
    #[inline]
    pub fn bias(&self, t: &Trig, q_dot: &SVector<f64, 7>) -> Vector2<f64> {
        let mut b = Vector2::zeros();
        for term in self.terms() {
            let v = term.vector(t);
            let w2 = q_dot[term.coord] * q_dot[term.coord];
            b[0] -= v[0] * w2;
            b[1] -= v[1] * w2;
        }
        b
    }
}
