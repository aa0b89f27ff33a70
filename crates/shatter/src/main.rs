//! `shatter`: the command-line front end of the simulator.
//!
//! Exit codes: 0 success, 1 a run failed (unstable, I/O), 2 bad input
//! (config, arguments, output directory, limits), 128 + signal when a run
//! was interrupted by SIGINT (130) or SIGTERM (143) after writing a
//! checkpoint (`shatter resume` continues it).

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use shatter::{
    Failure, RunArgs, analyze, bench, bend_run, calibrate, campaign, driver, fbm_run, impact_run,
    render_run, scan_run,
};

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
