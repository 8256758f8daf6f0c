#![doc = include_str!("../README.md")]
//! ## The API
//!
//! A [`Problem`] is the tasks ([`Task`]: a scenario and the directory its files are read
//! from), the design variables ([`Var`]), the secondary [`Objective`]s and an optional
//! footprint limit. [`Problem::evaluate`] scores one design ([`Evaluation`], one
//! [`TaskResult`] per task); [`search`] runs the particle swarm over the variables' box with
//! [`SearchOptions`], evaluating each batch through an [`Evaluator`] ([`Threads`] here), and
//! returns a [`DesignRun`]. Its outputs: [`DesignRun::to_json`], [`evaluations_csv`],
//! [`pareto`], [`write_files`]. Errors are [`DesignError`].

mod error;
mod problem;
mod report;
mod search;
mod var;

pub use error::DesignError;
pub use problem::{
    BASE_CENTRE_KEY, BASE_SIDE_KEY, Evaluation, Objective, Problem, Task, TaskResult,
};
pub use report::{evaluations_csv, pareto, record_json, write_files};
pub use search::{DesignRun, Evaluator, SearchOptions, Threads, search};
pub use var::Var;

/// The layer below, re-exported: the scenarios a problem is made of.
pub use rrr3_sim;
