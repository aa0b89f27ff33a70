//! Several 2D beams at once: the beam law of [`crate::beam::beam_loads_along`]
//! and the damping of [`crate::solid::beam_damping_loads_along`] written over
//! a lane type ([`Real`]: `f64`, or [`F64x4`], four beams per AVX register),
//! bit for bit the scalar law.
//!
//! Why it is exact: every lane performs the IEEE-754 operations of the scalar
//! law, in the same order (no multiply–add is fused; glam's `DVec2` operations
//! are written out component by component as glam evaluates them). The law's
//! branches become lane masks: the chord rotation ψ by its small-angle series
//! (|sin ψ| ≤ 1/32, cos ψ > 0; below 2⁻²⁷ the sine itself, selected per lane)
//! and the end angles inside (−π, π) without a wrap. A beam outside them is
//! recomputed by the scalar law, so the result never depends on which kernel
//! ran. `crates/shatter-2d/tests/lanes.rs` checks lane against scalar bits.

use glam::DVec2;

use crate::beam::BeamRest2;
use crate::polygon::TINY_ANGLE;
use std::f64::consts::PI;

#[cfg(target_arch = "x86_64")]
pub use shatter_core::lanes::F64x4;
pub use shatter_core::lanes::Real;

/// A 2-vector of lanes.
#[derive(Clone, Copy, Debug)]
pub struct V2<T> {
    pub x: T,
    pub y: T,
}

impl<T: Real> V2<T> {
    /// Lane `l` is `v(l)`.
    #[inline(always)]
    pub fn load<'a>(v: impl Fn(usize) -> &'a DVec2) -> V2<T> {
        let [x, y] = T::load_rows(|l| v(l).as_ref());
        V2 { x, y }
    }

    /// x·x' + y·y', as glam's `dot`.
    #[inline(always)]
    fn dot(self, o: V2<T>) -> T {
        self.x * o.x + self.y * o.y
    }

    #[inline(always)]
    fn sub(self, o: V2<T>) -> V2<T> {
        V2 {
            x: self.x - o.x,
            y: self.y - o.y,
        }
    }
}

/// The rest states of `T::LANES` beams ([`BeamRest2`]).
#[derive(Clone, Copy, Debug)]
pub struct RestLanes2<T> {
    pub length: T,
    pub direction: V2<T>,
    pub angle_i: T,
    pub angle_j: T,
    pub alpha: T,
    pub beta: T,
    pub delta: T,
}

impl<T: Real> RestLanes2<T> {
    /// Lane `l` is `rest(l)`.
    #[inline(always)]
    pub fn load<'a>(rest: impl Fn(usize) -> &'a BeamRest2) -> RestLanes2<T> {
        let [length, nx, ny, angle_i, angle_j, alpha, beta, delta] =
            T::load_rows(|l| rest(l).as_array());
        RestLanes2 {
            length,
            direction: V2 { x: nx, y: ny },
            angle_i,
            angle_j,
            alpha,
            beta,
            delta,
        }
    }
}

/// The ends of `T::LANES` beams: positions, angles, and (for the damping)
/// velocities and angular velocities.
#[derive(Clone, Copy, Debug)]
pub struct EndLanes2<T> {
    pub x_i: V2<T>,
    pub x_j: V2<T>,
    pub phi_i: T,
    pub phi_j: T,
    pub v_i: V2<T>,
    pub v_j: V2<T>,
    pub w_i: T,
    pub w_j: T,
}

/// The loads of `T::LANES` beams on end i (the force on j is its negative)
/// and their deformation: the numbers the load loop stores.
#[derive(Clone, Copy, Debug)]
pub struct BeamLanes2<T> {
    /// force on i (x, y), torque on i, torque on j.
    pub load: [T; 4],
    /// strain, θ_i, θ_j, energy.
    pub state: [T; 4],
}

/// The loads of [`crate::beam::beam_loads_along`] plus, where `eta > 0`, the
/// damping of [`crate::solid::beam_damping_loads_along`], for `T::LANES`
/// beams; bit `l` of the mask is set where lane `l` stayed inside the ranges
/// of the module documentation (the other lanes must be recomputed by the
/// scalar law).
#[inline(always)]
pub fn beam_loads_lanes2<T: Real>(
    rest: &RestLanes2<T>,
    ends: &EndLanes2<T>,
    eta: f64,
) -> (BeamLanes2<T>, u32) {
    // Chord::between
    let chord = ends.x_j.sub(ends.x_i);
    let length = chord.dot(chord).sqrt();
    let n = V2 {
        x: chord.x / length,
        y: chord.y / length,
    };
    let inverse_length = T::splat(1.0) / length;
    let t = V2 { x: -n.y, y: n.x };
    // chord_rotation
    let n0 = rest.direction;
    let sin = n0.x * n.y - n0.y * n.x;
    let cos = n0.dot(n);
    let abs_sin = sin.abs();
    let tiny = T::splat(TINY_ANGLE);
    let ok_psi = cos.gt(T::splat(0.0)) & abs_sin.le(T::splat(1.0 / 32.0));
    let all = (1u32 << T::LANES) - 1;
    let psi = if tiny.gt(abs_sin) == all {
        sin
    } else {
        let s2 = sin * sin;
        let series = T::splat(1.0 / 6.0)
            + s2 * (T::splat(3.0 / 40.0)
                + s2 * (T::splat(5.0 / 112.0)
                    + s2 * (T::splat(35.0 / 1152.0) + s2 * T::splat(63.0 / 2816.0))));
        T::select_lt(abs_sin, tiny, sin, sin + sin * s2 * series)
    };
    // wrap_angle inside (−π, π): the angle + 0.
    let raw_i = ends.phi_i - rest.angle_i - psi;
    let raw_j = ends.phi_j - rest.angle_j - psi;
    let pi = T::splat(PI);
    let ok = ok_psi & pi.gt(raw_i.abs()) & pi.gt(raw_j.abs());
    let zero = T::splat(0.0);
    let (theta_i, theta_j) = (raw_i + zero, raw_j + zero);
    let l0 = rest.length;
    let own = rest.delta * l0 * l0;
    let other = T::splat(0.5) * rest.beta * l0 * l0 - own;
    let torque_i = -own * theta_i - other * theta_j;
    let torque_j = -own * theta_j - other * theta_i;
    let elongation = length - l0;
    let axial = -rest.alpha * elongation;
    let shear = (torque_i + torque_j) * inverse_length;
    let force_j = V2 {
        x: axial * n.x - shear * t.x,
        y: axial * n.y - shear * t.y,
    };
    let half = T::splat(0.5);
    let energy = half * rest.alpha * elongation * elongation
        + half * own * (theta_i * theta_i + theta_j * theta_j)
        + other * theta_i * theta_j;
    let strain = elongation / l0;
    let mut force_i = V2 {
        x: -force_j.x,
        y: -force_j.y,
    };
    let (mut load_i, mut load_j) = (torque_i, torque_j);
    if eta > 0.0 {
        let dv = ends.v_j.sub(ends.v_i);
        let psi_rate = dv.dot(t) * inverse_length;
        let (rate_i, rate_j) = (ends.w_i - psi_rate, ends.w_j - psi_rate);
        let minus_eta = T::splat(-eta);
        let damp_i = minus_eta * (own * rate_i + other * rate_j);
        let damp_j = minus_eta * (own * rate_j + other * rate_i);
        let axial = minus_eta * rest.alpha * dv.dot(n);
        let shear = (damp_i + damp_j) * inverse_length;
        let damp_force_j = V2 {
            x: axial * n.x - shear * t.x,
            y: axial * n.y - shear * t.y,
        };
        force_i = V2 {
            x: force_i.x + -damp_force_j.x,
            y: force_i.y + -damp_force_j.y,
        };
        load_i = load_i + damp_i;
        load_j = load_j + damp_j;
    }
    (
        BeamLanes2 {
            load: [force_i.x, force_i.y, load_i, load_j],
            state: [strain, theta_i, theta_j, energy],
        },
        ok,
    )
}
