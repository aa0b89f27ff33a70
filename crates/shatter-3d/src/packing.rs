//! The sample of the 3D model: a dense random packing of the 1:1 bimodal sphere
//! mixture, cut to a sphere (docs/model.md §3.1, parameters in §3.5).
//!
//! # Model
//! Soft-sphere inflation and energy minimisation (O'Hern, Silbert, Liu & Nagel,
//! Phys. Rev. E 68, 011306 (2003)):
//!
//! 1. A periodic cube of side L = 2R + 2d_large holds N = round(φ L³ / v̄)
//!    spheres (v̄ the mean particle volume), so that the packing fraction is φ
//!    from the start ("instant inflation"). Exactly ⌊N/2⌋ are large, the rest
//!    small, assigned by a random permutation; centres are uniform in the cube.
//! 2. The harmonic soft-sphere energy U = ½ Σ_{pairs} (1 − r_ij/σ_ij)², σ_ij =
//!    r_i + r_j, summed over overlapping pairs, is minimised by FIRE (Bitzek,
//!    Koskinen, Gähler, Moseler & Gumbsch, Phys. Rev. Lett. 97, 170201 (2006)),
//!    with a Verlet list built from a cell list. Below jamming (φ_J ≈ 0.64 for
//!    this near-monodisperse mixture) the minimum has U = 0: the spheres end up
//!    just touching or apart. The run stops when the largest overlap
//!    (σ − r)/σ falls below [`FIRE_OVERLAP_TOLERANCE`]. If it stalls instead
//!    (φ at or above jamming, no zero-energy state), the box is dilated by the
//!    mean overlap and FIRE restarts, which walks φ down to near φ_J.
//! 3. The whole box is dilated by 1/(1 − largest overlap), which removes every
//!    remaining overlap exactly and lowers φ by at most 3·10⁻⁵.
//! 4. The cut: the sample holds as many particles as have their centre within R
//!    of the box centre, k, made of the ⌈k/2⌉ or ⌊k/2⌋ nearest large ones and the
//!    rest of the nearest small ones, so that the species are balanced to ±1
//!    (the surface of each species then lies within ~0.02 mm of R). The cut
//!    sphere is far from its own periodic images (L > 2R), so the sample is a
//!    piece of bulk packing, isotropic, with no wall layering.
//!
//! Measured (opt-level 3, φ = 0.6, seed 1, `tests/packing.rs`; 2-core machine
//! under load): FIRE converges in ~450 iterations; φ in the sphere one
//! diameter inside the cut 0.600; largest overlap 0 (after the dilation);
//! counts and generation times
//!
//! | R (mm) | particles | source | deviation | time |
//! |---|---|---|---|---|
//! | 3.5  | 1773  | 1763  | +0.57 % | 0.2 s |
//! | 5.63 | 7382  | 7337  | +0.61 % | 0.9 s |
//! | 7.03 | 14386 | 14285 | +0.71 % | 1.9 s |
//! | 8.12 | 22114 | 22013 | +0.46 % | 2.7 s |
//!
//! The systematic +0.5 % is φ: the source's number density, 9.82 mm⁻³, is
//! φ = 0.597 with these diameters. Seeds 2–5 at R = 8.12 mm give 22135–22218.
//! Asked for φ = 0.68 (above jamming) the stalled minimisation ends at
//! φ ≈ 0.649, overlap-free.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use shatter_core::rng::{RngCore, Streams, uniform01};
use shatter_core::validate::{Invalid, Validate};

/// FIRE stops when the largest relative overlap (σ − r)/σ is below this; the
/// final dilation then costs at most 3× this in packing fraction.
pub const FIRE_OVERLAP_TOLERANCE: f64 = 1e-5;

/// The parameters of [`bimodal_sphere_packing`]. Lengths in any one unit (the
/// impact configuration uses metres); the packing is invariant under scaling
/// the three lengths together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackingParams {
    /// Radius R of the spherical sample.
    pub sample_radius: f64,
    /// Diameter of the larger species.
    pub diameter_large: f64,
    /// Diameter of the smaller species, in (0, diameter_large].
    pub diameter_small: f64,
    /// Packing fraction φ of the bulk packing, in (0, 0.7); the source's
    /// samples have φ ≈ 0.6.
    pub packing_fraction: f64,
    /// Seed of the `packing` random stream.
    pub seed: u64,
}

impl PackingParams {
    /// The source's material (docs/model.md §3.5): diameters 0.5 mm and 0.475 mm,
    /// φ = 0.6, lengths in metres.
    pub fn standard(sample_radius: f64, seed: u64) -> Self {
        PackingParams {
            sample_radius,
            diameter_large: 0.5e-3,
            diameter_small: 0.475e-3,
            packing_fraction: 0.6,
            seed,
        }
    }
}

impl Validate for PackingParams {
    /// Keys are the field names; the impact configuration's `sample.*` keys
    /// map onto them.
    fn validate(&self) -> Vec<Invalid> {
        let mut out = Vec::new();
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.sample_radius) {
            out.push(Invalid::new(
                "sample_radius",
                self.sample_radius,
                "a length > 0",
            ));
        }
        if !positive(self.diameter_large) {
            out.push(Invalid::new(
                "diameter_large",
                self.diameter_large,
                "a length > 0",
            ));
        }
        if !(positive(self.diameter_small) && self.diameter_small <= self.diameter_large) {
            out.push(Invalid::new(
                "diameter_small",
                self.diameter_small,
                format!("a length in (0, diameter_large = {}]", self.diameter_large),
            ));
        }
        // Above ~0.65 the result is the jammed packing (~0.65) anyway; 0.7 is
        // beyond any random packing of near-equal spheres.
        if !(self.packing_fraction > 0.0 && self.packing_fraction < 0.7) {
            out.push(Invalid::new(
                "packing_fraction",
                self.packing_fraction,
                "a number in (0, 0.7)",
            ));
        }
        out
    }
}

/// A sphere packing: centres and radii, the sample's centre at the origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    pub positions: Vec<DVec3>,
    pub radii: Vec<f64>,
}

impl Packing {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The fraction of the ball of `radius` about the origin filled by the
    /// spheres, counting the exact part of each sphere that lies inside the ball
    /// (sphere–sphere intersection volumes, so no boundary bias).
    pub fn packing_fraction_in(&self, radius: f64) -> f64 {
        let ball = sphere_volume(radius);
        let filled: f64 = self
            .positions
            .iter()
            .zip(&self.radii)
            .map(|(x, &r)| sphere_intersection_volume(r, radius, x.length()))
            .sum();
        filled / ball
    }

    /// The largest relative overlap (r_i + r_j − |x_i − x_j|)/(r_i + r_j) over all
    /// pairs; 0 when no two spheres overlap.
    pub fn max_overlap_ratio(&self) -> f64 {
        if self.len() < 2 {
            return 0.0;
        }
        let r_max = self.radii.iter().copied().fold(0.0, f64::max);
        let cells = CellList::open(&self.positions, 2.0 * r_max);
        let mut worst = 0.0f64;
        cells.for_each_pair(&self.positions, |i, j, d| {
            let sigma = self.radii[i] + self.radii[j];
            let r2 = d.length_squared();
            if r2 < sigma * sigma {
                worst = worst.max((sigma - r2.sqrt()) / sigma);
            }
        });
        worst
    }

    /// The surface that a plate meets when the sample moves along the unit
    /// vector `direction`: for each height h of `heights`, how many particles
    /// have their leading point within h of the sample's leading point.
    ///
    /// Particle i leads by s_i = x_i · d̂ + r_i; the first to touch the plate is
    /// the one with the largest s, and a rigid sample pressed in by h touches
    /// the plate with every particle of s_i ≥ s_max − h. A smooth sphere of
    /// radius R whose surface carries σ particles per area would count
    /// 2π R h σ; a rough one counts fewer at small h when one particle sticks
    /// out (docs/experiments.md, B7).
    pub fn leading_counts(&self, direction: DVec3, heights: &[f64]) -> Vec<usize> {
        let lead: Vec<f64> = self
            .positions
            .iter()
            .zip(&self.radii)
            .map(|(x, &r)| x.dot(direction) + r)
            .collect();
        let top = lead.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        heights
            .iter()
            .map(|&h| lead.iter().filter(|&&s| s >= top - h).count())
            .collect()
    }
}

/// `n` unit vectors spread evenly over the sphere: the Fibonacci lattice
/// z_k = 1 − (2k + 1)/n, azimuth k·π(3 − √5) (González, Math. Geosci. 42,
/// 49 (2010)). Deterministic, so results need no random stream.
pub fn fibonacci_directions(n: usize) -> Vec<DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - (2 * k + 1) as f64 / n as f64;
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f64;
            DVec3::new(rho * phi.cos(), rho * phi.sin(), z)
        })
        .collect()
}

/// Volume of a ball of radius r.
fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// Volume common to two balls of radii a and b whose centres are c apart
/// (the lens formula, e.g. Weisstein, "Sphere–Sphere Intersection", MathWorld).
fn sphere_intersection_volume(a: f64, b: f64, c: f64) -> f64 {
    if c >= a + b {
        0.0
    } else if c + a <= b {
        sphere_volume(a)
    } else if c + b <= a {
        sphere_volume(b)
    } else {
        std::f64::consts::PI
            * (a + b - c).powi(2)
            * (c * c + 2.0 * c * (a + b) - 3.0 * (a - b).powi(2))
            / (12.0 * c)
    }
}

/// The sample of docs/model.md §3.1: a dense random packing of the bimodal mixture
/// cut to a sphere of radius `p.sample_radius` about the origin. Deterministic
/// in `p` (serial, fixed order; the `packing` stream of `p.seed`).
///
/// # Model
/// Random gas in a periodic cube, FIRE minimisation of the harmonic soft-sphere
/// energy, dilation to zero overlap, balanced spherical cut: see the module
/// documentation for the steps, references and measured φ and counts.
///
/// # Panics
/// If `p` is invalid ([`Validate::validate`] not empty).
pub fn bimodal_sphere_packing(p: &PackingParams) -> Packing {
    let problems: Vec<String> = p
        .validate()
        .iter()
        .map(|e| format!("{} = {} must be {}", e.key, e.value, e.allowed))
        .collect();
    assert!(
        problems.is_empty(),
        "invalid PackingParams: {}",
        problems.join("; ")
    );

    // Work in units of the large diameter: σ ≈ 1, so the FIRE constants are O(1).
    let unit = p.diameter_large;
    let r_large = 0.5;
    let r_small = 0.5 * p.diameter_small / unit;
    let sample_radius = p.sample_radius / unit;
    let mut side = 2.0 * sample_radius + 2.0;
    let mean_volume = 0.5 * (sphere_volume(r_large) + sphere_volume(r_small));
    let n = (p.packing_fraction * side.powi(3) / mean_volume)
        .round()
        .max(2.0) as usize;

    let mut rng = Streams::new(p.seed).stream("packing");
    let mut radii: Vec<f64> = (0..n)
        .map(|i| if i < n / 2 { r_large } else { r_small })
        .collect();
    shuffle(&mut radii, &mut rng);
    let mut positions: Vec<DVec3> = (0..n)
        .map(|_| {
            DVec3::new(
                uniform01(&mut rng),
                uniform01(&mut rng),
                uniform01(&mut rng),
            ) * side
        })
        .collect();

    let residual = fire_minimise(&mut positions, &mut radii, &mut side);
    let dilation = 1.0 / (1.0 - residual);
    let side = side * dilation;
    let centre = DVec3::splat(0.5 * side);
    for x in &mut positions {
        let wrapped = (*x * dilation).rem_euclid(DVec3::splat(side));
        *x = wrapped - centre;
    }

    balanced_cut(&positions, &radii, r_large, sample_radius, p)
}

/// Fisher–Yates shuffle; the index is drawn by multiply-shift (Lemire), whose
/// bias, below n/2⁶⁴, is irrelevant here.
fn shuffle<T>(items: &mut [T], rng: &mut impl RngCore) {
    for i in (1..items.len()).rev() {
        let j = ((u128::from(rng.next_u64()) * (i as u128 + 1)) >> 64) as usize;
        items.swap(i, j);
    }
}

/// The sample from the periodic packing (centred on the origin): k = the number
/// of centres within R, split ±1 equally between the species, each species'
/// nearest to the origin (equal diameters: one species, all centres within R).
/// Returns physical units, the radii exactly half the given diameters, in the
/// order of the packing (cells of the last list rebuild: neighbours are near in
/// memory).
fn balanced_cut(
    positions: &[DVec3],
    radii: &[f64],
    r_large: f64,
    sample_radius: f64,
    p: &PackingParams,
) -> Packing {
    let monodisperse = p.diameter_small == p.diameter_large;
    let is_large = |i: usize| monodisperse || radii[i] == r_large;
    let by_distance = |large: bool| {
        let mut idx: Vec<usize> = (0..positions.len())
            .filter(|&i| is_large(i) == large)
            .collect();
        idx.sort_by(|&a, &b| {
            positions[a]
                .length_squared()
                .total_cmp(&positions[b].length_squared())
                .then(a.cmp(&b))
        });
        idx
    };
    let inside = |i: &&usize| positions[**i].length() <= sample_radius;
    let large = by_distance(true);
    let small = by_distance(false);
    let large_inside = large.iter().filter(inside).count();
    let small_inside = small.iter().filter(inside).count();
    let k = large_inside + small_inside;
    let k_large = if monodisperse {
        k
    } else if large_inside >= small_inside {
        k.div_ceil(2)
    } else {
        k / 2
    };
    let mut chosen: Vec<usize> = large[..k_large.min(large.len())]
        .iter()
        .chain(&small[..(k - k_large).min(small.len())])
        .copied()
        .collect();
    chosen.sort_unstable();
    let radius = |i: usize| {
        0.5 * if is_large(i) {
            p.diameter_large
        } else {
            p.diameter_small
        }
    };
    Packing {
        positions: chosen
            .iter()
            .map(|&i| positions[i] * p.diameter_large)
            .collect(),
        radii: chosen.iter().map(|&i| radius(i)).collect(),
    }
}

// FIRE constants of Bitzek et al. (2006), Table I, except the time steps, set
// for unit mass, unit pair stiffness 1/σ² and σ ≈ 1 (period ≈ 2π/√z ≈ 2).
const FIRE_DT_START: f64 = 0.05;
const FIRE_DT_MAX: f64 = 0.25;
const FIRE_N_MIN: u32 = 5;
const FIRE_F_INC: f64 = 1.1;
const FIRE_F_DEC: f64 = 0.5;
const FIRE_ALPHA_START: f64 = 0.1;
const FIRE_F_ALPHA: f64 = 0.99;
/// Upper bound on one step's displacement (in σ): keeps the first steps, where
/// random centres overlap deeply, from flinging spheres across the list skin.
const FIRE_MAX_STEP: f64 = 0.1;
/// Verlet skin (in σ); the list is rebuilt when a sphere has moved half of it.
const VERLET_SKIN: f64 = 0.3;
/// Safety cap on FIRE iterations (φ = 0.6 converges in ~500).
const FIRE_MAX_ITERATIONS: usize = 50_000;
/// Stall test: the largest overlap must fall by `STALL_FACTOR` over
/// `STALL_WINDOW` iterations, else the system is taken as jammed and dilated.
const STALL_WINDOW: usize = 2_000;
const STALL_FACTOR: f64 = 0.5;

/// The overlaps of one force evaluation, relative to σ.
struct Overlaps {
    max: f64,
    mean: f64,
}

/// The Verlet list of the periodic cube: pairs within the list range, those
/// inside the cube apart from those that cross a face, which carry the image
/// shift to add to x_j − x_i (fixed between rebuilds, as positions are not
/// wrapped in between).
struct PeriodicPairs {
    inner: Vec<[u32; 2]>,
    crossing: Vec<([u32; 2], DVec3)>,
}

/// Minimises U = ½ Σ (1 − r/σ)² over the overlapping pairs of the periodic cube
/// of side `side` by FIRE; returns the largest relative overlap left (below
/// [`FIRE_OVERLAP_TOLERANCE`] unless the iteration cap was hit).
///
/// When the minimisation stalls (φ at or above jamming) the cube is dilated by
/// the mean overlap and FIRE restarts, so `side` may grow. At each list rebuild
/// the spheres are wrapped into the cube and renumbered in cell order (with
/// their radii), which keeps the force loop's memory access local.
fn fire_minimise(positions: &mut [DVec3], radii: &mut [f64], side: &mut f64) -> f64 {
    let n = positions.len();
    let list_range = 2.0 * radii.iter().copied().fold(0.0, f64::max) + VERLET_SKIN;
    let mut velocities = vec![DVec3::ZERO; n];
    let mut forces = vec![DVec3::ZERO; n];
    let mut at_build = vec![DVec3::ZERO; n];
    let mut pairs = PeriodicPairs {
        inner: Vec::new(),
        crossing: Vec::new(),
    };
    let mut rebuild = true;

    let mut dt = FIRE_DT_START;
    let mut alpha = FIRE_ALPHA_START;
    let mut steps_downhill = 0u32;
    let mut window_start_overlap = f64::INFINITY;
    let mut overlaps = Overlaps {
        max: f64::INFINITY,
        mean: 0.0,
    };

    for iteration in 0..FIRE_MAX_ITERATIONS {
        let half_skin2 = 0.25 * VERLET_SKIN * VERLET_SKIN;
        if rebuild
            || at_build
                .iter()
                .zip(positions.iter())
                .any(|(a, b)| a.distance_squared(*b) > half_skin2)
        {
            pairs = rebuild_pairs(positions, radii, &mut velocities, *side, list_range);
            at_build.copy_from_slice(positions);
            rebuild = false;
        }
        overlaps = harmonic_forces(positions, radii, &pairs, &mut forces);
        if overlaps.max < FIRE_OVERLAP_TOLERANCE {
            return overlaps.max;
        }
        if iteration.is_multiple_of(STALL_WINDOW) {
            if overlaps.max > STALL_FACTOR * window_start_overlap {
                // Jammed: no zero-energy state at this φ. Lower φ by the typical
                // overlap and minimise again.
                let dilation = 1.0 / (1.0 - overlaps.mean);
                for x in positions.iter_mut() {
                    *x *= dilation;
                }
                *side *= dilation;
                velocities.fill(DVec3::ZERO);
                (dt, alpha, steps_downhill) = (FIRE_DT_START, FIRE_ALPHA_START, 0);
                window_start_overlap = f64::INFINITY;
                rebuild = true;
                continue;
            }
            window_start_overlap = overlaps.max;
        }

        // FIRE mixing: steer v towards F while going downhill, stop when uphill.
        let power: f64 = forces.iter().zip(&velocities).map(|(f, v)| f.dot(*v)).sum();
        if power > 0.0 {
            let v_norm = velocities
                .iter()
                .map(|v| v.length_squared())
                .sum::<f64>()
                .sqrt();
            let f_norm = forces
                .iter()
                .map(|f| f.length_squared())
                .sum::<f64>()
                .sqrt();
            let mix = if f_norm > 0.0 {
                alpha * v_norm / f_norm
            } else {
                0.0
            };
            for (v, f) in velocities.iter_mut().zip(&forces) {
                *v = *v * (1.0 - alpha) + *f * mix;
            }
            if steps_downhill > FIRE_N_MIN {
                dt = (dt * FIRE_F_INC).min(FIRE_DT_MAX);
                alpha *= FIRE_F_ALPHA;
            }
            steps_downhill += 1;
        } else {
            velocities.fill(DVec3::ZERO);
            dt *= FIRE_F_DEC;
            alpha = FIRE_ALPHA_START;
            steps_downhill = 0;
        }

        // Semi-implicit Euler with unit masses.
        for ((x, v), f) in positions.iter_mut().zip(&mut velocities).zip(&forces) {
            *v += *f * dt;
            let step = *v * dt;
            let len = step.length();
            *x += if len > FIRE_MAX_STEP {
                step * (FIRE_MAX_STEP / len)
            } else {
                step
            };
        }
    }
    overlaps.max
}

/// Harmonic soft-sphere forces on every sphere from the listed pairs, and the
/// largest and mean relative overlap (σ − r)/σ of the overlapping pairs.
///
/// # Model
/// Pair energy ½(1 − r/σ)² for r < σ; force on i from j: −(1/σ)(1 − r/σ) r̂_ij,
/// with r̂_ij the unit vector from i to j (O'Hern et al. 2003, eq. 1, ε = 1).
fn harmonic_forces(
    positions: &[DVec3],
    radii: &[f64],
    pairs: &PeriodicPairs,
    forces: &mut [DVec3],
) -> Overlaps {
    forces.fill(DVec3::ZERO);
    let (mut max, mut sum, mut count) = (0.0f64, 0.0, 0usize);
    let mut pair = |i: usize, j: usize, shift: DVec3| {
        let d = positions[j] - positions[i] + shift;
        let sigma = radii[i] + radii[j];
        let r2 = d.length_squared();
        // Exactly coincident centres (probability ~0) have no direction: skip.
        if r2 < sigma * sigma && r2 > 0.0 {
            let r = r2.sqrt();
            let overlap = 1.0 - r / sigma;
            let f = d * (overlap / (sigma * r));
            forces[i] -= f;
            forces[j] += f;
            max = max.max(overlap);
            sum += overlap;
            count += 1;
        }
    };
    for &[i, j] in &pairs.inner {
        pair(i as usize, j as usize, DVec3::ZERO);
    }
    for &([i, j], shift) in &pairs.crossing {
        pair(i as usize, j as usize, shift);
    }
    Overlaps {
        max,
        mean: if count > 0 { sum / count as f64 } else { 0.0 },
    }
}

#[inline]
fn minimum_image(d: DVec3, side: f64) -> DVec3 {
    d - (d / side).round() * side
}

/// Wraps the spheres into the cube, renumbers them (positions, radii,
/// velocities) in cell order and lists every pair closer than `range` (minimum
/// image).
fn rebuild_pairs(
    positions: &mut [DVec3],
    radii: &mut [f64],
    velocities: &mut [DVec3],
    side: f64,
    range: f64,
) -> PeriodicPairs {
    for x in positions.iter_mut() {
        *x = x.rem_euclid(DVec3::splat(side));
    }
    let mut pairs = PeriodicPairs {
        inner: Vec::with_capacity(positions.len() * 7),
        crossing: Vec::new(),
    };
    let range2 = range * range;
    let mut push = |positions: &[DVec3], i: usize, j: usize, d: DVec3| {
        if d.length_squared() < range2 {
            let shift = d - (positions[j] - positions[i]);
            if shift == DVec3::ZERO {
                pairs.inner.push([i as u32, j as u32]);
            } else {
                pairs.crossing.push(([i as u32, j as u32], shift));
            }
        }
    };
    match CellList::periodic(positions, side, range) {
        Some(mut cells) => {
            let order = std::mem::take(&mut cells.items);
            permute(positions, &order);
            permute(radii, &order);
            permute(velocities, &order);
            // After the renumbering, cell c holds spheres start[c]..start[c + 1].
            cells.items = (0..positions.len() as u32).collect();
            let positions = &*positions;
            cells.for_each_pair(positions, |i, j, d| push(positions, i, j, d));
        }
        None => {
            // Box too small for three cells a side: all pairs.
            for i in 0..positions.len() {
                for j in i + 1..positions.len() {
                    push(
                        positions,
                        i,
                        j,
                        minimum_image(positions[j] - positions[i], side),
                    );
                }
            }
        }
    }
    pairs
}

/// `items[k] = old items[order[k]]`.
fn permute<T: Copy>(items: &mut [T], order: &[u32]) {
    let old = items.to_vec();
    for (new, &o) in items.iter_mut().zip(order) {
        *new = old[o as usize];
    }
}

/// A linked-cell list in CSR form (counting sort by cell), either periodic
/// (cube of side `side`, at least 3 cells a side) or open (the bounding box of
/// the points). Visits each pair of points in the same or adjacent cells once
/// (half stencil), with the pair vector x_j − x_i (minimum image if periodic).
struct CellList {
    dims: [usize; 3],
    periodic: Option<f64>,
    /// `start[c]..start[c + 1]` indexes the points of cell c in `items`.
    start: Vec<u32>,
    items: Vec<u32>,
}

/// The 13 forward neighbour offsets of the half stencil (plus the cell itself).
const HALF_STENCIL: [[i64; 3]; 13] = [
    [1, 0, 0],
    [-1, 1, 0],
    [0, 1, 0],
    [1, 1, 0],
    [-1, -1, 1],
    [0, -1, 1],
    [1, -1, 1],
    [-1, 0, 1],
    [0, 0, 1],
    [1, 0, 1],
    [-1, 1, 1],
    [0, 1, 1],
    [1, 1, 1],
];

impl CellList {
    fn periodic(positions: &[DVec3], side: f64, range: f64) -> Option<Self> {
        let m = (side / range).floor() as usize;
        if m < 3 {
            return None;
        }
        let cell_size = side / m as f64;
        let dims = [m; 3];
        let cell_of = |x: DVec3| {
            let w = x.rem_euclid(DVec3::splat(side)) / cell_size;
            let c = |v: f64| (v as usize).min(m - 1);
            [c(w.x), c(w.y), c(w.z)]
        };
        Some(Self::build(positions, dims, Some(side), cell_of))
    }

    fn open(positions: &[DVec3], range: f64) -> Self {
        let lo = positions.iter().copied().fold(DVec3::INFINITY, DVec3::min);
        let hi = positions
            .iter()
            .copied()
            .fold(DVec3::NEG_INFINITY, DVec3::max);
        let extent = hi - lo;
        // Cap the grid at ~8 cells per point so that scattered points stay cheap.
        let cap = (8 * positions.len()).max(1) as f64;
        let mut cell_size = range.max(1e-300);
        while (extent / cell_size + DVec3::ONE).element_product() > cap {
            cell_size *= 2.0;
        }
        let dim = |e: f64| (e / cell_size) as usize + 1;
        let dims = [dim(extent.x), dim(extent.y), dim(extent.z)];
        let cell_of = |x: DVec3| {
            let w = (x - lo) / cell_size;
            [
                (w.x as usize).min(dims[0] - 1),
                (w.y as usize).min(dims[1] - 1),
                (w.z as usize).min(dims[2] - 1),
            ]
        };
        Self::build(positions, dims, None, cell_of)
    }

    fn build(
        positions: &[DVec3],
        dims: [usize; 3],
        periodic: Option<f64>,
        cell_of: impl Fn(DVec3) -> [usize; 3],
    ) -> Self {
        let n_cells = dims[0] * dims[1] * dims[2];
        let flat = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        let cell_index: Vec<usize> = positions.iter().map(|&x| flat(cell_of(x))).collect();
        let mut start = vec![0u32; n_cells + 1];
        for &c in &cell_index {
            start[c + 1] += 1;
        }
        for c in 0..n_cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; positions.len()];
        for (i, &c) in cell_index.iter().enumerate() {
            items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        CellList {
            dims,
            periodic,
            start,
            items,
        }
    }

    fn cell(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    fn for_each_pair(&self, positions: &[DVec3], mut visit: impl FnMut(usize, usize, DVec3)) {
        let [nx, ny, nz] = self.dims.map(|d| d as i64);
        let delta = |i: usize, j: usize| {
            let d = positions[j] - positions[i];
            match self.periodic {
                Some(side) => minimum_image(d, side),
                None => d,
            }
        };
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let here = ((z * ny + y) * nx + x) as usize;
                    let own = self.cell(here);
                    for (a, &i) in own.iter().enumerate() {
                        for &j in &own[a + 1..] {
                            let (i, j) = (i as usize, j as usize);
                            visit(i, j, delta(i, j));
                        }
                    }
                    for [dx, dy, dz] in HALF_STENCIL {
                        let (mut cx, mut cy, mut cz) = (x + dx, y + dy, z + dz);
                        if self.periodic.is_some() {
                            cx = cx.rem_euclid(nx);
                            cy = cy.rem_euclid(ny);
                            cz = cz.rem_euclid(nz);
                        } else if !(0..nx).contains(&cx)
                            || !(0..ny).contains(&cy)
                            || !(0..nz).contains(&cz)
                        {
                            continue;
                        }
                        let other = self.cell(((cz * ny + cy) * nx + cx) as usize);
                        for &i in own {
                            for &j in other {
                                let (i, j) = (i as usize, j as usize);
                                visit(i, j, delta(i, j));
                            }
                        }
                    }
                }
            }
        }
    }
}
