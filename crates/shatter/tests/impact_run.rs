//! End-to-end tests of `shatter impact`: the run directory is consistent with
//! itself (masses, break counts, damage), its `config.toml` reproduces the run,
//! results do not depend on the thread count, the VTK files open in meshio,
//! `shatter config impact` prints the defaults, and an unstable run exits 1.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{Scratch, shatter};

/// `shatter impact --quiet --out OUT ARGS…`, which must succeed quietly.
fn impact(cwd: &Path, out: &Path, args: &[&str]) {
    let out = out.display().to_string();
    let mut all = vec!["impact", "--quiet", "--out", &out];
    all.extend_from_slice(args);
    let output = shatter(cwd, &all);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter {all:?} failed: stderr {}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        output.stdout.is_empty(),
        "--quiet printed {}",
        String::from_utf8_lossy(&output.stdout)
    );
}

/// `shatter impact --quiet --out OUT --set S…` for each of `sets`, whatever it exits with.
fn impact_sets(cwd: &Path, out: &str, sets: &[&str]) -> std::process::Output {
    let mut all = vec!["impact", "--quiet", "--out", out];
    for s in sets {
        all.extend(["--set", s]);
    }
    shatter(cwd, &all)
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

fn summary(run: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&run.join("summary.json"))).expect("summary.json is JSON")
}

/// A CSV table of the run directory: the header and the rows. The tables hold
/// numbers and single words only, so no field is ever quoted.
struct Table {
    columns: BTreeMap<String, usize>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let text = String::from_utf8(read(path)).expect("CSV is UTF-8");
        let mut lines = text.lines();
        let header = lines.next().expect("CSV has a header");
        let columns: BTreeMap<String, usize> = header
            .split(',')
            .enumerate()
            .map(|(k, name)| (name.to_string(), k))
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|line| line.split(',').map(str::to_string).collect())
            .collect();
        for (k, row) in rows.iter().enumerate() {
            assert_eq!(
                row.len(),
                columns.len(),
                "{} row {k} has {} fields, the header {}",
                path.display(),
                row.len(),
                columns.len()
            );
        }
        Table { columns, rows }
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let k = *self
            .columns
            .get(name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows
            .iter()
            .map(|row| {
                row[k]
                    .parse()
                    .unwrap_or_else(|_| panic!("{name}: {:?} is not a number", row[k]))
            })
            .collect()
    }
}

/// The files whose bytes must not depend on the thread count or the repeat.
const RESULT_FILES: &[&str] = &["breaks.csv", "heals.csv", "fragments.csv", "timeseries.csv"];

fn assert_same_results(a: &Path, b: &Path) {
    for file in RESULT_FILES {
        assert!(
            read(&a.join(file)) == read(&b.join(file)),
            "{file} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// The run directory of the default run agrees with itself, and its
/// `config.toml` reproduces it; its VTK files open in meshio.
#[test]
fn default_run_directory_is_consistent_and_reproducible() {
    let scratch = Scratch::new("default");
    let run = scratch.path("run");
    impact(&scratch.0, &run, &[]);
    let s = summary(&run);
    let beams = s["beams"].as_u64().expect("beams");
    let broken = s["broken_beams"].as_u64().expect("broken_beams");
    let total_mass = s["total_mass"].as_f64().expect("total_mass");
    assert!(beams > 0 && total_mass > 0.0, "summary {s}");

    let fragments = Table::read(&run.join("fragments.csv"));
    let mass: f64 = fragments.column("mass").iter().sum();
    assert!(
        ((mass - total_mass) / total_mass).abs() <= 1e-12,
        "fragment masses add up to {mass}, total_mass is {total_mass}"
    );
    assert_eq!(
        fragments.rows.len() as u64,
        s["fragments"].as_u64().unwrap(),
        "fragments.csv rows vs summary fragments"
    );

    let breaks = Table::read(&run.join("breaks.csv"));
    assert_eq!(
        breaks.rows.len() as u64,
        broken,
        "breaks.csv rows vs broken_beams"
    );

    let series = Table::read(&run.join("timeseries.csv"));
    let damage = series.column("damage");
    assert!(
        damage.windows(2).all(|w| w[1] >= w[0]),
        "damage decreases in timeseries.csv"
    );
    let last_damage = *damage.last().expect("timeseries.csv has rows");
    assert_eq!(last_damage, broken as f64 / beams as f64, "last damage");
    assert_eq!(s["damage"].as_f64(), Some(last_damage), "summary damage");
    let last_broken = *series.column("broken_beams").last().unwrap();
    assert_eq!(last_broken, broken as f64, "last row's broken_beams");

    // the hard plate of the default does not cushion: every particle stays
    // within 0.2 of its radius of the plate (docs/model.md §3.2.2), no warning
    let overlap = s["max_plate_overlap_over_radius"]
        .as_f64()
        .expect("overlap");
    assert!(
        overlap > 0.0 && overlap <= 0.2,
        "max plate overlap {overlap} r"
    );
    assert_eq!(s["warnings"], serde_json::json!([]), "warnings");

    // the fragment history starts with the intact sample and ends with the
    // fragments of fragments.csv
    let history = Table::read(&run.join("fragment_history.csv"));
    assert_eq!(history.column("step")[0], 0.0);
    assert_eq!(history.column("fragments")[0], 1.0);
    assert_eq!(history.column("m_max_over_m_tot")[0], 1.0);
    assert_eq!(
        *history.column("fragments").last().unwrap(),
        s["fragments"].as_f64().unwrap()
    );
    assert_eq!(
        *history.column("m_max_over_m_tot").last().unwrap(),
        s["m_max_over_m_tot"].as_f64().unwrap()
    );
    assert_eq!(
        *history.column("mean_mass_over_m_tot").last().unwrap(),
        s["mean_mass_over_m_tot"].as_f64().unwrap()
    );
    assert_eq!(
        *history.column("step").last().unwrap(),
        s["steps"].as_f64().unwrap()
    );

    let again = scratch.path("again");
    let config = run.join("config.toml").display().to_string();
    impact(&scratch.0, &again, &["--config", &config]);
    assert!(
        read(&run.join("breaks.csv")) == read(&again.join("breaks.csv")),
        "the run of its own config.toml broke other beams"
    );
    assert!(
        read(&run.join("config.toml")) == read(&again.join("config.toml")),
        "config.toml does not resolve to itself"
    );
}

/// The VTK files of a default-size run open in meshio, an independent
/// reader: `scripts/check_vtk.py` with the Python of `$SHATTER_PYTHON`.
/// Ignored by a plain `cargo test`; `-- --include-ignored` (what `.ci/run`
/// calls) runs it, and it fails when `SHATTER_PYTHON` is not set.
#[test]
#[ignore = "needs SHATTER_PYTHON, a Python with scripts/requirements-ci.txt (.ci/run sets it)"]
fn vtk_files_open_in_meshio() {
    let scratch = Scratch::new("meshio");
    let run = scratch.path("run");
    impact(&scratch.0, &run, &["--set", "run.max_time=2e-5"]);
    let s = summary(&run);
    check_vtk(&run, s["particles"].as_u64().expect("particles"));
}

/// `scripts/check_vtk.py` on a run directory, with the Python of `$SHATTER_PYTHON`.
fn check_vtk(run: &Path, particles: u64) {
    let python = std::env::var("SHATTER_PYTHON").expect(
        "SHATTER_PYTHON is not set: this test needs a Python with scripts/requirements-ci.txt",
    );
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check_vtk.py");
    let output = Command::new(&python)
        .arg(&script)
        .arg(run)
        .args(["--expect-series", "particles,beams"])
        .args(["--expect-points", &particles.to_string()])
        .args(["--expect-point-arrays", "radius,velocity,fragment"])
        .args(["--expect-cell-arrays", "strain,intact"])
        .output()
        .unwrap_or_else(|e| panic!("cannot start {python}: {e}"));
    assert!(
        output.status.success(),
        "check_vtk.py failed: {}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The default run, repeated with all cores, one and two threads.
#[test]
fn default_run_is_identical_for_any_thread_count() {
    let scratch = Scratch::new("threads-default");
    let runs: Vec<(PathBuf, &[&str])> = vec![
        (scratch.path("all"), &[]),
        (scratch.path("one"), &["--threads", "1"]),
        (scratch.path("two"), &["--threads", "2"]),
    ];
    for (out, args) in &runs {
        impact(&scratch.0, out, args);
    }
    assert_same_results(&runs[0].0, &runs[1].0);
    assert_same_results(&runs[0].0, &runs[2].0);
}

/// The run of `args` with one thread into `one` and with two into `two`.
fn one_and_two_threads(scratch: &Scratch, args: &[&str]) -> (PathBuf, PathBuf) {
    let one = scratch.path("one");
    let two = scratch.path("two");
    impact(&scratch.0, &one, &[args, &["--threads", "1"]].concat());
    impact(&scratch.0, &two, &[args, &["--threads", "2"]].concat());
    (one, two)
}

/// The default breaks a beam or so; a fast impact breaks thousands, so the
/// order of many breaks and fragments is compared too.
#[test]
fn many_breaks_are_identical_for_one_and_two_threads() {
    let scratch = Scratch::new("threads-many");
    let args = [
        "--set",
        "impact.velocity=250",
        "--set",
        "run.max_time=2e-5",
        "--set",
        "output.snapshot_interval=0",
    ];
    let (one, two) = one_and_two_threads(&scratch, &args);
    let broken = summary(&one)["broken_beams"].as_u64().unwrap();
    assert!(broken > 100, "only {broken} breaks: the test means little");
    assert_same_results(&one, &two);
}

/// The bending-healing preset (docs/model.md §4) breaks and heals thousands of
/// beams in a short run: the same bytes with one and two threads, and the
/// healed beams in heals.csv, the damage accounting and the summary agree.
#[test]
fn healing_runs_are_identical_for_one_and_two_threads() {
    let scratch = Scratch::new("threads-healing");
    let args = [
        "--set",
        "breaking.preset=bending-healing",
        "--set",
        "run.max_time=2e-5",
        "--set",
        "output.snapshot_interval=0",
    ];
    let (one, two) = one_and_two_threads(&scratch, &args);
    assert_same_results(&one, &two);
    let s = summary(&one);
    let healed = s["healed_beams"].as_u64().unwrap();
    let initial = s["initial_beams"].as_u64().unwrap();
    let beams = s["beams"].as_u64().unwrap();
    let broken = s["broken_beams"].as_u64().unwrap();
    assert!(healed > 100, "only {healed} heals: the test means little");
    assert_eq!(beams, initial + healed);
    let heals = Table::read(&one.join("heals.csv"));
    assert_eq!(heals.rows.len() as u64, healed);
    // The new beams are numbered after the initial ones, in order.
    let index = heals.column("beam");
    assert_eq!(index[0], initial as f64);
    assert_eq!(*index.last().unwrap(), (beams - 1) as f64);
    let d = s["damage"].as_f64().unwrap();
    let d0 = s["damage_initial"].as_f64().unwrap();
    assert!((d - broken as f64 / beams as f64).abs() < 1e-15);
    assert!((d0 - broken as f64 / initial as f64).abs() < 1e-15);
    let series = Table::read(&one.join("timeseries.csv"));
    let last = |name: &str| *series.column(name).last().unwrap();
    assert_eq!(last("healed_beams"), healed as f64);
    assert_eq!(last("beams"), beams as f64);
    assert_eq!(last("damage_initial"), d0);

    // Part C reads such runs: one row per (preset, v0), the splash angles of
    // fragments.csv binned.
    let an = scratch.path("plastic");
    let output = shatter(
        &scratch.0,
        &[
            "analyze",
            "plastic",
            &one.display().to_string(),
            &two.display().to_string(),
            "--powerlaw-replicas",
            "20",
            "--out",
            &an.display().to_string(),
        ],
    );
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let order = Table::read(&an.join("c1_order_parameter.csv"));
    assert_eq!(order.rows.len(), 1);
    assert_eq!(order.column("runs"), [2.0]);
    let splash = Table::read(&an.join("c3_splash_angle.csv"));
    assert_eq!(splash.rows.len(), 18);
    let fragments = Table::read(&one.join("fragments.csv"));
    let moving = fragments
        .column("splash_angle_deg")
        .iter()
        .filter(|a| a.is_finite())
        .count();
    assert_eq!(
        splash.column("count").iter().sum::<f64>(),
        2.0 * moving as f64
    );
    for stem in [
        "c1_order_parameter",
        "c2_mass_distribution",
        "c3_splash_angle",
    ] {
        assert!(an.join(format!("{stem}.png")).is_file(), "{stem}.png");
    }
}

/// A preset sets its values in the resolved config; an explicit key wins.
#[test]
fn presets_set_their_values_and_explicit_keys_override_them() {
    let scratch = Scratch::new("presets");
    let run = scratch.path("run");
    impact(
        &scratch.0,
        &run,
        &[
            "--set",
            "breaking.preset=tension",
            "--set",
            "breaking.strain_threshold=0.05",
            "--set",
            "run.max_time=1e-7",
        ],
    );
    let text = String::from_utf8(read(&run.join("config.toml"))).unwrap();
    let cfg: toml::Table = toml::from_str(&text).unwrap();
    let b = cfg["breaking"].as_table().unwrap();
    assert_eq!(b["preset"].as_str(), Some("tension"));
    assert_eq!(b["rule"].as_str(), Some("plastic"));
    assert_eq!(b["bend_threshold_deg"].as_float(), Some(200.0));
    assert_eq!(b["weibull_bend_scale_deg"].as_float(), Some(200.0));
    assert_eq!(b["healing_time"].as_float(), Some(f64::INFINITY));
    assert_eq!(
        b["strain_threshold"].as_float(),
        Some(0.05),
        "the explicit key wins"
    );
    let healing = scratch.path("healing");
    impact(
        &scratch.0,
        &healing,
        &[
            "--set",
            "breaking.preset=bending-healing",
            "--set",
            "run.max_time=1e-7",
        ],
    );
    let text = String::from_utf8(read(&healing.join("config.toml"))).unwrap();
    let cfg: toml::Table = toml::from_str(&text).unwrap();
    let b = cfg["breaking"].as_table().unwrap();
    assert_eq!(b["healing_time"].as_float(), Some(0.0));
    assert_eq!(b["bend_threshold_deg"].as_float(), Some(1.0));
    assert_eq!(b["strain_threshold"].as_float(), Some(0.02));
    let bad = impact_sets(
        &scratch.0,
        &scratch.path("bad").display().to_string(),
        &["breaking.preset=shear"],
    );
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("breaking.preset") && err.contains("bending-healing"),
        "{err}"
    );
}

/// `shatter config impact` prints TOML that, given back, is the default.
#[test]
fn printed_config_is_the_default() {
    let scratch = Scratch::new("config");
    let output = shatter(&scratch.0, &["config", "impact"]);
    assert_eq!(output.status.code(), Some(0));
    let printed_text = String::from_utf8(output.stdout).expect("UTF-8");
    let mut printed: toml::Table = printed_text.parse().expect("printed config is TOML");
    let printed_file = scratch.path("printed.toml");
    std::fs::write(&printed_file, &printed_text).unwrap();

    // Short runs: the resolved config is written whatever the run does, and
    // the same --set on top of both leaves every other key as it came.
    let short = ["--set", "run.max_time=1e-7"];
    let default = scratch.path("default");
    let given = scratch.path("given");
    impact(&scratch.0, &default, &short);
    let file = printed_file.display().to_string();
    impact(
        &scratch.0,
        &given,
        &[&short[..], &["--config", &file]].concat(),
    );
    assert!(
        read(&default.join("config.toml")) == read(&given.join("config.toml")),
        "the printed config resolves to another config than the default"
    );
    assert_same_results(&default, &given);

    let resolved: toml::Table = String::from_utf8(read(&default.join("config.toml")))
        .unwrap()
        .parse()
        .expect("config.toml is TOML");
    printed["run"]["max_time"] = toml::Value::Float(1e-7);
    assert_eq!(printed, resolved, "printed vs resolved default config");
}

/// A run that blows up fails with exit code 1 and a message that names
/// `run.dt`. The validation refuses such a dt, so the test switches the check
/// off (`run.check_time_step = false`) and takes dt = 2e-7 s, 20× the default.
#[test]
fn unstable_run_exits_1_and_names_run_dt() {
    let scratch = Scratch::new("unstable");
    let out = scratch.path("run").display().to_string();
    let output = impact_sets(
        &scratch.0,
        &out,
        &[
            "run.check_time_step=false",
            "run.dt=2e-7",
            "run.max_time=1e-4",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "stderr {stderr}");
    assert!(
        stderr.starts_with("error: ") && stderr.contains("unstable") && stderr.contains("run.dt"),
        "stderr {stderr}"
    );
}

/// A plate contact as soft as the particles' (the source's E* from the moduli,
/// ≈ 3 GPa) lets the bottom particles sink into the plate: the run records the
/// largest overlap over the radius, warns on the terminal and in the summary,
/// and still finishes (exit 0).
#[test]
fn a_soft_plate_contact_is_reported() {
    let scratch = Scratch::new("soft-plate");
    let run = scratch.path("run");
    let out = run.display().to_string();
    let output = impact_sets(
        &scratch.0,
        &out,
        &[
            "sample.radius=1.5e-3",
            "sample.cache_packings=false",
            "impact.velocity=300",
            "plate.contact_modulus=3e9",
            "run.max_time=1e-5",
            "output.snapshot_interval=0",
        ],
    );
    assert_eq!(output.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("warning") && stderr.contains("plate.contact_modulus"),
        "stderr: {stderr}"
    );
    let s = summary(&run);
    let overlap = s["max_plate_overlap_over_radius"].as_f64().unwrap();
    assert!(overlap > 0.2, "overlap {overlap}");
    let warnings = s["warnings"].as_array().expect("warnings is a list");
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].as_str().unwrap().contains("plate overlap"));
}
