//! Scalar and vector aliases used across the models, and small rotation helpers.

pub use glam::{DMat3, DQuat, DVec2, DVec3};
use std::ops::{Add, AddAssign, Mul, Sub};

/// The floating-point type of all state: bond strains of 1e-4 on O(1) positions
/// lose digits in f32.
pub type Real = f64;

/// What the integrators need of a degree-of-freedom type: a vector space over f64.
/// Implemented for `f64` (2D angles), [`DVec2`] (2D positions) and [`DVec3`].
pub trait Vector:
    Copy
    + Send
    + Sync
    + Default
    + PartialEq
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + AddAssign
    + Mul<f64, Output = Self>
{
    /// Euclidean norm (absolute value for scalars).
    fn norm(self) -> f64;
}

impl Vector for f64 {
    #[inline]
    fn norm(self) -> f64 {
        self.abs()
    }
}
impl Vector for DVec2 {
    #[inline]
    fn norm(self) -> f64 {
        self.length()
    }
}
impl Vector for DVec3 {
    #[inline]
    fn norm(self) -> f64 {
        self.length()
    }
}

/// The rotation by the angle |φ| about the axis φ/|φ| (the exponential map of a
/// rotation vector), as a unit quaternion; identity for φ = 0.
///
/// # Model
/// q = (cos(|φ|/2), sin(|φ|/2) φ/|φ|), i.e. exp(½φ) for φ a pure quaternion;
/// φ in rad. Used to compose a lab-frame angular increment into an orientation,
/// q ← exp(½Δφ) ⊗ q (docs/model.md App. B). Below |φ| = 1e-4 both components come
/// from their Taylor series, whose first omitted terms are below 1e-26.
pub fn rotation_from_vector(phi: DVec3) -> DQuat {
    let angle2 = phi.length_squared();
    let (scalar, vector_factor) = if angle2 < 1e-8 {
        // cos(θ/2) = 1 − θ²/8 + θ⁴/384, sin(θ/2)/θ = 1/2 − θ²/48 + θ⁴/3840
        (
            1.0 - angle2 / 8.0 + angle2 * angle2 / 384.0,
            0.5 - angle2 / 48.0 + angle2 * angle2 / 3840.0,
        )
    } else {
        let angle = angle2.sqrt();
        let (s, c) = (0.5 * angle).sin_cos();
        (c, s / angle)
    };
    let v = phi * vector_factor;
    DQuat::from_xyzw(v.x, v.y, v.z, scalar)
}
