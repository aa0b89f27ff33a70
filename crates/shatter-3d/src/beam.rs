//! The co-rotational 3D beam between two bonded spheres (docs/model.md §3.3 and
//! Appendix A).
//!
//! A beam stores its rest state in the body frames of its two particles, so a
//! rigid motion of the pair leaves it unloaded; the loads follow from the strain
//! ε, the end rotations θ_i, θ_j relative to the current chord, and the twist φ.

use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// The bending/shear coefficients (k₁, k₂, k₃) of the beam law: moments
/// M_i = −(EI/l₀)(k₁ θ_i + k₂ θ_j), M_j = −(EI/l₀)(k₂ θ_i + k₁ θ_j) and shear
/// F_j = (EI/(l₀ l)) k₃ (θ_i + θ_j) × n. Balance needs k₃ = k₁ + k₂.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct BendingCoefficients {
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
}

impl BendingCoefficients {
    /// Textbook Euler–Bernoulli stiffness (4, 2, 6) (Przemieniecki, *Theory of
    /// Matrix Structural Analysis*, 1968, §5.4).
    pub const EULER_BERNOULLI: BendingCoefficients = BendingCoefficients {
        k1: 4.0,
        k2: 2.0,
        k3: 6.0,
    };
    /// The half-stiffness variant (2, 1, 3), the default (docs/model.md §3.3, §6 item 5).
    pub const HALF_STIFFNESS: BendingCoefficients = BendingCoefficients {
        k1: 2.0,
        k2: 1.0,
        k3: 3.0,
    };

    /// Timoshenko beam: (4 + Φ, 2 − Φ, 6)/(1 + Φ), Φ = 12 E I / (κ G A l²)
    /// (Przemieniecki 1968, eq. 5.117; docs/model.md Appendix A).
    pub fn timoshenko(phi: f64) -> BendingCoefficients {
        BendingCoefficients {
            k1: (4.0 + phi) / (1.0 + phi),
            k2: (2.0 - phi) / (1.0 + phi),
            k3: 6.0 / (1.0 + phi),
        }
    }
}

/// Stiffness constants of one beam, derived once from its section and rest length.
/// `repr(C)`: [`BeamStiffness::as_array`] reads it as six numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct BeamStiffness {
    /// Axial force per unit strain E_b A (N).
    pub axial: f64,
    /// Bending stiffness E_b I / l₀ (N m).
    pub bending: f64,
    /// Torsion stiffness G_b J / l₀ (N m).
    pub torsion: f64,
    pub coefficients: BendingCoefficients,
}

impl BeamStiffness {
    /// The six numbers in memory order: axial, bending, torsion, k₁, k₂, k₃
    /// (the SIMD load of `crate::lanes`).
    #[inline(always)]
    pub fn as_array(&self) -> &[f64; 6] {
        const _: () = assert!(size_of::<BeamStiffness>() == 6 * 8);
        // SAFETY: repr(C) of f64 fields and a repr(C) struct of three f64,
        // 48 bytes (checked above), so no padding: six f64 in this order.
        unsafe { &*(self as *const BeamStiffness).cast::<[f64; 6]>() }
    }

    /// Circular section of diameter d: A = πd²/4, I = πd⁴/64, J = πd⁴/32
    /// (docs/model.md §3.3).
    pub fn circular(
        youngs_modulus: f64,
        shear_modulus: f64,
        diameter: f64,
        rest_length: f64,
        coefficients: BendingCoefficients,
    ) -> BeamStiffness {
        let pi = std::f64::consts::PI;
        let area = pi * diameter * diameter / 4.0;
        let second_moment = pi * diameter.powi(4) / 64.0;
        let polar_moment = pi * diameter.powi(4) / 32.0;
        BeamStiffness {
            axial: youngs_modulus * area,
            bending: youngs_modulus * second_moment / rest_length,
            torsion: shear_modulus * polar_moment / rest_length,
            coefficients,
        }
    }

    /// Timoshenko shear parameter Φ = 12 E I / (κ G A l²) of a circular section.
    pub fn timoshenko_phi(
        youngs_modulus: f64,
        shear_modulus: f64,
        shear_coefficient: f64,
        diameter: f64,
        length: f64,
    ) -> f64 {
        // I/A = d²/16 for a circle.
        12.0 * youngs_modulus * diameter * diameter
            / 16.0
            / (shear_coefficient * shear_modulus * length * length)
    }
}

/// How a beam's bending coefficients follow from its rest length.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum CoefficientLaw {
    /// The same coefficients for every length (Euler–Bernoulli, half stiffness).
    Fixed(BendingCoefficients),
    /// Timoshenko coefficients from Φ(l₀) with the shear coefficient κ.
    Timoshenko { shear_coefficient: f64 },
}

/// What every beam of a solid is made of: the section and the law of its
/// bending coefficients. A beam of any rest length follows from it, which is
/// what healing needs (docs/model.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeamMaterial {
    /// Young's modulus E_b (Pa).
    pub youngs_modulus: f64,
    /// Shear modulus G_b (Pa).
    pub shear_modulus: f64,
    /// Beam diameter d (m).
    pub diameter: f64,
    pub law: CoefficientLaw,
}

impl BeamMaterial {
    /// The bending coefficients of a beam of rest length `rest_length` (m).
    pub fn coefficients(&self, rest_length: f64) -> BendingCoefficients {
        match self.law {
            CoefficientLaw::Fixed(c) => c,
            CoefficientLaw::Timoshenko { shear_coefficient } => {
                BendingCoefficients::timoshenko(BeamStiffness::timoshenko_phi(
                    self.youngs_modulus,
                    self.shear_modulus,
                    shear_coefficient,
                    self.diameter,
                    rest_length,
                ))
            }
        }
    }

    /// The stiffness of a circular beam of rest length `rest_length` (m).
    pub fn stiffness(&self, rest_length: f64) -> BeamStiffness {
        BeamStiffness::circular(
            self.youngs_modulus,
            self.shear_modulus,
            self.diameter,
            rest_length,
            self.coefficients(rest_length),
        )
    }
}

/// The rest state of a beam, in the body frames of its particles.
/// `repr(C)`: [`BeamRest::as_array`] reads it as 13 numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct BeamRest {
    /// Rest length l₀ (m).
    pub length: f64,
    /// Bond direction n₀ in the body frame of i, a_i^b = R_iᵀ n₀.
    pub axis_i: DVec3,
    /// Bond direction n₀ in the body frame of j, a_j^b = R_jᵀ n₀.
    pub axis_j: DVec3,
    /// Reference vector p₀ ⟂ n₀ in the body frame of i.
    pub reference_i: DVec3,
    /// Reference vector p₀ in the body frame of j.
    pub reference_j: DVec3,
}

impl BeamRest {
    /// The 13 numbers in memory order: l₀, a_i^b, a_j^b, p_i^b, p_j^b (the
    /// SIMD load of `crate::lanes`).
    #[inline(always)]
    pub fn as_array(&self) -> &[f64; 13] {
        const _: () = assert!(size_of::<BeamRest>() == 13 * 8);
        // SAFETY: repr(C) of an f64 and four DVec3 (repr(C), three f64),
        // 104 bytes (checked above), so no padding: 13 f64 in this order.
        unsafe { &*(self as *const BeamRest).cast::<[f64; 13]>() }
    }

    /// The rest state of a beam created now, so that the current state is
    /// stress-free (docs/model.md §3.3: rest state = construction state).
    pub fn from_current(x_i: DVec3, x_j: DVec3, q_i: DQuat, q_j: DQuat) -> BeamRest {
        let d = x_j - x_i;
        let length = d.length();
        let n0 = d / length;
        let p0 = n0.any_orthonormal_vector();
        let inv_i = q_i.conjugate();
        let inv_j = q_j.conjugate();
        BeamRest {
            length,
            axis_i: inv_i * n0,
            axis_j: inv_j * n0,
            reference_i: inv_i * p0,
            reference_j: inv_j * p0,
        }
    }
}

/// The deformation measures and loads of a beam.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BeamLoads {
    /// Force on j (N); i receives −force_j.
    pub force_j: DVec3,
    /// Moment on i (N m).
    pub moment_i: DVec3,
    /// Moment on j (N m).
    pub moment_j: DVec3,
    /// Axial strain ε = (l − l₀)/l₀.
    pub strain: f64,
    /// End rotation of i relative to the chord (rad, ⟂ chord).
    pub theta_i: DVec3,
    /// End rotation of j relative to the chord (rad).
    pub theta_j: DVec3,
    /// Twist of j relative to i about the chord (rad).
    pub twist: f64,
    /// Elastic energy (J).
    pub energy: f64,
}

/// atan2(y, x), exact to round-off, fast for the small angles of intact beams.
///
/// For x > 0 and |y| ≤ x/20 the Taylor series of atan(y/x) to t¹¹ is used: its
/// remainder t¹³/13 < 1e−18 |t| is below the rounding of f64. libm's atan2 costs
/// as much as the rest of the beam law, and nearly every call has a small angle.
#[inline]
pub fn small_angle_atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 && y.abs() <= 0.05 * x {
        let t = y / x;
        t * atan_over_t(t * t)
    } else {
        y.atan2(x)
    }
}

/// The rotation vector that takes the unit vector `from` onto the unit vector
/// `to` by the smallest rotation: angle(from → to) · unit(from × to).
///
/// With c = from × to and cos = from·to, the angle is atan(|c|/cos); for the
/// small angles of intact beams (|c| ≤ cos/20) the series of atan(t)/t in
/// t² = |c|²/cos² gives the vector without a square root or libm call
/// (remainder below 1e−18 relative, see [`small_angle_atan2`]).
#[inline]
pub fn rotation_between(from: DVec3, to: DVec3) -> DVec3 {
    let c = from.cross(to);
    let s2 = c.length_squared();
    let cos = from.dot(to);
    if cos > 0.0 && s2 <= 0.0025 * cos * cos {
        let inv = 1.0 / cos;
        let t2 = s2 * inv * inv;
        return c * (inv * atan_over_t(t2));
    }
    let s = s2.sqrt();
    if s < 1e-300 {
        return DVec3::ZERO;
    }
    c * (s.atan2(cos) / s)
}

/// atan(t)/t as a series in t² for t² ≤ 1/400: 1 − t²/3 + t⁴/5 − … − t¹⁰/11.
#[inline]
fn atan_over_t(t2: f64) -> f64 {
    1.0 - t2
        * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 * (1.0 / 7.0 - t2 * (1.0 / 9.0 - t2 * (1.0 / 11.0)))))
}

/// Rotates `v` by the smallest rotation that takes unit `from` onto unit `to`
/// (Rodrigues' formula, without building a quaternion).
#[inline]
fn carry(v: DVec3, from: DVec3, to: DVec3) -> DVec3 {
    let c = from.cross(to);
    let cos = from.dot(to);
    // R v = v cosα + (k × v) sinα + k (k·v)(1 − cosα) with k sinα = c:
    // (1 − cosα)/sin²α = 1/(1 + cosα).
    v * cos + c.cross(v) + c * (c.dot(v) / (1.0 + cos))
}

/// Loads of the co-rotational beam (docs/model.md Appendix A).
///
/// # Model
/// l = |x_j − x_i|, n = (x_j − x_i)/l, ε = (l − l₀)/l₀; current end directions
/// a_i = R_i a_i^b, a_j = R_j a_j^b; θ_i = angle(n → a_i)·unit(n × a_i), likewise
/// θ_j; φ = signed angle about n from p_i to p_j after carrying each onto the
/// plane ⟂ n by the smallest rotation taking a_i (a_j) onto n.
///
/// - axial: F_j = −E A ε n
/// - bending: M_i = −(EI/l₀)(k₁ θ_i + k₂ θ_j), M_j = −(EI/l₀)(k₂ θ_i + k₁ θ_j)
/// - shear: F_j += (EI/(l₀ l)) k₃ (θ_i + θ_j) × n, so that l n × F_j = −(M_i + M_j)
///   exactly (linear and angular momentum balance to round-off)
/// - torsion: M_i += (G J/l₀) φ n, M_j −= (G J/l₀) φ n
///
/// Energy: ½ E A l₀ ε² + (EI/l₀)(k₁/2 θ_i² + k₂ θ_i·θ_j + k₁/2 θ_j²) + ½ (GJ/l₀) φ².
/// (k₁, k₂, k₃) = (4, 2, 6) is the Euler–Bernoulli beam; see [`BendingCoefficients`].
#[inline]
pub fn beam_loads(
    rest: &BeamRest,
    stiffness: &BeamStiffness,
    x_i: DVec3,
    x_j: DVec3,
    q_i: DQuat,
    q_j: DQuat,
) -> BeamLoads {
    beam_loads_rotated(
        rest,
        stiffness,
        x_i,
        x_j,
        &DMat3::from_quat(q_i),
        &DMat3::from_quat(q_j),
    )
}

/// [`beam_loads`] with the particles' orientations given as rotation matrices,
/// which the time step computes once per particle rather than once per beam end.
#[inline]
pub fn beam_loads_rotated(
    rest: &BeamRest,
    stiffness: &BeamStiffness,
    x_i: DVec3,
    x_j: DVec3,
    r_i: &DMat3,
    r_j: &DMat3,
) -> BeamLoads {
    let d = x_j - x_i;
    let l = d.length();
    let n = d / l;
    let strain = (l - rest.length) / rest.length;
    let a_i = *r_i * rest.axis_i;
    let a_j = *r_j * rest.axis_j;
    let theta_i = rotation_between(n, a_i);
    let theta_j = rotation_between(n, a_j);
    let p_i = carry(*r_i * rest.reference_i, a_i, n);
    let p_j = carry(*r_j * rest.reference_j, a_j, n);
    let twist = small_angle_atan2(p_i.cross(p_j).dot(n), p_i.dot(p_j));

    let BendingCoefficients { k1, k2, k3 } = stiffness.coefficients;
    let kb = stiffness.bending;
    let mut force_j = -stiffness.axial * strain * n;
    force_j += (kb * k3 / l) * (theta_i + theta_j).cross(n);
    let torsion = stiffness.torsion * twist * n;
    let moment_i = -kb * (k1 * theta_i + k2 * theta_j) + torsion;
    let moment_j = -kb * (k2 * theta_i + k1 * theta_j) - torsion;
    let energy = 0.5 * stiffness.axial * rest.length * strain * strain
        + kb * (0.5 * k1 * (theta_i.length_squared() + theta_j.length_squared())
            + k2 * theta_i.dot(theta_j))
        + 0.5 * stiffness.torsion * twist * twist;
    BeamLoads {
        force_j,
        moment_i,
        moment_j,
        strain,
        theta_i,
        theta_j,
        twist,
        energy,
    }
}
