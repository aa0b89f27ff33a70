//! The 3D beam against beam theory and the invariances it must have
//! (docs/experiments.md, Validation, 3D geometry and forces: 3D beam).

use glam::{DQuat, DVec3};
use shatter_3d::beam::{BeamRest, BeamStiffness, BendingCoefficients, beam_loads};

const E: f64 = 6.0e9;
const G: f64 = 2.5e9;
const D: f64 = 0.5e-3;
const L: f64 = 0.49e-3;

fn stiffness(c: BendingCoefficients) -> BeamStiffness {
    BeamStiffness::circular(E, G, D, L, c)
}

fn section() -> (f64, f64, f64) {
    let pi = std::f64::consts::PI;
    (
        pi * D * D / 4.0,
        pi * D.powi(4) / 64.0,
        pi * D.powi(4) / 32.0,
    )
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// A generic bonded pair: skewed axis, non-trivial body orientations.
fn pair() -> (DVec3, DVec3, DQuat, DQuat) {
    let x_i = DVec3::new(0.1e-3, -0.2e-3, 0.05e-3);
    let x_j = x_i + DVec3::new(0.3, 0.2, 0.35).normalize() * L;
    let q_i = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.7);
    let q_j = DQuat::from_axis_angle(DVec3::new(-0.3, 0.1, 1.0).normalize(), -1.9);
    (x_i, x_j, q_i, q_j)
}

#[test]
fn rigid_motions_give_no_load() {
    let (x_i, x_j, q_i, q_j) = pair();
    let rest = BeamRest::from_current(x_i, x_j, q_i, q_j);
    let k = stiffness(BendingCoefficients::EULER_BERNOULLI);
    // Scale of the loads for a unit deformation: E A (N) and E I / l (N m).
    let (area, inertia, _) = section();
    let f_scale = E * area;
    let m_scale = E * inertia / L;
    for (shift, angle, axis) in [
        (DVec3::ZERO, 0.0, DVec3::X),
        (DVec3::new(1e-3, -2e-3, 5e-4), 0.0, DVec3::X),
        (
            DVec3::new(1e-3, 0.0, 0.0),
            1e-3,
            DVec3::new(1.0, 1.0, 0.0).normalize(),
        ),
        (DVec3::ZERO, std::f64::consts::FRAC_PI_2, DVec3::Z),
        (
            DVec3::new(-3e-3, 1e-3, 2e-3),
            2.5,
            DVec3::new(0.2, -0.7, 0.4).normalize(),
        ),
    ] {
        let r = DQuat::from_axis_angle(axis, angle);
        let loads = beam_loads(
            &rest,
            &k,
            r * x_i + shift,
            r * x_j + shift,
            r * q_i,
            r * q_j,
        );
        // Rigid-body invariance (docs/model.md Appendix A): ε = θ = φ = 0 up to round-off.
        assert!(
            loads.force_j.length() < 1e-12 * f_scale,
            "{angle}: {:?}",
            loads.force_j
        );
        assert!(
            loads.moment_i.length() < 1e-12 * m_scale,
            "{angle}: {:?}",
            loads.moment_i
        );
        assert!(loads.moment_j.length() < 1e-12 * m_scale);
        assert!(loads.strain.abs() < 1e-12 && loads.twist.abs() < 1e-12);
    }
}

#[test]
fn rigid_motion_of_a_bonded_cluster_gives_no_load() {
    // A small tetrahedral cluster with all six bonds.
    let x = [
        DVec3::ZERO,
        DVec3::new(L, 0.0, 0.0),
        DVec3::new(0.5 * L, 0.8 * L, 0.0),
        DVec3::new(0.5 * L, 0.3 * L, 0.8 * L),
    ];
    let q: Vec<DQuat> = (0..4)
        .map(|i| DQuat::from_axis_angle(DVec3::new(1.0, i as f64, 0.3).normalize(), 0.4 * i as f64))
        .collect();
    let k = stiffness(BendingCoefficients::EULER_BERNOULLI);
    let (area, _, _) = section();
    let r = DQuat::from_axis_angle(DVec3::new(0.3, -0.4, 0.8).normalize(), 1.1);
    let shift = DVec3::new(2e-3, -1e-3, 4e-3);
    for a in 0..4 {
        for b in a + 1..4 {
            let rest = BeamRest::from_current(x[a], x[b], q[a], q[b]);
            let l = beam_loads(
                &rest,
                &k,
                r * x[a] + shift,
                r * x[b] + shift,
                r * q[a],
                r * q[b],
            );
            assert!(l.force_j.length() < 1e-12 * E * area);
            assert!(l.energy.abs() < 1e-12 * E * area * L);
        }
    }
}

/// Beam along x from i at the origin (clamped) to j at (L, 0, 0).
fn cantilever() -> (BeamRest, DVec3, DVec3) {
    let x_i = DVec3::ZERO;
    let x_j = DVec3::new(L, 0.0, 0.0);
    (
        BeamRest::from_current(x_i, x_j, DQuat::IDENTITY, DQuat::IDENTITY),
        x_i,
        x_j,
    )
}

#[test]
fn axial_stiffness_is_ea_over_l() {
    let (rest, x_i, x_j) = cantilever();
    let k = stiffness(BendingCoefficients::EULER_BERNOULLI);
    let (area, _, _) = section();
    let delta = 1e-9;
    let loads = beam_loads(
        &rest,
        &k,
        x_i,
        x_j + DVec3::X * delta,
        DQuat::IDENTITY,
        DQuat::IDENTITY,
    );
    // Hooke: F = E A δ / l₀ (docs/model.md §3.3).
    assert!(rel(-loads.force_j.x, E * area * delta / L) < 1e-6);
    assert!(loads.moment_i.length() == 0.0 && loads.moment_j.length() == 0.0);
}

#[test]
fn cantilever_tip_force_matches_euler_bernoulli() {
    let (rest, x_i, x_j) = cantilever();
    let k = stiffness(BendingCoefficients::EULER_BERNOULLI);
    let (_, inertia, _) = section();
    let p = 1e-4; // N, small: geometric nonlinearity of order δ/l stays below 1e-7
    // Beam theory (Gere & Timoshenko, Mechanics of Materials, cantilever with a
    // tip load): tip deflection P l³/(3EI), tip rotation P l²/(2EI).
    let deflection = p * L.powi(3) / (3.0 * E * inertia);
    let rotation = p * L * L / (2.0 * E * inertia);
    let tip = x_j + DVec3::Y * deflection;
    let q_j = DQuat::from_rotation_z(rotation);
    let loads = beam_loads(&rest, &k, x_i, tip, DQuat::IDENTITY, q_j);
    // In that state the beam's reaction on the tip balances the applied load: F_j = −P ŷ, M_j = 0.
    assert!(rel(-loads.force_j.y, p) < 1e-6, "{:?}", loads.force_j);
    assert!(loads.force_j.x.abs() < 1e-6 * p);
    assert!(
        loads.moment_j.length() < 1e-6 * p * L,
        "{:?}",
        loads.moment_j
    );
    // The beam passes the moment of the tip load, l x̂ × P ŷ = P l ẑ, to the clamp (statics).
    assert!(rel(loads.moment_i.z, p * L) < 1e-6, "{:?}", loads.moment_i);
}

#[test]
fn cantilever_tip_moment_matches_euler_bernoulli() {
    let (rest, x_i, x_j) = cantilever();
    let k = stiffness(BendingCoefficients::EULER_BERNOULLI);
    let (_, inertia, _) = section();
    let m = 1e-8; // N m
    // Beam theory: a tip moment M gives deflection M l²/(2EI), rotation M l/(EI).
    let deflection = m * L * L / (2.0 * E * inertia);
    let rotation = m * L / (E * inertia);
    let loads = beam_loads(
        &rest,
        &k,
        x_i,
        x_j + DVec3::Y * deflection,
        DQuat::IDENTITY,
        DQuat::from_rotation_z(rotation),
    );
    // The beam's moment on the tip balances the applied one and no shear remains.
    assert!(rel(-loads.moment_j.z, m) < 1e-6, "{:?}", loads.moment_j);
    assert!(loads.force_j.length() < 1e-6 * m / L);
}

#[test]
fn torsion_matches_gj_over_l() {
    let (rest, x_i, x_j) = cantilever();
    let k = stiffness(BendingCoefficients::EULER_BERNOULLI);
    let (_, _, polar) = section();
    for twist in [1e-6, 1e-3, 0.3] {
        let loads = beam_loads(
            &rest,
            &k,
            x_i,
            x_j,
            DQuat::IDENTITY,
            DQuat::from_rotation_x(twist),
        );
        // Saint-Venant torsion of a circular shaft: T = G J φ / l.
        assert!(
            rel(-loads.moment_j.x, G * polar * twist / L) < 1e-6,
            "{twist}"
        );
        assert!(rel(loads.moment_i.x, G * polar * twist / L) < 1e-6);
        assert!(rel(loads.twist, twist) < 1e-12);
        assert!(loads.force_j.length() == 0.0);
    }
}

#[test]
fn timoshenko_cantilever_adds_shear_deflection() {
    let (rest, x_i, x_j) = cantilever();
    let kappa = 0.9;
    let phi = BeamStiffness::timoshenko_phi(E, G, kappa, D, L);
    let k = stiffness(BendingCoefficients::timoshenko(phi));
    let (area, inertia, _) = section();
    let p = 1e-4;
    // Timoshenko cantilever: δ = P l³/(3EI) + P l/(κ G A), tip rotation P l²/(2EI).
    let deflection = p * L.powi(3) / (3.0 * E * inertia) + p * L / (kappa * G * area);
    let rotation = p * L * L / (2.0 * E * inertia);
    let loads = beam_loads(
        &rest,
        &k,
        x_i,
        x_j + DVec3::Y * deflection,
        DQuat::IDENTITY,
        DQuat::from_rotation_z(rotation),
    );
    assert!(rel(-loads.force_j.y, p) < 1e-6, "{:?}", loads.force_j);
    assert!(
        loads.moment_j.length() < 1e-6 * p * L,
        "{:?}",
        loads.moment_j
    );
}

/// Deterministic pseudo-random numbers in [-1, 1) for the balance test.
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn loads_balance_for_any_deformation() {
    let (x_i, x_j, q_i, q_j) = pair();
    let rest = BeamRest::from_current(x_i, x_j, q_i, q_j);
    let mut s = 7u64;
    for coefficients in [
        BendingCoefficients::EULER_BERNOULLI,
        BendingCoefficients::HALF_STIFFNESS,
        BendingCoefficients::timoshenko(0.8),
    ] {
        let k = stiffness(coefficients);
        for _ in 0..200 {
            let mut v = || DVec3::new(noise(&mut s), noise(&mut s), noise(&mut s));
            let yi = x_i + v() * 0.05 * L;
            let yj = x_j + v() * 0.05 * L;
            let ri = DQuat::from_scaled_axis(v() * 0.2) * q_i;
            let rj = DQuat::from_scaled_axis(v() * 0.2) * q_j;
            let l = beam_loads(&rest, &k, yi, yj, ri, rj);
            // Newton's third law holds by construction (F_i = −F_j); the moment about
            // the origin: x_i × F_i + x_j × F_j + M_i + M_j = 0 (angular momentum balance).
            let total = yi.cross(-l.force_j) + yj.cross(l.force_j) + l.moment_i + l.moment_j;
            let scale =
                l.force_j.length() * yj.length() + l.moment_i.length() + l.moment_j.length();
            assert!(total.length() <= 1e-13 * scale, "{total:?} vs {scale}");
        }
    }
}

#[test]
fn energy_is_consistent_with_the_loads() {
    // The generalised forces are −∂U/∂q for small deformations: check the axial and
    // the bending energy against ½ k x² of the analytic stiffness.
    let (rest, x_i, x_j) = cantilever();
    let k = stiffness(BendingCoefficients::EULER_BERNOULLI);
    let (area, inertia, polar) = section();
    let eps = 1e-4;
    let loads = beam_loads(
        &rest,
        &k,
        x_i,
        x_j * (1.0 + eps),
        DQuat::IDENTITY,
        DQuat::IDENTITY,
    );
    assert!(rel(loads.energy, 0.5 * E * area * L * eps * eps) < 1e-9);
    let t = 1e-4;
    let loads = beam_loads(
        &rest,
        &k,
        x_i,
        x_j,
        DQuat::from_rotation_z(t),
        DQuat::IDENTITY,
    );
    // One end rotated by θ relative to the chord: U = ½ (4EI/l) θ².
    assert!(rel(loads.energy, 2.0 * E * inertia / L * t * t) < 1e-6);
    let loads = beam_loads(
        &rest,
        &k,
        x_i,
        x_j,
        DQuat::IDENTITY,
        DQuat::from_rotation_x(t),
    );
    assert!(rel(loads.energy, 0.5 * G * polar / L * t * t) < 1e-6);
}
