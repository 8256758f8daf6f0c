//! `[path]`: the shapes a path can take (`PathShape`, parsed from the file's flat keys by
//! `PathFile`, so that each kind has exactly its keys), its time law, and the reference it
//! builds.

use super::*;

/// Kinds of path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathKind {
    /// Full circle(s): `centre_m`, `radius_m`, `start_angle_rad`, `clockwise`, `turns`.
    Circle,
    /// Arc: `centre_m`, `radius_m`, `start_angle_rad`, `sweep_rad`.
    Arc,
    /// Segment: `from_m`, `to_m`.
    Line,
    /// Polyline through `points_m`, each segment rest-to-rest.
    Polyline,
    /// C² spline through `points_m`.
    Spline,
    /// C² spline through the points of a CSV file `file` (`x_m,y_m` per line).
    Csv,
}

/// Kinds of time scaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ScalingKind {
    /// `3u² − 2u³` (the paper).
    Cubic,
    /// `10u³ − 15u⁴ + 6u⁵`.
    Quintic,
    /// Trapezoidal speed with `accel_fraction`.
    Trapezoidal,
    /// Constant speed.
    Linear,
}

/// The reference path: its geometry ([`PathShape`], one variant per `kind` with exactly
/// that kind's keys) and its timing.
///
/// Without a `[path]` table the path is the paper's circle. A `[path]` table that is given
/// does not inherit the circle's geometry (`centre_m`, `radius_m`, `start_angle_rad`,
/// `clockwise`, `turns`): otherwise a `line` would arrive with a circle's keys set, and a
/// circle without a radius would silently get the paper's. `time_scaling` and
/// `mean_speed_m_s` do default to the paper's.
///
/// The file is parsed once into this type: a key the kind does not use, or a key it needs
/// and lacks, is an error naming `path.<key>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PathFile", into = "PathFile")]
pub struct PathConfig {
    /// The path's geometry.
    pub shape: PathShape,
    /// Time scaling.
    pub time_scaling: ScalingKind,
    /// Fraction of the time spent accelerating (trapezoidal only), in (0, 0.5]; `None`: 0.25.
    pub accel_fraction: Option<f64>,
    /// Duration of the motion, seconds; `None`: length / `mean_speed_m_s`.
    pub duration_s: Option<f64>,
    /// Mean speed, m/s (the paper: 0.2), used when `duration_s` is `None`.
    pub mean_speed_m_s: Option<f64>,
}

/// The geometry of a path, one variant per `kind` of the file.
#[derive(Debug, Clone, PartialEq)]
pub enum PathShape {
    /// `kind = "circle"`: full circle(s).
    Circle {
        /// Centre, metres.
        centre_m: [f64; 2],
        /// Radius, metres.
        radius_m: f64,
        /// Angle of the start point seen from the centre, radians (default π: leftmost).
        start_angle_rad: f64,
        /// Direction (default `true`, as the paper).
        clockwise: bool,
        /// Number of turns (default 1).
        turns: f64,
    },
    /// `kind = "arc"`.
    Arc {
        /// Centre, metres.
        centre_m: [f64; 2],
        /// Radius, metres.
        radius_m: f64,
        /// Angle of the start point seen from the centre, radians.
        start_angle_rad: f64,
        /// Swept angle, radians, negative clockwise.
        sweep_rad: f64,
    },
    /// `kind = "line"`: a segment.
    Line {
        /// Start point, metres.
        from_m: [f64; 2],
        /// End point, metres.
        to_m: [f64; 2],
    },
    /// `kind = "polyline"`: through `points_m`, each segment rest-to-rest.
    Polyline {
        /// The points, metres.
        points_m: Vec<[f64; 2]>,
    },
    /// `kind = "spline"`: a C² spline through `points_m`.
    Spline {
        /// The points, metres.
        points_m: Vec<[f64; 2]>,
    },
    /// `kind = "csv"`: a C² spline through the points of a CSV file (`x_m,y_m` per line).
    Csv {
        /// The file, relative to the scenario file.
        file: String,
    },
}

impl PathShape {
    /// The `kind` of the file.
    pub fn kind(&self) -> PathKind {
        match self {
            PathShape::Circle { .. } => PathKind::Circle,
            PathShape::Arc { .. } => PathKind::Arc,
            PathShape::Line { .. } => PathKind::Line,
            PathShape::Polyline { .. } => PathKind::Polyline,
            PathShape::Spline { .. } => PathKind::Spline,
            PathShape::Csv { .. } => PathKind::Csv,
        }
    }
}

/// `[path]` as written in a file: every key of every kind, typed (so a wrong type names its
/// key), turned into a [`PathConfig`] by `TryFrom`, which takes each kind's keys and refuses
/// the others.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct PathFile {
    kind: PathKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    centre_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start_angle_rad: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    clockwise: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    turns: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sweep_rad: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    from_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    to_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points_m: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    time_scaling: ScalingKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    accel_fraction: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    duration_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mean_speed_m_s: Option<f64>,
}

impl Default for PathFile {
    /// A `[path]` table's defaults: a circle with no geometry, the paper's timing.
    fn default() -> Self {
        Self {
            kind: PathKind::Circle,
            centre_m: None,
            radius_m: None,
            start_angle_rad: None,
            clockwise: None,
            turns: None,
            sweep_rad: None,
            from_m: None,
            to_m: None,
            points_m: None,
            file: None,
            time_scaling: ScalingKind::Cubic,
            accel_fraction: None,
            duration_s: None,
            mean_speed_m_s: Some(paper::MEAN_SPEED_M_S),
        }
    }
}

/// A key of `[path]` missing, or set where its kind does not use it.
#[derive(Debug, Clone, PartialEq, Eq)]
struct PathKeyError {
    key: &'static str,
    missing: bool,
    kind: PathKind,
}

impl std::fmt::Display for PathKeyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match self.kind {
            PathKind::Circle => "circle",
            PathKind::Arc => "arc",
            PathKind::Line => "line",
            PathKind::Polyline => "polyline",
            PathKind::Spline => "spline",
            PathKind::Csv => "csv",
        };
        if self.missing {
            write!(f, "`path.{}` is required by kind \"{kind}\"", self.key)
        } else {
            write!(
                f,
                "`path.{}` is not used by kind \"{kind}\"; remove it",
                self.key
            )
        }
    }
}

impl TryFrom<PathFile> for PathConfig {
    type Error = PathKeyError;

    fn try_from(p: PathFile) -> Result<Self, PathKeyError> {
        let kind = p.kind;
        let missing = |key: &'static str| PathKeyError {
            key,
            missing: true,
            kind,
        };
        // The keys this kind does not use must be absent.
        let used: &[&str] = match kind {
            PathKind::Circle => &[
                "centre_m",
                "radius_m",
                "start_angle_rad",
                "clockwise",
                "turns",
            ],
            PathKind::Arc => &["centre_m", "radius_m", "start_angle_rad", "sweep_rad"],
            PathKind::Line => &["from_m", "to_m"],
            PathKind::Polyline | PathKind::Spline => &["points_m"],
            PathKind::Csv => &["file"],
        };
        for (key, given) in [
            ("centre_m", p.centre_m.is_some()),
            ("radius_m", p.radius_m.is_some()),
            ("start_angle_rad", p.start_angle_rad.is_some()),
            ("clockwise", p.clockwise.is_some()),
            ("turns", p.turns.is_some()),
            ("sweep_rad", p.sweep_rad.is_some()),
            ("from_m", p.from_m.is_some()),
            ("to_m", p.to_m.is_some()),
            ("points_m", p.points_m.is_some()),
            ("file", p.file.is_some()),
        ] {
            if given && !used.contains(&key) {
                return Err(PathKeyError {
                    key,
                    missing: false,
                    kind,
                });
            }
        }
        let shape = match kind {
            PathKind::Circle => PathShape::Circle {
                centre_m: p.centre_m.ok_or_else(|| missing("centre_m"))?,
                radius_m: p.radius_m.ok_or_else(|| missing("radius_m"))?,
                start_angle_rad: p.start_angle_rad.unwrap_or(std::f64::consts::PI),
                clockwise: p.clockwise.unwrap_or(true),
                turns: p.turns.unwrap_or(1.0),
            },
            PathKind::Arc => PathShape::Arc {
                centre_m: p.centre_m.ok_or_else(|| missing("centre_m"))?,
                radius_m: p.radius_m.ok_or_else(|| missing("radius_m"))?,
                start_angle_rad: p
                    .start_angle_rad
                    .ok_or_else(|| missing("start_angle_rad"))?,
                sweep_rad: p.sweep_rad.ok_or_else(|| missing("sweep_rad"))?,
            },
            PathKind::Line => PathShape::Line {
                from_m: p.from_m.ok_or_else(|| missing("from_m"))?,
                to_m: p.to_m.ok_or_else(|| missing("to_m"))?,
            },
            PathKind::Polyline => PathShape::Polyline {
                points_m: p.points_m.ok_or_else(|| missing("points_m"))?,
            },
            PathKind::Spline => PathShape::Spline {
                points_m: p.points_m.ok_or_else(|| missing("points_m"))?,
            },
            PathKind::Csv => PathShape::Csv {
                file: p.file.ok_or_else(|| missing("file"))?,
            },
        };
        Ok(PathConfig {
            shape,
            time_scaling: p.time_scaling,
            accel_fraction: p.accel_fraction,
            duration_s: p.duration_s,
            mean_speed_m_s: p.mean_speed_m_s,
        })
    }
}

impl From<PathConfig> for PathFile {
    fn from(p: PathConfig) -> Self {
        let mut f = PathFile {
            kind: p.shape.kind(),
            time_scaling: p.time_scaling,
            accel_fraction: p.accel_fraction,
            duration_s: p.duration_s,
            mean_speed_m_s: p.mean_speed_m_s,
            ..PathFile::default()
        };
        match p.shape {
            PathShape::Circle {
                centre_m,
                radius_m,
                start_angle_rad,
                clockwise,
                turns,
            } => {
                f.centre_m = Some(centre_m);
                f.radius_m = Some(radius_m);
                f.start_angle_rad = Some(start_angle_rad);
                f.clockwise = Some(clockwise);
                f.turns = Some(turns);
            }
            PathShape::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => {
                f.centre_m = Some(centre_m);
                f.radius_m = Some(radius_m);
                f.start_angle_rad = Some(start_angle_rad);
                f.sweep_rad = Some(sweep_rad);
            }
            PathShape::Line { from_m, to_m } => {
                f.from_m = Some(from_m);
                f.to_m = Some(to_m);
            }
            PathShape::Polyline { points_m } | PathShape::Spline { points_m } => {
                f.points_m = Some(points_m);
            }
            PathShape::Csv { file } => f.file = Some(file),
        }
        f
    }
}

impl Default for PathConfig {
    /// The paper's circle (`rrr3_control::paper`).
    fn default() -> Self {
        Self {
            shape: PathShape::Circle {
                centre_m: paper::CIRCLE_CENTRE_M,
                radius_m: paper::CIRCLE_RADIUS_M,
                start_angle_rad: paper::CIRCLE_START_ANGLE_RAD,
                clockwise: true,
                turns: 1.0,
            },
            time_scaling: ScalingKind::Cubic,
            accel_fraction: None,
            duration_s: None,
            mean_speed_m_s: Some(paper::MEAN_SPEED_M_S),
        }
    }
}

impl Scenario {
    /// The path's centroid: the mean of the midpoints of 999 equal pieces of the path.
    pub(super) fn path_centroid(&self) -> Result<[f64; 2], SimError> {
        let pts = rrr3_analysis::path::path_points_uniform(&self.reference(Path::new("."))?, 1000);
        let n = (pts.len() - 1) as f64;
        let (mut x, mut y) = (0.0, 0.0);
        for w in pts.windows(2) {
            x += 0.5 * (w[0].xy[0] + w[1].xy[0]);
            y += 0.5 * (w[0].xy[1] + w[1].xy[1]);
        }
        Ok([x / n, y / n])
    }

    /// The reference trajectory. `base_dir` resolves a relative CSV file.
    ///
    /// # Errors
    /// [`SimError::Control`], [`SimError::Io`].
    pub fn reference(&self, base_dir: &Path) -> Result<Reference, SimError> {
        let p = &self.path;
        let scaling = p.scaling();
        let speed = p.mean_speed_m_s.unwrap_or(0.2);
        let one = |path: Primitive| -> Result<Reference, SimError> {
            let duration_s = p.duration_s.unwrap_or_else(|| path.length() / speed);
            Ok(Reference::new(vec![Segment {
                path,
                scaling,
                duration_s,
            }])?)
        };
        match &p.shape {
            PathShape::Circle {
                centre_m,
                radius_m,
                start_angle_rad,
                clockwise,
                turns,
            } => {
                let dir = if *clockwise { -1.0 } else { 1.0 };
                one(Primitive::Arc {
                    centre: *centre_m,
                    radius: *radius_m,
                    start_angle: *start_angle_rad,
                    sweep: dir * std::f64::consts::TAU * turns,
                })
            }
            PathShape::Arc {
                centre_m,
                radius_m,
                start_angle_rad,
                sweep_rad,
            } => one(Primitive::Arc {
                centre: *centre_m,
                radius: *radius_m,
                start_angle: *start_angle_rad,
                sweep: *sweep_rad,
            }),
            PathShape::Line { from_m, to_m } => one(Primitive::Line {
                from: *from_m,
                to: *to_m,
            }),
            PathShape::Polyline { points_m } => {
                let r = Reference::polyline(points_m, scaling, speed)?;
                match p.duration_s {
                    Some(d) => stretched(&r, d),
                    None => Ok(r),
                }
            }
            PathShape::Spline { points_m } => one(Primitive::Spline(Spline::new(points_m)?)),
            PathShape::Csv { file } => {
                let pts = csv_points(&base_dir.join(file))?;
                one(Primitive::Spline(Spline::new(&pts)?))
            }
        }
    }
}

impl PathConfig {
    /// The time law of the file's `time_scaling` (a trapezoid's `accel_fraction` by default
    /// 0.25).
    fn scaling(&self) -> TimeScaling {
        match self.time_scaling {
            ScalingKind::Cubic => TimeScaling::Cubic,
            ScalingKind::Quintic => TimeScaling::Quintic,
            ScalingKind::Linear => TimeScaling::Linear,
            ScalingKind::Trapezoidal => TimeScaling::Trapezoidal {
                accel_fraction: self.accel_fraction.unwrap_or(0.25),
            },
        }
    }
}

/// `r` with every segment's duration scaled alike, so that the whole takes `duration_s`.
fn stretched(r: &Reference, duration_s: f64) -> Result<Reference, SimError> {
    let total = r.duration_s();
    let segs = r
        .segments()
        .iter()
        .map(|s| Segment {
            duration_s: s.duration_s * duration_s / total,
            ..s.clone()
        })
        .collect();
    Ok(Reference::new(segs)?)
}

/// The points of a path's CSV file (`x_m,y_m` per line).
fn csv_points(file: &Path) -> Result<Vec<[f64; 2]>, SimError> {
    let text = std::fs::read_to_string(file).map_err(|source| SimError::Io {
        path: file.display().to_string(),
        source,
    })?;
    Ok(Reference::read_csv_points(&text)?)
}
