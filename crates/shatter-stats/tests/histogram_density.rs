//! docs/experiments.md, Validation *Analysis*: "log-binned densities integrate to 1".

use shatter_stats::histogram::{
    linear_binned_density, log_binned_density, log_binned_density_discrete,
};
use shatter_stats::powerlaw::{sample_continuous, sample_discrete};
use shatter_stats::rng::replica_stream;

fn integral(bins: &[shatter_stats::Bin]) -> f64 {
    bins.iter().map(|b| b.density * b.width()).sum()
}

#[test]
fn log_binned_density_integrates_to_one() {
    let mut rng = replica_stream(1, 0);
    let x: Vec<f64> = (0..10_000)
        .map(|_| 0.3 * sample_continuous(1.8, 1.0, None, &mut rng))
        .collect();
    for &b in &[1.0, 5.0, 10.0, 7.3] {
        let bins = log_binned_density(&x, b).unwrap();
        // exact up to rounding: Σ count/(N w) · w = Σ count / N
        assert!((integral(&bins) - 1.0).abs() < 1e-12);
        assert_eq!(bins.iter().map(|b| b.count).sum::<u64>(), x.len() as u64);
        for w in bins.windows(2) {
            assert_eq!(w[0].hi, w[1].lo, "contiguous bins");
        }
        for bin in &bins {
            assert!((bin.centre - (bin.lo * bin.hi).sqrt()).abs() < 1e-12 * bin.centre);
            let n = x.len() as f64;
            assert!(
                (bin.error - (bin.count as f64).sqrt() / (n * bin.width())).abs()
                    <= 1e-15 * bin.error.max(1.0)
            );
        }
    }
}

#[test]
fn log_bins_are_decade_aligned_and_edges_go_up() {
    let bins = log_binned_density(&[1.0, 9.99, 10.0, 100.0], 1.0).unwrap();
    assert_eq!(bins.len(), 3);
    assert_eq!((bins[0].lo, bins[0].hi, bins[0].count), (1.0, 10.0, 2));
    assert_eq!((bins[1].lo, bins[1].count), (10.0, 1));
    assert_eq!((bins[2].lo, bins[2].count), (100.0, 1));
}

#[test]
fn log_binned_density_estimates_the_pdf() {
    // p(x) = (α−1) x^(−α) on [1, ∞): the bin mass ∫ p = lo^(1−α) − hi^(1−α)
    // must match density·width within 4 Poisson errors in every bin with ≥ 20 counts.
    let alpha = 2.2;
    let mut rng = replica_stream(2, 0);
    let x: Vec<f64> = (0..100_000)
        .map(|_| sample_continuous(alpha, 1.0, None, &mut rng))
        .collect();
    for bin in log_binned_density(&x, 5.0)
        .unwrap()
        .iter()
        .filter(|b| b.count >= 20)
    {
        let mass = bin.lo.max(1.0).powf(1.0 - alpha) - bin.hi.powf(1.0 - alpha);
        let w = bin.width();
        assert!(
            (bin.density * w - mass).abs() < 4.0 * bin.error * w,
            "{bin:?} vs {mass}"
        );
    }
}

#[test]
fn discrete_bins_are_integer_aligned_and_integrate_to_one() {
    // edges 10^(k/5) = 1, 1.58, 2.51, 3.98, 6.31, 10, …: bins {1} {2} {3} {4,5,6} {7,8,9} {10..15} …
    let mut rng = replica_stream(3, 0);
    let x: Vec<u64> = (0..20_000)
        .map(|_| sample_discrete(2.0, 1, None, &mut rng))
        .collect();
    let bins = log_binned_density_discrete(&x, 5.0).unwrap();
    assert!((integral(&bins) - 1.0).abs() < 1e-12);
    let ranges: Vec<(f64, f64)> = bins
        .iter()
        .take(6)
        .map(|b| (b.lo + 0.5, b.hi - 0.5))
        .collect();
    assert_eq!(
        ranges,
        vec![
            (1.0, 1.0),
            (2.0, 2.0),
            (3.0, 3.0),
            (4.0, 6.0),
            (7.0, 9.0),
            (10.0, 15.0)
        ]
    );
    for w in bins.windows(2) {
        assert_eq!(w[0].hi, w[1].lo, "every integer in exactly one bin");
    }
    // single-integer bins estimate P(n) = n^(−2)/ζ(2) directly
    let z2 = std::f64::consts::PI.powi(2) / 6.0;
    for b in bins.iter().take(3) {
        let n = b.lo + 0.5;
        assert!((b.density - n.powi(-2) / z2).abs() < 4.0 * b.error, "{b:?}");
    }
    // many bins per decade: bins holding no integer are skipped, still sums to 1
    let fine = log_binned_density_discrete(&x, 40.0).unwrap();
    assert!((integral(&fine) - 1.0).abs() < 1e-12);
    assert!(fine.iter().all(|b| b.width() >= 1.0));
}

#[test]
fn linear_binned_density_integrates_to_one_or_the_fraction_in_range() {
    let mut rng = replica_stream(4, 0);
    let x: Vec<f64> = (0..5000)
        .map(|_| sample_continuous(3.0, 1.0, None, &mut rng))
        .collect();
    let bins = linear_binned_density(&x, 37, None).unwrap();
    assert!((integral(&bins) - 1.0).abs() < 1e-12);
    let inside = x.iter().filter(|&&v| v <= 2.0).count() as f64 / x.len() as f64;
    let part = linear_binned_density(&x, 10, Some((1.0, 2.0))).unwrap();
    assert!((integral(&part) - inside).abs() < 1e-12);
    assert!((part[0].centre - 1.05).abs() < 1e-12);
}

#[test]
fn bad_histogram_input_is_refused() {
    assert!(log_binned_density(&[1.0, 0.0], 5.0).is_err());
    assert!(log_binned_density(&[1.0, f64::NAN], 5.0).is_err());
    assert!(log_binned_density(&[], 5.0).is_err());
    assert!(log_binned_density(&[1.0], 0.0).is_err());
    assert!(log_binned_density_discrete(&[0, 1], 5.0).is_err());
    assert!(linear_binned_density(&[1.0], 0, None).is_err());
}
