//! The co-rotational 2D Timoshenko beam between the centroids of two bonded
//! polygons (docs/model.md §2.3 and Appendix A, 2D).
//!
//! The rest state is the state at construction, so a beam is stress-free when
//! made and a rigid motion of the pair, of any size, leaves it unloaded. The loads
//! follow from the elongation l − l₀ and the end rotations θ_i, θ_j relative to
//! the current chord.
//!
//! Sign convention: angles and torques counter-clockwise positive (about +ẑ);
//! `force_i` is the force **on** polygon i, `force_j = −force_i`.

use crate::polygon::cross;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// The angle wrapped to (−π, π] (rad).
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    if angle.abs() < PI {
        // Already inside, the usual case, without the rounding below; + 0.0
        // turns −0 into +0 as that does.
        return angle + 0.0;
    }
    let wrapped = angle - TAU * (angle / TAU).round();
    // round() sends ±π to either end; (−π, π] keeps +π.
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// The material of the beams.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeamMaterial2 {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Shear modulus G (Pa); docs/model.md §2.3 takes G = E/2 (b = 2a).
    pub shear_modulus: f64,
    /// Out-of-plane thickness t (m); docs/model.md §2.6: t = l_p.
    pub thickness: f64,
}

/// The stiffness constants of one beam (docs/model.md §2.3). `repr(C)`: part
/// of [`BeamRest2`]'s eight numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct BeamStiffness2 {
    /// α = 1/a = E S / l₀, the axial stiffness (N/m).
    pub alpha: f64,
    /// β = 1/(b + c/12), the transverse (shear) stiffness (N/m).
    pub beta: f64,
    /// δ = β (b/c + 1/3) (N/m); δ l₀² is the rotational stiffness of one end.
    pub delta: f64,
}

impl BeamStiffness2 {
    /// The constants of a beam of rest length l₀ whose cross-section is the
    /// shared Voronoi edge of length w.
    ///
    /// # Model
    /// docs/model.md §2.3 with §2.6 (thickness t) and §6, item 13: section area
    /// S = w t (m²) and second moment I = t w³/12 (m⁴), the rectangle w × t
    /// bending in the plane. (§2.3 writes I = t·S³/12 with S "the length of the
    /// shared edge"; with S = w t that would be m⁷, so S there is the edge
    /// length w.) Then a = l₀/(E S), b = l₀/(G S), c = l₀³/(E I) (m/N) and
    /// α = 1/a, β = 1/(b + c/12), δ = β (b/c + 1/3). β = 12EI/(l₀³(1 + Φ)) with
    /// Φ = 12EI/(G S l₀²): the Timoshenko beam with shear coefficient κ = 1.
    pub fn timoshenko(material: &BeamMaterial2, edge_length: f64, rest_length: f64) -> Self {
        let (e, g, t) = (
            material.youngs_modulus,
            material.shear_modulus,
            material.thickness,
        );
        let l = rest_length;
        let area = edge_length * t;
        let second_moment = t * edge_length.powi(3) / 12.0;
        let b = l / (g * area);
        let c = l.powi(3) / (e * second_moment);
        let beta = 1.0 / (b + c / 12.0);
        BeamStiffness2 {
            // E S / l₀ rather than 1/a: the same number without a double rounding.
            alpha: e * area / l,
            beta,
            delta: beta * (b / c + 1.0 / 3.0),
        }
    }
}

/// Position and rotation of one beam end: the polygon's centroid (m) and its
/// angle φ (rad, counter-clockwise, unwrapped).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BeamEnd2 {
    pub position: DVec2,
    pub angle: f64,
}

/// A beam's rest state and constants, taken from the state at its creation.
/// `repr(C)`: the SIMD kernel loads it as eight numbers ([`BeamRest2::as_array`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct BeamRest2 {
    /// l₀ (m).
    pub rest_length: f64,
    /// Unit chord n₀ = (x_j − x_i)/l₀ at creation.
    pub rest_direction: DVec2,
    /// φ_i and φ_j at creation (rad).
    pub rest_angle_i: f64,
    pub rest_angle_j: f64,
    pub stiffness: BeamStiffness2,
}

impl BeamRest2 {
    /// l₀, n₀ (x, y), φ_i⁰, φ_j⁰, α, β, δ as eight numbers.
    #[inline(always)]
    pub fn as_array(&self) -> &[f64; 8] {
        const _: () = assert!(size_of::<BeamRest2>() == 8 * 8);
        // SAFETY: repr(C) of f64, DVec2 (repr(C), two f64), two f64 and
        // BeamStiffness2 (repr(C), three f64): 64 bytes (checked above),
        // eight f64 in this order without padding.
        unsafe { &*(self as *const BeamRest2).cast::<[f64; 8]>() }
    }

    /// The stress-free beam between ends i and j in their current state, with
    /// the section of a shared edge of length `edge_length` (m).
    /// Panics when the ends coincide.
    pub fn from_current(
        end_i: &BeamEnd2,
        end_j: &BeamEnd2,
        edge_length: f64,
        material: &BeamMaterial2,
    ) -> BeamRest2 {
        let chord = end_j.position - end_i.position;
        let rest_length = chord.length();
        assert!(rest_length > 0.0, "a beam needs two distinct ends");
        BeamRest2 {
            rest_length,
            rest_direction: chord / rest_length,
            rest_angle_i: end_i.angle,
            rest_angle_j: end_j.angle,
            stiffness: BeamStiffness2::timoshenko(material, edge_length, rest_length),
        }
    }
}

/// The loads of one beam and the measures the breaking rule needs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BeamLoads2 {
    /// Force on i (N).
    pub force_i: DVec2,
    /// Force on j (N), = −force_i.
    pub force_j: DVec2,
    /// Moment on i (N m).
    pub torque_i: f64,
    /// Moment on j (N m).
    pub torque_j: f64,
    /// Current length l (m).
    pub length: f64,
    /// Axial strain ε = (l − l₀)/l₀.
    pub strain: f64,
    /// End rotations relative to the chord, θ_i and θ_j (rad, in (−π, π]); the
    /// breaking rule uses Θ = |θ|.
    pub theta_i: f64,
    pub theta_j: f64,
    /// Elastic energy held by the beam (J), released when it breaks.
    pub energy: f64,
}

impl BeamLoads2 {
    /// max(Θ_i, Θ_j) = max(|θ_i|, |θ_j|), the rotation term of the breaking rule
    /// (docs/model.md §1.2; `shatter_core::breaking::breaking_index`).
    #[inline]
    pub fn theta_max(&self) -> f64 {
        self.theta_i.abs().max(self.theta_j.abs())
    }
}

/// The loads of a co-rotational Timoshenko beam on its two ends.
///
/// # Model
/// docs/model.md Appendix A (2D) with the constants of §2.3 ([`BeamStiffness2`]):
/// l = |x_j − x_i|, n = (x_j − x_i)/l, t = ẑ × n, ψ = the signed angle from n₀
/// to n (the chord's rotation since creation), θ_i = φ_i − φ_i⁰ − ψ and
/// θ_j = φ_j − φ_j⁰ − ψ wrapped to (−π, π];
///
/// - axial: F_j = −α (l − l₀) n;
/// - bending: M_i = −δ l₀² θ_i − (β l₀²/2 − δ l₀²) θ_j,
///   M_j = −δ l₀² θ_j − (β l₀²/2 − δ l₀²) θ_i (the **\[resolved\]** sign of
///   §2.3: a rigid rotation, θ_i = θ_j = 0, gives no moment);
/// - shear: F_j += −(M_i + M_j)/l · t = (β l₀²/(2l)) (θ_i + θ_j) t, so that
///   l n × F_j = −(M_i + M_j) ẑ exactly: the moments are balanced and the total
///   torque about any point vanishes; F_i = −F_j.
///
/// The constants use l₀ and the shear the current l, so the loads are exactly
/// minus the gradient of the energy U = ½ α (l − l₀)² + ½ δ l₀² (θ_i² + θ_j²) +
/// (β l₀²/2 − δ l₀²) θ_i θ_j (J). At l = l₀ this is Appendix A as printed.
#[inline]
pub fn beam_loads(rest: &BeamRest2, end_i: &BeamEnd2, end_j: &BeamEnd2) -> BeamLoads2 {
    beam_loads_along(
        rest,
        end_i,
        end_j,
        &Chord::between(end_i.position, end_j.position),
    )
}

/// The signed angle ψ from the unit vector `n0` to the unit vector `n` (rad,
/// in (−π, π]): the rotation of a beam's chord since its creation.
///
/// # Model
/// ψ = atan2(n₀ × n, n₀ · n), which keeps the digits of small rotations. The
/// chords of intact beams turn little, and for |sin ψ| ≤ 1/32 (ψ < 1.8°,
/// cos ψ > 0) the series asin s = s + s³/6 + 3s⁵/40 + … + 63s¹¹/2816 of
/// s = n₀ × n leaves out less than 0.02 s¹³ < 2e-20 |s|, far below the
/// rounding: within an ulp or two of atan2 (the vectors are unit to an ulp),
/// without its library call or a division — a beam's loads are one chain of
/// dependent operations, and this was the longest link. Larger rotations
/// call atan2.
#[inline]
pub fn chord_rotation(n0: DVec2, n: DVec2) -> f64 {
    let (sin, cos) = (cross(n0, n), n0.dot(n));
    if cos > 0.0 && sin.abs() < crate::polygon::TINY_ANGLE {
        // What the series rounds to, without its subnormal powers.
        return sin;
    }
    if cos > 0.0 && sin.abs() <= 1.0 / 32.0 {
        // asin s = s + s³/6 + 3s⁵/40 + 5s⁷/112 + 35s⁹/1152 + 63s¹¹/2816 + …
        let s2 = sin * sin;
        let series = 1.0 / 6.0
            + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0 + s2 * (63.0 / 2816.0))));
        return sin + sin * s2 * series;
    }
    sin.atan2(cos)
}

/// The current chord of a beam, from end i to end j.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chord {
    /// Length l (m).
    pub length: f64,
    /// 1/l (1/m): one division for the shear and damping terms of a beam.
    pub inverse_length: f64,
    /// Unit direction n = (x_j − x_i)/l.
    pub direction: DVec2,
    /// Unit normal t = ẑ × n.
    pub normal: DVec2,
}

impl Chord {
    #[inline]
    pub fn between(x_i: DVec2, x_j: DVec2) -> Chord {
        let chord = x_j - x_i;
        let length = chord.length();
        // Divided, as the rest direction was: a beam at its creation state has
        // exactly the rest direction, so exactly no load.
        let direction = chord / length;
        let inverse_length = 1.0 / length;
        Chord {
            length,
            inverse_length,
            direction,
            normal: direction.perp(),
        }
    }
}

/// [`beam_loads`] with the chord of the ends already at hand (the damping of
/// the same beam needs it too).
#[inline]
pub fn beam_loads_along(
    rest: &BeamRest2,
    end_i: &BeamEnd2,
    end_j: &BeamEnd2,
    chord: &Chord,
) -> BeamLoads2 {
    let Chord {
        length,
        inverse_length,
        direction: n,
        normal: tangent,
    } = *chord;
    let psi = chord_rotation(rest.rest_direction, n);
    let theta_i = wrap_angle(end_i.angle - rest.rest_angle_i - psi);
    let theta_j = wrap_angle(end_j.angle - rest.rest_angle_j - psi);
    let BeamStiffness2 { alpha, beta, delta } = rest.stiffness;
    let l0 = rest.rest_length;
    let own = delta * l0 * l0;
    let other = 0.5 * beta * l0 * l0 - own;
    let torque_i = -own * theta_i - other * theta_j;
    let torque_j = -own * theta_j - other * theta_i;
    let elongation = length - l0;
    let force_j = -alpha * elongation * n - (torque_i + torque_j) * inverse_length * tangent;
    let energy = 0.5 * alpha * elongation * elongation
        + 0.5 * own * (theta_i * theta_i + theta_j * theta_j)
        + other * theta_i * theta_j;
    BeamLoads2 {
        force_i: -force_j,
        force_j,
        torque_i,
        torque_j,
        length,
        strain: elongation / l0,
        theta_i,
        theta_j,
        energy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chord_rotation_agrees_with_atan2_to_the_last_bits() {
        // Across the switch at sin ψ = 1/32 and down to tiny rotations.
        let mut angles = vec![
            0.0, 1e-300, -1e-12, 3e-7, -0.031, 0.0312, 0.0313, 0.5, -2.0, 3.1,
        ];
        angles.extend((1..2000).map(|k| 0.04 * ((k as f64) * 0.618).sin() / k as f64));
        // Chords normalised as the loads do (not exactly unit), about one
        // rest direction also normalised from a chord.
        let chord0 = DVec2::new(0.7312e-3, -0.4477e-3);
        let n0 = chord0 / chord0.length();
        for psi in angles {
            let chord = DVec2::from_angle(psi).rotate(chord0) * (1.0 + 1e-3 * psi);
            let n = chord / chord.length();
            let exact = cross(n0, n).atan2(n0.dot(n));
            let fast = chord_rotation(n0, n);
            let ulp = f64::EPSILON * exact.abs().max(f64::MIN_POSITIVE);
            assert!(
                (fast - exact).abs() <= 2.0 * ulp,
                "psi {psi}: {fast} vs atan2 {exact}"
            );
        }
    }
}
