//! docs/experiments.md B3: finite-size scaling. Fit v_c(R) = v_c(∞) + A R^(−1/ν) to the
//! critical velocities of B2, then collapse ⟨M_max/M_tot⟩ = R^(−β/ν)
//! F₁((v₀ − v_c(∞)) R^(1/ν)) and ⟨m⟩ = R^(γ/ν) F₂((v₀ − v_c(∞)) R^(1/ν)) (B1, B2
//! tables), each collapse fitting ν and β (or γ) at fixed v_c(∞) by
//! `shatter_stats::fss`.

use serde::Serialize;
use shatter_stats::collapse::{CollapseOptions, Curve};
use shatter_stats::fss::{
    CriticalVelocityFit, FssCollapse, FssStart, VcProfile, collapse_mean_mass,
    collapse_order_parameter, fit_critical_velocity, profile_critical_velocity,
};

use crate::elastic::weights;
use crate::error::AnalysisError;
use crate::mean_mass::{CriticalVelocity, MeanMassRow};
use crate::order_parameter::{OrderParameterRow, radius_label};
use crate::plot::{Figure, Panel, Series};
use crate::points::by_radius;

/// Start values of the B3 collapses. `Default`: β = 0.2, γ = 1, and ν from the
/// v_c(R) fit (1 if it failed).
#[derive(Debug, Clone, PartialEq)]
pub struct FssOptions {
    /// Start of β.
    pub beta: f64,
    /// Start of γ.
    pub gamma: f64,
    /// Options of both collapses.
    pub collapse: CollapseOptions,
}

impl Default for FssOptions {
    fn default() -> Self {
        FssOptions {
            beta: 0.2,
            gamma: 1.0,
            collapse: CollapseOptions::default(),
        }
    }
}

/// The B3 results.
#[derive(Debug, Clone, PartialEq)]
pub struct FssAnalysis {
    /// v_c(R) = v_c(∞) + A R^(−1/ν) (None with too few radii: then v_c(∞) is
    /// fitted by the collapses instead).
    pub vc_fit: Option<CriticalVelocityFit>,
    /// Why the v_c(R) fit failed, if it did.
    pub vc_fit_error: Option<String>,
    /// χ² profile of the v_c(R) fit over ν ([`nu_grid`]); None with fewer than
    /// two radii with a v_c.
    pub vc_profile: Option<VcProfile>,
    /// Collapse of ⟨M_max/M_tot⟩ (ν, β).
    pub order_parameter: FssCollapse,
    /// Collapse of ⟨m⟩ (ν, γ).
    pub mean_mass: FssCollapse,
}

/// One estimated parameter of B3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExponentRow {
    /// The parameter: `v_c_inf`, `A`, `nu`, `beta`, `gamma`.
    pub parameter: String,
    /// Where it comes from: `vc_fit`, `collapse_m_max`, `collapse_mean_mass`.
    pub method: String,
    /// Estimate.
    pub value: f64,
    /// One-sigma uncertainty.
    pub error: f64,
    /// Whether the data determine it: a finite error below |value|
    /// ([`crate::bend::is_determined`]; NaN errors count as not determined).
    pub determined: bool,
}

/// One point of a collapse, raw and rescaled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollapsePoint {
    /// `m_max_over_m_tot` or `mean_mass`.
    pub quantity: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// The averaged quantity.
    pub y: f64,
    /// Its standard error.
    pub y_err: f64,
    /// (v₀ − v_c(∞)) R^(1/ν).
    pub x_scaled: f64,
    /// y R^(β/ν) or y R^(−γ/ν).
    pub y_scaled: f64,
    /// y_err rescaled alike.
    pub y_scaled_err: f64,
}

fn curves(rows: &[(f64, f64, f64, f64)]) -> Vec<Curve> {
    // rows: (R, v, y, err), sorted by R then v
    let mut out: Vec<Curve> = by_radius(rows, |r| r.0)
        .into_iter()
        .map(|(r, range)| Curve {
            param: r,
            x: rows[range.clone()].iter().map(|r| r.1).collect(),
            y: rows[range.clone()].iter().map(|r| r.2).collect(),
            err: Some(rows[range].iter().map(|r| r.3).collect()),
        })
        .collect();
    // errors for all curves or none (shatter-stats), and only if usable
    let all: Vec<f64> = out
        .iter()
        .flat_map(|c| c.err.clone().unwrap_or_default())
        .collect();
    if weights(&all).is_none() {
        for c in &mut out {
            c.err = None;
        }
    }
    out
}

fn order_rows(rows: &[OrderParameterRow]) -> Vec<(f64, f64, f64, f64)> {
    rows.iter()
        .map(|r| {
            (
                r.radius,
                r.velocity,
                r.m_max_over_m_tot,
                r.m_max_over_m_tot_err,
            )
        })
        .collect()
}

fn mass_rows(rows: &[MeanMassRow]) -> Vec<(f64, f64, f64, f64)> {
    rows.iter()
        .map(|r| (r.radius, r.velocity, r.mean_mass, r.mean_mass_err))
        .collect()
}

/// The ν grid of the v_c(R) χ² profile: 121 values spaced evenly in log ν
/// from 0.1 to 10.
pub fn nu_grid() -> Vec<f64> {
    (0..=120)
        .map(|k| 10f64.powf(-1.0 + k as f64 / 60.0))
        .collect()
}

/// B3 from the B1 and B2 tables and the B2 critical velocities.
pub fn fss(
    order: &[OrderParameterRow],
    mean_mass: &[MeanMassRow],
    vcs: &[CriticalVelocity],
    options: &FssOptions,
) -> Result<FssAnalysis, AnalysisError> {
    let n_radii = by_radius(order, |r| r.radius).len();
    if n_radii < 2 {
        return Err(AnalysisError::NoData {
            measurement: "B3 fss",
            reason: format!("finite-size scaling needs at least two sample radii, got {n_radii}"),
        });
    }
    let r: Vec<f64> = vcs.iter().map(|c| c.radius).collect();
    let vc: Vec<f64> = vcs.iter().map(|c| c.vc).collect();
    let err: Vec<f64> = vcs.iter().map(|c| c.vc_err).collect();
    let (vc_fit, vc_fit_error) = match fit_critical_velocity(&r, &vc, weights(&err).as_deref()) {
        Ok(f) if f.nu.0.is_finite() && f.nu.0 > 0.0 => (Some(f), None),
        Ok(f) => (
            None,
            Some(format!("fitted 1/nu = {} is not positive", 1.0 / f.nu.0)),
        ),
        Err(e) => (None, Some(e.to_string())),
    };
    let vc_profile = profile_critical_velocity(&r, &vc, weights(&err).as_deref(), &nu_grid()).ok();
    let start = match &vc_fit {
        Some(f) => FssStart {
            nu: f.nu.0,
            exponent: options.beta,
            v_c: f.v_c_inf.0,
            fit_v_c: false,
        },
        None => FssStart {
            nu: 1.0,
            exponent: options.beta,
            // start at the mean finite-size v_c, or mid-range without any
            v_c: if vc.is_empty() {
                order.iter().map(|r| r.velocity).sum::<f64>() / order.len() as f64
            } else {
                vc.iter().sum::<f64>() / vc.len() as f64
            },
            fit_v_c: true,
        },
    };
    let order_collapse =
        collapse_order_parameter(&curves(&order_rows(order)), &start, &options.collapse)
            .map_err(|e| AnalysisError::stats("B3 collapse of <M_max/M_tot>", e))?;
    let mass_start = FssStart {
        exponent: options.gamma,
        ..start
    };
    let mass_collapse = collapse_mean_mass(
        &curves(&mass_rows(mean_mass)),
        &mass_start,
        &options.collapse,
    )
    .map_err(|e| AnalysisError::stats("B3 collapse of <m>", e))?;
    Ok(FssAnalysis {
        vc_fit,
        vc_fit_error,
        vc_profile,
        order_parameter: order_collapse,
        mean_mass: mass_collapse,
    })
}

impl FssAnalysis {
    /// The estimates as table rows.
    pub fn exponent_rows(&self) -> Vec<ExponentRow> {
        let row = |p: &str, m: &str, (value, error): (f64, f64)| ExponentRow {
            parameter: p.into(),
            method: m.into(),
            value,
            error,
            determined: crate::bend::is_determined(value, error),
        };
        let mut out = Vec::new();
        if let Some(f) = &self.vc_fit {
            out.push(row("v_c_inf", "vc_fit", f.v_c_inf));
            out.push(row("A", "vc_fit", f.amplitude));
            out.push(row("nu", "vc_fit", f.nu));
        }
        for (c, method, name) in [
            (&self.order_parameter, "collapse_m_max", "beta"),
            (&self.mean_mass, "collapse_mean_mass", "gamma"),
        ] {
            out.push(row("nu", method, c.nu));
            out.push(row(name, method, c.exponent));
            if self.vc_fit.is_none() {
                out.push(row("v_c_inf", method, c.v_c));
            }
        }
        out
    }

    /// Both collapses, point by point, with the exponents found.
    pub fn collapse_points(
        &self,
        order: &[OrderParameterRow],
        mean_mass: &[MeanMassRow],
    ) -> Vec<CollapsePoint> {
        let mut out = Vec::new();
        let scaled =
            |quantity: &str, rows: Vec<(f64, f64, f64, f64)>, c: &FssCollapse, sign: f64| {
                let (nu, e, vc) = (c.nu.0, c.exponent.0, c.v_c.0);
                rows.into_iter()
                    .map(|(r, v, y, err)| {
                        let fy = r.powf(sign * e / nu);
                        CollapsePoint {
                            quantity: quantity.into(),
                            radius: r,
                            velocity: v,
                            y,
                            y_err: err,
                            x_scaled: (v - vc) * r.powf(1.0 / nu),
                            y_scaled: y * fy,
                            y_scaled_err: err * fy,
                        }
                    })
                    .collect::<Vec<_>>()
            };
        out.extend(scaled(
            "m_max_over_m_tot",
            order_rows(order),
            &self.order_parameter,
            1.0,
        ));
        out.extend(scaled(
            "mean_mass",
            mass_rows(mean_mass),
            &self.mean_mass,
            -1.0,
        ));
        out
    }
}

/// v_c(R) with the fitted v_c(∞) + A R^(−1/ν) (log R axis).
pub fn plot_vc_fit(vcs: &[CriticalVelocity], analysis: &FssAnalysis) -> Figure {
    let mut panel = Panel {
        title: "B3 v_c(R) = v_c(inf) + A R^(-1/nu)".into(),
        x_label: "R (m)".into(),
        y_label: "v_c (m/s)".into(),
        x_log: true,
        ..Panel::default()
    };
    panel.series.push(Series::points(
        "v_c(R) from B2",
        vcs.iter().map(|c| (c.radius, c.vc)).collect(),
        vcs.iter().map(|c| c.vc_err).collect(),
    ));
    if let Some(f) = &analysis.vc_fit {
        let (lo, hi) = vcs.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), c| {
            (lo.min(c.radius), hi.max(c.radius))
        });
        let curve = (0..=50)
            .map(|i| {
                let r = lo * (hi / lo).powf(i as f64 / 50.0);
                (r, f.v_c_inf.0 + f.amplitude.0 * r.powf(-1.0 / f.nu.0))
            })
            .collect();
        let (text, determined) = crate::plot::fit_legend(&[
            ("v_c(inf)", f.v_c_inf.0, f.v_c_inf.1),
            ("nu", f.nu.0, f.nu.1),
        ]);
        panel
            .series
            .push(Series::fit(format!("fit: {text}"), curve, determined));
    }
    Figure::single(panel)
}

/// Raw (left) and collapsed (right) curves of one quantity of [`CollapsePoint`]s.
pub fn plot_collapse(
    points: &[CollapsePoint],
    quantity: &str,
    y_label: &str,
    scaled_label: &str,
) -> Figure {
    let pts: Vec<&CollapsePoint> = points.iter().filter(|p| p.quantity == quantity).collect();
    let y_log = quantity == "mean_mass";
    let mut raw = Panel {
        title: format!("B3 {quantity}: raw"),
        x_label: "v0 (m/s)".into(),
        y_label: y_label.into(),
        y_log,
        ..Panel::default()
    };
    let mut collapsed = Panel {
        title: format!("B3 {quantity}: collapsed"),
        x_label: "(v0 - v_c(inf)) R^(1/nu)".into(),
        y_label: scaled_label.into(),
        y_log,
        ..Panel::default()
    };
    for (r, range) in by_radius(&pts, |p| p.radius) {
        let group = &pts[range];
        raw.series.push(Series::line_points(
            radius_label(r),
            group.iter().map(|p| (p.velocity, p.y)).collect(),
            group.iter().map(|p| p.y_err).collect(),
        ));
        collapsed.series.push(Series::line_points(
            radius_label(r),
            group.iter().map(|p| (p.x_scaled, p.y_scaled)).collect(),
            group.iter().map(|p| p.y_scaled_err).collect(),
        ));
    }
    Figure {
        panels: vec![raw, collapsed],
    }
}

/// The χ² profile of the v_c(R) fit over ν (left) and the v_c(∞) it gives at
/// each ν (right), with the one-sigma level χ²_min + 1 and the ν interval.
pub fn plot_vc_profile(profile: &VcProfile) -> Figure {
    let pts = &profile.points;
    let interval = |p: &&shatter_stats::fss::VcProfilePoint| {
        p.nu >= profile.nu_interval.0 && p.nu <= profile.nu_interval.1
    };
    let mut chi2 = Panel {
        title: format!(
            "B3 chi2 profile of v_c(R), {} radii, dof = {}",
            profile.sizes, profile.dof
        ),
        x_label: "nu (held fixed)".into(),
        y_label: "chi2".into(),
        x_log: true,
        ..Panel::default()
    };
    chi2.series.push(Series::curve(
        "chi2(nu)",
        pts.iter().map(|p| (p.nu, p.chi2)).collect(),
    ));
    let first = pts.first().map_or(f64::NAN, |p| p.nu);
    let last = pts.last().map_or(f64::NAN, |p| p.nu);
    let level = profile.best.chi2 + 1.0;
    chi2.series.push(Series::curve(
        format!("chi2_min + 1 = {level:.3}"),
        vec![(first, level), (last, level)],
    ));
    let mut vc = Panel {
        title: format!(
            "v_c(inf) at each nu; nu in [{:.3}, {:.3}]{}",
            profile.nu_interval.0,
            profile.nu_interval.1,
            if profile.nu_bounded {
                ""
            } else {
                " (reaches the grid edge: not determined)"
            }
        ),
        x_label: "nu (held fixed)".into(),
        y_label: "v_c(inf) (m/s)".into(),
        x_log: true,
        ..Panel::default()
    };
    // dashed when the radii do not bound ν: then no v_c(∞) is picked out
    vc.series.push(Series::fit(
        "best v_c(inf) at each nu",
        pts.iter().map(|p| (p.nu, p.v_c_inf)).collect(),
        profile.nu_bounded,
    ));
    let inside: Vec<(f64, f64)> = pts
        .iter()
        .filter(interval)
        .map(|p| (p.nu, p.v_c_inf))
        .collect();
    let inside_err: Vec<f64> = pts.iter().filter(interval).map(|p| p.v_c_inf_err).collect();
    vc.series
        .push(Series::points("chi2 <= chi2_min + 1", inside, inside_err));
    Figure {
        panels: vec![chi2, vc],
    }
}
