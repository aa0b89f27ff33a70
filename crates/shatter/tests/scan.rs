//! End-to-end tests of `shatter scan` (docs/experiments.md C4): a synthetic
//! picture drawn by `shatter scan --synthetic` is scanned into its tables,
//! summary and plots with every fragment found, its areas by coverage and,
//! with `--area pixels`, by pixel count; bad input exits 2, names the file
//! and creates no output directory, even after good images.

use std::path::Path;

mod common;
use common::{Scratch, shatter};

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// `shatter ARGS…`, which must succeed; returns its stdout.
fn ok(cwd: &Path, args: &[&str]) -> String {
    let output = shatter(cwd, args);
    assert_eq!(
        output.status.code(),
        Some(0),
        "shatter {args:?} failed: stderr {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("stdout is UTF-8")
}

#[test]
fn a_synthetic_picture_is_scanned_into_tables_summary_and_plots() {
    let scratch = Scratch::new("scan-synthetic");
    let picture = scratch.path("picture.tif");
    let picture_arg = picture.display().to_string();
    ok(
        &scratch.0,
        &[
            "scan",
            "--synthetic",
            &picture_arg,
            "--seed",
            "4",
            "--fragments",
            "120",
            "--size",
            "400,300",
        ],
    );
    let truth = read(&scratch.path("picture.csv"));
    let drawn = truth.lines().count() - 1;
    assert!(drawn > 100, "{drawn} fragments drawn");

    let out = scratch.path("scan");
    let out_arg = out.display().to_string();
    let stdout = ok(
        &scratch.0,
        &[
            "scan",
            &picture_arg,
            "--mm-per-pixel",
            "0.5",
            "--out",
            &out_arg,
        ],
    );
    assert!(stdout.contains("tau = "), "{stdout}");

    let fragments = read(&out.join("fragments.csv"));
    let mut lines = fragments.lines();
    assert_eq!(
        lines.next(),
        Some(
            "image,fragment,pixels,area_px,area_mm2,mass,centroid_x_px,centroid_y_px,shape,\
             touches_border"
        )
    );
    assert_eq!(lines.count(), drawn, "every drawn fragment is found");
    // the default area is the coverage area: area_mm2 = area_px x 0.5^2
    let rows = |text: &str| -> Vec<(f64, f64, f64)> {
        text.lines()
            .skip(1)
            .map(|line| {
                let cells: Vec<f64> = line
                    .split(',')
                    .skip(2)
                    .take(3)
                    .map(|c| c.parse().unwrap())
                    .collect();
                (cells[0], cells[1], cells[2])
            })
            .collect()
    };
    for (pixels, area_px, area_mm2) in rows(&fragments) {
        assert!(
            (area_mm2 - 0.25 * area_px).abs() < 1e-9 * area_mm2,
            "{area_mm2} {area_px}"
        );
        assert!(
            (area_px / pixels - 1.0).abs() < 0.5,
            "{area_px} px^2 of {pixels} pixels"
        );
    }

    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).expect("summary.json is JSON");
    assert_eq!(summary["fragments"], drawn);
    assert_eq!(summary["threshold"], 0.5);
    assert_eq!(summary["mm_per_pixel"], 0.5);
    assert_eq!(summary["connectivity"], 8);
    assert_eq!(summary["area"], "coverage");
    let background = summary["images"][0]["background_level"].as_f64().unwrap();
    assert!(
        (background - 0.1).abs() < 0.01,
        "background level {background}"
    );
    assert_eq!(summary["images"][0]["image"], picture_arg);
    assert_eq!(summary["mass_exponent"]["determined"], true);
    for file in [
        "mass_distribution.csv",
        "mass_exponent.csv",
        "mass_distribution.png",
        "mass_distribution.svg",
    ] {
        assert!(out.join(file).is_file(), "{file} written");
    }

    // --area pixels: area_mm2 = pixels x 0.5^2, the same clusters
    let by_count = scratch.path("scan-pixels");
    let by_count_arg = by_count.display().to_string();
    ok(
        &scratch.0,
        &[
            "scan",
            &picture_arg,
            "--mm-per-pixel",
            "0.5",
            "--area",
            "pixels",
            "--out",
            &by_count_arg,
        ],
    );
    let counted = rows(&read(&by_count.join("fragments.csv")));
    assert_eq!(counted.len(), drawn);
    for ((pixels, area_px, area_mm2), coverage) in counted.iter().zip(rows(&fragments)) {
        assert_eq!(area_mm2, &(0.25 * pixels));
        assert_eq!((*pixels, *area_px), (coverage.0, coverage.1));
    }
    let summary: serde_json::Value =
        serde_json::from_str(&read(&by_count.join("summary.json"))).expect("summary.json is JSON");
    assert_eq!(summary["area"], "pixels");
}

#[test]
fn bad_input_exits_2_names_the_file_and_creates_nothing() {
    let scratch = Scratch::new("scan-bad");
    let good = scratch.path("good.png");
    let black = scratch.path("black.png");
    let good_arg = good.display().to_string();
    let black_arg = black.display().to_string();
    ok(
        &scratch.0,
        &[
            "scan",
            "--synthetic",
            &good_arg,
            "--size",
            "200,200",
            "--fragments",
            "20",
        ],
    );
    // the noisy background alone: all dark
    ok(
        &scratch.0,
        &[
            "scan",
            "--synthetic",
            &black_arg,
            "--size",
            "64,64",
            "--fragments",
            "0",
        ],
    );
    std::fs::write(scratch.path("empty.png"), b"").unwrap();
    std::fs::write(scratch.path("notes.png"), "not pixels\n").unwrap();

    let cases: &[(&[&str], &[&str])] = &[
        (&["missing.png"], &["missing.png", "cannot read the image"]),
        (&["empty.png"], &["empty.png", "empty file"]),
        (&["notes.png"], &["notes.png", "not a PNG or TIFF image"]),
        (&[&good_arg, &black_arg], &["black.png", "no fragments"]),
        (
            &[&good_arg, "--threshold", "1.5"],
            &["--threshold 1.5 is not allowed", "between 0 and 1"],
        ),
        (
            &[&good_arg, "--threshold", "0"],
            &["--threshold 0 is not allowed"],
        ),
        (
            &[&good_arg, "--mm-per-pixel", "0"],
            &["--mm-per-pixel 0 is not allowed"],
        ),
        (&[&good_arg, "--seed", "3"], &["--synthetic"]),
        (
            &[&good_arg, "--area", "weight"],
            &["--area", "coverage", "pixels"],
        ),
    ];
    for (args, stderr_has) in cases {
        let out = scratch.path("out");
        let out_arg = out.display().to_string();
        let mut all = vec!["scan"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", &out_arg]);
        let output = shatter(&scratch.0, &all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        for s in *stderr_has {
            assert!(stderr.contains(s), "{args:?}: stderr lacks {s:?}: {stderr}");
        }
        assert!(!out.exists(), "{args:?}: the output directory was created");
    }
}
