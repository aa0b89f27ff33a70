//! docs/experiments.md, Validation *Analysis*: "Power-law MLE recovers a known exponent from
//! synthetic samples (continuous and discrete, with and without an exponential
//! cutoff) within its confidence interval in ≥ 90% of repetitions".
//!
//! Every test uses fixed seeds, so the coverages quoted beside the assertions are
//! exactly what the test observes. For a nominal 95% interval and R repetitions the
//! binomial standard deviation of the coverage is √(0.95·0.05/R) (1.5% for R = 200,
//! 3.1% for R = 50), so 90% is ≥ 1.6σ below nominal even for R = 50.

use rand_core::RngCore;
use shatter_stats::powerlaw::{
    BootstrapOptions, CiMethod, PowerLawOptions, XMin, bootstrap_continuous, bootstrap_discrete,
    fit_continuous, fit_discrete, goodness_of_fit_continuous, goodness_of_fit_discrete,
    sample_continuous, sample_discrete,
};
use shatter_stats::rng::{replica_stream, uniform_open0};

const ALPHA: f64 = 2.5;
const N: usize = 2000;

fn continuous_samples(seed: u64, rep: u64, n: usize) -> Vec<f64> {
    let mut rng = replica_stream(seed, rep);
    (0..n)
        .map(|_| sample_continuous(ALPHA, 1.0, None, &mut rng))
        .collect()
}

fn discrete_samples(seed: u64, rep: u64, n: usize, x_min: u64) -> Vec<u64> {
    let mut rng = replica_stream(seed, rep);
    (0..n)
        .map(|_| sample_discrete(ALPHA, x_min, None, &mut rng))
        .collect()
}

/// p(x) ∝ x^(−α) e^(−x/x_c) for x ≥ x_min by rejection from the pure power law
/// (acceptance e^(−(x−x_min)/x_c)).
fn cutoff_sample(rng: &mut impl RngCore, x_c: f64) -> f64 {
    loop {
        let x = sample_continuous(ALPHA, 1.0, None, rng);
        if uniform_open0(rng) <= (-(x - 1.0) / x_c).exp() {
            return x;
        }
    }
}

fn discrete_cutoff_sample(rng: &mut impl RngCore, x_c: f64) -> u64 {
    loop {
        let x = sample_discrete(ALPHA, 1, None, rng);
        if uniform_open0(rng) <= (-((x - 1) as f64) / x_c).exp() {
            return x;
        }
    }
}

fn coverage(hits: usize, reps: usize) -> f64 {
    hits as f64 / reps as f64
}

#[test]
fn continuous_fixed_xmin_recovers_alpha_and_sigma() {
    // Observed: coverage of α̂ ± 1.96σ = 0.940 over 200 repetitions (seed 11);
    // mean α̂ 2.5004, spread 0.0351 vs mean reported σ = (α−1)/√n 0.0335.
    let reps = 200;
    let opts = PowerLawOptions {
        x_min: XMin::Fixed(1.0),
        ..Default::default()
    };
    let mut hits = 0;
    let mut alphas = Vec::new();
    let mut sigma = 0.0;
    for r in 0..reps {
        let f = fit_continuous(&continuous_samples(11, r, N), &opts).unwrap();
        assert_eq!(f.n_tail, N);
        if f.ci.0 <= ALPHA && ALPHA <= f.ci.1 {
            hits += 1;
        }
        alphas.push(f.alpha);
        sigma += f.alpha_err / reps as f64;
    }
    let mean = alphas.iter().sum::<f64>() / reps as f64;
    let sd = (alphas.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (reps as f64 - 1.0)).sqrt();
    eprintln!(
        "continuous fixed x_min: coverage {:.3}, mean α̂ {mean:.4}, sd {sd:.4}, mean σ {sigma:.4}",
        coverage(hits, reps as usize)
    );
    assert!(coverage(hits, reps as usize) >= 0.90);
    // bias of the MLE is O(1/n) (CSN eq. 3.1 discussion): ≪ σ/√reps here
    assert!((mean - ALPHA).abs() < 3.0 * sd / (reps as f64).sqrt());
    assert!((sd / sigma - 1.0).abs() < 0.15, "sd {sd} vs σ {sigma}");
}

#[test]
fn continuous_scan_bootstrap_ci_covers() {
    // x_min selected by KS on every sample and every bootstrap resample (30 candidates),
    // 100 resamples per repetition. Observed: bootstrap-percentile coverage 0.960 over 50 repetitions.
    let reps = 50;
    let opts = PowerLawOptions {
        x_min: XMin::ScanAmong(30),
        min_tail: 100,
        ..Default::default()
    };
    let mut hits = 0;
    for r in 0..reps {
        let boot = BootstrapOptions {
            replicas: 100,
            confidence: 0.95,
            seed: 1000 + r,
        };
        let f = bootstrap_continuous(&continuous_samples(12, r, N), &opts, &boot).unwrap();
        assert!(matches!(f.ci_method, CiMethod::Bootstrap { failed: 0, .. }));
        if f.ci.0 <= ALPHA && ALPHA <= f.ci.1 {
            hits += 1;
        }
    }
    eprintln!(
        "continuous KS-scan + bootstrap: coverage {:.3}",
        coverage(hits, reps as usize)
    );
    assert!(coverage(hits, reps as usize) >= 0.90);
}

#[test]
fn discrete_fixed_xmin_recovers_alpha() {
    // x_min = 1, where the continuous approximation (CSN eq. 3.7) is worst.
    // Observed: coverage 0.960 over 200 repetitions.
    let reps = 200;
    let opts = PowerLawOptions {
        x_min: XMin::Fixed(1.0),
        ..Default::default()
    };
    let mut hits = 0;
    for r in 0..reps {
        let f = fit_discrete(&discrete_samples(21, r, N, 1), &opts).unwrap();
        if f.ci.0 <= ALPHA && ALPHA <= f.ci.1 {
            hits += 1;
        }
    }
    eprintln!(
        "discrete fixed x_min: coverage {:.3}",
        coverage(hits, reps as usize)
    );
    assert!(coverage(hits, reps as usize) >= 0.90);
}

#[test]
fn discrete_scan_bootstrap_ci_covers() {
    // x_min_true = 3, KS scan over integer candidates leaving ≥ 100 samples,
    // 100 resamples. Observed: coverage 0.925 over 40 repetitions.
    let reps = 40;
    let opts = PowerLawOptions {
        x_min: XMin::ScanAmong(10),
        min_tail: 100,
        ..Default::default()
    };
    let mut hits = 0;
    for r in 0..reps {
        let boot = BootstrapOptions {
            replicas: 100,
            confidence: 0.95,
            seed: 2000 + r,
        };
        let f = bootstrap_discrete(&discrete_samples(22, r, N, 3), &opts, &boot).unwrap();
        assert!(f.x_min >= 3.0);
        if f.ci.0 <= ALPHA && ALPHA <= f.ci.1 {
            hits += 1;
        }
    }
    eprintln!(
        "discrete KS-scan + bootstrap: coverage {:.3}",
        coverage(hits, reps as usize)
    );
    assert!(coverage(hits, reps as usize) >= 0.90);
}

#[test]
fn continuous_with_cutoff_truncated_fit_covers() {
    // p(x) ∝ x^(−2.5) e^(−x/1000), fitted as a power law truncated to [1, 50]
    // (the tail below the cutoff; the bias from e^(−x/x_c) is ~⟨x⟩/x_c ≈ 0.003 ≪ σ ≈ 0.034).
    // Observed: coverage 0.970 over 200 repetitions.
    let reps = 200;
    let opts = PowerLawOptions {
        x_min: XMin::Fixed(1.0),
        x_max: Some(50.0),
        ..Default::default()
    };
    let mut hits = 0;
    for r in 0..reps {
        let mut rng = replica_stream(31, r);
        let x: Vec<f64> = (0..N).map(|_| cutoff_sample(&mut rng, 1000.0)).collect();
        let f = fit_continuous(&x, &opts).unwrap();
        assert!(f.n_tail < N);
        if f.ci.0 <= ALPHA && ALPHA <= f.ci.1 {
            hits += 1;
        }
    }
    eprintln!(
        "continuous with cutoff (truncated fit): coverage {:.3}",
        coverage(hits, reps as usize)
    );
    assert!(coverage(hits, reps as usize) >= 0.90);
}

#[test]
fn discrete_with_cutoff_truncated_fit_covers() {
    // discrete p(x) ∝ x^(−2.5) e^(−x/1000), x ≥ 1, fitted as truncated to [1, 50].
    // Observed: coverage 0.940 over 200 repetitions.
    let reps = 200;
    let opts = PowerLawOptions {
        x_min: XMin::Fixed(1.0),
        x_max: Some(50.0),
        ..Default::default()
    };
    let mut hits = 0;
    for r in 0..reps {
        let mut rng = replica_stream(32, r);
        let x: Vec<u64> = (0..N)
            .map(|_| discrete_cutoff_sample(&mut rng, 1000.0))
            .collect();
        let f = fit_discrete(&x, &opts).unwrap();
        if f.ci.0 <= ALPHA && ALPHA <= f.ci.1 {
            hits += 1;
        }
    }
    eprintln!(
        "discrete with cutoff (truncated fit): coverage {:.3}",
        coverage(hits, reps as usize)
    );
    assert!(coverage(hits, reps as usize) >= 0.90);
}

#[test]
fn cutoff_biases_untruncated_fit() {
    // The untruncated MLE over [1, ∞) of data with a strong cutoff (x_c = 20) is
    // biased upward: this is why the truncated fit exists.
    let mut rng = replica_stream(33, 0);
    let x: Vec<f64> = (0..20_000).map(|_| cutoff_sample(&mut rng, 20.0)).collect();
    let plain = fit_continuous(
        &x,
        &PowerLawOptions {
            x_min: XMin::Fixed(1.0),
            ..Default::default()
        },
    )
    .unwrap();
    let trunc = fit_continuous(
        &x,
        &PowerLawOptions {
            x_min: XMin::Fixed(1.0),
            x_max: Some(2.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(plain.alpha - ALPHA > 5.0 * plain.alpha_err, "{plain:?}");
    assert!(
        (trunc.alpha - ALPHA).abs() < 3.0 * trunc.alpha_err + 0.05,
        "{trunc:?}"
    );
}

#[test]
fn xmin_selection_finds_the_start_of_the_power_law() {
    // body: 30% uniform on [0.1, 5), tail: 70% power law from x_min = 5
    let mut rng = replica_stream(41, 0);
    let x: Vec<f64> = (0..5000)
        .map(|_| {
            if uniform_open0(&mut rng) < 0.3 {
                0.1 + 4.9 * uniform_open0(&mut rng)
            } else {
                5.0 * sample_continuous(ALPHA, 1.0, None, &mut rng)
            }
        })
        .collect();
    let f = fit_continuous(&x, &PowerLawOptions::default()).unwrap();
    assert!(f.x_min > 4.0 && f.x_min < 8.0, "{f:?}");
    assert!((f.alpha - ALPHA).abs() < 3.0 * f.alpha_err, "{f:?}");
}

#[test]
fn bootstrap_and_goodness_of_fit_do_not_depend_on_thread_count() {
    let x = continuous_samples(51, 0, 1000);
    let d = discrete_samples(52, 0, 1000, 2);
    let opts = PowerLawOptions {
        x_min: XMin::ScanAmong(20),
        ..Default::default()
    };
    let boot = BootstrapOptions {
        replicas: 40,
        confidence: 0.9,
        seed: 7,
    };
    let run = || {
        let bc = bootstrap_continuous(&x, &opts, &boot).unwrap();
        let bd = bootstrap_discrete(&d, &opts, &boot).unwrap();
        let gc = goodness_of_fit_continuous(&x, &bc, &opts, 30, 9).unwrap();
        let gd = goodness_of_fit_discrete(&d, &bd, &opts, 30, 9).unwrap();
        (bc, bd, gc, gd)
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(run);
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(run);
    assert_eq!(one, three);
}

#[test]
fn goodness_of_fit_accepts_power_law_and_rejects_exponential() {
    let opts = PowerLawOptions {
        x_min: XMin::ScanAmong(40),
        min_tail: 50,
        ..Default::default()
    };
    let x = continuous_samples(61, 0, 2000);
    let f = fit_continuous(&x, &opts).unwrap();
    // observed p-values: 0.975 (power law), 0.005 (exponential), 0.35 (discrete power law)
    let g = goodness_of_fit_continuous(&x, &f, &opts, 200, 1).unwrap();
    eprintln!("GOF power law: p = {}", g.p_value);
    assert!(g.p_value > 0.1, "{g:?}");
    // exponential data: CSN's rule rejects the power law (p ≤ 0.1)
    let mut rng = replica_stream(62, 0);
    let e: Vec<f64> = (0..2000)
        .map(|_| 1.0 - 10.0 * uniform_open0(&mut rng).ln())
        .collect();
    let fe = fit_continuous(&e, &opts).unwrap();
    let ge = goodness_of_fit_continuous(&e, &fe, &opts, 200, 2).unwrap();
    eprintln!("GOF exponential: p = {}", ge.p_value);
    assert!(ge.p_value <= 0.1, "{ge:?}");
    // discrete power law
    let d = discrete_samples(63, 0, 2000, 1);
    let fd = fit_discrete(&d, &opts).unwrap();
    let gd = goodness_of_fit_discrete(&d, &fd, &opts, 100, 3).unwrap();
    eprintln!("GOF discrete power law: p = {}", gd.p_value);
    assert!(gd.p_value > 0.1, "{gd:?}");
}

#[test]
fn bad_input_is_refused_with_the_reason() {
    assert!(fit_continuous(&[1.0, -2.0, 3.0], &PowerLawOptions::default()).is_err());
    assert!(fit_discrete(&[1, 0, 3], &PowerLawOptions::default()).is_err());
    let e = fit_discrete(
        &[1, 2, 3],
        &PowerLawOptions {
            x_min: XMin::Fixed(1.5),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("x_min"));
    assert!(fit_continuous(&[1.0, 2.0, 3.0], &PowerLawOptions::default()).is_err());
}
