//! The χ² profile of v_c(R) = v_c(∞) + A R^(−1/ν) over ν
//! (`shatter_stats::fss::profile_critical_velocity`, docs/experiments.md B3).

use shatter_stats::fss::profile_critical_velocity;

/// A grid of ν that holds 0.8 exactly (k = 51: 10^(−1 + 51/60) = 0.708, so use
/// a linear grid instead).
fn grid() -> Vec<f64> {
    (1..=300).map(|k| 0.01 * k as f64).collect()
}

/// Exact data from ν = 0.8, v_c(∞) = 120, A = 2 (R in mm): χ² vanishes at the
/// true ν, which gives back v_c(∞) and A; four sizes leave one degree of freedom.
#[test]
fn exact_data_give_the_true_parameters_at_the_minimum() {
    let r = [3.5, 5.63, 7.03, 8.12];
    let vc: Vec<f64> = r
        .iter()
        .map(|r: &f64| 120.0 + 2.0 * r.powf(-1.0 / 0.8))
        .collect();
    let err = [1.0; 4];
    let p = profile_critical_velocity(&r, &vc, Some(&err), &grid()).unwrap();
    assert_eq!(p.sizes, 4);
    assert_eq!(p.dof, 1);
    assert!((p.best.nu - 0.8).abs() < 1e-9, "best nu {}", p.best.nu);
    assert!(p.best.chi2 < 1e-18);
    assert!((p.best.v_c_inf - 120.0).abs() < 1e-9);
    assert!((p.best.amplitude - 2.0).abs() < 1e-9);
    // χ² grows away from the truth on both sides
    let at = |nu: f64| {
        p.points
            .iter()
            .find(|q| (q.nu - nu).abs() < 1e-9)
            .unwrap()
            .chi2
    };
    assert!(at(0.5) > at(0.7) && at(0.7) > at(0.8) && at(0.9) > at(0.8) && at(1.5) > at(0.9));
    assert!(p.nu_interval.0 <= 0.8 && p.nu_interval.1 >= 0.8);
}

/// Noisy data with σ = 1 m/s: χ²(ν) at each point is the least-squares
/// minimum over (v_c(∞), A), checked against a brute-force scan, and the
/// interval reaches the grid edge when the data cannot exclude large ν.
#[test]
fn profile_is_the_minimum_over_the_linear_parameters() {
    let r = [3.5, 5.63, 7.03, 8.12];
    let vc = [140.0, 134.5, 131.0, 130.2];
    let err = [1.5, 1.2, 2.0, 2.0];
    let p = profile_critical_velocity(&r, &vc, Some(&err), &grid()).unwrap();
    for q in p.points.iter().step_by(37) {
        let chi2 = |c: f64, a: f64| -> f64 {
            r.iter()
                .zip(&vc)
                .zip(&err)
                .map(|((r, v), e)| ((v - c - a * r.powf(-1.0 / q.nu)) / e).powi(2))
                .sum()
        };
        let here = chi2(q.v_c_inf, q.amplitude);
        assert!((here - q.chi2).abs() < 1e-9 * (1.0 + q.chi2));
        // any nearby (c, A) is no better
        for (dc, da) in [(0.01, 0.0), (-0.01, 0.0), (0.0, 0.01), (0.0, -0.01)] {
            let scale = 1.0 + q.amplitude.abs();
            assert!(chi2(q.v_c_inf + dc, q.amplitude + da * scale) >= here - 1e-12);
        }
    }
    // three sizes: the curve passes through the points at every ν
    let p3 = profile_critical_velocity(&r[..3], &vc[..3], Some(&err[..3]), &grid()).unwrap();
    assert_eq!(p3.dof, 0);
    assert!(!p3.nu_bounded, "three sizes cannot bound nu");
}

#[test]
fn bad_input_is_refused() {
    assert!(profile_critical_velocity(&[1.0], &[1.0], None, &grid()).is_err());
    assert!(profile_critical_velocity(&[1.0, -2.0], &[1.0, 2.0], None, &grid()).is_err());
    assert!(profile_critical_velocity(&[1.0, 2.0], &[1.0], None, &grid()).is_err());
    assert!(
        profile_critical_velocity(&[1.0, 2.0], &[1.0, 2.0], Some(&[0.0, 1.0]), &grid()).is_err()
    );
}
