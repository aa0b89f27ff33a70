//! End-to-end tests of `shatter sweep` and `shatter collect` on the tiny
//! campaign `campaigns/impact-smoke.toml` (2 velocities × 2 seeds): the
//! collected table has one row per point with its grid values and seed; a
//! sweep killed mid-way resumes without redoing finished points and ends with
//! the same results as an uninterrupted one; bad campaign files and a
//! different campaign in the same directory exit 2 and write nothing; every
//! campaign file under `campaigns/` passes `--dry-run`.

use std::collections::BTreeMap;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

mod common;
use common::{Scratch, shatter};

/// Columns of the collected table that measure the machine, not the physics.
const TIMING_COLUMNS: [&str; 3] = ["build_seconds", "steps_per_second", "wall_seconds"];

fn smoke_campaign() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/impact-smoke.toml")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn assert_success(output: &Output, what: &str) {
    assert_eq!(
        output.status.code(),
        Some(0),
        "{what} failed: stderr {}",
        stderr(output)
    );
}

/// `shatter sweep CAMPAIGN --out OUT EXTRA…`.
fn sweep_output(cwd: &Path, campaign: &Path, out: &Path, extra: &[&str]) -> Output {
    let (campaign, out) = (campaign.display().to_string(), out.display().to_string());
    let mut args = vec!["sweep", &campaign, "--out", &out];
    args.extend_from_slice(extra);
    shatter(cwd, &args)
}

/// `shatter sweep CAMPAIGN --out OUT --quiet EXTRA…`, which must succeed.
fn sweep(cwd: &Path, campaign: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec!["--quiet"];
    args.extend_from_slice(extra);
    assert_success(&sweep_output(cwd, campaign, out, &args), "shatter sweep");
}

/// `shatter collect OUT`, which must succeed; returns the table.
fn collect(cwd: &Path, out: &Path) -> Table {
    let dir = out.display().to_string();
    assert_success(&shatter(cwd, &["collect", &dir]), "shatter collect");
    Table::read(&out.join("collected.csv"))
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The collected table. It holds numbers and single words only, so no field
/// is ever quoted.
#[derive(Debug, PartialEq)]
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let text = String::from_utf8(read(path)).expect("CSV is UTF-8");
        let mut lines = text
            .lines()
            .map(|l| l.split(',').map(String::from).collect());
        let header: Vec<String> = lines.next().expect("a header row");
        let rows: Vec<Vec<String>> = lines.collect();
        for row in &rows {
            assert_eq!(row.len(), header.len(), "ragged row {row:?}");
        }
        Table { header, rows }
    }

    fn column(&self, name: &str) -> Vec<&str> {
        let k = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[k].as_str()).collect()
    }

    /// The table without the columns that change from run to run.
    fn without_timings(&self) -> Table {
        let keep: Vec<usize> = (0..self.header.len())
            .filter(|&k| !TIMING_COLUMNS.contains(&self.header[k].as_str()))
            .collect();
        let pick = |row: &Vec<String>| keep.iter().map(|&k| row[k].clone()).collect();
        Table {
            header: pick(&self.header),
            rows: self.rows.iter().map(pick).collect(),
        }
    }
}

/// The finished point directories (those with a summary.json), by name.
/// A quiet one-job sweep of `campaign` into `out`, started in the background.
fn spawn_sweep(cwd: &Path, campaign: &Path, out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_shatter"))
        .current_dir(cwd)
        .args(["sweep", &campaign.display().to_string()])
        .args([
            "--out",
            &out.display().to_string(),
            "--jobs",
            "1",
            "--quiet",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start a sweep")
}

fn finished_points(campaign_dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(campaign_dir.join("points")) else {
        return Vec::new();
    };
    let mut names: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().join("summary.json").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".partial"))
        .collect();
    names.sort();
    names
}

/// Entries of `points/` that a finished sweep must not leave behind.
fn leftovers(campaign_dir: &Path) -> Vec<String> {
    std::fs::read_dir(campaign_dir.join("points"))
        .expect("points/ exists")
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial"))
        .collect()
}

/// The identity of a file's current version: inode and modification time.
fn version(path: &Path) -> (u64, SystemTime) {
    let meta = std::fs::metadata(path).expect("file exists");
    (meta.ino(), meta.modified().expect("mtime"))
}

#[test]
fn sweep_and_collect_give_one_row_per_point() {
    let scratch = Scratch::new("full");
    let out = scratch.path("smoke");
    sweep(&scratch.0, &smoke_campaign(), &out, &["--jobs", "2"]);
    let table = collect(&scratch.0, &out);

    // The cost estimate of a finished campaign: nothing left to run, and the
    // figures measured on its four points.
    let plan = shatter(
        &scratch.0,
        &[
            "sweep",
            &smoke_campaign().display().to_string(),
            "--dry-run",
            "--out",
            &out.display().to_string(),
        ],
    );
    assert_success(&plan, "shatter sweep --dry-run of a finished campaign");
    let plan = String::from_utf8_lossy(&plan.stdout);
    for needle in [
        "estimated cost: 0.0 CPU hours for the points to run (0.0 h",
        "(median of 4 finished points)",
        "median of 4 finished points",
    ] {
        assert!(plan.contains(needle), "no {needle:?} in {plan}");
    }

    assert_eq!(
        &table.header[..4],
        ["point", "run_dir", "seed", "impact.velocity"]
    );
    let summary_columns = &table.header[4..];
    assert!(
        summary_columns.is_sorted(),
        "summary columns are sorted: {summary_columns:?}"
    );
    for column in ["m_max_over_m_tot", "damage", "broken_beams", "stop_reason"] {
        assert!(
            table.header.iter().any(|h| h == column),
            "no column {column}"
        );
    }
    assert!(
        !table.header.iter().any(|h| h == "citations"),
        "arrays are skipped"
    );
    assert_eq!(table.column("point"), ["0", "1", "2", "3"]);
    assert_eq!(table.column("seed"), ["1", "2", "1", "2"]);
    assert_eq!(
        table.column("impact.velocity"),
        ["300.0", "300.0", "400.0", "400.0"]
    );
    assert_eq!(
        table.column("run_dir"),
        [
            "points/0000_v300_s1",
            "points/0001_v300_s2",
            "points/0002_v400_s1",
            "points/0003_v400_s2"
        ]
    );
    // Each run really used its point's velocity and seed.
    for (run_dir, seed) in table.column("run_dir").iter().zip(table.column("seed")) {
        let summary: serde_json::Value =
            serde_json::from_slice(&read(&out.join(run_dir).join("summary.json"))).unwrap();
        assert_eq!(summary["seed"].to_string(), seed);
        let config = String::from_utf8(read(&out.join(run_dir).join("config.toml"))).unwrap();
        let velocity = if run_dir.contains("_v300_") {
            "300.0"
        } else {
            "400.0"
        };
        assert!(
            config.contains(&format!("velocity = {velocity}")),
            "{run_dir}/config.toml has the wrong velocity"
        );
    }
    assert!(leftovers(&out).is_empty());

    // A second sweep finds everything done and rewrites nothing.
    let summaries: Vec<PathBuf> = finished_points(&out)
        .iter()
        .map(|p| out.join("points").join(p).join("summary.json"))
        .collect();
    assert_eq!(summaries.len(), 4);
    let before: Vec<_> = summaries.iter().map(|p| version(p)).collect();
    sweep(&scratch.0, &smoke_campaign(), &out, &[]);
    let after: Vec<_> = summaries.iter().map(|p| version(p)).collect();
    assert_eq!(before, after, "a finished campaign was run again");

    // Another campaign into the same directory is refused, and nothing changes.
    let manifest = read(&out.join("manifest.json"));
    let other = scratch.path("other.toml");
    let text = String::from_utf8(read(&smoke_campaign())).unwrap();
    std::fs::write(&other, text.replace("[300.0, 400.0]", "[300.0, 500.0]")).unwrap();
    let output = shatter(
        &scratch.0,
        &[
            "sweep",
            &other.display().to_string(),
            "--out",
            &out.display().to_string(),
        ],
    );
    assert_eq!(output.status.code(), Some(2), "stderr {}", stderr(&output));
    for needle in ["holds a different campaign", "use another --out"] {
        assert!(
            stderr(&output).contains(needle),
            "stderr {}",
            stderr(&output)
        );
    }
    assert_eq!(read(&out.join("manifest.json")), manifest);
    assert_eq!(finished_points(&out).len(), 4);
    assert!(!out.join("failed").exists());
}

#[test]
fn a_killed_sweep_resumes_without_redoing_finished_points() {
    let scratch = Scratch::new("resume");
    let reference = scratch.path("reference");
    sweep(&scratch.0, &smoke_campaign(), &reference, &["--jobs", "2"]);
    let expected = collect(&scratch.0, &reference);

    let out = scratch.path("killed");
    let mut child = spawn_sweep(&scratch.0, &smoke_campaign(), &out);
    let deadline = Instant::now() + Duration::from_secs(60);
    while finished_points(&out).is_empty() {
        assert!(
            child.try_wait().expect("poll the sweep").is_none(),
            "the sweep ended before a point finished"
        );
        assert!(Instant::now() < deadline, "no point finished within 60 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().expect("kill the sweep");
    child.wait().expect("reap the sweep");

    let done = finished_points(&out);
    assert!(
        done.len() < 4,
        "the sweep finished before it was killed: {done:?}"
    );
    let versions: BTreeMap<String, _> = done
        .iter()
        .map(|p| {
            let summary = out.join("points").join(p).join("summary.json");
            (p.clone(), version(&summary))
        })
        .collect();

    // The run that was going on when the sweep died may still be running;
    // the new sweep waits for it, then runs its point again.
    sweep(&scratch.0, &smoke_campaign(), &out, &["--jobs", "1"]);
    for (point, before) in &versions {
        let summary = out.join("points").join(point).join("summary.json");
        assert_eq!(&version(&summary), before, "{point} was run again");
    }
    assert!(
        leftovers(&out).is_empty(),
        "left behind: {:?}",
        leftovers(&out)
    );
    assert_eq!(finished_points(&out).len(), 4);
    assert!(!out.join("failed").exists());

    let resumed = collect(&scratch.0, &out);
    assert_eq!(resumed.without_timings(), expected.without_timings());
    for point in finished_points(&reference) {
        let breaks = |dir: &Path| read(&dir.join("points").join(&point).join("breaks.csv"));
        let bytes = breaks(&reference);
        assert!(
            bytes.iter().filter(|&&b| b == b'\n').count() > 1,
            "{point} has no breaks"
        );
        assert_eq!(breaks(&out), bytes, "{point}/breaks.csv differs");
    }
}

/// A campaign file that `shatter sweep` must refuse with exit code 2, naming
/// `needles` (the key, the file and line), without writing anything.
fn assert_refused(scratch: &Scratch, name: &str, text: &str, needles: &[&str]) {
    let file = scratch.path(name);
    std::fs::write(&file, text).unwrap();
    let out = scratch.path(&format!("{name}.out"));
    let output = shatter(
        &scratch.0,
        &[
            "sweep",
            &file.display().to_string(),
            "--out",
            &out.display().to_string(),
        ],
    );
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{name}: stderr {message}");
    for needle in needles {
        assert!(
            message.contains(needle),
            "{name}: no {needle:?} in {message}"
        );
    }
    assert!(!out.exists(), "{name}: {} was written", out.display());
    assert!(!scratch.path("runs").exists(), "{name}: runs/ was written");
}

#[test]
fn bad_campaign_files_exit_2_and_write_nothing() {
    let scratch = Scratch::new("bad");
    let head = "experiment = \"impact\"\nseeds = [1, 2]\n";
    let started = Instant::now();
    assert_refused(
        &scratch,
        "billion.toml",
        "experiment = \"impact\"\nseeds = { first = 1, count = 1000000000 }\n",
        &["billion.toml:2:", "count = 1000000000", "100000 points"],
    );
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "10⁹ seeds took {:?}",
        started.elapsed()
    );
    assert_refused(
        &scratch,
        "same-value.toml",
        &format!("{head}[grid]\n\"impact.velocity\" = [100, 100.0]\n"),
        &["same-value.toml:4:", "impact.velocity", "given twice"],
    );
    assert_refused(
        &scratch,
        "top-level.toml",
        &format!("{head}seed = 3\n[grid]\n\"impact.velocity\" = [100.0]\n"),
        &[
            "top-level.toml:3:",
            "unknown key seed",
            "did you mean seeds?",
        ],
    );
    assert_refused(
        &scratch,
        "grid-key.toml",
        &format!("{head}[grid]\n\"sample.radiu\" = [1e-3, 2e-3]\n"),
        &[
            "grid-key.toml:4:",
            "sample.radiu",
            "did you mean sample.radius?",
        ],
    );
    assert_refused(
        &scratch,
        "set-key.toml",
        &format!("{head}[set]\n\"impact.speed\" = 100.0\n"),
        &["set-key.toml:4:", "unknown key impact.speed"],
    );
    assert_refused(
        &scratch,
        "wrong-type.toml",
        &format!("{head}[grid]\n\"impact.velocity\" = [\n  100.0,\n  \"fast\",\n]\n"),
        &["wrong-type.toml:6:", "impact.velocity", "wrong type"],
    );
    assert_refused(
        &scratch,
        "seeds-type.toml",
        "experiment = \"impact\"\nseeds = \"1\"\n",
        &["seeds-type.toml:2:", "seeds", "wrong type"],
    );
    assert_refused(
        &scratch,
        "empty-grid.toml",
        &format!("{head}[grid]\n\"impact.velocity\" = []\n"),
        &["empty-grid.toml:4:", "impact.velocity", "empty"],
    );
    assert_refused(
        &scratch,
        "not-allowed.toml",
        &format!("{head}[grid]\n\"impact.velocity\" = [100.0, -5.0]\n"),
        &["not-allowed.toml:4:", "impact.velocity", "not allowed"],
    );
    assert_refused(
        &scratch,
        "twice.toml",
        &format!("{head}[set]\n\"impact.velocity\" = 1.0\n[grid]\n\"impact.velocity\" = [2.0]\n"),
        &["twice.toml:6:", "impact.velocity", "given twice"],
    );
    assert_refused(
        &scratch,
        "duplicate.toml",
        &format!("{head}[grid]\n\"impact.velocity\" = [1.0]\n\"impact.velocity\" = [2.0]\n"),
        &["duplicate.toml:5:", "duplicate key"],
    );
    assert_refused(
        &scratch,
        "experiment.toml",
        "experiment = \"explode\"\nseeds = [1]\n",
        &["experiment.toml:1:", "experiment", "\"impact\""],
    );
    assert_refused(
        &scratch,
        "no-base.toml",
        &format!("{head}base = \"missing.toml\"\n"),
        &["no-base.toml:3:", "base", "missing.toml"],
    );
}

#[test]
fn dry_run_lists_the_points_and_writes_nothing() {
    let scratch = Scratch::new("dry");
    std::fs::write(scratch.path("base.toml"), "[sample]\nradius = 1.5e-3\n").unwrap();
    let file = scratch.path("fss.toml");
    std::fs::write(
        &file,
        "experiment = \"impact\"\nname = \"fss\"\nbase = \"base.toml\"\n\
         seeds = { first = 5, count = 2 }\n\
         [grid.breaking]\nweibull_shape = [2.0, 5.0]\n[grid]\n\"impact.velocity\" = [150.0]\n",
    )
    .unwrap();
    let output = shatter(
        &scratch.0,
        &["sweep", &file.display().to_string(), "--dry-run"],
    );
    assert_success(&output, "shatter sweep --dry-run");
    let listing = String::from_utf8_lossy(&output.stdout);
    for line in [
        "runs/campaigns/fss",
        "0000_ws2_v150_s5",
        "0001_ws2_v150_s6",
        "0002_ws5_v150_s5",
        "0003_ws5_v150_s6",
    ] {
        assert!(listing.contains(line), "no {line} in {listing}");
    }
    // 4 points of a 1.5 mm sample (under 100 particles) up to run.max_time
    // (50 000 steps) at the reference 800 ns per particle-step: some CPU
    // seconds, between 1e-4 and 0.1 CPU hours.
    let estimate = listing
        .lines()
        .find_map(|l| l.strip_prefix("estimated cost: "))
        .unwrap_or_else(|| panic!("no estimate in {listing}"));
    let hours: f64 = estimate.split(' ').next().unwrap().parse().unwrap();
    assert!((1e-4..0.1).contains(&hours), "{estimate}");
    assert!(
        listing.contains("reference figure") && listing.contains("an upper bound"),
        "{listing}"
    );
    assert!(!scratch.path("runs").exists(), "--dry-run wrote runs/");
}

#[test]
fn a_failed_point_is_logged_and_the_others_finish() {
    let scratch = Scratch::new("failed");
    let text = String::from_utf8(read(&smoke_campaign())).unwrap();
    // A time step 20 times too large makes the run unstable within a few steps.
    let text = text.replace("seeds = [1, 2]", "seeds = [1]").replace(
        "\"impact.velocity\" = [300.0, 400.0]",
        "\"run.dt\" = [1e-8, 2e-7]\n[set.run]\ncheck_time_step = false",
    );
    let file = scratch.path("unstable.toml");
    std::fs::write(&file, text).unwrap();
    let out = scratch.path("unstable");
    let output = sweep_output(&scratch.0, &file, &out, &["--quiet"]);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "stderr {message}");
    assert!(message.contains("0001_d2e-7_s1 failed"), "stderr {message}");
    assert_eq!(finished_points(&out), ["0000_d1e-8_s1"]);
    assert!(
        leftovers(&out).is_empty(),
        "left behind: {:?}",
        leftovers(&out)
    );
    let log = String::from_utf8(read(&out.join("failed/0001_d2e-7_s1.log"))).unwrap();
    assert!(log.contains("unstable"), "log {log}");

    let dir = out.display().to_string();
    let output = shatter(&scratch.0, &["collect", &dir]);
    assert_success(&output, "shatter collect");
    assert!(stderr(&output).contains("1 of 2 points are not finished"));
    let table = Table::read(&out.join("collected.csv"));
    assert_eq!(table.column("run.dt"), ["1e-8"]);
}

/// Copies a directory tree.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// `collect --export` writes a light copy (table, manifest, each point's
/// summary and fragment history, nothing else); the analyses that
/// need only summaries give the same tables from the exported collected.csv
/// as from the full campaign; B4 refuses the table with exit 2; and the copy,
/// put back as a campaign directory, lets `sweep` resume: nothing is run again.
#[test]
fn an_exported_campaign_analyses_and_resumes_without_the_runs() {
    let scratch = Scratch::new("export");
    let out = scratch.path("smoke");
    sweep(&scratch.0, &smoke_campaign(), &out, &["--jobs", "2"]);
    let light = scratch.path("light");
    let (dir, dest) = (out.display().to_string(), light.display().to_string());
    assert_success(
        &shatter(&scratch.0, &["collect", &dir, "--export", &dest]),
        "shatter collect --export",
    );
    assert_eq!(
        read(&light.join("collected.csv")),
        read(&out.join("collected.csv"))
    );
    assert_eq!(
        read(&light.join("manifest.json")),
        read(&out.join("manifest.json"))
    );
    let points = finished_points(&out);
    assert_eq!(finished_points(&light), points);
    for p in &points {
        let mut files: Vec<String> = std::fs::read_dir(light.join("points").join(p))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        files.sort();
        assert_eq!(files, ["fragment_history.csv", "summary.json"]);
    }

    // B1 and B2 from the table equal those from the run directories
    let table = light.join("collected.csv").display().to_string();
    for (input, name) in [(&dir, "from-runs"), (&table, "from-table")] {
        let an = scratch.path(name).display().to_string();
        assert_success(
            &shatter(
                &scratch.0,
                &["analyze", "order-parameter", input, "--out", &an],
            ),
            "analyze order-parameter",
        );
        assert_success(
            &shatter(&scratch.0, &["analyze", "mean-mass", input, "--out", &an]),
            "analyze mean-mass",
        );
    }
    for file in ["b1_order_parameter.csv", "b2_mean_mass.csv"] {
        let a = String::from_utf8(read(&scratch.path("from-runs").join(file))).unwrap();
        let b = String::from_utf8(read(&scratch.path("from-table").join(file))).unwrap();
        // the source column names the campaign directory in both cases
        assert_eq!(
            a.replace("smoke", "X"),
            b.replace("light", "X"),
            "{file} differs between run directories and the table"
        );
    }
    // the light directory itself (no config.toml: R and v₀ from the summaries)
    let an = scratch.path("from-light-dir").display().to_string();
    assert_success(
        &shatter(
            &scratch.0,
            &["analyze", "order-parameter", &dest, "--out", &an],
        ),
        "analyze order-parameter on the light directory",
    );
    assert_eq!(
        String::from_utf8(read(
            &scratch
                .path("from-light-dir")
                .join("b1_order_parameter.csv")
        ))
        .unwrap(),
        String::from_utf8(read(
            &scratch.path("from-table").join("b1_order_parameter.csv")
        ))
        .unwrap(),
    );
    let refused = shatter(
        &scratch.0,
        &["analyze", "mass-distribution", &table, "--out", &dest],
    );
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    assert!(
        stderr(&refused).contains("fragments.csv"),
        "{}",
        stderr(&refused)
    );

    // resume from the light copy: every point counts as finished
    let resumed = scratch.path("resumed");
    copy_tree(&light, &resumed);
    let before: Vec<_> = points
        .iter()
        .map(|p| version(&resumed.join("points").join(p).join("summary.json")))
        .collect();
    sweep(&scratch.0, &smoke_campaign(), &resumed, &["--jobs", "2"]);
    let after: Vec<_> = points
        .iter()
        .map(|p| version(&resumed.join("points").join(p).join("summary.json")))
        .collect();
    assert_eq!(before, after, "no point was run again");
    assert!(
        !resumed
            .join("points")
            .join(&points[0])
            .join("breaks.csv")
            .exists()
    );
}

/// `collect --export --export-masses --export-extra timeseries.csv` adds each
/// point's fragment masses (fragments.csv cut to fragment, particles, mass)
/// and time series, and B4 and B5 then give the same tables from the light
/// copy as from the campaign.
#[test]
fn exported_fragment_masses_give_the_mass_distributions() {
    let scratch = Scratch::new("export_masses");
    let out = scratch.path("smoke");
    sweep(&scratch.0, &smoke_campaign(), &out, &["--jobs", "2"]);
    let light = scratch.path("light");
    let (dir, dest) = (out.display().to_string(), light.display().to_string());
    assert_success(
        &shatter(
            &scratch.0,
            &[
                "collect",
                &dir,
                "--export",
                &dest,
                "--export-masses",
                "--export-extra",
                "timeseries.csv",
            ],
        ),
        "shatter collect --export --export-masses",
    );
    for p in finished_points(&out) {
        let full =
            String::from_utf8(read(&out.join("points").join(&p).join("fragments.csv"))).unwrap();
        let cut =
            String::from_utf8(read(&light.join("points").join(&p).join("fragments.csv"))).unwrap();
        assert_eq!(
            cut.lines().next(),
            Some("fragment,particles,mass,splash_angle_deg")
        );
        assert_eq!(cut.lines().count(), full.lines().count());
        let header: Vec<&str> = full.lines().next().unwrap().split(',').collect();
        let angle = header
            .iter()
            .position(|h| *h == "splash_angle_deg")
            .unwrap();
        for (a, b) in full.lines().skip(1).zip(cut.lines().skip(1)) {
            let fields: Vec<&str> = a.split(',').collect();
            let kept = [fields[0], fields[1], fields[2], fields[angle]];
            assert_eq!(kept.join(","), b, "{p}");
        }
        assert!(
            light
                .join("points")
                .join(&p)
                .join("timeseries.csv")
                .is_file()
        );
    }
    for (input, name) in [(&dir, "from-runs"), (&dest, "from-light")] {
        let an = scratch.path(name).display().to_string();
        for what in ["mass-distribution", "damage-rate"] {
            assert_success(
                &shatter(
                    &scratch.0,
                    &["analyze", what, input, "--vc", "150", "--out", &an],
                ),
                what,
            );
        }
    }
    let mut compared = 0;
    for entry in std::fs::read_dir(scratch.path("from-runs")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if !name.ends_with(".csv") {
            continue;
        }
        let a = String::from_utf8(read(&scratch.path("from-runs").join(&name))).unwrap();
        let b = String::from_utf8(read(&scratch.path("from-light").join(&name))).unwrap();
        assert_eq!(
            a.replace("smoke", "X"),
            b.replace("light", "X"),
            "{name} differs between the campaign and its light copy"
        );
        compared += 1;
    }
    assert!(compared >= 2, "only {compared} tables compared");

    // A campaign resumed from a thinned light copy and exported back into it
    // leaves the copy as it was: its time series are not thinned again.
    let thinned = scratch.path("thinned");
    let thinned_dest = thinned.display().to_string();
    let export_thinned = |from: &str| {
        assert_success(
            &shatter(
                &scratch.0,
                &[
                    "collect",
                    from,
                    "--export",
                    &thinned_dest,
                    "--export-extra",
                    "timeseries.csv",
                    "--export-timeseries-every",
                    "3",
                ],
            ),
            "shatter collect --export-timeseries-every 3",
        )
    };
    export_thinned(&dir);
    let series = |root: &std::path::Path| -> Vec<Vec<u8>> {
        finished_points(&out)
            .iter()
            .map(|p| read(&root.join("points").join(p).join("timeseries.csv")))
            .collect()
    };
    let once = series(&thinned);
    assert!(
        once.iter()
            .zip(series(&out))
            .all(|(a, b)| a.len() < b.len())
    );
    let resumed = scratch.path("resumed-thinned");
    copy_tree(&thinned, &resumed);
    export_thinned(&resumed.display().to_string());
    assert_eq!(series(&thinned), once, "the light copy was thinned again");
}

/// SIGTERM to a sweep (what Slurm sends before a time limit, with
/// `--signal=B:TERM`) reaches its running point, which writes a checkpoint
/// and stops; the next sweep resumes the point from it, and the point's
/// tables are the bytes of a run that was never interrupted.
#[test]
fn a_terminated_sweep_resumes_its_point_from_the_checkpoint() {
    let scratch = Scratch::new("sigterm-sweep");
    let sets = common::and(common::SMALL_BEND, "output.snapshot_interval=0");
    let campaign = scratch.path("bend-term.toml");
    let mut text = String::from("experiment = \"bend\"\nseeds = [7]\n\n[set]\n");
    for s in &sets {
        let (key, value) = s.split_once('=').unwrap();
        text.push_str(&format!("\"{key}\" = {value}\n"));
    }
    std::fs::write(&campaign, text).unwrap();
    let direct = scratch.path("direct");
    let mut args = vec!["bend", "--quiet", "--threads", "1", "--seed", "7"];
    let out = direct.display().to_string();
    args.extend(["--out", &out]);
    for s in &sets {
        args.extend(["--set", s]);
    }
    assert_success(&shatter(&scratch.0, &args), "shatter bend");

    let root = scratch.path("campaign");
    let mut child = spawn_sweep(&scratch.0, &campaign, &root);
    // wait until the point's time loop has written a few rows
    let partial = || {
        std::fs::read_dir(root.join("points")).ok().and_then(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.path())
                .find(|p| p.extension().is_some_and(|x| x == "partial"))
        })
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let rows = partial()
            .and_then(|p| std::fs::read(p.join("timeseries.csv")).ok())
            .map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count());
        if rows > 20 {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended first");
        assert!(
            Instant::now() < deadline,
            "the point did not start within 60 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // SAFETY: kill(2) on the pid of a child not yet reaped.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGTERM);
    }
    child.wait().expect("reap the sweep");
    let kept = partial().expect("the interrupted point is kept for resuming");
    assert!(
        kept.join("checkpoint.bin").is_file(),
        "no checkpoint in {}",
        kept.display()
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&kept.join("summary.json"))).unwrap();
    assert_eq!(summary["stop_reason"], "interrupted");
    assert!(finished_points(&root).is_empty());

    sweep(&scratch.0, &campaign, &root, &["--jobs", "1"]);
    let done = finished_points(&root);
    assert_eq!(done.len(), 1, "{done:?}");
    assert!(
        leftovers(&root).is_empty(),
        "left behind: {:?}",
        leftovers(&root)
    );
    let point = root.join("points").join(&done[0]);
    for table in ["breaks.csv", "timeseries.csv", "interface.csv"] {
        assert!(
            read(&point.join(table)) == read(&direct.join(table)),
            "{table} of the resumed point differs from the direct run"
        );
    }
}

/// Every campaign file the repository ships is one `shatter sweep` accepts:
/// its keys, values and grid check out (`--dry-run`, which builds and checks
/// every point's config and writes nothing). A file that a config change left
/// behind fails here, not on a user's cluster.
#[test]
fn every_shipped_campaign_file_checks_out() {
    let scratch = Scratch::new("shipped");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 20,
        "{} campaign files in {}",
        files.len(),
        dir.display()
    );
    for file in &files {
        let out = scratch.path("out");
        let output = sweep_output(&scratch.0, file, &out, &["--dry-run"]);
        assert_success(
            &output,
            &format!("shatter sweep {} --dry-run", file.display()),
        );
        let listing = String::from_utf8_lossy(&output.stdout);
        assert!(
            listing.contains("estimated cost: "),
            "{}: {listing}",
            file.display()
        );
        assert!(
            !out.exists(),
            "--dry-run of {} wrote {}",
            file.display(),
            out.display()
        );
    }
}
