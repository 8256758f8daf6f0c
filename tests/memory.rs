//! A run's memory does not grow with its length (issue 10): with its records streamed to a
//! sink and none kept, the heap's high-water mark of a 2 s run is that of a 0.5 s run.
//!
//! A global allocator counts the live heap bytes and their peak. The test binary has this one
//! test, so nothing else allocates meanwhile (the harness's own threads are idle while it
//! runs). The instrument is checked too: keeping every record does show the growth.
#![allow(
    unsafe_code,
    reason = "a counting global allocator must implement the unsafe GlobalAlloc trait"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rrr3::sim::{CsvWriter, KeepRecords, Record, RunOptions, Scenario, StopReason};

/// Wraps the system allocator and tracks the live bytes and their peak.
struct Tracking;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(n: usize) {
    let now = LIVE.fetch_add(n, Ordering::Relaxed) + n;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

fn shrink(n: usize) {
    LIVE.fetch_sub(n, Ordering::Relaxed);
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged, so
// `Tracking` upholds exactly the contract `System` does; the bookkeeping touches only atomics,
// which do not allocate.
unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged; the caller guarantees `layout` is valid.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged; the caller guarantees `ptr` came from this allocator
        // with `layout`, and `new_size` is valid.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            shrink(layout.size());
            grow(new_size);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged; the caller guarantees `ptr` came from this allocator.
        unsafe { System.dealloc(ptr, layout) };
        shrink(layout.size());
    }
}

#[global_allocator]
static GLOBAL: Tracking = Tracking;

/// Simulated times of the short and the long run, seconds (the paper's run completes both).
const SHORT_S: f64 = 0.5;
const LONG_S: f64 = 2.0;

/// Slack on the peak of the long run over the short one, bytes: the two runs allocate the same
/// things (the reachability scan's 720 IK kernels, the CSV line buffer, the writer's 8 KiB
/// buffer), so the peaks are equal up to the allocator's bookkeeping of differently sized
/// formatting buffers. Measured: 0 bytes. A record kept per written record would add
/// 1500 × `size_of::<Record>()` ≈ 0.4 MB, a thousand times more.
const FLAT_SLACK_BYTES: usize = 4096;

/// Peak live heap during the run over the live heap before it, bytes; and the records written.
fn peak_of_run(duration_s: f64, keep: KeepRecords) -> (usize, usize) {
    let mut sc = Scenario::paper();
    sc.run.duration_s = duration_s;
    let sim = sc
        .build(Path::new("."))
        .expect("the paper's scenario builds");
    let mut csv = CsvWriter::new(std::io::sink(), "sink").expect("header");
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let run = sim
        .run_with(RunOptions {
            keep,
            sink: Some(&mut csv),
            ..RunOptions::keep_all()
        })
        .expect("a sink into io::sink does not fail");
    let peak = PEAK.load(Ordering::Relaxed) - before;
    assert_eq!(run.stop, StopReason::Completed);
    (peak, run.records_written)
}

#[test]
fn memory_does_not_grow_with_the_length_of_a_streamed_run() {
    let (short, n_short) = peak_of_run(SHORT_S, KeepRecords::None);
    let (long, n_long) = peak_of_run(LONG_S, KeepRecords::None);
    assert_eq!((n_short, n_long), (501, 2001));
    eprintln!("streamed: peak {short} B over {SHORT_S} s, {long} B over {LONG_S} s");
    assert!(
        long <= short + FLAT_SLACK_BYTES,
        "streamed: peak {long} B over {LONG_S} s vs {short} B over {SHORT_S} s"
    );
    // A bounded, decimated copy (what the figures keep) is flat too.
    let (short_d, _) = peak_of_run(SHORT_S, KeepRecords::AtMost(100));
    let (long_d, _) = peak_of_run(LONG_S, KeepRecords::AtMost(100));
    let copy = 101 * std::mem::size_of::<Record>();
    assert!(
        long_d <= short + copy + FLAT_SLACK_BYTES && short_d <= short + copy + FLAT_SLACK_BYTES,
        "decimated: {short_d} B, {long_d} B"
    );

    // The instrument sees growth where there is some: keeping every record costs at least a
    // record per written record more over the longer run.
    let (short_all, _) = peak_of_run(SHORT_S, KeepRecords::All);
    let (long_all, _) = peak_of_run(LONG_S, KeepRecords::All);
    let grown = (n_long - n_short) * std::mem::size_of::<Record>();
    assert!(
        long_all >= short_all + grown,
        "all kept: {long_all} B vs {short_all} B (expected growth ≥ {grown} B)"
    );
}
