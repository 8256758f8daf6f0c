//! Colour maps and the fixed palette shared by figures and the animation.

use plotters::style::RGBColor;

/// Diverging map for signed S (RdBu reversed: negative blue, zero near white, positive red).
const RDBU: [(u8, u8, u8); 11] = [
    (5, 48, 97),
    (33, 102, 172),
    (67, 147, 195),
    (146, 197, 222),
    (209, 229, 240),
    (247, 247, 247),
    (253, 219, 199),
    (244, 165, 130),
    (214, 96, 77),
    (178, 24, 43),
    (103, 0, 31),
];

/// Sequential map for |S| (viridis: 0 dark purple, large yellow).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

fn lut(table: &[(u8, u8, u8)], t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0) * (table.len() - 1) as f64;
    let k = (t.floor() as usize).min(table.len() - 2);
    let w = t - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + w * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (table[k], table[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Grey of unreachable cells.
pub(crate) const UNREACHABLE: RGBColor = RGBColor(170, 170, 170);
/// The S = 0 curve.
pub(crate) const ZERO_CURVE: RGBColor = RGBColor(0, 0, 0);
/// The desired path.
pub(crate) const DESIRED: RGBColor = RGBColor(0, 102, 204);
/// The generated path / the run with avoidance.
pub(crate) const RUN: RGBColor = RGBColor(204, 0, 0);
/// The run without avoidance.
pub(crate) const BASELINE: RGBColor = RGBColor(102, 102, 102);
/// The fixed-orientation comparison.
pub(crate) const FIXED: RGBColor = RGBColor(0, 153, 51);
/// The second task's torque.
pub(crate) const SECOND_TASK: RGBColor = RGBColor(255, 153, 0);

/// Banded colour scale for signed S on `[−limit, limit]` with `bands` bands per sign.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SBands {
    pub limit: f64,
    pub bands: i32,
}

impl SBands {
    /// A scale whose limit is `max_abs` rounded up to a multiple of the band width, with
    /// about 8 bands per sign.
    pub fn for_max(max_abs: f64) -> Self {
        let max_abs = if max_abs > 0.0 && max_abs.is_finite() {
            max_abs
        } else {
            1.0
        };
        let step = nice_step(max_abs / 8.0);
        let bands = ((max_abs / step).ceil() as i32).max(1);
        Self {
            limit: step * bands as f64,
            bands,
        }
    }
    pub fn step(&self) -> f64 {
        self.limit / self.bands as f64
    }
    /// The band of a value: `0..bands` positive, `-bands..0` negative.
    pub fn band(&self, v: f64) -> i32 {
        let b = (v / self.step()).floor() as i32;
        b.clamp(-self.bands, self.bands - 1)
    }
    /// The colour of a band (at its centre).
    pub fn colour(&self, band: i32) -> RGBColor {
        let centre = (band as f64 + 0.5) / self.bands as f64; // in (−1, 1)
        lut(&RDBU, 0.5 + 0.5 * centre)
    }
}

/// Banded sequential scale for |S| on `[0, limit]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AbsBands {
    pub limit: f64,
    pub bands: i32,
}

impl AbsBands {
    pub fn for_max(max_abs: f64) -> Self {
        let s = SBands::for_max(max_abs);
        Self {
            limit: s.limit,
            bands: (s.bands * 2).max(2),
        }
    }
    pub fn step(&self) -> f64 {
        self.limit / self.bands as f64
    }
    pub fn band(&self, v: f64) -> i32 {
        ((v.abs() / self.step()).floor() as i32).clamp(0, self.bands - 1)
    }
    pub fn colour(&self, band: i32) -> RGBColor {
        lut(&VIRIDIS, (band as f64 + 0.5) / self.bands as f64)
    }
}

/// 1, 2, 2.5 or 5 times a power of ten, at least `x`.
pub(crate) fn nice_step(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if m * p >= x * (1.0 - 1e-9) {
            return m * p;
        }
    }
    10.0 * p
}

/// The GIF palette: a 6×6×6 colour cube (216) and 40 greys.
pub(crate) fn gif_palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(256 * 3);
    for r in 0..6u8 {
        for g in 0..6u8 {
            for b in 0..6u8 {
                p.extend_from_slice(&[r * 51, g * 51, b * 51]);
            }
        }
    }
    for k in 0..40u32 {
        let v = ((k + 1) * 255 / 41) as u8;
        p.extend_from_slice(&[v, v, v]);
    }
    p
}

/// Index of the nearest palette entry (cube or grey ramp) of an RGB pixel.
#[inline]
pub(crate) fn gif_index(r: u8, g: u8, b: u8) -> u8 {
    let q = |v: u8| (v as u16 + 25) / 51;
    let (qr, qg, qb) = (q(r), q(g), q(b));
    let cube = (qr * 36 + qg * 6 + qb) as u8;
    let (mx, mn) = (r.max(g).max(b), r.min(g).min(b));
    if mx - mn <= 8 {
        // near grey: the grey ramp is finer than the cube's diagonal
        let avg = (r as u32 + g as u32 + b as u32) / 3;
        let cube_grey = q(avg as u8) as u32 * 51;
        let k = ((avg * 41 + 127) / 255).clamp(1, 40);
        let ramp = k * 255 / 41;
        if avg.abs_diff(ramp) < avg.abs_diff(cube_grey) {
            return (216 + k - 1) as u8;
        }
    }
    cube
}
