//! Helpers shared by the end-to-end tests of the `shatter` binary.
// Each test binary uses only some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A 2 mm sample at 80 m/s with the bending-healing preset and a short
/// healing time: breaks, heals and some fragments within 6000 steps
/// (tests/golden.rs, tests/resume.rs). Add an `output.snapshot_interval`.
pub const SHORT_IMPACT: &[&str] = &[
    "sample.radius=2e-3",
    "sample.cache_packings=false",
    "impact.velocity=80",
    "breaking.preset=bending-healing",
    "breaking.healing_time=1e-6",
    "run.max_time=6e-5",
];

/// The small bar of tests/bend_run.rs, run past the crack's half height
/// (tests/golden.rs, tests/resume.rs, tests/campaign.rs). Add an
/// `output.snapshot_interval`.
pub const SMALL_BEND: &[&str] = &[
    "bar.length_cells=24",
    "bar.depth_cells=12",
    "plates.side_cells=4",
    "plates.support_inset_cells=3",
    "plates.velocity=2.0",
    "run.max_time=6e-4",
];

/// `sets` and one more `--set` value.
pub fn and(sets: &[&'static str], more: &'static str) -> Vec<&'static str> {
    sets.iter().copied().chain([more]).collect()
}

/// A scratch directory of its own for each test, removed on drop. The name
/// holds the test binary, the process and the test, so parallel tests never share one.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "shatter-{}-{}-{test}",
            env!("CARGO_CRATE_NAME"),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create scratch dir");
        Scratch(dir)
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `shatter ARGS…` in `cwd`, so that a stray default `runs/` lands in the scratch dir.
pub fn shatter(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shatter"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("run the shatter binary")
}
