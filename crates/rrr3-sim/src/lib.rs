//! # rrr3-sim: the simulation runner
//!
//! Built on `rrr3-control`. It integrates the closed loop on the state `(θ, θ̇)` with
//! fixed-step RK4 or adaptive Dormand–Prince 5(4), running branch-following FK at every
//! stage, with the controller either continuous (inside every stage) or sampled with a
//! zero-order hold ([`Simulation`]). Why a run stopped is a [`StopReason`]; a failed run keeps
//! every record up to the failure. Scenarios are TOML files ([`Scenario`]), and runs are
//! written as `timeseries.csv` and `summary.json` ([`write_csv`], [`write_summary`]). A
//! scenario key can be set from outside the file through the same parser
//! ([`Scenario::set`]), and a scenario run over the grid of values of any keys, split into
//! deterministic shards for many machines ([`run_grid`], [`Shard`]).
//!
//! It knows nothing about plotting or command lines.
//!
//! ```
//! use rrr3_sim::{Scenario, StopReason};
//! let mut sc = Scenario::paper();
//! sc.run.duration_s = 0.01; // a short piece of the paper's run
//! let sim = sc.build(std::path::Path::new("."))?;
//! let run = sim.run();
//! assert_eq!(run.stop, StopReason::Completed);
//! assert!(run.records.iter().all(|r| r.loop_residual_m <= 1e-12));
//! # Ok::<(), rrr3_sim::SimError>(())
//! ```

mod error;
mod grid;
mod output;
mod overrides;
mod runner;
mod scenario;
mod sweep;

pub use error::SimError;
pub use grid::{Grid, GridAxis, GridRow, MAX_GRID_POINTS, Shard, run_grid, run_grid_with_progress};
pub use output::summary_json;
pub use output::{CSV_COLUMNS, Summary, record_row, write_csv, write_summary};
pub use runner::{
    ControlTiming, DEFAULT_S_STOP, Integrator, Record, RunResult, RunSettings, Simulation, State,
    StopReason,
};
pub use scenario::{
    BARRIER_NULL_DAMPING_PER_S, ControllerConfig, ControllerKind, CorridorConfig, IntegratorConfig,
    IntegratorKind, ManipulatorConfig, PAPER_TEMPLATE, PathConfig, PathKind, PlantConfig,
    PotentialKind, RunConfig, ScalingKind, Scenario, StartConfig,
};
pub use sweep::{SweepParam, SweepPoint, sweep};
