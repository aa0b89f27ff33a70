//! `shatter sweep --slurm`: a campaign as a Slurm job array. Each array task
//! runs a fixed slice of the points (`shatter sweep FILE --out DIR --task K`),
//! each point in a process of its own, writing into the same campaign
//! directory on a shared file system; `shatter collect DIR` gathers them as
//! for a local sweep, and the results do not depend on where a point ran.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use shatter_io::rundir::write_atomic;

use super::layout::Layout;
use super::spec::{Campaign, Point};
use crate::Failure;

/// The array tasks (task k runs points k·per_task … (k + 1)·per_task − 1)
/// that hold at least one point not finished yet.
pub fn unfinished_tasks(layout: &Layout, points: &[Point], per_task: usize) -> Vec<usize> {
    let tasks = points.len().div_ceil(per_task);
    (0..tasks)
        .filter(|&k| {
            task_points(k, per_task, points.len()).any(|p| !layout.is_finished(&points[p].dir))
        })
        .collect()
}

/// The point indices of array task `task`.
pub fn task_points(task: usize, per_task: usize, total: usize) -> std::ops::Range<usize> {
    let first = (task * per_task).min(total);
    first..((task + 1) * per_task).min(total)
}

/// A Slurm `--array` list of ascending indices: runs of consecutive indices
/// as ranges ("0-3,5,7-9"), with the throttle "%K" when given.
pub fn array_spec(tasks: &[usize], max_running: Option<usize>) -> String {
    let mut spec = String::new();
    let mut k = 0;
    while k < tasks.len() {
        let start = tasks[k];
        let mut end = start;
        while k + 1 < tasks.len() && tasks[k + 1] == end + 1 {
            k += 1;
            end = tasks[k];
        }
        if !spec.is_empty() {
            spec.push(',');
        }
        if end == start {
            write!(spec, "{start}").unwrap();
        } else {
            write!(spec, "{start}-{end}").unwrap();
        }
        k += 1;
    }
    if let Some(limit) = max_running {
        write!(spec, "%{limit}").unwrap();
    }
    spec
}

/// What goes into the batch script.
pub struct BatchScript<'a> {
    pub campaign: &'a Campaign,
    /// The campaign file, absolute.
    pub file: &'a Path,
    /// The campaign directory, absolute.
    pub root: &'a Path,
    /// The shatter executable, absolute.
    pub exe: &'a Path,
    pub tasks: &'a [usize],
    pub per_task: usize,
    pub max_running: Option<usize>,
    /// Further `#SBATCH` options, as given (e.g. `--time=02:00:00`).
    pub sbatch: &'a [String],
    /// `--checkpoint-interval` of the points.
    pub checkpoint_interval: Option<f64>,
}

/// How long before its time limit Slurm warns a task with SIGTERM (s).
pub const TERM_WARNING_SECONDS: u32 = 120;

/// Single-quoted for the shell: 'it'\''s'.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

impl BatchScript<'_> {
    /// The text of the batch script: one array task per slice of points, one
    /// CPU each (the points of a task run one after another, each with one
    /// thread, as in a local sweep).
    pub fn render(&self) -> String {
        let mut s = String::from("#!/bin/bash\n");
        writeln!(
            s,
            "# Written by shatter {} for campaign {}: {} points, {} per array task.",
            env!("CARGO_PKG_VERSION"),
            self.campaign.name,
            self.campaign.points().len(),
            self.per_task
        )
        .unwrap();
        writeln!(s, "# Submit with: sbatch {}", quoted(&self.path())).unwrap();
        writeln!(
            s,
            "# When it has ended: shatter collect {}",
            quoted(self.root)
        )
        .unwrap();
        writeln!(s, "#SBATCH --job-name=shatter-{}", self.campaign.name).unwrap();
        writeln!(
            s,
            "#SBATCH --array={}",
            array_spec(self.tasks, self.max_running)
        )
        .unwrap();
        s.push_str("#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n");
        // sbatch splits #SBATCH lines at blanks unless double-quoted.
        writeln!(
            s,
            "#SBATCH --output=\"{}/%A_%a.out\"",
            logs_dir(self.root).display()
        )
        .unwrap();
        // SIGTERM two minutes before the time limit to the batch shell, which
        // is `shatter sweep` (exec below): its points write a checkpoint and
        // stop, and the next sweep or array resumes them. An option of the
        // user's given later wins.
        writeln!(s, "#SBATCH --signal=B:TERM@{TERM_WARNING_SECONDS}").unwrap();
        for option in self.sbatch {
            writeln!(s, "#SBATCH {option}").unwrap();
        }
        s.push_str("set -eu\n");
        writeln!(
            s,
            "exec {} sweep {} --out {} --quiet --task \"$SLURM_ARRAY_TASK_ID\" --points-per-task {}{}",
            quoted(self.exe),
            quoted(self.file),
            quoted(self.root),
            self.per_task,
            self.checkpoint_interval
                .map_or(String::new(), |t| format!(" --checkpoint-interval {t}"))
        )
        .unwrap();
        s
    }

    /// Where the script is written.
    pub fn path(&self) -> PathBuf {
        script_path(self.root)
    }
}

/// Slurm's default `MaxArraySize` (slurm.conf): array indices below it.
const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

/// `slurm/sweep.sbatch` of a campaign directory.
pub fn script_path(root: &Path) -> PathBuf {
    root.join("slurm").join("sweep.sbatch")
}

/// `slurm/logs/`: one output file per array task.
pub fn logs_dir(root: &Path) -> PathBuf {
    root.join("slurm").join("logs")
}

/// Writes the script (and the logs folder Slurm writes into) and, with
/// `submit`, hands it to `sbatch`; prints what was done and what to do next.
pub fn write_and_submit(script: &BatchScript, submit: bool) -> Result<(), Failure> {
    std::fs::create_dir_all(logs_dir(script.root))?;
    let path = script.path();
    write_atomic(&path, script.render().as_bytes())?;
    let points: usize = script
        .tasks
        .iter()
        .map(|&k| task_points(k, script.per_task, script.campaign.points().len()).len())
        .sum();
    println!(
        "campaign {}: {} array task(s) for {points} unfinished point(s), script {}",
        script.campaign.name,
        script.tasks.len(),
        path.display()
    );
    if let Some(&last) = script.tasks.last()
        && last >= DEFAULT_MAX_ARRAY_SIZE
    {
        eprintln!(
            "warning: array task {last} is beyond Slurm's default MaxArraySize ({DEFAULT_MAX_ARRAY_SIZE}: \
             indices 0 to {}); if sbatch refuses the array, use a larger --points-per-task",
            DEFAULT_MAX_ARRAY_SIZE - 1
        );
    }
    if !submit {
        println!("submit with: sbatch {}", quoted(&path));
        return Ok(());
    }
    let output = Command::new("sbatch")
        .arg("--parsable")
        .arg(&path)
        .output()
        .map_err(|e| {
            Failure::run(format!(
                "cannot run sbatch ({e}); is Slurm installed here? The script is written: {}",
                path.display()
            ))
        })?;
    if !output.status.success() {
        return Err(Failure::run(format!(
            "sbatch refused {}: {}",
            path.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    let id = String::from_utf8_lossy(&output.stdout)
        .trim()
        .split(';')
        .next()
        .unwrap_or("")
        .to_string();
    println!(
        "submitted job array {id}; when it has ended: shatter collect {}",
        quoted(script.root)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_specs_compress_runs() {
        assert_eq!(array_spec(&[0, 1, 2, 3], None), "0-3");
        assert_eq!(
            array_spec(&[0, 1, 2, 3, 5, 7, 8, 9], Some(4)),
            "0-3,5,7-9%4"
        );
        assert_eq!(array_spec(&[6], None), "6");
        assert_eq!(array_spec(&[], None), "");
    }

    #[test]
    fn tasks_slice_the_points() {
        assert_eq!(task_points(0, 3, 7), 0..3);
        assert_eq!(task_points(2, 3, 7), 6..7);
        assert_eq!(task_points(3, 3, 7), 7..7);
    }

    #[test]
    fn paths_are_quoted_for_the_shell() {
        assert_eq!(quoted(Path::new("/a b/it's")), r"'/a b/it'\''s'");
    }
}
