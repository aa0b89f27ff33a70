//! The local discrete power-law MLE the exponent tests rely on recovers a known
//! exponent from synthetic samples (docs/experiments.md, Validation, Analysis).

mod common;

use common::{discrete_power_law, hurwitz_zeta};
use shatter_core::rng::{Streams, uniform01};

#[test]
fn hurwitz_zeta_matches_riemann_zeta_values() {
    // ζ(2, 1) = π²/6, ζ(4, 1) = π⁴/90; ζ(s, 2) = ζ(s) − 1.
    let pi = std::f64::consts::PI;
    assert!((hurwitz_zeta(2.0, 1.0) - pi * pi / 6.0).abs() < 1e-12);
    assert!((hurwitz_zeta(4.0, 1.0) - pi.powi(4) / 90.0).abs() < 1e-12);
    assert!((hurwitz_zeta(2.0, 2.0) - (pi * pi / 6.0 - 1.0)).abs() < 1e-12);
}

#[test]
fn discrete_mle_recovers_a_known_exponent() {
    // Discrete power law with α = 2.5 above x_min = 10, drawn by inverting the
    // exact CDF; the estimate must be within 3σ (CSN 2009, §3.1).
    let (alpha, x_min) = (2.5, 10usize);
    let zeta = hurwitz_zeta(alpha, x_min as f64);
    let mut rng = Streams::new(11).stream("synthetic");
    let sizes: Vec<usize> = (0..20_000)
        .map(|_| {
            let u = uniform01(&mut rng);
            // Smallest x with P(X ≥ x + 1) ≤ 1 − u, P(X ≥ x) = ζ(α, x)/ζ(α, x_min).
            let mut x = x_min;
            let mut survival = 1.0 - (x_min as f64).powf(-alpha) / zeta;
            while survival > 1.0 - u {
                x += 1;
                survival -= (x as f64).powf(-alpha) / zeta;
            }
            x
        })
        .collect();
    let fit = discrete_power_law(sizes, x_min);
    assert!(
        (fit.alpha - alpha).abs() < 3.0 * fit.sigma,
        "alpha = {} ± {}",
        fit.alpha,
        fit.sigma
    );
}
