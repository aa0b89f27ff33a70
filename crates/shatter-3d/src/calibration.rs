//! Calibration of the 3D material against the source's macroscopic figures
//! (docs/model.md §3.6; the measurements in docs/experiments.md part E): uniaxial tension of a bar cut from
//! the same packing as the sphere, the longitudinal wave speed in that bar, and
//! the contact time of the sphere on the plate.
//!
//! The experiments are loops over [`Solid::step`] that record samples through
//! a callback; the analysis functions turn the samples into the figures. No I/O
//! here: `shatter calibrate` writes the tables.

use std::path::Path;

use glam::DVec3;
use serde::Serialize;
use shatter_core::events::BreakMode;

use crate::bonds::bond_pairs;
use crate::cache::cached_packing;
use crate::config::{ImpactConfig, ThresholdKind};
use crate::impact::{Impact, Unstable, build_solid, packing_params};
use crate::packing::Packing;
use crate::solid::Solid;

/// Steps between the checks for a blown-up state.
const FINITE_CHECK_EVERY: u64 = 256;

/// A rectangular bar centred on the origin, its long axis along x (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bar {
    /// Extent along x (m).
    pub length: f64,
    /// Extent along y (m).
    pub width: f64,
    /// Extent along z (m).
    pub height: f64,
}

impl Bar {
    /// The source's tension bar, 16 × 8 × 8 mm (docs/model.md §3.6).
    pub const SOURCE: Bar = Bar {
        length: 16e-3,
        width: 8e-3,
        height: 8e-3,
    };

    /// Distance from the centre to a corner (m).
    pub fn half_diagonal(&self) -> f64 {
        0.5 * (self.length.powi(2) + self.width.powi(2) + self.height.powi(2)).sqrt()
    }

    /// Volume of the box (m³).
    pub fn volume(&self) -> f64 {
        self.length * self.width * self.height
    }

    /// Area of the cross-section normal to the axis (m²).
    pub fn cross_section(&self) -> f64 {
        self.width * self.height
    }

    /// Whether `x` lies inside the box (boundary included).
    pub fn contains(&self, x: DVec3) -> bool {
        x.x.abs() <= 0.5 * self.length
            && x.y.abs() <= 0.5 * self.width
            && x.z.abs() <= 0.5 * self.height
    }
}

/// A measurement that could not be made.
#[derive(Debug, Clone, thiserror::Error)]
pub enum CalibrationError {
    #[error(transparent)]
    Unstable(#[from] Unstable),
    #[error("{what}: {why}")]
    NoResult { what: &'static str, why: String },
}

/// The particles of `packing` whose centres lie in `bar`, in packing order.
///
/// # Model
/// The same rule as the spherical sample (docs/model.md §3.1): a particle belongs
/// to the sample when its centre is inside the shape, so the number density is
/// the bulk one and the nominal volume is the box's.
pub fn cut_box(packing: &Packing, bar: &Bar) -> Packing {
    let (positions, radii) = packing
        .positions
        .iter()
        .zip(&packing.radii)
        .filter(|(x, _)| bar.contains(**x))
        .map(|(x, r)| (*x, *r))
        .unzip();
    Packing { positions, radii }
}

/// The bar sample of a config: the config's packing (diameters, φ, seed) made
/// as a sphere of radius half-diagonal + 2 large diameters, so that the box lies
/// in its bulk, cut to `bar`, with the Delaunay bonds of the cut set
/// (`sample.bond_length_ratio`), exactly as the spherical sample is bonded.
pub fn bar_sample(
    cfg: &ImpactConfig,
    bar: &Bar,
    cache_dir: Option<&Path>,
) -> (Packing, Vec<(u32, u32)>) {
    let mut params = packing_params(cfg);
    params.sample_radius = bar.half_diagonal() + 2.0 * cfg.sample.diameter_large;
    let sphere = cached_packing(&params, cache_dir);
    let packing = cut_box(&sphere, bar);
    let bonds = bond_pairs(&packing, cfg.sample.bond_length_ratio);
    (packing, bonds)
}

/// `cfg` with beams that never break (fixed thresholds far beyond any
/// deformation), for the elastic measurements.
pub fn unbreakable(cfg: &ImpactConfig) -> ImpactConfig {
    let mut cfg = cfg.clone();
    cfg.breaking.thresholds = ThresholdKind::Fixed;
    cfg.breaking.strain_threshold = 1e6;
    cfg.breaking.bend_threshold_deg = 1e8;
    cfg
}

/// Indices of the particles whose centre x lies in `[lo, hi]`.
fn slab(x: &[DVec3], lo: f64, hi: f64) -> Vec<u32> {
    (0..x.len() as u32)
        .filter(|&i| (lo..=hi).contains(&x[i as usize].x))
        .collect()
}

fn mean_of(values: impl Iterator<Item = DVec3>, n: usize) -> DVec3 {
    values.sum::<DVec3>() / n.max(1) as f64
}

/// Least-squares slope of `y` against `x` (with intercept); `None` for fewer
/// than two distinct x.
///
/// # Model
/// b = Σ (x − x̄)(y − ȳ) / Σ (x − x̄)².
pub fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let mx = x[..n].iter().sum::<f64>() / n as f64;
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (a, b) in x[..n].iter().zip(&y[..n]) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
    }
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The homogeneous normal strains (ε_xx, ε_yy, ε_zz) of a set of particles
/// between their `reference` and `current` positions.
///
/// # Model
/// For each axis k, ε_kk is the least-squares slope of the displacement
/// u_k = x_k − X_k against the reference coordinate X_k (an affine fit of the
/// displacement field, insensitive to rigid translation).
pub fn affine_normal_strain(reference: &[DVec3], current: &[DVec3]) -> DVec3 {
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let xs: Vec<f64> = reference.iter().map(|r| r[k]).collect();
        let us: Vec<f64> = reference
            .iter()
            .zip(current)
            .map(|(r, c)| c[k] - r[k])
            .collect();
        *o = slope(&xs, &us).unwrap_or(0.0);
    }
    DVec3::from_array(out)
}

/// Settings of the tension experiment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TensionParams {
    /// Speed of each clamp (m/s), the left one towards −x, the right towards +x.
    pub clamp_speed: f64,
    /// Depth of each clamp from its end face (m).
    pub clamp_depth: f64,
    /// After the peak, stop when the stress has fallen below this fraction of it.
    pub drop_fraction: f64,
    /// Stop at this clamp strain in any case (1).
    pub max_strain: f64,
    /// Steps between samples.
    pub sample_every: u64,
}

impl TensionParams {
    /// Defaults for a config: clamps one large diameter deep moving at 0.5 m/s
    /// each (strain rate ≈ 65 s⁻¹ on the 16 mm bar: failure at ε ≈ 0.011 after
    /// ≈ 170 µs, ≈ 24 wave transits; halving the speed changes E by 0.06 %,
    /// docs/calibration.md).
    pub fn for_config(cfg: &ImpactConfig) -> TensionParams {
        TensionParams {
            clamp_speed: 0.5,
            clamp_depth: cfg.sample.diameter_large,
            drop_fraction: 0.3,
            max_strain: 0.05,
            sample_every: 100,
        }
    }
}

/// One sample of the tension experiment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TensionSample {
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Clamp strain: change of the clamp separation over its initial value (1).
    pub strain: f64,
    /// Nominal stress: clamp reaction over the box cross-section (Pa).
    pub stress: f64,
    /// Axial strain ε_xx of the middle third (affine fit) (1).
    pub axial_strain: f64,
    /// Mean lateral strain (ε_yy + ε_zz)/2 of the middle third (1).
    pub lateral_strain: f64,
    /// Broken beams so far.
    pub broken: usize,
    /// Of those, the breaks the strain term dominated (docs/model.md §1.2).
    pub broken_by_stretch: usize,
}

/// Uniaxial tension of a bar between two clamps moving apart at constant speed.
pub struct Tension {
    pub solid: Solid,
    pub bar: Bar,
    pub params: TensionParams,
    left: Vec<u32>,
    right: Vec<u32>,
    middle: Vec<u32>,
    middle_reference: Vec<DVec3>,
    separation0: f64,
    peak_stress: f64,
    broken_by_stretch: usize,
    scratch: Vec<DVec3>,
}

impl Tension {
    /// Sets up the bar of `packing` (centred on the origin, axis x) with its
    /// `bonds`, the material and thresholds of `cfg`, and no plate.
    ///
    /// # Model
    /// The particles within `clamp_depth` of each end face are prescribed
    /// ([`Solid::set_prescribed`]) to move at ∓`clamp_speed` along x. Every
    /// other particle starts with the homogeneous velocity field of the
    /// imposed strain rate, v_x = −v + 2v (X − x_L)/s₀ (x_L the left clamp's
    /// centroid, s₀ the initial clamp separation), so that the loading starts
    /// without the wave a sudden clamp motion would send through the bar.
    pub fn new(
        cfg: &ImpactConfig,
        packing: &Packing,
        bonds: &[(u32, u32)],
        bar: Bar,
        params: TensionParams,
    ) -> Tension {
        let x = &packing.positions;
        let half = 0.5 * bar.length;
        let left = slab(x, f64::NEG_INFINITY, -half + params.clamp_depth);
        let right = slab(x, half - params.clamp_depth, f64::INFINITY);
        let middle = slab(x, -bar.length / 6.0, bar.length / 6.0);
        let centroid = |set: &[u32]| mean_of(set.iter().map(|&i| x[i as usize]), set.len());
        let (x_left, x_right) = (centroid(&left).x, centroid(&right).x);
        let separation0 = x_right - x_left;
        let v = params.clamp_speed;
        let velocities = x
            .iter()
            .map(|p| DVec3::new(-v + 2.0 * v * (p.x - x_left) / separation0, 0.0, 0.0))
            .collect();
        let mut solid = build_solid(cfg, packing, bonds, velocities, None);
        for &i in &left {
            solid.set_prescribed(i as usize, DVec3::new(-v, 0.0, 0.0));
        }
        for &i in &right {
            solid.set_prescribed(i as usize, DVec3::new(v, 0.0, 0.0));
        }
        let middle_reference = middle.iter().map(|&i| x[i as usize]).collect();
        Tension {
            solid,
            bar,
            params,
            left,
            right,
            middle,
            middle_reference,
            separation0,
            peak_stress: 0.0,
            broken_by_stretch: 0,
            scratch: Vec::new(),
        }
    }

    /// Number of particles in the left and right clamps.
    pub fn clamp_sizes(&self) -> (usize, usize) {
        (self.left.len(), self.right.len())
    }

    /// Initial distance between the clamps' centroids (m).
    pub fn initial_separation(&self) -> f64 {
        self.separation0
    }

    /// The current sample.
    ///
    /// # Model
    /// σ = (R_L,x − R_R,x) / (2 A): the mean of the x-forces the bar exerts on
    /// the two clamps (sums of [`Solid::reaction`]; positive in tension), over
    /// the box cross-section A = width × height. ε = (s − s₀)/s₀ with s the
    /// distance between the clamps' centroids. The middle-third strains come
    /// from [`affine_normal_strain`] of the particles with |X| ≤ L/6.
    pub fn sample(&mut self) -> TensionSample {
        let s = &self.solid;
        let x = &s.particles.translation.x;
        let reaction = s.reaction();
        let sum = |set: &[u32]| set.iter().map(|&i| reaction[i as usize]).sum::<DVec3>();
        let force = 0.5 * (sum(&self.left).x - sum(&self.right).x);
        let centroid = |set: &[u32]| mean_of(set.iter().map(|&i| x[i as usize]), set.len());
        let separation = centroid(&self.right).x - centroid(&self.left).x;
        self.scratch.clear();
        self.scratch
            .extend(self.middle.iter().map(|&i| x[i as usize]));
        let e = affine_normal_strain(&self.middle_reference, &self.scratch);
        TensionSample {
            step: s.step,
            time: s.time,
            strain: (separation - self.separation0) / self.separation0,
            stress: force / self.bar.cross_section(),
            axial_strain: e.x,
            lateral_strain: 0.5 * (e.y + e.z),
            broken: s.beams.broken(),
            broken_by_stretch: self.broken_by_stretch,
        }
    }

    /// Runs until the stress has dropped below `drop_fraction` of its peak or
    /// the strain reached `max_strain`, calling `on_sample` at every sample,
    /// and returns the samples.
    pub fn run(
        &mut self,
        mut on_sample: impl FnMut(&TensionSample),
    ) -> Result<Vec<TensionSample>, CalibrationError> {
        let mut samples = Vec::new();
        loop {
            self.solid.step();
            self.broken_by_stretch += self
                .solid
                .events()
                .iter()
                .filter(|e| e.mode == BreakMode::Stretch)
                .count();
            let step = self.solid.step;
            if step.is_multiple_of(FINITE_CHECK_EVERY) && !self.solid.is_finite() {
                return Err(unstable(&self.solid, "the tension bar").into());
            }
            if !step.is_multiple_of(self.params.sample_every) {
                continue;
            }
            let s = self.sample();
            on_sample(&s);
            samples.push(s);
            self.peak_stress = self.peak_stress.max(s.stress);
            let dropped = s.broken > 0
                && self.peak_stress > 0.0
                && s.stress < self.params.drop_fraction * self.peak_stress;
            if dropped || s.strain >= self.params.max_strain {
                return Ok(samples);
            }
        }
    }
}

fn unstable(solid: &Solid, what: &str) -> Unstable {
    Unstable {
        time: solid.time,
        step: solid.step,
        what: format!("{what}: positions or velocities became NaN or infinite"),
        dt: solid.params.dt,
        suggested: solid.params.dt / 2.0,
    }
}

/// The figures of a tension run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TensionResult {
    /// Young's modulus from the clamp strain (Pa).
    pub youngs_modulus: f64,
    /// Young's modulus from the middle-third strain (Pa).
    pub youngs_modulus_local: f64,
    /// Poisson ratio of the middle third (1).
    pub poisson_ratio: f64,
    /// Peak stress (Pa).
    pub strength: f64,
    /// Clamp strain at the peak stress (1).
    pub failure_strain: f64,
    /// σ_peak / (E ε_peak): 1 for a bar linear up to failure.
    pub linearity_at_peak: f64,
    /// Samples in the fit window.
    pub fit_samples: usize,
    /// Broken beams at the peak.
    pub broken_at_peak: usize,
    /// Of those, the fraction the strain term dominated (1).
    pub stretch_fraction_at_peak: f64,
}

/// Young's modulus, Poisson ratio, strength and failure strain of a tension run.
///
/// # Model
/// The peak is the largest stress; strength = that stress, failure strain = the
/// clamp strain there. E is the least-squares slope of σ against the clamp
/// strain over the samples before the peak with 0.1 σ_peak ≤ σ ≤ 0.5 σ_peak
/// (the linear part; the same slope against the middle-third strain gives the
/// local E), ν = −d ε_lateral / d ε_axial over the same samples.
pub fn analyse_tension(samples: &[TensionSample]) -> Result<TensionResult, CalibrationError> {
    let fail = |why: String| CalibrationError::NoResult {
        what: "tension",
        why,
    };
    let peak = samples
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.stress.total_cmp(&b.1.stress))
        .map(|(k, _)| k)
        .ok_or_else(|| fail("no samples".into()))?;
    let top = samples[peak];
    if top.stress <= 0.0 {
        return Err(fail(format!("the peak stress is {:e} Pa", top.stress)));
    }
    let window: Vec<&TensionSample> = samples[..=peak]
        .iter()
        .filter(|s| (0.1 * top.stress..=0.5 * top.stress).contains(&s.stress))
        .collect();
    if window.len() < 3 {
        return Err(fail(format!(
            "only {} samples between 10 % and 50 % of the peak stress: sample more often (smaller sample_every) or load more slowly",
            window.len()
        )));
    }
    let col = |f: fn(&TensionSample) -> f64| window.iter().map(|s| f(s)).collect::<Vec<f64>>();
    let (strain, stress) = (col(|s| s.strain), col(|s| s.stress));
    let (axial, lateral) = (col(|s| s.axial_strain), col(|s| s.lateral_strain));
    let no_fit = || fail("the fit window has no spread in strain".into());
    let youngs_modulus = slope(&strain, &stress).ok_or_else(no_fit)?;
    let youngs_modulus_local = slope(&axial, &stress).ok_or_else(no_fit)?;
    let poisson_ratio = -slope(&axial, &lateral).ok_or_else(no_fit)?;
    Ok(TensionResult {
        youngs_modulus,
        youngs_modulus_local,
        poisson_ratio,
        strength: top.stress,
        failure_strain: top.strain,
        linearity_at_peak: top.stress / (youngs_modulus * top.strain),
        fit_samples: window.len(),
        broken_at_peak: top.broken,
        stretch_fraction_at_peak: top.broken_by_stretch as f64 / top.broken.max(1) as f64,
    })
}

/// Settings of the wave-speed experiment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WaveParams {
    /// Velocity step given to the driven end layer (m/s).
    pub amplitude: f64,
    /// Thickness of the driven, probe and far-end layers (m).
    pub layer_depth: f64,
    /// Give up at this time (s).
    pub max_time: f64,
    /// Steps between samples.
    pub sample_every: u64,
}

impl WaveParams {
    /// Defaults: a 1 m/s step (strain ≈ v/c ≈ 5·10⁻⁴, linear), layers one
    /// large diameter thick, sampled every step.
    pub fn for_config(cfg: &ImpactConfig) -> WaveParams {
        WaveParams {
            amplitude: 1.0,
            layer_depth: cfg.sample.diameter_large,
            max_time: 40e-6,
            sample_every: 1,
        }
    }
}

/// One sample of the wave experiment: mean x-velocities of the layers (m/s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WaveSample {
    pub time: f64,
    pub near_probe: f64,
    pub far_probe: f64,
    pub far_end: f64,
}

/// The figures of a wave run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WaveResult {
    /// Distance between the two probe layers' centroids (m).
    pub probe_distance: f64,
    /// Arrival times at the near and far probes (s).
    pub probe_arrivals: [f64; 2],
    /// Front speed between the probes (m/s).
    pub speed: f64,
    /// Distance from the driven layer to the far-end layer (centroids) (m).
    pub end_distance: f64,
    /// Arrival time at the far end (s).
    pub end_arrival: f64,
    /// Front speed from the driven layer to the far end (m/s).
    pub end_speed: f64,
    /// Mass of the bar over the box volume (kg/m³).
    pub density: f64,
    /// ρ_eff c², the modulus the speed implies for a thin bar (Pa).
    pub implied_modulus: f64,
}

/// First time `series` reaches `level` (linear interpolation between samples).
fn arrival(times: &[f64], series: &[f64], level: f64) -> Option<f64> {
    let k = series.iter().position(|&v| v >= level)?;
    if k == 0 {
        return Some(times[0]);
    }
    let (v0, v1) = (series[k - 1], series[k]);
    Some(times[k - 1] + (times[k] - times[k - 1]) * (level - v0) / (v1 - v0))
}

/// Longitudinal wave speed of the bar: a velocity step at one end of the
/// unbreakable bar (beams made unbreakable by [`unbreakable`]).
///
/// # Model
/// The layer within `layer_depth` of the −x face is prescribed at +`amplitude`
/// from t = 0 (a step). Probe layers of the same thickness sit at x = ∓L/4.
/// The front reaches a probe when the layer's mean v_x first exceeds half the
/// step; speed = probe distance / difference of the arrival times, which
/// cancels the rise time of the driven end. At the free far end the velocity
/// doubles on reflection, so its arrival is taken at the full step amplitude
/// (half its final value). For a weakly dispersive lattice the half-amplitude
/// point of a step travels at the long-wavelength speed; in a bar as thick as
/// this one the front runs between the thin-bar speed √(E/ρ) and the
/// dilatational speed √(E(1−ν)/((1+ν)(1−2ν))/ρ) (+5.4 % at ν = 0.2).
pub fn wave_speed(
    cfg: &ImpactConfig,
    packing: &Packing,
    bonds: &[(u32, u32)],
    bar: Bar,
    params: WaveParams,
    mut on_sample: impl FnMut(&WaveSample),
) -> Result<(WaveResult, Vec<WaveSample>), CalibrationError> {
    let cfg = unbreakable(cfg);
    let x = &packing.positions;
    let half = 0.5 * bar.length;
    let d = params.layer_depth;
    let driven = slab(x, f64::NEG_INFINITY, -half + d);
    let near = slab(
        x,
        -0.25 * bar.length - 0.5 * d,
        -0.25 * bar.length + 0.5 * d,
    );
    let far = slab(x, 0.25 * bar.length - 0.5 * d, 0.25 * bar.length + 0.5 * d);
    let end = slab(x, half - d, f64::INFINITY);
    let centroid = |set: &[u32]| mean_of(set.iter().map(|&i| x[i as usize]), set.len()).x;
    let mut solid = build_solid(&cfg, packing, bonds, vec![DVec3::ZERO; x.len()], None);
    for &i in &driven {
        solid.set_prescribed(i as usize, DVec3::new(params.amplitude, 0.0, 0.0));
    }
    let mean_vx = |s: &Solid, set: &[u32]| {
        set.iter()
            .map(|&i| s.particles.translation.v[i as usize].x)
            .sum::<f64>()
            / set.len().max(1) as f64
    };
    let mut samples = Vec::new();
    while solid.time < params.max_time {
        solid.step();
        if solid.step.is_multiple_of(FINITE_CHECK_EVERY) && !solid.is_finite() {
            return Err(unstable(&solid, "the wave bar").into());
        }
        if !solid.step.is_multiple_of(params.sample_every) {
            continue;
        }
        let s = WaveSample {
            time: solid.time,
            near_probe: mean_vx(&solid, &near),
            far_probe: mean_vx(&solid, &far),
            far_end: mean_vx(&solid, &end),
        };
        on_sample(&s);
        samples.push(s);
        if s.far_end >= params.amplitude && s.far_probe >= 0.5 * params.amplitude {
            break;
        }
    }
    let times: Vec<f64> = samples.iter().map(|s| s.time).collect();
    let series = |f: fn(&WaveSample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let missed = |layer: &str| CalibrationError::NoResult {
        what: "wave",
        why: format!(
            "the front did not reach the {layer} within {:e} s: raise the maximum time",
            params.max_time
        ),
    };
    let a = params.amplitude;
    let t_near = arrival(&times, &series(|s| s.near_probe), 0.5 * a).ok_or(missed("near probe"))?;
    let t_far = arrival(&times, &series(|s| s.far_probe), 0.5 * a).ok_or(missed("far probe"))?;
    let t_end = arrival(&times, &series(|s| s.far_end), a).ok_or(missed("far end"))?;
    let probe_distance = centroid(&far) - centroid(&near);
    let end_distance = centroid(&end) - centroid(&driven);
    let speed = probe_distance / (t_far - t_near);
    let density = solid.total_mass() / bar.volume();
    Ok((
        WaveResult {
            probe_distance,
            probe_arrivals: [t_near, t_far],
            speed,
            end_distance,
            end_arrival: t_end,
            end_speed: end_distance / t_end,
            density,
            implied_modulus: density * speed * speed,
        },
        samples,
    ))
}

/// Settings of the contact-time measurement.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ContactParams {
    /// The contact is over when the plate force has stayed zero this long (s).
    pub gap_time: f64,
    /// Give up at this time (s).
    pub max_time: f64,
    /// Steps between samples.
    pub sample_every: u64,
}

impl Default for ContactParams {
    /// A 2 µs gap (longer than the chatter of single surface particles),
    /// 150 µs at most (5× the source's contact time), a sample every 10 ns.
    fn default() -> Self {
        ContactParams {
            gap_time: 2e-6,
            max_time: 150e-6,
            sample_every: 1,
        }
    }
}

/// One sample of the contact measurement.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ContactSample {
    pub time: f64,
    /// Total plate force along the normal (N).
    pub plate_force: f64,
    /// Broken beams so far.
    pub broken: usize,
}

/// The figures of a contact run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ContactResult {
    /// The force pulse: from the first sample with a plate force > 0 to the
    /// first sample after the peak with a force ≤ [`PULSE_END_FRACTION`] of the
    /// peak (s); see [`pulse_duration`].
    pub pulse_time: f64,
    /// From the first to the last sample with a plate force > 0 (s).
    pub contact_time: f64,
    /// From the first to the last sample with a plate force above 5 % of its
    /// maximum (s).
    pub contact_time_5pct: f64,
    /// Largest plate force (N) and when (s).
    pub max_force: f64,
    pub time_of_max: f64,
    /// Broken beams / all beams at the end.
    pub damage: f64,
    /// Whether the contact ended (a zero-force gap of `gap_time`) before
    /// `max_time`.
    pub ended: bool,
}

pub use shatter_core::events::PULSE_END_FRACTION;

/// Duration of the force pulse of an impact (s): from the first sample with
/// F > 0 to the end of the main pulse ([`shatter_core::events::pulse_end`]:
/// the first sample after the peak with F ≤ `fraction` · F_max, else the
/// last sample). `None` without a sample with F > 0.
pub fn pulse_duration(samples: &[ContactSample], fraction: f64) -> Option<f64> {
    let start = samples.iter().position(|s| s.plate_force > 0.0)?;
    let time: Vec<f64> = samples.iter().map(|s| s.time).collect();
    let force: Vec<f64> = samples.iter().map(|s| s.plate_force).collect();
    let end = shatter_core::events::pulse_end(&time, &force, fraction)?;
    Some(end - samples[start].time)
}

/// Contact time of the impact experiment (docs/model.md §3.4): the duration of the
/// plate force pulse.
///
/// # Model
/// The run goes on until the plate force has been zero for `gap_time` after
/// the first contact (or `max_time`); the impact's own stop rule is not used,
/// since a quiet spell without breaks may fall inside the contact. The contact
/// time is the span of the samples with F > 0; the 5 % span is less sensitive
/// to the last particles grazing the plate; the pulse time ([`pulse_duration`])
/// ends the contact where the main pulse meets the level of the debris.
pub fn contact_time(
    impact: &mut Impact,
    params: ContactParams,
    mut on_sample: impl FnMut(&ContactSample),
) -> Result<(ContactResult, Vec<ContactSample>), CalibrationError> {
    let mut samples = Vec::new();
    let mut first = None;
    let mut last = 0.0;
    let mut ended = false;
    while impact.solid.time < params.max_time {
        impact.step()?;
        if !impact.solid.step.is_multiple_of(params.sample_every) {
            continue;
        }
        let s = ContactSample {
            time: impact.solid.time,
            plate_force: impact.solid.plate_force(),
            broken: impact.solid.beams.broken(),
        };
        on_sample(&s);
        samples.push(s);
        if s.plate_force > 0.0 {
            first.get_or_insert(s.time);
            last = s.time;
        } else if first.is_some() && s.time - last >= params.gap_time {
            ended = true;
            break;
        }
    }
    let first = first.ok_or_else(|| CalibrationError::NoResult {
        what: "contact",
        why: "the sample never touched the plate".into(),
    })?;
    let top = samples
        .iter()
        .max_by(|a, b| a.plate_force.total_cmp(&b.plate_force))
        .copied()
        .unwrap_or_default();
    let strong: Vec<f64> = samples
        .iter()
        .filter(|s| s.plate_force > 0.05 * top.plate_force)
        .map(|s| s.time)
        .collect();
    let span5 = strong.last().unwrap_or(&0.0) - strong.first().unwrap_or(&0.0);
    Ok((
        ContactResult {
            pulse_time: pulse_duration(&samples, PULSE_END_FRACTION).unwrap_or(0.0),
            contact_time: last - first,
            contact_time_5pct: span5,
            max_force: top.plate_force,
            time_of_max: top.time,
            damage: impact.damage(),
            ended,
        },
        samples,
    ))
}
