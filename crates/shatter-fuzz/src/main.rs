//! `shatter-fuzz`: runs the fuzz targets of shatter's readers
//! (docs/architecture.md, "Fuzzing"). Exit code 0 when no case failed, 1
//! when one did (its input is printed), 2 for bad arguments.

use std::process::ExitCode;

use clap::Parser;
use shatter_fuzz::{TARGETS, Target, find};

/// Fuzz targets of shatter's readers: N generated inputs per target from a fixed seed.
#[derive(Parser, Debug)]
#[command(name = "shatter-fuzz", version, about, long_about = None)]
struct Cli {
    /// Cases per target.
    #[arg(long, default_value_t = 10_000)]
    cases: u32,
    /// Run only this target (repeatable; default: all). See --list.
    #[arg(long = "target", value_name = "NAME")]
    targets: Vec<String>,
    /// Seed of the inputs; a run is reproducible from it.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// List the targets and exit.
    #[arg(long)]
    list: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.list {
        for t in TARGETS {
            println!("{:<12} {}", t.name, t.reads);
        }
        return ExitCode::SUCCESS;
    }
    let mut chosen: Vec<&Target> = Vec::new();
    for name in &cli.targets {
        match find(name) {
            Some(t) => chosen.push(t),
            None => {
                let names: Vec<&str> = TARGETS.iter().map(|t| t.name).collect();
                eprintln!(
                    "error: unknown target `{name}`: expected one of {}",
                    names.join(", ")
                );
                return ExitCode::from(2);
            }
        }
    }
    if chosen.is_empty() {
        chosen = TARGETS.iter().collect();
    }
    let progress_every = if cli.cases >= 100_000 {
        cli.cases / 10
    } else {
        0
    };
    let mut failed = false;
    for target in chosen {
        match target.run(cli.cases, cli.seed, progress_every) {
            Ok(outcome) => {
                let seconds = outcome.elapsed.as_secs_f64();
                let cases = f64::from(outcome.cases.max(1));
                println!(
                    "{:<12} {} cases, no panic, {:.1}% accepted, {seconds:.1} s ({:.0} µs per case), seed {}",
                    target.name,
                    outcome.cases,
                    100.0 * outcome.accepted as f64 / cases,
                    1e6 * seconds / cases,
                    cli.seed
                );
            }
            Err(found) => {
                failed = true;
                println!(
                    "{:<12} FAILED (seed {}): {}\n  input: {}",
                    target.name, cli.seed, found.message, found.input
                );
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
