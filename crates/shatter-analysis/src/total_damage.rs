//! docs/experiments.md B6: the total (final) damage D_tot(v₀), with power laws
//! D_tot = a v₀^α below v_c and D_tot = b (v₀ − v_c)^α' above, fitted per
//! radius in log space with uncertainties, to compare with α = ξ − η of B5.

use serde::Serialize;

use crate::elastic::power_law;
use crate::input::Run;
use crate::mean_mass::{CriticalVelocity, vc_of};
use crate::order_parameter::radius_label;
use crate::plot::{Figure, Legend, Panel, Series, fit_legend};
use crate::points::{MeanSe, by_radius, group_points};

/// One point (R, v₀) of B6.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TotalDamageRow {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// `below` or `above` v_c (`below` when v_c is unknown).
    pub regime: String,
    /// v₀ (below) or v₀ − v_c (above) (m/s).
    pub scale_velocity: f64,
    /// Runs averaged.
    pub runs: usize,
    /// ⟨D_tot⟩: final damage.
    pub damage: f64,
    /// Its standard error.
    pub damage_err: f64,
}

/// A power law D_tot = C v^α fitted to one regime of one radius.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TotalDamageFit {
    /// Sample radius R (m).
    pub radius: f64,
    /// `below` (v = v₀) or `above` (v = v₀ − v_c).
    pub regime: String,
    /// v_c used (m/s; NaN below without v_c).
    pub vc: f64,
    /// Points fitted.
    pub points: usize,
    /// α.
    pub alpha: f64,
    /// Its standard error.
    pub alpha_err: f64,
    /// C.
    pub prefactor: f64,
    /// Its standard error.
    pub prefactor_err: f64,
}

/// B6 rows; `vcs` (B2) give each radius its v_c unless `vc_override` is given.
pub fn total_damage(
    runs: &[Run],
    vcs: &[CriticalVelocity],
    vc_override: Option<f64>,
) -> Vec<TotalDamageRow> {
    group_points(runs)
        .into_iter()
        .map(|p| {
            let d = MeanSe::of(
                &p.runs
                    .iter()
                    .map(|&i| runs[i].summary.damage)
                    .collect::<Vec<_>>(),
            );
            let vc = vc_override.or_else(|| vc_of(vcs, p.radius));
            let (regime, v) = match vc {
                Some(vc) if p.velocity > vc => ("above", p.velocity - vc),
                _ => ("below", p.velocity),
            };
            TotalDamageRow {
                source: p.source,
                radius: p.radius,
                velocity: p.velocity,
                regime: regime.into(),
                scale_velocity: v,
                runs: d.n,
                damage: d.mean,
                damage_err: d.se,
            }
        })
        .collect()
}

/// Power-law fits of each regime of each radius with at least two points of
/// positive damage (weighted by the standard errors when all have one). Regimes
/// that cannot be fitted are left out.
pub fn fit_total_damage(
    rows: &[TotalDamageRow],
    vcs: &[CriticalVelocity],
    vc_override: Option<f64>,
) -> Vec<TotalDamageFit> {
    let mut out = Vec::new();
    for (radius, range) in by_radius(rows, |r| r.radius) {
        let vc = vc_override.or_else(|| vc_of(vcs, radius));
        for regime in ["below", "above"] {
            let pts: Vec<&TotalDamageRow> = rows[range.clone()]
                .iter()
                .filter(|r| r.regime == regime && r.damage > 0.0 && r.scale_velocity > 0.0)
                .collect();
            if pts.len() < 2 {
                continue;
            }
            let x: Vec<f64> = pts.iter().map(|r| r.scale_velocity).collect();
            let y: Vec<f64> = pts.iter().map(|r| r.damage).collect();
            let e: Vec<f64> = pts.iter().map(|r| r.damage_err).collect();
            if let Ok([alpha, alpha_err, prefactor, prefactor_err]) =
                power_law(&x, &y, &e, "B6 D_tot")
            {
                out.push(TotalDamageFit {
                    radius,
                    regime: regime.into(),
                    vc: vc.unwrap_or(f64::NAN),
                    points: pts.len(),
                    alpha,
                    alpha_err,
                    prefactor,
                    prefactor_err,
                });
            }
        }
    }
    out
}

/// D_tot(v₀) per radius (log–log, left), and D_tot versus v₀ − v_c above v_c
/// (right) with the fitted power laws.
pub fn plot_total_damage(rows: &[TotalDamageRow], fits: &[TotalDamageFit]) -> Figure {
    let mut below = Panel {
        title: "B6 total damage".into(),
        x_label: "v0 (m/s)".into(),
        y_label: "D_tot".into(),
        x_log: true,
        y_log: true,
        legend: Legend::UpperLeft,
        ..Panel::default()
    };
    let mut above = Panel {
        title: "B6 total damage above v_c".into(),
        x_label: "v0 - v_c (m/s)".into(),
        ..below.clone()
    };
    for (r, range) in by_radius(rows, |r| r.radius) {
        let group = &rows[range];
        below.series.push(Series::points(
            radius_label(r),
            group.iter().map(|r| (r.velocity, r.damage)).collect(),
            group.iter().map(|r| r.damage_err).collect(),
        ));
        let up: Vec<&TotalDamageRow> = group.iter().filter(|r| r.regime == "above").collect();
        if !up.is_empty() {
            above.series.push(Series::points(
                radius_label(r),
                up.iter().map(|r| (r.scale_velocity, r.damage)).collect(),
                up.iter().map(|r| r.damage_err).collect(),
            ));
        }
    }
    for f in fits {
        let xs: Vec<f64> = rows
            .iter()
            .filter(|r| crate::points::same_value(r.radius, f.radius) && r.regime == f.regime)
            .map(|r| r.scale_velocity)
            .collect();
        let line: Vec<(f64, f64)> = xs
            .iter()
            .map(|&x| (x, f.prefactor * x.powf(f.alpha)))
            .collect();
        let (text, determined) = fit_legend(&[("alpha", f.alpha, f.alpha_err)]);
        let label = format!("{} v_c: {text}", f.regime);
        let panel = if f.regime == "below" {
            &mut below
        } else {
            &mut above
        };
        panel.series.push(Series::fit(label, line, determined));
    }
    let mut panels = vec![below];
    if !above.series.is_empty() {
        panels.push(above);
    }
    Figure { panels }
}
