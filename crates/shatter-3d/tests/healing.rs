//! A beam added during a run (healing, docs/model.md §4) is stress-free when created
//! (docs/experiments.md, Validation, Breaking and fragments: "a healed beam is stress-free when
//! created").

use glam::{DQuat, DVec3};
use shatter_3d::beam::{BeamStiffness, BendingCoefficients, beam_loads};
use shatter_3d::contact::{ContactLaw, effective_modulus};
use shatter_3d::solid::{InitialParticles, NewBeam, Solid, StepParams};
use shatter_core::breaking::BreakRule;
use shatter_core::integrator::Scheme;

#[test]
fn a_beam_added_in_a_deformed_state_carries_no_load() {
    let r = 0.25e-3;
    let l0 = 0.5e-3;
    let stiffness =
        BeamStiffness::circular(6e9, 6e9, 0.5e-3, l0, BendingCoefficients::HALF_STIFFNESS);
    let beam = |ends| NewBeam {
        ends,
        stiffness,
        strain_threshold: f64::INFINITY,
        theta_threshold: f64::INFINITY,
    };
    // Three particles in a row; 0–1 bonded, 1–2 not (yet). Spin and stretch the
    // pair so that particle 2 arrives rotated and at an arbitrary distance.
    let mut s = Solid::new(
        InitialParticles {
            positions: vec![
                DVec3::ZERO,
                DVec3::new(l0, 0.0, 0.0),
                DVec3::new(2.0 * l0, 0.0, 0.0),
            ],
            velocities: vec![
                DVec3::ZERO,
                DVec3::new(0.0, 0.5, 0.0),
                DVec3::new(0.3, -0.2, 0.1),
            ],
            radii: vec![r, r, r],
            density: 3000.0,
        },
        Scheme::Gear6,
        0.05e-3,
        vec![beam([0, 1])],
        StepParams {
            dt: 1e-9,
            rule: BreakRule::Plastic,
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
    s.particles
        .rotation
        .set_velocity(2, DVec3::new(1e4, -3e4, 2e4));
    for _ in 0..500 {
        s.step();
    }
    assert!(s.particles.orientation[2].angle_between(DQuat::IDENTITY) > 1e-3);
    s.add_beam(beam([1, 2]));
    assert_eq!(s.beams.len(), 2);
    // The new beam's loads in the state it was created in (rest state =
    // creation state, docs/model.md §4): zero to round-off.
    let p = &s.particles;
    let loads = beam_loads(
        &s.beams.rest[1],
        &s.beams.stiffness[1],
        p.translation.x[1],
        p.translation.x[2],
        p.orientation[1],
        p.orientation[2],
    );
    assert!(loads.strain.abs() < 1e-13, "strain {}", loads.strain);
    assert!(
        loads.theta_i.length() < 1e-13 && loads.theta_j.length() < 1e-13,
        "{loads:?}"
    );
    assert!(loads.twist.abs() < 1e-13);
    assert!(
        loads.force_j.length() < 1e-13 * stiffness.axial,
        "{loads:?}"
    );
    // And the old beam is unaffected: it is still loaded by the motion.
    assert!(s.beams.state[0].theta_i > 1e-5, "{:?}", s.beams.state[0]);
}
