#![doc = include_str!("../README.md")]
//! ## The API
//!
//! [`Simulation`] (built by [`Simulation::builder`], which checks its [`RunSettings`])
//! integrates the closed loop on the state `(θ, θ̇, W)` with fixed-step RK4 or
//! adaptive Dormand–Prince 5(4) ([`Integrator`]), running branch-following FK at every stage,
//! with the controller either continuous (inside every stage) or sampled with a zero-order hold
//! ([`ControlTiming`]); settings are [`RunSettings`]. A run gives a [`RunResult`]: its
//! [`Record`]s and a [`StopReason`]. Scenarios are TOML files ([`Scenario`], the commented
//! template [`PAPER_TEMPLATE`]); a scenario key can be set from outside the file through the
//! same parser ([`Scenario::set`]). Runs are written as `timeseries.csv` and `summary.json`
//! (the run directory: [`RunDirWriter`] as the run goes, [`write_run_dir`] after, and
//! [`read_timeseries`], [`read_run_end`] to read it back;
//! [`write_csv`], [`write_summary`], [`summary_json`], columns [`CSV_COLUMNS`]); a corridor
//! as [`corridor_json`] and `corridor.csv` ([`write_corridor_csv`]). [`run_grid`] runs a
//! scenario over the
//! grid of values of any keys ([`GridAxis::parse`] reads a key's values as a user writes them),
//! split into deterministic shards for many machines ([`Shard`]), its files `sweep.json` and
//! `sweep.csv` written, read and merged by [`SweepFile`].
//! Errors are [`SimError`]. The integrator and the stop conditions: `docs/model.md` §9.

mod corridor_out;
mod error;
mod grid;
mod output;
mod overrides;
mod robust;
mod run_dir;
mod runner;
mod scenario;
mod sweep_file;

pub use corridor_out::{CORRIDOR_CSV_COLUMNS, corridor_json, write_corridor_csv};
pub use error::{SimError, error_chain};
pub use grid::{Grid, GridAxis, GridRow, MAX_GRID_POINTS, Shard, run_grid, run_grid_with_progress};
pub use output::summary_json;
pub use output::{
    Aggregates, CSV_COLUMNS, CsvWriter, Outcome, RunStats, Summary, write_csv, write_summary,
};
use robust::plant_start;
pub use robust::{Actuators, Robustness, Sensors};
pub use run_dir::{
    RunDirWriter, RunEnd, SCENARIO_TOML, SUMMARY_JSON, TIMESERIES_CSV, parse_timeseries,
    read_run_end, read_timeseries, write_run_dir,
};
pub use runner::{
    ControlTiming, DEFAULT_OUTPUT_INTERVAL_S, DEFAULT_S_STOP, DOPRI_FIRST_STEP_S, DOPRI_MIN_STEP_S,
    Integrator, KeepRecords, MIN_STEP_S, PAPER_DT_S, PAPER_DURATION_S, Record, RecordSink,
    RunOptions, RunResult, RunSettings, Simulation, SimulationBuilder, Stage, State, StopReason,
};
pub use scenario::{
    ActuatorsConfig, BARRIER_NULL_DAMPING_PER_S, ControllerConfig, ControllerKind, CorridorConfig,
    IntegratorConfig, IntegratorKind, ManipulatorConfig, PAPER_TEMPLATE, PathConfig, PathKind,
    PathShape, PerLeg, PlantConfig, PotentialKind, RunConfig, ScalingKind, Scenario, SensorsConfig,
    StartConfig,
};
pub use sweep_file::{SweepFile, sweep_summary_columns};

/// The lower-layer types in this crate's signatures.
pub use rrr3_control::{ControlOutput, Controller, Reference};
pub use rrr3_dynamics::{Model, StepEval};
pub use rrr3_geometry::{Configuration, Pose, WorkingMode};
pub use rrr3_velocity::Kinematics;
/// The layers below and the linear algebra, re-exported so a dependent of this crate alone
/// need not match their versions by hand.
pub use {nalgebra, rrr3_analysis, rrr3_control, rrr3_dynamics, rrr3_geometry, rrr3_velocity};
