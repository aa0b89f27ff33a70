//! End-to-end tests of `shatter fbm`: the run directory of each loading is
//! consistent with itself and with the mean field, a seed reproduces a run byte
//! for byte, and bad arguments exit 2 without creating anything.

use std::path::Path;

mod common;
use common::{Scratch, shatter};

/// `shatter fbm --out OUT ARGS…`, which must succeed; returns its stdout.
fn fbm(cwd: &Path, out: &Path, args: &[&str]) -> String {
    let out = out.display().to_string();
    let mut all = vec!["fbm", "--out", &out];
    all.extend_from_slice(args);
    let output = shatter(cwd, &all);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter {all:?} failed: stderr {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("stdout is UTF-8")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

fn summary(run: &Path) -> serde_json::Value {
    serde_json::from_str(&read(&run.join("summary.json"))).expect("summary.json is JSON")
}

/// The header and the rows of a CSV table of numbers.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = read(path);
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|f| f.parse().expect("a number")).collect())
        .collect();
    (header, rows)
}

#[test]
fn els_load_control_writes_a_consistent_run_directory() {
    let scratch = Scratch::new("els");
    let run = scratch.path("els");
    let stdout = fbm(&scratch.0, &run, &["--fibers", "1e5", "--seed", "3"]);
    assert!(stdout.contains("avalanches"), "summary on stdout: {stdout}");

    let config = read(&run.join("config.toml"));
    assert!(config.starts_with("# shatter "), "{config}");
    let parsed: toml::Table = toml::from_str(&config).expect("config.toml is TOML");
    assert_eq!(parsed["fibers"].as_integer(), Some(100_000));
    assert_eq!(parsed["seed"].as_integer(), Some(3));
    assert_eq!(parsed["sharing"].as_str(), Some("els"));
    assert_eq!(
        parsed["thresholds"]["distribution"].as_str(),
        Some("weibull")
    );
    assert_eq!(parsed["thresholds"]["shape"].as_float(), Some(3.0));

    let (header, rows) = table(&run.join("avalanches.csv"));
    assert_eq!(header, ["index", "size", "load", "intact"]);
    let sizes: f64 = rows.iter().map(|r| r[1]).sum();
    assert_eq!(sizes, 100_000.0, "every fiber breaks once");
    assert!(rows.windows(2).all(|w| w[1][2] > w[0][2]), "loads increase");
    assert_eq!(rows.last().unwrap()[3], 0.0, "ends in global failure");

    let s = summary(&run);
    assert_eq!(s["fibers"], 100_000);
    assert_eq!(s["avalanches"], rows.len());
    assert_eq!(s["sigma_c"].as_f64(), Some(rows.last().unwrap()[2]));
    // Mean field for Weibull m = 3 (docs/model.md §5): D = 1 − e^(−1/3) ≈ 0.2835,
    // σ_c = 3^(−1/3) e^(−1/3) ≈ 0.4968; 10⁵ fibers are within a few percent.
    let damage = s["damage_at_peak"].as_f64().unwrap();
    assert!((damage - 0.2835).abs() < 0.03, "D = {damage}");
    let sigma_c = s["sigma_c"].as_f64().unwrap();
    assert!((sigma_c - 0.4968).abs() < 0.01, "σ_c = {sigma_c}");
    let alpha = s["avalanche_exponent"]["alpha"].as_f64().unwrap();
    assert!((alpha - 2.5).abs() < 0.3, "α = {alpha}");
}

#[test]
fn same_seed_gives_identical_files() {
    let scratch = Scratch::new("determinism");
    let (a, b) = (scratch.path("a"), scratch.path("b"));
    let args = [
        "--fibers",
        "20000",
        "--sharing",
        "lls",
        "--seed",
        "5",
        "--quiet",
    ];
    assert_eq!(fbm(&scratch.0, &a, &args), "", "--quiet prints nothing");
    fbm(&scratch.0, &b, &args);
    for file in ["config.toml", "avalanches.csv", "summary.json"] {
        assert_eq!(read(&a.join(file)), read(&b.join(file)), "{file}");
    }
    assert_eq!(summary(&a)["epsilon_c"], serde_json::Value::Null);
}

#[test]
fn strain_control_with_uniform_thresholds_peaks_at_one_quarter() {
    // Uniform on [0, 1]: σ(ε) = ε(1 − ε), ε_c = 1/2, σ_c = 1/4 (docs/model.md §5).
    let scratch = Scratch::new("strain");
    let run = scratch.path("strain");
    fbm(
        &scratch.0,
        &run,
        &[
            "--fibers",
            "100000",
            "--loading",
            "strain",
            "--thresholds",
            "uniform",
            "--quiet",
        ],
    );
    let (header, rows) = table(&run.join("constitutive.csv"));
    assert_eq!(
        header,
        [
            "strain",
            "stress",
            "damage",
            "stress_analytic",
            "damage_analytic"
        ]
    );
    assert_eq!(rows.len(), 1001);
    for r in &rows {
        assert!(
            (r[1] - r[3]).abs() < 0.01 && (r[2] - r[4]).abs() < 0.01,
            "{r:?}"
        );
    }
    let s = summary(&run);
    assert_eq!(s["mean_field"]["sigma_c"].as_f64(), Some(0.25));
    assert_eq!(s["mean_field"]["epsilon_c"].as_f64(), Some(0.5));
    assert!((s["sigma_c"].as_f64().unwrap() - 0.25).abs() < 0.005);
    assert!((s["epsilon_c"].as_f64().unwrap() - 0.5).abs() < 0.05);
    assert!(!run.join("avalanches.csv").exists());
}

#[test]
fn bad_arguments_exit_2_and_write_nothing() {
    let scratch = Scratch::new("bad");
    let out = scratch.path("never");
    let out_text = out.display().to_string();
    for bad in [
        vec!["--fibers", "0"],
        vec!["--fibers", "12.5"],
        vec!["--shape", "0"],
        vec!["--shape", "-2"],
        vec!["--scale", "0"],
        vec!["--scale", "nan"],
        vec!["--thresholds", "uniform", "--uniform-range", "1,0.5"],
        vec!["--thresholds", "uniform", "--uniform-range", "-1,1"],
        vec!["--thresholds", "uniform", "--uniform-range", "0"],
        vec!["--thresholds", "uniform", "--shape", "2"],
        vec!["--uniform-range", "0,1"],
        vec!["--sharing", "lls", "--loading", "strain"],
        vec!["--sharing", "gls"],
    ] {
        let mut args = vec!["fbm", "--out", &out_text];
        if !bad.contains(&"--fibers") {
            args.extend(["--fibers", "100"]);
        }
        args.extend_from_slice(&bad);
        let output = shatter(&scratch.0, &args);
        assert_eq!(output.status.code(), Some(2), "{bad:?}");
        assert!(!output.stderr.is_empty(), "{bad:?} says why");
        assert!(!out.exists(), "{bad:?} created the output directory");
        assert!(!scratch.path("runs").exists(), "{bad:?} created runs/");
    }
}

#[test]
fn a_non_empty_directory_needs_force() {
    let scratch = Scratch::new("force");
    let run = scratch.path("run");
    fbm(&scratch.0, &run, &["--fibers", "1000", "--quiet"]);
    let out = run.display().to_string();
    let again = shatter(
        &scratch.0,
        &["fbm", "--fibers", "1000", "--quiet", "--out", &out],
    );
    assert_eq!(again.status.code(), Some(2));
    fbm(
        &scratch.0,
        &run,
        &["--fibers", "1000", "--quiet", "--force"],
    );
}
