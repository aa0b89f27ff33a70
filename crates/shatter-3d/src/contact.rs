//! Hertz contacts between unbonded spheres and between a sphere and the plate
//! (docs/model.md §3.2).
//!
//! Sign convention: every function returns the loads **on particle i** (the
//! first argument); particle j receives the opposite force and its own torque.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Effective modulus of two elastic bodies.
///
/// # Model
/// 1/E* = (1 − ν_i²)/E_i + (1 − ν_j²)/E_j  (Pa). Johnson, *Contact Mechanics*
/// (1985), eq. 4.22; docs/model.md §3.2.
#[inline]
pub fn effective_modulus(e_i: f64, nu_i: f64, e_j: f64, nu_j: f64) -> f64 {
    1.0 / ((1.0 - nu_i * nu_i) / e_i + (1.0 - nu_j * nu_j) / e_j)
}

/// Effective radius R* = R_i R_j / (R_i + R_j) (m); a plate has R_j = ∞, R* = R_i.
#[inline]
pub fn effective_radius(r_i: f64, r_j: f64) -> f64 {
    r_i * r_j / (r_i + r_j)
}

/// Magnitude of the elastic Hertz force for an overlap ξ > 0 (N).
///
/// # Model
/// F = (4/3) E* √R* ξ^(3/2). Johnson (1985) eq. 4.23; docs/model.md §3.2.
#[inline]
pub fn hertz_force(overlap: f64, e_star: f64, r_star: f64) -> f64 {
    if overlap <= 0.0 {
        return 0.0;
    }
    4.0 / 3.0 * e_star * r_star.sqrt() * overlap * overlap.sqrt()
}

/// Elastic energy stored in a Hertz contact (J): U = (8/15) E* √R* ξ^(5/2),
/// the integral of [`hertz_force`] over the overlap.
#[inline]
pub fn hertz_energy(overlap: f64, e_star: f64, r_star: f64) -> f64 {
    if overlap <= 0.0 {
        return 0.0;
    }
    8.0 / 15.0 * e_star * r_star.sqrt() * overlap * overlap * overlap.sqrt()
}

/// Parameters of one contact law (sphere–sphere or sphere–plate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Normal damping rate γ_n (1/s).
    pub normal_damping: f64,
    /// Tangential damping rate γ_t (1/s).
    pub tangential_damping: f64,
    /// Coulomb coefficient μ (1).
    pub friction_coefficient: f64,
    /// Whether tangential friction acts at all.
    pub friction: bool,
}

/// Loads of one contact on particle i, and the power dissipated by it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactLoads {
    /// Force on i (N); j receives −force.
    pub force: DVec3,
    /// Torque on i (N m).
    pub torque_i: DVec3,
    /// Torque on j (N m).
    pub torque_j: DVec3,
    /// Power drained by damping and friction (W, ≥ 0 up to round-off).
    pub dissipation: f64,
    /// Elastic energy of the overlap (J).
    pub energy: f64,
}

/// Kinematic state of one sphere at a contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereState {
    pub position: DVec3,
    pub velocity: DVec3,
    pub spin: DVec3,
    pub radius: f64,
    pub mass: f64,
}

/// Hertz contact between two unbonded spheres i and j.
///
/// # Model
/// With n = (x_i − x_j)/|x_i − x_j| (from j to i) and ξ = R_i + R_j − |x_i − x_j|:
/// - elastic: F_r = (4/3) E* √R* ξ^(3/2) n;
/// - normal damping: F_d = −γ_n m* (v_ij·n) n, m* = m_i m_j/(m_i + m_j);
/// - friction: F_s = −min(γ_t m* |v_s|, μ |F_N|) v̂_s with F_N = F_r + F_d along n
///   (the Coulomb cap is μ times the normal force, **\[resolved\]** in docs/model.md §3.2) and
///   v_s = v_ij − (v_ij·n) n − (R_i ω_i + R_j ω_j) × n, the slip of the surfaces
///   at the contact point;
/// - F_s acts at the contact point: torque on i = (−R_i n) × F_s, on j = (R_j n) × (−F_s).
///
/// Returns zero loads when the spheres do not overlap.
#[inline]
pub fn sphere_sphere(
    a: &SphereState,
    b: &SphereState,
    e_star: f64,
    law: &ContactLaw,
) -> ContactLoads {
    let d = a.position - b.position;
    let dist = d.length();
    let overlap = a.radius + b.radius - dist;
    if overlap <= 0.0 || dist == 0.0 {
        return ContactLoads::default();
    }
    let n = d / dist;
    let r_star = effective_radius(a.radius, b.radius);
    let m_star = a.mass * b.mass / (a.mass + b.mass);
    let v = a.velocity - b.velocity;
    let vn = v.dot(n);
    let elastic = hertz_force(overlap, e_star, r_star);
    let damping = -law.normal_damping * m_star * vn;
    let normal = elastic + damping;
    let mut force = normal * n;
    let mut dissipation = -damping * vn;
    let mut torque_i = DVec3::ZERO;
    let mut torque_j = DVec3::ZERO;
    if law.friction {
        let slip = v - vn * n - (a.radius * a.spin + b.radius * b.spin).cross(n);
        let slip_speed = slip.length();
        if slip_speed > 0.0 {
            let magnitude = (law.tangential_damping * m_star * slip_speed)
                .min(law.friction_coefficient * normal.abs());
            let tangential = -magnitude * (slip / slip_speed);
            force += tangential;
            torque_i = (-a.radius * n).cross(tangential);
            torque_j = (b.radius * n).cross(-tangential);
            dissipation += magnitude * slip_speed;
        }
    }
    ContactLoads {
        force,
        torque_i,
        torque_j,
        dissipation,
        energy: hertz_energy(overlap, e_star, r_star),
    }
}

/// Hertz contact of sphere i with a rigid plane through `point` with unit
/// `normal` pointing into the half-space of the particles.
///
/// # Model
/// ξ = R_i − (x_i − p)·n̂; the same law as [`sphere_sphere`] with R* = R_i and
/// m* = m_i, and the plate at rest (docs/model.md §3.2). The torque on the plate is
/// not needed and is returned as zero in `torque_j`.
#[inline]
pub fn sphere_plate(
    a: &SphereState,
    point: DVec3,
    normal: DVec3,
    e_star: f64,
    law: &ContactLaw,
) -> ContactLoads {
    let overlap = a.radius - (a.position - point).dot(normal);
    if overlap <= 0.0 {
        return ContactLoads::default();
    }
    let n = normal;
    let vn = a.velocity.dot(n);
    let elastic = hertz_force(overlap, e_star, a.radius);
    let damping = -law.normal_damping * a.mass * vn;
    let normal_force = elastic + damping;
    let mut force = normal_force * n;
    let mut dissipation = -damping * vn;
    let mut torque_i = DVec3::ZERO;
    if law.friction {
        let slip = a.velocity - vn * n - (a.radius * a.spin).cross(n);
        let slip_speed = slip.length();
        if slip_speed > 0.0 {
            let magnitude = (law.tangential_damping * a.mass * slip_speed)
                .min(law.friction_coefficient * normal_force.abs());
            let tangential = -magnitude * (slip / slip_speed);
            force += tangential;
            torque_i = (-a.radius * n).cross(tangential);
            dissipation += magnitude * slip_speed;
        }
    }
    ContactLoads {
        force,
        torque_i,
        torque_j: DVec3::ZERO,
        dissipation,
        energy: hertz_energy(overlap, e_star, a.radius),
    }
}

/// Maximum overlap of an undamped Hertz impact at speed v (m).
///
/// # Model
/// Energy balance ½ m* v² = (8/15) E* √R* ξ_max^(5/2) gives
/// ξ_max = (15 m* v² / (16 E* √R*))^(2/5). Johnson (1985) §11.1.
pub fn hertz_max_overlap(m_star: f64, e_star: f64, r_star: f64, v: f64) -> f64 {
    (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4)
}

/// Duration of an undamped Hertz impact at speed v (s).
///
/// # Model
/// t_c = 2 (ξ_max / v) ∫₀¹ dx / √(1 − x^(5/2)) = 2.943 ξ_max / v. Johnson (1985) §11.1;
/// the integral equals √π Γ(7/5)/Γ(9/10) = 1.4716376.
pub fn hertz_contact_time(m_star: f64, e_star: f64, r_star: f64, v: f64) -> f64 {
    const HALF_FACTOR: f64 = 1.471_637_592_162_353;
    2.0 * HALF_FACTOR * hertz_max_overlap(m_star, e_star, r_star, v) / v
}
