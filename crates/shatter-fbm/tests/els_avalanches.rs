//! ELS under quasi-static load control: the sort-and-scan solution against a
//! direct simulation, a hand-made bundle, and the exact avalanche-size exponents
//! (docs/experiments.md, Validation, Analysis; docs/experiments.md D1).

mod common;

use common::{discrete_power_law, fit_with_ks_x_min};
use shatter_fbm::strain::{analytic_peak, sample_peak};
use shatter_fbm::{Avalanche, Thresholds, els, sort_thresholds};

/// Direct simulation, O(N²): raise the load to break the weakest intact fiber,
/// then break every fiber whose stress N σ/(N − k) has reached its threshold,
/// all at once, until none does. Same expressions as the library, so the loads
/// agree bit for bit.
fn direct_els(thresholds: &[f64]) -> Vec<Avalanche> {
    let n = thresholds.len();
    let mut intact = vec![true; n];
    let mut remaining = n;
    let mut avalanches = Vec::new();
    while remaining > 0 {
        let critical = |i: usize, remaining: usize| thresholds[i] * remaining as f64 / n as f64;
        let load = (0..n)
            .filter(|&i| intact[i])
            .map(|i| critical(i, remaining))
            .fold(f64::INFINITY, f64::min);
        let before = remaining;
        loop {
            let breaking: Vec<usize> = (0..n)
                .filter(|&i| intact[i] && critical(i, remaining) <= load)
                .collect();
            if breaking.is_empty() {
                break;
            }
            // One at a time keeps the ELS rule exact: each break raises the others' stress.
            let i = breaking[0];
            intact[i] = false;
            remaining -= 1;
        }
        avalanches.push(Avalanche {
            index: avalanches.len(),
            size: before - remaining,
            load,
            intact: remaining,
        });
    }
    avalanches
}

#[test]
fn hand_made_bundle_gives_the_known_avalanches() {
    // Sorted thresholds 1, 1.2, 2, 3.5, 5 of N = 5: σ_k = x_(k+1)(N − k)/N
    // = 1, 0.96, 1.2, 1.4, 1 (Hemmer & Hansen 1992). σ_1 ≤ σ_0: the first
    // avalanche breaks 2; σ_3 > σ_2: the second breaks 1; σ_4 ≤ σ_3: the last
    // breaks the remaining 2.
    let avalanches = els::avalanches(&[3.5, 1.0, 5.0, 1.2, 2.0]);
    let summary: Vec<(usize, f64, usize)> = avalanches
        .iter()
        .map(|a| (a.size, a.load, a.intact))
        .collect();
    assert_eq!(summary, vec![(2, 1.0, 3), (1, 1.2, 2), (2, 1.4, 0)]);
    assert_eq!(
        avalanches.iter().map(|a| a.index).collect::<Vec<_>>(),
        [0, 1, 2]
    );
}

#[test]
fn sort_and_scan_agrees_with_direct_simulation() {
    // Two implementations of the same rule must give identical avalanches.
    for (seed, thresholds) in [
        (1, Thresholds::weibull(1.0, 2.0).unwrap()),
        (2, Thresholds::weibull(2.0, 8.0).unwrap()),
        (3, Thresholds::uniform(0.0, 1.0).unwrap()),
        (4, Thresholds::uniform(0.4, 1.0).unwrap()),
    ] {
        let x = thresholds.sample_seeded(300, seed);
        assert_eq!(els::avalanches(&x), direct_els(&x), "{thresholds:?}");
    }
}

#[test]
fn loads_increase_and_the_last_avalanche_is_global_failure() {
    let x = Thresholds::weibull(1.0, 3.0)
        .unwrap()
        .sample_seeded(100_000, 5);
    let avalanches = els::avalanches(&x);
    assert!(avalanches.windows(2).all(|w| w[1].load > w[0].load));
    assert_eq!(avalanches.iter().map(|a| a.size).sum::<usize>(), x.len());
    assert_eq!(avalanches.last().unwrap().intact, 0);
    // The last trigger is the maximum load: the bundle strength σ_c.
    let mut sorted = x.clone();
    sort_thresholds(&mut sorted);
    assert_eq!(avalanches.last().unwrap().load, sample_peak(&sorted).stress);
}

#[test]
fn same_seed_gives_the_same_avalanches() {
    let thresholds = Thresholds::weibull(1.0, 3.0).unwrap();
    let a = els::avalanches(&thresholds.sample_seeded(50_000, 9));
    let b = els::avalanches(&thresholds.sample_seeded(50_000, 9));
    let c = els::avalanches(&thresholds.sample_seeded(50_000, 10));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

/// Sizes of every avalanche but the final, global one of `seeds` bundles of 10⁶
/// fibers, and those of the avalanches triggered by a fiber of threshold
/// ≥ `near` · x_c.
fn avalanche_sizes(thresholds: Thresholds, seeds: u64, near: f64) -> (Vec<usize>, Vec<usize>) {
    let x_c = analytic_peak(&thresholds).strain;
    let (mut all, mut close) = (Vec::new(), Vec::new());
    for seed in 0..seeds {
        let mut x = thresholds.sample_seeded(1_000_000, seed);
        sort_thresholds(&mut x);
        let avalanches = els::avalanches_sorted(&x);
        for a in &avalanches[..avalanches.len() - 1] {
            all.push(a.size);
            if els::trigger_stress(a, x.len()) >= near * x_c {
                close.push(a.size);
            }
        }
    }
    (all, close)
}

#[test]
fn els_avalanche_exponent_is_five_halves() {
    // D(Δ) ∝ Δ^(−5/2) over the whole loading (Hemmer & Hansen, J. Appl. Mech.
    // 59, 909 (1992)), discrete MLE (Clauset, Shalizi & Newman 2009) over 16
    // bundles of 10⁶ Weibull (m = 3) fibers. x_min = 20 sits above the 1/Δ
    // corrections to the asymptotic law: CSN's KS choice (x_min ≈ 4 here) still
    // feels them and gives α ≈ 2.54.
    let (all, _) = avalanche_sizes(Thresholds::weibull(1.0, 3.0).unwrap(), 16, 1.0);
    let fit = discrete_power_law(all.iter().copied(), 20);
    let (ks_x_min, ks_fit) = fit_with_ks_x_min(&all, 1..=60, 1000);
    eprintln!(
        "ELS exponent: {:.4} ± {:.4} ({} avalanches ≥ 20); KS x_min = {ks_x_min}: {:.4} ± {:.4}",
        fit.alpha, fit.sigma, fit.tail, ks_fit.alpha, ks_fit.sigma
    );
    assert!(
        (fit.alpha - 2.5).abs() < 0.05,
        "α = {} ± {}, expected 5/2 within 0.05",
        fit.alpha,
        fit.sigma
    );
}

#[test]
fn exponent_crosses_over_to_three_halves_close_to_failure() {
    // Avalanches triggered by fibers of threshold ≥ x₀ = 0.98 x_c follow
    // Δ^(−3/2) for Δ ≪ (x_c − x₀)^(−2) (Pradhan, Hansen & Hemmer, PRL 95, 125501
    // (2005), uniform thresholds as there). A qualitative check: near 3/2, and
    // well below the 5/2 of the whole loading.
    let (all, close) = avalanche_sizes(Thresholds::uniform(0.0, 1.0).unwrap(), 8, 0.98);
    let near_failure = discrete_power_law(close.iter().copied(), 1);
    let whole = discrete_power_law(all.iter().copied(), 20);
    eprintln!(
        "near failure: {:.3} ± {:.3} ({} avalanches); whole loading {:.3} ± {:.3}",
        near_failure.alpha, near_failure.sigma, near_failure.tail, whole.alpha, whole.sigma
    );
    assert!(
        (near_failure.alpha - 1.5).abs() < 0.1,
        "α near failure = {} ± {}",
        near_failure.alpha,
        near_failure.sigma
    );
    assert!(whole.alpha - near_failure.alpha > 0.8);
}
