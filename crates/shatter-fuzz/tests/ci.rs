//! The bounded fuzz run of CI: 10⁴ cases of every target from seed 0, so
//! `cargo test --workspace` finds a reader that panics on a generated input
//! (docs/architecture.md, "Fuzzing"; the long runs are the command's).

use shatter_fuzz::{Target, find};

const CASES: u32 = 10_000;

fn run(name: &str) {
    let target: &Target = find(name).expect("a target of that name");
    if let Err(found) = target.run(CASES, 0, 0) {
        panic!(
            "{name}: {}\ninput: {}\nreproduce: cargo run -p shatter-fuzz --release -- --target {name} --cases {CASES}",
            found.message, found.input
        );
    }
}

#[test]
fn config_files_never_panic() {
    run("config");
}

#[test]
fn set_arguments_never_panic() {
    run("set");
}

#[test]
fn campaign_files_never_panic() {
    run("campaign");
}

#[test]
fn checkpoints_never_panic() {
    run("checkpoint");
}

#[test]
fn run_directories_never_panic() {
    run("run-dir");
}

#[test]
fn every_target_is_tested() {
    let tested = ["config", "set", "campaign", "checkpoint", "run-dir"];
    let names: Vec<&str> = shatter_fuzz::TARGETS.iter().map(|t| t.name).collect();
    assert_eq!(names, tested);
}
