//! `shatter sweep`: runs the points of a campaign, each in a process of its
//! own, a few at a time, so that a crash of one run cannot take the others
//! with it and a killed sweep resumes where it stopped.

use std::collections::VecDeque;
use std::fs::{self, File, OpenOptions};
use std::io::{self, IsTerminal};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use shatter_io::checkpoint;
use shatter_io::rundir::{write_atomic, write_json};

use super::layout::{DEFAULT_ROOT, Layout};
use super::manifest::Manifest;
use super::slurm;
use super::spec::{Campaign, Point};
use crate::Failure;

/// How often running points are polled.
const POLL: Duration = Duration::from_millis(20);

/// Options of `shatter sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The campaign file (TOML; see campaigns/README.md).
    pub file: PathBuf,
    /// Campaign directory (default: runs/campaigns/<name>).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Points run at the same time, one thread each (default: the number of cores).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// No progress bar and no final summary (failures are still reported).
    #[arg(long, short)]
    pub quiet: bool,
    /// Check the campaign and list its points and what would run; write nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Do not run here: write the campaign as a Slurm job array
    /// (slurm/sweep.sbatch in the campaign directory, one array task per
    /// --points-per-task points not finished yet).
    #[arg(long, conflicts_with = "dry_run")]
    pub slurm: bool,
    /// With --slurm: submit the script with sbatch.
    #[arg(long, requires = "slurm")]
    pub submit: bool,
    /// With --slurm: one more #SBATCH line, an option as sbatch takes it
    /// (repeatable), e.g. --sbatch=--time=02:00:00 --sbatch=--partition=short.
    #[arg(
        long,
        value_name = "OPTION",
        allow_hyphen_values = true,
        requires = "slurm"
    )]
    pub sbatch: Vec<String>,
    /// With --slurm: at most this many array tasks at once (Slurm's %K).
    #[arg(long, requires = "slurm")]
    pub max_running: Option<usize>,
    /// Points per array task, run one after another (with --slurm and --task).
    #[arg(long, default_value_t = 1)]
    pub points_per_task: usize,
    /// Run only the points of this array task, in a campaign directory that
    /// --slurm wrote (what the batch script calls, with $SLURM_ARRAY_TASK_ID).
    #[arg(long, conflicts_with_all = ["slurm", "dry_run"])]
    pub task: Option<usize>,
    /// Let every point write a checkpoint each T seconds of simulated time
    /// (`--checkpoint-interval` of the run). Without it, a point still
    /// writes one when it is interrupted (Ctrl-C, or SIGTERM as Slurm sends
    /// it before a time limit); the next sweep resumes such points.
    #[arg(long, value_name = "T", value_parser = crate::limits::parse_interval)]
    pub checkpoint_interval: Option<f64>,
}

/// Runs `shatter sweep`. Exit codes: 2 for a bad campaign file or directory
/// (nothing written), 1 if a point failed, 130 (SIGINT) or 143 (SIGTERM)
/// when interrupted.
pub fn sweep(args: &SweepArgs) -> Result<(), Failure> {
    let jobs = match args.jobs {
        Some(0) => {
            return Err(Failure::input(
                "--jobs 0 is not allowed: expected an integer >= 1",
            ));
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
    };
    if args.points_per_task == 0 {
        return Err(Failure::input(
            "--points-per-task 0 is not allowed: expected an integer >= 1",
        ));
    }
    if args.max_running == Some(0) {
        return Err(Failure::input(
            "--max-running 0 is not allowed: expected an integer >= 1",
        ));
    }
    let campaign = Campaign::load(&args.file)?;
    let points = campaign.points();
    campaign.validate(&points)?;
    let manifest = Manifest::new(&campaign, &points);
    let root = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new(DEFAULT_ROOT).join(&campaign.name));
    let layout = Layout::new(root);
    let has_manifest = check_directory(&layout, &manifest)?;
    if args.dry_run {
        print_plan(&campaign, &points, &layout);
        let cost = super::cost::estimate(&campaign, &points, &layout)?;
        println!("{}", cost.describe(crate::limits::cores()));
        return Ok(());
    }
    let exe = std::env::current_exe()
        .map_err(|e| Failure::run(format!("cannot find the shatter executable: {e}")))?;
    if let Some(task) = args.task {
        if !has_manifest {
            return Err(Failure::input(format!(
                "{} holds no campaign yet: --task runs a slice of a campaign that \
                 `shatter sweep FILE --slurm` wrote",
                layout.root().display()
            )));
        }
        let range = slurm::task_points(task, args.points_per_task, points.len());
        if range.is_empty() {
            return Err(Failure::input(format!(
                "--task {task} is beyond the campaign: {} points, {} per task, so tasks 0 to {}",
                points.len(),
                args.points_per_task,
                points.len().div_ceil(args.points_per_task) - 1
            )));
        }
        let todo = prepare_points(&layout, &points[range.clone()])?;
        // No campaign lock: the array's tasks share the directory, each
        // touching only its own points.
        let stdin = File::open("/dev/null")?;
        let runner = Runner {
            campaign: &campaign,
            points: &points,
            total: range.len(),
            layout: &layout,
            exe,
            jobs: 1,
            quiet: args.quiet,
            lock: &stdin,
            checkpoint_interval: args.checkpoint_interval,
        };
        return runner.run(todo);
    }

    fs::create_dir_all(layout.root()).map_err(|e| {
        Failure::input(format!(
            "cannot create campaign directory {}: {e}",
            layout.root().display()
        ))
    })?;
    let lock = lock(&layout, args.quiet)?;
    // Checked again under the lock: another sweep may have started meanwhile.
    if !check_directory(&layout, &manifest)? {
        write_json(&layout.manifest(), &manifest)?;
    }
    if args.slurm {
        return submit_array(args, &campaign, &points, &layout, &exe);
    }
    let todo = prepare(&layout, &points)?;
    let runner = Runner {
        campaign: &campaign,
        points: &points,
        total: points.len(),
        layout: &layout,
        exe,
        jobs,
        quiet: args.quiet,
        lock: &lock,
        checkpoint_interval: args.checkpoint_interval,
    };
    runner.run(todo)
}

/// `--slurm`: the batch script of the points not finished yet (and, with
/// `--submit`, its submission). Leaves running or interrupted points alone:
/// an earlier array may still be at work.
fn submit_array(
    args: &SweepArgs,
    campaign: &Campaign,
    points: &[Point],
    layout: &Layout,
    exe: &Path,
) -> Result<(), Failure> {
    let tasks = slurm::unfinished_tasks(layout, points, args.points_per_task);
    if tasks.is_empty() {
        println!(
            "campaign {}: all {} points finished in {}; nothing to submit",
            campaign.name,
            points.len(),
            layout.root().display()
        );
        return Ok(());
    }
    let absolute = |path: &Path| {
        fs::canonicalize(path)
            .map_err(|e| Failure::input(format!("cannot resolve {}: {e}", path.display())))
    };
    let (file, root) = (absolute(&args.file)?, absolute(layout.root())?);
    let script = slurm::BatchScript {
        campaign,
        file: &file,
        root: &root,
        exe,
        tasks: &tasks,
        per_task: args.points_per_task,
        max_running: args.max_running,
        sbatch: &args.sbatch,
        checkpoint_interval: args.checkpoint_interval,
    };
    slurm::write_and_submit(&script, args.submit)
}

/// Checks that the campaign directory is absent, empty, or holds this very
/// campaign; true when it holds its manifest already.
fn check_directory(layout: &Layout, manifest: &Manifest) -> Result<bool, Failure> {
    let root = layout.root();
    match fs::metadata(root) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(false),
        Err(e) => {
            return Err(Failure::input(format!(
                "cannot use campaign directory {}: {e}",
                root.display()
            )));
        }
        Ok(meta) if !meta.is_dir() => {
            return Err(Failure::input(format!(
                "{} exists and is not a directory; use another --out",
                root.display()
            )));
        }
        Ok(_) => {}
    }
    match Manifest::read(&layout.manifest())? {
        Some(existing) => {
            if let Some(difference) = existing.difference(manifest) {
                return Err(Failure::input(format!(
                    "campaign directory {} holds a different campaign ({difference}); use another --out",
                    root.display()
                )));
            }
            if existing.shatter_version != manifest.shatter_version {
                eprintln!(
                    "warning: the campaign in {} was started with shatter {}; this is {}",
                    root.display(),
                    existing.shatter_version,
                    manifest.shatter_version
                );
            }
            Ok(true)
        }
        None => {
            let lock_name = layout.lock();
            let entries = fs::read_dir(root)
                .map_err(|e| Failure::input(format!("cannot read {}: {e}", root.display())))?;
            // A lone lock file is what a sweep killed before its manifest leaves.
            let foreign = entries
                .filter_map(Result::ok)
                .any(|entry| entry.path() != lock_name);
            if foreign {
                return Err(Failure::input(format!(
                    "{} is not empty and holds no manifest.json, so it is not a campaign directory; \
                     use another --out",
                    root.display()
                )));
            }
            Ok(false)
        }
    }
}

/// Takes the campaign's lock, waiting while another sweep holds it. Every run
/// gets the locked file as its standard input, so the lock stays held until
/// the last run of a killed sweep has exited: a new sweep never deletes a
/// directory that a leftover run is still writing.
fn lock(layout: &Layout, quiet: bool) -> Result<File, Failure> {
    let path = layout.lock();
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| Failure::run(format!("cannot open {}: {e}", path.display())))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            if !quiet {
                eprintln!(
                    "waiting for another sweep of {} (or the runs of a killed one) to finish",
                    layout.root().display()
                );
            }
            file.lock()
                .map_err(|e| Failure::run(format!("cannot lock {}: {e}", path.display())))?;
        }
        Err(std::fs::TryLockError::Error(e)) => {
            eprintln!(
                "warning: cannot lock {} ({e}); do not run two sweeps of this campaign at once",
                path.display()
            );
        }
    }
    Ok(file)
}

/// [`prepare`] for some points only (an array task's): removes what their
/// interrupted runs left and returns those not finished.
fn prepare_points(layout: &Layout, points: &[Point]) -> Result<VecDeque<usize>, Failure> {
    fs::create_dir_all(layout.points())?;
    let mut todo = VecDeque::new();
    for point in points {
        let partial = layout.partial(&point.dir);
        if layout.is_finished(&point.dir) || !resumable(&partial) {
            if partial.exists() {
                fs::remove_dir_all(&partial)?;
            }
            let _ = fs::remove_file(layout.partial_log(&point.dir));
        }
        if layout.is_finished(&point.dir) {
            continue;
        }
        let path = layout.point(&point.dir);
        if path.exists() {
            fs::remove_dir_all(&path)?;
        }
        todo.push_back(point.index);
    }
    Ok(todo)
}

/// Whether `partial` is an interrupted point with a valid checkpoint of this
/// build, which `shatter resume` continues (docs/architecture.md,
/// "Checkpoints"). A checkpoint of another build cannot be resumed (its
/// state's layout is that build's): the point starts over.
fn resumable(partial: &Path) -> bool {
    crate::driver::resumable_here(partial)
}

/// Removes what interrupted runs left behind (but for points that can be
/// resumed from a checkpoint) and returns the points to run.
fn prepare(layout: &Layout, points: &[Point]) -> Result<VecDeque<usize>, Failure> {
    let dir = layout.points();
    fs::create_dir_all(&dir)?;
    for entry in fs::read_dir(&dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        // An interrupted point that left a valid checkpoint is resumed.
        if name.ends_with(".partial") && !resumable(&entry.path()) {
            if checkpoint::load(&entry.path()).is_ok() {
                eprintln!(
                    "warning: {} holds a checkpoint of another shatter build; running the point again from the start",
                    entry.path().display()
                );
            }
            fs::remove_dir_all(entry.path())?;
        } else if let Some(run) = name.strip_suffix(".log")
            && run.ends_with(".partial")
            && !resumable(&dir.join(run))
        {
            fs::remove_file(entry.path())?;
        }
    }
    let mut todo = VecDeque::new();
    for point in points {
        if layout.is_finished(&point.dir) {
            continue;
        }
        let path = layout.point(&point.dir);
        if path.exists() {
            // Only a rename makes a point directory, so this one was not made
            // by a sweep; it cannot be trusted as a result.
            eprintln!(
                "warning: {} has no summary.json; removing it and running the point again",
                path.display()
            );
            fs::remove_dir_all(&path)?;
        }
        todo.push_back(point.index);
    }
    Ok(todo)
}

fn print_plan(campaign: &Campaign, points: &[Point], layout: &Layout) {
    let finished = points.iter().filter(|p| layout.is_finished(&p.dir)).count();
    println!(
        "campaign {} ({}): {} points into {}; {finished} finished, {} to run",
        campaign.name,
        campaign.experiment.name,
        points.len(),
        layout.root().display(),
        points.len() - finished
    );
    for point in points {
        let state = if layout.is_finished(&point.dir) {
            "finished"
        } else {
            "to run"
        };
        let values: Vec<String> = campaign
            .grid
            .iter()
            .zip(&point.choice)
            .map(|(axis, &c)| axis.values[c].arg())
            .collect();
        println!(
            "  {}  {} seed={}  [{state}]",
            point.dir,
            values.join(" "),
            point.seed
        );
    }
}

/// A point whose process is running.
struct Running {
    point: usize,
    child: Child,
}

/// A point that did not finish.
struct Failed {
    dir: String,
    status: String,
    last_line: String,
}

/// Runs the points of a prepared campaign directory.
struct Runner<'a> {
    campaign: &'a Campaign,
    points: &'a [Point],
    /// The points this runner is responsible for (all, or an array task's).
    total: usize,
    layout: &'a Layout,
    exe: PathBuf,
    jobs: usize,
    quiet: bool,
    lock: &'a File,
    /// `--checkpoint-interval` of the points.
    checkpoint_interval: Option<f64>,
}

impl Runner<'_> {
    fn run(&self, mut queue: VecDeque<usize>) -> Result<(), Failure> {
        // SIGINT (Ctrl-C) reaches the points too, through the terminal's
        // process group; SIGTERM (a Slurm time limit, `--signal=B:TERM`)
        // reaches this process only and is passed on. Either way the points
        // write a checkpoint and stop, and the next sweep resumes them.
        let interrupts = Arc::new(AtomicUsize::new(0));
        let terminated = Arc::new(AtomicBool::new(false));
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let count = interrupts.clone();
            // SAFETY: the handler only increments an atomic counter.
            let _ = unsafe {
                signal_hook::low_level::register(SIGINT, move || {
                    count.fetch_add(1, Ordering::SeqCst);
                })
            };
            let count = interrupts.clone();
            let flag = terminated.clone();
            // SAFETY: as above, atomics only.
            let _ = unsafe {
                signal_hook::low_level::register(SIGTERM, move || {
                    flag.store(true, Ordering::SeqCst);
                    count.fetch_max(1, Ordering::SeqCst);
                })
            };
        }
        let mut forwarded = false;
        let total = self.total;
        let already = total - queue.len();
        let bar = self.progress_bar(total, already);
        let started = Instant::now();
        let mut running: Vec<Running> = Vec::new();
        let mut ran = 0;
        let mut failed: Vec<Failed> = Vec::new();
        let mut told = false;
        loop {
            let stopping = interrupts.load(Ordering::SeqCst) > 0;
            if stopping && !told && !self.quiet {
                bar.suspend(|| {
                    eprintln!(
                        "interrupted: no new points start; waiting for {} running (Ctrl-C again kills them)",
                        running.len()
                    );
                });
                told = true;
            }
            if terminated.load(Ordering::SeqCst) && !forwarded {
                #[cfg(unix)]
                for r in &running {
                    // SAFETY: kill(2) on the pid of a child not yet reaped.
                    unsafe {
                        libc::kill(r.child.id() as libc::pid_t, libc::SIGTERM);
                    }
                }
                forwarded = true;
            }
            if interrupts.load(Ordering::SeqCst) > 1 {
                for mut r in running.drain(..) {
                    let _ = r.child.kill();
                    let _ = r.child.wait();
                    let dir = &self.points[r.point].dir;
                    if !resumable(&self.layout.partial(dir)) {
                        self.discard(dir);
                    }
                }
            }
            while !stopping && running.len() < self.jobs {
                let Some(index) = queue.pop_front() else {
                    break;
                };
                match self.launch(&self.points[index]) {
                    Ok(child) => running.push(Running {
                        point: index,
                        child,
                    }),
                    Err(e) => {
                        let dir = &self.points[index].dir;
                        self.discard(dir);
                        failed.push(Failed {
                            dir: dir.clone(),
                            status: format!("could not start: {e}"),
                            last_line: String::new(),
                        });
                    }
                }
            }
            let mut k = 0;
            while k < running.len() {
                let status = match running[k].child.try_wait() {
                    Ok(None) => {
                        k += 1;
                        continue;
                    }
                    Ok(Some(status)) => Ok(status),
                    Err(e) => {
                        let _ = running[k].child.kill();
                        let _ = running[k].child.wait();
                        Err(e)
                    }
                };
                let r = running.swap_remove(k);
                let dir = &self.points[r.point].dir;
                match self.finish(r.point, status, stopping) {
                    Ok(true) => ran += 1,
                    Ok(false) => {}
                    Err(failure) => {
                        // Without a bar the final report is enough.
                        if !bar.is_hidden() {
                            bar.suspend(|| {
                                eprintln!("error: point {dir} failed ({})", failure.status);
                            });
                        }
                        failed.push(failure);
                    }
                }
            }
            let remaining = queue.len() + running.len();
            if running.is_empty() && (stopping || queue.is_empty()) {
                break;
            }
            bar.set_position((total - remaining) as u64);
            bar.set_message(format!(
                "running {}, failed {}, ETA {}",
                running.len(),
                failed.len(),
                eta(started.elapsed(), ran, remaining)
            ));
            std::thread::sleep(POLL);
        }
        bar.finish_and_clear();
        self.report(
            total,
            already,
            ran,
            &failed,
            // 128 + the signal: 143 for SIGTERM, 130 for SIGINT
            (interrupts.load(Ordering::SeqCst) > 0).then(|| {
                if terminated.load(Ordering::SeqCst) {
                    143
                } else {
                    130
                }
            }),
        )
    }

    fn progress_bar(&self, total: usize, done: usize) -> ProgressBar {
        if self.quiet || !io::stderr().is_terminal() {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::new(total as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} {msg}",
            )
            .expect("a valid template"),
        );
        bar.set_prefix(format!("sweep {}", self.campaign.name));
        bar.set_position(done as u64);
        bar
    }

    /// Starts one point, writing into its `.partial` directory.
    /// A point interrupted with a checkpoint continues with `shatter resume`.
    fn launch(&self, point: &Point) -> io::Result<Child> {
        let _ = fs::remove_file(self.layout.failed_log(&point.dir));
        let partial = self.layout.partial(&point.dir);
        let log = OpenOptions::new()
            .create(true)
            .append(true)
            .open(self.layout.partial_log(&point.dir))?;
        let mut command = Command::new(&self.exe);
        if resumable(&partial) {
            command
                .arg("resume")
                .arg(&partial)
                .args(["--quiet", "--threads", "1"]);
        } else {
            command.args(self.command(point)).arg("--out").arg(&partial);
        }
        command
            .stdin(self.lock.try_clone()?)
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
    }

    /// The arguments of one point's run, without `--out`.
    fn command(&self, point: &Point) -> Vec<String> {
        let mut args: Vec<String> = [self.campaign.experiment.name, "--quiet", "--threads", "1"]
            .map(String::from)
            .into();
        if let Some(base) = &self.campaign.base {
            args.push("--config".to_string());
            args.push(base.path.display().to_string());
        }
        for set in self.campaign.sets(point) {
            args.push("--set".to_string());
            args.push(set);
        }
        args.push("--seed".to_string());
        args.push(point.seed.to_string());
        if let Some(t) = self.checkpoint_interval {
            args.push("--checkpoint-interval".to_string());
            args.push(t.to_string());
        }
        args
    }

    /// Deals with a point whose process has ended: true if it finished.
    fn finish(
        &self,
        index: usize,
        status: io::Result<ExitStatus>,
        stopping: bool,
    ) -> Result<bool, Failed> {
        let point = &self.points[index];
        let partial = self.layout.partial(&point.dir);
        let status = match status {
            Ok(status) if status.success() && partial.join("summary.json").is_file() => {
                match fs::rename(&partial, self.layout.point(&point.dir)) {
                    Ok(()) => {
                        let _ = fs::remove_file(self.layout.partial_log(&point.dir));
                        return Ok(true);
                    }
                    Err(e) => format!("cannot rename {}: {e}", partial.display()),
                }
            }
            Ok(status) if status.success() => "exited 0 without writing summary.json".to_string(),
            Ok(status) => describe(status),
            Err(e) => format!("cannot wait for it: {e}"),
        };
        if stopping {
            // Stopped by the same signal: not a failure. With a checkpoint it
            // resumes at the next sweep, else it runs again.
            if !resumable(&partial) {
                self.discard(&point.dir);
            }
            return Ok(false);
        }
        let stderr = fs::read_to_string(self.layout.partial_log(&point.dir)).unwrap_or_default();
        let last_line = stderr
            .lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("")
            .to_string();
        let log = format!(
            "# {} {}\n# {status}\n{stderr}",
            self.exe.display(),
            self.command(point).join(" ")
        );
        let saved = fs::create_dir_all(self.layout.failed())
            .and_then(|()| write_atomic(&self.layout.failed_log(&point.dir), log.as_bytes()));
        if let Err(e) = saved {
            eprintln!("warning: cannot save the log of {}: {e}", point.dir);
        }
        self.discard(&point.dir);
        Err(Failed {
            dir: point.dir.clone(),
            status,
            last_line,
        })
    }

    /// Removes what an unfinished point wrote, so no half-written run remains.
    fn discard(&self, dir: &str) {
        let partial = self.layout.partial(dir);
        if partial.exists()
            && let Err(e) = fs::remove_dir_all(&partial)
        {
            eprintln!("warning: cannot remove {}: {e}", partial.display());
        }
        let _ = fs::remove_file(self.layout.partial_log(dir));
    }

    fn report(
        &self,
        total: usize,
        already: usize,
        ran: usize,
        failed: &[Failed],
        interrupted: Option<u8>,
    ) -> Result<(), Failure> {
        let root = self.layout.root().display();
        let finished = already + ran;
        let mut messages: Vec<String> = failed
            .iter()
            .map(|f| {
                let last = if f.last_line.is_empty() {
                    String::new()
                } else {
                    format!(": {}", f.last_line.trim_start_matches("error: "))
                };
                format!(
                    "point {} failed ({}){last}; log in {}",
                    f.dir,
                    f.status,
                    self.layout.failed_log(&f.dir).display()
                )
            })
            .collect();
        if let Some(code) = interrupted {
            messages.push(format!(
                "interrupted: {finished} of {total} points of {root} are finished; \
                 run the same `shatter sweep` again to resume (interrupted points \
                 continue from their checkpoints)"
            ));
            return Err(Failure { code, messages });
        }
        if !failed.is_empty() {
            messages.push(format!(
                "{} of {total} points failed ({finished} finished); \
                 run the same `shatter sweep` again to retry them",
                failed.len()
            ));
            return Err(Failure { code: 1, messages });
        }
        if !self.quiet {
            println!(
                "campaign {}: all {total} points finished ({ran} ran now, {already} before) in {root}",
                self.campaign.name
            );
        }
        Ok(())
    }
}

/// An exit status in words.
fn describe(status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exit status {code}"),
        (None, Some(signal)) => format!("killed by signal {signal}"),
        (None, None) => status.to_string(),
    }
}

/// The time left, from the pace of the points run so far by this sweep.
fn eta(elapsed: Duration, ran: usize, remaining: usize) -> String {
    if ran == 0 {
        return "?".to_string();
    }
    let seconds = (elapsed.as_secs_f64() * remaining as f64 / ran as f64).round() as u64;
    match seconds {
        s if s >= 3600 => format!("{}h{:02}m", s / 3600, s % 3600 / 60),
        s if s >= 60 => format!("{}m{:02}s", s / 60, s % 60),
        s => format!("{s}s"),
    }
}
