//! rrr3 in the browser: wasm-bindgen over the geometry, analysis and sim layers.
//!
//! The page in `web/` draws and drives; every number it shows comes from here, computed by the
//! same Rust functions the `rrr3` command calls (the browser tests compare the two). The
//! crate is thin, like `crates/rrr3-py`: it converts, it does not compute.
//!
//! - [`Session`]: a scenario (the paper's, or TOML parsed by rrr3's own parser, whose errors
//!   name the key path) and what is derived from it: IK in all eight working modes with θ, φ,
//!   S and det Jηφ and the joint positions to draw ([`Session::ik`]), the |S|(x, y) map at one
//!   α with its S = 0 curves ([`Session::s_map`], `rrr3_analysis::atlas_grid` and
//!   `contours`), the workspace region, the task path, a whole run ([`Session::run`]) and the
//!   corridor with its |S|(s, α) map ([`Session::corridor`]).
//! - Structured answers cross as JSON text (serde_json writes the shortest representation
//!   that round-trips, so `JSON.parse` gives the same `f64`); bulk data as `Float64Array`s,
//!   with NaN where a node is unreachable and NaN pairs between polylines.
//!
//! What wasm32-unknown-unknown lacks is left out: rrr3-sim is built without its `threads`
//! and `wall-clock` features (the page times a run itself), and nothing here touches files (a
//! scenario that names a CSV path cannot load it: `rrr3_sim::SimError::Io`).

use std::path::Path;

use js_sys::Float64Array;
use rrr3_analysis::{
    Grid, PathMapSpec, Polyline, Region, atlas_grid, contours, path_distances_at, path_map_degrees,
    path_polyline,
};
use rrr3_control::Reference;
use rrr3_geometry::nalgebra::Vector3;
use rrr3_geometry::{
    Configuration, Manipulator, Pose, Trig, WorkingMode, closure, inverse_kinematics,
    platform_vertices,
};
use rrr3_sim::{CSV_COLUMNS, CsvWriter, Record, Scenario, Summary, summary_json};
use serde_json::json;
use wasm_bindgen::prelude::*;

/// Relative files in a scenario (a CSV path) resolve against this; the browser has none.
const BASE_DIR: &str = ".";

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// Node values as a flat array, NaN where unreachable.
fn grid_values(g: &Grid) -> Vec<f64> {
    g.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect()
}

/// Polylines as `x0, y0, x1, y1, …, NaN, NaN, …` (a NaN pair ends each).
fn flat_polylines(lines: &[Polyline]) -> Vec<f64> {
    let mut out = Vec::new();
    for l in lines {
        for &(x, y) in l {
            out.push(x);
            out.push(y);
        }
        out.push(f64::NAN);
        out.push(f64::NAN);
    }
    out
}

fn region_array(r: &Region) -> Vec<f64> {
    vec![r.x_min, r.x_max, r.y_min, r.y_max]
}

/// The eight working modes in `WorkingMode::all()` order, as `rrr3` spells them (`+-+`).
#[wasm_bindgen(js_name = workingModes)]
pub fn working_modes() -> Vec<String> {
    WorkingMode::all().iter().map(|m| m.to_string()).collect()
}

/// The paper's scenario as the commented TOML template that `rrr3 init` writes.
#[wasm_bindgen(js_name = paperTemplate)]
pub fn paper_template() -> String {
    rrr3_sim::PAPER_TEMPLATE.to_string()
}

/// A scenario and the parts the page draws from it.
#[wasm_bindgen]
pub struct Session {
    scenario: Scenario,
    manipulator: Manipulator,
    mode: WorkingMode,
    reference: Reference,
}

impl Session {
    fn of(scenario: Scenario) -> Result<Session, JsError> {
        scenario.validate().map_err(js_err)?;
        Ok(Session {
            manipulator: scenario.manipulator().map_err(js_err)?,
            mode: scenario.manipulator.working_mode,
            reference: scenario.reference(Path::new(BASE_DIR)).map_err(js_err)?,
            scenario,
        })
    }

    fn mode_arg(&self, mode: Option<String>) -> Result<WorkingMode, JsError> {
        match mode {
            Some(m) => m.parse().map_err(js_err),
            None => Ok(self.mode),
        }
    }
}

#[wasm_bindgen]
impl Session {
    /// The paper's section-5 scenario (`Scenario::paper()`).
    pub fn paper() -> Result<Session, JsError> {
        Session::of(Scenario::paper())
    }

    /// A scenario from TOML text. Omitted keys take the paper's values; an unknown key, a
    /// wrong type or an out-of-range value throws an `Error` whose message names the key
    /// path, as `rrr3 run --config` does.
    #[wasm_bindgen(js_name = fromToml)]
    pub fn from_toml(text: &str) -> Result<Session, JsError> {
        Session::of(Scenario::from_toml(text).map_err(js_err)?)
    }

    /// The scenario as TOML (what `rrr3 run` writes as `scenario.toml`).
    #[wasm_bindgen(js_name = toToml)]
    pub fn to_toml(&self) -> Result<String, JsError> {
        self.scenario.to_toml().map_err(js_err)
    }

    /// A copy with the dotted key `key` set to `value`, a TOML value written as text (`115`,
    /// `"servo"`, `[0.3, 0.2]`), through the scenario parser and its checks (`rrr3 sweep`'s
    /// `--set`); errors name the key. The session itself is unchanged.
    #[wasm_bindgen(js_name = withSet)]
    pub fn with_set(&self, key: &str, value: &str) -> Result<Session, JsError> {
        let table: toml::Table = toml::from_str(&format!("v = {value}"))
            .map_err(|e| JsError::new(&format!("{key}: {value:?} is not a TOML value: {e}")))?;
        let v = table
            .get("v")
            .cloned()
            .ok_or_else(|| JsError::new(&format!("{key}: no value")))?;
        let mut sc = self.scenario.clone();
        sc.set(key, v).map_err(js_err)?;
        Session::of(sc)
    }

    /// The value at a dotted key as JSON text (`null` where unset).
    pub fn get(&self, key: &str) -> Result<String, JsError> {
        let v = self.scenario.get(key).map_err(js_err)?;
        serde_json::to_string(&v).map_err(js_err)
    }

    /// The scenario's name.
    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.scenario.name.clone()
    }

    /// The scenario's working mode (`+-+`).
    #[wasm_bindgen(getter, js_name = workingMode)]
    pub fn working_mode(&self) -> String {
        self.mode.to_string()
    }

    /// The start orientation α(0), radians.
    #[wasm_bindgen(getter, js_name = startAlpha)]
    pub fn start_alpha(&self) -> f64 {
        self.scenario.start.alpha_rad
    }

    /// The mechanism to draw, as JSON: `base_m` (three pivots), `active_length_m`,
    /// `passive_length_m`, `platform_side_m`, and the path's start pose `start` (x, y, α).
    #[wasm_bindgen(js_name = mechanism)]
    pub fn mechanism(&self) -> String {
        let m = &self.manipulator;
        let p = self.reference.at(0.0);
        json!({
            "base_m": [m.base(0), m.base(1), m.base(2)],
            "active_length_m": [m.l(0), m.l(1), m.l(2)],
            "passive_length_m": [m.r(0), m.r(1), m.r(2)],
            "platform_side_m": m.a(),
            "start": [p.r[0], p.r[1], self.scenario.start.alpha_rad],
            "duration_s": self.scenario.run.duration_s,
        })
        .to_string()
    }

    /// The region the maps cover: every centroid reachable at some orientation
    /// (`Region::workspace`), as `[x_min, x_max, y_min, y_max]`, metres.
    #[wasm_bindgen(js_name = workspaceRegion)]
    pub fn workspace_region(&self) -> Vec<f64> {
        region_array(&Region::workspace(&self.manipulator))
    }

    /// The task path as `x0, y0, x1, y1, …` (`rrr3_analysis::path_polyline`, `n` points).
    #[wasm_bindgen(js_name = pathPolyline)]
    pub fn path_polyline(&self, n: usize) -> Vec<f64> {
        path_polyline(&self.reference, n.clamp(2, 100_000))
            .into_iter()
            .flat_map(|(x, y)| [x, y])
            .collect()
    }

    /// IK of the pose (x, y, α) in all eight working modes (`rrr3 ik --mode all`), as a JSON
    /// array in [`working_modes`] order. Each entry has `mode`, `ok`, and either `error` (why
    /// that mode cannot reach the pose) or `theta_rad`, `phi_rad`, `s`, `det_j_eta_phi`,
    /// `type_i_measure`, and the points to draw: `elbows_m` and `vertices_m` (three each,
    /// the vertices through each leg) and `platform_m` (the platform's vertices from the
    /// pose).
    pub fn ik(&self, x_m: f64, y_m: f64, alpha_rad: f64) -> String {
        let m = &self.manipulator;
        let pose = Pose {
            x_m,
            y_m,
            alpha_rad,
        };
        let items: Vec<_> = WorkingMode::all()
            .iter()
            .map(|&mode| match inverse_kinematics(m, &pose, mode) {
                Ok(q) => {
                    let t = Trig::new(&q);
                    json!({
                        "mode": mode.to_string(),
                        "ok": true,
                        "theta_rad": [q.theta[0], q.theta[1], q.theta[2]],
                        "phi_rad": [q.phi[0], q.phi[1], q.phi[2]],
                        "alpha_rad": q.alpha,
                        "s": closure::singularity_s(&t),
                        "det_j_eta_phi": closure::j_eta_phi(m, &t).determinant(),
                        "type_i_measure": closure::type_i_measure(&t),
                        "elbows_m": (0..3).map(|i| closure::elbow(m, &t, i)).collect::<Vec<_>>(),
                        "vertices_m": (0..3).map(|i| closure::vertex_through_leg(m, &t, i)).collect::<Vec<_>>(),
                        "platform_m": platform_vertices(m, &pose),
                    })
                }
                Err(e) => json!({
                    "mode": mode.to_string(),
                    "ok": false,
                    "error": e.to_string(),
                }),
            })
            .collect();
        serde_json::Value::Array(items).to_string()
    }

    /// The joints of a configuration to draw, from `q = [θ1, θ2, θ3, φ1, φ2, φ3, α]` (a
    /// run's record): `[elbow1 x, y, elbow2 …, vertex1 x, y, …]`, twelve numbers, the
    /// vertices through each leg (`closure::elbow`, `closure::vertex_through_leg`). A `q` of
    /// the wrong length gives an empty array.
    pub fn joints(&self, q: &[f64]) -> Vec<f64> {
        let Ok(q) = <[f64; 7]>::try_from(q) else {
            return Vec::new();
        };
        let c = Configuration {
            theta: Vector3::new(q[0], q[1], q[2]),
            phi: Vector3::new(q[3], q[4], q[5]),
            alpha: q[6],
        };
        let t = Trig::new(&c);
        let m = &self.manipulator;
        (0..3)
            .map(|i| closure::elbow(m, &t, i))
            .chain((0..3).map(|i| closure::vertex_through_leg(m, &t, i)))
            .flatten()
            .collect()
    }

    /// `S(x, y)` at orientation `alpha_rad` over the workspace region on an `n × n` grid, in
    /// `mode` (default: the scenario's), with its `S = 0` curves: `rrr3_analysis::atlas_grid`
    /// and `contours`, as `rrr3 atlas --what xy` computes them.
    #[wasm_bindgen(js_name = sMap)]
    pub fn s_map(&self, alpha_rad: f64, n: usize, mode: Option<String>) -> Result<SMap, JsError> {
        let mode = self.mode_arg(mode)?;
        let region = Region::workspace(&self.manipulator);
        let grid = atlas_grid(&self.manipulator, mode, alpha_rad, region, n, n).map_err(js_err)?;
        let zero = contours(&grid, 0.0);
        Ok(SMap { grid, zero })
    }

    /// Runs the scenario (`Scenario::build` then `Simulation::run`, every record kept). A run
    /// that stops early is a result with `status` "failed", not an error; a scenario that
    /// cannot start throws.
    pub fn run(&self) -> Result<RunOutput, JsError> {
        let sim = self.scenario.build(Path::new(BASE_DIR)).map_err(js_err)?;
        let run = sim.run();
        let summary = Summary::of(&run);
        let summary_json = summary_json(&summary, &self.scenario).map_err(js_err)?;
        let distance_m = path_distances_at(&self.reference, run.records.iter().map(|r| r.t_s));
        Ok(RunOutput {
            records: run.records,
            summary_json: summary_json.to_string(),
            distance_m,
        })
    }

    /// The corridor (`Scenario::corridor`, as `rrr3 corridor`) and its |S|(path, α) map
    /// (`rrr3_analysis::path_map_degrees`). The map covers α from −180° to 180°, widened to
    /// 10° beyond the profile, the bottleneck and `run_alpha_rad` (the α a run took; may be
    /// empty), as `rrr3 corridor --run` frames its figure.
    pub fn corridor(&self, run_alpha_rad: &[f64]) -> Result<CorridorView, JsError> {
        let c = self
            .scenario
            .corridor(Path::new(BASE_DIR))
            .map_err(js_err)?;
        let g = &c.coarse;
        let mut lo = -180f64;
        let mut hi = 180f64;
        for a in g
            .profile
            .iter()
            .map(|p| p.alpha_rad)
            .chain(std::iter::once(g.bottleneck.alpha_rad))
            .chain(run_alpha_rad.iter().copied().filter(|a| a.is_finite()))
        {
            lo = lo.min(a.to_degrees() - 10.0);
            hi = hi.max(a.to_degrees() + 10.0);
        }
        let spec = PathMapSpec {
            n_path: g.grid[0].min(400),
            n_alpha: 360,
            alpha_range_rad: (lo.to_radians(), hi.to_radians()),
        };
        let map = path_map_degrees(&self.manipulator, self.mode, &self.reference, &spec)
            .map_err(js_err)?;
        // The CLI's JSON (one owner: rrr3-sim), with the bottleneck's |S| and the profile.
        let mut info = rrr3_sim::corridor_json(&c);
        info["bottleneck"]["abs_s"] = json!(g.bottleneck.abs_s);
        info["profile"] = json!({
            "s_m": g.profile.iter().map(|p| p.s_m).collect::<Vec<_>>(),
            "alpha_rad": g.profile.iter().map(|p| p.alpha_rad).collect::<Vec<_>>(),
            "abs_s": g.profile.iter().map(|p| p.abs_s).collect::<Vec<_>>(),
        });
        Ok(CorridorView {
            info: info.to_string(),
            values: grid_values(&map.grid_deg),
            nx: map.grid_deg.nx,
            ny: map.grid_deg.ny,
            region: region_array(&map.grid_deg.region),
            zero: flat_polylines(&map.zero_deg),
        })
    }
}

/// `S(x, y)` on a grid and its `S = 0` curves.
#[wasm_bindgen]
pub struct SMap {
    grid: Grid,
    zero: Vec<Polyline>,
}

#[wasm_bindgen]
impl SMap {
    /// Nodes along x.
    #[wasm_bindgen(getter)]
    pub fn nx(&self) -> usize {
        self.grid.nx
    }
    /// Nodes along y.
    #[wasm_bindgen(getter)]
    pub fn ny(&self) -> usize {
        self.grid.ny
    }
    /// `[x_min, x_max, y_min, y_max]`, metres (the first and last nodes lie on the edges).
    #[wasm_bindgen(getter)]
    pub fn region(&self) -> Vec<f64> {
        region_array(&self.grid.region)
    }
    /// Signed S at node (i, j) at `values[j * nx + i]`, from the bottom-left; NaN: unreachable.
    #[wasm_bindgen(getter)]
    pub fn values(&self) -> Vec<f64> {
        grid_values(&self.grid)
    }
    /// Largest |S| over the reachable nodes.
    #[wasm_bindgen(getter, js_name = maxAbs)]
    pub fn max_abs(&self) -> f64 {
        self.grid.max_abs()
    }
    /// The `S = 0` curves as `x, y` pairs, a NaN pair after each curve.
    #[wasm_bindgen(getter, js_name = zeroCurves)]
    pub fn zero_curves(&self) -> Vec<f64> {
        flat_polylines(&self.zero)
    }
}

/// A finished run: its summary, its records as columns, its CSV.
#[wasm_bindgen]
pub struct RunOutput {
    records: Vec<Record>,
    summary_json: String,
    distance_m: Vec<f64>,
}

#[wasm_bindgen]
impl RunOutput {
    /// The body of `summary.json` (`rrr3_sim::summary_json`: the summary's fields, among
    /// them `status`, `stop_reason` and `stop_detail`, and the scenario).
    #[wasm_bindgen(getter)]
    pub fn summary(&self) -> String {
        self.summary_json.clone()
    }
    /// Number of records (rows of `timeseries.csv`).
    #[wasm_bindgen(getter)]
    pub fn len(&self) -> usize {
        self.records.len()
    }
    /// Whether the run wrote no record.
    #[wasm_bindgen(js_name = isEmpty)]
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }
    /// The column names, in `timeseries.csv` order.
    #[wasm_bindgen(js_name = columnNames)]
    pub fn column_names(&self) -> Vec<String> {
        CSV_COLUMNS.iter().map(|c| c.to_string()).collect()
    }
    /// One column of `timeseries.csv` by name.
    pub fn column(&self, name: &str) -> Result<Float64Array, JsError> {
        let k = CSV_COLUMNS.iter().position(|c| *c == name).ok_or_else(|| {
            JsError::new(&format!(
                "{name:?} is not a column; the columns are {}",
                CSV_COLUMNS.join(", ")
            ))
        })?;
        let v: Vec<f64> = self.records.iter().map(|r| r.csv_row()[k]).collect();
        Ok(Float64Array::from(v.as_slice()))
    }
    /// The tracking error `|e| = hypot(ex, ey)` of each record, metres.
    #[wasm_bindgen(getter, js_name = errorNormM)]
    pub fn error_norm_m(&self) -> Float64Array {
        let k = |name: &str| CSV_COLUMNS.iter().position(|c| *c == name);
        let (Some(ix), Some(iy)) = (k("ex_m"), k("ey_m")) else {
            return Float64Array::new_with_length(0);
        };
        let v: Vec<f64> = self
            .records
            .iter()
            .map(|r| {
                let row = r.csv_row();
                row[ix].hypot(row[iy])
            })
            .collect();
        Float64Array::from(v.as_slice())
    }
    /// Each record's distance along the path, metres (`rrr3_analysis::path_distances_at`):
    /// where the run is on the corridor map.
    #[wasm_bindgen(getter, js_name = distanceM)]
    pub fn distance_m(&self) -> Float64Array {
        Float64Array::from(self.distance_m.as_slice())
    }
    /// `timeseries.csv`, as `rrr3 run` writes it (`rrr3_sim::CsvWriter`).
    pub fn csv(&self) -> Result<String, JsError> {
        let mut w = CsvWriter::new(Vec::new(), "timeseries.csv").map_err(js_err)?;
        for r in &self.records {
            w.write(r).map_err(js_err)?;
        }
        let bytes = w.finish().map_err(js_err)?;
        String::from_utf8(bytes).map_err(js_err)
    }
}

/// The corridor and its |S|(distance along the path, α in degrees) map.
#[wasm_bindgen]
pub struct CorridorView {
    info: String,
    values: Vec<f64>,
    nx: usize,
    ny: usize,
    region: Vec<f64>,
    zero: Vec<f64>,
}

#[wasm_bindgen]
impl CorridorView {
    /// The corridor as JSON: `rrr3 corridor --json`'s fields and the `profile` (`s_m`,
    /// `alpha_rad`, `abs_s`).
    #[wasm_bindgen(getter)]
    pub fn info(&self) -> String {
        self.info.clone()
    }
    /// Signed S at (path node i, α node j) at `values[j * nx + i]`; NaN: unreachable.
    #[wasm_bindgen(getter)]
    pub fn values(&self) -> Vec<f64> {
        self.values.clone()
    }
    /// Nodes along the path.
    #[wasm_bindgen(getter)]
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Nodes along α.
    #[wasm_bindgen(getter)]
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// `[s_min, s_max, α_min, α_max]`: metres along the path and **degrees**.
    #[wasm_bindgen(getter)]
    pub fn region(&self) -> Vec<f64> {
        self.region.clone()
    }
    /// The `S = 0` curves in (m, deg), a NaN pair after each.
    #[wasm_bindgen(getter, js_name = zeroCurves)]
    pub fn zero_curves(&self) -> Vec<f64> {
        self.zero.clone()
    }
}
