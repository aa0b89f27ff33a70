#![recursion_limit = "256"]
//! The simulator behind the `shatter` command: the experiments, the
//! driver that runs them, campaigns, measurements and benchmarks, one module
//! per subcommand. `src/main.rs` parses the command line and calls them;
//! other crates of the workspace (the fuzz targets of `shatter-fuzz`) call
//! the readers directly.

// The doc comments of the clap arguments are the `--help` texts, where
// placeholders such as `runs/<name>` are meant literally, not as HTML.
#![allow(rustdoc::invalid_html_tags)]

pub mod analyze;
pub mod bench;
pub mod bend_run;
pub mod calibrate;
pub mod campaign;
pub mod driver;
pub mod fbm_run;
pub mod impact_run;
mod limits;
mod progress;
pub mod render_run;
pub mod scan_run;

use std::path::PathBuf;

use clap::Args;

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
