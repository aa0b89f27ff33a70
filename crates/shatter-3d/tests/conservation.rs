//! Conservation in an undamped bonded cluster (docs/experiments.md, Validation, 3D geometry and
//! forces: Conservation).

use glam::DVec3;
use shatter_3d::beam::{BeamStiffness, BendingCoefficients};
use shatter_3d::bonds::bond_pairs;
use shatter_3d::contact::{ContactLaw, effective_modulus};
use shatter_3d::packing::{PackingParams, bimodal_sphere_packing};
use shatter_3d::solid::{InitialParticles, NewBeam, Solid, StepParams};
use shatter_core::breaking::BreakRule;
use shatter_core::integrator::Scheme;
use shatter_core::rng::{Streams, normal};

/// A small bonded sphere (R = 1.5 mm, ~140 particles), unbreakable, undamped,
/// with random particle velocities of 0.1 m/s.
fn cluster(scheme: Scheme, dt: f64) -> Solid {
    let packing = bimodal_sphere_packing(&PackingParams {
        sample_radius: 1.5e-3,
        diameter_large: 0.5e-3,
        diameter_small: 0.475e-3,
        packing_fraction: 0.6,
        seed: 3,
    });
    let bonds = bond_pairs(&packing, 1.4);
    let mut rng = Streams::new(11).stream("velocities");
    let velocities: Vec<DVec3> = (0..packing.positions.len())
        .map(|_| DVec3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng)) * 0.1)
        .collect();
    let beams = bonds
        .iter()
        .map(|&(i, j)| {
            let l0 = packing.positions[i as usize].distance(packing.positions[j as usize]);
            NewBeam {
                ends: [i, j],
                stiffness: BeamStiffness::circular(
                    6e9,
                    2.5e9,
                    0.5e-3,
                    l0,
                    BendingCoefficients::EULER_BERNOULLI,
                ),
                strain_threshold: f64::INFINITY,
                theta_threshold: f64::INFINITY,
            }
        })
        .collect();
    Solid::new(
        InitialParticles {
            positions: packing.positions.clone(),
            velocities,
            radii: packing.radii.clone(),
            density: 3000.0,
        },
        scheme,
        0.05e-3,
        beams,
        StepParams {
            dt,
            rule: BreakRule::Brittle,
            e_star: effective_modulus(3e9, 0.2, 3e9, 0.2),
            law: ContactLaw {
                normal_damping: 0.0,
                tangential_damping: 0.0,
                friction_coefficient: 1.0,
                friction: true,
            },
            plate: None,
        },
    )
}

/// Largest relative deviation of the total energy over `duration`, measured
/// from the state after a burn-in of 2 µs. The burn-in matters for Gear: the
/// random start has zero higher derivatives although the third derivative
/// K v/m is not zero, and that start-up error would hide the scheme's order; a
/// run that starts from a stress-free uniform motion (the impact) has
/// consistent derivatives from the first step.
fn energy_drift(scheme: Scheme, dt: f64, duration: f64) -> f64 {
    let mut s = cluster(scheme, dt);
    for _ in 0..(2e-6 / dt).round() as u64 {
        s.step();
    }
    let e0 = s.kinetic_energy() + s.elastic_energy();
    let steps = (duration / dt).round() as u64;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        s.step();
        let e = s.kinetic_energy() + s.elastic_energy();
        worst = worst.max((e / e0 - 1.0).abs());
    }
    worst
}

#[test]
fn linear_and_angular_momentum_are_conserved() {
    let mut s = cluster(Scheme::Gear6, 1e-8);
    let p0 = s.momentum();
    let l0 = s.angular_momentum();
    let scale_p: f64 = (0..s.len())
        .map(|i| s.particles.mass[i] * s.particles.translation.v[i].length())
        .sum();
    for _ in 0..3000 {
        s.step();
    }
    // Forces are gathered from per-interaction loads with F_i = −F_j exactly, so
    // the momentum changes only by round-off (docs/experiments.md, Validation: 1e−12 relative).
    let dp = (s.momentum() - p0).length() / scale_p;
    assert!(dp < 1e-12, "relative momentum change {dp:e}");
    // Beam moments balance the shear forces (docs/model.md Appendix A); the
    // integrator is exact for no quantity quadratic in time, so this is looser.
    let scale_l = l0.length().max(scale_p * 1.5e-3);
    let dl = (s.angular_momentum() - l0).length() / scale_l;
    assert!(dl < 1e-6, "relative angular momentum change {dl:e}");
}

#[test]
fn energy_error_shrinks_with_dt_at_the_integrators_order() {
    // The fastest beam period here is ~0.4 µs; 2 µs covers several periods.
    let duration = 2e-6;
    let dt = 1e-8;
    let verlet = [
        energy_drift(Scheme::Verlet, dt, duration),
        energy_drift(Scheme::Verlet, dt / 2.0, duration),
    ];
    let gear = energy_drift(Scheme::Gear6, dt, duration);
    println!("energy drift: verlet {verlet:?}, gear6 {gear:e}");
    // Velocity Verlet is second order: halving dt divides the energy error by ≈ 4
    // (measured 1.0e-4 → 2.5e-5).
    let verlet_order = (verlet[0] / verlet[1]).log2();
    assert!(
        (verlet_order - 2.0).abs() < 0.3,
        "Verlet energy order {verlet_order}"
    );
    assert!(verlet[0] < 3e-4, "Verlet drift {}", verlet[0]);
    // Gear q = 6 is of higher order; at dt = 1e-8 s its error is far below
    // Verlet's (measured 5.5e-6 vs 1.0e-4). Below dt ≈ 5e-9 s it reaches a floor of
    // ~1e-6, so its own order is not asserted here (the oscillator test does that).
    assert!(gear < 2e-5, "Gear drift {gear}");
    assert!(
        gear < verlet[0] / 8.0,
        "Gear {gear} vs Verlet {}",
        verlet[0]
    );
}
