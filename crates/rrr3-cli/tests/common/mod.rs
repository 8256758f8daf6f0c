//! What the CLI's test files share: a temporary directory removed on drop, the `rrr3`
//! command and its JSON output.
#![allow(dead_code, reason = "each test file uses the helpers it needs")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A directory under the system temp dir, unique per process and call, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// A new empty directory named after `tag`.
    pub fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("rrr3-cli-test-{}-{tag}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        Self(dir)
    }
    /// The directory.
    #[allow(dead_code, reason = "not every test file uses every helper")]
    pub fn path(&self) -> &Path {
        &self.0
    }
    /// A path inside it.
    #[allow(dead_code, reason = "not every test file uses every helper")]
    pub fn join(&self, p: &str) -> PathBuf {
        self.0.join(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the `rrr3` binary that cargo built for these tests.
pub fn rrr3(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rrr3"))
        .args(args)
        .output()
        .expect("run rrr3")
}

/// The JSON on stdout of a run that succeeded (else a failure naming its exit and stderr).
pub fn stdout_json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "exit {:?}, stderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}
