//! Breaking in the full time step (docs/experiments.md, Validation, Breaking and fragments): a
//! single beam breaks in the step in which its loading reaches the rule's curve.

use glam::DVec3;
use shatter_3d::beam::{BeamStiffness, BendingCoefficients};
use shatter_3d::contact::{ContactLaw, effective_modulus};
use shatter_3d::solid::{InitialParticles, NewBeam, Solid, StepParams};
use shatter_core::breaking::BreakRule;
use shatter_core::events::BreakMode;
use shatter_core::integrator::Scheme;

const R: f64 = 0.25e-3;
const L0: f64 = 0.5e-3;

/// Two bonded particles along x, with the given velocities and spins.
fn pair(rule: BreakRule, strain_th: f64, theta_th: f64, v: [DVec3; 2], w: DVec3) -> Solid {
    let mut s = Solid::new(
        InitialParticles {
            positions: vec![DVec3::ZERO, DVec3::new(L0, 0.0, 0.0)],
            velocities: v.to_vec(),
            radii: vec![R, R],
            density: 3000.0,
        },
        Scheme::Gear6,
        0.05e-3,
        vec![NewBeam {
            ends: [0, 1],
            stiffness: BeamStiffness::circular(
                6e9,
                2.5e9,
                0.5e-3,
                L0,
                BendingCoefficients::EULER_BERNOULLI,
            ),
            strain_threshold: strain_th,
            theta_threshold: theta_th,
        }],
        StepParams {
            dt: 1e-10,
            rule,
            e_star: effective_modulus(3e9, 0.2, 3e9, 0.2),
            law: ContactLaw {
                normal_damping: 0.0,
                tangential_damping: 0.0,
                friction_coefficient: 1.0,
                friction: true,
            },
            plate: None,
        },
    );
    for i in 0..2 {
        s.particles
            .rotation
            .set_velocity(i, w * if i == 0 { 1.0 } else { -1.0 });
    }
    s
}

/// Steps until the beam breaks; returns the break event and the beam state of
/// the step before.
fn run_to_break(mut s: Solid) -> (shatter_core::events::BreakEvent, f64, f64) {
    let mut before = (0.0, 0.0);
    for _ in 0..200_000 {
        let st = s.beams.state[0];
        before = (st.strain, st.theta_i.max(st.theta_j));
        s.step();
        if let Some(e) = s.events().first() {
            return (*e, before.0, before.1);
        }
    }
    panic!("no break; last state {before:?}");
}

#[test]
fn pure_stretch_breaks_when_the_strain_reaches_the_threshold() {
    let eps_th = 0.01;
    // Pulled apart at 60 m/s: the strain grows by ≈ 1.2e-5 per step.
    let v = DVec3::new(30.0, 0.0, 0.0);
    let (e, strain_before, _) =
        run_to_break(pair(BreakRule::Brittle, eps_th, 1.0, [-v, v], DVec3::ZERO));
    // docs/model.md §1.2: (ε/ε_th)² ≥ 1 in pure stretch, reached in this step and not before.
    assert!(
        e.strain >= eps_th && strain_before < eps_th,
        "{} / {strain_before}",
        e.strain
    );
    assert!(e.strain - eps_th < 2e-5, "overshoot {}", e.strain - eps_th);
    assert_eq!(e.mode, BreakMode::Stretch);
    assert!(e.theta_i < 1e-9 && e.theta_j < 1e-9);
    // The energy released is the axial energy ½ E A l₀ ε² (docs/model.md §1.2 event fields).
    let area = std::f64::consts::PI * (0.5e-3f64).powi(2) / 4.0;
    let expected = 0.5 * 6e9 * area * L0 * e.strain * e.strain;
    assert!((e.energy / expected - 1.0).abs() < 1e-6);
}

#[test]
fn bending_breaks_when_the_angle_reaches_the_threshold() {
    let theta_th = 1f64.to_radians();
    // Opposite spins bend the beam; a slow pull keeps ε > 0, without which the
    // brittle rule never breaks.
    let v = DVec3::new(0.5, 0.0, 0.0);
    let w = DVec3::new(0.0, 0.0, 1.5e5);
    let (e, _, theta_before) = run_to_break(pair(BreakRule::Brittle, 1.0, theta_th, [-v, v], w));
    let theta = e.theta_i.max(e.theta_j);
    // The strain term is below (1e-3)²: the bending term alone has to reach 1.
    let index = (e.strain / 1.0).powi(2) + theta / theta_th;
    assert!(
        index >= 1.0 && theta_before < theta_th,
        "{theta} / {theta_before}"
    );
    assert!(
        theta - theta_th < 2e-3 * theta_th,
        "overshoot {}",
        theta - theta_th
    );
    assert_eq!(e.mode, BreakMode::Bend);
}

#[test]
fn mixed_loading_breaks_on_the_rules_curve() {
    let (eps_th, theta_th) = (0.01, 1f64.to_radians());
    let v = DVec3::new(15.0, 0.0, 0.0);
    let w = DVec3::new(0.0, 0.0, 8e4);
    let (e, _, _) = run_to_break(pair(BreakRule::Brittle, eps_th, theta_th, [-v, v], w));
    let theta = e.theta_i.max(e.theta_j);
    // Neither term alone reaches 1, their sum does (docs/model.md §1.2).
    let index = (e.strain / eps_th).powi(2) + theta / theta_th;
    assert!(
        e.strain < eps_th && theta < theta_th,
        "{} {theta}",
        e.strain
    );
    assert!((1.0..1.002).contains(&index), "index {index}");
}

#[test]
fn compressed_beam_breaks_in_shear_only_under_the_plastic_rule() {
    let theta_th = 1f64.to_radians();
    // Pushed together and bent.
    let v = DVec3::new(-5.0, 0.0, 0.0);
    let w = DVec3::new(0.0, 0.0, 1.5e5);
    let make = |rule| pair(rule, 0.01, theta_th, [-v, v], w);
    // Brittle: a compressed beam never breaks (docs/model.md §1.2), whatever its bending.
    let mut brittle = make(BreakRule::Brittle);
    let mut max_theta: f64 = 0.0;
    for _ in 0..1500 {
        brittle.step();
        assert!(brittle.events().is_empty());
        assert!(brittle.beams.state[0].strain < 0.0);
        max_theta = max_theta.max(brittle.beams.state[0].theta_i);
    }
    assert!(
        max_theta > theta_th,
        "the test must bend beyond the threshold"
    );
    // Plastic: ε|ε|/ε_th² + θ/θ_th ≥ 1 — compression delays, but does not prevent, the break.
    let (e, _, _) = run_to_break(make(BreakRule::Plastic));
    assert!(e.strain < 0.0);
    let theta = e.theta_i.max(e.theta_j);
    assert!(
        theta > theta_th,
        "compression raises the shear resistance: {theta}"
    );
    let index = e.strain * e.strain.abs() / 1e-4 + theta / theta_th;
    assert!((1.0..1.002).contains(&index), "index {index}");
}
