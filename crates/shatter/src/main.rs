#![recursion_limit = "256"]
//! `shatter`: the command-line front end of the simulator.
//!
//! Exit codes: 0 success, 1 a run failed (unstable, I/O), 2 bad input
//! (config, arguments, output directory, limits), 128 + signal when a run
//! was interrupted by SIGINT (130) or SIGTERM (143) after writing a
//! checkpoint (`shatter resume` continues it).

// The doc comments of the clap arguments are the `--help` texts, where
// placeholders such as `runs/<name>` are meant literally, not as HTML.
#![allow(rustdoc::invalid_html_tags)]

mod analyze;
mod bench;
mod bend_run;
mod calibrate;
mod campaign;
mod driver;
mod fbm_run;
mod impact_run;
mod limits;
mod progress;
mod render_run;
mod scan_run;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

/// Simulator of fracture and fragmentation of disordered brittle materials.
#[derive(Parser, Debug)]
#[command(name = "shatter", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Impact of a bonded-sphere sample on a hard plate (docs/model.md §3.4).
    Impact(RunArgs),
    /// Three-point bending of a 2D Voronoi bar (docs/model.md §2.5).
    Bend(RunArgs),
    /// Continue an interrupted run from its checkpoint (docs/architecture.md, "Checkpoints").
    Resume(driver::ResumeArgs),
    /// Print the complete default config of an experiment, with a comment on every key.
    Config {
        /// The experiment: `impact` or `bend`.
        experiment: String,
    },
    /// Benchmarks: cost per particle-step and per beam-step.
    Bench(bench::BenchArgs),
    /// Calibration of the 3D material: tension bar, wave speed, contact time.
    Calibrate(calibrate::CalibrateArgs),
    /// Run a grid of configs × seeds (a campaign) on this machine.
    Sweep(campaign::SweepArgs),
    /// Gather a campaign's run summaries into one tidy CSV.
    Collect(campaign::CollectArgs),
    /// Fiber bundle model (docs/model.md §5).
    Fbm(fbm_run::FbmArgs),
    /// Measurements of docs/experiments.md from runs or campaigns (tables + plots).
    Analyze(analyze::AnalyzeArgs),
    /// C4 scanner analysis: fragments in photographs or scans (PNG/TIFF), their
    /// areas, masses, shapes and mass distribution; `--synthetic` draws a test picture.
    Scan(scan_run::ScanArgs),
    /// Picture of a run's final fragments for the scanner, and the scanner's reading of it (docs/experiments.md C4).
    RenderScan(render_run::RenderArgs),
}

/// Options shared by every experiment run.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// A TOML config file; keys not given keep their defaults.
    #[arg(long, short)]
    pub config: Option<PathBuf>,
    /// Override one key, e.g. `--set impact.velocity=120` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Seed of the run's random streams (overrides `seed`).
    #[arg(long, allow_negative_numbers = true, value_parser = limits::parse_seed)]
    pub seed: Option<u64>,
    /// Output run directory (default: runs/<experiment>-<time>).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Overwrite a non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Number of worker threads (default: all cores). Results do not depend on it.
    #[arg(long, allow_negative_numbers = true, value_parser = limits::parse_threads)]
    pub threads: Option<usize>,
    /// No progress bar and no summary on the terminal.
    #[arg(long, short)]
    pub quiet: bool,
    /// Write a checkpoint every T seconds of simulated time, for
    /// `shatter resume` (the newest two are kept in the run directory).
    #[arg(long, value_name = "T", allow_negative_numbers = true, value_parser = limits::parse_interval)]
    pub checkpoint_interval: Option<f64>,
    /// Print the run's estimated size (bodies, memory, snapshots, rows) and
    /// check it against the limits, without building or writing anything.
    #[arg(long)]
    pub dry_run: bool,
}

/// An error with its exit code.
pub struct Failure {
    pub code: u8,
    pub messages: Vec<String>,
}

impl Failure {
    /// Bad input: exit code 2.
    pub fn input(message: impl Into<String>) -> Failure {
        Failure {
            code: 2,
            messages: vec![message.into()],
        }
    }
    /// A run that failed: exit code 1.
    pub fn run(message: impl Into<String>) -> Failure {
        Failure {
            code: 1,
            messages: vec![message.into()],
        }
    }
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure::run(format!("I/O error: {e}"))
    }
}

/// A rayon pool of `threads` workers (all cores when `None`).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Failure> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err(Failure::input(
                "--threads 0 is not allowed: expected an integer >= 1",
            ));
        }
        builder = builder.num_threads(n);
    }
    builder
        .build()
        .map_err(|e| Failure::run(format!("cannot start the thread pool: {e}")))
}

/// Rust ignores SIGPIPE, so printing into a closed pipe (`shatter … | head`)
/// panics; restore the default action so the process ends quietly like other
/// Unix tools.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any thread exists; SIG_DFL is a
    // valid action for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    restore_default_sigpipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Impact(args) => impact_run::run(&args),
        Command::Bend(args) => bend_run::run(&args),
        Command::Resume(args) => driver::resume(&args),
        Command::Config { experiment } => match experiment.as_str() {
            "impact" => {
                print!("{}", shatter_3d::config::DEFAULT_TOML);
                Ok(())
            }
            "bend" => {
                print!("{}", shatter_2d::config::DEFAULT_TOML);
                Ok(())
            }
            other => Err(Failure::input(format!(
                "unknown experiment `{other}`: expected `impact` or `bend`"
            ))),
        },
        Command::Bench(args) => bench::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Sweep(args) => campaign::sweep(&args),
        Command::Collect(args) => campaign::collect(&args),
        Command::Fbm(args) => fbm_run::run(&args),
        Command::Analyze(args) => analyze::run(&args),
        Command::Scan(args) => scan_run::run(&args),
        Command::RenderScan(args) => render_run::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            for m in &f.messages {
                eprintln!("error: {m}");
            }
            ExitCode::from(f.code)
        }
    }
}
