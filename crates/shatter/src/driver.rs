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
use shatter_io::config::{ConfigSource, load, to_resolved_toml};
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
}

/// One experiment: what the driver needs to run it, resume it, and report.
pub trait Experiment: Sized + Send + Serialize + DeserializeOwned {
    /// Its subcommand and the `experiment` of its summary.
    const NAME: &'static str;
    /// The `.pvd` series of its snapshots, e.g. `["particles", "beams"]`.
    const SERIES: &'static [&'static str];
    /// Its config.
    type Config: DeserializeOwned + Serialize + Validate + Send + Sync;
    /// Its tables.
    type Tables: Tables;
    /// Its `summary.json`.
    type Summary: schema::Summary;

    /// Its defaults and presets.
    fn source() -> &'static ConfigSource<'static>;
    /// What a run of `cfg` would need, before it is built (docs/architecture.md, "Limits").
    fn estimate(cfg: &Self::Config) -> Estimate;
    /// Builds the sample (or bar) of a config.
    fn build(cfg: &Self::Config) -> Result<Self, Failure>;
    /// Files written once, after the build (e.g. `interface.csv`).
    fn write_static(&self, _dir: &RunDir) -> Result<(), Failure> {
        Ok(())
    }
    /// Advances one time step.
    fn step(&mut self) -> Result<(), Failure>;
    /// Why the run ends after the step just taken, if it does.
    fn stop_reason(&self) -> Option<&'static str>;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// The time step (s).
    fn dt(&self) -> f64;
    /// The limit of simulated time, for the progress bar (s).
    fn max_time(&self) -> f64;
    /// Whether the run usually goes on to [`Experiment::max_time`]: then the
    /// progress bar fills towards it, else it is a spinner.
    fn runs_to_max_time(&self) -> bool {
        true
    }
    /// The damage shown by the progress bar.
    fn damage(&self) -> f64;
    /// Steps between the rows of the time series.
    fn series_every(&self) -> u64;
    /// Steps between snapshots (`u64::MAX`: only the first and the last).
    fn snapshot_every(&self) -> u64;
    /// The rows of the present state written at t = 0, besides the time series.
    fn initial_rows(&mut self, _tables: &mut Self::Tables) -> Result<(), Failure> {
        Ok(())
    }
    /// Writes the rows of the step just taken (its events, its own cadences;
    /// `stopping` when it is the last).
    fn record(
        &mut self,
        tables: &mut Self::Tables,
        dir: &RunDir,
        stopping: bool,
    ) -> Result<(), Failure>;
    /// One row of the time series for the present state.
    fn series_row(&mut self, tables: &mut Self::Tables) -> Result<(), Failure>;
    /// Writes snapshot `index` and adds it to the series (in [`Experiment::SERIES`] order).
    fn snapshot(&self, vtk: &Path, index: usize, series: &mut [PvdSeries]) -> Result<(), Failure>;
    /// The final tables and the summary of the run.
    fn finish(
        &mut self,
        tables: Self::Tables,
        dir: &RunDir,
        run: &RunRecord,
    ) -> Result<Self::Summary, Failure>;
    /// The summary on the terminal.
    fn print_summary(summary: &Self::Summary, dir: &Path);
}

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

/// The part of a checkpoint that says which experiment it belongs to.
#[derive(Deserialize)]
struct SavedHead {
    experiment: String,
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

/// `shatter <experiment>`: loads the config, prepares the run directory and runs.
pub fn run<E: Experiment>(args: &RunArgs) -> Result<(), Failure> {
    let cfg = load::<E::Config>(E::source(), args.config.as_deref(), &args.sets, args.seed)
        .map_err(|e| Failure {
            code: 2,
            messages: e.messages(),
        })?;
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
        let every = checkpoint_every.map_or(u64::MAX, |t| {
            ((t / experiment.dt()).round() as u64).max(1)
        });
        let cadence = Cadence {
            snapshots: 1,
            last_row: 0,
            checkpoint_every: every,
            series: Vec::new(),
            build_seconds,
            wall_seconds: 0.0,
            estimated_memory_bytes: estimate.memory_bytes,
        };
        drive(
            experiment, tables, series, cadence, &dir, &resolved, args.quiet, threads, &signals,
            started,
        )
    })
}

/// The time loop, from a fresh start or a checkpoint, to the summary.
#[allow(clippy::too_many_arguments)]
fn drive<E: Experiment>(
    mut experiment: E,
    mut tables: E::Tables,
    mut series: Vec<PvdSeries>,
    mut cadence: Cadence,
    dir: &RunDir,
    config_text: &str,
    quiet: bool,
    threads: usize,
    signals: &Signals,
    started: Instant,
) -> Result<(), Failure> {
    let vtk = dir.subdir("vtk")?;
    let series_every = experiment.series_every();
    let snapshot_every = experiment.snapshot_every();
    let progress = if experiment.runs_to_max_time() {
        Progress::new(quiet, experiment.max_time(), E::NAME)
    } else {
        Progress::open_ended(quiet, E::NAME)
    };
    let loop_start = Instant::now();
    let first_step = experiment.steps();
    let mut stop = None;
    while stop.is_none() {
        if signals.caught().is_some() {
            break;
        }
        experiment.step()?;
        stop = experiment.stop_reason();
        experiment.record(&mut tables, dir, stop.is_some())?;
        let step = experiment.steps();
        if step.is_multiple_of(series_every) || stop.is_some() {
            experiment.series_row(&mut tables)?;
            cadence.last_row = step;
        }
        if step.is_multiple_of(snapshot_every) && stop.is_none() {
            experiment.snapshot(&vtk, cadence.snapshots, &mut series)?;
            cadence.snapshots += 1;
        }
        if step.is_multiple_of(cadence.checkpoint_every) && stop.is_none() {
            save(
                &experiment,
                &mut tables,
                &series,
                &cadence,
                dir,
                config_text,
                started,
            )?;
        }
        if step.is_multiple_of(200) {
            progress.update(experiment.time(), step, experiment.damage());
        }
    }
    progress.finish();
    let signal = signals.caught().filter(|_| stop.is_none());
    if signal.is_some() {
        // the state after the last whole step, before the final rows below
        save(
            &experiment,
            &mut tables,
            &series,
            &cadence,
            dir,
            config_text,
            started,
        )?;
    }
    if cadence.last_row != experiment.steps() {
        experiment.series_row(&mut tables)?;
    }
    experiment.snapshot(&vtk, cadence.snapshots, &mut series)?;
    tables.flush()?;
    let loop_seconds = loop_start.elapsed().as_secs_f64();
    let record = RunRecord {
        stop_reason: stop.unwrap_or("interrupted"),
        snapshots: cadence.snapshots as u64 + 1,
        threads: threads as u64,
        build_seconds: cadence.build_seconds,
        wall_seconds: cadence.wall_seconds + started.elapsed().as_secs_f64(),
        steps_per_second: (experiment.steps() - first_step) as f64 / loop_seconds.max(1e-9),
        estimated_memory_bytes: cadence.estimated_memory_bytes,
    };
    let summary = experiment.finish(tables, dir, &record)?;
    write_json(&dir.path("summary.json"), &summary)?;
    if !quiet {
        E::print_summary(&summary, dir.root());
    }
    match signal {
        Some(s) => Err(Failure {
            code: 128 + s as u8,
            messages: vec![format!(
                "interrupted at t = {} s; everything up to it is in {}; continue with `shatter resume {}`",
                experiment.time(),
                dir.root().display(),
                dir.root().display()
            )],
        }),
        None => Ok(()),
    }
}

/// Writes a checkpoint of the present state.
fn save<E: Experiment>(
    experiment: &E,
    tables: &mut E::Tables,
    series: &[PvdSeries],
    cadence: &Cadence,
    dir: &RunDir,
    config_text: &str,
    started: Instant,
) -> Result<(), Failure> {
    tables.flush()?;
    let mut cadence = cadence.clone();
    cadence.series = series.iter().map(|s| s.entries().to_vec()).collect();
    cadence.wall_seconds += started.elapsed().as_secs_f64();
    let saved = Saved {
        experiment: E::NAME.to_string(),
        shatter_version: env!("CARGO_PKG_VERSION").to_string(),
        shatter_commit: env!("SHATTER_COMMIT").to_string(),
        config: config_text.to_string(),
        cadence,
        tables: tables.lens(),
        engine: experiment,
    };
    checkpoint::save(dir.root(), &checkpoint::encode(&saved))
        .map_err(|e| Failure::run(format!("writing a checkpoint: {e}")))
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
    match head.experiment.as_str() {
        "impact" => resume_as::<crate::impact_run::ImpactRun>(args, &path, &payload),
        "bend" => resume_as::<crate::bend_run::BendRun>(args, &path, &payload),
        other => Err(Failure::input(format!(
            "{}: a checkpoint of experiment `{other}`, which this shatter cannot resume",
            path.display()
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
    if saved.shatter_version != env!("CARGO_PKG_VERSION")
        || saved.shatter_commit != env!("SHATTER_COMMIT")
    {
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
        drive(
            saved.engine,
            tables,
            series,
            saved.cadence,
            &dir,
            &saved.config,
            args.quiet,
            threads,
            &signals,
            started,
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

/// Writes `beams_{index}.vtu` (the beams as lines between the particle or
/// polygon `centres`, with their strain and whether they are intact) and adds
/// it to `series` at simulated time `time`: the beam snapshot of every experiment.
pub fn beam_snapshot(
    vtk_dir: &Path,
    (index, time): (usize, f64),
    centres: &[[f64; 3]],
    ends: &[[u32; 2]],
    strain: &[f64],
    intact: &[bool],
    series: &mut PvdSeries,
) -> Result<(), Failure> {
    let lines: Vec<(u32, u32)> = ends.iter().map(|e| (e[0], e[1])).collect();
    let intact: Vec<i32> = intact.iter().map(|&ok| i32::from(ok)).collect();
    let name = format!("beams_{index:06}.vtu");
    shatter_io::vtk::write_lines(
        &vtk_dir.join(&name),
        centres,
        &lines,
        &[("strain", strain)],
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
