//! Checkpoint and resume (docs/architecture.md, "Checkpoints"): a run killed
//! with SIGKILL after its first checkpoint, then `shatter resume`, writes
//! the bytes of the uninterrupted run; SIGTERM ends a run with exit 143 and
//! `stop_reason = "interrupted"`, and `resume` finishes it; a damaged
//! checkpoint is refused with advice to start over.

#![cfg(unix)]

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{SHORT_IMPACT, SMALL_BEND, Scratch, and, shatter};

const IMPACT_TABLES: &[&str] = &[
    "breaks.csv",
    "fragments.csv",
    "timeseries.csv",
    "heals.csv",
    "fragment_history.csv",
    "particles.csv",
    "vtk/particles.pvd",
];

const BEND_TABLES: &[&str] = &[
    "breaks.csv",
    "timeseries.csv",
    "interface.csv",
    "half_height.csv",
    "stress_map.csv",
    "vtk/polygons.pvd",
];

/// The impact of tests/golden.rs with a snapshot every 1e-5 s.
fn impact() -> Vec<&'static str> {
    and(SHORT_IMPACT, "output.snapshot_interval=1e-5")
}

fn args<'a>(
    experiment: &'a str,
    out: &'a str,
    sets: &[&'a str],
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut all = vec![experiment, "--quiet", "--out", out, "--threads", "1"];
    for s in sets {
        all.extend(["--set", s]);
    }
    all.extend_from_slice(extra);
    all
}

fn start(cwd: &Path, all: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_shatter"))
        .current_dir(cwd)
        .args(all)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start shatter")
}

/// Waits until `path` exists (or the process ended, or 60 s passed).
fn wait_for(path: &Path, child: &mut Child) {
    let started = Instant::now();
    while !path.exists() {
        if child.try_wait().expect("poll the run").is_some() {
            panic!("the run ended before {} appeared", path.display());
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

fn resume(cwd: &Path, run: &Path) {
    let run = run.display().to_string();
    let output = shatter(cwd, &["resume", &run, "--quiet"]);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter resume {run}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

fn same_tables(a: &Path, b: &Path, tables: &[&str], what: &str) {
    for t in tables {
        assert!(
            read(&a.join(t)) == read(&b.join(t)),
            "{what}: {t} differs from the uninterrupted run"
        );
    }
}

/// Kills the run with SIGKILL `delays[k]` after its first checkpoint, then
/// resumes it, for each delay.
fn killed_and_resumed(
    experiment: &str,
    sets: &[&str],
    interval: &str,
    tables: &[&str],
    delays: &[u64],
) {
    let scratch = Scratch::new(&format!("resume-{experiment}"));
    let whole = scratch.path("whole");
    let out = whole.display().to_string();
    let output = shatter(&scratch.0, &args(experiment, &out, sets, &[]));
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for (k, delay) in delays.iter().enumerate() {
        let run = scratch.path(&format!("killed-{k}"));
        let out = run.display().to_string();
        let mut child = start(
            &scratch.0,
            &args(experiment, &out, sets, &["--checkpoint-interval", interval]),
        );
        wait_for(&run.join("checkpoint.bin"), &mut child);
        std::thread::sleep(Duration::from_millis(*delay));
        child.kill().expect("SIGKILL the run");
        let status = child.wait().expect("reap the run");
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(
            status.signal(),
            Some(9),
            "{experiment}: the run ended ({status}) before it was killed {delay} ms after its first checkpoint"
        );
        assert!(
            !run.join("summary.json").exists(),
            "a killed run wrote a summary"
        );
        resume(&scratch.0, &run);
        same_tables(
            &whole,
            &run,
            tables,
            &format!("{experiment} killed {delay} ms after the first checkpoint"),
        );
    }
}

#[test]
fn a_killed_impact_resumes_to_the_same_bytes() {
    killed_and_resumed("impact", &impact(), "5e-6", IMPACT_TABLES, &[0, 60, 200]);
}

#[test]
fn a_killed_bend_resumes_to_the_same_bytes() {
    killed_and_resumed(
        "bend",
        &and(SMALL_BEND, "output.snapshot_interval=1e-4"),
        "3e-5",
        BEND_TABLES,
        &[0, 300, 1000],
    );
}

#[test]
fn sigterm_interrupts_with_143_and_resume_finishes() {
    let scratch = Scratch::new("sigterm");
    let whole = scratch.path("whole");
    let out = whole.display().to_string();
    let output = shatter(&scratch.0, &args("impact", &out, &impact(), &[]));
    assert_eq!(output.status.code(), Some(0));
    let run = scratch.path("term");
    let out = run.display().to_string();
    let mut child = start(
        &scratch.0,
        &args(
            "impact",
            &out,
            &impact(),
            &["--checkpoint-interval", "5e-6"],
        ),
    );
    wait_for(&run.join("checkpoint.bin"), &mut child);
    // SAFETY: kill(2) on the pid of a child we have not reaped.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
    }
    let status = child.wait().expect("reap the run");
    assert_eq!(status.code(), Some(143), "SIGTERM exit: {status}");
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&run.join("summary.json"))).expect("summary.json");
    assert_eq!(summary["stop_reason"], "interrupted");
    resume(&scratch.0, &run);
    same_tables(&whole, &run, IMPACT_TABLES, "impact after SIGTERM");
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&run.join("summary.json"))).expect("summary.json");
    assert_eq!(summary["stop_reason"], "max_time");
}

#[test]
fn a_damaged_checkpoint_is_refused_with_advice() {
    let scratch = Scratch::new("damaged");
    let run = scratch.path("run");
    let out = run.display().to_string();
    let mut child = start(
        &scratch.0,
        &args(
            "impact",
            &out,
            &impact(),
            &["--checkpoint-interval", "5e-6"],
        ),
    );
    wait_for(&run.join("checkpoint.prev.bin"), &mut child);
    // the newest is renamed to .prev before the next one is written
    wait_for(&run.join("checkpoint.bin"), &mut child);
    child.kill().expect("SIGKILL the run");
    child.wait().expect("reap the run");
    for name in ["checkpoint.bin", "checkpoint.prev.bin"] {
        let path = run.join(name);
        let bytes = read(&path);
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    }
    let output = shatter(&scratch.0, &["resume", &out]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("not a valid checkpoint") && stderr.contains("truncated"),
        "{stderr}"
    );
    assert!(stderr.contains("start the run over"), "{stderr}");
    let output = shatter(
        &scratch.0,
        &["resume", &scratch.path("nothing").display().to_string()],
    );
    assert_eq!(output.status.code(), Some(2));
}
