//! The co-rotational 2D Timoshenko beam (docs/model.md §2.3, Appendix A 2D;
//! docs/experiments.md, Validation "2D geometry and forces"): rigid-body invariance, the resolved
//! moment sign, the cantilever of beam theory, the axial stiffness, momentum
//! balance and consistency with the elastic energy.

use glam::DVec2;
use shatter_2d::beam::{
    BeamEnd2, BeamLoads2, BeamMaterial2, BeamRest2, BeamStiffness2, beam_loads, wrap_angle,
};
use shatter_2d::polygon::cross;
use std::f64::consts::{FRAC_PI_2, PI};

/// docs/model.md §2.6 defaults: E = 10 GPa, G = E/2, t = l_p = 1 mm.
const MATERIAL: BeamMaterial2 = BeamMaterial2 {
    youngs_modulus: 1e10,
    shear_modulus: 5e9,
    thickness: 1e-3,
};

fn end(x: f64, y: f64, angle: f64) -> BeamEnd2 {
    BeamEnd2 {
        position: DVec2::new(x, y),
        angle,
    }
}

/// A beam of a typical Voronoi pair: centroids 1 mm apart, along a slanted
/// chord, with a 0.6 mm shared edge and non-zero rest angles.
fn typical() -> (BeamRest2, BeamEnd2, BeamEnd2) {
    let i = end(2.0e-3, 1.0e-3, 0.3);
    let j = end(2.0e-3 + 0.8e-3, 1.0e-3 + 0.6e-3, -1.2);
    (BeamRest2::from_current(&i, &j, 0.6e-3, &MATERIAL), i, j)
}

/// Load scales of the beam: force α l₀ (N), moment α l₀² (N m).
fn scales(rest: &BeamRest2) -> (f64, f64) {
    let l = rest.rest_length;
    (rest.stiffness.alpha * l, rest.stiffness.alpha * l * l)
}

fn assert_unloaded(loads: &BeamLoads2, rest: &BeamRest2, what: &str) {
    // Round-off of l and of the angles: ~1e-16 relative, so 1e-12 of the scale.
    let (force, moment) = scales(rest);
    assert!(loads.force_i.length() <= 1e-12 * force, "{what}: {loads:?}");
    assert!(loads.force_j.length() <= 1e-12 * force, "{what}: {loads:?}");
    assert!(loads.torque_i.abs() <= 1e-12 * moment, "{what}: {loads:?}");
    assert!(loads.torque_j.abs() <= 1e-12 * moment, "{what}: {loads:?}");
    assert!(
        loads.strain.abs() <= 1e-13 && loads.theta_i.abs() <= 1e-13,
        "{what}"
    );
    assert!(loads.theta_j.abs() <= 1e-13, "{what}");
}

/// The pair moved rigidly: rotated by `angle` about `pivot`, then translated.
fn rigid(e: &BeamEnd2, pivot: DVec2, angle: f64, shift: DVec2) -> BeamEnd2 {
    BeamEnd2 {
        position: pivot + DVec2::from_angle(angle).rotate(e.position - pivot) + shift,
        angle: e.angle + angle,
    }
}

#[test]
fn stress_free_at_construction() {
    let (rest, i, j) = typical();
    let loads = beam_loads(&rest, &i, &j);
    assert_eq!(loads.force_i, DVec2::ZERO);
    assert_eq!(
        (loads.torque_i, loads.torque_j, loads.energy),
        (0.0, 0.0, 0.0)
    );
}

#[test]
fn rigid_translation_gives_no_load() {
    let (rest, i, j) = typical();
    let shift = DVec2::new(-3.7e-3, 12.5e-3);
    let loads = beam_loads(
        &rest,
        &rigid(&i, DVec2::ZERO, 0.0, shift),
        &rigid(&j, DVec2::ZERO, 0.0, shift),
    );
    assert_unloaded(&loads, &rest, "translation");
}

#[test]
fn rigid_rotation_small_and_large_gives_no_load() {
    // [resolved] docs/model.md §2.3: with the standard Timoshenko sign a rigid rotation
    // produces no moment, for any angle (the frame turns with the chord).
    let (rest, i, j) = typical();
    let pivot = DVec2::new(5.0e-3, -2.0e-3);
    let shift = DVec2::new(1e-4, 2e-4);
    for angle in [
        1e-6,
        1e-3,
        0.3,
        FRAC_PI_2,
        -FRAC_PI_2,
        3.0,
        PI,
        -2.5,
        2.0 * PI + 0.4,
        -7.0,
    ] {
        let loads = beam_loads(
            &rest,
            &rigid(&i, pivot, angle, shift),
            &rigid(&j, pivot, angle, shift),
        );
        assert_unloaded(&loads, &rest, &format!("rotation {angle}"));
    }
}

/// docs/model.md §2.3 as printed, in the rest frame of a beam along +x, for small
/// displacements u and absolute end rotations Θ; `printed_sign` = +1 takes the
/// thesis' `+ l Θ^j`, −1 the resolved `− l Θ^j`. Returns (F_x^i, F_y^i, M^i).
fn section_2_3(
    stiffness: &BeamStiffness2,
    l: f64,
    u_i: DVec2,
    u_j: DVec2,
    theta_i: f64,
    theta_j: f64,
    printed_sign: f64,
) -> (f64, f64, f64) {
    let BeamStiffness2 { alpha, beta, delta } = *stiffness;
    let fx = alpha * (u_j.x - u_i.x);
    let fy = beta * (u_j.y - u_i.y) - beta * l / 2.0 * (theta_i + theta_j);
    let m = beta * l / 2.0 * (u_j.y - u_i.y + printed_sign * l * theta_j)
        + delta * l * l * (theta_j - theta_i);
    (fx, fy, m)
}

#[test]
fn the_moment_sign_decided_by_a_rigid_rotation() {
    // A small rigid rotation φ of a beam along x: u_y^j − u_y^i = l φ, Θ^i = Θ^j = φ.
    let l = 1e-3;
    let i = end(0.0, 0.0, 0.0);
    let j = end(l, 0.0, 0.0);
    let rest = BeamRest2::from_current(&i, &j, 0.7e-3, &MATERIAL);
    let phi = 1e-6;
    let (_, moment_scale) = scales(&rest);
    let (_, fy, resolved) = section_2_3(
        &rest.stiffness,
        l,
        DVec2::ZERO,
        DVec2::new(0.0, l * phi),
        phi,
        phi,
        -1.0,
    );
    let (_, _, printed) = section_2_3(
        &rest.stiffness,
        l,
        DVec2::ZERO,
        DVec2::new(0.0, l * phi),
        phi,
        phi,
        1.0,
    );
    assert!(resolved.abs() <= 1e-12 * moment_scale * phi);
    assert!(fy.abs() <= 1e-12 * rest.stiffness.alpha * l * phi);
    // The printed sign gives β l² φ: unphysical, and far above round-off.
    assert!((printed - rest.stiffness.beta * l * l * phi).abs() <= 1e-9 * printed.abs());
}

#[test]
fn small_deformations_follow_the_linear_loads_of_section_2_3() {
    // Appendix A linearised about the rest state is §2.3 with the resolved sign.
    let l = 1e-3;
    let i0 = end(0.0, 0.0, 0.0);
    let j0 = end(l, 0.0, 0.0);
    let rest = BeamRest2::from_current(&i0, &j0, 0.7e-3, &MATERIAL);
    let h = 1e-7; // relative size of the deformation: non-linear terms ~1e-7
    let cases = [
        (DVec2::new(0.3, -0.2), DVec2::new(-0.5, 0.9), 0.4, -0.7),
        (DVec2::ZERO, DVec2::new(0.0, 1.0), 0.0, 0.0),
        (DVec2::ZERO, DVec2::ZERO, 1.0, 0.0),
        (DVec2::ZERO, DVec2::ZERO, 0.0, 1.0),
        (DVec2::new(1.0, 0.0), DVec2::ZERO, 0.0, 0.0),
    ];
    for (u_i, u_j, t_i, t_j) in cases {
        let (u_i, u_j, t_i, t_j) = (u_i * h * l, u_j * h * l, t_i * h, t_j * h);
        let loads = beam_loads(&rest, &end(u_i.x, u_i.y, t_i), &end(l + u_j.x, u_j.y, t_j));
        let (fx, fy, m) = section_2_3(&rest.stiffness, l, u_i, u_j, t_i, t_j, -1.0);
        let (force, moment) = scales(&rest);
        assert!(
            (loads.force_i.x - fx).abs() <= 1e-6 * force * h,
            "{loads:?} vs {fx}"
        );
        assert!(
            (loads.force_i.y - fy).abs() <= 1e-6 * force * h,
            "{loads:?} vs {fy}"
        );
        assert!(
            (loads.torque_i - m).abs() <= 1e-6 * moment * h,
            "{loads:?} vs {m}"
        );
    }
}

#[test]
fn axial_stiffness_is_e_s_over_l() {
    // Reference: F = E S Δ/l₀, S = edge length × t (docs/model.md §2.3). Dyadic
    // positions make l − l₀ exact; α = E S / l₀ is one rounding from the truth.
    let (l0, delta, w) = (0.5, 2.0f64.powi(-20), 0.25);
    let i = end(0.0, 0.0, 0.0);
    let j = end(l0, 0.0, 0.0);
    let rest = BeamRest2::from_current(&i, &j, w, &MATERIAL);
    for stretch in [delta, -delta, 64.0 * delta] {
        let loads = beam_loads(&rest, &i, &end(l0 + stretch, 0.0, 0.0));
        let expected = MATERIAL.youngs_modulus * w * MATERIAL.thickness * stretch / l0;
        assert!((loads.force_j.x + expected).abs() <= 2.0 * f64::EPSILON * expected.abs());
        assert_eq!(loads.force_j.y, 0.0);
        assert_eq!(loads.force_i, -loads.force_j);
        assert_eq!(loads.strain, stretch / l0);
        assert_eq!((loads.torque_i, loads.torque_j), (0.0, 0.0));
    }
}

/// Solves the 3 × 3 system J x = r by Cramer's rule.
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> [f64; 3] {
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut a = m;
        for row in 0..3 {
            a[row][k] = r[row];
        }
        *xk = det(a) / d;
    }
    x
}

#[test]
fn cantilever_tip_deflection_is_timoshenko() {
    // End i clamped (fixed position and angle), tip force P ⟂ the beam at j, free
    // tip moment. Reference (Timoshenko & Gere, Mechanics of Materials §9.11):
    // v = P l³/(3 E I) + P l/(κ G S). With b = l/(G S) in β = 1/(b + c/12) the
    // shear term carries no shear coefficient: κ = 1 (I = t w³/12, S = w t).
    let (l, w) = (1e-3, 0.6e-3);
    let material = MATERIAL;
    let clamped = end(0.0, 0.0, 0.0);
    let rest = BeamRest2::from_current(&clamped, &end(l, 0.0, 0.0), w, &material);
    let second_moment = material.thickness * w.powi(3) / 12.0;
    let area = w * material.thickness;
    let p = 1e-6 * rest.stiffness.beta * l; // deflection ~1e-6 l: geometric terms ~1e-12
    let expected = p * l.powi(3) / (3.0 * material.youngs_modulus * second_moment)
        + p * l / (material.shear_modulus * area);
    // Equilibrium of the tip: beam force on j + P ŷ = 0, beam moment on j = 0.
    let residual = |x: [f64; 3]| {
        let loads = beam_loads(&rest, &clamped, &end(l + x[0], x[1], x[2]));
        [loads.force_j.x, loads.force_j.y + p, loads.torque_j / l]
    };
    let mut x = [0.0; 3];
    for _ in 0..20 {
        let r = residual(x);
        let steps = [1e-9 * l, 1e-9 * l, 1e-9];
        let mut jacobian = [[0.0; 3]; 3];
        for k in 0..3 {
            let (mut plus, mut minus) = (x, x);
            plus[k] += steps[k];
            minus[k] -= steps[k];
            let (rp, rm) = (residual(plus), residual(minus));
            for row in 0..3 {
                jacobian[row][k] = (rp[row] - rm[row]) / (2.0 * steps[k]);
            }
        }
        let dx = solve3(jacobian, r);
        for k in 0..3 {
            x[k] -= dx[k];
        }
    }
    let r = residual(x);
    // Axially the residual is α times the round-off of l (~1e-19 m).
    let axial_round_off = 16.0 * f64::EPSILON * rest.stiffness.alpha * l;
    assert!(r[0].abs() <= axial_round_off, "residual {r:?}");
    assert!(
        r[1].abs() <= 1e-12 * p && r[2].abs() <= 1e-12 * p,
        "residual {r:?}"
    );
    let relative = (x[1] - expected).abs() / expected;
    assert!(
        relative <= 1e-6,
        "deflection {} vs {expected}: {relative:e}",
        x[1]
    );
    // Tip rotation of a cantilever: P l²/(2 E I) (the shear adds none).
    let slope = p * l * l / (2.0 * material.youngs_modulus * second_moment);
    assert!((x[2] - slope).abs() <= 1e-6 * slope);
}

#[test]
fn loads_balance_for_any_deformation() {
    // Linear and angular momentum: F_i + F_j = 0, and the torque about any point
    // vanishes, also for large deformations.
    let (rest, i, j) = typical();
    let (force, moment) = scales(&rest);
    let origin = DVec2::new(-0.3, 0.7);
    for (dx, dy, di, dj) in [
        (1e-5, -2e-5, 0.01, -0.02),
        (2e-4, 1e-4, 0.5, 0.9),
        (-1e-4, 3e-4, -2.0, 3.0),
    ] {
        let j2 = end(j.position.x + dx, j.position.y + dy, j.angle + dj);
        let i2 = end(i.position.x, i.position.y, i.angle + di);
        let loads = beam_loads(&rest, &i2, &j2);
        assert_eq!(loads.force_i + loads.force_j, DVec2::ZERO);
        let total = loads.torque_i
            + loads.torque_j
            + cross(i2.position - origin, loads.force_i)
            + cross(j2.position - origin, loads.force_j);
        let scale = moment + force * (i2.position - origin).length();
        assert!(total.abs() <= 1e-14 * scale, "{total} vs {scale}");
    }
}

#[test]
fn loads_are_minus_the_energy_gradient() {
    // HOOMD-style check: central differences of the energy against the loads.
    let (rest, i, j) = typical();
    let i = end(i.position.x + 1e-6, i.position.y - 2e-6, i.angle + 0.02);
    let j = end(j.position.x + 3e-6, j.position.y + 1e-6, j.angle - 0.05);
    let loads = beam_loads(&rest, &i, &j);
    let energy = |i: BeamEnd2, j: BeamEnd2| beam_loads(&rest, &i, &j).energy;
    let h = 1e-9;
    let (force, moment) = scales(&rest);
    let derivative = |f: &dyn Fn(f64) -> f64, step: f64| (f(step) - f(-step)) / (2.0 * step);
    let checks: [(f64, f64, f64); 6] = [
        (
            derivative(
                &|s| energy(end(i.position.x + s, i.position.y, i.angle), j),
                h,
            ),
            loads.force_i.x,
            force,
        ),
        (
            derivative(
                &|s| energy(end(i.position.x, i.position.y + s, i.angle), j),
                h,
            ),
            loads.force_i.y,
            force,
        ),
        (
            derivative(
                &|s| energy(i, end(j.position.x + s, j.position.y, j.angle)),
                h,
            ),
            loads.force_j.x,
            force,
        ),
        (
            derivative(
                &|s| energy(i, end(j.position.x, j.position.y + s, j.angle)),
                h,
            ),
            loads.force_j.y,
            force,
        ),
        (
            derivative(
                &|s| energy(end(i.position.x, i.position.y, i.angle + s), j),
                1e-6,
            ),
            loads.torque_i,
            moment,
        ),
        (
            derivative(
                &|s| energy(i, end(j.position.x, j.position.y, j.angle + s)),
                1e-6,
            ),
            loads.torque_j,
            moment,
        ),
    ];
    for (k, (gradient, load, scale)) in checks.into_iter().enumerate() {
        assert!(
            (gradient + load).abs() <= 1e-6 * scale * 1e-2,
            "component {k}: {gradient} vs {load}"
        );
    }
}

#[test]
fn stiffness_constants_of_section_2_3() {
    // a = l/(ES), b = l/(GS), c = l³/(EI), β = 1/(b + c/12), δ = β(b/c + 1/3);
    // with G = E/2, b = 2a (docs/model.md §2.3).
    let (l, w) = (1.1e-3, 0.4e-3);
    let s = w * MATERIAL.thickness;
    let i_moment = MATERIAL.thickness * w.powi(3) / 12.0;
    let a = l / (MATERIAL.youngs_modulus * s);
    let b = l / (MATERIAL.shear_modulus * s);
    let c = l.powi(3) / (MATERIAL.youngs_modulus * i_moment);
    assert!((b - 2.0 * a).abs() <= 1e-15 * b);
    let k = BeamStiffness2::timoshenko(&MATERIAL, w, l);
    assert!((k.alpha - 1.0 / a).abs() <= 1e-15 * k.alpha);
    assert!((k.beta - 1.0 / (b + c / 12.0)).abs() <= 1e-15 * k.beta);
    assert!((k.delta - k.beta * (b / c + 1.0 / 3.0)).abs() <= 1e-15 * k.delta);
}

#[test]
fn angles_wrap_into_minus_pi_pi() {
    assert_eq!(wrap_angle(PI), PI);
    assert_eq!(wrap_angle(-PI), PI);
    assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-15);
    assert!((wrap_angle(0.5 - 4.0 * PI) - 0.5).abs() < 1e-14);
    assert!((wrap_angle(-0.5 + 2.0 * PI) + 0.5).abs() < 1e-15);
    for k in -50..50 {
        let a = wrap_angle(k as f64 * 0.37);
        assert!(a > -PI && a <= PI);
    }
}
