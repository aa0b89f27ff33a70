//! `shatter sweep --slurm`: the batch script of a campaign as a Slurm job
//! array, and its array tasks (`--task K`). The tasks are run here as Slurm
//! would run them (the script under bash with SLURM_ARRAY_TASK_ID set), and
//! the collected table must equal that of a local sweep; where a Slurm
//! cluster is at hand (`SHATTER_SLURM=1`, as `.ci/run` sets after starting
//! one), the script is also submitted to it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

mod common;
use common::{Scratch, shatter};

/// Columns of the collected table that measure the machine, not the physics.
const TIMING_COLUMNS: [&str; 3] = ["build_seconds", "steps_per_second", "wall_seconds"];

fn smoke_campaign() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/impact-smoke.toml")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn run(cwd: &Path, args: &[&str]) -> Output {
    let output = shatter(cwd, args);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter {args:?}: stderr {}",
        text(&output.stderr)
    );
    output
}

/// `shatter sweep <the smoke campaign> --out OUT EXTRA…` in `cwd`, unchecked.
fn sweep(cwd: &Path, out: &Path, extra: &[&str]) -> Output {
    let (campaign, out) = (
        smoke_campaign().display().to_string(),
        out.display().to_string(),
    );
    let mut args = vec!["sweep", campaign.as_str(), "--out", out.as_str()];
    args.extend_from_slice(extra);
    shatter(cwd, &args)
}

/// [`sweep`], which must succeed.
fn sweep_ok(cwd: &Path, out: &Path, extra: &[&str]) -> Output {
    let output = sweep(cwd, out, extra);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter sweep {extra:?}: stderr {}",
        text(&output.stderr)
    );
    output
}

/// The collected table without the timing columns, as lines.
fn collected(cwd: &Path, dir: &Path) -> Vec<Vec<String>> {
    run(cwd, &["collect", &dir.display().to_string()]);
    let csv = std::fs::read_to_string(dir.join("collected.csv")).expect("collected.csv");
    let rows: Vec<Vec<String>> = csv
        .lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let keep: Vec<usize> = (0..rows[0].len())
        .filter(|&k| !TIMING_COLUMNS.contains(&rows[0][k].as_str()))
        .collect();
    rows.iter()
        .map(|r| keep.iter().map(|&k| r[k].clone()).collect())
        .collect()
}

/// The `#SBATCH --array=` value of a script.
fn array_of(script: &str) -> String {
    script
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array="))
        .expect("an --array line")
        .to_string()
}

/// The task indices of an array spec without a throttle ("0-2,5" → 0, 1, 2, 5).
fn indices(spec: &str) -> Vec<usize> {
    let spec = spec.split('%').next().unwrap();
    spec.split(',')
        .flat_map(|part| match part.split_once('-') {
            Some((a, b)) => (a.parse().unwrap()..=b.parse().unwrap()).collect::<Vec<usize>>(),
            None => vec![part.parse().unwrap()],
        })
        .collect()
}

#[test]
fn array_tasks_give_the_results_of_a_local_sweep() {
    let scratch = Scratch::new("array");
    let (local, array) = (scratch.path("local"), scratch.path("array"));
    sweep_ok(&scratch.0, &local, &["--quiet"]);

    // 4 points, 3 per task: tasks 0 and 1, at most 2 at once.
    let out = sweep_ok(
        &scratch.0,
        &array,
        &[
            "--slurm",
            "--points-per-task",
            "3",
            "--max-running",
            "2",
            "--sbatch=--time=00:10:00",
        ],
    );
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("2 array task(s) for 4 unfinished point(s)"),
        "{stdout}"
    );
    assert!(stdout.contains("submit with: sbatch"), "{stdout}");
    let script_path = array.join("slurm").join("sweep.sbatch");
    let script = std::fs::read_to_string(&script_path).expect("the batch script");
    assert!(script.starts_with("#!/bin/bash\n"), "{script}");
    assert_eq!(array_of(&script), "0-1%2");
    for line in [
        "#SBATCH --cpus-per-task=1",
        "#SBATCH --time=00:10:00",
        "--task \"$SLURM_ARRAY_TASK_ID\" --points-per-task 3",
    ] {
        assert!(script.contains(line), "no {line:?} in\n{script}");
    }
    assert!(array.join("manifest.json").is_file());
    assert!(array.join("slurm").join("logs").is_dir());
    // Nothing ran yet.
    assert!(!array.join("points").join("0000_v300_s1").exists());

    // Run the array's tasks as Slurm would, in some order, and the last one
    // twice, as a requeued task would.
    let mut tasks = indices(&array_of(&script));
    assert_eq!(tasks, [0, 1]);
    tasks.reverse();
    tasks.push(1);
    for task in tasks {
        let status = Command::new("bash")
            .arg(&script_path)
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .current_dir(&scratch.0)
            .output()
            .expect("bash");
        assert!(
            status.status.success(),
            "task {task}: {}",
            text(&status.stderr)
        );
    }
    assert_eq!(collected(&scratch.0, &array), collected(&scratch.0, &local));

    // Finished: nothing to submit, and a task beyond the campaign is refused.
    let out = sweep_ok(&scratch.0, &array, &["--slurm"]);
    assert!(text(&out.stdout).contains("nothing to submit"));
    let beyond = sweep(&scratch.0, &array, &["--task", "4"]);
    assert_eq!(beyond.status.code(), Some(2));
    assert!(
        text(&beyond.stderr).contains("--task 4 is beyond the campaign: 4 points, 1 per task"),
        "{}",
        text(&beyond.stderr)
    );
}

#[test]
fn a_new_script_holds_only_the_unfinished_points() {
    let scratch = Scratch::new("partial");
    let dir = scratch.path("array");
    sweep_ok(&scratch.0, &dir, &["--slurm"]);
    let script = dir.join("slurm").join("sweep.sbatch");
    assert_eq!(array_of(&std::fs::read_to_string(&script).unwrap()), "0-3");
    for task in ["0", "2"] {
        sweep_ok(&scratch.0, &dir, &["--quiet", "--task", task]);
    }
    sweep_ok(&scratch.0, &dir, &["--slurm"]);
    assert_eq!(array_of(&std::fs::read_to_string(&script).unwrap()), "1,3");
}

#[test]
fn bad_array_options_exit_2() {
    let scratch = Scratch::new("bad");
    let dir = scratch.path("array");
    for (args, needle) in [
        (
            vec!["--slurm", "--points-per-task", "0"],
            "--points-per-task 0 is not allowed",
        ),
        (
            vec!["--slurm", "--max-running", "0"],
            "--max-running 0 is not allowed",
        ),
        (vec!["--task", "0"], "holds no campaign yet"),
    ] {
        let output = sweep(&scratch.0, &dir, &args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        assert!(
            text(&output.stderr).contains(needle),
            "{}",
            text(&output.stderr)
        );
        assert!(!dir.exists(), "{args:?} wrote something");
    }
}

/// Submits the campaign to the Slurm cluster of this machine and waits for
/// the array to end. Needs `SHATTER_SLURM=1` (set by `.ci/run` once its
/// controller and node answer). Ignored by a plain `cargo test`;
/// `-- --include-ignored` (what `.ci/run` calls) runs it, and it fails
/// without a cluster.
#[test]
#[ignore = "needs a Slurm cluster and SHATTER_SLURM=1 (.ci/run starts one with .ci/slurm-up)"]
fn a_submitted_array_runs_on_slurm() {
    assert_eq!(
        std::env::var("SHATTER_SLURM").as_deref(),
        Ok("1"),
        "SHATTER_SLURM=1 is not set: this test needs the Slurm cluster that .ci/slurm-up starts"
    );
    let scratch = Scratch::new("slurm");
    let dir = scratch.path("array");
    let out = sweep_ok(
        &scratch.0,
        &dir,
        &["--slurm", "--submit", "--points-per-task", "2"],
    );
    let stdout = text(&out.stdout);
    let id = stdout
        .lines()
        .find_map(|l| l.strip_prefix("submitted job array "))
        .and_then(|rest| rest.split(';').next())
        .map(str::to_string)
        .unwrap_or_else(|| panic!("no job id in {stdout}"));
    let id = id.trim();
    let start = Instant::now();
    loop {
        let queue = Command::new("squeue")
            .args(["--noheader", "--jobs", id])
            .output()
            .expect("squeue");
        if text(&queue.stdout).trim().is_empty() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(600),
            "job {id} still queued after 10 minutes: {}",
            text(&queue.stdout)
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let logs: Vec<String> = std::fs::read_dir(dir.join("slurm").join("logs"))
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.path().display().to_string())
                .collect()
        })
        .unwrap_or_default();
    for point in [
        "0000_v300_s1",
        "0001_v300_s2",
        "0002_v400_s1",
        "0003_v400_s2",
    ] {
        assert!(
            dir.join("points")
                .join(point)
                .join("summary.json")
                .is_file(),
            "{point} not finished by job {id}; logs {logs:?}"
        );
    }
    assert_eq!(logs.len(), 2, "one log per array task: {logs:?}");
    let table = collected(&scratch.0, &dir);
    assert_eq!(table.len(), 5);
}
