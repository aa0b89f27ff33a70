//! `shatter bench impact --kernels`: several beam kernels timed in one run,
//! one result line per kernel, and a kernel name that is not one is refused
//! with exit 2; `bench bend --no-reference` times the engine alone, and
//! `bench bend --kernels` its beam kernels in one run
//! (BENCHMARKS.md).

mod common;
use common::{Scratch, shatter};

#[test]
fn bench_impact_times_each_kernel_in_one_run() {
    let dir = Scratch::new("bench-kernels");
    let out = shatter(
        &dir.0,
        &[
            "bench",
            "impact",
            "--radius",
            "2e-3",
            "--threads",
            "1",
            "--steps",
            "40",
            "--warmup",
            "5",
            "--kernels",
            "scalar,auto",
            "--alternate-every",
            "10",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("SHATTER_BENCH"))
        .collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(lines[0].contains("kernel=scalar"), "{}", lines[0]);
    // Each kernel ran half of the 40 steps (switching every 10).
    for line in &lines {
        assert!(line.contains(" steps=20 "), "{line}");
        assert!(line.contains("memory_limit_ns_per_beam_step="), "{line}");
    }
    assert!(stdout.contains("STREAM-like copy"), "{stdout}");
}

#[test]
fn an_unknown_kernel_exits_2() {
    let dir = Scratch::new("bench-bad-kernel");
    let out = shatter(&dir.0, &["bench", "impact", "--kernels", "avx9"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--kernels avx9") && stderr.contains("scalar, avx2 or auto"),
        "{stderr}"
    );
}

#[test]
fn bench_bend_without_the_reference_times_the_engine_alone() {
    let dir = Scratch::new("bench-bend-no-reference");
    let args = |extra: &'static [&'static str]| {
        let mut a = vec![
            "bench",
            "bend",
            "--length-cells",
            "20",
            "--depth-cells",
            "10",
            "--threads",
            "1",
            "--steps",
            "8",
            "--warmup",
            "2",
        ];
        a.extend_from_slice(extra);
        a
    };
    for (extra, with_reference) in [(&[][..], true), (&["--no-reference"][..], false)] {
        let out = shatter(&dir.0, &args(extra));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let line = stdout
            .lines()
            .find(|l| l.starts_with("SHATTER_BENCH bench=bend"))
            .unwrap_or_else(|| panic!("no result line: {stdout}"));
        assert_eq!(
            line.contains("reference_ms_per_step="),
            with_reference,
            "{line}"
        );
        assert_eq!(
            stdout.contains("reference (every overlap clipped"),
            with_reference,
            "{stdout}"
        );
    }
}

#[test]
fn bench_bend_times_each_kernel_in_one_run() {
    let dir = Scratch::new("bench-bend-kernels");
    let out = shatter(
        &dir.0,
        &[
            "bench",
            "bend",
            "--length-cells",
            "20",
            "--depth-cells",
            "10",
            "--threads",
            "1",
            "--steps",
            "40",
            "--warmup",
            "2",
            "--no-reference",
            "--kernels",
            "scalar,auto",
            "--alternate-every",
            "10",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("SHATTER_BENCH bench=bend kernel="))
        .collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(lines[0].contains("kernel=scalar"), "{}", lines[0]);
    // Each kernel ran half of the 40 steps (switching every 10).
    for line in &lines {
        assert!(line.contains(" steps=20 "), "{line}");
        assert!(line.contains("beam_stage_ms_per_step="), "{line}");
    }
}
