//! The breaking rules (docs/experiments.md, Validation, Breaking and fragments; docs/model.md §1.2, §4).

use shatter_core::breaking::{BreakRule, breaking_index, breaks, dominant_mode};
use shatter_core::events::BreakMode;

const EPS_TH: f64 = 0.03;
const THETA_TH: f64 = 0.052_359_877_559_829_89; // 3° in rad

#[test]
fn pure_stretch_breaks_exactly_at_the_strain_threshold() {
    for rule in [BreakRule::Brittle, BreakRule::Plastic] {
        // (ε_th/ε_th)² = 1 exactly in floating point.
        assert_eq!(breaking_index(rule, EPS_TH, 0.0, EPS_TH, THETA_TH), 1.0);
        assert!(breaks(rule, EPS_TH, 0.0, EPS_TH, THETA_TH));
        // One part in 1e12 below the threshold: intact.
        assert!(!breaks(rule, EPS_TH * (1.0 - 1e-12), 0.0, EPS_TH, THETA_TH));
        assert_eq!(
            dominant_mode(EPS_TH, 0.0, EPS_TH, THETA_TH, rule),
            BreakMode::Stretch
        );
    }
}

#[test]
fn pure_bending_breaks_exactly_at_the_angle_threshold() {
    // docs/model.md §1.2: the brittle rule applies only to ε > 0 (ε ≤ 0 never breaks),
    // so "pure bending" there means a beam at a vanishing positive strain.
    for (rule, strain) in [(BreakRule::Brittle, 1e-12), (BreakRule::Plastic, 0.0)] {
        assert!(breaks(rule, strain, THETA_TH, EPS_TH, THETA_TH));
        assert!(!breaks(
            rule,
            strain,
            THETA_TH * (1.0 - 1e-9),
            EPS_TH,
            THETA_TH
        ));
        assert_eq!(
            dominant_mode(strain, THETA_TH, EPS_TH, THETA_TH, rule),
            BreakMode::Bend
        );
    }
    assert_eq!(
        breaking_index(BreakRule::Plastic, 0.0, THETA_TH, EPS_TH, THETA_TH),
        1.0
    );
}

#[test]
fn mixed_loading_follows_the_failure_curve() {
    // Points on (ε/ε_th)² + Θ/Θ_th = 1: ε = ε_th √s, Θ = Θ_th (1 − s).
    for s in [0.1, 0.25, 0.5, 0.75, 0.9] {
        let (strain, theta) = (EPS_TH * f64::sqrt(s), THETA_TH * (1.0 - s));
        for rule in [BreakRule::Brittle, BreakRule::Plastic] {
            let index = breaking_index(rule, strain, theta, EPS_TH, THETA_TH);
            // On the curve to round-off (a few ulp of O(1) terms).
            assert!((index - 1.0).abs() < 1e-14, "s={s}: index {index}");
            // Scaling the load by 1 ± 1e-9 moves the index off the curve by ~1e-9.
            let (up, down) = (1.0 + 1e-9, 1.0 - 1e-9);
            assert!(breaks(rule, strain * up, theta * up, EPS_TH, THETA_TH));
            assert!(!breaks(rule, strain * down, theta * down, EPS_TH, THETA_TH));
            if s != 0.5 {
                // At s = 1/2 the two terms tie up to round-off.
                let expected = if s > 0.5 {
                    BreakMode::Stretch
                } else {
                    BreakMode::Bend
                };
                assert_eq!(
                    dominant_mode(strain, theta, EPS_TH, THETA_TH, rule),
                    expected
                );
            }
        }
    }
}

#[test]
fn compressed_beam_breaks_only_under_the_plastic_rule() {
    let strain = -0.5 * EPS_TH;
    // Brittle (docs/model.md §1.2): ε ≤ 0 never breaks, however large the bending.
    for theta in [0.0, THETA_TH, 10.0 * THETA_TH] {
        assert!(!breaks(BreakRule::Brittle, strain, theta, EPS_TH, THETA_TH));
        assert!(!breaks(BreakRule::Brittle, 0.0, theta, EPS_TH, THETA_TH));
        assert!(!breaks(
            BreakRule::Brittle,
            -10.0 * EPS_TH,
            theta,
            EPS_TH,
            THETA_TH
        ));
    }
    // Plastic (docs/model.md §4): ε|ε|/ε_th² = −1/4 here, so it fails in shear/bending
    // at Θ = 1.25 Θ_th — later than an unstrained beam, and in bend mode.
    let theta_break = 1.25 * THETA_TH;
    assert!(breaks(
        BreakRule::Plastic,
        strain,
        theta_break * (1.0 + 1e-12),
        EPS_TH,
        THETA_TH
    ));
    assert!(!breaks(
        BreakRule::Plastic,
        strain,
        theta_break * (1.0 - 1e-9),
        EPS_TH,
        THETA_TH
    ));
    assert!(!breaks(
        BreakRule::Plastic,
        strain,
        THETA_TH,
        EPS_TH,
        THETA_TH
    ));
    assert_eq!(
        dominant_mode(strain, theta_break, EPS_TH, THETA_TH, BreakRule::Plastic),
        BreakMode::Bend
    );
    // Pure compression never breaks, even far beyond ε_th.
    assert!(!breaks(
        BreakRule::Plastic,
        -10.0 * EPS_TH,
        0.0,
        EPS_TH,
        THETA_TH
    ));
}
