//! The mechanism: base points, platform, links, masses and inertias (`docs/model.md` §1.2).

use crate::GeometryError;

/// Mass and rotational inertia of one rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Mass in kg.
    pub mass_kg: f64,
    /// Moment of inertia about the vertical axis through the mass centre, kg·m².
    pub inertia_kg_m2: f64,
}

/// Everything that defines a 3-RRR: geometry and mass properties.
///
/// Build one with [`Manipulator::new`], which validates it, or take [`Manipulator::paper`].
/// Leg `i` (0-based in code, 1-based in the paper and in messages) runs from base point
/// `base_m[i]` through an active link of length `active_length_m[i]` and a passive link of
/// length `passive_length_m[i]` to platform vertex `p_i`.
#[derive(Debug, Clone, PartialEq)]
pub struct ManipulatorSpec {
    /// Base pivots `b1, b2, b3` in metres.
    pub base_m: [[f64; 2]; 3],
    /// Side `a` of the equilateral platform, metres.
    pub platform_side_m: f64,
    /// Active link lengths `l_i`, metres.
    pub active_length_m: [f64; 3],
    /// Passive link lengths `r_i`, metres.
    pub passive_length_m: [f64; 3],
    /// Active links (uniform rods; mass centre at the midpoint).
    pub active_body: [Body; 3],
    /// Passive links (uniform rods; mass centre at the midpoint).
    pub passive_body: [Body; 3],
    /// Platform (mass centre at its centroid).
    pub platform_body: Body,
}

/// A validated manipulator, with a few derived quantities cached.
#[derive(Debug, Clone, PartialEq)]
pub struct Manipulator {
    spec: ManipulatorSpec,
    /// Platform vertices in the platform frame (p1 at the origin, p2 on the x axis).
    vertex: [[f64; 2]; 3],
}

/// Smallest accepted base-triangle area relative to the square of its longest side.
pub const MIN_BASE_AREA_RATIO: f64 = 1e-6;

impl ManipulatorSpec {
    /// The manipulator of the paper's section 5 with the equilateral base (`docs/model.md` §1.2):
    /// `b = 0.54`, `a = b/4`, `l = 1/4`, `r = 1/6`, the paper's masses and inertias.
    pub fn paper() -> Self {
        let b = 0.54;
        let active = Body {
            mass_kg: 0.4680,
            inertia_kg_m2: 0.0024,
        };
        let passive = Body {
            mass_kg: 0.3120,
            inertia_kg_m2: 0.0007,
        };
        Self {
            base_m: [[0.0, 0.0], [b, 0.0], [b / 2.0, b * 3f64.sqrt() / 2.0]],
            platform_side_m: b / 4.0,
            active_length_m: [0.25; 3],
            passive_length_m: [1.0 / 6.0; 3],
            active_body: [active; 3],
            passive_body: [passive; 3],
            platform_body: Body {
                mass_kg: 0.2340,
                inertia_kg_m2: 0.0003,
            },
        }
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GeometryError::NonPositive { field, value })
    }
}

const ACTIVE_L: [&str; 3] = [
    "active_length_m[1]",
    "active_length_m[2]",
    "active_length_m[3]",
];
const PASSIVE_L: [&str; 3] = [
    "passive_length_m[1]",
    "passive_length_m[2]",
    "passive_length_m[3]",
];
const ACTIVE_M: [&str; 3] = [
    "active_mass_kg[1]",
    "active_mass_kg[2]",
    "active_mass_kg[3]",
];
const ACTIVE_I: [&str; 3] = [
    "active_inertia_kg_m2[1]",
    "active_inertia_kg_m2[2]",
    "active_inertia_kg_m2[3]",
];
const PASSIVE_M: [&str; 3] = [
    "passive_mass_kg[1]",
    "passive_mass_kg[2]",
    "passive_mass_kg[3]",
];
const PASSIVE_I: [&str; 3] = [
    "passive_inertia_kg_m2[1]",
    "passive_inertia_kg_m2[2]",
    "passive_inertia_kg_m2[3]",
];
const BASE: [&str; 3] = ["base_m[1]", "base_m[2]", "base_m[3]"];

impl Manipulator {
    /// Validates a specification.
    ///
    /// # Errors
    /// [`GeometryError::NonPositive`] for a non-positive or non-finite length, mass or inertia,
    /// [`GeometryError::NonFinite`] for a non-finite base coordinate, and
    /// [`GeometryError::DegenerateBase`] when the base points are (nearly) collinear.
    pub fn new(spec: ManipulatorSpec) -> Result<Self, GeometryError> {
        for i in 0..3 {
            for c in 0..2 {
                let v = spec.base_m[i][c];
                if !v.is_finite() {
                    return Err(GeometryError::NonFinite {
                        field: BASE[i],
                        value: v,
                    });
                }
            }
            positive(ACTIVE_L[i], spec.active_length_m[i])?;
            positive(PASSIVE_L[i], spec.passive_length_m[i])?;
            positive(ACTIVE_M[i], spec.active_body[i].mass_kg)?;
            positive(ACTIVE_I[i], spec.active_body[i].inertia_kg_m2)?;
            positive(PASSIVE_M[i], spec.passive_body[i].mass_kg)?;
            positive(PASSIVE_I[i], spec.passive_body[i].inertia_kg_m2)?;
        }
        positive("platform_side_m", spec.platform_side_m)?;
        positive("platform_mass_kg", spec.platform_body.mass_kg)?;
        positive("platform_inertia_kg_m2", spec.platform_body.inertia_kg_m2)?;
        let [b1, b2, b3] = spec.base_m;
        let u = [b2[0] - b1[0], b2[1] - b1[1]];
        let v = [b3[0] - b1[0], b3[1] - b1[1]];
        let w = [b3[0] - b2[0], b3[1] - b2[1]];
        let area = 0.5 * (u[0] * v[1] - u[1] * v[0]).abs();
        let longest2 = [u, v, w]
            .iter()
            .map(|d| d[0] * d[0] + d[1] * d[1])
            .fold(0.0, f64::max);
        let min_area = MIN_BASE_AREA_RATIO * longest2;
        if area <= min_area || longest2 == 0.0 {
            return Err(GeometryError::DegenerateBase {
                area_m2: area,
                min_area_m2: min_area,
            });
        }
        let a = spec.platform_side_m;
        let vertex = [[0.0, 0.0], [a, 0.0], [a * 0.5, a * 3f64.sqrt() * 0.5]];
        Ok(Self { spec, vertex })
    }

    /// The paper's manipulator (`docs/model.md` §1.2), already validated.
    pub fn paper() -> Self {
        // The preset is a constant that satisfies every check of `new`.
        Self::new(ManipulatorSpec::paper()).expect("the paper preset is valid")
    }

    /// The specification this manipulator was built from.
    pub fn spec(&self) -> &ManipulatorSpec {
        &self.spec
    }
    /// Base pivot of leg `i` (0-based).
    #[inline]
    pub fn base(&self, i: usize) -> [f64; 2] {
        self.spec.base_m[i]
    }
    /// Platform side `a`.
    #[inline]
    pub fn a(&self) -> f64 {
        self.spec.platform_side_m
    }
    /// Active link length `l_i`.
    #[inline]
    pub fn l(&self, i: usize) -> f64 {
        self.spec.active_length_m[i]
    }
    /// Passive link length `r_i`.
    #[inline]
    pub fn r(&self, i: usize) -> f64 {
        self.spec.passive_length_m[i]
    }
    /// Vertex `i` of the platform in the platform frame (p1 at the origin, p1→p2 along x).
    #[inline]
    pub fn vertex(&self, i: usize) -> [f64; 2] {
        self.vertex[i]
    }
    /// Centroid of the platform in the platform frame: `(a/√3)·e(π/6)`.
    #[inline]
    pub fn centroid_local(&self) -> [f64; 2] {
        let a = self.a();
        [a * 0.5, a / (2.0 * 3f64.sqrt())]
    }
    /// The product `a·r1·r2·r3`, so that `det Jηφ = −a·r1·r2·r3·S` (eq. 36).
    #[inline]
    pub fn det_scale(&self) -> f64 {
        self.a() * self.r(0) * self.r(1) * self.r(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_valid_and_equilateral() {
        let m = Manipulator::paper();
        let b = 0.54;
        let d23 =
            ((m.base(2)[0] - m.base(1)[0]).powi(2) + (m.base(2)[1] - m.base(1)[1]).powi(2)).sqrt();
        assert!((d23 - b).abs() < 1e-15);
        assert!((m.a() - 0.135).abs() < 1e-15);
    }

    #[test]
    fn bad_specs_are_rejected_with_the_field_named() {
        let mut s = ManipulatorSpec::paper();
        s.passive_length_m[1] = -0.1;
        match Manipulator::new(s) {
            Err(GeometryError::NonPositive { field, .. }) => {
                assert_eq!(field, "passive_length_m[2]")
            }
            other => panic!("unexpected {other:?}"),
        }
        let mut s = ManipulatorSpec::paper();
        s.base_m[2] = [0.27, 0.0];
        assert!(matches!(
            Manipulator::new(s),
            Err(GeometryError::DegenerateBase { .. })
        ));
        let mut s = ManipulatorSpec::paper();
        s.platform_body.inertia_kg_m2 = f64::NAN;
        assert!(matches!(
            Manipulator::new(s),
            Err(GeometryError::NonPositive { .. })
        ));
    }
}
