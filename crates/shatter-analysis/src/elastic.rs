//! docs/experiments.md B7: the elastic (Hertz) regime. For runs in which nothing
//! broke, the maximum compression h (`max_compression`) and the contact time τ
//! (`last_contact_time`) versus v₀, against the Hertz impact of a homogeneous
//! elastic sphere on an elastic half-space.
//!
//! # Model
//! A sphere of mass M and radius R hitting a plate at v₀ (Hertz 1882; Johnson,
//! *Contact Mechanics* (1985) §11.4) reaches the approach
//! h = (15 M v₀² / (16 E* √R))^(2/5) and stays in contact for τ = 2.9432 h/v₀,
//! with 1/E* = (1 − ν_s²)/E_s + (1 − ν_w²)/E_w (sample s, plate w); the
//! simulated plate is rigid (E_w → ∞), so E* = E_s/(1 − ν_s²). So
//! h = C_h v₀^(4/5) and τ = C_τ v₀^(−1/5) with C_h = (15 M/(16 E* √R))^(2/5),
//! C_τ = 2.9432 C_h.

use serde::Serialize;
use shatter_stats::fit::fit_power_law_least_squares;

use crate::error::AnalysisError;
use crate::input::Run;
use crate::order_parameter::radius_label;
use crate::plot::{Figure, Legend, Panel, Series};
use crate::points::{MeanSe, by_radius, group_points};

/// τ/(h/v₀) of the Hertz impact (Johnson 1985, §11.4: τ ≈ 2.94 h/v₀).
pub const HERTZ_CONTACT_FACTOR: f64 = 2.9432;

/// Elastic constants of the sample seen as a homogeneous sphere. The defaults
/// are the tension-bar figures of `shatter calibrate tension` with the default
/// half-stiffness beams (docs/calibration.md: E = 8.78 GPa, ν = 0.158).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleElasticity {
    /// Young's modulus E_s (Pa).
    pub youngs_modulus: f64,
    /// Poisson ratio ν_s.
    pub poisson_ratio: f64,
}

impl Default for SampleElasticity {
    fn default() -> Self {
        SampleElasticity {
            youngs_modulus: 8.78e9,
            poisson_ratio: 0.158,
        }
    }
}

/// 1/E* = (1 − ν_s²)/E_s + (1 − ν_w²)/E_w (Pa).
#[inline]
pub fn effective_modulus(e_s: f64, nu_s: f64, e_w: f64, nu_w: f64) -> f64 {
    1.0 / ((1.0 - nu_s * nu_s) / e_s + (1.0 - nu_w * nu_w) / e_w)
}

/// E* of a sample on a rigid wall (E_w → ∞): E_s/(1 − ν_s²) (Pa). The
/// simulated plate is rigid; its only compliance is the particle contact.
#[inline]
pub fn rigid_wall_modulus(e_s: f64, nu_s: f64) -> f64 {
    e_s / (1.0 - nu_s * nu_s)
}

/// C_h = (15 M/(16 E* √R))^(2/5) of h = C_h v₀^(4/5) (m (s/m)^(4/5)).
#[inline]
pub fn hertz_compression_prefactor(mass: f64, radius: f64, e_star: f64) -> f64 {
    (15.0 * mass / (16.0 * e_star * radius.sqrt())).powf(0.4)
}

/// Hertz maximum compression h = (15 M v₀²/(16 E* √R))^(2/5) (m).
#[inline]
pub fn hertz_compression(mass: f64, radius: f64, e_star: f64, velocity: f64) -> f64 {
    hertz_compression_prefactor(mass, radius, e_star) * velocity.powf(0.8)
}

/// Hertz contact time τ = 2.9432 h/v₀ (s).
#[inline]
pub fn hertz_contact_time(mass: f64, radius: f64, e_star: f64, velocity: f64) -> f64 {
    HERTZ_CONTACT_FACTOR * hertz_compression(mass, radius, e_star, velocity) / velocity
}

/// One point (R, v₀) of B7: the unbroken runs, measured and predicted.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElasticRow {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// Number of unbroken runs averaged.
    pub runs: usize,
    /// Mean sample mass M (kg).
    pub mass: f64,
    /// E* of sample and plate (Pa).
    pub e_star: f64,
    /// ⟨h⟩ (m).
    pub max_compression: f64,
    /// Its standard error (m).
    pub max_compression_err: f64,
    /// Hertz h (m).
    pub hertz_compression: f64,
    /// ⟨τ⟩ (s).
    pub contact_time: f64,
    /// Its standard error (s).
    pub contact_time_err: f64,
    /// Hertz τ (s).
    pub hertz_contact_time: f64,
}

/// The power laws fitted at one radius: h = C_h v₀^p_h and τ = C_τ v₀^p_τ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElasticFit {
    /// Sample radius R (m).
    pub radius: f64,
    /// Number of velocities fitted.
    pub velocities: usize,
    /// p_h (Hertz: 4/5).
    pub compression_exponent: f64,
    /// Its standard error.
    pub compression_exponent_err: f64,
    /// C_h fitted (m (s/m)^p_h).
    pub compression_prefactor: f64,
    /// Its standard error.
    pub compression_prefactor_err: f64,
    /// C_h of Hertz, (15 M/(16 E* √R))^(2/5), with M the mean sample mass.
    pub hertz_compression_prefactor: f64,
    /// p_τ (Hertz: −1/5).
    pub contact_exponent: f64,
    /// Its standard error.
    pub contact_exponent_err: f64,
    /// C_τ fitted (s (m/s)^−p_τ).
    pub contact_prefactor: f64,
    /// Its standard error.
    pub contact_prefactor_err: f64,
    /// C_τ of Hertz, 2.9432 C_h.
    pub hertz_contact_prefactor: f64,
}

/// B7 rows: the runs with no broken beam and both `max_compression` and
/// `last_contact_time` in their summary, averaged per point.
pub fn elastic(runs: &[Run], sample: SampleElasticity) -> Vec<ElasticRow> {
    elastic_below(runs, sample, 0.0)
}

/// B7 rows of the runs whose final damage is at most `max_damage` (0: no
/// broken beam at all), averaged per point. A few broken beams out of 10⁵
/// (the large sample loses a handful of surface beams from 10 m/s on) leave
/// the elastic response of the sample unchanged; the runs must have run past
/// the contact (`run.quiet_after_contact`), else the quiet rule may cut them
/// in the middle of it.
pub fn elastic_below(runs: &[Run], sample: SampleElasticity, max_damage: f64) -> Vec<ElasticRow> {
    let unbroken: Vec<Run> = runs
        .iter()
        .filter(|r| {
            (r.summary.broken_beams == 0 || r.summary.damage <= max_damage)
                && r.summary.max_compression.is_some()
                && r.summary.last_contact_time.is_some()
        })
        .cloned()
        .collect();
    group_points(&unbroken)
        .into_iter()
        .map(|p| {
            let pick = |f: &dyn Fn(&Run) -> f64| -> MeanSe {
                MeanSe::of(&p.runs.iter().map(|&i| f(&unbroken[i])).collect::<Vec<_>>())
            };
            let mass = pick(&|r| r.summary.total_mass).mean;
            let e_star = rigid_wall_modulus(sample.youngs_modulus, sample.poisson_ratio);
            let h = pick(&|r| r.summary.max_compression.unwrap_or(f64::NAN));
            let tau = pick(&|r| r.summary.last_contact_time.unwrap_or(f64::NAN));
            ElasticRow {
                source: p.source,
                radius: p.radius,
                velocity: p.velocity,
                runs: h.n,
                mass,
                e_star,
                max_compression: h.mean,
                max_compression_err: h.se,
                hertz_compression: hertz_compression(mass, p.radius, e_star, p.velocity),
                contact_time: tau.mean,
                contact_time_err: tau.se,
                hertz_contact_time: hertz_contact_time(mass, p.radius, e_star, p.velocity),
            }
        })
        .collect()
}

/// Standard errors usable as fit weights: all finite and positive, else none.
pub(crate) fn weights(errors: &[f64]) -> Option<Vec<f64>> {
    // No errors at all means an unweighted fit (an empty slice would otherwise
    // pass `all` and be handed on as a weight vector of the wrong length).
    (!errors.is_empty() && errors.iter().all(|e| e.is_finite() && *e > 0.0))
        .then(|| errors.to_vec())
}

/// Fits y = C x^p by least squares in log space; returns (p, σ_p, C, σ_C).
pub(crate) fn power_law(
    x: &[f64],
    y: &[f64],
    errors: &[f64],
    what: &str,
) -> Result<[f64; 4], AnalysisError> {
    let sigma = weights(errors);
    let fit = fit_power_law_least_squares(x, y, sigma.as_deref())
        .map_err(|e| AnalysisError::stats(what, e))?;
    let (a, a_err) = fit.get("a").unwrap_or((f64::NAN, f64::NAN));
    let (tau, tau_err) = fit.get("tau").unwrap_or((f64::NAN, f64::NAN));
    Ok([-tau, tau_err, a, a_err])
}

/// Per radius with at least two velocities, the power laws h(v₀) and τ(v₀)
/// fitted in log space (weighted by the standard errors when every point has
/// one), beside the Hertz prefactors.
pub fn fit_elastic(rows: &[ElasticRow]) -> Result<Vec<ElasticFit>, AnalysisError> {
    let mut out = Vec::new();
    for (radius, range) in by_radius(rows, |r| r.radius) {
        let rows = &rows[range];
        if rows.len() < 2 {
            continue;
        }
        let v: Vec<f64> = rows.iter().map(|r| r.velocity).collect();
        let col = |f: &dyn Fn(&ElasticRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
        let h = power_law(
            &v,
            &col(&|r| r.max_compression),
            &col(&|r| r.max_compression_err),
            "B7 h(v0)",
        )?;
        let tau = power_law(
            &v,
            &col(&|r| r.contact_time),
            &col(&|r| r.contact_time_err),
            "B7 tau(v0)",
        )?;
        let mass = col(&|r| r.mass).iter().sum::<f64>() / rows.len() as f64;
        let e_star = col(&|r| r.e_star).iter().sum::<f64>() / rows.len() as f64;
        let c_h = hertz_compression_prefactor(mass, radius, e_star);
        out.push(ElasticFit {
            radius,
            velocities: rows.len(),
            compression_exponent: h[0],
            compression_exponent_err: h[1],
            compression_prefactor: h[2],
            compression_prefactor_err: h[3],
            hertz_compression_prefactor: c_h,
            contact_exponent: tau[0],
            contact_exponent_err: tau[1],
            contact_prefactor: tau[2],
            contact_prefactor_err: tau[3],
            hertz_contact_prefactor: HERTZ_CONTACT_FACTOR * c_h,
        });
    }
    Ok(out)
}

/// The power laws of one sample (radius and seed): which particles of the
/// rough surface touch first is fixed by the packing, so the seeds differ at
/// small compressions (docs/experiments.md, B7).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElasticSeedFit {
    /// Sample radius R (m).
    pub radius: f64,
    /// Seed of the sample.
    pub seed: u64,
    /// Number of velocities fitted.
    pub velocities: usize,
    /// p_h (Hertz: 4/5), unweighted (one run per point).
    pub compression_exponent: f64,
    /// Its standard error from the scatter about the power law.
    pub compression_exponent_err: f64,
    /// p_τ (Hertz: −1/5), unweighted.
    pub contact_exponent: f64,
    /// Its standard error.
    pub contact_exponent_err: f64,
    /// h / h_Hertz at the lowest velocity.
    pub compression_ratio_at_lowest: f64,
    /// h − h_Hertz at the lowest velocity (m).
    pub compression_excess_at_lowest: f64,
    /// τ / τ_Hertz at the lowest velocity.
    pub contact_ratio_at_lowest: f64,
}

/// B7 per sample: [`elastic_below`] and [`fit_elastic`] on the runs of each
/// seed alone, ordered by radius, then seed.
pub fn fit_elastic_per_seed(
    runs: &[Run],
    sample: SampleElasticity,
    max_damage: f64,
) -> Result<Vec<ElasticSeedFit>, AnalysisError> {
    let mut seeds: Vec<u64> = runs.iter().map(|r| r.summary.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let mut out = Vec::new();
    for seed in seeds {
        let mine: Vec<Run> = runs
            .iter()
            .filter(|r| r.summary.seed == seed)
            .cloned()
            .collect();
        let rows = elastic_below(&mine, sample, max_damage);
        for fit in fit_elastic(&rows)? {
            let lowest = rows
                .iter()
                .filter(|r| r.radius == fit.radius)
                .min_by(|a, b| a.velocity.total_cmp(&b.velocity));
            let at = |f: &dyn Fn(&ElasticRow) -> f64| lowest.map_or(f64::NAN, f);
            out.push(ElasticSeedFit {
                radius: fit.radius,
                seed,
                velocities: fit.velocities,
                compression_exponent: fit.compression_exponent,
                compression_exponent_err: fit.compression_exponent_err,
                contact_exponent: fit.contact_exponent,
                contact_exponent_err: fit.contact_exponent_err,
                compression_ratio_at_lowest: at(&|r| r.max_compression / r.hertz_compression),
                compression_excess_at_lowest: at(&|r| r.max_compression - r.hertz_compression),
                contact_ratio_at_lowest: at(&|r| r.contact_time / r.hertz_contact_time),
            });
        }
    }
    out.sort_by(|a, b| a.radius.total_cmp(&b.radius).then(a.seed.cmp(&b.seed)));
    Ok(out)
}

/// h(v₀) and τ(v₀) on log–log axes, measured (points) and Hertz (lines).
pub fn plot_elastic(rows: &[ElasticRow]) -> Figure {
    let mut h = Panel {
        title: "B7 maximum compression".into(),
        x_label: "v0 (m/s)".into(),
        y_label: "h (m)".into(),
        x_log: true,
        y_log: true,
        legend: Legend::UpperLeft,
        ..Panel::default()
    };
    let mut tau = Panel {
        title: "B7 contact time".into(),
        y_label: "tau (s)".into(),
        legend: Legend::LowerLeft,
        ..h.clone()
    };
    for (r, range) in by_radius(rows, |r| r.radius) {
        let rows = &rows[range];
        let label = radius_label(r);
        h.series.push(Series::points(
            label.clone(),
            rows.iter()
                .map(|r| (r.velocity, r.max_compression))
                .collect(),
            rows.iter().map(|r| r.max_compression_err).collect(),
        ));
        h.series.push(Series::curve(
            format!("Hertz, {label}"),
            rows.iter()
                .map(|r| (r.velocity, r.hertz_compression))
                .collect(),
        ));
        tau.series.push(Series::points(
            label.clone(),
            rows.iter().map(|r| (r.velocity, r.contact_time)).collect(),
            rows.iter().map(|r| r.contact_time_err).collect(),
        ));
        tau.series.push(Series::curve(
            format!("Hertz, {label}"),
            rows.iter()
                .map(|r| (r.velocity, r.hertz_contact_time))
                .collect(),
        ));
    }
    Figure {
        panels: vec![h, tau],
    }
}
