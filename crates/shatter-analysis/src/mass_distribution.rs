//! docs/experiments.md B4: the fragment mass distribution p(m) at several v₀ for one
//! sample radius (the largest by default); a fit p(m) = a m^(−τ) exp(−m/m₀) per
//! v₀; the collapse p(m, v₀) = ⟨m⟩^(−δ) Φ(m/⟨m⟩^κ) over v₀ > v_c, and the scaling
//! relation δ = τκ.
//!
//! Conventions: the fragments of all runs (seeds) of a point are pooled, the
//! largest fragment of each run excluded (as in ⟨m⟩ of B2). Fragments of one
//! particle are the resolution limit: they are counted apart
//! (`single_particle_fraction`) and left out of the histogram, whose density is
//! normalised by all fragments, so Σ p(m) Δm + single_particle_fraction = 1.

use serde::Serialize;
use shatter_stats::collapse::{CollapseForm, CollapseOptions, Curve, collapse_with};
use shatter_stats::fit::{fit_power_law_cutoff, fit_power_law_least_squares};
use shatter_stats::histogram::log_binned_density;

use crate::error::AnalysisError;
use crate::input::Run;
use crate::mean_mass::MeanMassRow;
use crate::plot::{Figure, Panel, Series, short_number};
use crate::points::{MeanSe, group_points, same_value};

/// Options of [`mass_distribution`].
#[derive(Debug, Clone, PartialEq)]
pub struct MassDistributionOptions {
    /// Logarithmic bins per decade of mass.
    pub bins_per_decade: f64,
    /// The radius to analyse; `None`: the largest.
    pub radius: Option<f64>,
    /// v_c of that radius: only v₀ > v_c enter the collapse (all do if `None`).
    pub vc: Option<f64>,
    /// Bins fitted need at least this many fragments (fewer are noise).
    pub min_count: u64,
    /// Only bins with upper edge ≤ this fraction of M_tot are fitted ("the small
    /// fragments"; 1: all).
    pub fit_max_mass_fraction: f64,
}

impl Default for MassDistributionOptions {
    fn default() -> Self {
        MassDistributionOptions {
            bins_per_decade: 5.0,
            radius: None,
            vc: None,
            min_count: 3,
            fit_max_mass_fraction: 1.0,
        }
    }
}

/// One bin of p(m) at one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassBinRow {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// Lower bin edge (kg).
    pub mass_lo: f64,
    /// Upper bin edge (kg).
    pub mass_hi: f64,
    /// Geometric bin centre (kg).
    pub mass: f64,
    /// Fragments in the bin.
    pub count: u64,
    /// p(m) = count/(N Δm), N all fragments but the largest of each run (1/kg).
    pub density: f64,
    /// √count/(N Δm) (1/kg).
    pub density_err: f64,
}

/// Per v₀: counts, the resolution limit, ⟨m⟩ and the fit of p(m).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassDistributionRow {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// Runs pooled.
    pub runs: usize,
    /// Whether v₀ > v_c (false if v_c is unknown).
    pub above_vc: bool,
    /// Fragments pooled (the largest of each run excluded).
    pub fragments: usize,
    /// Fragments of one particle among them.
    pub single_particle_fragments: usize,
    /// Their fraction.
    pub single_particle_fraction: f64,
    /// Mean mass of a one-particle fragment: the resolution limit (kg; NaN if none).
    pub single_particle_mass: f64,
    /// ⟨m⟩ = ⟨M₂/M₁⟩ of B2 (kg).
    pub mean_mass: f64,
    /// Which form was fitted: `cutoff` (a m^(−τ) exp(−m/m₀)), `power_law`
    /// (a m^(−τ), when the bins show no cutoff: fitted 1/m₀ ≤ 0), or empty
    /// if neither could be fitted.
    pub fit: String,
    /// τ of the fitted form (NaN if no fit).
    pub tau: f64,
    /// Its standard error.
    pub tau_err: f64,
    /// m₀ (kg; +inf for the plain power law).
    pub m0: f64,
    /// Its standard error (kg).
    pub m0_err: f64,
    /// Bins fitted.
    pub fitted_bins: usize,
}

/// The collapse p(m, v₀) = ⟨m⟩^(−δ) Φ(m/⟨m⟩^κ) and the check δ = τκ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassCollapse {
    /// Number of v₀ (curves) collapsed.
    pub curves: usize,
    /// κ.
    pub kappa: f64,
    /// Its uncertainty.
    pub kappa_err: f64,
    /// δ.
    pub delta: f64,
    /// Its uncertainty.
    pub delta_err: f64,
    /// Mean τ of the fits over the collapsed v₀.
    pub tau: f64,
    /// Its standard error over those v₀.
    pub tau_err: f64,
    /// τκ, to compare with δ.
    pub tau_kappa: f64,
    /// Its uncertainty (errors of τ and κ combined in quadrature, relative).
    pub tau_kappa_err: f64,
    /// Collapse quality S at the minimum.
    pub quality: f64,
}

/// The B4 results.
#[derive(Debug, Clone, PartialEq)]
pub struct MassDistribution {
    /// The radius analysed (m).
    pub radius: f64,
    /// v_c used to select the collapsed v₀, if any.
    pub vc: Option<f64>,
    /// p(m), every point's bins.
    pub bins: Vec<MassBinRow>,
    /// One row per v₀.
    pub points: Vec<MassDistributionRow>,
    /// The collapse, if at least two v₀ could enter it.
    pub collapse: Option<MassCollapse>,
    /// Why there is no collapse, if there is none.
    pub collapse_error: Option<String>,
}

/// B4 over `runs` (with fragments read); `mean_mass` rows of B2 give ⟨m⟩ (they
/// are recomputed from the runs when absent).
pub fn mass_distribution(
    runs: &[Run],
    mean_mass: &[MeanMassRow],
    options: &MassDistributionOptions,
) -> Result<MassDistribution, AnalysisError> {
    let points = group_points(runs);
    let radius = match options.radius {
        Some(r) => r,
        None => points
            .iter()
            .map(|p| p.radius)
            .fold(f64::NEG_INFINITY, f64::max),
    };
    let chosen: Vec<_> = points
        .iter()
        .filter(|p| same_value(p.radius, radius))
        .collect();
    if chosen.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "B4 mass-distribution",
            reason: format!("no run with sample radius {radius}"),
        });
    }
    let mut bins = Vec::new();
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    let mut curve_tau = Vec::new();
    let mut curve_tau_err = Vec::new();
    for p in chosen {
        let mut masses = Vec::new();
        let mut single = Vec::new();
        for &i in &p.runs {
            // fragments are sorted by mass: skip the largest
            for f in runs[i].fragments.iter().skip(1) {
                if f.particles == 1 {
                    single.push(f.mass);
                } else if f.mass > 0.0 {
                    masses.push(f.mass);
                }
            }
        }
        let total = masses.len() + single.len();
        let m_tot = MeanSe::of(
            &p.runs
                .iter()
                .map(|&i| runs[i].summary.total_mass)
                .collect::<Vec<_>>(),
        )
        .mean;
        let mean_m = mean_mass
            .iter()
            .find(|r| same_value(r.radius, p.radius) && same_value(r.velocity, p.velocity))
            .map(|r| r.mean_mass)
            .unwrap_or_else(|| {
                MeanSe::of(
                    &p.runs
                        .iter()
                        .map(|&i| runs[i].mean_mass())
                        .collect::<Vec<_>>(),
                )
                .mean
            });
        let above_vc = options.vc.is_some_and(|vc| p.velocity > vc);
        let mut row = MassDistributionRow {
            source: p.source.clone(),
            radius: p.radius,
            velocity: p.velocity,
            runs: p.runs.len(),
            above_vc,
            fragments: total,
            single_particle_fragments: single.len(),
            single_particle_fraction: if total > 0 {
                single.len() as f64 / total as f64
            } else {
                f64::NAN
            },
            single_particle_mass: MeanSe::of(&single).mean,
            mean_mass: mean_m,
            fit: String::new(),
            tau: f64::NAN,
            tau_err: f64::NAN,
            m0: f64::NAN,
            m0_err: f64::NAN,
            fitted_bins: 0,
        };
        if !masses.is_empty() {
            let hist = log_binned_density(&masses, options.bins_per_decade)
                .map_err(|e| AnalysisError::stats("B4 p(m)", e))?;
            // renormalise from the multi-particle fragments to all fragments
            let scale = masses.len() as f64 / total as f64;
            let point_bins: Vec<MassBinRow> = hist
                .iter()
                .map(|b| MassBinRow {
                    source: p.source.clone(),
                    radius: p.radius,
                    velocity: p.velocity,
                    mass_lo: b.lo,
                    mass_hi: b.hi,
                    mass: b.centre,
                    count: b.count,
                    density: b.density * scale,
                    density_err: b.error * scale,
                })
                .collect();
            let fitted: Vec<&MassBinRow> = point_bins
                .iter()
                .filter(|b| {
                    b.count >= options.min_count
                        && b.mass_hi <= options.fit_max_mass_fraction * m_tot * (1.0 + 1e-12)
                })
                .collect();
            row.fitted_bins = fitted.len();
            if fitted.len() >= 4 {
                let x: Vec<f64> = fitted.iter().map(|b| b.mass).collect();
                let y: Vec<f64> = fitted.iter().map(|b| b.density).collect();
                let s: Vec<f64> = fitted.iter().map(|b| b.density_err).collect();
                if let Ok(fit) = fit_power_law_cutoff(&x, &y, Some(&s)) {
                    let (tau, tau_err) = fit.get("tau").unwrap_or((f64::NAN, f64::NAN));
                    let (m0, m0_err) = fit.get("x0").unwrap_or((f64::NAN, f64::NAN));
                    (row.tau, row.tau_err, row.m0, row.m0_err) = (tau, tau_err, m0, m0_err);
                    row.fit = "cutoff".into();
                } else if let Ok(fit) = fit_power_law_least_squares(&x, &y, Some(&s)) {
                    // No cutoff within the fitted bins (m₀ beyond them).
                    let (tau, tau_err) = fit.get("tau").unwrap_or((f64::NAN, f64::NAN));
                    (row.tau, row.tau_err, row.m0, row.m0_err) = (tau, tau_err, f64::INFINITY, 0.0);
                    row.fit = "power_law".into();
                }
            }
            let nonempty: Vec<&MassBinRow> = point_bins.iter().filter(|b| b.count > 0).collect();
            if (options.vc.is_none() || above_vc) && nonempty.len() >= 3 && mean_m > 0.0 {
                curves.push(Curve {
                    param: mean_m,
                    x: nonempty.iter().map(|b| b.mass).collect(),
                    y: nonempty.iter().map(|b| b.density).collect(),
                    err: Some(nonempty.iter().map(|b| b.density_err).collect()),
                });
                if row.tau.is_finite() {
                    curve_tau.push(row.tau);
                    curve_tau_err.push(row.tau_err);
                }
            }
            bins.extend(point_bins);
        }
        rows.push(row);
    }
    let (collapse, collapse_error) = if curves.len() < 2 {
        (
            None,
            Some(format!(
                "the collapse needs two v0 {}with at least three non-empty bins, got {}",
                if options.vc.is_some() {
                    "above v_c "
                } else {
                    ""
                },
                curves.len()
            )),
        )
    } else {
        // P(x) = x̄^β f(x/x̄^α) of shatter-stats: α = κ, β = −δ; start at κ = 1, δ = 2
        match collapse_with(
            &curves,
            CollapseForm::Distribution,
            &[1.0, -2.0],
            &CollapseOptions::default(),
        ) {
            Ok(c) => {
                let tau = MeanSe::of(&curve_tau);
                let (kappa, kappa_err) = (c.exponents[0], c.errors[0]);
                let tau_err = if tau.n >= 2 {
                    tau.se
                } else {
                    curve_tau_err.first().copied().unwrap_or(f64::NAN)
                };
                let tk = tau.mean * kappa;
                (
                    Some(MassCollapse {
                        curves: curves.len(),
                        kappa,
                        kappa_err,
                        delta: -c.exponents[1],
                        delta_err: c.errors[1],
                        tau: tau.mean,
                        tau_err,
                        tau_kappa: tk,
                        tau_kappa_err: tk.abs()
                            * ((tau_err / tau.mean).powi(2) + (kappa_err / kappa).powi(2)).sqrt(),
                        quality: c.quality,
                    }),
                    None,
                )
            }
            Err(e) => (None, Some(e.to_string())),
        }
    };
    Ok(MassDistribution {
        radius,
        vc: options.vc,
        bins,
        points: rows,
        collapse,
        collapse_error,
    })
}

/// p(m) per v₀ on log–log axes (left) and collapsed as ⟨m⟩^δ p versus m/⟨m⟩^κ
/// (right, when there is a collapse).
pub fn plot_mass_distribution(result: &MassDistribution) -> Figure {
    let mut raw = Panel {
        title: format!("B4 p(m), R = {} mm", short_number(result.radius * 1e3)),
        x_label: "m (kg)".into(),
        y_label: "p(m) (1/kg)".into(),
        x_log: true,
        y_log: true,
        ..Panel::default()
    };
    let mut collapsed = Panel {
        title: "B4 collapse".into(),
        x_label: "m / <m>^kappa".into(),
        y_label: "<m>^delta p(m)".into(),
        x_log: true,
        y_log: true,
        ..Panel::default()
    };
    for row in &result.points {
        let bins: Vec<&MassBinRow> = result
            .bins
            .iter()
            .filter(|b| same_value(b.velocity, row.velocity) && b.count > 0)
            .collect();
        let label = format!("v0 = {}", short_number(row.velocity));
        raw.series.push(Series::line_points(
            label.clone(),
            bins.iter().map(|b| (b.mass, b.density)).collect(),
            bins.iter().map(|b| b.density_err).collect(),
        ));
        if let Some(c) = &result.collapse
            && row.mean_mass > 0.0
            && (result.vc.is_none() || row.above_vc)
        {
            let sx = row.mean_mass.powf(-c.kappa);
            let sy = row.mean_mass.powf(c.delta);
            collapsed.series.push(Series::line_points(
                label,
                bins.iter().map(|b| (b.mass * sx, b.density * sy)).collect(),
                bins.iter().map(|b| b.density_err * sy).collect(),
            ));
        }
    }
    let mut panels = vec![raw];
    if result.collapse.is_some() {
        panels.push(collapsed);
    }
    Figure { panels }
}
