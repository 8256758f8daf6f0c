//! The per-step path allocates nothing (the dynamics invariant of docs/ARCHITECTURE.md): a counting
//! global allocator shows zero heap allocations over 1000 steps of branch-following FK +
//! velocity set + reduced model ([`Model::evaluate`], and [`Model::evaluate_from`] as the
//! integrator uses it) + forward dynamics + the multiplier form.
//!
//! Counting is per thread (a thread-local flag and counter): whatever the test harness's other
//! threads, or the other test here, allocate meanwhile is not counted.
#![allow(
    unsafe_code,
    reason = "a counting global allocator must implement the unsafe GlobalAlloc trait"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

use nalgebra::Vector3;
use rrr3::dynamics::Model;
use rrr3::geometry::{BranchOptions, PotentialScale};

/// Wraps the system allocator and counts the allocations of armed threads.
struct Counting;

thread_local! {
    /// Whether this thread's allocations are counted. Both thread-locals are
    /// `const`-initialised `Cell`s without destructors, so touching them never allocates (and
    /// never recurses into the allocator).
    static ARMED: Cell<bool> = const { Cell::new(false) };
    /// Allocations (alloc, alloc_zeroed, realloc) this thread made while armed.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note_allocation() {
    // `try_with`: during thread teardown the slots may be gone; such allocations are not ours.
    if ARMED.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged, so
// `Counting` upholds exactly the contract `System` does; the counting itself touches only
// const thread-local `Cell`s, which do not allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded unchanged; the caller guarantees `layout` is valid.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: forwarded unchanged; the caller guarantees `ptr` came from this allocator
        // with `layout`, and `new_size` is valid.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged; `ptr` was allocated by `System` with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Counts the allocations that `f` makes on this thread.
fn allocations_in<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = ALLOCATIONS.with(Cell::get);
    ARMED.with(|a| a.set(true));
    let out = f();
    ARMED.with(|a| a.set(false));
    (ALLOCATIONS.with(Cell::get) - before, out)
}

/// Steps along the measured motion.
const STEPS: usize = 1000;
/// Step of the measured motion: θ moves by `THETA_RATE·DT` per step.
const DT_S: f64 = 1e-3;
/// Active rates of the measured motion, rad/s (a small, regular motion from the paper start).
const THETA_RATE: [f64; 3] = [-0.2, 0.1, 0.2];

#[test]
fn the_counter_sees_allocations() {
    // The instrument works: a Vec on an armed thread is counted.
    let (n, v) = allocations_in(|| black_box(vec![1.0f64; 16]));
    assert!(n >= 1, "the counting allocator missed a Vec allocation");
    drop(v);
}

#[test]
fn fk_velocity_and_dynamics_steps_allocate_nothing() {
    let (m, q0) = rrr3::reference::paper_start();
    let model = Model::new(m);
    let opts = BranchOptions::default();
    let scale = PotentialScale::default();
    let theta_dot = Vector3::from(THETA_RATE);
    let tau = Vector3::new(0.05, -0.02, 0.03);

    // One step outside the measurement, so nothing lazily initialised is counted.
    let warm = model
        .evaluate(&q0, &q0.theta, &theta_dot, scale, &opts)
        .expect("regular start");
    black_box(warm.reduced.forward(&tau).expect("regular"));
    black_box(
        model
            .multipliers(&warm.vel.kin, &warm.vel.rates, &tau)
            .expect("regular"),
    );

    let (count, result) = allocations_in(|| {
        let mut prev = q0;
        let mut checksum = 0.0;
        for n in 1..=STEPS {
            let theta = q0.theta + theta_dot * (n as f64 * DT_S);
            // An error would allocate (its message); report it after disarming.
            let ev = match model.evaluate(
                black_box(&prev),
                black_box(&theta),
                black_box(&theta_dot),
                scale,
                &opts,
            ) {
                Ok(ev) => ev,
                Err(e) => return Err((n, e)),
            };
            let acc = match ev.reduced.forward(black_box(&tau)) {
                Ok(a) => a,
                Err(e) => return Err((n, e)),
            };
            let sol = match model.multipliers(&ev.vel.kin, &ev.vel.rates, black_box(&tau)) {
                Ok(s) => s,
                Err(e) => return Err((n, e)),
            };
            // The integrator's form: FK predicted from the step start's factored Jacobians.
            let ev2 = match model.evaluate_from(
                black_box(&ev.vel.kin),
                black_box(&(theta + theta_dot * (0.5 * DT_S))),
                black_box(&theta_dot),
                scale,
                &opts,
            ) {
                Ok(ev) => ev,
                Err(e) => return Err((n, e)),
            };
            let acc2 = match ev2.reduced.forward(black_box(&tau)) {
                Ok(a) => a,
                Err(e) => return Err((n, e)),
            };
            checksum += acc[0] + acc2[1] + sol.lambda[0] + ev.vel.kin.s();
            prev = ev.config;
        }
        Ok(black_box(checksum))
    });
    let checksum = result.unwrap_or_else(|(n, e)| panic!("step {n}: {e}"));
    assert!(checksum.is_finite());
    assert_eq!(
        count, 0,
        "{count} heap allocations in {STEPS} steps of evaluate + forward + multipliers + evaluate_from"
    );
}

/// Steps that branch following must halve allocate nothing either: the refusal that triggers
/// a halving ([`rrr3::geometry::GeometryError::BranchJump`], Copy fields only) is built and dropped without
/// touching the heap.
///
/// The steps are made large (0.05 rad of θ per step) and the correction test strict
/// (`max_correction_ratio = 1e-3`, `correction_floor_rad = 1e-9`), so that most full steps
/// fail the correction test and are rescued by halving; the test asserts that halvings
/// really happened, so it cannot pass vacuously.
#[test]
fn steps_that_halve_allocate_nothing() {
    let (m, q0) = rrr3::reference::paper_start();
    let model = Model::new(m);
    let opts = BranchOptions {
        max_correction_ratio: 1e-3,
        correction_floor_rad: 1e-9,
        ..BranchOptions::default()
    };
    let scale = PotentialScale::default();
    let theta_dot = Vector3::from(THETA_RATE);
    // θ per step: 0.05 rad on the largest joint (THETA_RATE·0.25 s).
    let big_dt_s = 0.25;
    black_box(
        model
            .evaluate(&q0, &q0.theta, &theta_dot, scale, &opts)
            .expect("regular start"),
    );
    let steps = 8;
    let (count, result) = allocations_in(|| {
        let mut prev = q0;
        let mut halvings = 0u32;
        for n in 1..=steps {
            let theta = q0.theta + theta_dot * (n as f64 * big_dt_s);
            let ev = match model.evaluate(
                black_box(&prev),
                black_box(&theta),
                &theta_dot,
                scale,
                &opts,
            ) {
                Ok(ev) => ev,
                Err(e) => return Err((n, e)),
            };
            halvings += ev.fk.halvings;
            prev = ev.config;
        }
        Ok(halvings)
    });
    let halvings = result.unwrap_or_else(|(n, e)| panic!("step {n}: {e}"));
    assert!(
        halvings >= steps as u32,
        "only {halvings} halvings in {steps} steps: the test did not exercise halving"
    );
    assert_eq!(
        count, 0,
        "{count} heap allocations in {steps} steps that halved {halvings} times"
    );
}

/// A closed-loop RK4 step of the runner ([`rrr3::sim::Simulation::step`]: four evaluations,
/// the paper's control law, the reference) allocates nothing either.
#[test]
fn closed_loop_steps_allocate_nothing() {
    let sim = rrr3::sim::Scenario::paper()
        .build(std::path::Path::new("."))
        .expect("the paper's scenario builds");
    let q = sim.start();
    let mut y = rrr3::sim::State::from_column_slice(&[
        q.theta[0], q.theta[1], q.theta[2], 0.0, 0.0, 0.0, 0.0,
    ]);
    let kin = rrr3::velocity::Kinematics::new(sim.model().manipulator(), q).expect("regular start");
    let mut cur = sim.evaluate(0.0, &y, &kin).expect("regular start");
    let mut next = cur.clone();
    let dt = 1e-4;
    // One step outside the measurement.
    y = sim
        .step(0.0, dt, &y, &cur, &mut next)
        .expect("a regular step");
    let steps = 200;
    let (count, result) = allocations_in(|| {
        for n in 1..=steps {
            std::mem::swap(&mut cur, &mut next);
            match sim.step(n as f64 * dt, dt, &y, &cur, &mut next) {
                Ok(y1) => y = y1,
                Err(stop) => return Err((n, stop)),
            }
        }
        Ok(())
    });
    result.unwrap_or_else(|(n, stop)| panic!("step {n}: {}", stop.describe()));
    assert_eq!(
        count, 0,
        "{count} heap allocations in {steps} closed-loop steps"
    );
}
