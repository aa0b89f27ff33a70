//! End-to-end tests of `shatter bend`: the run directory has its files, the
//! break events do not depend on the thread count (byte-identical
//! `breaks.csv`), and `shatter config bend` prints the defaults.

use std::path::Path;

mod common;
use common::{Scratch, shatter};

/// A small bar, loaded fast, cut short after the crack has started.
const SMALL: &[&str] = &[
    "--set",
    "bar.length_cells=24",
    "--set",
    "bar.depth_cells=12",
    "--set",
    "plates.side_cells=4",
    "--set",
    "plates.support_inset_cells=3",
    "--set",
    "plates.velocity=2.0",
    "--set",
    "run.max_time=3.2e-4",
];

fn bend(cwd: &Path, out: &Path, threads: &str) {
    let out = out.display().to_string();
    let mut all = vec!["bend", "--quiet", "--out", &out, "--threads", threads];
    all.extend_from_slice(SMALL);
    let output = shatter(cwd, &all);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter {all:?} failed: stderr {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn breaks_do_not_depend_on_the_thread_count() {
    let scratch = Scratch::new("threads");
    let (one, two) = (scratch.path("one"), scratch.path("two"));
    bend(&scratch.0, &one, "1");
    bend(&scratch.0, &two, "2");
    for name in ["breaks.csv", "timeseries.csv"] {
        let a = std::fs::read(one.join(name)).unwrap();
        let b = std::fs::read(two.join(name)).unwrap();
        assert!(a == b, "{name} differs between 1 and 2 threads");
    }
    let breaks = std::fs::read_to_string(one.join("breaks.csv")).unwrap();
    assert!(breaks.lines().count() > 1, "the run should see breaks");
    assert!(breaks.lines().next().unwrap().ends_with(",y_interface"));
    for file in [
        "config.toml",
        "summary.json",
        "interface.csv",
        "vtk/polygons.pvd",
        "vtk/beams.pvd",
        "vtk/polygons_000000.vtu",
    ] {
        assert!(one.join(file).is_file(), "{file} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("summary.json")).unwrap()).unwrap();
    assert!(summary["peak_force"].as_f64().unwrap() > 0.0);
    assert!(summary["bursts"].as_u64().unwrap() >= 1);
}

#[test]
fn config_bend_prints_the_defaults() {
    let scratch = Scratch::new("config");
    let output = shatter(&scratch.0, &["config", "bend"]);
    assert_eq!(output.status.code(), Some(0));
    let text = String::from_utf8(output.stdout).unwrap();
    assert_eq!(text, shatter_2d_default());
}

fn shatter_2d_default() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shatter-2d/src/bend_default.toml"
    ))
    .unwrap()
}

/// The source keeps the plate overlap below 20 % of the mean polygon area:
/// a run past it says so on the terminal and in `summary.json`, with the key
/// to change; a run within it has no warning.
#[test]
fn a_plate_overlap_past_the_limit_warns() {
    let scratch = Scratch::new("overlap");
    let summary = |dir: &str, extra: &[&str]| {
        let out = scratch.path(dir).display().to_string();
        let mut all = vec!["bend", "--quiet", "--out", &out, "--threads", "1"];
        all.extend_from_slice(SMALL);
        all.extend_from_slice(extra);
        let output = shatter(&scratch.0, &all);
        assert_eq!(output.status.code(), Some(0), "shatter {all:?} failed");
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(scratch.path(dir).join("summary.json")).unwrap(),
        )
        .unwrap();
        (s, String::from_utf8_lossy(&output.stderr).into_owned())
    };
    let (stiff, stderr) = summary("stiff", &[]);
    let ratio = stiff["max_plate_overlap_over_mean_area"].as_f64().unwrap();
    assert!(ratio > 0.0 && ratio <= 0.2, "{ratio}");
    assert_eq!(stiff["warnings"], serde_json::json!([]), "{stiff}");
    assert!(!stderr.contains("warning"), "{stderr}");
    // plates 300 times softer than the default 3e10 Pa sink into the bar
    let (soft, stderr) = summary("soft", &["--set", "plates.youngs_modulus=1e8"]);
    let ratio = soft["max_plate_overlap_over_mean_area"].as_f64().unwrap();
    assert!(ratio > 0.2, "{ratio}");
    let warnings = soft["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{soft}");
    let w = warnings[0].as_str().unwrap();
    assert!(
        w.contains("plate overlap") && w.contains("plates.youngs_modulus"),
        "{w}"
    );
    assert!(stderr.contains(&format!("warning: {w}")), "{stderr}");
}
