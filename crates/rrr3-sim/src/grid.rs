//! Grid studies: one scenario run at every point of the cartesian product of values of any
//! scenario keys, on all cores, and split into deterministic shards for many machines.
//!
//! The grid's points are numbered in row-major order: the last axis varies fastest, as in
//! nested `for` loops written in axis order. Shard `i` of `n` ([`Shard`]) is the `i`-th of
//! `n` contiguous, balanced slices of that numbering, so the rows of shards `0, 1, …, n − 1`
//! concatenated are the rows of the whole grid, whatever `n` is. A shard's rows depend only on
//! the scenario, the grid and the shard: each run is deterministic, and the rows come back
//! in grid order whichever thread ran them.
//!
//! ```
//! use rrr3_sim::{Grid, GridAxis, Scenario, Shard, run_grid};
//! let mut sc = Scenario::paper();
//! sc.run.duration_s = 0.01;
//! let grid = Grid::new(vec![
//!     GridAxis::floats("controller.k_nm", &[100.0, 115.0]),
//!     GridAxis::floats("controller.kp", &[900.0, 1000.0, 1100.0]),
//! ])?;
//! assert_eq!(grid.len(), 6);
//! let all = run_grid(&sc, std::path::Path::new("."), &grid, Shard::ALL, 0)?;
//! let second = run_grid(&sc, std::path::Path::new("."), &grid, Shard::new(1, 4)?, 0)?;
//! assert_eq!(second[0].index, grid.shard_range(Shard::new(1, 4)?).start);
//! assert_eq!(all[4].values[1].1, toml::Value::Float(1000.0)); // point 4 = (115, 1000)
//! # Ok::<(), rrr3_sim::SimError>(())
//! ```

use std::ops::Range;
use std::path::Path;
use std::str::FromStr;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::{Scenario, SimError, Summary};

/// One axis of a grid: a dotted scenario key and the values it takes, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    /// The dotted key, as for [`Scenario::set`] (`"controller.k_nm"`).
    pub key: String,
    /// Its values (TOML values: numbers, strings such as `"dopri5"`, arrays).
    pub values: Vec<toml::Value>,
}

impl GridAxis {
    /// The axis of `key` from its values as a user writes them (`rrr3 sweep --set
    /// KEY=VALUES`): `FROM:TO:STEP` (both ends included when TO lies on the grid, to 1e-9 of
    /// a step; integer texts give integers, decimals the correctly rounded decimals, so
    /// `0:0.3:0.1` is 0, 0.1, 0.2, 0.3), or a comma-separated list of integers, numbers,
    /// booleans or strings (`+-+`, `dopri5`), each the TOML value a file would give it.
    /// Whether the scenario takes the values is for [`Grid::scenario`] to say.
    ///
    /// # Errors
    /// [`SimError::Values`] naming the key and what is wrong.
    pub fn parse(key: &str, text: &str) -> Result<Self, SimError> {
        let key = key.trim();
        let bad = |why: String| SimError::Values {
            key: key.to_string(),
            text: text.to_string(),
            why,
        };
        if text.trim().is_empty() {
            return Err(bad("no values".into()));
        }
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let values = if parts.len() > 1 {
            let [a, b, st] = parts.as_slice() else {
                return Err(bad("a range is FROM:TO:STEP".into()));
            };
            parse_range(a, b, st).map_err(bad)?
        } else {
            text.split(',').map(|p| scalar(p.trim())).collect()
        };
        Ok(Self {
            key: key.to_string(),
            values,
        })
    }

    /// An axis of numbers.
    pub fn floats(key: &str, values: &[f64]) -> Self {
        Self {
            key: key.to_string(),
            values: values.iter().map(|v| toml::Value::Float(*v)).collect(),
        }
    }
}

/// One list item as the TOML value a file would give it: an integer, a float, a boolean,
/// or else a string (`+-+`, `dopri5`).
fn scalar(p: &str) -> toml::Value {
    if let Ok(i) = p.parse::<i64>() {
        return toml::Value::Integer(i);
    }
    if let Ok(v) = p.parse::<f64>()
        && v.is_finite()
    {
        return toml::Value::Float(v);
    }
    match p {
        "true" => toml::Value::Boolean(true),
        "false" => toml::Value::Boolean(false),
        _ => toml::Value::String(p.to_string()),
    }
}

/// `FROM:TO:STEP` (see [`GridAxis::parse`]).
fn parse_range(a: &str, b: &str, st: &str) -> Result<Vec<toml::Value>, String> {
    let num = |p: &str| -> Result<f64, String> {
        let v: f64 = p.parse().map_err(|_| format!("{p:?} is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{p:?} is not finite"))
        }
    };
    let (fa, fb, fs) = (num(a)?, num(b)?, num(st)?);
    if !(fs > 0.0) {
        return Err("STEP must be > 0".into());
    }
    if fb < fa {
        return Err("FROM must be <= TO".into());
    }
    let n = ((fb - fa) / fs + 1e-9).floor();
    if !(n < MAX_GRID_POINTS as f64) {
        return Err(format!(
            "{} points is too many (at most {MAX_GRID_POINTS})",
            n + 1.0
        ));
    }
    let n = n as i64;
    if let (Ok(ia), Ok(is)) = (a.parse::<i64>(), st.parse::<i64>())
        && b.parse::<i64>().is_ok()
    {
        return Ok((0..=n).map(|i| toml::Value::Integer(ia + is * i)).collect());
    }
    // Plain decimals: count in units of the finest decimal place, so that every value is the
    // correctly rounded decimal.
    let decimals = |p: &str| -> Option<u32> {
        if p.contains(['e', 'E']) {
            return None;
        }
        Some(p.split_once('.').map_or(0, |(_, f)| f.len() as u32))
    };
    if let (Some(da), Some(db), Some(ds)) = (decimals(a), decimals(b), decimals(st)) {
        let d = da.max(db).max(ds);
        let scale = 10f64.powi(d as i32);
        let (ua, us) = ((fa * scale).round(), (fs * scale).round());
        if d <= 12 && (ua.abs() + us * n as f64) < 2f64.powi(52) {
            return Ok((0..=n)
                .map(|i| toml::Value::Float((ua + us * i as f64) / scale))
                .collect());
        }
    }
    Ok((0..=n)
        .map(|i| toml::Value::Float(fa + fs * i as f64))
        .collect())
}

/// The cartesian product of its axes, numbered row-major (the last axis fastest).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    axes: Vec<GridAxis>,
    len: usize,
}

/// Most points one grid may have (a guard against a typo's billion runs).
pub const MAX_GRID_POINTS: usize = 10_000_000;

impl Grid {
    /// A grid over `axes`.
    ///
    /// # Errors
    /// [`SimError::OutOfRange`] for no axes, an axis without values, a key given twice, or
    /// more than [`MAX_GRID_POINTS`] points.
    pub fn new(axes: Vec<GridAxis>) -> Result<Self, SimError> {
        let bad = |key: &str, value: String, allowed: &'static str| SimError::OutOfRange {
            key: key.to_string(),
            value,
            allowed,
        };
        if axes.is_empty() {
            return Err(bad(
                "grid",
                "no axes".into(),
                "at least one key with values",
            ));
        }
        let mut len: usize = 1;
        for (n, a) in axes.iter().enumerate() {
            if a.values.is_empty() {
                return Err(bad(&a.key, "no values".into(), "at least one value"));
            }
            if axes[..n].iter().any(|b| b.key == a.key) {
                return Err(bad(&a.key, "given twice".into(), "each key once"));
            }
            len = len
                .checked_mul(a.values.len())
                .filter(|&l| l <= MAX_GRID_POINTS)
                .ok_or_else(|| {
                    bad(
                        &a.key,
                        "too many grid points".into(),
                        "at most 10 000 000 points",
                    )
                })?;
        }
        Ok(Self { axes, len })
    }

    /// The axes.
    pub fn axes(&self) -> &[GridAxis] {
        &self.axes
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the grid has no points (never, for a grid made by [`Grid::new`]).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The `(key, value)` pairs of point `index`, in axis order.
    ///
    /// # Panics
    /// If `index >= self.len()` (a bug in the caller).
    pub fn point(&self, index: usize) -> Vec<(&str, &toml::Value)> {
        assert!(index < self.len, "grid point {index} of {}", self.len);
        let mut rest = index;
        let mut out: Vec<(&str, &toml::Value)> = self
            .axes
            .iter()
            .rev()
            .map(|a| {
                let v = &a.values[rest % a.values.len()];
                rest /= a.values.len();
                (a.key.as_str(), v)
            })
            .collect();
        out.reverse();
        out
    }

    /// The scenario of point `index`: `base` with every key of the point set, in axis order.
    ///
    /// # Errors
    /// Those of [`Scenario::set`].
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn scenario(&self, base: &Scenario, index: usize) -> Result<Scenario, SimError> {
        let mut sc = base.clone();
        for (key, value) in self.point(index) {
            sc.set(key, value.clone())?;
        }
        Ok(sc)
    }

    /// The point indices of `shard`: `[i·len/n, (i+1)·len/n)`.
    pub fn shard_range(&self, shard: Shard) -> Range<usize> {
        let (i, n) = (shard.index as u128, shard.count as u128);
        let len = self.len as u128;
        // u128: i·len cannot overflow for any usize len and count.
        (i * len / n) as usize..((i + 1) * len / n) as usize
    }
}

/// Shard `index` of `count` (0-based: `0/4`, `1/4`, `2/4`, `3/4`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole grid (`0/1`).
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`SimError::OutOfRange`] unless `count >= 1` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, SimError> {
        if count == 0 || index >= count {
            return Err(SimError::OutOfRange {
                key: "shard".into(),
                value: format!("{index}/{count}"),
                allowed: "I/N with N >= 1 and 0 <= I < N",
            });
        }
        Ok(Self { index, count })
    }

    /// The 0-based index.
    pub fn index(self) -> usize {
        self.index
    }

    /// The number of shards.
    pub fn count(self) -> usize {
        self.count
    }
}

impl FromStr for Shard {
    type Err = SimError;
    /// Parses `I/N` (0-based `I`).
    fn from_str(text: &str) -> Result<Self, SimError> {
        let bad = || SimError::OutOfRange {
            key: "shard".into(),
            value: text.to_string(),
            allowed: "I/N with N >= 1 and 0 <= I < N",
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// One point of a grid study: the values set and the run's summary.
#[derive(Debug, Clone, PartialEq)]
pub struct GridRow {
    /// The point's index in the whole grid (row-major).
    pub index: usize,
    /// The `(key, value)` pairs set, in axis order.
    pub values: Vec<(String, toml::Value)>,
    /// The run's summary (what `summary.json` holds, less the scenario).
    pub summary: Summary,
    /// Largest |τ| over the joints and the run, N·m.
    pub tau_max_abs_nm: f64,
}

impl GridRow {
    /// The row as one flat JSON object: `index`, each key set (dotted, as given), every field
    /// of the [`Summary`], and `tau_max_abs_nm`.
    ///
    /// # Errors
    /// [`SimError::Serialize`] (a value that JSON cannot hold).
    pub fn to_json(&self) -> Result<serde_json::Map<String, serde_json::Value>, SimError> {
        let ser = |e: serde_json::Error| SimError::Serialize {
            what: "grid row",
            message: e.to_string(),
        };
        let mut map = serde_json::Map::new();
        map.insert("index".into(), self.index.into());
        for (k, v) in &self.values {
            map.insert(k.clone(), serde_json::to_value(v).map_err(ser)?);
        }
        if let serde_json::Value::Object(s) = serde_json::to_value(&self.summary).map_err(ser)? {
            map.extend(s);
        }
        map.insert("tau_max_abs_nm".into(), self.tau_max_abs_nm.into());
        Ok(map)
    }
}

/// Runs the points of `shard` of `grid` on `threads` threads (0: all cores), each point the
/// scenario `base` with the point's keys set ([`Grid::scenario`]); `base_dir` resolves
/// relative files. Threads take the next point as they finish one (runs may differ a
/// hundredfold in length), and the rows come back in grid order.
///
/// Every point's scenario is built before any runs, so a bad value fails at once. Runs
/// that stop early (a singularity, say) are rows, not errors.
///
/// # Errors
/// The first set-up error met, in grid order ([`Scenario::set`], [`Scenario::build`]).
pub fn run_grid(
    base: &Scenario,
    base_dir: &Path,
    grid: &Grid,
    shard: Shard,
    threads: usize,
) -> Result<Vec<GridRow>, SimError> {
    run_grid_with_progress(base, base_dir, grid, shard, threads, &|_, _| {}, None)
}

/// As [`run_grid`], calling `on_done(index, &summary)` from the worker thread as each run
/// finishes (in completion order, not grid order; `index` is the point's index in the whole
/// grid). It is called once per point, after every point's scenario was built; a progress
/// bar is the intended use, so it should be cheap.
///
/// # Errors
/// As [`run_grid`].
pub fn run_grid_with_progress(
    base: &Scenario,
    base_dir: &Path,
    grid: &Grid,
    shard: Shard,
    threads: usize,
    on_done: &(dyn Fn(usize, &Summary) + Sync),
    interrupt: Option<&std::sync::atomic::AtomicBool>,
) -> Result<Vec<GridRow>, SimError> {
    let range = grid.shard_range(shard);
    let sims = range
        .clone()
        .map(|i| grid.scenario(base, i)?.build(base_dir))
        .collect::<Result<Vec<_>, _>>()?;
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, Summary)>> = Mutex::new(Vec::with_capacity(sims.len()));
    let work = || {
        loop {
            if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                break;
            }
            let k = next.fetch_add(1, Ordering::Relaxed);
            let Some(sim) = sims.get(k) else { break };
            let opts = crate::RunOptions {
                keep: crate::KeepRecords::None,
                interrupt,
                ..crate::RunOptions::keep_all()
            };
            // No sink: nothing can fail.
            let Ok(run) = sim.run_with(opts) else {
                continue;
            };
            if matches!(run.stop, crate::StopReason::Interrupted { .. }) {
                // Cut off by the interrupt: not a row.
                break;
            }
            let summary = Summary::of(&run);
            on_done(range.start + k, &summary);
            // A poisoned lock means another worker panicked (a bug); its panic is
            // re-raised by the scope, so the rows here are never returned.
            if let Ok(mut d) = done.lock() {
                d.push((k, summary));
            }
        }
    };
    on_workers(threads, sims.len(), work);
    let mut done = done.into_inner().unwrap_or_else(|e| e.into_inner());
    done.sort_unstable_by_key(|(k, _)| *k);
    Ok(done
        .into_iter()
        .map(|(k, summary)| GridRow::new(grid, range.start + k, summary))
        .collect())
}

/// Runs `work` on `threads` worker threads (0: all cores; never more than `jobs`), each
/// taking jobs until none is left. Without the `threads` feature (on by default;
/// wasm32-unknown-unknown cannot spawn threads) it runs once on the caller's thread.
fn on_workers(threads: usize, jobs: usize, work: impl Fn() + Sync) {
    #[cfg(feature = "threads")]
    {
        let threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        }
        .min(jobs)
        .max(1);
        std::thread::scope(|scope| {
            for _ in 0..threads {
                scope.spawn(&work);
            }
        });
    }
    #[cfg(not(feature = "threads"))]
    {
        let _ = (threads, jobs);
        work();
    }
}

impl GridRow {
    /// The row of point `index` of `grid` that ran to `summary`.
    fn new(grid: &Grid, index: usize, summary: Summary) -> Self {
        let tau_max_abs_nm = (0..3)
            .map(|j| {
                let s = &summary.stats;
                s.tau_min_nm[j].abs().max(s.tau_max_nm[j].abs())
            })
            .fold(0.0, f64::max);
        GridRow {
            index,
            values: grid
                .point(index)
                .into_iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect(),
            summary,
            tau_max_abs_nm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_parse_as_a_file_would() {
        let v = |t: &str| GridAxis::parse("k", t).map(|a| a.values);
        let r = v("0:1000:50").unwrap();
        assert_eq!(r.len(), 21);
        assert_eq!(r[20], toml::Value::Integer(1000));
        assert_eq!(
            v("0:0.3:0.1").unwrap(),
            [0.0, 0.1, 0.2, 0.3].map(toml::Value::Float).to_vec(),
            "decimal ranges are exact decimals"
        );
        assert_eq!(
            v("0.07,0.08,1e-3").unwrap(),
            [0.07, 0.08, 1e-3].map(toml::Value::Float).to_vec()
        );
        assert_eq!(
            v("+++,+-+").unwrap(),
            vec![toml::Value::from("+++"), toml::Value::from("+-+")]
        );
        assert_eq!(v("true").unwrap(), vec![true.into()]);
        for bad in [
            "1:0:1",
            "0:1:0",
            "0:1:-1",
            "0:1",
            "a:1:1",
            "0:1:1:2",
            "",
            "0:1e9:1e-3",
        ] {
            let e = GridAxis::parse("controller.k_nm", bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("`controller.k_nm`"), "{bad}: {e}");
        }
    }

    fn grid() -> Grid {
        Grid::new(vec![
            GridAxis::floats("controller.k_nm", &[100.0, 110.0, 120.0]),
            GridAxis {
                key: "integrator.kind".into(),
                values: vec!["rk4".into(), "dopri5".into()],
            },
            GridAxis::floats("controller.kp", &[800.0, 1000.0]),
        ])
        .unwrap()
    }

    #[test]
    fn points_are_row_major() {
        let g = grid();
        assert_eq!(g.len(), 12);
        let p = g.point(7); // 7 = 1·4 + 1·2 + 1
        assert_eq!(p[0], ("controller.k_nm", &toml::Value::Float(110.0)));
        assert_eq!(p[1], ("integrator.kind", &toml::Value::from("dopri5")));
        assert_eq!(p[2], ("controller.kp", &toml::Value::Float(1000.0)));
    }

    #[test]
    fn shards_tile_the_grid_in_order() {
        let g = grid();
        for n in 1..=15 {
            let mut next = 0;
            for i in 0..n {
                let r = g.shard_range(Shard::new(i, n).unwrap());
                assert_eq!(r.start, next);
                assert!(r.len() <= g.len().div_ceil(n));
                next = r.end;
            }
            assert_eq!(next, g.len());
        }
    }

    #[test]
    fn bad_grids_and_shards_are_errors() {
        assert!(Grid::new(vec![]).is_err());
        assert!(Grid::new(vec![GridAxis::floats("controller.kp", &[])]).is_err());
        let twice = Grid::new(vec![
            GridAxis::floats("controller.kp", &[1.0]),
            GridAxis::floats("controller.kp", &[2.0]),
        ]);
        assert!(twice.is_err());
        assert!(Shard::new(3, 3).is_err());
        assert!(Shard::new(0, 0).is_err());
        assert_eq!("2/5".parse::<Shard>().unwrap(), Shard::new(2, 5).unwrap());
        assert!("2-5".parse::<Shard>().is_err());
        assert_eq!(Shard::new(2, 5).unwrap().to_string(), "2/5");
    }

    #[test]
    fn a_bad_value_fails_before_any_run_naming_its_key() {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.002;
        let g = Grid::new(vec![GridAxis::floats("controller.kp", &[1000.0, -1.0])]).unwrap();
        let err = run_grid(&sc, Path::new("."), &g, Shard::ALL, 2).unwrap_err();
        assert!(err.to_string().contains("controller.kp"), "{err}");
    }

    #[test]
    fn progress_is_reported_once_per_point_of_the_shard() {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.002;
        let g = grid();
        let shard = Shard::new(1, 3).unwrap();
        let seen = Mutex::new(Vec::new());
        let rows = run_grid_with_progress(
            &sc,
            Path::new("."),
            &g,
            shard,
            2,
            &|i, s| {
                seen.lock().unwrap().push((i, s.status));
            },
            None,
        )
        .unwrap();
        let mut seen = seen.into_inner().unwrap();
        seen.sort_unstable();
        let want: Vec<(usize, crate::Outcome)> =
            rows.iter().map(|r| (r.index, r.summary.status)).collect();
        assert_eq!(seen, want);
        assert_eq!(rows.len(), g.shard_range(shard).len());
    }

    #[test]
    fn sharded_rows_concatenate_to_the_whole_grid() {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.003;
        let g = grid();
        let strip = |rows: Vec<GridRow>| {
            rows.into_iter()
                .map(|mut r| {
                    r.summary.wall_time_s = 0.0;
                    r
                })
                .collect::<Vec<_>>()
        };
        let all = strip(run_grid(&sc, Path::new("."), &g, Shard::ALL, 3).unwrap());
        assert_eq!(all.len(), g.len());
        assert!(all.iter().enumerate().all(|(i, r)| r.index == i));
        let mut joined = Vec::new();
        for i in 0..5 {
            let s = Shard::new(i, 5).unwrap();
            joined.extend(strip(run_grid(&sc, Path::new("."), &g, s, 1).unwrap()));
        }
        assert_eq!(joined, all);
        let row = all[7].to_json().unwrap();
        assert_eq!(row["controller.k_nm"], 110.0);
        assert_eq!(row["integrator.kind"], "dopri5");
        assert_eq!(row["status"], "completed");
    }
}
