//! Scenario files (TOML): manipulator, working mode, path, time scaling, controller and
//! gains, integrator, control rate, duration. Omitted keys take the paper's values
//! ([`Scenario::paper`]); an unknown key, a wrong type or an out-of-range value is an error
//! naming the key's dotted path.
//!
//! The file is one struct per section: `config.rs` (manipulator, start, controller, corridor,
//! integrator, run), `path.rs`, `robust.rs` (plant, sensors, actuators); `validate.rs` checks
//! the values the types do not (the bound of every key, in one list, and the rules across
//! keys), over `bound.rs`'s `Bound`; `build.rs` makes the manipulator, controller and
//! simulation.

mod bound;
mod build;
mod config;
mod path;
mod robust;
mod validate;

use bound::range_err;
pub use config::*;
pub use path::*;
pub use robust::*;

use std::path::Path;

use nalgebra::Vector3;
use rrr3_analysis::{Corridor, CorridorGrid, CorridorOptions, corridor_grid, plan_from_profile};
use rrr3_control::{
    AlphaPlan, Controller, FixedOrientation, Gains, LogBarrier, MinimumNorm, Planned, Primitive,
    Reference, Segment, Servo, Spline, TaskPriority, TimeScaling, paper,
};
use rrr3_dynamics::Model;
use rrr3_geometry::{Body, Manipulator, ManipulatorSpec, Pose, PotentialScale, WorkingMode};
use serde::{Deserialize, Serialize};

use crate::{
    Actuators, ControlTiming, Integrator, MIN_STEP_S, Robustness, RunSettings, Sensors, SimError,
    Simulation, plant_start,
};

/// A complete scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// A name for titles and summaries.
    pub name: String,
    /// The mechanism.
    pub manipulator: ManipulatorConfig,
    /// Start state.
    pub start: StartConfig,
    /// Reference path and its timing.
    pub path: PathConfig,
    /// Control law and gains.
    pub controller: ControllerConfig,
    /// Time integration.
    pub integrator: IntegratorConfig,
    /// Run length, control rate, stop threshold, recording.
    pub run: RunConfig,
    /// Plant parameters differing from the controller's model (robustness studies).
    pub plant: PlantConfig,
    /// Sensor noise and quantisation (robustness studies; off by default).
    pub sensors: SensorsConfig,
    /// Torque limits and control delay (robustness studies; off by default).
    pub actuators: ActuatorsConfig,
    /// The orientation corridor (for `rrr3 corridor` and the `planned` controller).
    pub corridor: CorridorConfig,
}

impl Default for Scenario {
    fn default() -> Self {
        Self::paper()
    }
}

/// The dotted key written at byte `at` of a TOML text, and its line (1-based): the table
/// header in force there and the bare key at `at` (`controller.kp`), or the header itself when
/// `at` is on one (`run`). A syntax error has only a position; this names the key for it (a
/// doubled key or table, say). `.` when no key is there.
fn key_at(text: &str, at: usize) -> (String, usize) {
    let at = at.min(text.len());
    let before = text.get(..at).unwrap_or("");
    let line_no = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    let line = text[line_start..].lines().next().unwrap_or("").trim();
    let bare = |k: &str| {
        let k = k.trim();
        (!k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c)))
        .then(|| k.to_string())
    };
    let header = |l: &str| {
        l.trim()
            .strip_prefix('[')
            .and_then(|h| h.trim_start_matches('[').split(']').next())
            .and_then(bare)
    };
    if let Some(h) = header(line) {
        return (h, line_no);
    }
    let table = text[..line_start].lines().rev().find_map(header);
    let key = line.split_once('=').and_then(|(k, _)| bare(k));
    let dotted = match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (None, Some(k)) => k,
        (_, None) => ".".into(),
    };
    (dotted, line_no)
}

impl Scenario {
    /// The paper's section-5 scenario (`docs/model.md` §10).
    pub fn paper() -> Self {
        Self {
            name: "paper-circle".into(),
            manipulator: ManipulatorConfig::default(),
            start: StartConfig::default(),
            path: PathConfig::default(),
            controller: ControllerConfig::default(),
            integrator: IntegratorConfig::default(),
            run: RunConfig::default(),
            plant: PlantConfig::default(),
            sensors: SensorsConfig::default(),
            actuators: ActuatorsConfig::default(),
            corridor: CorridorConfig::default(),
        }
    }

    /// Parses TOML text.
    ///
    /// # Errors
    /// [`SimError::Parse`] naming the key path for syntax errors, unknown keys and wrong types;
    /// the range checks of [`Scenario::validate`] as [`SimError::OutOfRange`].
    pub fn from_toml(text: &str) -> Result<Self, SimError> {
        let de = toml::Deserializer::parse(text).map_err(|e| {
            let (key, line) = e
                .span()
                .map_or((".".to_string(), 0), |span| key_at(text, span.start));
            SimError::Parse {
                key,
                message: if line > 0 {
                    format!("{} (line {line})", e.message())
                } else {
                    e.message().to_string()
                },
            }
        })?;
        let sc: Scenario = serde_path_to_error::deserialize(de).map_err(|e| SimError::Parse {
            key: e.path().to_string(),
            message: e.inner().message().to_string(),
        })?;
        let mut sc = sc;
        let m = &mut sc.manipulator;
        if m.base_m.is_none() && m.base_side_m.is_none() {
            // Neither form of the base: the paper's, as for any other omitted key.
            m.base_m = ManipulatorConfig::default().base_m;
        }
        sc.validate()?;
        Ok(sc)
    }

    /// Reads and parses a TOML file.
    ///
    /// # Errors
    /// [`SimError::Io`] and those of [`Scenario::from_toml`].
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text)
    }

    /// The scenario as TOML (no comments; see [`PAPER_TEMPLATE`] for the commented one).
    ///
    /// # Errors
    /// [`SimError::Serialize`].
    pub fn to_toml(&self) -> Result<String, SimError> {
        toml::to_string(self).map_err(|e| SimError::Serialize {
            what: "scenario TOML",
            message: e.to_string(),
        })
    }
}

/// `WorkingMode` as its text in a scenario file: written `"+-+"`, read by its `FromStr`
/// (so an error names `manipulator.working_mode` and quotes the text).
mod working_mode_text {
    use rrr3_geometry::WorkingMode;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(mode: &WorkingMode, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(mode)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<WorkingMode, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// The paper's scenario as a commented TOML file (what `rrr3 init` writes). Parsing it gives
/// [`Scenario::paper`] exactly (tested).
pub const PAPER_TEMPLATE: &str = include_str!("../paper_scenario.toml");

#[cfg(test)]
mod base_tests {
    use super::*;

    #[test]
    fn the_paper_base_is_unchanged_whether_given_or_omitted() {
        let given = Scenario::from_toml(PAPER_TEMPLATE).unwrap();
        let omitted = Scenario::from_toml("").unwrap();
        assert_eq!(given, Scenario::paper());
        assert_eq!(omitted, Scenario::paper());
        assert_eq!(
            Scenario::paper().base_pivots().unwrap(),
            ManipulatorSpec::paper().base_m
        );
    }

    #[test]
    fn base_m_and_base_side_m_together_is_an_error_naming_both() {
        let text =
            "[manipulator]\nbase_m = [[0.0, 0.0], [0.54, 0.0], [0.27, 0.46]]\nbase_side_m = 0.5\n";
        let e = Scenario::from_toml(text).unwrap_err().to_string();
        assert!(
            e.contains("manipulator.base_m") && e.contains("manipulator.base_side_m"),
            "{e}"
        );
        let e = Scenario::paper()
            .with_set("manipulator.base_side_m", toml::Value::Float(0.5))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("manipulator.base_m") && e.contains("manipulator.base_side_m"),
            "{e}"
        );
        let e = Scenario::paper()
            .with_set(
                "manipulator.base_centre_m",
                toml::Value::try_from([0.3, 0.2]).unwrap(),
            )
            .unwrap_err()
            .to_string();
        assert!(e.contains("manipulator.base_centre_m"), "{e}");
        for (text, key) in [
            (
                "[manipulator]\nbase_side_m = -0.5\n",
                "manipulator.base_side_m",
            ),
            (
                "[manipulator]\nbase_side_m = 0.5\n[path]\nkind = \"csv\"\nfile = \"p.csv\"\n",
                "manipulator.base_centre_m",
            ),
        ] {
            let e = Scenario::from_toml(text).unwrap_err().to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
    }

    #[test]
    fn an_equilateral_base_is_centred_where_asked_and_round_trips() {
        let text = "[manipulator]\nbase_side_m = 0.6\nbase_centre_m = [0.25, 0.1]\n";
        let sc = Scenario::from_toml(text).unwrap();
        let b = sc.base_pivots().unwrap();
        let d = |i: usize, j: usize| (b[i][0] - b[j][0]).hypot(b[i][1] - b[j][1]);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            assert!((d(i, j) - 0.6).abs() < 1e-12, "side {i}{j}: {}", d(i, j));
        }
        let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
        assert!((c[0] - 0.25).abs() < 1e-12 && (c[1] - 0.1).abs() < 1e-12);
        // Ordered as the paper's: b1 → b2 along +x, b3 above.
        assert!(b[1][0] > b[0][0] && b[0][1] == b[1][1] && b[2][1] > b[0][1]);
        let again = Scenario::from_toml(&sc.to_toml().unwrap()).unwrap();
        assert_eq!(again, sc);
        assert_eq!(again.manipulator.base_m, None);
        // The default centre: the path's centroid (a line's midpoint).
        let text = "[manipulator]\nbase_side_m = 0.6\n[path]\nkind = \"line\"\nfrom_m = [0.2, 0.1]\nto_m = [0.4, 0.3]\n";
        let b = Scenario::from_toml(text).unwrap().base_pivots().unwrap();
        let c = [0, 1].map(|k| (b[0][k] + b[1][k] + b[2][k]) / 3.0);
        assert!(
            (c[0] - 0.3).abs() < 1e-12 && (c[1] - 0.2).abs() < 1e-12,
            "{c:?}"
        );
    }
}
