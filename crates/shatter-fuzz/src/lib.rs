//! Fuzz targets of shatter's readers, on the stable toolchain: the config
//! loader (files and `--set`), the campaign parser, the checkpoint reader and
//! the run-directory readers (docs/architecture.md, "Fuzzing").
//!
//! Each target draws its inputs with proptest's `TestRunner` from a fixed
//! seed, so a run is reproducible; a panic is caught, its input shrunk and
//! reported. Inputs mix the real thing (the keys of the default configs,
//! real summaries, checkpoints of tiny samples, the repository's campaign
//! files) with values of every type, edits and raw bytes.
//! `cargo run -p shatter-fuzz --release -- --cases N` runs N cases of every
//! target; `tests/ci.rs` runs 10⁴ of each under `cargo test`.

pub mod checkpoint_bytes;
pub mod run_files;
pub mod runner;
pub mod targets;
pub mod toml_text;

use std::time::{Duration, Instant};

pub use runner::Found;
use runner::{Runner, Scratch};

/// One fuzz target.
pub struct Target {
    /// Its name on the command line.
    pub name: &'static str,
    /// What it reads.
    pub reads: &'static str,
    fuzz: fn(&Runner) -> Result<u64, Found>,
}

/// Every target, in the order the command runs them.
pub const TARGETS: &[Target] = &[
    Target {
        name: "config",
        reads: "config files (--config) of impact and bend, with --set and --seed",
        fuzz: targets::config,
    },
    Target {
        name: "set",
        reads: "--set KEY=VALUE arguments and --seed of impact and bend",
        fuzz: targets::set,
    },
    Target {
        name: "campaign",
        reads: "campaign files, their points and the configs of small ones",
        fuzz: targets::campaign,
    },
    Target {
        name: "checkpoint",
        reads: "checkpoint files: unframe, decode of the driver's states, load, shatter resume",
        fuzz: targets::checkpoint,
    },
    Target {
        name: "run-dir",
        reads: "summary.json, config.toml and CSV tables: schema and analysis readers",
        fuzz: targets::run_dir,
    },
];

/// The target called `name`.
pub fn find(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// What a target's run did.
#[derive(Debug)]
pub struct Outcome {
    /// Cases run, none of which failed.
    pub cases: u32,
    /// Cases whose input the readers accepted (the rest were refused with
    /// an error, as most generated inputs should be).
    pub accepted: u64,
    /// Wall time.
    pub elapsed: Duration,
}

impl Target {
    /// Runs `cases` cases from `seed`, printing progress every
    /// `progress_every` cases (0: never).
    pub fn run(&self, cases: u32, seed: u64, progress_every: u32) -> Result<Outcome, Found> {
        let scratch = Scratch::new(self.name).map_err(|e| Found {
            message: format!("cannot create a temporary directory: {e}"),
            input: String::new(),
        })?;
        let started = Instant::now();
        let accepted = (self.fuzz)(&Runner {
            name: self.name,
            cases,
            seed,
            progress_every,
            scratch: scratch.path(),
        })?;
        Ok(Outcome {
            cases,
            accepted,
            elapsed: started.elapsed(),
        })
    }
}
