//! Runs beyond the limits are refused before anything is built or written
//! (README, "Limits"): exit 2 within seconds, a message that names the key,
//! the estimate or the limit, and an empty scratch directory.

use std::time::{Duration, Instant};

mod common;
use common::{Scratch, shatter};

#[test]
fn oversized_and_absurd_runs_exit_2_and_write_nothing() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["impact", "--set", "sample.radius=1"],
            &["estimate", "particles", "run.max_memory_gib"],
        ),
        (
            &[
                "bend",
                "--set",
                "bar.length_cells=100000",
                "--set",
                "bar.depth_cells=100000",
            ],
            &["estimate", "polygons", "run.max_memory_gib"],
        ),
        (
            &["impact", "--threads", "10000"],
            &["--threads", "from 1 to"],
        ),
        (&["impact", "--threads", "-1"], &["--threads", "from 1 to"]),
        (&["impact", "--seed", "-1"], &["--seed", "from 0 to"]),
        (
            &["impact", "--set", "run.neighbour_skin=1"],
            &["run.neighbour_skin", "sample.diameter_large"],
        ),
        (
            &["impact", "--set", "output.snapshot_interval=1e-12"],
            &["output.max_snapshots = 1000", "snapshots"],
        ),
        (
            &["impact", "--set", "output.timeseries_interval=1e-12"],
            &["output.max_rows"],
        ),
        (
            &["impact", "--set", "run.quiet_steps=1.5"],
            &["run.quiet_steps", "an integer >= 1"],
        ),
        (
            &["impact", "--set", "material.particle_density=1e-300"],
            &["material.particle_density"],
        ),
        (&["fbm", "--fibers", "-5"], &["--fibers", "between 1 and"]),
    ];
    for (args, needles) in cases {
        let scratch = Scratch::new("limits");
        let mut all: Vec<&str> = args.to_vec();
        all.extend(["--out", "out"]);
        let started = Instant::now();
        let output = shatter(&scratch.0, &all);
        let elapsed = started.elapsed();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        for needle in *needles {
            assert!(
                stderr.contains(needle),
                "{args:?}: no `{needle}` in {stderr}"
            );
        }
        assert!(
            elapsed < Duration::from_secs(5),
            "{args:?} took {elapsed:?}"
        );
        let left: Vec<_> = std::fs::read_dir(&scratch.0).unwrap().collect();
        assert!(left.is_empty(), "{args:?} wrote {left:?}");
    }
}

#[test]
fn dry_run_prints_the_estimate_and_writes_nothing() {
    let scratch = Scratch::new("dry-run");
    let output = shatter(&scratch.0, &["impact", "--dry-run", "--out", "out"]);
    assert_eq!(output.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&output.stdout);
    // the default sample: φ (R/r̄)³ = 0.6 (3.5/0.24375)³ ≈ 1776 particles
    assert!(stdout.contains("particles 1776"), "{stdout}");
    assert!(
        stdout.contains("memory") && stdout.contains("snapshots up to 102"),
        "{stdout}"
    );
    assert!(std::fs::read_dir(&scratch.0).unwrap().next().is_none());
}
