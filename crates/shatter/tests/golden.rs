//! Golden digests: the SHA-256 of the tables of a short impact run (with
//! breaking and healing) and a short bend run, committed before a refactor of
//! the experiment driver, so that the refactor provably changes no byte.
//!
//! A change of physics or of the round-off alters these digests on purpose:
//! update them in a commit of its own that says why (print the new ones with
//! `SHATTER_PRINT_DIGESTS=1 cargo test --test golden -- --nocapture`).
//!
//! The digests hold for x86-64 Linux, the platform of CI: another libm may
//! round `sin`, `exp` or `powf` differently in the last bit, which is a
//! different (equally valid) trajectory, not a bug.

#![cfg(all(target_arch = "x86_64", target_os = "linux"))]

use std::path::Path;

use sha2::{Digest, Sha256};

mod common;
use common::{SHORT_IMPACT, SMALL_BEND, Scratch, and, shatter};

const IMPACT_DIGESTS: &[(&str, &str)] = &[
    (
        "breaks.csv",
        "49b7e851ed765fd3ba4ab0febedd534e159f7eb6ad4691e657ccdbeef14452db",
    ),
    (
        "fragments.csv",
        "d60dfdb5eb9a978b810659c1efca38ccd0a62457edb4a163923af6a5b98d6cd1",
    ),
    (
        "timeseries.csv",
        "09bf6e7b038cf95a40cb03c0396e979a0719c9cae838cf731fa405040de4b8a9",
    ),
    (
        "heals.csv",
        "91b82fefb5fd09d11647133663f616ba9f4b4c2e77846b3ef7d42f1fb6f53e5b",
    ),
    (
        "fragment_history.csv",
        "1d6b9c4600f83d7f691284bc10a7b173b033aeb39898caae6a13874f5a2f10d7",
    ),
    (
        "particles.csv",
        "4efa8ec029f3e2c99433653d15619d9c1abc4bc121a4e010b2723b09be6f8fb8",
    ),
];

const BEND_DIGESTS: &[(&str, &str)] = &[
    (
        "breaks.csv",
        "c1e212c27ceb29108fd2440ad07c680a7b6e096407d0ebda23ce3985919ae50a",
    ),
    (
        "timeseries.csv",
        "c14920975819b5bf9981d44476c3db55f011ea81ff30428d7f0edbb0b24978a3",
    ),
    (
        "interface.csv",
        "2009540766cc28b442a948f2094ec9efd2e090979aecde346726508aa4f619c7",
    ),
    (
        "half_height.csv",
        "6b753aad40f498e0448f89b802222a361ceb0834130c84c4395a6b83226a7c69",
    ),
    (
        "stress_map.csv",
        "3ddcee4d98fa4d57da2c642650a563e862255d1223b09af6a0bbeb7b9472ce2c",
    ),
];

fn sha256(path: &Path) -> String {
    let bytes =
        std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Runs `shatter EXPERIMENT --set S…` with `threads` and checks the digests.
fn check(experiment: &str, sets: &[&str], threads: &str, expected: &[(&str, &str)]) {
    let scratch = Scratch::new(&format!("golden-{experiment}-{threads}"));
    let run = scratch.path("run");
    let out = run.display().to_string();
    let mut args = vec![experiment, "--quiet", "--out", &out, "--threads", threads];
    for s in sets {
        args.extend(["--set", s]);
    }
    let output = shatter(&scratch.0, &args);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter {args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let print = std::env::var_os("SHATTER_PRINT_DIGESTS").is_some();
    let mut wrong = Vec::new();
    for (file, digest) in expected {
        let got = sha256(&run.join(file));
        if print {
            println!("    (\"{file}\", \"{got}\"),");
        }
        if got != *digest {
            wrong.push(format!("{file}: {got}, committed {digest}"));
        }
    }
    assert!(
        wrong.is_empty(),
        "{experiment} (threads {threads}) changed bytes:\n  {}",
        wrong.join("\n  ")
    );
}

#[test]
fn impact_tables_keep_their_bytes() {
    let impact = and(SHORT_IMPACT, "output.snapshot_interval=0");
    check("impact", &impact, "1", IMPACT_DIGESTS);
    check("impact", &impact, "2", IMPACT_DIGESTS);
}

#[test]
fn bend_tables_keep_their_bytes() {
    let bend = and(SMALL_BEND, "output.snapshot_interval=0");
    check("bend", &bend, "2", BEND_DIGESTS);
}
