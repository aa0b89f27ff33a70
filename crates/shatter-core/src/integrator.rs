//! Time integrators for second-order equations x'' = a(x, v, t): Gear
//! predictor–correctors with 4, 5 or 6 values and velocity Verlet (docs/model.md §1.1).
//!
//! A [`Dof`] holds one kind of degree of freedom for every element (positions,
//! 2D angles, or the 3D lab-frame angular displacement of docs/model.md App. B) as
//! structure-of-arrays. A time step is
//!
//! ```text
//! dof.predict(dt);              // x, v, a now hold the predicted state
//! let acc = forces(&dof.x, &dof.v) / mass;
//! dof.correct(dt, &acc);        // x, v, a now hold the corrected state
//! ```
//!
//! Every loop is per element, so the parallel loops give bit-identical results
//! for any number of threads.

use crate::math::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The integration scheme (docs/model.md §1.1). `Gear6` is the default of both models.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Gear predictor–corrector with 4 values (x, v, a, x''').
    Gear4,
    /// Gear predictor–corrector with 5 values.
    Gear5,
    /// Gear predictor–corrector with 6 values.
    #[default]
    Gear6,
    /// Velocity Verlet (kick–drift–kick).
    Verlet,
}

impl Scheme {
    /// How many time derivatives the scheme stores, x itself included
    /// (the Gear "q"; 3 for Verlet: x, v, a).
    pub fn values(self) -> usize {
        match self {
            Scheme::Gear4 => 4,
            Scheme::Gear5 => 5,
            Scheme::Gear6 => 6,
            Scheme::Verlet => 3,
        }
    }

    /// Gear corrector coefficients c_0..c_5 for second-order equations
    /// (Allen & Tildesley, docs/model.md §1.1 table); unused entries are zero.
    fn gear_coefficients(self) -> [f64; 6] {
        match self {
            Scheme::Gear4 => [1.0 / 6.0, 5.0 / 6.0, 1.0, 1.0 / 3.0, 0.0, 0.0],
            Scheme::Gear5 => [19.0 / 120.0, 3.0 / 4.0, 1.0, 1.0 / 2.0, 1.0 / 12.0, 0.0],
            Scheme::Gear6 => [
                3.0 / 16.0,
                251.0 / 360.0,
                1.0,
                11.0 / 18.0,
                1.0 / 6.0,
                1.0 / 60.0,
            ],
            Scheme::Verlet => [0.0; 6],
        }
    }
}

/// Below this many elements a loop runs on one thread: rayon's split overhead
/// would exceed the work.
const PAR_MIN_LEN: usize = 4096;

/// The third to fifth time derivatives of one element (unscaled; zero where the
/// scheme does not use them).
type Higher<V> = [V; 3];

/// One element's x, v, a and higher derivatives, as the zipped loops see them.
type GearItem<'a, V> = (((&'a mut V, &'a mut V), &'a mut V), &'a mut Higher<V>);

/// One set of degrees of freedom of all elements, with the time derivatives the
/// scheme needs.
///
/// `x`, `v` and `a` are the plain (unscaled) position, velocity and acceleration,
/// truthful after [`predict`](Self::predict) and after [`correct`](Self::correct).
/// They may be written between steps: `x` is the position itself (the 3D
/// rotation code resets the angular displacement `x[i]` to zero after composing
/// it into the quaternion, docs/model.md App. B); to change a velocity use
/// [`set_velocity`](Self::set_velocity), which also forgets the higher derivatives.
///
/// With [`Scheme::Verlet`], `v` after `predict` is the half-step velocity
/// v(t + dt/2) — the one velocity-dependent forces see — and after `correct` it
/// is v(t + dt).
///
/// Serialised whole, the higher derivatives included, so that a Gear run
/// resumed from a checkpoint predicts exactly as the uninterrupted one.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Dof<V: Vector> {
    pub x: Vec<V>,
    pub v: Vec<V>,
    pub a: Vec<V>,
    scheme: Scheme,
    /// x''', x'''' and x^(5) per element, unscaled so that dt may change between
    /// steps; empty for Verlet.
    higher: Vec<Higher<V>>,
}

impl<V: Vector> Dof<V> {
    /// Bytes held on the heap (the capacity of its arrays).
    pub fn heap_bytes(&self) -> usize {
        crate::heap_bytes(&self.x)
            + crate::heap_bytes(&self.v)
            + crate::heap_bytes(&self.a)
            + crate::heap_bytes(&self.higher)
    }

    /// Elements at positions `x` with velocities `v`; accelerations and higher
    /// derivatives zero (set the initial acceleration with
    /// [`init_acceleration`](Self::init_acceleration)).
    ///
    /// # Panics
    /// If `x` and `v` differ in length.
    pub fn new(scheme: Scheme, x: Vec<V>, v: Vec<V>) -> Self {
        assert_eq!(x.len(), v.len(), "Dof::new: x and v differ in length");
        let n = x.len();
        let higher = if scheme == Scheme::Verlet {
            Vec::new()
        } else {
            vec![[V::default(); 3]; n]
        };
        Dof {
            x,
            v,
            a: vec![V::default(); n],
            scheme,
            higher,
        }
    }

    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds an element at `x` with velocity `v` and zero higher derivatives.
    pub fn push(&mut self, x: V, v: V) {
        self.x.push(x);
        self.v.push(v);
        self.a.push(V::default());
        if self.scheme != Scheme::Verlet {
            self.higher.push([V::default(); 3]);
        }
    }

    /// Overwrites the velocity of element `i` (e.g. a prescribed plate speed) and
    /// zeroes its derivatives above the acceleration, which keeps its value.
    pub fn set_velocity(&mut self, i: usize, v: V) {
        self.v[i] = v;
        if let Some(h) = self.higher.get_mut(i) {
            *h = [V::default(); 3];
        }
    }

    /// Sets the time derivatives of element `i`: `derivs[k]` is the k-th
    /// derivative (x, v, a, x''', …). Entries beyond what the scheme stores
    /// ([`Scheme::values`]) are ignored; derivatives not given keep their value.
    /// For starting a Gear scheme from a consistent state (analytic tests).
    pub fn set_derivatives(&mut self, i: usize, derivs: &[V]) {
        let q = self.scheme.values();
        for (k, &d) in derivs.iter().enumerate().take(q) {
            match k {
                0 => self.x[i] = d,
                1 => self.v[i] = d,
                2 => self.a[i] = d,
                _ => self.higher[i][k - 3] = d,
            }
        }
    }

    /// Sets the accelerations at t = 0, before the first step, without moving
    /// anything: `acc` must be evaluated at the initial state.
    ///
    /// # Panics
    /// If `acc` has the wrong length.
    pub fn init_acceleration(&mut self, acc: &[V]) {
        assert_eq!(acc.len(), self.len(), "init_acceleration: wrong length");
        self.a.copy_from_slice(acc);
    }

    /// Advances every element by `dt` with the predictor; afterwards `x`, `v`, `a`
    /// hold the predicted values at which the caller evaluates the forces.
    ///
    /// # Model
    /// Gear: the Taylor (Pascal-triangle) update of the scaled derivatives
    /// r_k = dt^k/k! · x^(k), written here for the unscaled ones,
    /// x^(k) ← Σ_{j≥k} x^(j) dt^(j−k)/(j−k)! (docs/model.md §1.1).
    /// Verlet: v ← v + a dt/2, x ← x + v dt (kick, drift).
    pub fn predict(&mut self, dt: f64) {
        match self.scheme {
            Scheme::Gear4 => self.gear_predict::<4>(dt),
            Scheme::Gear5 => self.gear_predict::<5>(dt),
            Scheme::Gear6 => self.gear_predict::<6>(dt),
            Scheme::Verlet => self.verlet_predict(dt),
        }
    }

    /// Corrects the predicted state with `acc`, the accelerations evaluated at the
    /// predicted state (same length as the Dof).
    ///
    /// # Model
    /// Gear: Δ = (a_c − a_p)·dt²/2 and r_k ← r_k + c_k Δ with the Allen–Tildesley
    /// coefficients c_k for second-order equations (docs/model.md §1.1 table; c_2 = 1,
    /// so a = a_c exactly). Verlet: a ← a_c, v ← v + a dt/2 (the second kick).
    ///
    /// # Panics
    /// If `acc` has the wrong length.
    pub fn correct(&mut self, dt: f64, acc: &[V]) {
        assert_eq!(acc.len(), self.len(), "correct: wrong length");
        match self.scheme {
            Scheme::Gear4 => self.gear_correct::<4>(dt, acc),
            Scheme::Gear5 => self.gear_correct::<5>(dt, acc),
            Scheme::Gear6 => self.gear_correct::<6>(dt, acc),
            Scheme::Verlet => self.verlet_correct(dt, acc),
        }
    }

    fn gear_predict<const Q: usize>(&mut self, dt: f64) {
        // dt^k / k!
        let t1 = dt;
        let t2 = dt * dt / 2.0;
        let t3 = t2 * dt / 3.0;
        let t4 = t3 * dt / 4.0;
        let t5 = t4 * dt / 5.0;
        let kernel = |(((x, v), a), h): GearItem<'_, V>| {
            let [b, c, d] = *h;
            // Highest-order terms first: they are the smallest.
            let (mut dx, mut dv, mut da, mut db) = (b * t3, b * t2, b * t1, V::default());
            if Q >= 5 {
                dx = c * t4 + dx;
                dv = c * t3 + dv;
                da = c * t2 + da;
                db = c * t1;
            }
            if Q >= 6 {
                dx = d * t5 + dx;
                dv = d * t4 + dv;
                da = d * t3 + da;
                db = d * t2 + db;
                h[1] = c + d * t1;
            }
            if Q >= 5 {
                h[0] = b + db;
            }
            *x += dx + *a * t2 + *v * t1;
            *v += dv + *a * t1;
            *a += da;
        };
        let (x, v, a, h) = (&mut self.x, &mut self.v, &mut self.a, &mut self.higher);
        if x.len() < PAR_MIN_LEN {
            x.iter_mut()
                .zip(v.iter_mut())
                .zip(a.iter_mut())
                .zip(h.iter_mut())
                .for_each(kernel);
        } else {
            x.par_iter_mut()
                .zip(v.par_iter_mut())
                .zip(a.par_iter_mut())
                .zip(h.par_iter_mut())
                .with_min_len(PAR_MIN_LEN)
                .for_each(kernel);
        }
    }

    fn gear_correct<const Q: usize>(&mut self, dt: f64, acc: &[V]) {
        let c = self.scheme.gear_coefficients();
        let half_dt2 = dt * dt / 2.0;
        // c_k · k!/dt^k turns the correction of r_k into one of x^(k).
        let k0 = c[0];
        let k1 = c[1] / dt;
        let k3 = c[3] * 6.0 / (dt * dt * dt);
        let k4 = c[4] * 24.0 / (dt * dt * dt * dt);
        let k5 = c[5] * 120.0 / (dt * dt * dt * dt * dt);
        let kernel = |((((x, v), a), h), &ac): (GearItem<'_, V>, &V)| {
            let delta = (ac - *a) * half_dt2;
            *x += delta * k0;
            *v += delta * k1;
            *a = ac;
            h[0] += delta * k3;
            if Q >= 5 {
                h[1] += delta * k4;
            }
            if Q >= 6 {
                h[2] += delta * k5;
            }
        };
        let (x, v, a, h) = (&mut self.x, &mut self.v, &mut self.a, &mut self.higher);
        if x.len() < PAR_MIN_LEN {
            x.iter_mut()
                .zip(v.iter_mut())
                .zip(a.iter_mut())
                .zip(h.iter_mut())
                .zip(acc.iter())
                .for_each(kernel);
        } else {
            x.par_iter_mut()
                .zip(v.par_iter_mut())
                .zip(a.par_iter_mut())
                .zip(h.par_iter_mut())
                .zip(acc.par_iter())
                .with_min_len(PAR_MIN_LEN)
                .for_each(kernel);
        }
    }

    fn verlet_predict(&mut self, dt: f64) {
        let half_dt = dt / 2.0;
        let kernel = |((x, v), &a): ((&mut V, &mut V), &V)| {
            *v += a * half_dt;
            *x += *v * dt;
        };
        let (x, v, a) = (&mut self.x, &mut self.v, &self.a);
        if x.len() < PAR_MIN_LEN {
            x.iter_mut()
                .zip(v.iter_mut())
                .zip(a.iter())
                .for_each(kernel);
        } else {
            x.par_iter_mut()
                .zip(v.par_iter_mut())
                .zip(a.par_iter())
                .with_min_len(PAR_MIN_LEN)
                .for_each(kernel);
        }
    }

    fn verlet_correct(&mut self, dt: f64, acc: &[V]) {
        let half_dt = dt / 2.0;
        let kernel = |((v, a), &ac): ((&mut V, &mut V), &V)| {
            *a = ac;
            *v += ac * half_dt;
        };
        let (v, a) = (&mut self.v, &mut self.a);
        if v.len() < PAR_MIN_LEN {
            v.iter_mut()
                .zip(a.iter_mut())
                .zip(acc.iter())
                .for_each(kernel);
        } else {
            v.par_iter_mut()
                .zip(a.par_iter_mut())
                .zip(acc.par_iter())
                .with_min_len(PAR_MIN_LEN)
                .for_each(kernel);
        }
    }
}
