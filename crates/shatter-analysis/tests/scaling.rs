//! Collapses and scaling fits (B3–B6) on synthetic data that scale exactly.

mod common;

use approx::assert_relative_eq;
use common::Synthetic;
use shatter_analysis::{
    Bootstrap, DamageRateOptions, FssOptions, MassDistributionOptions, critical_velocities,
    damage_rate, fit_total_damage, fss, mass_distribution, mean_mass, order_parameter,
    total_damage,
};

/// B3: ⟨M_max/M_tot⟩ = R^(−β/ν) F₁(x), ⟨m⟩ = R^(γ/ν) F₂(x), x = (v₀ − v_c(∞)) R^(1/ν),
/// with F₂ peaked at x* = 50, so that v_c(R) = v_c(∞) + 50 R^(−1/ν).
#[test]
fn finite_size_scaling_recovers_the_exponents() {
    let (nu, beta, gamma, vc_inf) = (1.5, 0.3, 1.2, 100.0);
    let mut runs = Vec::new();
    for radius in [1.0, 2.0, 4.0, 8.0] {
        for k in 0..71 {
            let v = 60.0 + 2.0 * k as f64;
            let x = (v - vc_inf) * f64::powf(radius, 1.0 / nu);
            let f1 = 0.5 * (1.0 - (x / 40.0).tanh()) + 0.05;
            let f2 = (-(x - 50.0) * (x - 50.0) / (2.0 * 30.0 * 30.0)).exp() + 0.01;
            let m_max = f64::powf(radius, -beta / nu) * f1;
            let m = 1e-3 * f64::powf(radius, gamma / nu) * f2;
            runs.push(
                Synthetic {
                    radius,
                    velocity: v,
                    fragments: vec![(100, m_max), (5, m), (5, m)],
                    ..Synthetic::default()
                }
                .run(),
            );
        }
    }
    let order = order_parameter(&runs);
    let masses = mean_mass(&runs);
    let vcs = critical_velocities(
        &runs,
        Bootstrap {
            replicas: 10,
            seed: 1,
        },
    );
    assert_eq!(vcs.len(), 4);
    for c in &vcs {
        let expected = vc_inf + 50.0 * f64::powf(c.radius, -1.0 / nu);
        assert!(
            (c.vc - expected).abs() < 1.0,
            "v_c({}) = {} vs {expected}",
            c.radius,
            c.vc
        );
    }
    let result = fss(&order, &masses, &vcs, &FssOptions::default()).unwrap();
    let fit = result.vc_fit.as_ref().expect("v_c(R) fit");
    assert!(
        (fit.nu.0 - nu).abs() < 0.15,
        "nu from v_c(R) = {:?}",
        fit.nu
    );
    assert!(
        (fit.v_c_inf.0 - vc_inf).abs() < 2.0,
        "v_c(inf) = {:?}",
        fit.v_c_inf
    );
    let (c1, c2) = (&result.order_parameter, &result.mean_mass);
    assert!((c1.nu.0 - nu).abs() < 0.2, "nu (M_max) = {:?}", c1.nu);
    assert!(
        (c1.exponent.0 - beta).abs() < 0.1,
        "beta = {:?}",
        c1.exponent
    );
    assert!((c2.nu.0 - nu).abs() < 0.2, "nu (<m>) = {:?}", c2.nu);
    assert!(
        (c2.exponent.0 - gamma).abs() < 0.2,
        "gamma = {:?}",
        c2.exponent
    );
    let rows = result.exponent_rows();
    assert!(rows.iter().any(|r| r.parameter == "gamma"));
    // Clean synthetic data determine every exponent of the collapses.
    for r in rows.iter().filter(|r| r.method.starts_with("collapse")) {
        assert_eq!(
            r.determined,
            r.error.is_finite() && r.error < r.value.abs(),
            "{r:?}"
        );
        assert!(r.determined, "{r:?}");
    }
    let points = result.collapse_points(&order, &masses);
    assert_eq!(points.len(), 2 * order.len());
}

/// B5 and B6: dD/dt = c v^ξ Ψ(t v^η) with Ψ(s) = s e^(−s), i.e.
/// D(t) = c v^(ξ−η) (1 − (1 + s) e^(−s)), s = t v^η.
#[test]
fn damage_rate_collapse_and_total_damage() {
    let (xi, eta, c) = (2.0, 1.0, 1e-6);
    let mut runs = Vec::new();
    for v in [50.0, 100.0, 200.0, 400.0] {
        let series = common::collapsing_damage_series(v, xi, eta, c);
        let d_tot = series.last().unwrap().1;
        runs.push(
            Synthetic {
                velocity: v,
                damage: d_tot,
                series,
                ..Synthetic::default()
            }
            .run(),
        );
    }
    let result = damage_rate(
        &runs,
        &DamageRateOptions {
            time_bin: Some(2e-4),
            ..DamageRateOptions::default()
        },
    )
    .unwrap();
    assert_eq!(result.collapses.len(), 1, "{:?}", result.notes);
    let col = &result.collapses[0];
    assert!((col.xi - xi).abs() < 0.05, "xi = {}", col.xi);
    assert!((col.eta - eta).abs() < 0.05, "eta = {}", col.eta);
    assert!(
        (col.eta_from_t_c - eta).abs() < 0.05,
        "eta from t_c = {}",
        col.eta_from_t_c
    );
    // t_c of Ψ(s) = s e^(−s) is 2/v^η
    for p in &result.points {
        assert_relative_eq!(p.t_c, 2.0 / p.velocity, max_relative = 0.03);
    }
    let rows = total_damage(&runs, &[], None);
    let fits = fit_total_damage(&rows, &[], None);
    assert_eq!(fits.len(), 1);
    assert!(
        (fits[0].alpha - (xi - eta)).abs() < 1e-3,
        "alpha = {}",
        fits[0].alpha
    );
}

/// B4: single-particle fragments are counted apart, the largest fragment of each
/// run is left out, and Σ p(m) Δm + single-particle fraction = 1.
#[test]
fn mass_distribution_normalisation_and_resolution_limit() {
    let mut fragments = vec![(5000, 50.0), (1, 0.01), (1, 0.01), (1, 0.01)];
    for k in 0..200 {
        // masses spread over three decades
        let m = 0.02 * 10f64.powf(3.0 * k as f64 / 200.0);
        fragments.push((2 + k, m));
    }
    let runs = vec![
        Synthetic {
            velocity: 300.0,
            fragments: fragments.clone(),
            ..Synthetic::default()
        }
        .run(),
        Synthetic {
            velocity: 300.0,
            seed: 2,
            fragments,
            ..Synthetic::default()
        }
        .run(),
    ];
    let result = mass_distribution(&runs, &[], &MassDistributionOptions::default()).unwrap();
    assert_eq!(result.points.len(), 1);
    let p = &result.points[0];
    assert_eq!(p.fragments, 2 * 203);
    assert_eq!(p.single_particle_fragments, 6);
    assert_relative_eq!(
        p.single_particle_fraction,
        6.0 / 406.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(p.single_particle_mass, 0.01, max_relative = 1e-12);
    let mass_in_bins: f64 = result
        .bins
        .iter()
        .map(|b| b.density * (b.mass_hi - b.mass_lo))
        .sum();
    assert_relative_eq!(
        mass_in_bins + p.single_particle_fraction,
        1.0,
        max_relative = 1e-12
    );
    assert!(
        result.bins.iter().all(|b| b.mass_hi <= 30.0),
        "the largest fragment was binned"
    );
}
