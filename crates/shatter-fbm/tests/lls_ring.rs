//! LLS on a 1D ring: a hand-made bundle, the heap-and-linked-list solution
//! against a direct simulation, and determinism (docs/model.md §5).

use shatter_fbm::lls::{avalanches_ring, stress_factor};
use shatter_fbm::{Avalanche, Thresholds, els};

/// Direct simulation, O(N²) per avalanche step: recount the broken gaps around
/// every intact fiber, break at once all fibers whose σ* = x/s has reached the
/// load, repeat until none does. Returns the avalanches and, per avalanche, the
/// sorted set of fibers it broke (the LLS rule makes that set independent of the
/// order of breaking, not the order itself).
fn direct_lls(thresholds: &[f64]) -> (Vec<Avalanche>, Vec<Vec<usize>>) {
    let n = thresholds.len();
    let mut intact = vec![true; n];
    let mut remaining = n;
    let (mut avalanches, mut sets) = (Vec::new(), Vec::new());
    let gap = |intact: &[bool], i: usize, step: usize| {
        (1..n).take_while(|&d| !intact[(i + step * d) % n]).count()
    };
    let critical = |intact: &[bool], i: usize| {
        let left = gap(intact, i, n - 1);
        let right = gap(intact, i, 1);
        // One fiber left: both gaps are the same cluster of N − 1.
        let (left, right) = if left == n - 1 {
            (n - 1, n - 1)
        } else {
            (left, right)
        };
        thresholds[i] / stress_factor(left, right)
    };
    while remaining > 0 {
        let load = (0..n)
            .filter(|&i| intact[i])
            .map(|i| critical(&intact, i))
            .fold(f64::INFINITY, f64::min);
        let mut set = Vec::new();
        loop {
            let breaking: Vec<usize> = (0..n)
                .filter(|&i| intact[i] && critical(&intact, i) <= load)
                .collect();
            if breaking.is_empty() {
                break;
            }
            for &i in &breaking {
                intact[i] = false;
            }
            remaining -= breaking.len();
            set.extend(breaking);
        }
        set.sort_unstable();
        avalanches.push(Avalanche {
            index: avalanches.len(),
            size: set.len(),
            load,
            intact: remaining,
        });
        sets.push(set);
    }
    (avalanches, sets)
}

#[test]
fn stress_factor_is_the_hansen_hemmer_rule() {
    // s = 1 + (n_l + n_r)/2 (Hansen & Hemmer, Phys. Lett. A 184, 394 (1994)).
    assert_eq!(stress_factor(0, 0), 1.0);
    assert_eq!(stress_factor(1, 0), 1.5);
    assert_eq!(stress_factor(2, 3), 3.5);
}

#[test]
fn hand_made_ring_gives_the_known_breaks() {
    // Ring of 5 with thresholds 1, 3.5, 1.2, 5, 2 (fiber 4 next to fiber 0).
    // σ = 1: fiber 0 breaks; fibers 4 and 1 carry 1.5σ (σ* = 4/3 and 7/3).
    // σ = 1.2: fiber 2 breaks; fiber 1 now carries 2σ (σ* = 1.75), fiber 3 1.5σ.
    // σ = 4/3: fiber 4 breaks; the cluster {4, 0} puts fibers 3 and 1 at 2.5σ
    // (σ* = 2 and 1.4), both above 4/3: no more breaks.
    // σ = 1.4: fiber 1 breaks, fiber 3 is alone and carries 5σ (σ* = 1): it
    // breaks in the same avalanche.
    let run = avalanches_ring(&[1.0, 3.5, 1.2, 5.0, 2.0]);
    assert_eq!(run.breaks, [0, 2, 4, 1, 3]);
    let summary: Vec<(usize, f64, usize)> = run
        .avalanches
        .iter()
        .map(|a| (a.size, a.load, a.intact))
        .collect();
    assert_eq!(
        summary,
        vec![(1, 1.0, 4), (1, 1.2, 3), (1, 2.0 / 1.5, 2), (2, 1.4, 0)]
    );
    // The same bundle under ELS fails in three avalanches: local sharing differs.
    assert_eq!(els::avalanches(&[1.0, 3.5, 1.2, 5.0, 2.0]).len(), 3);
}

#[test]
fn heap_solution_agrees_with_direct_simulation() {
    for (seed, thresholds) in [
        (1, Thresholds::weibull(1.0, 2.0).unwrap()),
        (2, Thresholds::weibull(1.0, 10.0).unwrap()),
        (3, Thresholds::uniform(0.0, 1.0).unwrap()),
        (4, Thresholds::uniform(0.5, 1.0).unwrap()),
    ] {
        for n in [1, 2, 3, 7, 150] {
            let x = thresholds.sample_seeded(n, seed);
            let run = avalanches_ring(&x);
            let (avalanches, sets) = direct_lls(&x);
            assert_eq!(run.avalanches, avalanches, "{thresholds:?}, N = {n}");
            let mut start = 0;
            for (a, set) in run.avalanches.iter().zip(&sets) {
                let mut broken = run.breaks[start..start + a.size].to_vec();
                broken.sort_unstable();
                assert_eq!(&broken, set);
                start += a.size;
            }
        }
    }
}

#[test]
fn every_fiber_breaks_once_and_loads_increase() {
    let x = Thresholds::weibull(1.0, 3.0)
        .unwrap()
        .sample_seeded(100_000, 7);
    let run = avalanches_ring(&x);
    let mut seen = run.breaks.clone();
    seen.sort_unstable();
    assert!(seen.iter().copied().eq(0..x.len()));
    assert!(run.avalanches.windows(2).all(|w| w[1].load > w[0].load));
    assert_eq!(run.avalanches.last().unwrap().intact, 0);
}

#[test]
fn local_sharing_is_weaker_than_equal_sharing() {
    // Stress concentrates at the edges of broken clusters, so an LLS bundle
    // fails at a lower load than an ELS one (Hansen, Hemmer & Pradhan, The Fiber
    // Bundle Model (2015); its strength falls like 1/ln N).
    let x = Thresholds::uniform(0.0, 1.0)
        .unwrap()
        .sample_seeded(10_000, 8);
    let lls_strength = avalanches_ring(&x).avalanches.last().unwrap().load;
    let els_strength = els::avalanches(&x).last().unwrap().load;
    assert!(
        lls_strength < 0.8 * els_strength,
        "{lls_strength} vs {els_strength}"
    );
}

#[test]
fn same_seed_gives_the_same_avalanches() {
    let thresholds = Thresholds::weibull(1.0, 3.0).unwrap();
    let a = avalanches_ring(&thresholds.sample_seeded(20_000, 3));
    let b = avalanches_ring(&thresholds.sample_seeded(20_000, 3));
    assert_eq!(a, b);
}
