//! Equal load sharing (ELS, also called global load sharing) under quasi-static
//! load control, solved exactly from the sorted thresholds.

use crate::{Avalanche, sort_thresholds};

/// The external load per fiber that breaks the next fiber once `broken` fibers
/// have broken, σ_k with k = `broken`.
///
/// # Model
/// With k fibers broken, each of the N − k intact ones carries N σ / (N − k);
/// the weakest intact one, of threshold x_(k+1) (sorted, 1-based), breaks at
/// σ_k = x_(k+1) (N − k) / N (Hemmer & Hansen, J. Appl. Mech. 59, 909 (1992);
/// docs/model.md §5). `sorted` must be in increasing order and
/// `broken < sorted.len()`.
#[inline]
pub fn load_to_break_next(sorted: &[f64], broken: usize) -> f64 {
    let n = sorted.len();
    sorted[broken] * (n - broken) as f64 / n as f64
}

/// Every avalanche of an ELS bundle under quasi-static load increase, in order,
/// from thresholds sorted in increasing order (see [`crate::sort_thresholds`]).
/// O(N). The sizes sum to N; the last avalanche is global failure (`intact` 0).
///
/// # Model
/// The load is raised to σ_k to break the weakest intact fiber; the load it sheds
/// raises the stress of the others to N σ_k / (N − k − 1), which breaks fiber
/// k + 2 if x_(k+2) ≤ that, i.e. if σ_(k+1) ≤ σ_k, and so on: the avalanche
/// started at k ends at the first j > k with σ_j > σ_k, and the next one is
/// triggered at σ_j (Hemmer & Hansen 1992). A threshold equal to the stress breaks
/// the fiber. The avalanche sizes follow D(Δ) ∝ Δ^(−5/2) over the whole loading,
/// crossing over to Δ^(−3/2) for avalanches close to global failure (Pradhan,
/// Hansen & Hemmer, PRL 95, 125501 (2005)).
pub fn avalanches_sorted(sorted: &[f64]) -> Vec<Avalanche> {
    debug_assert!(sorted.is_sorted(), "thresholds must be sorted");
    let n = sorted.len();
    let mut avalanches = Vec::new();
    let mut broken = 0;
    while broken < n {
        let load = load_to_break_next(sorted, broken);
        let start = broken;
        broken += 1;
        while broken < n && load_to_break_next(sorted, broken) <= load {
            broken += 1;
        }
        avalanches.push(Avalanche {
            index: avalanches.len(),
            size: broken - start,
            load,
            intact: n - broken,
        });
    }
    avalanches
}

/// [`avalanches_sorted`] for thresholds in any order (sorts a copy):
/// O(N log N), well under a second for N = 10⁶.
pub fn avalanches(thresholds: &[f64]) -> Vec<Avalanche> {
    let mut sorted = thresholds.to_vec();
    sort_thresholds(&mut sorted);
    avalanches_sorted(&sorted)
}

/// The threshold of the fiber that triggered `avalanche`, which is the fiber
/// stress N σ / (N − k) at the trigger, with k the fibers broken before it.
/// Selecting avalanches by it (x ≥ x₀ close to x_c) isolates those close to
/// global failure (Pradhan, Hansen & Hemmer 2005).
pub fn trigger_stress(avalanche: &Avalanche, fibers: usize) -> f64 {
    avalanche.load * fibers as f64 / (avalanche.intact + avalanche.size) as f64
}
