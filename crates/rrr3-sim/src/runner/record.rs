//! What a run writes and keeps: its [`Record`]s, the [`RecordSink`] they stream to, the
//! [`RunOptions`] and [`RunResult`], and the `Recorder` that puts written records on the
//! output grid.

use super::*;

/// One recorded instant of a run (`#[non_exhaustive]`: made by a run, or read back from
/// `timeseries.csv` by [`crate::read_timeseries`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Record {
    /// Time, seconds.
    pub t_s: f64,
    /// The configuration.
    pub config: Configuration,
    /// θ̇, rad/s.
    pub theta_dot: Vector3<f64>,
    /// Platform centroid, metres.
    pub position_m: [f64; 2],
    /// Reference point, metres.
    pub reference_m: [f64; 2],
    /// Tracking error `r1 − r1d`, metres.
    pub error_m: [f64; 2],
    /// S (eq. 37).
    pub s: f64,
    /// `det Jηφ`, m⁴.
    pub det_j_eta_phi: f64,
    /// Applied torque τ, N·m: what the motors give the plant, after the actuators' delay
    /// and saturation ([`Simulation::robustness`]).
    pub tau: Vector3<f64>,
    /// Second-task torque τs, N·m (of the controller's output being applied).
    pub tau_s: Vector3<f64>,
    /// The torque the controller commanded at its latest evaluation, before delay and
    /// saturation, N·m (equal to `tau` in the ideal loop).
    pub tau_cmd: Vector3<f64>,
    /// Which joints' applied torque is clipped at the torque limit.
    pub saturated: [bool; 3],
    /// The tracking error as the controller estimated it at its latest evaluation (its own
    /// FK of the measured θ, its own model), metres. `error_m` is the plant's true error.
    pub error_est_m: [f64; 2],
    /// `|η|∞`, metres.
    pub loop_residual_m: f64,
    /// Kinetic energy, joules.
    pub kinetic_energy_j: f64,
    /// Work done by the actuators since t = 0, joules.
    pub work_j: f64,
}

/// What a run produced: the records it was asked to keep, the aggregates of every step, and
/// why it stopped. Made by a run only (`#[non_exhaustive]`).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct RunResult {
    /// The records kept, in time order, by the policy of [`RunOptions::keep`]: with
    /// [`KeepRecords::All`] (what [`Simulation::run`] does) every written record, i.e. every
    /// point of the output grid up to the stop; with [`KeepRecords::Every`] or
    /// [`KeepRecords::AtMost`] a strided subset that always ends with the last written
    /// record; with [`KeepRecords::None`] nothing. The summary never depends on it: see
    /// [`RunResult::stats`].
    pub records: Vec<Record>,
    /// Records written on the output grid (to the sink, if any), whether kept or not.
    pub records_written: usize,
    /// Aggregates over every step (not only the written records).
    pub stats: RunStats,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Wall-clock time of the integration, seconds; NaN (not measured) without the
    /// `wall-clock` feature.
    pub wall_time_s: f64,
    /// Integrator steps taken (accepted).
    pub steps: usize,
    /// Steps rejected by the adaptive integrator.
    pub rejected_steps: usize,
    /// Derivative evaluations (FK + dynamics + control).
    pub evaluations: usize,
}

impl RunResult {
    /// A run that made nothing: no records, no steps (the shape of a result, for
    /// [`crate::Summary::columns`]).
    pub(crate) fn empty() -> Self {
        Self {
            records: Vec::new(),
            records_written: 0,
            stats: RunStats::new(),
            stop: StopReason::Completed,
            wall_time_s: 0.0,
            steps: 0,
            rejected_steps: 0,
            evaluations: 0,
        }
    }
}

/// Which written records a run keeps in [`RunResult::records`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum KeepRecords {
    /// Every written record (memory grows with the run's length).
    All,
    /// Every n-th written record (n ≥ 1), and the last one.
    Every(usize),
    /// At most about this many records, evenly strided over the run's expected length, and
    /// the last one: a bounded, decimated copy (what the CLI's figures draw).
    AtMost(usize),
    /// None: only the sink sees the records; [`RunResult::stats`] is complete all the same.
    None,
}

/// Where a run's written records go, one at a time, as the run goes (e.g.
/// [`crate::CsvWriter`], which streams them to `timeseries.csv`).
pub trait RecordSink {
    /// Takes the next written record.
    ///
    /// # Errors
    /// Any [`SimError`]; it ends the run ([`Simulation::run_with`] returns it).
    fn record(&mut self, record: &Record) -> Result<(), SimError>;
}

impl<F: FnMut(&Record) -> Result<(), SimError>> RecordSink for F {
    fn record(&mut self, record: &Record) -> Result<(), SimError> {
        self(record)
    }
}

/// How to run: what to keep, where the records go, progress and interruption.
pub struct RunOptions<'a> {
    /// What [`RunResult::records`] keeps.
    pub keep: KeepRecords,
    /// Receives every written record, in time order.
    pub sink: Option<&'a mut dyn RecordSink>,
    /// Called with the simulated time now and then (every 2000 RK4 steps, every 0.2 s of
    /// Dormand–Prince time).
    pub progress: Option<&'a mut dyn FnMut(f64)>,
    /// Checked before every step: once it reads `true` the run stops with
    /// [`StopReason::Interrupted`] at the time reached, and the last step's record is written.
    pub interrupt: Option<&'a AtomicBool>,
}

impl RunOptions<'_> {
    /// Keep every record; no sink, progress or interrupt (what [`Simulation::run`] does).
    pub fn keep_all() -> Self {
        Self {
            keep: KeepRecords::All,
            sink: None,
            progress: None,
            interrupt: None,
        }
    }
}

/// The run's bookkeeping: the aggregates of every step, the output grid, the kept records.
pub(super) struct Recorder<'a> {
    pub(super) sink: Option<&'a mut dyn RecordSink>,
    /// Keep every `keep_stride`-th written record; 0: none.
    pub(super) keep_stride: usize,
    pub(super) records: Vec<Record>,
    pub(super) written: usize,
    pub(super) stats: RunStats,
    /// The last step's record, when it was not on the grid (written by `finish`).
    pub(super) pending: Option<Record>,
    /// The last written record, when it was not kept (kept by `finish`).
    pub(super) unkept: Option<Record>,
}

impl<'a> Recorder<'a> {
    pub(super) fn new(
        sink: Option<&'a mut dyn RecordSink>,
        keep: KeepRecords,
        expected: usize,
    ) -> Self {
        let keep_stride = match keep {
            KeepRecords::All => 1,
            KeepRecords::Every(n) => n.max(1),
            KeepRecords::AtMost(m) => expected.div_ceil(m.max(2)).max(1),
            KeepRecords::None => 0,
        };
        // Bounded: a long run with `All` grows the vector as it goes.
        let reserve = expected
            .checked_div(keep_stride)
            .map_or(0, |n| (n + 2).min(1 << 16));
        Self {
            sink,
            keep_stride,
            records: Vec::with_capacity(reserve),
            written: 0,
            stats: RunStats::new(),
            pending: None,
            unkept: None,
        }
    }

    /// One step's record: into the aggregates always, to the output if `on_grid`.
    #[inline]
    pub(super) fn step(&mut self, r: Record, on_grid: bool) -> Result<(), SimError> {
        self.stats.add(&r);
        if on_grid {
            self.pending = None;
            self.emit(r)
        } else {
            self.pending = Some(r);
            Ok(())
        }
    }

    pub(super) fn emit(&mut self, r: Record) -> Result<(), SimError> {
        if let Some(s) = self.sink.as_deref_mut() {
            s.record(&r)?;
        }
        if self.keep_stride > 0 {
            if self.written.is_multiple_of(self.keep_stride) {
                self.records.push(r);
                self.unkept = None;
            } else {
                self.unkept = Some(r);
            }
        }
        self.written += 1;
        Ok(())
    }

    /// Writes the last step reached if it was off the grid; keeps the last written record.
    pub(super) fn finish(&mut self) -> Result<(), SimError> {
        if let Some(r) = self.pending.take() {
            self.emit(r)?;
        }
        if let Some(r) = self.unkept.take() {
            self.records.push(r);
        }
        Ok(())
    }
}
