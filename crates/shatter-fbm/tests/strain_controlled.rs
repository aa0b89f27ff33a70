//! Strain-controlled loading: the peak of σ(ε) against the mean-field results
//! (docs/model.md §5; docs/experiments.md D2).

use shatter_fbm::strain::{
    analytic_curve, analytic_peak, analytic_stress, sample_curve, sample_peak, strain_grid,
};
use shatter_fbm::{Thresholds, sort_thresholds};

fn sorted_sample(thresholds: Thresholds, n: usize, seed: u64) -> Vec<f64> {
    let mut x = thresholds.sample_seeded(n, seed);
    sort_thresholds(&mut x);
    x
}

#[test]
fn damage_at_the_peak_is_one_minus_exp_of_minus_one_over_m() {
    // D(m) = P(ε_c) = 1 − e^(−1/m) at ε_c = λ m^(−1/m) (docs/model.md §5), from the
    // exact maximum of the sample's σ(ε), within 2%. The peak is flat, so its
    // position in one bundle of 10⁶ fibers wanders by ~N^(−1/3) (≈ 2% in D):
    // average D over 8 bundles.
    const SEEDS: u64 = 8;
    for m in [2.0, 3.0, 5.0, 10.0, 20.0] {
        let thresholds = Thresholds::weibull(1.0, m).unwrap();
        let damages: Vec<f64> = (0..SEEDS)
            .map(|seed| sample_peak(&sorted_sample(thresholds, 1_000_000, seed)).damage)
            .collect();
        let mean = damages.iter().sum::<f64>() / SEEDS as f64;
        let spread = (damages.iter().map(|d| (d - mean).powi(2)).sum::<f64>()
            / (SEEDS * (SEEDS - 1)) as f64)
            .sqrt();
        let exact = 1.0 - (-1.0 / m).exp();
        eprintln!(
            "m = {m:>4}: D = {mean:.5} ± {spread:.5}, exact {exact:.5} ({:+.2}%)",
            100.0 * (mean - exact) / exact
        );
        assert!(
            (mean - exact).abs() < 0.02 * exact,
            "m = {m}: D = {mean} ± {spread}, expected {exact}"
        );
        assert_eq!(analytic_peak(&thresholds).damage, exact);
    }
}

#[test]
fn uniform_thresholds_peak_at_one_half_and_one_quarter() {
    // Uniform on [0, 1]: σ(ε) = ε(1 − ε), so ε_c = 1/2, σ_c = 1/4, D = 1/2 exactly.
    let uniform = Thresholds::uniform(0.0, 1.0).unwrap();
    let peak = analytic_peak(&uniform);
    assert_eq!((peak.strain, peak.stress, peak.damage), (0.5, 0.25, 0.5));
    assert_eq!(analytic_stress(&uniform, 0.5), 0.25);
    // A sample of 10⁶: σ_c has Gaussian fluctuations ~ N^(−1/2), ε_c the slower
    // N^(−1/3) of the argmax of a flat peak.
    let sample = sample_peak(&sorted_sample(uniform, 1_000_000, 2));
    assert!(
        (sample.stress - 0.25).abs() < 2e-3,
        "σ_c = {}",
        sample.stress
    );
    assert!(
        (sample.strain - 0.5).abs() < 0.03,
        "ε_c = {}",
        sample.strain
    );
    // Below a, nothing breaks: [0.6, 1] peaks at the first threshold, ε_c = a.
    let narrow = analytic_peak(&Thresholds::uniform(0.6, 1.0).unwrap());
    assert_eq!(
        (narrow.strain, narrow.stress, narrow.damage),
        (0.6, 0.6, 0.0)
    );
}

#[test]
fn weibull_peak_is_at_lambda_m_to_the_minus_one_over_m() {
    // ε_c = λ m^(−1/m), σ_c = ε_c e^(−1/m) (docs/model.md §5); check it is a maximum
    // of the analytic curve.
    let thresholds = Thresholds::weibull(2.0, 4.0).unwrap();
    let peak = analytic_peak(&thresholds);
    assert!((peak.strain - 2.0 * 4f64.powf(-0.25)).abs() < 1e-15);
    for h in [1e-3, -1e-3] {
        assert!(analytic_stress(&thresholds, peak.strain + h) < peak.stress);
    }
    assert!((analytic_stress(&thresholds, peak.strain) - peak.stress).abs() < 1e-15);
}

#[test]
fn sample_curve_follows_the_analytic_curve_and_never_exceeds_its_peak() {
    let thresholds = Thresholds::weibull(1.0, 5.0).unwrap();
    let sorted = sorted_sample(thresholds, 1_000_000, 3);
    let grid = strain_grid(2.0, 2001);
    let sample = sample_curve(&sorted, &grid);
    let exact = analytic_curve(&thresholds, &grid);
    let peak = sample_peak(&sorted);
    for (s, e) in sample.iter().zip(&exact) {
        // Kolmogorov: sup |P_N − P| ~ N^(−1/2); 5e-3 is ≫ that.
        assert!((s.damage - e.damage).abs() < 5e-3, "{s:?} vs {e:?}");
        assert!((s.stress - e.stress).abs() < 5e-3, "{s:?} vs {e:?}");
        assert!(s.stress <= peak.stress);
    }
    assert_eq!(sample[0].stress, 0.0);
    assert_eq!(sample.last().unwrap().damage, 1.0);
}

#[test]
fn peak_of_a_tiny_bundle_by_hand() {
    // Sorted 1, 1.2, 2, 3.5, 5: σ_k = 1, 0.96, 1.2, 1.4, 1, maximal at k = 3.
    let peak = sample_peak(&[1.0, 1.2, 2.0, 3.5, 5.0]);
    assert_eq!((peak.strain, peak.stress, peak.damage), (3.5, 1.4, 0.6));
    let curve = sample_curve(&[1.0, 1.2, 2.0, 3.5, 5.0], &[0.5, 1.0, 3.5, 3.6]);
    // At ε equal to a threshold that fiber still carries load.
    for (point, expected) in curve.iter().zip([0.5, 1.0, 1.4, 0.72]) {
        assert!((point.stress - expected).abs() < 1e-15, "{point:?}");
    }
    assert_eq!(curve[2].stress, peak.stress);
}
