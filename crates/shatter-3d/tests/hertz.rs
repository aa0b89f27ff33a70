//! Hertz contacts in the full time step against the analytic impact solution
//! (docs/experiments.md, Validation, 3D geometry and forces: Hertz).

use glam::DVec3;
use shatter_3d::contact::{ContactLaw, effective_modulus, hertz_contact_time, hertz_max_overlap};
use shatter_3d::solid::{InitialParticles, Plate, Solid, StepParams};
use shatter_core::breaking::BreakRule;
use shatter_core::integrator::Scheme;

const RADIUS: f64 = 0.25e-3;
const DENSITY: f64 = 3000.0;
const E_P: f64 = 3.0e9;
const NU_P: f64 = 0.2;

fn undamped() -> ContactLaw {
    ContactLaw {
        normal_damping: 0.0,
        tangential_damping: 0.0,
        friction_coefficient: 0.0,
        friction: false,
    }
}

fn mass() -> f64 {
    DENSITY * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3)
}

/// Result of one simulated collision.
struct Collision {
    max_overlap: f64,
    contact_time: f64,
    restitution: f64,
}

/// Steps `solid` until the overlap given by `overlap` has been positive and is
/// negative again; the end of contact is interpolated linearly within the step.
fn collide(
    mut solid: Solid,
    overlap: impl Fn(&Solid) -> f64,
    speed: impl Fn(&Solid) -> f64,
    v0: f64,
) -> Collision {
    let mut max_overlap: f64 = 0.0;
    let mut previous = overlap(&solid);
    for _ in 0..10_000_000 {
        solid.step();
        let now = overlap(&solid);
        max_overlap = max_overlap.max(now);
        if previous > 0.0 && now <= 0.0 {
            let fraction = previous / (previous - now);
            let contact_time = solid.time - solid.params.dt * (1.0 - fraction);
            return Collision {
                max_overlap,
                contact_time,
                restitution: speed(&solid) / v0,
            };
        }
        previous = now;
    }
    panic!("the contact did not end");
}

fn plate_solid(v: f64, law: ContactLaw, dt: f64) -> Solid {
    let plate = Plate {
        point: DVec3::ZERO,
        normal: DVec3::Z,
        e_star: effective_modulus(E_P, NU_P, 70e9, 0.3),
        law,
    };
    Solid::new(
        InitialParticles {
            positions: vec![DVec3::new(0.0, 0.0, RADIUS)],
            velocities: vec![DVec3::new(0.0, 0.0, -v)],
            radii: vec![RADIUS],
            density: DENSITY,
        },
        Scheme::Gear6,
        0.1 * RADIUS,
        Vec::new(),
        StepParams {
            dt,
            rule: BreakRule::Brittle,
            e_star: effective_modulus(E_P, NU_P, E_P, NU_P),
            law,
            plate: Some(plate),
        },
    )
}

#[test]
fn sphere_on_plate_matches_hertz_over_two_decades() {
    let e_star = effective_modulus(E_P, NU_P, 70e9, 0.3);
    for v in [1.0, 10.0, 100.0] {
        let t_c = hertz_contact_time(mass(), e_star, RADIUS, v);
        let xi = hertz_max_overlap(mass(), e_star, RADIUS, v);
        let solid = plate_solid(v, undamped(), t_c / 2000.0);
        let c = collide(
            solid,
            |s| RADIUS - s.particles.translation.x[0].z,
            |s| s.particles.translation.v[0].z,
            v,
        );
        // Hertz impact on a half-space (Johnson 1985, §11.1):
        // ξ_max = (15 m v²/(16 E* √R))^(2/5), t_c = 2.9432 ξ_max / v.
        assert!(
            (c.max_overlap / xi - 1.0).abs() < 0.01,
            "v = {v}: {} vs {xi}",
            c.max_overlap
        );
        assert!(
            (c.contact_time / t_c - 1.0).abs() < 0.01,
            "v = {v}: {} vs {t_c}",
            c.contact_time
        );
        // No damping: the rebound speed equals the impact speed (restitution 1).
        assert!(
            (c.restitution - 1.0).abs() < 1e-3,
            "v = {v}: e = {}",
            c.restitution
        );
    }
}

#[test]
fn two_spheres_match_hertz_over_two_decades() {
    let e_star = effective_modulus(E_P, NU_P, E_P, NU_P);
    let m_star = mass() / 2.0;
    let r_star = RADIUS / 2.0;
    for v in [1.0, 10.0, 100.0] {
        let t_c = hertz_contact_time(m_star, e_star, r_star, v);
        let xi = hertz_max_overlap(m_star, e_star, r_star, v);
        let solid = Solid::new(
            InitialParticles {
                positions: vec![DVec3::new(-RADIUS, 0.0, 0.0), DVec3::new(RADIUS, 0.0, 0.0)],
                velocities: vec![
                    DVec3::new(0.5 * v, 0.0, 0.0),
                    DVec3::new(-0.5 * v, 0.0, 0.0),
                ],
                radii: vec![RADIUS, RADIUS],
                density: DENSITY,
            },
            Scheme::Gear6,
            0.1 * RADIUS,
            Vec::new(),
            StepParams {
                dt: t_c / 2000.0,
                rule: BreakRule::Brittle,
                e_star,
                law: undamped(),
                plate: None,
            },
        );
        let gap = |s: &Solid| {
            let x = &s.particles.translation.x;
            2.0 * RADIUS - x[0].distance(x[1])
        };
        let c = collide(
            solid,
            gap,
            |s| s.particles.translation.v[1].x - s.particles.translation.v[0].x,
            v,
        );
        // Two spheres: the same solution with m* = m/2, R* = R/2 (Johnson 1985, §11.1).
        assert!((c.max_overlap / xi - 1.0).abs() < 0.01, "v = {v}");
        assert!((c.contact_time / t_c - 1.0).abs() < 0.01, "v = {v}");
        assert!(
            (c.restitution - 1.0).abs() < 1e-3,
            "v = {v}: e = {}",
            c.restitution
        );
    }
}

#[test]
fn damping_lowers_the_restitution() {
    let e_star = effective_modulus(E_P, NU_P, 70e9, 0.3);
    let v = 10.0;
    let t_c = hertz_contact_time(mass(), e_star, RADIUS, v);
    let mut law = undamped();
    // γ_n t_c ≈ 0.2: a clearly inelastic contact.
    law.normal_damping = 0.2 / t_c;
    let c = collide(
        plate_solid(v, law, t_c / 2000.0),
        |s| RADIUS - s.particles.translation.x[0].z,
        |s| s.particles.translation.v[0].z,
        v,
    );
    assert!(
        c.restitution < 0.95 && c.restitution > 0.3,
        "e = {}",
        c.restitution
    );
}
