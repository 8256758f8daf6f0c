//! # rrr3-sim: the simulation runner
//!
//! Built on `rrr3-control`. It integrates the closed loop on the state `(θ, θ̇)` with
//! fixed-step RK4 or adaptive Dormand–Prince 5(4), running branch-following FK at every
//! stage, with the controller either continuous (inside every stage) or sampled with a
//! zero-order hold ([`Simulation`]). Why a run stopped is a [`StopReason`]; a failed run keeps
//! every record up to the failure. Scenarios are TOML files ([`Scenario`]), and runs are
//! written as `timeseries.csv` and `summary.json` ([`write_csv`], [`write_summary`]).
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
mod output;
mod runner;
mod scenario;
mod sweep;

pub use error::SimError;
pub use output::{CSV_COLUMNS, CsvWriter, RunStats, Summary, record_row, write_csv, write_summary};
pub use runner::{
    ControlTiming, DEFAULT_OUTPUT_INTERVAL_S, DEFAULT_S_STOP, Integrator, KeepRecords, Record,
    RecordSink, RunOptions, RunResult, RunSettings, Simulation, State, StopReason,
};
pub use scenario::{
    BARRIER_NULL_DAMPING_PER_S, ControllerConfig, ControllerKind, CorridorConfig, IntegratorConfig,
    IntegratorKind, ManipulatorConfig, PAPER_TEMPLATE, PathConfig, PathKind, PlantConfig,
    PotentialKind, RunConfig, ScalingKind, Scenario, StartConfig,
};
pub use sweep::{SweepParam, SweepPoint, sweep, sweep_with};
