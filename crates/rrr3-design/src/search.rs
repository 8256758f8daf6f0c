//! The search: argmin's particle swarm over the variables' box, batches of designs evaluated
//! by an [`Evaluator`], every design kept.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use argmin::core::{CostFunction, Executor};
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng as _;

use crate::{DesignError, Evaluation, Problem};

/// The search's settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SearchOptions {
    /// Designs to evaluate (at least 1).
    pub budget: usize,
    /// The swarm's seed: the same seed gives the same result, bit for bit.
    pub seed: u64,
    /// Particles of the swarm (0: 10 + 5 per variable); at most the budget.
    pub particles: usize,
}

impl SearchOptions {
    /// The particles the swarm uses for `n_vars` variables.
    pub fn particles_for(&self, n_vars: usize) -> usize {
        match self.particles {
            0 => 10 + 5 * n_vars,
            n => n,
        }
        .min(self.budget)
        .max(1)
    }
}

/// Evaluates a batch of designs: the search's one door to the machines that do the work.
pub trait Evaluator: Sync {
    /// Evaluates designs `xs`, numbered from `first_index`, and returns one entry per design
    /// in order: `None` for a design not evaluated (the search was interrupted), which ends
    /// the search. Every design must come back as [`Problem::evaluate`] gives it, so that a
    /// search is the same on any evaluator.
    fn evaluate(
        &self,
        problem: &Problem,
        first_index: usize,
        xs: &[Vec<f64>],
    ) -> Result<Vec<Option<Evaluation>>, DesignError>;
}

/// The designs of a batch on this machine's threads, each taking the next design as it
/// finishes one; an interrupt flag (Ctrl-C) stops them, and a callback sees each design done
/// (a progress bar).
pub struct Threads<'a> {
    threads: usize,
    interrupt: Option<&'a AtomicBool>,
    on_done: Option<&'a (dyn Fn(&Evaluation) + Sync)>,
}

impl<'a> Threads<'a> {
    /// On `threads` threads (0: all cores).
    pub fn new(threads: usize) -> Self {
        let threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        };
        Self {
            threads,
            interrupt: None,
            on_done: None,
        }
    }

    /// Stops (designs not started are `None`, a design cut off is dropped) once `flag` is
    /// set.
    pub fn with_interrupt(mut self, flag: &'a AtomicBool) -> Self {
        self.interrupt = Some(flag);
        self
    }

    /// Calls `f` with each design done (from the worker threads).
    pub fn with_on_done(mut self, f: &'a (dyn Fn(&Evaluation) + Sync)) -> Self {
        self.on_done = Some(f);
        self
    }

    fn stopped(&self) -> bool {
        self.interrupt.is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

impl Evaluator for Threads<'_> {
    fn evaluate(
        &self,
        problem: &Problem,
        first_index: usize,
        xs: &[Vec<f64>],
    ) -> Result<Vec<Option<Evaluation>>, DesignError> {
        let next = AtomicUsize::new(0);
        let done: Mutex<Vec<Option<Evaluation>>> = Mutex::new(vec![None; xs.len()]);
        let threads = self.threads.min(xs.len()).max(1);
        std::thread::scope(|scope| {
            for _ in 0..threads {
                scope.spawn(|| {
                    while !self.stopped() {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(x) = xs.get(k) else { break };
                        let e = problem.evaluate(first_index + k, x, self.interrupt);
                        if self.stopped() {
                            // Possibly cut off (its torque run): not kept.
                            break;
                        }
                        if let Some(f) = self.on_done {
                            f(&e);
                        }
                        if let Ok(mut d) = done.lock() {
                            d[k] = Some(e);
                        }
                    }
                });
            }
        });
        Ok(done.into_inner().unwrap_or_else(|e| e.into_inner()))
    }
}

/// A search's result: every design evaluated, the baseline, the best and the front.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct DesignRun {
    /// Every design evaluated, in the order of their index.
    pub evaluations: Vec<Evaluation>,
    /// The first task's own robot.
    pub baseline: Evaluation,
    /// The non-dominated designs (see [`crate::pareto`]).
    pub pareto: Vec<Evaluation>,
    /// The search stopped early (Ctrl-C): the result is the best so far.
    pub interrupted: bool,
    /// The options it ran with.
    pub options: SearchOptions,
    /// The particles of the swarm.
    pub particles: usize,
}

impl DesignRun {
    /// The design with the largest margin > 0 (the first of equals), if any.
    pub fn best(&self) -> Option<&Evaluation> {
        self.evaluations
            .iter()
            .filter(|e| e.margin > 0.0)
            .fold(None::<&Evaluation>, |b, e| match b {
                Some(b) if b.margin >= e.margin => Some(b),
                _ => Some(e),
            })
    }

    /// The tasks that no design evaluated has a corridor through.
    pub fn tasks_never_passed<'p>(&self, problem: &'p Problem) -> Vec<&'p str> {
        problem
            .tasks()
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                self.evaluations
                    .iter()
                    .all(|e| e.per_task.get(*k).is_none_or(|t| t.margin <= 0.0))
            })
            .map(|(_, t)| t.name.as_str())
            .collect()
    }
}

/// The search's state, seen by the cost function argmin's executor owns.
struct Log<'a> {
    problem: &'a Problem,
    evaluator: &'a dyn Evaluator,
    budget: usize,
    next_index: AtomicUsize,
    evaluations: Mutex<Vec<Evaluation>>,
    interrupted: AtomicBool,
    error: Mutex<Option<DesignError>>,
}

/// The cost argmin minimises: −margin.
struct Cost<'a>(&'a Log<'a>);

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.bulk_cost(&[x])?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, argmin::core::Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
    {
        let log = self.0;
        let start = log.next_index.fetch_add(params.len(), Ordering::Relaxed);
        // The last batch is cut at the budget.
        let n = params.len().min(log.budget.saturating_sub(start));
        let xs: Vec<Vec<f64>> = params[..n].iter().map(|p| p.borrow().clone()).collect();
        let results = match log.evaluator.evaluate(log.problem, start, &xs) {
            Ok(r) => r,
            Err(e) => {
                if let Ok(mut slot) = log.error.lock() {
                    slot.get_or_insert(e);
                }
                return Err(argmin::core::Error::msg("the evaluator failed"));
            }
        };
        let costs: Vec<f64> = (0..params.len())
            .map(|k| {
                results
                    .get(k)
                    .and_then(Option::as_ref)
                    .map_or(0.0, |e| -e.margin)
            })
            .collect();
        let complete = results.len() == n && results.iter().all(Option::is_some);
        if !complete {
            log.interrupted.store(true, Ordering::Relaxed);
        }
        if let Ok(mut evals) = log.evaluations.lock() {
            evals.extend(results.into_iter().flatten());
        }
        if !complete || n < params.len() {
            return Err(argmin::core::Error::msg(
                "the search stopped (budget spent or interrupted)",
            ));
        }
        Ok(costs)
    }
}

/// Searches `problem`'s box for the widest margin, evaluating `options.budget` designs (fewer
/// if `evaluator` is interrupted) in batches of one swarm's particles.
pub fn search(
    problem: &Problem,
    options: &SearchOptions,
    evaluator: &dyn Evaluator,
) -> Result<DesignRun, DesignError> {
    if options.budget == 0 {
        return Err(DesignError::Option {
            option: "budget",
            why: "at least 1 design".into(),
        });
    }
    let baseline = problem.baseline()?;
    let particles = options.particles_for(problem.vars().len());
    let log = Log {
        problem,
        evaluator,
        budget: options.budget,
        next_index: AtomicUsize::new(0),
        evaluations: Mutex::new(Vec::new()),
        interrupted: AtomicBool::new(false),
        error: Mutex::new(None),
    };
    let lower: Vec<f64> = problem.vars().iter().map(|v| v.lo()).collect();
    let upper: Vec<f64> = problem.vars().iter().map(|v| v.hi()).collect();
    let solver = ParticleSwarm::new((lower, upper), particles)
        .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(options.seed));
    // Enough iterations to spend the budget (the first batch is the swarm's initialisation);
    // the last batch is cut at the budget.
    let iterations = options.budget.div_ceil(particles).saturating_sub(1) as u64;
    // The search ends by its iterations, by the budget (its last batch cut short) or by an
    // interrupt; either way the log holds every design evaluated, which is the result.
    let _ = Executor::new(Cost(&log), solver)
        .configure(|s| s.max_iters(iterations))
        .run();
    if let Some(e) = log.error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let mut evaluations = log
        .evaluations
        .into_inner()
        .unwrap_or_else(|e| e.into_inner());
    evaluations.sort_by_key(|e| e.index);
    let pareto = crate::pareto(&evaluations, problem.objectives());
    Ok(DesignRun {
        evaluations,
        baseline,
        pareto,
        interrupted: log.interrupted.into_inner(),
        options: *options,
        particles,
    })
}
