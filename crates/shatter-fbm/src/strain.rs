//! Strain-controlled loading: every fiber has the same strain ε, so the load
//! sharing rule plays no part, and σ(ε) is a function of the threshold sample.

use serde::{Deserialize, Serialize};

use crate::Thresholds;

/// One point of a constitutive curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConstitutivePoint {
    /// Strain ε of every fiber.
    pub strain: f64,
    /// External stress per fiber σ = F / N.
    pub stress: f64,
    /// Fraction of fibers broken, P(ε).
    pub damage: f64,
}

/// The maximum of a constitutive curve: the strength of the bundle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// ε_c.
    pub strain: f64,
    /// σ_c = σ(ε_c).
    pub stress: f64,
    /// D = P(ε_c), the fraction of fibers broken before the peak.
    pub damage: f64,
}

/// Strains 0, ε_max/(points − 1), …, ε_max: `points` ≥ 2 evenly spaced values.
pub fn strain_grid(max_strain: f64, points: usize) -> Vec<f64> {
    assert!(points >= 2, "a strain grid needs at least 2 points");
    let step = max_strain / (points - 1) as f64;
    (0..points).map(|i| i as f64 * step).collect()
}

/// σ(ε) of a sample at each strain of `strains`, from thresholds sorted in
/// increasing order. O(N + points) for increasing strains (binary search each).
///
/// # Model
/// σ(ε) = [1 − P_N(ε)] E ε with E = 1 and P_N(ε) the fraction of fibers with
/// threshold < ε (docs/model.md §5); a fiber whose threshold equals ε still carries
/// its load, so σ(ε) reaches its maximum at a threshold (see [`sample_peak`]).
pub fn sample_curve(sorted: &[f64], strains: &[f64]) -> Vec<ConstitutivePoint> {
    debug_assert!(sorted.is_sorted(), "thresholds must be sorted");
    let n = sorted.len();
    strains
        .iter()
        .map(|&strain| {
            let broken = sorted.partition_point(|&x| x < strain);
            ConstitutivePoint {
                strain,
                // Same expression as the ELS load σ_k, so the curve meets its
                // peak exactly.
                stress: strain * (n - broken) as f64 / n as f64,
                damage: broken as f64 / n as f64,
            }
        })
        .collect()
}

/// The exact maximum of the sample's σ(ε), from thresholds sorted in
/// increasing order (at least one).
///
/// # Model
/// σ(ε) is linear between thresholds and drops at each, so its maximum is at a
/// threshold: σ_c = max_k x_(k+1) (N − k)/N, ε_c = x_(k*+1), D = k*/N with k* the
/// maximiser — the same σ_k as the ELS load sequence, whose maximum is the ELS
/// strength ([`crate::els::load_to_break_next`]). Ties keep the first maximum.
pub fn sample_peak(sorted: &[f64]) -> Peak {
    assert!(!sorted.is_empty(), "a bundle needs at least one fiber");
    let n = sorted.len();
    let (mut best_k, mut best_stress) = (0, f64::NEG_INFINITY);
    for k in 0..n {
        let stress = crate::els::load_to_break_next(sorted, k);
        if stress > best_stress {
            (best_k, best_stress) = (k, stress);
        }
    }
    Peak {
        strain: sorted[best_k],
        stress: best_stress,
        damage: best_k as f64 / n as f64,
    }
}

/// The mean-field constitutive law of an infinite bundle.
///
/// # Model
/// σ(ε) = [1 − P(ε)] E ε with E = 1 and P the threshold CDF (docs/model.md §5;
/// Hansen, Hemmer & Pradhan, *The Fiber Bundle Model*, Wiley 2015, ch. 2).
#[inline]
pub fn analytic_stress(thresholds: &Thresholds, strain: f64) -> f64 {
    (1.0 - thresholds.cdf(strain)) * strain
}

/// [`analytic_stress`] and P(ε) at each strain.
pub fn analytic_curve(thresholds: &Thresholds, strains: &[f64]) -> Vec<ConstitutivePoint> {
    strains
        .iter()
        .map(|&strain| {
            let damage = thresholds.cdf(strain);
            ConstitutivePoint {
                strain,
                stress: (1.0 - damage) * strain,
                damage,
            }
        })
        .collect()
}

/// The peak of the mean-field law, in closed form.
///
/// # Model
/// Weibull (λ, m): dσ/dε = 0 gives (ε_c/λ)^m = 1/m, so ε_c = λ m^(−1/m),
/// D = P(ε_c) = 1 − e^(−1/m), σ_c = ε_c e^(−1/m) (docs/model.md §5).
/// Uniform on [a, b]: σ(ε) = ε (b − ε)/(b − a) above a, maximal at ε_c = b/2 with
/// σ_c = b²/(4(b − a)) and D = (b/2 − a)/(b − a) when b ≥ 2a; otherwise the peak
/// is the last point before any fiber breaks, ε_c = σ_c = a, D = 0.
pub fn analytic_peak(thresholds: &Thresholds) -> Peak {
    match *thresholds {
        Thresholds::Weibull { scale, shape } => {
            let strain = scale * shape.powf(-1.0 / shape);
            let survivors = (-1.0 / shape).exp();
            Peak {
                strain,
                stress: strain * survivors,
                damage: 1.0 - survivors,
            }
        }
        Thresholds::Uniform { low, high } => {
            if high >= 2.0 * low {
                let strain = high / 2.0;
                Peak {
                    strain,
                    stress: strain * (high - strain) / (high - low),
                    damage: (strain - low) / (high - low),
                }
            } else {
                Peak {
                    strain: low,
                    stress: low,
                    damage: 0.0,
                }
            }
        }
    }
}
