//! Several beams at once: the beam law of [`crate::beam`] written over a lane
//! type, so that one source serves one beam (`f64`) and four beams per SIMD
//! register ([`F64x4`], AVX2 on x86-64), bit for bit the same.
//!
//! Why it is exact: every lane performs the same IEEE-754 operations, in the same
//! order, as [`crate::beam::beam_loads_rotated`] does for one beam (additions,
//! multiplications, divisions and square roots are correctly rounded in SIMD as
//! in scalar code, and no multiply–add is fused). The law's small-angle branches
//! become lane masks; a beam whose angles leave the series' range is recomputed
//! by the scalar law, so the result never depends on which kernel ran.
//! `tests` check lane against scalar bits on random and on large-angle beams.

use std::ops::{Add, Neg, Sub};

use glam::{DMat3, DVec3};

use crate::beam::{BeamRest, BeamStiffness};

pub use shatter_core::lanes::Real;

/// A 3-vector of lanes; the operations keep glam's order of evaluation.
#[derive(Clone, Copy, Debug)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    /// Lane `l` is `v(l)`.
    #[inline(always)]
    pub fn load<'a>(v: impl Fn(usize) -> &'a DVec3) -> V3<T> {
        let [x, y, z] = T::load_rows(|l| v(l).as_ref());
        V3 { x, y, z }
    }
    /// (x·x' + y·y') + z·z', as `DVec3::dot`.
    #[inline(always)]
    pub fn dot(self, o: V3<T>) -> T {
        (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
    }
    #[inline(always)]
    pub fn length_squared(self) -> T {
        self.dot(self)
    }
    /// As `DVec3::cross`.
    #[inline(always)]
    pub fn cross(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }
    /// Every component times `s`.
    #[inline(always)]
    pub fn scale(self, s: T) -> V3<T> {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// Every component divided by `s`.
    #[inline(always)]
    pub fn divide(self, s: T) -> V3<T> {
        V3 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
}

impl<T: Real> Add for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn add(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn sub(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<T: Real> Neg for V3<T> {
    type Output = V3<T>;
    #[inline(always)]
    fn neg(self) -> V3<T> {
        V3 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

/// A 3×3 matrix of lanes by columns, as `DMat3`.
#[derive(Clone, Copy, Debug)]
pub struct M3<T> {
    pub x_axis: V3<T>,
    pub y_axis: V3<T>,
    pub z_axis: V3<T>,
}

impl<T: Real> M3<T> {
    /// Lane `l` is the matrix `m(l)`.
    #[inline(always)]
    pub fn load<'a>(m: impl Fn(usize) -> &'a DMat3) -> M3<T> {
        let [a, b, c, d, e, f, g, h, i] = T::load_rows(|l| m(l).as_ref());
        M3 {
            x_axis: V3 { x: a, y: b, z: c },
            y_axis: V3 { x: d, y: e, z: f },
            z_axis: V3 { x: g, y: h, z: i },
        }
    }
    /// (c₀ v_x + c₁ v_y) + c₂ v_z, as `DMat3::mul_vec3`.
    #[inline(always)]
    pub fn mul_vec3(&self, v: V3<T>) -> V3<T> {
        self.x_axis.scale(v.x) + self.y_axis.scale(v.y) + self.z_axis.scale(v.z)
    }
}

/// A beam's rest state, one beam per lane ([`BeamRest`]).
#[derive(Clone, Copy, Debug)]
pub struct RestLanes<T> {
    pub length: T,
    pub axis_i: V3<T>,
    pub axis_j: V3<T>,
    pub reference_i: V3<T>,
    pub reference_j: V3<T>,
}

impl<T: Real> RestLanes<T> {
    /// Lane `l` is `rest(l)`.
    #[inline(always)]
    pub fn load<'a>(rest: impl Fn(usize) -> &'a BeamRest) -> RestLanes<T> {
        let [length, a, b, c, d, e, f, g, h, i, j, k, m] = T::load_rows(|l| rest(l).as_array());
        let v = |x, y, z| V3 { x, y, z };
        RestLanes {
            length,
            axis_i: v(a, b, c),
            axis_j: v(d, e, f),
            reference_i: v(g, h, i),
            reference_j: v(j, k, m),
        }
    }
}

/// A beam's stiffness, one beam per lane ([`BeamStiffness`]).
#[derive(Clone, Copy, Debug)]
pub struct StiffnessLanes<T> {
    pub axial: T,
    pub bending: T,
    pub torsion: T,
    pub k1: T,
    pub k2: T,
    pub k3: T,
}

impl<T: Real> StiffnessLanes<T> {
    /// Lane `l` is `stiffness(l)`.
    #[inline(always)]
    pub fn load<'a>(stiffness: impl Fn(usize) -> &'a BeamStiffness) -> StiffnessLanes<T> {
        let [axial, bending, torsion, k1, k2, k3] = T::load_rows(|l| stiffness(l).as_array());
        StiffnessLanes {
            axial,
            bending,
            torsion,
            k1,
            k2,
            k3,
        }
    }
}

/// What the load loop keeps of a beam's loads, one beam per lane.
#[derive(Clone, Copy, Debug)]
pub struct LoadLanes<T> {
    pub force_j: V3<T>,
    pub moment_i: V3<T>,
    pub moment_j: V3<T>,
    pub strain: T,
    /// |θ_i|, |θ_j| (rad).
    pub theta_i: T,
    pub theta_j: T,
    pub energy: T,
}

/// atan(t)/t to t¹⁰, as `beam::atan_over_t`.
#[inline(always)]
fn atan_over_t<T: Real>(t2: T) -> T {
    let c = |v: f64| T::splat(v);
    c(1.0)
        - t2 * (c(1.0 / 3.0)
            - t2 * (c(1.0 / 5.0) - t2 * (c(1.0 / 7.0) - t2 * (c(1.0 / 9.0) - t2 * c(1.0 / 11.0)))))
}

/// The small-angle branch of `beam::rotation_between`, and the lanes where it
/// holds (cos > 0 and |c|² ≤ cos²/400).
#[inline(always)]
fn rotation_between<T: Real>(from: V3<T>, to: V3<T>) -> (V3<T>, u32) {
    let c = from.cross(to);
    let s2 = c.length_squared();
    let cos = from.dot(to);
    let ok = cos.gt(T::splat(0.0)) & s2.le(T::splat(0.0025) * cos * cos);
    let inv = T::splat(1.0) / cos;
    let t2 = s2 * inv * inv;
    (c.scale(inv * atan_over_t(t2)), ok)
}

/// `beam::carry`: v rotated by the smallest rotation taking `from` onto `to`.
#[inline(always)]
fn carry<T: Real>(v: V3<T>, from: V3<T>, to: V3<T>) -> V3<T> {
    let c = from.cross(to);
    let cos = from.dot(to);
    v.scale(cos) + c.cross(v) + c.scale(c.dot(v) / (T::splat(1.0) + cos))
}

/// The small-angle branch of `beam::small_angle_atan2`, and where it holds
/// (x > 0 and |y| ≤ x/20).
#[inline(always)]
fn small_angle_atan2<T: Real>(y: T, x: T) -> (T, u32) {
    let ok = x.gt(T::splat(0.0)) & y.abs().le(T::splat(0.05) * x);
    let t = y / x;
    (t * atan_over_t(t * t), ok)
}

/// [`crate::beam::beam_loads_rotated`] for one beam per lane, with the same
/// operations in the same order (see the module's documentation). Returns the
/// loads and the lanes where every angle is in the series' range; in the other
/// lanes the result is not the law's and the caller must use the scalar law.
#[inline(always)]
pub fn beam_loads_lanes<T: Real>(
    rest: &RestLanes<T>,
    stiffness: &StiffnessLanes<T>,
    x_i: V3<T>,
    x_j: V3<T>,
    r_i: &M3<T>,
    r_j: &M3<T>,
) -> (LoadLanes<T>, u32) {
    let d = x_j - x_i;
    let l = d.length_squared().sqrt();
    let n = d.divide(l);
    let strain = (l - rest.length) / rest.length;
    let a_i = r_i.mul_vec3(rest.axis_i);
    let a_j = r_j.mul_vec3(rest.axis_j);
    let (theta_i, ok_i) = rotation_between(n, a_i);
    let (theta_j, ok_j) = rotation_between(n, a_j);
    let p_i = carry(r_i.mul_vec3(rest.reference_i), a_i, n);
    let p_j = carry(r_j.mul_vec3(rest.reference_j), a_j, n);
    let (twist, ok_t) = small_angle_atan2(p_i.cross(p_j).dot(n), p_i.dot(p_j));

    let StiffnessLanes {
        axial,
        bending: kb,
        torsion,
        k1,
        k2,
        k3,
    } = *stiffness;
    let half = T::splat(0.5);
    let mut force_j = n.scale(-axial * strain);
    force_j = force_j + (theta_i + theta_j).cross(n).scale(kb * k3 / l);
    let torsion_v = n.scale(torsion * twist);
    let moment_i = (theta_i.scale(k1) + theta_j.scale(k2)).scale(-kb) + torsion_v;
    let moment_j = (theta_i.scale(k2) + theta_j.scale(k1)).scale(-kb) - torsion_v;
    let ti2 = theta_i.length_squared();
    let tj2 = theta_j.length_squared();
    let energy = half * axial * rest.length * strain * strain
        + kb * (half * k1 * (ti2 + tj2) + k2 * theta_i.dot(theta_j))
        + half * torsion * twist * twist;
    (
        LoadLanes {
            force_j,
            moment_i,
            moment_j,
            strain,
            theta_i: ti2.sqrt(),
            theta_j: tj2.sqrt(),
            energy,
        },
        ok_i & ok_j & ok_t,
    )
}

#[cfg(target_arch = "x86_64")]
pub use shatter_core::lanes::F64x4;
