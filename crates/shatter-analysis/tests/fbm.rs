//! docs/experiments.md D1 and D2 on synthetic `shatter fbm` run directories with
//! known answers: avalanche sizes drawn from exact discrete power laws, σ(ε)
//! tables from the exact Weibull bundle.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use approx::assert_relative_eq;
use shatter_analysis::fbm::{
    AvalancheOptions, ELS_EXPONENT, ELS_NEAR_FAILURE_EXPONENT, ExponentOptions, Window,
    fbm_avalanches, fbm_damage, load_fbm_runs, plot_fbm_avalanches, plot_fbm_damage,
    read_avalanches, weibull_damage_at_peak, window_sizes,
};
use shatter_analysis::{save, write_csv};
use shatter_io::rundir::write_json;
use shatter_io::schema::{
    FbmAvalanches, FbmPeak, FbmSummary, SCHEMA_VERSION, Sharing, Summary, Thresholds,
};
use shatter_stats::powerlaw::sample_discrete;
use shatter_stats::rng::replica_stream;

fn scratch(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let k = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fbm-{name}-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The summary of a run of N = `fibers` Weibull fibers (λ = 1, m = `shape`),
/// its peak σ_c and D there.
fn summary(fibers: u64, sharing: Sharing, loading: &str, shape: f64, peak: FbmPeak) -> FbmSummary {
    let mean_field = weibull_damage_at_peak(shape);
    FbmSummary {
        schema_version: SCHEMA_VERSION,
        experiment: FbmSummary::EXPERIMENT.into(),
        fibers,
        sharing,
        loading: loading.into(),
        thresholds: Thresholds::Weibull { scale: 1.0, shape },
        seed: 1,
        avalanches: None,
        sigma_c: peak.sigma_c,
        epsilon_c: Some(peak.epsilon_c),
        damage_at_peak: peak.damage_at_peak,
        mean_field: FbmPeak {
            sigma_c: shape.powf(-1.0 / shape) * (1.0 - mean_field),
            epsilon_c: shape.powf(-1.0 / shape),
            damage_at_peak: mean_field,
        },
    }
}

/// A load-controlled run: avalanches at increasing loads σ ∈ (0, 1), sizes drawn
/// with exponent `alphas[k]` for the k-th stretch `(count, alpha)`, then the
/// final avalanche at σ_c = 1 that breaks what is left.
fn load_run(root: &Path, name: &str, sharing: &str, stretches: &[(usize, f64)]) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let total: usize = stretches.iter().map(|s| s.0).sum();
    let mut sizes = Vec::new();
    for (k, &(count, alpha)) in stretches.iter().enumerate() {
        let mut rng = replica_stream(0xd1, k as u64);
        sizes.extend((0..count).map(|_| sample_discrete(alpha, 1, Some(1_000_000), &mut rng)));
    }
    let broken: u64 = sizes.iter().sum();
    let final_size = 10 * broken;
    let fibers = broken + final_size;
    let mut csv = std::fs::File::create(dir.join("avalanches.csv")).unwrap();
    writeln!(csv, "index,size,load,intact").unwrap();
    let mut intact = fibers;
    for (i, &s) in sizes.iter().enumerate() {
        intact -= s;
        let load = (i + 1) as f64 / (total + 1) as f64;
        writeln!(csv, "{i},{s},{load},{intact}").unwrap();
    }
    writeln!(csv, "{total},{final_size},1.0,0").unwrap();
    let sharing = match sharing {
        "els" => Sharing::Els,
        _ => Sharing::Lls,
    };
    let peak = FbmPeak {
        sigma_c: 1.0,
        epsilon_c: 1.0,
        damage_at_peak: broken as f64 / fibers as f64,
    };
    let mut s = summary(fibers, sharing, "load", 3.0, peak);
    s.avalanches = Some(FbmAvalanches {
        avalanches: total as u64 + 1,
        largest_avalanche: sizes.iter().copied().max().unwrap_or(0),
        final_avalanche: final_size,
        avalanche_exponent: None,
    });
    write_json(&dir.join("summary.json"), &s).unwrap();
    dir
}

/// A strain-controlled Weibull run (λ = 1): σ(ε) = ε e^(−ε^m), D = 1 − e^(−ε^m)
/// on 1001 points of [0, 3]; `damage_at_peak` in summary.json.
fn strain_run(root: &Path, shape: f64, damage_at_peak: f64) -> PathBuf {
    let dir = root.join(format!("strain-m{shape}"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = std::fs::File::create(dir.join("constitutive.csv")).unwrap();
    writeln!(csv, "strain,stress,damage,stress_analytic,damage_analytic").unwrap();
    for i in 0..1001 {
        let e = 3.0 * i as f64 / 1000.0;
        let p = -(-e.powf(shape)).exp_m1();
        let s = e * (1.0 - p);
        writeln!(csv, "{e},{s},{p},{s},{p}").unwrap();
    }
    let epsilon_c = shape.powf(-1.0 / shape);
    let peak = FbmPeak {
        sigma_c: epsilon_c * (-epsilon_c.powf(shape)).exp(),
        epsilon_c,
        damage_at_peak,
    };
    let s = summary(1_000_000, Sharing::Els, "strain", shape, peak);
    write_json(&dir.join("summary.json"), &s).unwrap();
    dir
}

/// Few replicas: the tests run unoptimised.
fn quick() -> AvalancheOptions {
    AvalancheOptions {
        exponent: ExponentOptions {
            bootstrap: shatter_stats::powerlaw::BootstrapOptions {
                replicas: 40,
                ..ExponentOptions::default().bootstrap
            },
            ..ExponentOptions::default()
        },
        ..AvalancheOptions::default()
    }
}

#[test]
fn weibull_damage_at_peak_is_one_minus_exp_of_minus_one_over_m() {
    assert_relative_eq!(
        weibull_damage_at_peak(1.0),
        1.0 - (-1.0f64).exp(),
        max_relative = 1e-15
    );
    // 1 − e^(−1/3)
    assert_relative_eq!(
        weibull_damage_at_peak(3.0),
        0.283_468_689_426_4,
        max_relative = 1e-12
    );
    // large m: D ≈ 1/m, without cancellation
    assert_relative_eq!(weibull_damage_at_peak(1e9), 1e-9, max_relative = 1e-8);
}

#[test]
fn the_final_avalanche_is_left_out_and_the_window_starts_at_f_sigma_c() {
    let root = scratch("window");
    let dir = load_run(&root, "els", "els", &[(90, 2.5), (10, 2.5)]);
    let avalanches = read_avalanches(&dir.join("avalanches.csv")).unwrap();
    assert_eq!(avalanches.len(), 101);
    let (whole, sigma_c) = window_sizes(&avalanches, Window::Whole, 0.9);
    assert_eq!(sigma_c, 1.0);
    assert_eq!(whole.len(), 100);
    // loads (i + 1)/101: the last ten (i = 90..99) are ≥ 0.9
    let (near, _) = window_sizes(&avalanches, Window::NearFailure, 0.9);
    assert_eq!(near.len(), 10);
    assert_eq!(near, whole[90..].to_vec());
}

#[test]
fn the_exponent_of_an_exact_power_law_is_recovered_whole_and_near_failure() {
    let root = scratch("exponent");
    // 4·10⁴ avalanches with exponent 5/2, then 10⁴ with 3/2 at loads ≥ 0.8 σ_c
    load_run(&root, "els", "els", &[(40_000, 2.5), (10_000, 1.5)]);
    let runs = load_fbm_runs(std::slice::from_ref(&root)).unwrap();
    assert_eq!(runs.len(), 1);
    assert_eq!(runs[0].sharing, "els");
    assert_eq!(runs[0].shape, Some(3.0));
    let options = AvalancheOptions {
        near_failure: 0.8,
        ..quick()
    };
    let analysis = fbm_avalanches(&runs, &options).unwrap();
    assert!(analysis.notes.is_empty(), "{:?}", analysis.notes);
    let near = analysis
        .exponents
        .iter()
        .find(|e| e.window == "near_failure")
        .unwrap();
    assert_eq!(near.avalanches, 10_000);
    assert_eq!(near.exact, ELS_NEAR_FAILURE_EXPONENT);
    assert!((near.alpha - 1.5).abs() < 0.03, "alpha = {}", near.alpha);
    assert!(near.ci_low < near.alpha && near.alpha < near.ci_high);
    assert!(near.ci_low < 1.5 + 0.03 && near.ci_high > 1.5 - 0.03);
    assert_eq!(near.replicas, 40);

    // the density of the near-failure window is normalised over its own avalanches
    let mass: f64 = analysis
        .bins
        .iter()
        .filter(|b| b.window == "near_failure")
        .map(|b| b.density * (b.size_hi - b.size_lo))
        .sum();
    assert_relative_eq!(mass, 1.0, max_relative = 1e-12);

    // a pure 5/2 run, whole loading
    let root = scratch("exponent-whole");
    load_run(&root, "els", "els", &[(40_000, 2.5)]);
    let runs = load_fbm_runs(&[root]).unwrap();
    let analysis = fbm_avalanches(&runs, &quick()).unwrap();
    let whole = analysis
        .exponents
        .iter()
        .find(|e| e.window == "whole")
        .unwrap();
    assert_eq!(whole.exact, ELS_EXPONENT);
    assert_eq!(whole.avalanches, 40_000);
    assert!((whole.alpha - 2.5).abs() < 0.05, "alpha = {}", whole.alpha);
    assert!(whole.ci_low < 2.5 + 0.05 && whole.ci_high > 2.5 - 0.05);
    // the final avalanche (10× all the others together) is in no bin
    let largest_bin = analysis.bins.iter().map(|b| b.size_hi).fold(0.0, f64::max);
    assert!(largest_bin < 2.0 * whole.largest as f64);
}

#[test]
fn lls_runs_are_labelled_and_have_no_exact_exponent() {
    let root = scratch("lls");
    load_run(&root, "lls-run", "lls", &[(20_000, 3.5)]);
    let runs = load_fbm_runs(std::slice::from_ref(&root)).unwrap();
    let analysis = fbm_avalanches(&runs, &quick()).unwrap();
    let whole = &analysis.exponents[0];
    assert_eq!(whole.sharing, "lls");
    assert!(whole.exact.is_nan());
    assert!((whole.alpha - 3.5).abs() < 0.2, "alpha = {}", whole.alpha);
    // tables and plots can be written
    let out = root.join("analysis");
    std::fs::create_dir_all(&out).unwrap();
    write_csv(&out.join("d1.csv"), &analysis.exponents).unwrap();
    let [png, svg] = save(&plot_fbm_avalanches(&analysis, 0.999), &out.join("d1")).unwrap();
    assert!(png.is_file() && svg.is_file());
}

#[test]
fn damage_at_the_peak_of_the_exact_weibull_curve_is_one_minus_exp_of_minus_one_over_m() {
    let root = scratch("damage");
    for m in [2.0, 3.0, 5.0, 10.0, 20.0] {
        strain_run(&root, m, weibull_damage_at_peak(m));
    }
    // the exact sample peak of the summary is used
    strain_run(&root, 1.5, 0.5);
    let mut runs = load_fbm_runs(std::slice::from_ref(&root)).unwrap();
    assert!(runs.iter().all(|r| r.damage_at_peak.is_some()));
    // without it (a run built in memory), the peak of the tabulated curve
    for r in runs.iter_mut().filter(|r| r.shape != Some(1.5)) {
        r.damage_at_peak = None;
    }
    let rows = fbm_damage(&runs).unwrap();
    assert_eq!(
        rows.iter().map(|r| r.shape).collect::<Vec<_>>(),
        vec![1.5, 2.0, 3.0, 5.0, 10.0, 20.0]
    );
    assert_eq!(rows[0].damage_from, "summary");
    assert_eq!(rows[0].damage, 0.5);
    for r in &rows[1..] {
        assert_eq!(r.damage_from, "constitutive");
        // the grid peak, refined by the parabola, is within 10⁻³ of the formula
        assert!(
            r.relative_error.abs() < 1e-3,
            "m = {}: D = {}, formula {}",
            r.shape,
            r.damage,
            r.damage_mean_field
        );
        // ε_c = λ m^(−1/m)
        assert_relative_eq!(
            r.strain_grid,
            r.shape.powf(-1.0 / r.shape),
            max_relative = 1e-3
        );
    }
    let [png, svg] = save(&plot_fbm_damage(&rows), &root.join("d2")).unwrap();
    assert!(png.is_file() && svg.is_file());
}

#[test]
fn a_run_of_the_other_loading_is_refused_with_a_reason() {
    let root = scratch("refuse");
    strain_run(&root, 3.0, weibull_damage_at_peak(3.0));
    let runs = load_fbm_runs(&[root]).unwrap();
    let err = fbm_avalanches(&runs, &quick()).unwrap_err().to_string();
    assert!(err.contains("load-controlled"), "{err}");
}
