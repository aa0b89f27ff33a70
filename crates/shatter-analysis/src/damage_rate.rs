//! docs/experiments.md B5: the damage rate dD/dt(t) at several v₀ below and above v_c,
//! its collapse dD/dt = v^ξ Ψ(t v^η) (v = v₀ below v_c, v = v₀ − v_c above), and
//! the characteristic time t_c ∝ v^(−η).
//!
//! dD/dt is binned in time: with D(t) of `timeseries.csv` interpolated linearly
//! (and held at its last value after the run's end), the rate in the bin
//! [t_k, t_k + Δt) is (D(t_k + Δt) − D(t_k))/Δt, which is exact for the damage
//! it accumulates and smooths the step-like D(t) of a small sample. Rates are
//! averaged over the runs (seeds) of each point, with standard errors.

use serde::Serialize;
use shatter_stats::collapse::{CollapseForm, CollapseOptions, Curve, collapse_with};

use crate::elastic::power_law;
use crate::error::AnalysisError;
use crate::input::{DamageSeries, Run};
use crate::plot::{Figure, Panel, Series, fit_label, short_number};
use crate::points::{MeanSe, group_points, same_value};

/// Options of [`damage_rate`]; `Default`: largest radius, no v_c, automatic Δt.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DamageRateOptions {
    /// The radius to analyse; `None`: the largest.
    pub radius: Option<f64>,
    /// v_c of that radius (from B2 or given); `None`: every v₀ counts as below.
    pub vc: Option<f64>,
    /// Time bin Δt (s); `None`: 1/100 of the longest run.
    pub time_bin: Option<f64>,
}

/// Which side of v_c a velocity is on.
fn regime(velocity: f64, vc: Option<f64>) -> (&'static str, f64) {
    match vc {
        Some(vc) if velocity > vc => ("above", velocity - vc),
        _ => ("below", velocity),
    }
}

/// D(t) by linear interpolation, constant outside the series.
pub fn damage_at(series: &DamageSeries, t: f64) -> f64 {
    let (ts, ds) = (&series.time, &series.damage);
    if ts.is_empty() {
        return 0.0;
    }
    let k = ts.partition_point(|&x| x <= t);
    if k == 0 {
        return ds[0];
    }
    if k == ts.len() {
        return ds[k - 1];
    }
    let (t0, t1) = (ts[k - 1], ts[k]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
    ds[k - 1] + w * (ds[k] - ds[k - 1])
}

/// Binned dD/dt of one run: `bins` rates over [kΔt, (k+1)Δt), k = 0..bins.
pub fn binned_rate(series: &DamageSeries, time_bin: f64, bins: usize) -> Vec<f64> {
    (0..bins)
        .map(|k| {
            let t0 = k as f64 * time_bin;
            (damage_at(series, t0 + time_bin) - damage_at(series, t0)) / time_bin
        })
        .collect()
}

/// One time bin of ⟨dD/dt⟩ at one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamageRateRow {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// `below` or `above` v_c.
    pub regime: String,
    /// Runs averaged.
    pub runs: usize,
    /// Bin centre (s).
    pub time: f64,
    /// ⟨dD/dt⟩ (1/s).
    pub rate: f64,
    /// Its standard error (1/s).
    pub rate_err: f64,
}

/// Per v₀: the scale v of the collapse and the characteristic time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamageRatePoint {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// `below` or `above` v_c.
    pub regime: String,
    /// v = v₀ (below) or v₀ − v_c (above) (m/s).
    pub scale_velocity: f64,
    /// Runs averaged.
    pub runs: usize,
    /// t_c = Σ t ⟨dD/dt⟩ / Σ ⟨dD/dt⟩: the rate-weighted mean time (s).
    pub t_c: f64,
    /// Largest ⟨dD/dt⟩ (1/s).
    pub peak_rate: f64,
    /// Time of the largest ⟨dD/dt⟩ (s).
    pub peak_time: f64,
}

/// The collapse of one regime and the power law t_c ∝ v^(−η).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamageRateCollapse {
    /// `below` or `above`.
    pub regime: String,
    /// Number of v₀ collapsed.
    pub curves: usize,
    /// ξ of dD/dt = v^ξ Ψ(t v^η).
    pub xi: f64,
    /// Its uncertainty.
    pub xi_err: f64,
    /// η.
    pub eta: f64,
    /// Its uncertainty.
    pub eta_err: f64,
    /// −(exponent of t_c(v)), an independent estimate of η (NaN with < 2 v₀).
    pub eta_from_t_c: f64,
    /// Its standard error.
    pub eta_from_t_c_err: f64,
    /// α = ξ − η, the exponent of D_tot ∝ v^α (B6).
    pub alpha: f64,
    /// Its uncertainty (quadrature).
    pub alpha_err: f64,
    /// Collapse quality S.
    pub quality: f64,
}

/// The B5 results.
#[derive(Debug, Clone, PartialEq)]
pub struct DamageRate {
    /// The radius analysed (m).
    pub radius: f64,
    /// v_c used (m/s).
    pub vc: Option<f64>,
    /// Δt (s).
    pub time_bin: f64,
    /// ⟨dD/dt⟩(t) of every point.
    pub rows: Vec<DamageRateRow>,
    /// One row per v₀.
    pub points: Vec<DamageRatePoint>,
    /// Collapses below and above v_c (those with at least two v₀).
    pub collapses: Vec<DamageRateCollapse>,
    /// Why a regime has no collapse.
    pub notes: Vec<String>,
}

/// B5 over `runs` (with their damage series read).
pub fn damage_rate(runs: &[Run], options: &DamageRateOptions) -> Result<DamageRate, AnalysisError> {
    let points = group_points(runs);
    let radius = options.radius.unwrap_or_else(|| {
        points
            .iter()
            .map(|p| p.radius)
            .fold(f64::NEG_INFINITY, f64::max)
    });
    let chosen: Vec<_> = points
        .iter()
        .filter(|p| same_value(p.radius, radius))
        .collect();
    let end = chosen
        .iter()
        .flat_map(|p| p.runs.iter())
        .filter_map(|&i| runs[i].damage_series.time.last().copied())
        .fold(0.0f64, f64::max);
    if chosen.is_empty() || end <= 0.0 {
        return Err(AnalysisError::NoData {
            measurement: "B5 damage-rate",
            reason: format!("no run with a damage time series at sample radius {radius}"),
        });
    }
    let time_bin = options.time_bin.unwrap_or(end / 100.0);
    let bins = ((end / time_bin).ceil() as usize).max(1);
    let mut rows = Vec::new();
    let mut summary = Vec::new();
    let mut curves: Vec<(&'static str, Curve)> = Vec::new();
    for p in chosen {
        let rates: Vec<Vec<f64>> = p
            .runs
            .iter()
            .map(|&i| binned_rate(&runs[i].damage_series, time_bin, bins))
            .collect();
        let (name, v) = regime(p.velocity, options.vc);
        let mut ts = Vec::new();
        let mut means = Vec::new();
        let mut errs = Vec::new();
        for k in 0..bins {
            let m = MeanSe::of(&rates.iter().map(|r| r[k]).collect::<Vec<_>>());
            let t = (k as f64 + 0.5) * time_bin;
            rows.push(DamageRateRow {
                source: p.source.clone(),
                radius: p.radius,
                velocity: p.velocity,
                regime: name.into(),
                runs: m.n,
                time: t,
                rate: m.mean,
                rate_err: m.se,
            });
            ts.push(t);
            means.push(m.mean);
            errs.push(m.se);
        }
        let total: f64 = means.iter().sum();
        let (peak_k, peak) =
            means
                .iter()
                .copied()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (k, r)| {
                    if r > best.1 { (k, r) } else { best }
                });
        summary.push(DamageRatePoint {
            source: p.source.clone(),
            radius: p.radius,
            velocity: p.velocity,
            regime: name.into(),
            scale_velocity: v,
            runs: p.runs.len(),
            t_c: if total > 0.0 {
                ts.iter().zip(&means).map(|(t, r)| t * r).sum::<f64>() / total
            } else {
                f64::NAN
            },
            peak_rate: peak,
            peak_time: ts[peak_k],
        });
        let keep: Vec<usize> = (0..bins).filter(|&k| means[k] > 0.0).collect();
        if keep.len() >= 3 && v > 0.0 {
            // the collapse works in logs; zero-rate bins carry no shape
            curves.push((
                name,
                Curve {
                    param: v,
                    x: keep.iter().map(|&k| ts[k]).collect(),
                    y: keep.iter().map(|&k| means[k]).collect(),
                    err: None,
                },
            ));
        }
    }
    let mut collapses = Vec::new();
    let mut notes = Vec::new();
    for name in ["below", "above"] {
        let family: Vec<Curve> = curves
            .iter()
            .filter(|c| c.0 == name)
            .map(|c| c.1.clone())
            .collect();
        if family.len() < 2 {
            if options.vc.is_some() || name == "below" {
                notes.push(format!(
                    "{name} v_c: {} v0 with damage, a collapse needs two",
                    family.len()
                ));
            }
            continue;
        }
        let pts: Vec<&DamageRatePoint> = summary
            .iter()
            .filter(|p| p.regime == name && p.t_c.is_finite())
            .collect();
        let v: Vec<f64> = pts.iter().map(|p| p.scale_velocity).collect();
        let t_c: Vec<f64> = pts.iter().map(|p| p.t_c).collect();
        let peak: Vec<f64> = pts.iter().map(|p| p.peak_rate).collect();
        // starts from the scaling of t_c and of the peak rate
        // A failed t_c(v) fit reports NaN, and the collapse starts from η = 1.
        let t_c_fit = power_law(&v, &t_c, &[], "B5 t_c(v)").ok();
        let p_t = t_c_fit.map_or(-1.0, |f| f[0]);
        let (eta_from_t_c, eta_from_t_c_err) =
            t_c_fit.map_or((f64::NAN, f64::NAN), |f| (-f[0], f[1]));
        let [p_r, ..] =
            power_law(&v, &peak, &[], "B5 peak rate(v)").unwrap_or([1.0, f64::NAN, 1.0, 0.0]);
        // dD/dt = v^ξ Ψ(t v^η) ⇔ shatter-stats Power form x' = t v^a, y' = y v^b with a = η, b = −ξ
        // if the power-law starts pull the curves apart, start from η = 0, where
        // the curves overlap in time by construction
        let options = CollapseOptions::default();
        let result = collapse_with(&family, CollapseForm::Power, &[-p_t, -p_r], &options)
            .or_else(|_| collapse_with(&family, CollapseForm::Power, &[0.0, -p_r], &options));
        match result {
            Ok(c) => {
                let (eta, eta_err) = (c.exponents[0], c.errors[0]);
                let (xi, xi_err) = (-c.exponents[1], c.errors[1]);
                collapses.push(DamageRateCollapse {
                    regime: name.into(),
                    curves: family.len(),
                    xi,
                    xi_err,
                    eta,
                    eta_err,
                    eta_from_t_c,
                    eta_from_t_c_err,
                    alpha: xi - eta,
                    alpha_err: xi_err.hypot(eta_err),
                    quality: c.quality,
                });
            }
            Err(e) => notes.push(format!("{name} v_c: {e}")),
        }
    }
    Ok(DamageRate {
        radius,
        vc: options.vc,
        time_bin,
        rows,
        points: summary,
        collapses,
        notes,
    })
}

/// ⟨dD/dt⟩(t) per v₀ (log–log), and per regime the collapsed v^(−ξ) dD/dt versus t v^η.
pub fn plot_damage_rate(result: &DamageRate) -> Figure {
    let mut raw = Panel {
        title: format!("B5 dD/dt, R = {} mm", short_number(result.radius * 1e3)),
        x_label: "t (s)".into(),
        y_label: "dD/dt (1/s)".into(),
        x_log: true,
        y_log: true,
        ..Panel::default()
    };
    let mut panels = Vec::new();
    let mut collapsed: Vec<Panel> = result
        .collapses
        .iter()
        .map(|c| Panel {
            title: format!(
                "B5 collapse {} v_c: {}, {}",
                c.regime,
                fit_label("xi", c.xi, c.xi_err),
                fit_label("eta", c.eta, c.eta_err)
            ),
            x_label: "t v^eta".into(),
            y_label: "v^(-xi) dD/dt".into(),
            x_log: true,
            y_log: true,
            ..Panel::default()
        })
        .collect();
    for p in &result.points {
        let rows: Vec<&DamageRateRow> = result
            .rows
            .iter()
            .filter(|r| same_value(r.velocity, p.velocity) && r.rate > 0.0)
            .collect();
        let label = format!("v0 = {} ({})", short_number(p.velocity), p.regime);
        raw.series.push(Series::line_points(
            label.clone(),
            rows.iter().map(|r| (r.time, r.rate)).collect(),
            rows.iter().map(|r| r.rate_err).collect(),
        ));
        for (c, panel) in result.collapses.iter().zip(collapsed.iter_mut()) {
            if c.regime == p.regime && p.scale_velocity > 0.0 {
                let (sx, sy) = (p.scale_velocity.powf(c.eta), p.scale_velocity.powf(-c.xi));
                panel.series.push(Series::line_points(
                    label.clone(),
                    rows.iter().map(|r| (r.time * sx, r.rate * sy)).collect(),
                    rows.iter().map(|r| r.rate_err * sy).collect(),
                ));
            }
        }
    }
    panels.push(raw);
    panels.extend(collapsed);
    Figure { panels }
}
