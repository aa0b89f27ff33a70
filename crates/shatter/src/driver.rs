//! The experiment driver: one time loop for every experiment
//! (docs/architecture.md, "The experiment driver").
//!
//! An experiment ([`Experiment`]) builds its sample, steps it, says when it
//! stops, writes its event rows and snapshots, and makes its summary. The
//! driver owns everything around that: `config.toml`, the time-series and
//! snapshot cadences, the progress bar, the signals, the thread pool, the
//! checkpoints and `shatter resume`, and the summary file.
//!
//! # Checkpoints
//! With `--checkpoint-interval T` the driver saves the whole state every
//! T of simulated time (rounded to steps) into `checkpoint.bin` of the run
//! directory, keeping the one before as `checkpoint.prev.bin`: the
//! experiment's state, the driver's cadence positions and the length in
//! bytes of every table. A resumed run truncates the tables to those
//! lengths and goes on, so its files are the bytes of an uninterrupted run.
//! SIGTERM (what Slurm sends at a time limit) and SIGINT finish the current
//! step, write a checkpoint and a summary with `stop_reason =
//! "interrupted"`, and exit with 128 + the signal number. The file format
//! is [`shatter_io::checkpoint`].

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use shatter_core::validate::Validate;
use shatter_io::checkpoint::{self, CheckpointError};
use shatter_io::config::{ConfigError, ConfigSource, load, to_resolved_toml};
use shatter_io::rundir::{RunDir, write_atomic, write_json};
use shatter_io::schema::{self, Cost, Provenance, SCHEMA_VERSION};
use shatter_io::vtk::PvdSeries;

use crate::limits::{Estimate, available_memory};
use crate::progress::Progress;
use crate::{Failure, RunArgs, thread_pool};

/// The tables an experiment appends to during its run.
pub trait Tables: Sized + Send {
    /// Creates every table in `dir` with its header.
    fn create(dir: &Path) -> std::io::Result<Self>;
    /// Reopens every table of `dir` at the lengths of [`Tables::lens`].
    fn resume(dir: &Path, lens: &[u64]) -> std::io::Result<Self>;
    /// The bytes written to each table so far, in a fixed order.
    fn lens(&self) -> Vec<u64>;
    /// Hands every buffered row to the operating system.
    fn flush(&mut self) -> std::io::Result<()>;
    /// Flushes and syncs every table at the end of a run.
    fn finish(self) -> std::io::Result<()>;
}

/// One experiment: what the driver needs to run it, resume it, and report.
pub trait Experiment: Sized + Send + Serialize + DeserializeOwned {
    /// Its subcommand and the `experiment` of its summary.
    const NAME: &'static str;
    /// Its defaults and presets.
    const SOURCE: &'static ConfigSource<'static>;
    /// The `.pvd` series of its snapshots, e.g. `["particles", "beams"]`.
    const SERIES: &'static [&'static str];
    /// Its config.
    type Config: DeserializeOwned + Serialize + Validate + Send + Sync;
    /// Its tables.
    type Tables: Tables;
    /// Its `summary.json`.
    type Summary: schema::RunSummary;
    /// CPU seconds per body-step (particle- or polygon-step) of one thread
    /// on the reference machine (BENCHMARKS.md): the cost estimate of a
    /// campaign before any of its points has run.
    const CPU_SECONDS_PER_BODY_STEP: f64;

    /// Whether the run usually goes on to `run.max_time`: then the
    /// progress bar fills towards it, else it is a spinner.
    const RUNS_TO_MAX_TIME: bool = true;

    /// What a run of `cfg` would need, before it is built (docs/architecture.md, "Limits").
    fn estimate(cfg: &Self::Config) -> Estimate;
    /// The most steps a run of `cfg` takes: `run.max_time` over its time step.
    fn max_steps(cfg: &Self::Config) -> Result<f64, Failure>;
    /// Builds the sample (or bar) of a config.
    fn build(cfg: &Self::Config) -> Result<Self, Failure>;
    /// Files written once, after the build (e.g. `interface.csv`).
    fn write_static(&self, _dir: &RunDir) -> Result<(), Failure> {
        Ok(())
    }
    /// Advances one time step; why the run ends after it, if it does.
    fn step(&mut self) -> Result<Option<&'static str>, Failure>;
    /// Where the run is in time.
    fn clock(&self) -> Clock;
    /// The damage shown by the progress bar.
    fn damage(&self) -> f64;
    /// The steps between the rows of the time series and between snapshots.
    fn every(&self) -> Every;
    /// The rows of the present state written at t = 0, besides the time series.
    fn initial_rows(&mut self, _tables: &mut Self::Tables) -> Result<(), Failure> {
        Ok(())
    }
    /// Writes the rows of the step just taken (its events, its own cadences;
    /// `stopping` when it is the last).
    fn record(&mut self, tables: &mut Self::Tables, stopping: bool) -> Result<(), Failure>;
    /// One row of the time series for the present state.
    fn series_row(&mut self, tables: &mut Self::Tables) -> Result<(), Failure>;
    /// Writes snapshot `index` and adds it to the series (in [`Experiment::SERIES`] order).
    fn snapshot(&self, vtk: &Path, index: usize, series: &mut [PvdSeries]) -> Result<(), Failure>;
    /// The final tables (its tables of the time loop are closed) and the
    /// summary of the run.
    fn finish(&mut self, dir: &RunDir, run: &RunRecord) -> Result<Self::Summary, Failure>;
    /// The summary on the terminal, after the line saying that the run finished.
    fn print_summary(summary: &Self::Summary, dir: &Path);
}

/// Where a run is in time.
#[derive(Clone, Copy, Debug)]
pub struct Clock {
    /// Steps taken.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// The time step (s).
    pub dt: f64,
    /// The limit of simulated time, `run.max_time` (s).
    pub max_time: f64,
}

/// The cadences of an experiment's outputs, in steps.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Every {
    /// Steps between the rows of the time series.
    pub series: u64,
    /// Steps between snapshots (`u64::MAX`: only the first and the last).
    pub snapshot: u64,
}

/// Steps of a cadence of `interval` seconds; `u64::MAX` (never) for 0.
pub fn every(interval: f64, dt: f64) -> u64 {
    if interval > 0.0 {
        ((interval / dt).round() as u64).max(1)
    } else {
        u64::MAX
    }
}

/// Declares the tables of an experiment, one [`RowWriter`] per field (and
/// `dir`, the run directory, for the files written once), and implements
/// [`Tables`] for them (the lengths in field order).
///
/// [`RowWriter`]: shatter_io::schema::RowWriter
macro_rules! tables {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident: $row:ty),+ $(,)? }) => {
        $(#[$meta])*
        pub struct $name {
            /// The run directory.
            pub dir: std::path::PathBuf,
            $($(#[$fmeta])* $field: shatter_io::schema::RowWriter<$row>,)+
        }

        impl $crate::driver::Tables for $name {
            fn create(dir: &std::path::Path) -> std::io::Result<Self> {
                Ok($name {
                    dir: dir.to_path_buf(),
                    $($field: shatter_io::schema::RowWriter::create(dir)?,)+
                })
            }

            fn resume(dir: &std::path::Path, lens: &[u64]) -> std::io::Result<Self> {
                const N: usize = [$(stringify!($field)),+].len();
                let mut lens = $crate::driver::table_lens::<N>(lens)?.into_iter();
                Ok($name {
                    dir: dir.to_path_buf(),
                    $($field: shatter_io::schema::RowWriter::resume(
                        dir,
                        lens.next().expect("one length per table"),
                    )?,)+
                })
            }

            fn lens(&self) -> Vec<u64> {
                vec![$(self.$field.len()),+]
            }

            fn flush(&mut self) -> std::io::Result<()> {
                $(self.$field.flush()?;)+
                Ok(())
            }

            fn finish(self) -> std::io::Result<()> {
                $(self.$field.finish()?;)+
                Ok(())
            }
        }
    };
}
pub(crate) use tables;

/// What the driver knows of a run when it ends, for the summary.
pub struct RunRecord {
    /// `stop_reason` of the summary.
    pub stop_reason: &'static str,
    /// Snapshot pairs written.
    pub snapshots: u64,
    /// Worker threads.
    pub threads: u64,
    /// Building the sample (s).
    pub build_seconds: f64,
    /// The whole run, over every process that worked on it (s).
    pub wall_seconds: f64,
    /// Steps per second of the time loop.
    pub steps_per_second: f64,
    /// The memory estimate made before the run (bytes).
    pub estimated_memory_bytes: f64,
}

impl RunRecord {
    /// The provenance block of a summary.
    pub fn provenance(
        &self,
        experiment: &str,
        seed: u64,
        steps: u64,
        time: f64,
        dt: f64,
    ) -> Provenance {
        Provenance {
            shatter_version: env!("CARGO_PKG_VERSION").to_string(),
            shatter_commit: Some(env!("SHATTER_COMMIT").to_string()),
            schema_version: SCHEMA_VERSION,
            experiment: experiment.to_string(),
            seed,
            stop_reason: self.stop_reason.to_string(),
            steps,
            time,
            dt,
        }
    }

    /// The cost block of a summary.
    pub fn cost(&self) -> Cost {
        Cost {
            snapshots: self.snapshots,
            threads: self.threads,
            build_seconds: self.build_seconds,
            wall_seconds: self.wall_seconds,
            steps_per_second: self.steps_per_second,
            estimated_memory_bytes: Some(self.estimated_memory_bytes),
        }
    }
}

/// The driver's own state, saved with every checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Cadence {
    /// Snapshots written so far.
    snapshots: usize,
    /// The step of the last time-series row.
    last_row: u64,
    /// Steps between checkpoints (`u64::MAX`: none).
    checkpoint_every: u64,
    /// The entries of every `.pvd` series.
    series: Vec<Vec<(f64, String)>>,
    /// Building the sample (s).
    build_seconds: f64,
    /// Wall time of the processes before this one (s).
    wall_seconds: f64,
    /// The memory estimate of the run (bytes).
    estimated_memory_bytes: f64,
}

/// What a checkpoint holds besides the file header.
#[derive(Serialize, Deserialize)]
struct Saved<E> {
    experiment: String,
    shatter_version: String,
    /// The commit of the build: the layout of `engine` is that build's.
    shatter_commit: String,
    /// The text of the run's `config.toml`, to refuse a changed directory.
    config: String,
    cadence: Cadence,
    /// The length of each table.
    tables: Vec<u64>,
    engine: E,
}

/// The part of a checkpoint that says which experiment and build it belongs to.
#[derive(Deserialize)]
struct SavedHead {
    experiment: String,
    shatter_version: String,
    shatter_commit: String,
}

/// Whether the build `(version, commit)` is this one: only the build that
/// wrote a checkpoint can resume it (the state's layout is the build's).
fn is_this_build(version: &str, commit: &str) -> bool {
    version == env!("CARGO_PKG_VERSION") && commit == env!("SHATTER_COMMIT")
}

/// Whether the run directory `run` holds a valid checkpoint that this build
/// can resume (its config, a checksum that holds, and this version and
/// commit). A sweep resumes such a point and starts any other over.
pub fn resumable_here(run: &Path) -> bool {
    run.join("config.toml").is_file()
        && checkpoint::load(run).is_ok_and(|(_, payload)| {
            checkpoint::decode_head::<SavedHead>(&payload)
                .is_ok_and(|h| is_this_build(&h.shatter_version, &h.shatter_commit))
        })
}

/// Which signal asked the run to stop (0: none).
pub struct Signals(Arc<AtomicUsize>);

impl Signals {
    /// Catches SIGINT and SIGTERM: the first asks the run to stop after the
    /// step; a second SIGINT (Ctrl-C twice) ends the process at once (exit
    /// 130). A repeated SIGTERM changes nothing, so that a signal sent to the
    /// run and to its process group alike still ends with a checkpoint.
    pub fn install() -> Signals {
        let caught = Arc::new(AtomicUsize::new(0));
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let again = Arc::new(std::sync::atomic::AtomicBool::new(false));
            let _ = signal_hook::flag::register_conditional_shutdown(SIGINT, 130, again.clone());
            let _ = signal_hook::flag::register(SIGINT, again);
            for signal in [SIGINT, SIGTERM] {
                let _ = signal_hook::flag::register_usize(signal, caught.clone(), signal as usize);
            }
        }
        Signals(caught)
    }

    /// The signal caught, if any.
    pub fn caught(&self) -> Option<usize> {
        match self.0.load(Ordering::Relaxed) {
            0 => None,
            s => Some(s),
        }
    }
}

/// Loads the config of the command line for experiment `E`; errors exit with code 2.
pub fn load_config<E: Experiment>(args: &RunArgs) -> Result<E::Config, Failure> {
    load::<E::Config>(E::SOURCE, args.config.as_deref(), &args.sets, args.seed).map_err(|e| {
        Failure {
            code: 2,
            messages: e.messages(),
        }
    })
}

/// `shatter <experiment>`: loads the config, prepares the run directory and runs.
pub fn run<E: Experiment>(args: &RunArgs) -> Result<(), Failure> {
    let cfg = load_config::<E>(args)?;
    let estimate = E::estimate(&cfg);
    let checked = estimate.check(available_memory());
    if args.dry_run {
        println!("{}", estimate.describe());
        return checked.map_err(Failure::input);
    }
    checked.map_err(Failure::input)?;
    let pool = thread_pool(args.threads)?;
    let out = args.out.clone().unwrap_or_else(|| default_out(E::NAME));
    let dir = RunDir::create(&out, args.force).map_err(|e| Failure::input(e.to_string()))?;
    let signals = Signals::install();
    let threads = pool.current_num_threads();
    let checkpoint_every = args.checkpoint_interval;
    pool.install(|| {
        let started = Instant::now();
        let version = env!("CARGO_PKG_VERSION");
        let resolved = format!(
            "# shatter {version}: the fully resolved config of this run (load it with --config)\n{}",
            to_resolved_toml(&cfg)
        );
        write_atomic(&dir.path("config.toml"), resolved.as_bytes())?;
        let mut experiment = E::build(&cfg)?;
        let build_seconds = started.elapsed().as_secs_f64();
        experiment.write_static(&dir)?;
        let mut tables = E::Tables::create(dir.root())?;
        let vtk = dir.subdir("vtk")?;
        let mut series = E::SERIES
            .iter()
            .map(|s| PvdSeries::new(vtk.join(format!("{s}.pvd"))))
            .collect::<std::io::Result<Vec<_>>>()?;
        experiment.snapshot(&vtk, 0, &mut series)?;
        experiment.series_row(&mut tables)?;
        experiment.initial_rows(&mut tables)?;
        let dt = experiment.clock().dt;
        let cadence = Cadence {
            snapshots: 1,
            last_row: 0,
            checkpoint_every: checkpoint_every.map_or(u64::MAX, |t| every(t, dt)),
            series: Vec::new(),
            build_seconds,
            wall_seconds: 0.0,
            estimated_memory_bytes: estimate.memory_bytes,
        };
        let saver = Saver {
            dir: &dir,
            config_text: &resolved,
            started,
        };
        drive(experiment, tables, series, cadence, &saver, args.quiet, threads, &signals)
    })
}

/// Where and how the checkpoints of a run are written.
struct Saver<'a> {
    dir: &'a RunDir,
    /// The text of the run's `config.toml`.
    config_text: &'a str,
    /// When this process started on the run.
    started: Instant,
}

impl Saver<'_> {
    /// Writes a checkpoint of the present state.
    fn save<E: Experiment>(
        &self,
        experiment: &E,
        tables: &mut E::Tables,
        series: &[PvdSeries],
        cadence: &Cadence,
    ) -> Result<(), Failure> {
        tables.flush()?;
        let mut cadence = cadence.clone();
        cadence.series = series.iter().map(|s| s.entries().to_vec()).collect();
        cadence.wall_seconds += self.started.elapsed().as_secs_f64();
        let saved = Saved {
            experiment: E::NAME.to_string(),
            shatter_version: env!("CARGO_PKG_VERSION").to_string(),
            shatter_commit: env!("SHATTER_COMMIT").to_string(),
            config: self.config_text.to_string(),
            cadence,
            tables: tables.lens(),
            engine: experiment,
        };
        checkpoint::save(self.dir.root(), &checkpoint::encode(&saved))
            .map_err(|e| Failure::run(format!("writing a checkpoint: {e}")))
    }
}

/// The time loop, from a fresh start or a checkpoint, to the summary.
#[allow(clippy::too_many_arguments)]
fn drive<E: Experiment>(
    mut experiment: E,
    mut tables: E::Tables,
    mut series: Vec<PvdSeries>,
    mut cadence: Cadence,
    saver: &Saver,
    quiet: bool,
    threads: usize,
    signals: &Signals,
) -> Result<(), Failure> {
    let dir = saver.dir;
    let vtk = dir.subdir("vtk")?;
    let every = experiment.every();
    let clock = experiment.clock();
    let progress = if E::RUNS_TO_MAX_TIME {
        Progress::new(quiet, clock.max_time, E::NAME)
    } else {
        Progress::open_ended(quiet, E::NAME)
    };
    let loop_start = Instant::now();
    let first_step = clock.step;
    let mut stop = None;
    while stop.is_none() {
        if signals.caught().is_some() {
            break;
        }
        stop = experiment.step()?;
        experiment.record(&mut tables, stop.is_some())?;
        let Clock { step, time, .. } = experiment.clock();
        if step.is_multiple_of(every.series) || stop.is_some() {
            experiment.series_row(&mut tables)?;
            cadence.last_row = step;
        }
        if step.is_multiple_of(every.snapshot) && stop.is_none() {
            experiment.snapshot(&vtk, cadence.snapshots, &mut series)?;
            cadence.snapshots += 1;
        }
        if step.is_multiple_of(cadence.checkpoint_every) && stop.is_none() {
            saver.save(&experiment, &mut tables, &series, &cadence)?;
        }
        if step.is_multiple_of(200) {
            progress.update(time, step, experiment.damage());
        }
    }
    progress.finish();
    let signal = signals.caught().filter(|_| stop.is_none());
    if signal.is_some() {
        // the state after the last whole step, before the final rows below
        saver.save(&experiment, &mut tables, &series, &cadence)?;
    }
    let clock = experiment.clock();
    if cadence.last_row != clock.step {
        experiment.series_row(&mut tables)?;
    }
    experiment.snapshot(&vtk, cadence.snapshots, &mut series)?;
    tables.finish()?;
    let loop_seconds = loop_start.elapsed().as_secs_f64();
    let record = RunRecord {
        stop_reason: stop.unwrap_or("interrupted"),
        snapshots: cadence.snapshots as u64 + 1,
        threads: threads as u64,
        build_seconds: cadence.build_seconds,
        wall_seconds: cadence.wall_seconds + saver.started.elapsed().as_secs_f64(),
        steps_per_second: (clock.step - first_step) as f64 / loop_seconds.max(1e-9),
        estimated_memory_bytes: cadence.estimated_memory_bytes,
    };
    let summary = experiment.finish(dir, &record)?;
    write_json(&dir.path("summary.json"), &summary)?;
    if !quiet {
        println!(
            "{} finished ({}) after {} steps, t = {:.3e} s",
            E::NAME,
            record.stop_reason,
            clock.step,
            clock.time
        );
        E::print_summary(&summary, dir.root());
    }
    match signal {
        Some(s) => Err(Failure {
            code: 128 + s as u8,
            messages: vec![format!(
                "interrupted at t = {} s; everything up to it is in {}; continue with `shatter resume {}`",
                clock.time,
                dir.root().display(),
                dir.root().display()
            )],
        }),
        None => Ok(()),
    }
}

/// Loads and validates one point's config exactly as the subcommand would
/// (base file, then `--set` overrides, then the seed), discarding it.
pub type CheckConfig = fn(Option<&Path>, &[String], u64) -> Result<(), ConfigError>;

/// The size of one point of a campaign from its config (base file, `--set`
/// overrides, seed), for the cost estimate of `shatter sweep --dry-run`.
pub type PlanPoint = fn(Option<&Path>, &[String], u64) -> Result<Plan, Failure>;

/// An experiment as the campaigns, `shatter resume` and the fuzz targets know it.
pub struct Registered {
    /// Its subcommand, the `experiment` of its summaries and campaign files.
    pub name: &'static str,
    /// Its defaults and presets.
    pub source: &'static ConfigSource<'static>,
    /// Checks one point's config.
    pub check: CheckConfig,
    /// Continues a run from a checkpoint payload.
    pub resume: fn(&ResumeArgs, &Path, &[u8]) -> Result<(), Failure>,
    /// What one point would cost, from its config.
    pub plan: PlanPoint,
    /// What a finished point cost, from its run directory.
    pub measured: fn(&Path) -> Option<Measured>,
    /// [`Experiment::CPU_SECONDS_PER_BODY_STEP`].
    pub cpu_seconds_per_body_step: f64,
}

/// The size of one run, known from its config before it runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// Particles or polygons.
    pub bodies: f64,
    /// The most steps it can take (`run.max_time` over the time step).
    pub max_steps: f64,
}

/// What a finished run cost, from its summary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    pub bodies: f64,
    pub steps: f64,
    /// Wall time × threads (s).
    pub cpu_seconds: f64,
}

impl Registered {
    /// The entry of experiment `E`.
    pub const fn of<E: Experiment>() -> Registered {
        Registered {
            name: E::NAME,
            source: E::SOURCE,
            check: check_config::<E>,
            resume: resume_as::<E>,
            plan: plan_of::<E>,
            measured: measured_of::<E>,
            cpu_seconds_per_body_step: E::CPU_SECONDS_PER_BODY_STEP,
        }
    }
}

/// Every experiment the driver runs. Adding one is one entry here, provided
/// its subcommand takes the common run options ([`RunArgs`]).
pub const EXPERIMENTS: &[Registered] = &[
    Registered::of::<crate::impact_run::ImpactRun>(),
    Registered::of::<crate::bend_run::BendRun>(),
];

fn check_config<E: Experiment>(
    base: Option<&Path>,
    sets: &[String],
    seed: u64,
) -> Result<(), ConfigError> {
    load::<E::Config>(E::SOURCE, base, sets, Some(seed)).map(drop)
}

fn plan_of<E: Experiment>(
    base: Option<&Path>,
    sets: &[String],
    seed: u64,
) -> Result<Plan, Failure> {
    let cfg = load::<E::Config>(E::SOURCE, base, sets, Some(seed)).map_err(|e| Failure {
        code: 2,
        messages: e.messages(),
    })?;
    Ok(Plan {
        bodies: E::estimate(&cfg).bodies,
        max_steps: E::max_steps(&cfg)?,
    })
}

fn measured_of<E: Experiment>(dir: &Path) -> Option<Measured> {
    use schema::RunSummary;
    let s: E::Summary = schema::read_summary(dir).ok()?;
    let cost = s.cost();
    Some(Measured {
        bodies: s.bodies() as f64,
        steps: s.provenance().steps as f64,
        cpu_seconds: cost.wall_seconds * cost.threads as f64,
    })
}

/// Options of `shatter resume`.
#[derive(clap::Args, Debug, Clone)]
pub struct ResumeArgs {
    /// The run directory of an interrupted run (it holds `checkpoint.bin`).
    pub run: PathBuf,
    /// Number of worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = crate::limits::parse_threads)]
    pub threads: Option<usize>,
    /// No progress bar and no summary on the terminal.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `shatter resume RUN`: continues an interrupted run from its newest
/// valid checkpoint.
pub fn resume(args: &ResumeArgs) -> Result<(), Failure> {
    let (path, payload) = checkpoint::load(&args.run).map_err(|e| restart_advice(&args.run, &e))?;
    let head: SavedHead = checkpoint::decode_head(&payload)
        .map_err(|e| restart_advice(&args.run, &CheckpointError::corrupt(&path, e)))?;
    match EXPERIMENTS.iter().find(|e| e.name == head.experiment) {
        Some(e) => (e.resume)(args, &path, &payload),
        None => Err(Failure::input(format!(
            "{}: a checkpoint of experiment `{}`, which this shatter cannot resume",
            path.display(),
            head.experiment
        ))),
    }
}

fn resume_as<E: Experiment>(args: &ResumeArgs, path: &Path, payload: &[u8]) -> Result<(), Failure> {
    let saved: Saved<E> = checkpoint::decode(payload)
        .map_err(|e| restart_advice(&args.run, &CheckpointError::corrupt(path, e)))?;
    let config_path = args.run.join("config.toml");
    let config = std::fs::read_to_string(&config_path)
        .map_err(|e| Failure::input(format!("{}: {e}", config_path.display())))?;
    if config != saved.config {
        return Err(Failure::input(format!(
            "{} differs from the config of the checkpoint {}; the run directory was changed, start the run over",
            config_path.display(),
            path.display()
        )));
    }
    if !is_this_build(&saved.shatter_version, &saved.shatter_commit) {
        return Err(Failure::input(format!(
            "{} was written by shatter {} (commit {}); resume it with that build (this is {}, commit {}): the state's layout is the build's",
            path.display(),
            saved.shatter_version,
            saved.shatter_commit,
            env!("CARGO_PKG_VERSION"),
            env!("SHATTER_COMMIT")
        )));
    }
    let pool = thread_pool(args.threads)?;
    let dir = RunDir::open(&args.run).map_err(|e| Failure::input(e.to_string()))?;
    let signals = Signals::install();
    let threads = pool.current_num_threads();
    pool.install(|| {
        let started = Instant::now();
        let tables = E::Tables::resume(dir.root(), &saved.tables)?;
        let vtk = dir.subdir("vtk")?;
        let series = E::SERIES
            .iter()
            .zip(&saved.cadence.series)
            .map(|(s, entries)| PvdSeries::resume(vtk.join(format!("{s}.pvd")), entries.clone()))
            .collect::<std::io::Result<Vec<_>>>()?;
        let saver = Saver {
            dir: &dir,
            config_text: &saved.config,
            started,
        };
        drive(
            saved.engine,
            tables,
            series,
            saved.cadence,
            &saver,
            args.quiet,
            threads,
            &signals,
        )
    })
}

/// A checkpoint that cannot be used: the reason and how to start over.
fn restart_advice(run: &Path, e: &CheckpointError) -> Failure {
    Failure::input(format!(
        "{e}; start the run over with `shatter <experiment> --config {} --out {} --force`",
        run.join("config.toml").display(),
        run.display()
    ))
}

/// The beams of a snapshot: end indices, strain and whether each is intact.
pub struct BeamLines<'a> {
    pub ends: &'a [[u32; 2]],
    pub strain: Vec<f64>,
    pub intact: &'a [bool],
}

impl<'a> BeamLines<'a> {
    /// The beams of `ends` with their `strain` and `intact` flags.
    pub fn new(
        ends: &'a [[u32; 2]],
        strain: impl Iterator<Item = f64>,
        intact: &'a [bool],
    ) -> BeamLines<'a> {
        BeamLines {
            ends,
            strain: strain.collect(),
            intact,
        }
    }
}

/// The works a summary of the model cites: the model of breakable beams
/// (Kun and Herrmann), the experiment's own (`extra`) and the source.
pub fn citations(extra: &[&str]) -> Vec<String> {
    std::iter::once("F. Kun, H. J. Herrmann, Phys. Rev. B 59, 2623 (1999)")
        .chain(extra.iter().copied())
        .chain(std::iter::once(
            "G. Timár, PhD thesis, University of Debrecen (2012)",
        ))
        .map(String::from)
        .collect()
}

/// Writes `beams_{index}.vtu` (the beams as lines between the particle or
/// polygon `centres`, with their strain and whether they are intact) and adds
/// it to `series` at simulated time `time`: the beam snapshot of every experiment.
pub fn beam_snapshot(
    vtk: &Path,
    (index, time): (usize, f64),
    centres: &[[f64; 3]],
    beams: &BeamLines,
    series: &mut PvdSeries,
) -> Result<(), Failure> {
    let lines: Vec<(u32, u32)> = beams.ends.iter().map(|e| (e[0], e[1])).collect();
    let intact: Vec<i32> = beams.intact.iter().map(|&ok| i32::from(ok)).collect();
    let name = format!("beams_{index:06}.vtu");
    shatter_io::vtk::write_lines(
        &vtk.join(&name),
        centres,
        &lines,
        &[("strain", &beams.strain)],
        &[("intact", &intact)],
        shatter_io::vtk::Encoding::Base64,
    )
    .map_err(|e| Failure::run(format!("writing {name}: {e}")))?;
    series.add(time, &name)?;
    Ok(())
}

/// The `N` table lengths of a checkpoint, for [`Tables::resume`].
pub fn table_lens<const N: usize>(lens: &[u64]) -> std::io::Result<[u64; N]> {
    lens.try_into().map_err(|_| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "the checkpoint records the lengths of {} tables, this experiment writes {N}",
                lens.len()
            ),
        )
    })
}

/// `runs/<experiment>-<UTC time>`, with a suffix if that exists already.
pub fn default_out(experiment: &str) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86400, secs % 86400);
    let (y, m, d) = civil_from_days(days as i64);
    let stamp = format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    );
    let base = PathBuf::from("runs").join(format!("{experiment}-{stamp}"));
    let mut path = base.clone();
    let mut k = 1;
    while path.exists() {
        path = PathBuf::from(format!("{}-{k}", base.display()));
        k += 1;
    }
    path
}

/// Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run directory with `config.toml` and a checkpoint whose head names
    /// the build `(version, commit)`.
    fn run_with_checkpoint(name: &str, version: &str, commit: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("shatter-driver-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("config.toml"), "seed = 1\n").unwrap();
        let head = ("bend".to_string(), version.to_string(), commit.to_string());
        checkpoint::save(&dir, &checkpoint::encode(&head)).unwrap();
        dir
    }

    /// Only this build's checkpoints are resumable by a sweep: the state of
    /// another build has that build's layout, so its point starts over.
    #[test]
    fn a_checkpoint_of_another_build_is_not_resumable_here() {
        let ours = run_with_checkpoint("ours", env!("CARGO_PKG_VERSION"), env!("SHATTER_COMMIT"));
        assert!(resumable_here(&ours));
        let theirs = run_with_checkpoint("theirs", env!("CARGO_PKG_VERSION"), "0123456789ab");
        assert!(
            checkpoint::load(&theirs).is_ok(),
            "the checkpoint itself is valid"
        );
        assert!(!resumable_here(&theirs));
        let older = run_with_checkpoint("older", "0.0.1", env!("SHATTER_COMMIT"));
        assert!(!resumable_here(&older));
        for dir in [ours, theirs, older] {
            std::fs::remove_dir_all(dir).unwrap();
        }
    }
}
