//! Standard output and error that never panic.
//!
//! Rust ignores SIGPIPE, so `std::println!` panics (exit 101) once the reader of a pipe has
//! gone (`rrr3 ik ... --json | head -1`), and `std::eprintln!` does the same on a closed
//! stderr. This module's `println!`, `print!`, `eprintln!` and `eprint!` shadow the standard
//! ones in the whole crate (they are defined before the other modules, `#[macro_use]`):
//!
//! - stdout: the first failed write marks stdout closed and every later write is dropped; the
//!   command goes on (a run still writes its files and figures) and ends with its own exit
//!   code. A closed pipe (EPIPE) is then a quiet end, as in cargo and ripgrep; any other
//!   write error is reported by `main` as an error (exit 2) once the command is done.
//! - stderr: progress and notes; a failed write is dropped (there is nowhere to report it).

use std::fmt;
use std::io::{self, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
static STDOUT_ERROR: Mutex<Option<io::Error>> = Mutex::new(None);

/// Writes to stdout unless it has failed before; see the module doc.
pub fn stdout(args: fmt::Arguments<'_>) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != io::ErrorKind::BrokenPipe
            && let Ok(mut slot) = STDOUT_ERROR.lock()
        {
            slot.get_or_insert(e);
        }
    }
}

/// Writes to stderr; a failure is dropped.
pub fn stderr(args: fmt::Arguments<'_>) {
    let _ = io::stderr().lock().write_fmt(args);
}

/// A write to stdout that failed with something other than a closed pipe, if any.
pub fn stdout_error() -> Option<io::Error> {
    STDOUT_ERROR.lock().ok().and_then(|mut e| e.take())
}

/// `println!` that never panics (see the module doc).
macro_rules! println {
    () => {
        $crate::out::stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::out::stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` that never panics (see the module doc).
macro_rules! print {
    ($($arg:tt)*) => {
        $crate::out::stdout(format_args!($($arg)*))
    };
}

/// `eprintln!` that never panics (see the module doc).
macro_rules! eprintln {
    () => {
        $crate::out::stderr(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::out::stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprint!` that never panics (see the module doc).
macro_rules! eprint {
    ($($arg:tt)*) => {
        $crate::out::stderr(format_args!($($arg)*))
    };
}
