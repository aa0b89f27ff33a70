//! docs/experiments.md part A, three-point bending of the 2D model, from `shatter
//! bend` run directories ([`crate::bend_input`]), grouped by (limit, m):
//!
//! | item | function | tables |
//! |---|---|---|
//! | A1 F(t)/F_max, t_peak, t_tot | [`bend_force`] | [`ForceRow`], [`ForceRunRow`], [`MeanForceRow`] |
//! | A2 D(m) = B + A m^(−μ) | [`bend_damage`] | [`DamageRow`], [`FitRow`] |
//! | A3 bursts P(Δ), P(duration), P(T), collapse | [`bend_bursts`] | [`BurstRow`], [`BurstRunRow`], [`BinRow`], [`CollapsePointRow`], [`FitRow`] |
//! | A4 crack tip, FPZ, l_CTJ, l_nucl | [`bend_crack`] | [`CrackEventRow`], [`CrackRunRow`], [`BinRow`], [`FitRow`] |
//! | A5 damage profile d(r) | [`bend_profile`] | [`ProfileRunRow`], [`ProfileBinRow`], [`FitRow`] |
//! | A6 stress σ(r) and the stress map | [`bend_stress`] | [`StressBinRow`], [`StressMapRow`], [`FitRow`] |
//!
//! The event-sequence algorithms (bursts, tip, FPZ, classification, profiles)
//! and their definitions are in [`crate::crackling`]. Lengths are in units of
//! the cell size l_p; durations and waiting times of bursts are counted in time
//! steps dt (the unit in which they are discrete; dt differs by a few percent
//! between seeds, so seconds would smear the smallest bins). Every fit is
//! reported parameter by parameter in [`FitRow`]s with its uncertainty.
//!
//! Conventions chosen here, where the source leaves them open (docs/experiments.md part A):
//! - **A1** mean curves: each run's F/F_max is interpolated linearly on a
//!   common grid of t/t_peak and averaged over all runs of the group; a run
//!   that ended before a grid point counts there with its last F/F_max (its
//!   state when it ended: ≈ 0 once cut through, the force it relaxed at
//!   otherwise), and the row counts those runs (`ended`).
//! - **A3** distributions: sizes Δ and durations of the *kept* bursts; durations
//!   of zero steps (single-step bursts) cannot enter logarithmic bins and are
//!   counted apart; waiting times as set by [`WaitingTimes`]. Exponents by the
//!   discrete CSN MLE (all three quantities are integers in their units),
//!   with a bootstrap percentile interval. The collapse over the m of one limit
//!   scales each group's density by its x̄, the mean of the samples in its
//!   histogram; f is fitted to all collapsed points together.
//! - **A4** p(l_nucl) counts nucleations while the tip, before the break, lies
//!   within [`BendOptions::tip_window`] of the depth (default [0.4, 0.6]).
//!   κ of p ∝ l^(−κ): continuous CSN MLE with bootstrap (primary) and least
//!   squares on the log-binned density (secondary, labelled so).
//! - **A5** d(r): beams ahead of the tip pooled over the runs of a group in
//!   bins of r of width [`BendOptions::profile_bin`]; d = broken/beams; its error
//!   is the posterior standard deviation of a binomial fraction with a flat
//!   prior, √(p(1−p)/(n+3)), p = (k+1)/(n+2), which stays positive at d = 0, 1.
//! - **A6** σ(r): mean axial stress of the *intact* interface beams at and
//!   ahead of the tip (the stress field they carry; `stress_all` counts broken
//!   beams as 0). The fit r^(−ω) exp(−(r/r₀)^ϑ) covers the tensile zone: the
//!   bins from the tip up to the first bin whose mean is ≤ 0; the compressive
//!   bins above stay in the table but are not fitted (a power law with a
//!   cutoff cannot change sign). The map: beam stresses (broken beams 0) on a
//!   grid of cells of [`BendOptions::map_cell`] l_p, averaged over the beams in
//!   each cell and over the runs of the group.

use std::collections::HashMap;

use serde::Serialize;
use shatter_stats::FitResult;
use shatter_stats::collapse::{CollapseForm, CollapseOptions, Curve, collapse_with};
use shatter_stats::fit::{
    fit_offset_power_law, fit_power_law_cutoff, fit_power_law_least_squares,
    fit_power_law_plus_exponential, fit_stretched_power_law,
};
use shatter_stats::histogram::{Bin, log_binned_density, log_binned_density_discrete};
use shatter_stats::powerlaw::{
    CiMethod, PowerLawFit, PowerLawOptions, XMin, bootstrap_continuous, bootstrap_discrete,
};

use crate::bend_input::{
    BendRun, BreakRow, InterfaceBeam, read_breaks, read_force, read_half_height, read_interface,
    read_stress_map,
};
use crate::crackling::{
    BreakClass, BurstOptions, CrackState, InterfaceBreak, StressedBeam, WaitingTimes, damage_ahead,
    detect_bursts, half_height_state, linear_bin, stress_ahead,
};
use crate::error::AnalysisError;
use crate::fbm::ExponentOptions;
use crate::heatmap::HeatMap;
use crate::plot::{
    Figure, Legend, NOT_DETERMINED, Panel, Series, fit_legend, short_number, value_error,
};
use crate::points::{MeanSe, same_value};

/// Settings of the part-A measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BendOptions {
    /// t_corr in time steps; `None`: each run's own (summary `t_corr`/`dt`).
    pub t_corr_steps: Option<f64>,
    /// Spatial filter of bursts: largest h/Δ kept, in l_p (docs/experiments.md A3: 2).
    pub max_spread_per_break: f64,
    /// Waiting times before or after the spatial filter.
    pub waiting: WaitingTimes,
    /// Logarithmic bins per decade of the A3 and A4 distributions.
    pub bins_per_decade: f64,
    /// A4: nucleations count for p(l_nucl) while the tip / depth is in [lo, hi].
    pub tip_window: (f64, f64),
    /// A5, A6: width of the bins of r (l_p).
    pub profile_bin: f64,
    /// A6: side of the cells of the stress map (l_p).
    pub map_cell: f64,
    /// Points of the common t/t_peak grid of the A1 mean curves.
    pub force_grid: usize,
    /// Power-law MLEs: smallest tail and bootstrap.
    pub exponent: ExponentOptions,
}

impl Default for BendOptions {
    fn default() -> Self {
        BendOptions {
            t_corr_steps: None,
            max_spread_per_break: 2.0,
            waiting: WaitingTimes::BeforeFilter,
            bins_per_decade: 5.0,
            tip_window: (0.4, 0.6),
            profile_bin: 1.0,
            map_cell: 2.0,
            force_grid: 200,
            exponent: ExponentOptions::default(),
        }
    }
}

impl BendOptions {
    /// Checks the ranges; the message names the setting.
    pub fn check(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} {v} is not allowed: expected a number > 0"))
            }
        };
        if let Some(t) = self.t_corr_steps {
            positive("t_corr (steps)", t)?;
        }
        positive("burst spread per break (l_p)", self.max_spread_per_break)?;
        positive("bins per decade", self.bins_per_decade)?;
        positive("profile bin (l_p)", self.profile_bin)?;
        positive("map cell (l_p)", self.map_cell)?;
        let (lo, hi) = self.tip_window;
        if !(0.0..=1.0).contains(&lo) || !(0.0..=1.0).contains(&hi) || lo >= hi {
            return Err(format!(
                "tip window [{lo}, {hi}] is not allowed: expected 0 <= lo < hi <= 1 (fractions of the depth)"
            ));
        }
        if self.force_grid < 2 {
            return Err(format!(
                "force grid {} is not allowed: expected at least 2 points",
                self.force_grid
            ));
        }
        Ok(())
    }
}

// ---------------------------------------------------------------- groups

/// The runs of one (limit, m).
#[derive(Debug, Clone, PartialEq)]
pub struct BendGroup {
    /// `stretching`, `bending` or `explicit`.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Indices of its runs.
    pub runs: Vec<usize>,
    /// Distinct sources of its runs, joined by `;`.
    pub source: String,
}

impl BendGroup {
    /// Legend label.
    pub fn label(&self) -> String {
        format!("{} m = {}", self.limit, short_number(self.weibull_shape))
    }
}

/// Groups runs by (limit, m), sorted by limit then m.
pub fn group_bend_runs(runs: &[BendRun]) -> Vec<BendGroup> {
    let mut groups: Vec<BendGroup> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        match groups
            .iter_mut()
            .find(|g| g.limit == r.limit && same_value(g.weibull_shape, r.weibull_shape))
        {
            Some(g) => {
                g.runs.push(i);
                if !g.source.split(';').any(|s| s == r.source) {
                    g.source.push(';');
                    g.source.push_str(&r.source);
                }
            }
            None => groups.push(BendGroup {
                limit: r.limit.clone(),
                weibull_shape: r.weibull_shape,
                runs: vec![i],
                source: r.source.clone(),
            }),
        }
    }
    groups.sort_by(|a, b| {
        a.limit
            .cmp(&b.limit)
            .then(a.weibull_shape.total_cmp(&b.weibull_shape))
    });
    groups
}

/// The distinct limits of `groups`, in order.
fn limits(groups: &[BendGroup]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for g in groups {
        if !out.contains(&g.limit) {
            out.push(g.limit.clone());
        }
    }
    out
}

// ---------------------------------------------------------------- fits

/// One fitted parameter (or a fit that failed, with `parameter` empty and the
/// reason in `note`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitRow {
    /// `stretching`, `bending` or `explicit`.
    pub limit: String,
    /// Weibull exponent m; NaN for a fit over all m of the limit (collapses).
    pub weibull_shape: f64,
    /// What is fitted (e.g. `size`, `l_ctj`, `d(r)`).
    pub quantity: String,
    /// The functional form or method.
    pub form: String,
    /// Parameter name.
    pub parameter: String,
    /// Its value.
    pub value: f64,
    /// Its standard error (NaN where none).
    pub error: f64,
    /// Lower end of a confidence interval (MLE bootstrap; NaN otherwise).
    pub ci_low: f64,
    /// Upper end.
    pub ci_high: f64,
    /// Data points (bins, m values or curves) or samples fitted.
    pub points: usize,
    /// χ²/dof of a least-squares fit (NaN otherwise).
    pub reduced_chi2: f64,
    /// Why there is no fit, or a caveat.
    pub note: String,
}

/// Context of a set of [`FitRow`]s.
#[derive(Debug, Clone)]
struct FitContext<'a> {
    limit: &'a str,
    weibull_shape: f64,
    quantity: &'a str,
    form: &'a str,
    points: usize,
}

impl FitContext<'_> {
    fn row(&self, parameter: &str, value: f64, error: f64) -> FitRow {
        FitRow {
            limit: self.limit.to_string(),
            weibull_shape: self.weibull_shape,
            quantity: self.quantity.to_string(),
            form: self.form.to_string(),
            parameter: parameter.to_string(),
            value,
            error,
            ci_low: f64::NAN,
            ci_high: f64::NAN,
            points: self.points,
            reduced_chi2: f64::NAN,
            note: String::new(),
        }
    }

    fn failed(&self, note: impl Into<String>) -> FitRow {
        FitRow {
            note: note.into(),
            ..self.row("", f64::NAN, f64::NAN)
        }
    }

    /// Rows of a least-squares fit, parameters renamed by `names` (fit name,
    /// reported name) in that order; a parameter whose error is not below its
    /// magnitude is marked not determined ([`UNDETERMINED`]).
    fn least_squares(&self, fit: &FitResult, names: &[(&str, &str)]) -> Vec<FitRow> {
        let converged = if fit.converged {
            None
        } else {
            Some("Levenberg-Marquardt did not converge")
        };
        names
            .iter()
            .filter_map(|(from, to)| {
                let (v, e) = fit.get(from)?;
                let notes: Vec<&str> = converged
                    .into_iter()
                    .chain((!is_determined(v, e)).then_some(UNDETERMINED))
                    .collect();
                Some(FitRow {
                    reduced_chi2: fit.reduced_chi2(),
                    note: notes.join("; "),
                    ..self.row(to, v, e)
                })
            })
            .collect()
    }

    /// Rows of a power-law MLE: the exponent (`name`), x_min, the tail size and
    /// the KS distance.
    fn mle(&self, fit: &PowerLawFit, name: &str) -> Vec<FitRow> {
        let std = match fit.ci_method {
            CiMethod::Bootstrap { alpha_std, .. } => alpha_std,
            CiMethod::Normal => f64::NAN,
        };
        vec![
            FitRow {
                ci_low: fit.ci.0,
                ci_high: fit.ci.1,
                note: format!(
                    "error: Fisher information; CI: {:.0} % bootstrap (std {})",
                    100.0 * fit.ci_level,
                    short_number(std)
                ),
                ..self.row(name, fit.alpha, fit.alpha_err)
            },
            self.row("x_min", fit.x_min, f64::NAN),
            self.row("n_tail", fit.n_tail as f64, f64::NAN),
            self.row("ks", fit.ks, f64::NAN),
        ]
    }
}

/// The note of a fitted parameter the data do not determine.
pub const UNDETERMINED: &str = "not determined: error >= |value|";

/// Whether a fitted value is determined by the data: a finite value with a
/// finite standard error below its magnitude (a 1σ interval that excludes
/// zero). A fit that returns, say, a = 1e20 ± 1e25 has found a flat
/// direction of χ², not a number to report.
pub fn is_determined(value: f64, error: f64) -> bool {
    value.is_finite() && error.is_finite() && error < value.abs()
}

/// Smallest tail of an MLE over `n` samples: the configured one, but at most
/// half of the samples and at least 10.
fn min_tail(options: &ExponentOptions, n: usize) -> usize {
    options.min_tail.min(n / 2).max(10)
}

/// Refuses samples with a single distinct value, which no power law describes.
fn distinct<T: PartialEq + std::fmt::Display>(samples: &[T]) -> Result<(), String> {
    match samples.first() {
        Some(first) if samples.iter().all(|v| v == first) => Err(format!(
            "all {} samples are equal ({first}): no power law to fit",
            samples.len()
        )),
        _ => Ok(()),
    }
}

fn discrete_mle(samples: &[u64], options: &ExponentOptions) -> Result<PowerLawFit, String> {
    distinct(samples)?;
    let opts = PowerLawOptions {
        x_min: XMin::Scan,
        x_max: None,
        min_tail: min_tail(options, samples.len()),
    };
    bootstrap_discrete(samples, &opts, &options.bootstrap).map_err(|e| e.to_string())
}

fn continuous_mle(samples: &[f64], options: &ExponentOptions) -> Result<PowerLawFit, String> {
    distinct(samples)?;
    let opts = PowerLawOptions {
        x_min: XMin::ScanAmong(200),
        x_max: None,
        min_tail: min_tail(options, samples.len()),
    };
    bootstrap_continuous(samples, &opts, &options.bootstrap).map_err(|e| e.to_string())
}

/// Method name of the discrete MLE rows.
pub const DISCRETE_MLE: &str = "discrete power-law MLE (CSN, x_min by KS, bootstrap CI)";
/// Method name of the continuous MLE rows.
pub const CONTINUOUS_MLE: &str = "continuous power-law MLE (CSN, x_min by KS, bootstrap CI)";

// ---------------------------------------------------------------- A1

/// One sample of F(t) of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceRow {
    /// Campaign or run directory.
    pub source: String,
    /// Run directory name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// t (s).
    pub time: f64,
    /// t / t_peak.
    pub time_over_peak: f64,
    /// F (N).
    pub force: f64,
    /// F / F_max.
    pub force_over_max: f64,
}

/// Peak and end of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceRunRow {
    /// Campaign or run directory.
    pub source: String,
    /// Run directory name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// F_max (N).
    pub peak_force: f64,
    /// t_peak (s).
    pub peak_time: f64,
    /// t_tot: time of the last break (s; NaN without breaks).
    pub last_break_time: f64,
    /// t_tot / t_peak.
    pub last_break_over_peak: f64,
    /// Why the run ended.
    pub stop_reason: String,
}

/// One point of the mean F/F_max(t/t_peak) of a group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeanForceRow {
    /// Sources of the group.
    pub source: String,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// t / t_peak.
    pub time_over_peak: f64,
    /// Runs averaged: all of the group's.
    pub runs: usize,
    /// Of them, the runs that ended before this t / t_peak and count with
    /// their last F / F_max.
    pub ended: usize,
    /// Mean F / F_max.
    pub force_over_max: f64,
    /// Its standard error.
    pub force_over_max_err: f64,
}

/// A1 results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ForceAnalysis {
    /// Every sample of every run.
    pub curves: Vec<ForceRow>,
    /// Peak and t_tot of every run.
    pub runs: Vec<ForceRunRow>,
    /// Mean curves per group.
    pub means: Vec<MeanForceRow>,
}

/// Linear interpolation of y(x) at `x` (xs ascending); `None` outside.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    let (first, last) = (*xs.first()?, *xs.last()?);
    if !(x >= first && x <= last) {
        return None;
    }
    let k = xs.partition_point(|&v| v < x);
    if k == 0 {
        return Some(ys[0]);
    }
    let (x0, x1) = (xs[k - 1], xs[k]);
    let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 1.0 };
    Some(ys[k - 1] + t * (ys[k] - ys[k - 1]))
}

/// A1: F(t)/F_max against t/t_peak per run and the mean per group.
pub fn bend_force(runs: &[BendRun], options: &BendOptions) -> Result<ForceAnalysis, AnalysisError> {
    let mut out = ForceAnalysis::default();
    let mut scaled: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for run in runs {
        let series = read_force(&run.dir.join("timeseries.csv"))?;
        let (k_max, f_series_max) =
            series
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |(k, m), (i, s)| {
                    if s.force > m { (i, s.force) } else { (k, m) }
                });
        let f_max = if run.peak_force > 0.0 {
            run.peak_force
        } else {
            f_series_max
        };
        let t_peak = if run.peak_time > 0.0 {
            run.peak_time
        } else {
            series.get(k_max).map_or(f64::NAN, |s| s.time)
        };
        let (mut us, mut fs) = (Vec::new(), Vec::new());
        for s in &series {
            let (u, f) = (s.time / t_peak, s.force / f_max);
            us.push(u);
            fs.push(f);
            out.curves.push(ForceRow {
                source: run.source.clone(),
                run: run.run.clone(),
                seed: run.seed,
                limit: run.limit.clone(),
                weibull_shape: run.weibull_shape,
                time: s.time,
                time_over_peak: u,
                force: s.force,
                force_over_max: f,
            });
        }
        let t_tot = run.last_break_time.unwrap_or(f64::NAN);
        out.runs.push(ForceRunRow {
            source: run.source.clone(),
            run: run.run.clone(),
            seed: run.seed,
            limit: run.limit.clone(),
            weibull_shape: run.weibull_shape,
            peak_force: f_max,
            peak_time: t_peak,
            last_break_time: t_tot,
            last_break_over_peak: t_tot / t_peak,
            stop_reason: run.stop_reason.clone(),
        });
        scaled.push((us, fs));
    }
    for g in group_bend_runs(runs) {
        let u_max = g
            .runs
            .iter()
            .filter_map(|&i| scaled[i].0.last().copied())
            .filter(|u| u.is_finite())
            .fold(0.0, f64::max);
        if u_max <= 0.0 {
            continue;
        }
        let n = options.force_grid;
        for k in 0..n {
            let u = u_max * k as f64 / (n - 1) as f64;
            // Every run of the group counts at every u: a run that has ended
            // before u keeps its last F/F_max (so the mean never jumps when a
            // run drops out); `ended` says how many did.
            let mut ended = 0;
            let values: Vec<f64> = g
                .runs
                .iter()
                .filter_map(|&i| {
                    let (us, fs) = &scaled[i];
                    match us.last() {
                        Some(&last) if u > last => {
                            ended += 1;
                            fs.last().copied()
                        }
                        _ => interpolate(us, fs, u),
                    }
                })
                .collect();
            if values.is_empty() {
                continue;
            }
            let m = MeanSe::of(&values);
            out.means.push(MeanForceRow {
                source: g.source.clone(),
                limit: g.limit.clone(),
                weibull_shape: g.weibull_shape,
                time_over_peak: u,
                runs: m.n,
                ended,
                force_over_max: m.mean,
                force_over_max_err: m.se,
            });
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------- A2

/// D before the peak of one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamageRow {
    /// Sources of the group.
    pub source: String,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Runs averaged.
    pub runs: usize,
    /// Mean fraction of interface beams broken before the peak.
    pub damage: f64,
    /// Its standard error (NaN for one run).
    pub damage_err: f64,
}

/// A2 results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DamageAnalysis {
    /// D(m) per group.
    pub points: Vec<DamageRow>,
    /// D(m) = B + A m^(−μ) per limit.
    pub fits: Vec<FitRow>,
}

/// Form name of the A2 fit.
pub const DAMAGE_FORM: &str = "D(m) = B + A m^(-mu), least squares";

/// A2: D before the peak vs m per limit, and the fit D(m) = B + A m^(−μ)
/// (weighted by the standard errors when every point has one; needs four m).
pub fn bend_damage(runs: &[BendRun]) -> DamageAnalysis {
    let groups = group_bend_runs(runs);
    let mut out = DamageAnalysis::default();
    for g in &groups {
        let d: Vec<f64> = g.runs.iter().map(|&i| runs[i].damage_before_peak).collect();
        let m = MeanSe::of(&d);
        out.points.push(DamageRow {
            source: g.source.clone(),
            limit: g.limit.clone(),
            weibull_shape: g.weibull_shape,
            runs: m.n,
            damage: m.mean,
            damage_err: m.se,
        });
    }
    for limit in limits(&groups) {
        let pts: Vec<&DamageRow> = out.points.iter().filter(|p| p.limit == limit).collect();
        let ctx = FitContext {
            limit: &limit,
            weibull_shape: f64::NAN,
            quantity: "D",
            form: DAMAGE_FORM,
            points: pts.len(),
        };
        out.fits.extend(fit_damage(&ctx, &pts));
    }
    out
}

fn fit_damage(ctx: &FitContext, pts: &[&DamageRow]) -> Vec<FitRow> {
    if pts.len() < 4 {
        return vec![ctx.failed(format!(
            "a 3-parameter fit needs at least 4 values of m, got {}",
            pts.len()
        ))];
    }
    let x: Vec<f64> = pts.iter().map(|p| p.weibull_shape).collect();
    let y: Vec<f64> = pts.iter().map(|p| p.damage).collect();
    let s: Vec<f64> = pts.iter().map(|p| p.damage_err).collect();
    let weighted = s.iter().all(|e| e.is_finite() && *e > 0.0);
    match fit_offset_power_law(&x, &y, weighted.then_some(&s[..])) {
        Ok(fit) => {
            let mut rows = ctx.least_squares(&fit, &[("c", "B"), ("a", "A"), ("mu", "mu")]);
            if !weighted {
                for r in &mut rows {
                    let unweighted =
                        "unweighted (some m has a single run): errors from the scatter";
                    r.note = if r.note.is_empty() {
                        unweighted.to_string()
                    } else {
                        format!("{}; {unweighted}", r.note)
                    };
                }
            }
            rows
        }
        Err(e) => vec![ctx.failed(e.to_string())],
    }
}

// ---------------------------------------------------------------- A3

/// One burst of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BurstRow {
    /// Campaign or run directory.
    pub source: String,
    /// Run directory name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Index of the burst in the run.
    pub index: usize,
    /// Step of its first break.
    pub first_step: u64,
    /// Time of its first break (s).
    pub start: f64,
    /// Time of its last break (s).
    pub end: f64,
    /// Size Δ (breaks).
    pub size: usize,
    /// Duration end − start (s).
    pub duration: f64,
    /// Duration in time steps.
    pub duration_steps: u64,
    /// h = Σ|y_k − y_(k+1)| (l_p).
    pub spread: f64,
    /// h/Δ (l_p).
    pub spread_per_break: f64,
    /// Kept by the spatial filter h/Δ ≤ threshold.
    pub kept: bool,
    /// Waiting time to the next burst (s; NaN where none).
    pub waiting_time: f64,
    /// The same in steps (empty where none).
    pub waiting_steps: Option<u64>,
}

/// Burst counts of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BurstRunRow {
    /// Campaign or run directory.
    pub source: String,
    /// Run directory name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// t_corr used (steps).
    pub t_corr_steps: f64,
    /// t_corr used (s).
    pub t_corr: f64,
    /// Breaks.
    pub breaks: usize,
    /// Bursts detected.
    pub bursts: usize,
    /// Dropped by the spatial filter.
    pub dropped: usize,
    /// Kept.
    pub kept: usize,
    /// Waiting times: `before_filter` or `after_filter`.
    pub waiting: String,
}

/// One logarithmic bin of a distribution of one group (A3, A4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BinRow {
    /// Sources of the group.
    pub source: String,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// The quantity (`size`, `duration`, `waiting_time`; `l_ctj`, `l_nucl`).
    pub quantity: String,
    /// Its unit (`breaks`, `dt`, `l_p`).
    pub unit: String,
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Geometric centre.
    pub x: f64,
    /// Samples in the bin.
    pub count: u64,
    /// Probability density count/(N·width).
    pub density: f64,
    /// √count/(N·width).
    pub density_err: f64,
    /// Samples of the distribution N.
    pub samples: usize,
    /// Their mean x̄ (the scale of the A3 collapse).
    pub mean: f64,
}

/// One bin of a collapsed A3 distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollapsePointRow {
    /// Limit.
    pub limit: String,
    /// Weibull exponent m of the curve.
    pub weibull_shape: f64,
    /// The quantity.
    pub quantity: String,
    /// x̄ of the curve.
    pub mean: f64,
    /// x / x̄^α.
    pub x_scaled: f64,
    /// P / x̄^β.
    pub density_scaled: f64,
    /// Its error.
    pub density_scaled_err: f64,
}

/// A3 results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BurstAnalysis {
    /// Every burst.
    pub bursts: Vec<BurstRow>,
    /// Counts per run.
    pub runs: Vec<BurstRunRow>,
    /// P(Δ), P(duration), P(T) per group.
    pub bins: Vec<BinRow>,
    /// Exponents, collapses and fits of f.
    pub fits: Vec<FitRow>,
    /// The collapsed curves.
    pub collapsed: Vec<CollapsePointRow>,
    /// Remarks (zero durations, missing fits).
    pub notes: Vec<String>,
}

/// The three A3 quantities: name, unit.
pub const BURST_QUANTITIES: [(&str, &str); 3] = [
    ("size", "breaks"),
    ("duration", "dt"),
    ("waiting_time", "dt"),
];

/// Form of the fits of f in A3.
pub const STRETCHED_FORM: &str = "a x^(-tau) exp(-(x/b)^delta), least squares in log space";
/// Form of the fit of f on the collapsed A3 curve.
pub const COLLAPSED_FIT_FORM: &str = "f(x) = a x^(-tau) exp(-(x/b)^delta) on the collapsed curve";
/// Form of the A3 collapse.
pub const COLLAPSE_FORM: &str =
    "collapse P(x) = mean^beta f(x/mean^alpha) (Houdayer-Hartmann, width errors)";

fn interface_breaks(rows: &[BreakRow]) -> Vec<InterfaceBreak> {
    rows.iter()
        .map(|b| InterfaceBreak {
            step: b.step,
            time: b.time,
            beam: b.beam,
            height: b.y_interface,
        })
        .collect()
}

fn bin_rows(
    group: &BendGroup,
    quantity: &str,
    unit: &str,
    bins: &[Bin],
    samples: usize,
    mean: f64,
) -> Vec<BinRow> {
    bins.iter()
        .map(|b| BinRow {
            source: group.source.clone(),
            limit: group.limit.clone(),
            weibull_shape: group.weibull_shape,
            quantity: quantity.to_string(),
            unit: unit.to_string(),
            lo: b.lo,
            hi: b.hi,
            x: b.centre,
            count: b.count,
            density: b.density,
            density_err: b.error,
            samples,
            mean,
        })
        .collect()
}

/// Fit of the stretched form to the non-empty bins with at least 3 samples.
fn fit_stretched(ctx: &FitContext, x: &[f64], y: &[f64], s: &[f64]) -> Vec<FitRow> {
    let ctx = FitContext {
        points: x.len(),
        ..ctx.clone()
    };
    if x.len() < 5 {
        return vec![ctx.failed(format!(
            "needs 5 bins with at least 3 samples each, got {}",
            x.len()
        ))];
    }
    match fit_stretched_power_law(x, y, Some(s)) {
        Ok(fit) => ctx.least_squares(
            &fit,
            &[("a", "a"), ("tau", "tau"), ("b", "b"), ("delta", "delta")],
        ),
        Err(e) => vec![ctx.failed(e.to_string())],
    }
}

/// A3: bursts of every run; per group P(Δ), P(duration), P(T) with their MLE
/// exponents and the fit of a x^(−τ) exp(−(x/b)^δ); per limit the collapse
/// over m and the fit of f to the collapsed curve.
pub fn bend_bursts(
    runs: &[BendRun],
    options: &BendOptions,
) -> Result<BurstAnalysis, AnalysisError> {
    let mut out = BurstAnalysis::default();
    // per run: (sizes, durations in steps, waiting times in steps)
    let mut samples: Vec<[Vec<u64>; 3]> = Vec::new();
    for run in runs {
        let breaks = interface_breaks(&read_breaks(&run.dir.join("breaks.csv"))?);
        let t_corr_steps = options.t_corr_steps.unwrap_or(run.correlation_steps);
        let bursts = detect_bursts(
            &breaks,
            &BurstOptions {
                t_corr_steps,
                max_spread_per_break: options.max_spread_per_break * run.cell_size,
                waiting: options.waiting,
            },
        );
        let dropped = bursts.iter().filter(|b| !b.kept).count();
        out.runs.push(BurstRunRow {
            source: run.source.clone(),
            run: run.run.clone(),
            seed: run.seed,
            limit: run.limit.clone(),
            weibull_shape: run.weibull_shape,
            t_corr_steps,
            t_corr: t_corr_steps * run.dt,
            breaks: breaks.len(),
            bursts: bursts.len(),
            dropped,
            kept: bursts.len() - dropped,
            waiting: options.waiting.name().into(),
        });
        let mut own: [Vec<u64>; 3] = Default::default();
        for (index, b) in bursts.iter().enumerate() {
            if b.kept {
                own[0].push(b.size as u64);
                own[1].push(b.duration_steps);
            }
            if let Some(w) = b.waiting_steps {
                own[2].push(w);
            }
            out.bursts.push(BurstRow {
                source: run.source.clone(),
                run: run.run.clone(),
                seed: run.seed,
                limit: run.limit.clone(),
                weibull_shape: run.weibull_shape,
                index,
                first_step: b.first_step,
                start: b.start,
                end: b.end,
                size: b.size,
                duration: b.duration,
                duration_steps: b.duration_steps,
                spread: b.spread / run.cell_size,
                spread_per_break: b.spread / run.cell_size / b.size as f64,
                kept: b.kept,
                waiting_time: b.waiting_time,
                waiting_steps: b.waiting_steps,
            });
        }
        samples.push(own);
    }
    let groups = group_bend_runs(runs);
    // curves for the collapse: (limit, quantity) → (m, curve)
    let mut curves: HashMap<(String, usize), Vec<(f64, Curve)>> = HashMap::new();
    for g in &groups {
        for (q, (quantity, unit)) in BURST_QUANTITIES.iter().enumerate() {
            let all: Vec<u64> = g.runs.iter().flat_map(|&i| samples[i][q].clone()).collect();
            let zeros = all.iter().filter(|&&v| v == 0).count();
            let pooled: Vec<u64> = all.into_iter().filter(|&v| v > 0).collect();
            if zeros > 0 {
                out.notes.push(format!(
                    "{} {quantity}: {zeros} value(s) of 0 {unit} (single-step bursts) left out of the logarithmic bins",
                    g.label()
                ));
            }
            let ctx = FitContext {
                limit: &g.limit,
                weibull_shape: g.weibull_shape,
                quantity,
                form: DISCRETE_MLE,
                points: pooled.len(),
            };
            if pooled.is_empty() {
                out.fits.push(ctx.failed("no samples"));
                continue;
            }
            let mean = pooled.iter().sum::<u64>() as f64 / pooled.len() as f64;
            let bins = log_binned_density_discrete(&pooled, options.bins_per_decade)
                .map_err(|e| AnalysisError::stats(format!("A3 P({quantity})"), e))?;
            out.bins
                .extend(bin_rows(g, quantity, unit, &bins, pooled.len(), mean));
            match discrete_mle(&pooled, &options.exponent) {
                Ok(fit) => out.fits.extend(ctx.mle(&fit, "alpha")),
                Err(e) => out.fits.push(ctx.failed(e)),
            }
            let fitted: Vec<&Bin> = bins.iter().filter(|b| b.count >= 3).collect();
            out.fits.extend(fit_stretched(
                &FitContext {
                    form: STRETCHED_FORM,
                    ..ctx.clone()
                },
                &fitted.iter().map(|b| b.centre).collect::<Vec<_>>(),
                &fitted.iter().map(|b| b.density).collect::<Vec<_>>(),
                &fitted.iter().map(|b| b.error).collect::<Vec<_>>(),
            ));
            let nonempty: Vec<&Bin> = bins.iter().filter(|b| b.count > 0).collect();
            if nonempty.len() >= 3 {
                curves.entry((g.limit.clone(), q)).or_default().push((
                    g.weibull_shape,
                    Curve {
                        param: mean,
                        x: nonempty.iter().map(|b| b.centre).collect(),
                        y: nonempty.iter().map(|b| b.density).collect(),
                        err: Some(nonempty.iter().map(|b| b.error).collect()),
                    },
                ));
            }
        }
    }
    for limit in limits(&groups) {
        for (q, (quantity, _)) in BURST_QUANTITIES.iter().enumerate() {
            let family = curves.remove(&(limit.clone(), q)).unwrap_or_default();
            let ctx = FitContext {
                limit: &limit,
                weibull_shape: f64::NAN,
                quantity,
                form: COLLAPSE_FORM,
                points: family.len(),
            };
            if family.len() < 2 {
                out.fits.push(ctx.failed(format!(
                    "the collapse needs two values of m with three non-empty bins each, got {}",
                    family.len()
                )));
                continue;
            }
            let fam: Vec<Curve> = family.iter().map(|(_, c)| c.clone()).collect();
            let c = match collapse_with(
                &fam,
                CollapseForm::Distribution,
                &[1.0, -1.0],
                &CollapseOptions::default(),
            ) {
                Ok(c) => c,
                Err(e) => {
                    out.fits.push(ctx.failed(e.to_string()));
                    continue;
                }
            };
            let (alpha, beta) = (c.exponents[0], c.exponents[1]);
            out.fits.push(ctx.row("alpha", alpha, c.errors[0]));
            out.fits.push(ctx.row("beta", beta, c.errors[1]));
            out.fits.push(ctx.row("quality", c.quality, f64::NAN));
            let mut points: Vec<CollapsePointRow> = Vec::new();
            for (m, curve) in &family {
                let (sx, sy) = (curve.param.powf(-alpha), curve.param.powf(-beta));
                let err = curve.err.as_deref().unwrap_or(&[]);
                for k in 0..curve.x.len() {
                    points.push(CollapsePointRow {
                        limit: limit.clone(),
                        weibull_shape: *m,
                        quantity: quantity.to_string(),
                        mean: curve.param,
                        x_scaled: curve.x[k] * sx,
                        density_scaled: curve.y[k] * sy,
                        density_scaled_err: err.get(k).copied().unwrap_or(f64::NAN) * sy,
                    });
                }
            }
            let mut sorted: Vec<&CollapsePointRow> = points
                .iter()
                .filter(|p| p.density_scaled_err > 0.0)
                .collect();
            sorted.sort_by(|a, b| a.x_scaled.total_cmp(&b.x_scaled));
            out.fits.extend(fit_stretched(
                &FitContext {
                    form: COLLAPSED_FIT_FORM,
                    ..ctx.clone()
                },
                &sorted.iter().map(|p| p.x_scaled).collect::<Vec<_>>(),
                &sorted.iter().map(|p| p.density_scaled).collect::<Vec<_>>(),
                &sorted
                    .iter()
                    .map(|p| p.density_scaled_err)
                    .collect::<Vec<_>>(),
            ));
            out.collapsed.extend(points);
        }
    }
    Ok(out)
}

/// The correlation windows of the A3 window table (steps dt): the source's
/// literal t_corr = 10 Δt and three wider ones (docs/experiments.md A3).
pub const BURST_WINDOWS: [f64; 4] = [10.0, 30.0, 100.0, 300.0];

/// Bursts of one group at one correlation window (the A3 window table).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BurstWindowRow {
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// t_corr (steps dt).
    pub t_corr_steps: f64,
    /// t_corr over the load-transfer time l_p/c (mean over the runs that
    /// record l_p/c; NaN where none does).
    pub t_corr_over_transfer_time: f64,
    /// Runs.
    pub runs: usize,
    /// Interface breaks.
    pub breaks: usize,
    /// Bursts detected.
    pub bursts: usize,
    /// Bursts kept by the spatial filter.
    pub kept: usize,
    /// Fraction of the kept bursts that are single breaks.
    pub single_fraction: f64,
    /// Mean size of the kept bursts (breaks).
    pub mean_size: f64,
    /// Largest kept burst (breaks).
    pub max_size: usize,
    /// Median waiting time (steps; NaN without waiting times).
    pub median_waiting_steps: f64,
    /// Exponent of P(Δ) (discrete MLE) and its error; NaN without a fit.
    pub size_alpha: f64,
    pub size_alpha_error: f64,
    /// Exponent of P(duration) and its error.
    pub duration_alpha: f64,
    pub duration_alpha_error: f64,
    /// Exponent of P(T) and its error.
    pub waiting_alpha: f64,
    pub waiting_alpha_error: f64,
    /// `determined`, or why an exponent is not given.
    pub note: String,
}

/// The A3 window table and the analysis of each window.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BurstWindows {
    /// One row per group and window.
    pub rows: Vec<BurstWindowRow>,
    /// Each window (steps dt) with its full A3 analysis.
    pub analyses: Vec<(f64, BurstAnalysis)>,
}

/// A3 at every window of `windows` (steps dt): the full analysis of each
/// window and one [`BurstWindowRow`] per group and window.
pub fn bend_burst_windows(
    runs: &[BendRun],
    options: &BendOptions,
    windows: &[f64],
) -> Result<BurstWindows, AnalysisError> {
    let mut rows = Vec::new();
    let mut analyses = Vec::new();
    for &w in windows {
        let o = BendOptions {
            t_corr_steps: Some(w),
            ..*options
        };
        let a = bend_bursts(runs, &o)?;
        for g in group_bend_runs(runs) {
            let members = |limit: &str, m: f64| same_group(limit, m, &g);
            let kept: Vec<&BurstRow> = a
                .bursts
                .iter()
                .filter(|b| b.kept && members(&b.limit, b.weibull_shape))
                .collect();
            let mut waiting: Vec<u64> = a
                .bursts
                .iter()
                .filter(|b| members(&b.limit, b.weibull_shape))
                .filter_map(|b| b.waiting_steps)
                .collect();
            waiting.sort_unstable();
            let median = match waiting.len() {
                0 => f64::NAN,
                n if n % 2 == 1 => waiting[n / 2] as f64,
                n => 0.5 * (waiting[n / 2 - 1] + waiting[n / 2]) as f64,
            };
            let (detected, breaks) = a
                .runs
                .iter()
                .filter(|r| members(&r.limit, r.weibull_shape))
                .fold((0, 0), |(d, b), r| (d + r.bursts, b + r.breaks));
            let transfer: Vec<f64> = g
                .runs
                .iter()
                .filter_map(|&i| runs[i].load_transfer_time.map(|t| w * runs[i].dt / t))
                .collect();
            let exponent = |quantity: &str| {
                a.fits
                    .iter()
                    .find(|f| {
                        members(&f.limit, f.weibull_shape)
                            && f.quantity == quantity
                            && f.form == DISCRETE_MLE
                            && f.parameter == "alpha"
                    })
                    .map_or((f64::NAN, f64::NAN), |f| (f.value, f.error))
            };
            let (size, duration, wait) = (
                exponent("size"),
                exponent("duration"),
                exponent("waiting_time"),
            );
            let missing: Vec<&str> = [("size", size), ("duration", duration), ("waiting", wait)]
                .iter()
                .filter(|(_, (v, e))| !is_determined(*v, *e))
                .map(|(name, _)| *name)
                .collect();
            let sizes = kept.iter().map(|b| b.size);
            rows.push(BurstWindowRow {
                limit: g.limit.clone(),
                weibull_shape: g.weibull_shape,
                t_corr_steps: w,
                t_corr_over_transfer_time: if transfer.is_empty() {
                    f64::NAN
                } else {
                    transfer.iter().sum::<f64>() / transfer.len() as f64
                },
                runs: g.runs.len(),
                breaks,
                bursts: detected,
                kept: kept.len(),
                single_fraction: kept.iter().filter(|b| b.size == 1).count() as f64
                    / kept.len().max(1) as f64,
                mean_size: sizes.clone().sum::<usize>() as f64 / kept.len().max(1) as f64,
                max_size: sizes.max().unwrap_or(0),
                median_waiting_steps: median,
                size_alpha: size.0,
                size_alpha_error: size.1,
                duration_alpha: duration.0,
                duration_alpha_error: duration.1,
                waiting_alpha: wait.0,
                waiting_alpha_error: wait.1,
                note: if missing.is_empty() {
                    "determined".into()
                } else {
                    format!("not determined: {}", missing.join(", "))
                },
            });
        }
        analyses.push((w, a));
    }
    Ok(BurstWindows { rows, analyses })
}

// ---------------------------------------------------------------- A4

/// One break of one run, classified (A4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrackEventRow {
    /// Campaign or run directory.
    pub source: String,
    /// Run directory name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Step.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// t / t_peak.
    pub time_over_peak: f64,
    /// Beam index.
    pub beam: u32,
    /// Height of the broken beam (l_p).
    pub height: f64,
    /// `tip_jump`, `nucleation` or `inside_fpz`.
    pub class: String,
    /// l_CTJ or l_nucl (l_p; NaN inside the FPZ).
    pub length: f64,
    /// Tip before the break (l_p).
    pub tip_before: f64,
    /// End of the FPZ before the break (l_p; the tip when the FPZ is empty).
    pub fpz_end_before: f64,
    /// Tip after the break (l_p; the depth once cut through).
    pub tip_after: f64,
    /// Tip after the break / depth.
    pub tip_after_over_depth: f64,
    /// FPZ length after the break (l_p).
    pub fpz_length_after: f64,
    /// Whether the tip before the break was inside the half-height window.
    pub near_half_height: bool,
}

/// Counts of one run (A4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrackRunRow {
    /// Campaign or run directory.
    pub source: String,
    /// Run directory name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Interface beams.
    pub interface_beams: usize,
    /// Breaks.
    pub breaks: usize,
    /// Crack-tip jumps.
    pub tip_jumps: usize,
    /// Nucleations ahead of the FPZ.
    pub nucleations: usize,
    /// Of them, with the tip in the half-height window.
    pub nucleations_near_half_height: usize,
    /// Breaks inside the FPZ.
    pub inside_fpz: usize,
    /// Final tip / depth.
    pub final_tip_over_depth: f64,
    /// Largest FPZ length (l_p).
    pub max_fpz_length: f64,
}

/// A4 results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CrackAnalysis {
    /// Every break, classified, with the tip and FPZ after it.
    pub events: Vec<CrackEventRow>,
    /// Counts per run.
    pub runs: Vec<CrackRunRow>,
    /// p(l_CTJ), p(l_nucl) per group.
    pub bins: Vec<BinRow>,
    /// Their fits.
    pub fits: Vec<FitRow>,
    /// Remarks.
    pub notes: Vec<String>,
}

/// Positions of the interface beams by beam index.
fn positions(interface: &[InterfaceBeam]) -> HashMap<u32, usize> {
    interface
        .iter()
        .enumerate()
        .map(|(p, b)| (b.beam, p))
        .collect()
}

fn interface_of(run: &BendRun) -> Result<Vec<InterfaceBeam>, AnalysisError> {
    let path = run.dir.join("interface.csv");
    read_interface(&path).map_err(|e| match e {
        AnalysisError::Io { path, source } if source.kind() == std::io::ErrorKind::NotFound => {
            AnalysisError::Format {
                path,
                reason: "missing: the run predates interface.csv (rerun it with this shatter)"
                    .into(),
            }
        }
        e => e,
    })
}

/// The breaks of a run as (step, interface position), checked against the interface.
fn break_positions(
    run: &BendRun,
    breaks: &[BreakRow],
    index: &HashMap<u32, usize>,
) -> Result<Vec<(u64, usize)>, AnalysisError> {
    breaks
        .iter()
        .map(|b| {
            index
                .get(&b.beam)
                .map(|&p| (b.step, p))
                .ok_or_else(|| AnalysisError::Format {
                    path: run.dir.join("breaks.csv"),
                    reason: format!("beam {} broke but is not in interface.csv", b.beam),
                })
        })
        .collect()
}

/// Form of the two-regime fit of A4.
pub const TWO_REGIME_FORM: &str = "p(l) = a l^(-gamma) + c exp(-l/b), least squares in log space";
/// Form of the secondary power-law estimate.
pub const LEAST_SQUARES_POWER_LAW: &str =
    "p ~ l^(-kappa), least squares on the log-binned density (secondary estimate)";

fn fit_lengths(
    group: &BendGroup,
    quantity: &str,
    lengths: &[f64],
    options: &BendOptions,
    out: &mut CrackAnalysis,
) {
    let ctx = FitContext {
        limit: &group.limit,
        weibull_shape: group.weibull_shape,
        quantity,
        form: TWO_REGIME_FORM,
        points: lengths.len(),
    };
    let positive: Vec<f64> = lengths.iter().copied().filter(|&l| l > 0.0).collect();
    if positive.len() < lengths.len() {
        out.notes.push(format!(
            "{} {quantity}: {} length(s) of 0 (beams at equal height) left out",
            group.label(),
            lengths.len() - positive.len()
        ));
    }
    if positive.is_empty() {
        out.fits.push(ctx.failed("no samples"));
        return;
    }
    let mean = positive.iter().sum::<f64>() / positive.len() as f64;
    let bins = match log_binned_density(&positive, options.bins_per_decade) {
        Ok(b) => b,
        Err(e) => {
            out.fits.push(ctx.failed(e.to_string()));
            return;
        }
    };
    out.bins.extend(bin_rows(
        group,
        quantity,
        "l_p",
        &bins,
        positive.len(),
        mean,
    ));
    let fitted: Vec<&Bin> = bins.iter().filter(|b| b.count >= 3).collect();
    let x: Vec<f64> = fitted.iter().map(|b| b.centre).collect();
    let y: Vec<f64> = fitted.iter().map(|b| b.density).collect();
    let s: Vec<f64> = fitted.iter().map(|b| b.error).collect();
    let two = FitContext {
        points: x.len(),
        ..ctx.clone()
    };
    if x.len() < 5 {
        out.fits.push(two.failed(format!(
            "needs 5 bins with at least 3 samples each, got {}",
            x.len()
        )));
    } else {
        match fit_power_law_plus_exponential(&x, &y, Some(&s)) {
            Ok(fit) => out.fits.extend(two.least_squares(
                &fit,
                &[("a", "a"), ("gamma", "gamma"), ("c", "c"), ("b", "b")],
            )),
            Err(e) => out.fits.push(two.failed(e.to_string())),
        }
    }
    let mle = FitContext {
        form: CONTINUOUS_MLE,
        ..ctx.clone()
    };
    match continuous_mle(&positive, &options.exponent) {
        Ok(fit) => out.fits.extend(mle.mle(&fit, "kappa")),
        Err(e) => out.fits.push(mle.failed(e)),
    }
    let ls = FitContext {
        form: LEAST_SQUARES_POWER_LAW,
        points: x.len(),
        ..ctx.clone()
    };
    if x.len() < 2 {
        out.fits
            .push(ls.failed("needs 2 bins with at least 3 samples"));
    } else {
        match fit_power_law_least_squares(&x, &y, Some(&s)) {
            Ok(fit) => out
                .fits
                .extend(ls.least_squares(&fit, &[("a", "a"), ("tau", "kappa")])),
            Err(e) => out.fits.push(ls.failed(e.to_string())),
        }
    }
}

/// A4: every break classified (tip jump, nucleation, inside the FPZ), the tip
/// and FPZ length after it; per group p(l_CTJ) over the whole run and p(l_nucl)
/// with the tip in the half-height window, with their fits.
pub fn bend_crack(runs: &[BendRun], options: &BendOptions) -> Result<CrackAnalysis, AnalysisError> {
    let mut out = CrackAnalysis::default();
    // per run: (jump lengths, nucleation lengths near half height), in l_p
    let mut lengths: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    let (lo, hi) = options.tip_window;
    for run in runs {
        let interface = interface_of(run)?;
        let index = positions(&interface);
        let breaks = read_breaks(&run.dir.join("breaks.csv"))?;
        let order = break_positions(run, &breaks, &index)?;
        let l_p = run.cell_size;
        let mut state =
            CrackState::new(interface.iter().map(|b| b.y_interface).collect(), run.depth);
        let mut own = (Vec::new(), Vec::new());
        let mut counts = [0usize; 4];
        let mut max_fpz = 0.0_f64;
        for (b, &(_, p)) in breaks.iter().zip(&order) {
            let c = state.break_beam(p).map_err(|e| AnalysisError::Format {
                path: run.dir.join("breaks.csv"),
                reason: format!("beam {}: {e}", b.beam),
            })?;
            let near = (lo..=hi).contains(&(c.tip_before / run.depth));
            match c.class {
                BreakClass::TipJump => {
                    counts[0] += 1;
                    own.0.push(c.length / l_p);
                }
                BreakClass::Nucleation => {
                    counts[1] += 1;
                    if near {
                        counts[2] += 1;
                        own.1.push(c.length / l_p);
                    }
                }
                BreakClass::InsideFpz => counts[3] += 1,
            }
            max_fpz = max_fpz.max(c.fpz_length_after / l_p);
            out.events.push(CrackEventRow {
                source: run.source.clone(),
                run: run.run.clone(),
                seed: run.seed,
                limit: run.limit.clone(),
                weibull_shape: run.weibull_shape,
                step: b.step,
                time: b.time,
                time_over_peak: b.time / run.peak_time,
                beam: b.beam,
                height: b.y_interface / l_p,
                class: c.class.name().into(),
                length: c.length / l_p,
                tip_before: c.tip_before / l_p,
                fpz_end_before: c.fpz_end_before / l_p,
                tip_after: c.tip_after / l_p,
                tip_after_over_depth: c.tip_after / run.depth,
                fpz_length_after: c.fpz_length_after / l_p,
                near_half_height: near,
            });
        }
        out.runs.push(CrackRunRow {
            source: run.source.clone(),
            run: run.run.clone(),
            seed: run.seed,
            limit: run.limit.clone(),
            weibull_shape: run.weibull_shape,
            interface_beams: interface.len(),
            breaks: breaks.len(),
            tip_jumps: counts[0],
            nucleations: counts[1],
            nucleations_near_half_height: counts[2],
            inside_fpz: counts[3],
            final_tip_over_depth: state.tip_height() / run.depth,
            max_fpz_length: max_fpz,
        });
        lengths.push(own);
    }
    for g in group_bend_runs(runs) {
        let jumps: Vec<f64> = g.runs.iter().flat_map(|&i| lengths[i].0.clone()).collect();
        let nucl: Vec<f64> = g.runs.iter().flat_map(|&i| lengths[i].1.clone()).collect();
        fit_lengths(&g, "l_ctj", &jumps, options, &mut out);
        fit_lengths(&g, "l_nucl", &nucl, options, &mut out);
    }
    Ok(out)
}

// ---------------------------------------------------------------- A5

/// The half-height moment of one run (A5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileRunRow {
    /// Campaign or run directory.
    pub source: String,
    /// Run directory name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Whether the tip reached half height.
    pub reached: bool,
    /// Step of the moment, replayed from breaks.csv (empty if not reached).
    pub step: Option<u64>,
    /// `half_height_step` of summary.json (empty if absent).
    pub summary_step: Option<u64>,
    /// Breaks applied up to the moment.
    pub breaks_applied: usize,
    /// Tip height at the moment (l_p).
    pub tip: f64,
    /// Tip / depth.
    pub tip_over_depth: f64,
    /// Broken beams ahead of the tip.
    pub broken_ahead: usize,
    /// `agrees`, `differs` or `absent`: the replayed state against half_height.csv.
    pub half_height_csv: String,
    /// Beams whose intact flag differs from half_height.csv.
    pub mismatched_beams: usize,
}

/// One bin of d(r) of one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileBinRow {
    /// Sources of the group.
    pub source: String,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Runs that reached half height.
    pub runs: usize,
    /// Lower edge of r (l_p).
    pub r_lo: f64,
    /// Upper edge (l_p).
    pub r_hi: f64,
    /// Bin centre (l_p).
    pub r: f64,
    /// Beams in the bin, all runs.
    pub beams: usize,
    /// Broken among them.
    pub broken: usize,
    /// d = broken / beams.
    pub damage: f64,
    /// Posterior standard deviation of d (see the module docs).
    pub damage_err: f64,
}

/// A5 results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProfileAnalysis {
    /// The moment of every run.
    pub runs: Vec<ProfileRunRow>,
    /// d(r) per group.
    pub bins: Vec<ProfileBinRow>,
    /// d(r) ∝ r^(−ρ) exp(−r/r₀) per group.
    pub fits: Vec<FitRow>,
    /// Remarks.
    pub notes: Vec<String>,
}

/// Form of the A5 fit.
pub const PROFILE_FORM: &str = "d(r) = a r^(-rho) exp(-r/r0), least squares in log space";

/// Posterior standard deviation of a binomial fraction k/n with a flat prior.
pub fn fraction_error(k: usize, n: usize) -> f64 {
    let p = (k as f64 + 1.0) / (n as f64 + 2.0);
    (p * (1.0 - p) / (n as f64 + 3.0)).sqrt()
}

/// A5: the damage profile ahead of the tip at the moment it passes half
/// height, replayed from breaks.csv and interface.csv (and checked against
/// half_height.csv when present), pooled per group, with the fit.
pub fn bend_profile(
    runs: &[BendRun],
    options: &BendOptions,
) -> Result<ProfileAnalysis, AnalysisError> {
    let mut out = ProfileAnalysis::default();
    // per run: (r, broken) of the beams ahead of the tip, if reached
    let mut ahead: Vec<Option<Vec<(f64, bool)>>> = Vec::new();
    for run in runs {
        let interface = interface_of(run)?;
        let index = positions(&interface);
        let breaks = read_breaks(&run.dir.join("breaks.csv"))?;
        let order = break_positions(run, &breaks, &index)?;
        let replay = half_height_state(
            interface.iter().map(|b| b.y_interface).collect(),
            run.depth,
            &order,
        )
        .map_err(|e| AnalysisError::Format {
            path: run.dir.join("breaks.csv"),
            reason: e.to_string(),
        })?;
        let mut row = ProfileRunRow {
            source: run.source.clone(),
            run: run.run.clone(),
            seed: run.seed,
            limit: run.limit.clone(),
            weibull_shape: run.weibull_shape,
            reached: replay.is_some(),
            step: None,
            summary_step: run.half_height_step,
            breaks_applied: 0,
            tip: f64::NAN,
            tip_over_depth: f64::NAN,
            broken_ahead: 0,
            half_height_csv: "absent".into(),
            mismatched_beams: 0,
        };
        let Some((state, applied)) = replay else {
            out.notes.push(format!(
                "{}: the crack tip never reached half height",
                run.dir.display()
            ));
            out.runs.push(row);
            ahead.push(None);
            continue;
        };
        row.step = Some(breaks[applied - 1].step);
        row.breaks_applied = applied;
        row.tip = state.tip_height() / run.cell_size;
        row.tip_over_depth = state.tip_height() / run.depth;
        let own = damage_ahead(&state, run.cell_size);
        row.broken_ahead = own.iter().filter(|a| a.1).count();
        let hh = run.dir.join("half_height.csv");
        if hh.is_file() {
            let beams = read_half_height(&hh)?;
            let mut mismatched = 0;
            for b in &beams {
                match index.get(&b.beam) {
                    Some(&p) if state.broken()[p] != b.intact => {}
                    _ => mismatched += 1,
                }
            }
            mismatched += interface.len().saturating_sub(beams.len());
            row.mismatched_beams = mismatched;
            row.half_height_csv = if mismatched == 0 { "agrees" } else { "differs" }.into();
            if mismatched > 0 {
                out.notes.push(format!(
                    "{}: the replayed half-height state differs from half_height.csv in {mismatched} beam(s)",
                    run.dir.display()
                ));
            }
        }
        if let (Some(a), Some(b)) = (row.step, row.summary_step)
            && a != b
        {
            out.notes.push(format!(
                "{}: replayed half-height step {a}, summary.json says {b}",
                run.dir.display()
            ));
        }
        out.runs.push(row);
        ahead.push(Some(own));
    }
    let w = options.profile_bin;
    for g in group_bend_runs(runs) {
        let reached: Vec<&Vec<(f64, bool)>> =
            g.runs.iter().filter_map(|&i| ahead[i].as_ref()).collect();
        let ctx = FitContext {
            limit: &g.limit,
            weibull_shape: g.weibull_shape,
            quantity: "d(r)",
            form: PROFILE_FORM,
            points: 0,
        };
        if reached.is_empty() {
            out.fits
                .push(ctx.failed("no run of the group reached half height"));
            continue;
        }
        let mut counts: Vec<(usize, usize)> = Vec::new();
        for &(r, broken) in reached.iter().flat_map(|v| v.iter()) {
            let k = linear_bin(r, w);
            if counts.len() <= k {
                counts.resize(k + 1, (0, 0));
            }
            counts[k].0 += 1;
            counts[k].1 += usize::from(broken);
        }
        let first = out.bins.len();
        for (k, &(n, broken)) in counts.iter().enumerate().filter(|(_, c)| c.0 > 0) {
            out.bins.push(ProfileBinRow {
                source: g.source.clone(),
                limit: g.limit.clone(),
                weibull_shape: g.weibull_shape,
                runs: reached.len(),
                r_lo: k as f64 * w,
                r_hi: (k + 1) as f64 * w,
                r: (k as f64 + 0.5) * w,
                beams: n,
                broken,
                damage: broken as f64 / n as f64,
                damage_err: fraction_error(broken, n),
            });
        }
        let fitted: Vec<&ProfileBinRow> =
            out.bins[first..].iter().filter(|b| b.broken > 0).collect();
        let ctx = FitContext {
            points: fitted.len(),
            ..ctx
        };
        out.fits.extend(fit_profile(
            &ctx,
            &fitted.iter().map(|b| b.r).collect::<Vec<_>>(),
            &fitted.iter().map(|b| b.damage).collect::<Vec<_>>(),
            &fitted.iter().map(|b| b.damage_err).collect::<Vec<_>>(),
        ));
    }
    Ok(out)
}

/// d(r) = a r^(−ρ) exp(−r/r₀) on the bins with a broken beam.
fn fit_profile(ctx: &FitContext, r: &[f64], d: &[f64], err: &[f64]) -> Vec<FitRow> {
    if r.len() < 4 {
        return vec![ctx.failed(format!("needs 4 bins with a broken beam, got {}", r.len()))];
    }
    match fit_power_law_cutoff(r, d, Some(err)) {
        Ok(fit) => ctx.least_squares(&fit, &[("a", "a"), ("tau", "rho"), ("x0", "r0")]),
        Err(e) => vec![ctx.failed(e.to_string())],
    }
}

// ---------------------------------------------------------------- A6

/// One bin of σ(r) of one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StressBinRow {
    /// Sources of the group.
    pub source: String,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Runs with half_height.csv.
    pub runs: usize,
    /// Lower edge of r (l_p; the tip is at 0).
    pub r_lo: f64,
    /// Upper edge (l_p).
    pub r_hi: f64,
    /// Bin centre (l_p).
    pub r: f64,
    /// Interface beams in the bin, all runs.
    pub beams: usize,
    /// Intact among them.
    pub intact: usize,
    /// Mean axial stress of the intact beams (Pa, tension positive; NaN if none).
    pub stress: f64,
    /// Its standard error s/√n (NaN for n < 2).
    pub stress_err: f64,
    /// Mean over all beams of the bin, broken beams as 0 (Pa).
    pub stress_all: f64,
    /// Its standard error.
    pub stress_all_err: f64,
    /// Whether the bin entered the fit (the tensile zone ahead of the tip).
    pub fitted: bool,
}

/// One cell of the stress map of one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StressMapRow {
    /// Sources of the group.
    pub source: String,
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Runs with stress_map.csv.
    pub runs: usize,
    /// Cell edges and centre (l_p, x from the left end, y from the bottom).
    pub x_lo: f64,
    /// Upper x edge (l_p).
    pub x_hi: f64,
    /// Lower y edge (l_p).
    pub y_lo: f64,
    /// Upper y edge (l_p).
    pub y_hi: f64,
    /// Cell centre x (l_p).
    pub x: f64,
    /// Cell centre y (l_p).
    pub y: f64,
    /// Beams in the cell, all runs.
    pub beams: usize,
    /// Mean axial stress, broken beams as 0 (Pa; NaN for an empty cell).
    pub stress: f64,
    /// Its standard error.
    pub stress_err: f64,
}

/// A6 results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StressAnalysis {
    /// σ(r) per group.
    pub bins: Vec<StressBinRow>,
    /// σ(r) ∝ r^(−ω) exp(−(r/r₀)^ϑ) per group.
    pub fits: Vec<FitRow>,
    /// The stress maps.
    pub map: Vec<StressMapRow>,
    /// Remarks.
    pub notes: Vec<String>,
}

/// Form of the A6 fit.
pub const STRESS_FORM: &str =
    "sigma(r) = a r^(-omega) exp(-(r/r0)^theta) on the tensile zone, least squares in log space";

/// Mean, standard error and count of values.
fn mean_se(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = MeanSe::of(values);
    (m.mean, m.se)
}

/// The bins of σ(r) of one group from its runs' (r, stress carried, intact),
/// with the tensile zone marked.
pub fn stress_bins(
    group: &BendGroup,
    runs: &[Vec<(f64, f64, bool)>],
    width: f64,
) -> Vec<StressBinRow> {
    let mut cells: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for &(r, s, intact) in runs.iter().flat_map(|v| v.iter()) {
        let k = linear_bin(r, width);
        if cells.len() <= k {
            cells.resize(k + 1, (Vec::new(), Vec::new()));
        }
        cells[k].1.push(s);
        if intact {
            cells[k].0.push(s);
        }
    }
    let mut rows: Vec<StressBinRow> = Vec::new();
    let mut tensile = true;
    for (k, (intact, all)) in cells.iter().enumerate().filter(|(_, c)| !c.1.is_empty()) {
        let (stress, stress_err) = mean_se(intact);
        let (stress_all, stress_all_err) = mean_se(all);
        tensile = tensile && stress > 0.0;
        rows.push(StressBinRow {
            source: group.source.clone(),
            limit: group.limit.clone(),
            weibull_shape: group.weibull_shape,
            runs: runs.len(),
            r_lo: k as f64 * width,
            r_hi: (k + 1) as f64 * width,
            r: (k as f64 + 0.5) * width,
            beams: all.len(),
            intact: intact.len(),
            stress,
            stress_err,
            stress_all,
            stress_all_err,
            fitted: tensile,
        });
    }
    rows
}

/// The fit of σ(r) to the tensile bins, weighted by the standard errors when
/// every bin has one.
pub fn fit_stress(group: &BendGroup, bins: &[StressBinRow]) -> Vec<FitRow> {
    let fitted: Vec<&StressBinRow> = bins.iter().filter(|b| b.fitted).collect();
    let ctx = FitContext {
        limit: &group.limit,
        weibull_shape: group.weibull_shape,
        quantity: "sigma(r)",
        form: STRESS_FORM,
        points: fitted.len(),
    };
    let x: Vec<f64> = fitted.iter().map(|b| b.r).collect();
    let y: Vec<f64> = fitted.iter().map(|b| b.stress).collect();
    let s: Vec<f64> = fitted.iter().map(|b| b.stress_err).collect();
    let weighted = s.iter().all(|e| e.is_finite() && *e > 0.0);
    let needed = if weighted { 5 } else { 6 };
    if x.len() < needed {
        return vec![ctx.failed(format!(
            "needs {needed} tensile bins ahead of the tip, got {}",
            x.len()
        ))];
    }
    match fit_stretched_power_law(&x, &y, weighted.then_some(&s[..])) {
        Ok(fit) => ctx.least_squares(
            &fit,
            &[
                ("a", "a"),
                ("tau", "omega"),
                ("b", "r0"),
                ("delta", "theta"),
            ],
        ),
        Err(e) => vec![ctx.failed(e.to_string())],
    }
}

/// The stress map of one group: cells of side `cell` (m) over [0, length] ×
/// [0, depth], reported in units of `l_p`.
pub fn stress_map(
    group: &BendGroup,
    runs: &[Vec<(f64, f64, f64)>],
    (length, depth, l_p): (f64, f64, f64),
    cell: f64,
) -> Vec<StressMapRow> {
    let nx = ((length / cell).ceil() as usize).max(1);
    let ny = ((depth / cell).ceil() as usize).max(1);
    let mut cells: Vec<Vec<f64>> = vec![Vec::new(); nx * ny];
    for &(x, y, s) in runs.iter().flat_map(|v| v.iter()) {
        let ix = ((x / cell).floor().max(0.0) as usize).min(nx - 1);
        let iy = ((y / cell).floor().max(0.0) as usize).min(ny - 1);
        cells[iy * nx + ix].push(s);
    }
    let mut out = Vec::with_capacity(nx * ny);
    for iy in 0..ny {
        for ix in 0..nx {
            let values = &cells[iy * nx + ix];
            let (stress, stress_err) = mean_se(values);
            let (x_lo, y_lo) = (ix as f64 * cell / l_p, iy as f64 * cell / l_p);
            // the last cells end at the bar's edges
            let x_hi = ((ix + 1) as f64 * cell).min(length) / l_p;
            let y_hi = ((iy + 1) as f64 * cell).min(depth) / l_p;
            out.push(StressMapRow {
                source: group.source.clone(),
                limit: group.limit.clone(),
                weibull_shape: group.weibull_shape,
                runs: runs.len(),
                x_lo,
                x_hi,
                y_lo,
                y_hi,
                x: 0.5 * (x_lo + x_hi),
                y: 0.5 * (y_lo + y_hi),
                beams: values.len(),
                stress,
                stress_err,
            });
        }
    }
    out
}

/// A6: σ(r) ahead of the tip at half height from half_height.csv and its fit;
/// the stress map from stress_map.csv; both averaged over the runs of a group.
pub fn bend_stress(
    runs: &[BendRun],
    options: &BendOptions,
) -> Result<StressAnalysis, AnalysisError> {
    let mut out = StressAnalysis::default();
    let mut profiles: Vec<Option<Vec<(f64, f64, bool)>>> = Vec::new();
    let mut maps: Vec<Option<Vec<(f64, f64, f64)>>> = Vec::new();
    for run in runs {
        let hh = run.dir.join("half_height.csv");
        if !hh.is_file() {
            out.notes.push(format!(
                "{}: no half_height.csv (the tip never reached half height, or an older run)",
                run.dir.display()
            ));
            profiles.push(None);
            maps.push(None);
            continue;
        }
        let beams: Vec<StressedBeam> = read_half_height(&hh)?
            .iter()
            .map(|b| StressedBeam {
                height: b.y_interface,
                intact: b.intact,
                stress: b.axial_stress,
            })
            .collect();
        profiles.push(Some(stress_ahead(&beams, run.cell_size)));
        let map = run.dir.join("stress_map.csv");
        maps.push(if map.is_file() {
            Some(
                read_stress_map(&map)?
                    .iter()
                    .map(|b| (b.x, b.y, if b.intact { b.axial_stress } else { 0.0 }))
                    .collect(),
            )
        } else {
            out.notes
                .push(format!("{}: no stress_map.csv", run.dir.display()));
            None
        });
    }
    for g in group_bend_runs(runs) {
        let own: Vec<Vec<(f64, f64, bool)>> =
            g.runs.iter().filter_map(|&i| profiles[i].clone()).collect();
        if own.is_empty() {
            out.fits.push(
                FitContext {
                    limit: &g.limit,
                    weibull_shape: g.weibull_shape,
                    quantity: "sigma(r)",
                    form: STRESS_FORM,
                    points: 0,
                }
                .failed("no run of the group has half_height.csv"),
            );
            continue;
        }
        let bins = stress_bins(&g, &own, options.profile_bin);
        out.fits.extend(fit_stress(&g, &bins));
        out.bins.extend(bins);
        let with_map: Vec<usize> = g
            .runs
            .iter()
            .copied()
            .filter(|&i| maps[i].is_some())
            .collect();
        if let Some(&first) = with_map.first() {
            let r = &runs[first];
            let own: Vec<Vec<(f64, f64, f64)>> =
                with_map.iter().filter_map(|&i| maps[i].clone()).collect();
            out.map.extend(stress_map(
                &g,
                &own,
                (r.length, r.depth, r.cell_size),
                options.map_cell * r.cell_size,
            ));
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------- plots

fn same_group(limit: &str, m: f64, g: &BendGroup) -> bool {
    limit == g.limit && same_value(m, g.weibull_shape)
}

/// A1: F/F_max against t/t_peak of every run (left, one colour per group) and
/// the group means (right).
pub fn plot_force(runs: &[BendRun], analysis: &ForceAnalysis) -> Figure {
    let groups = group_bend_runs(runs);
    let mut each = Panel {
        title: "A1 F(t)/F_max, every run".into(),
        x_label: "t / t_peak".into(),
        y_label: "F / F_max".into(),
        legend: Legend::UpperRight,
        ..Panel::default()
    };
    let mut mean = Panel {
        title: "A1 F(t)/F_max, mean per group".into(),
        ..each.clone()
    };
    for (gi, g) in groups.iter().enumerate() {
        for (k, &i) in g.runs.iter().enumerate() {
            let r = &runs[i];
            let pts = analysis
                .curves
                .iter()
                .filter(|c| c.run == r.run && c.source == r.source && c.seed == r.seed)
                .map(|c| (c.time_over_peak, c.force_over_max))
                .collect();
            let mut s = Series::curve(if k == 0 { g.label() } else { String::new() }, pts);
            s.color = Some(crate::plot::palette_rgb(gi));
            each.series.push(s);
        }
        let rows: Vec<&MeanForceRow> = analysis
            .means
            .iter()
            .filter(|m| same_group(&m.limit, m.weibull_shape, g))
            .collect();
        let mut s = Series::curve(
            format!("{} ({} runs)", g.label(), g.runs.len()),
            rows.iter()
                .map(|m| (m.time_over_peak, m.force_over_max))
                .collect(),
        );
        s.color = Some(crate::plot::palette_rgb(gi));
        mean.series.push(s);
    }
    Figure {
        panels: vec![each, mean],
    }
}

/// A2: D against m per limit with the fits.
pub fn plot_damage(analysis: &DamageAnalysis) -> Figure {
    let mut panel = Panel {
        title: "A2 damage before the peak".into(),
        x_label: "Weibull exponent m".into(),
        y_label: "D".into(),
        x_log: true,
        ..Panel::default()
    };
    let mut lims: Vec<&str> = Vec::new();
    for p in &analysis.points {
        if !lims.contains(&p.limit.as_str()) {
            lims.push(&p.limit);
        }
    }
    for (li, limit) in lims.iter().enumerate() {
        let pts: Vec<&DamageRow> = analysis
            .points
            .iter()
            .filter(|p| p.limit == *limit)
            .collect();
        let mut s = Series::points(
            *limit,
            pts.iter().map(|p| (p.weibull_shape, p.damage)).collect(),
            pts.iter().map(|p| p.damage_err).collect(),
        );
        s.color = Some(crate::plot::palette_rgb(li));
        panel.series.push(s);
        let get = |name: &str| {
            analysis
                .fits
                .iter()
                .find(|f| f.limit == *limit && f.parameter == name)
                .map(|f| (f.value, f.error))
        };
        if let (Some((b, _)), Some((a, _)), Some((mu, mu_err))) = (get("B"), get("A"), get("mu")) {
            let lo = pts
                .iter()
                .map(|p| p.weibull_shape)
                .fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(|p| p.weibull_shape).fold(0.0, f64::max);
            let line = (0..=100)
                .map(|k| {
                    let m = lo * (hi / lo).powf(k as f64 / 100.0);
                    (m, b + a * m.powf(-mu))
                })
                .collect();
            let (text, determined) = fit_legend(&[("mu", mu, mu_err)]);
            let mut c = Series::fit(format!("{limit}: B + A m^-mu, {text}"), line, determined);
            c.color = Some(crate::plot::palette_rgb(li));
            panel.series.push(c);
        }
    }
    Figure::single(panel)
}

/// A fit drawn as a curve: the parameters its legend reports (`shown`, with
/// their errors) and the other parameters that set the curve's shape
/// (`also`). The curve is drawn as determined only when every one of them
/// is: a power law whose exponent is determined but whose cutoff is not is
/// still a guess. Amplitudes are left out: their error, strongly correlated
/// with the exponent's, says little about the curve over the data.
struct DrawnFit<'a> {
    form: &'a str,
    shown: &'a [&'a str],
    also: &'a [&'a str],
}

impl<'a> DrawnFit<'a> {
    /// Legend text (prefixed by `prefix`; when the shown parameters are
    /// determined, it names those of `also` that are not) and whether the whole fit is determined
    /// ([`fit_legend`], [`is_determined`]); `None` when a parameter is
    /// missing.
    fn legend(&self, fits: &[&FitRow], prefix: &str) -> Option<(String, bool)> {
        let get = |names: &[&'a str]| -> Option<Vec<(&'a str, f64, f64)>> {
            names
                .iter()
                .map(|&n| parameter_fit(fits, self.form, n).map(|(v, e)| (n, v, e)))
                .collect()
        };
        let (mut text, mut determined) = fit_legend(&get(self.shown)?);
        let loose: Vec<&str> = get(self.also)?
            .into_iter()
            .filter(|&(_, v, e)| !is_determined(v, e))
            .map(|(n, _, _)| n)
            .collect();
        // (an undetermined shown parameter says so already)
        if determined && !loose.is_empty() {
            text = format!("{text} ({} {NOT_DETERMINED})", loose.join(", "));
            determined = false;
        }
        Some((format!("{prefix}{text}"), determined))
    }
}

/// Log–log panels of the distributions `quantities` (one series per group)
/// with the stretched or two-regime fits (`fit`, evaluated by `curve`) drawn
/// where present, dashed where not determined.
fn distribution_panels(
    bins: &[BinRow],
    fits: &[FitRow],
    quantities: &[(&str, &str, &str)],
    groups: &[BendGroup],
    fit: &DrawnFit,
    curve: &dyn Fn(&[&FitRow], f64) -> Option<f64>,
) -> Vec<Panel> {
    let mut panels = Vec::new();
    for &(quantity, title, x_label) in quantities {
        let mut panel = Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: "probability density".into(),
            x_log: true,
            y_log: true,
            ..Panel::default()
        };
        for (gi, g) in groups.iter().enumerate() {
            let own: Vec<&BinRow> = bins
                .iter()
                .filter(|b| b.quantity == quantity && same_group(&b.limit, b.weibull_shape, g))
                .filter(|b| b.count > 0)
                .collect();
            if own.is_empty() {
                continue;
            }
            let mut s = Series::points(
                format!("{} (N = {})", g.label(), own[0].samples),
                own.iter().map(|b| (b.x, b.density)).collect(),
                own.iter().map(|b| b.density_err).collect(),
            );
            s.color = Some(crate::plot::palette_rgb(gi));
            panel.series.push(s);
            let params: Vec<&FitRow> = fits
                .iter()
                .filter(|f| f.quantity == quantity && same_group(&f.limit, f.weibull_shape, g))
                .collect();
            // the fitted range only (bins of at least 3 samples): no extrapolation
            let fitted: Vec<f64> = own.iter().filter(|b| b.count >= 3).map(|b| b.x).collect();
            let (Some(&lo), Some(&hi)) = (fitted.first(), fitted.last()) else {
                continue;
            };
            let line: Vec<(f64, f64)> = (0..=60)
                .filter_map(|k| {
                    let x = lo * (hi / lo).powf(k as f64 / 60.0);
                    curve(&params, x).map(|y| (x, y))
                })
                .collect();
            if !line.is_empty() {
                let (label, determined) = fit
                    .legend(&params, "fit: ")
                    .unwrap_or_else(|| ("fit".into(), false));
                let mut c = Series::fit(label, line, determined);
                c.color = Some(crate::plot::palette_rgb(gi));
                panel.series.push(c);
            }
        }
        panels.push(panel);
    }
    panels
}

fn parameter(fits: &[&FitRow], form: &str, name: &str) -> Option<f64> {
    parameter_fit(fits, form, name).map(|p| p.0)
}

/// (value, error) of a parameter of a fit, if the value is finite.
fn parameter_fit(fits: &[&FitRow], form: &str, name: &str) -> Option<(f64, f64)> {
    fits.iter()
        .find(|f| f.form == form && f.parameter == name && f.value.is_finite())
        .map(|f| (f.value, f.error))
}

fn stretched(fits: &[&FitRow], form: &str, x: f64) -> Option<f64> {
    let p = |n| parameter(fits, form, n);
    Some(p("a")? * x.powf(-p("tau")?) * (-(x / p("b")?).powf(p("delta")?)).exp())
}

/// A3: P(Δ), P(duration), P(T) per group with the fits of the stretched form.
pub fn plot_bursts(runs: &[BendRun], analysis: &BurstAnalysis) -> Figure {
    let groups = group_bend_runs(runs);
    Figure {
        panels: distribution_panels(
            &analysis.bins,
            &analysis.fits,
            &[
                ("size", "A3 burst size", "size Delta (breaks)"),
                ("duration", "A3 burst duration", "duration / dt"),
                ("waiting_time", "A3 waiting time", "T / dt"),
            ],
            &groups,
            &DrawnFit {
                form: STRETCHED_FORM,
                shown: &["tau"],
                also: &["b", "delta"],
            },
            &|f, x| stretched(f, STRETCHED_FORM, x),
        ),
    }
}

/// A3 collapses: x̄^(−β) P against x/x̄^α per limit and quantity, with the fit
/// of f.
pub fn plot_burst_collapse(analysis: &BurstAnalysis) -> Figure {
    let mut panels = Vec::new();
    let mut keys: Vec<(String, String)> = Vec::new();
    for p in &analysis.collapsed {
        let k = (p.limit.clone(), p.quantity.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (limit, quantity) in keys {
        let fits: Vec<&FitRow> = analysis
            .fits
            .iter()
            .filter(|f| f.limit == limit && f.quantity == quantity && f.weibull_shape.is_nan())
            .collect();
        let get = |n| {
            fits.iter()
                .find(|f| f.form == COLLAPSE_FORM && f.parameter == n)
                .map_or((f64::NAN, f64::NAN), |f| (f.value, f.error))
        };
        let ((alpha, alpha_err), (beta, beta_err)) = (get("alpha"), get("beta"));
        // Both undetermined (the common case on small bars): say so in few
        // words, so that the titles of neighbouring panels do not overlap;
        // the values are in the fit table.
        let title = if !is_determined(alpha, alpha_err) && !is_determined(beta, beta_err) {
            format!("collapse {quantity}, {limit}: alpha, beta not determined")
        } else {
            format!(
                "collapse {quantity}, {limit}: alpha = {}, beta = {}",
                value_error(alpha, alpha_err),
                value_error(beta, beta_err)
            )
        };
        let mut panel = Panel {
            title,
            x_label: format!("{quantity} / mean^alpha"),
            y_label: "P / mean^beta".into(),
            x_log: true,
            y_log: true,
            ..Panel::default()
        };
        let pts: Vec<&CollapsePointRow> = analysis
            .collapsed
            .iter()
            .filter(|p| p.limit == limit && p.quantity == quantity)
            .collect();
        let mut ms: Vec<f64> = Vec::new();
        for p in &pts {
            if !ms.iter().any(|&m| same_value(m, p.weibull_shape)) {
                ms.push(p.weibull_shape);
            }
        }
        for (mi, &m) in ms.iter().enumerate() {
            let own: Vec<&&CollapsePointRow> = pts
                .iter()
                .filter(|p| same_value(p.weibull_shape, m))
                .collect();
            let mut s = Series::points(
                format!("m = {}", short_number(m)),
                own.iter().map(|p| (p.x_scaled, p.density_scaled)).collect(),
                own.iter().map(|p| p.density_scaled_err).collect(),
            );
            s.color = Some(crate::plot::palette_rgb(mi));
            panel.series.push(s);
        }
        let form = COLLAPSED_FIT_FORM;
        let (lo, hi) = pts.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), p| {
            (lo.min(p.x_scaled), hi.max(p.x_scaled))
        });
        if hi > lo && lo > 0.0 {
            let line: Vec<(f64, f64)> = (0..=60)
                .filter_map(|k| {
                    let x = lo * (hi / lo).powf(k as f64 / 60.0);
                    stretched(&fits, form, x).map(|y| (x, y))
                })
                .collect();
            if !line.is_empty() {
                let (label, determined) = DrawnFit {
                    form,
                    shown: &["tau"],
                    also: &["b", "delta"],
                }
                .legend(&fits, "fit of f: ")
                .unwrap_or_else(|| ("fit of f".into(), false));
                panel.series.push(Series::fit(label, line, determined));
            }
        }
        panels.push(panel);
    }
    Figure { panels }
}

/// A4: p(l_CTJ) and p(l_nucl) per group with the two-regime fits; the tip
/// height and the FPZ length against t/t_peak of every run.
pub fn plot_crack(runs: &[BendRun], analysis: &CrackAnalysis) -> Figure {
    let groups = group_bend_runs(runs);
    let two = |f: &[&FitRow], x: f64| {
        let p = |n| parameter(f, TWO_REGIME_FORM, n);
        Some(p("a")? * x.powf(-p("gamma")?) + p("c")? * (-x / p("b")?).exp())
    };
    let mut panels = distribution_panels(
        &analysis.bins,
        &analysis.fits,
        &[
            ("l_ctj", "A4 crack-tip jumps", "l_CTJ / l_p"),
            ("l_nucl", "A4 nucleations near half height", "l_nucl / l_p"),
        ],
        &groups,
        &DrawnFit {
            form: TWO_REGIME_FORM,
            shown: &["gamma"],
            also: &["b"],
        },
        &two,
    );
    let mut tip = Panel {
        title: "A4 crack tip".into(),
        x_label: "t / t_peak".into(),
        y_label: "tip height / depth".into(),
        legend: Legend::UpperLeft,
        ..Panel::default()
    };
    let mut fpz = Panel {
        title: "A4 process zone".into(),
        x_label: "t / t_peak".into(),
        y_label: "FPZ length / l_p".into(),
        legend: Legend::UpperLeft,
        ..Panel::default()
    };
    for (gi, g) in groups.iter().enumerate() {
        for (k, &i) in g.runs.iter().enumerate() {
            let r = &runs[i];
            let own: Vec<&CrackEventRow> = analysis
                .events
                .iter()
                .filter(|e| e.run == r.run && e.source == r.source && e.seed == r.seed)
                .collect();
            let label = if k == 0 { g.label() } else { String::new() };
            // steps: the values hold between breaks
            let (mut tips, mut fpzs) = (Vec::new(), Vec::new());
            let mut fpz_before = 0.0;
            for e in &own {
                let t = e.time_over_peak;
                tips.push((t, e.tip_before * r.cell_size / r.depth));
                tips.push((t, e.tip_after_over_depth));
                fpzs.push((t, fpz_before));
                fpzs.push((t, e.fpz_length_after));
                fpz_before = e.fpz_length_after;
            }
            let mut s = Series::curve(label.clone(), tips);
            s.color = Some(crate::plot::palette_rgb(gi));
            tip.series.push(s);
            let mut s = Series::curve(label, fpzs);
            s.color = Some(crate::plot::palette_rgb(gi));
            fpz.series.push(s);
        }
    }
    panels.push(tip);
    panels.push(fpz);
    Figure { panels }
}

/// A5: d(r) per group on log–log axes with the fits.
pub fn plot_profile(runs: &[BendRun], analysis: &ProfileAnalysis) -> Figure {
    let groups = group_bend_runs(runs);
    let mut panel = Panel {
        title: "A5 damage ahead of the tip at half height".into(),
        x_label: "r / l_p".into(),
        y_label: "d(r)".into(),
        x_log: true,
        y_log: true,
        ..Panel::default()
    };
    for (gi, g) in groups.iter().enumerate() {
        let own: Vec<&ProfileBinRow> = analysis
            .bins
            .iter()
            .filter(|b| same_group(&b.limit, b.weibull_shape, g))
            .collect();
        if own.is_empty() {
            continue;
        }
        let mut s = Series::points(
            format!("{} ({} runs)", g.label(), own[0].runs),
            own.iter().map(|b| (b.r, b.damage)).collect(),
            own.iter().map(|b| b.damage_err).collect(),
        );
        s.color = Some(crate::plot::palette_rgb(gi));
        panel.series.push(s);
        let fits: Vec<&FitRow> = analysis
            .fits
            .iter()
            .filter(|f| same_group(&f.limit, f.weibull_shape, g))
            .collect();
        let p = |n| parameter(&fits, PROFILE_FORM, n);
        let drawn = DrawnFit {
            form: PROFILE_FORM,
            shown: &["rho", "r0"],
            also: &[],
        };
        if let (Some(a), Some(rho), Some(r0), Some((label, determined))) =
            (p("a"), p("rho"), p("r0"), drawn.legend(&fits, ""))
        {
            let mut c = Series::fit(
                label,
                own.iter()
                    .map(|b| (b.r, a * b.r.powf(-rho) * (-b.r / r0).exp()))
                    .collect(),
                determined,
            );
            c.color = Some(crate::plot::palette_rgb(gi));
            panel.series.push(c);
        }
    }
    Figure::single(panel)
}

/// A6: σ(r) of the intact beams per group, linear axes (left, with the
/// compressive part) and log–log over the tensile zone with the fit (right).
pub fn plot_stress(runs: &[BendRun], analysis: &StressAnalysis) -> Figure {
    let groups = group_bend_runs(runs);
    let mut lin = Panel {
        title: "A6 stress ahead of the tip at half height".into(),
        x_label: "r / l_p".into(),
        y_label: "mean axial stress of intact beams (Pa)".into(),
        ..Panel::default()
    };
    let mut log = Panel {
        title: "A6 tensile zone".into(),
        x_log: true,
        y_log: true,
        ..lin.clone()
    };
    for (gi, g) in groups.iter().enumerate() {
        let own: Vec<&StressBinRow> = analysis
            .bins
            .iter()
            .filter(|b| same_group(&b.limit, b.weibull_shape, g))
            .collect();
        if own.is_empty() {
            continue;
        }
        let mut s = Series::line_points(
            g.label(),
            own.iter().map(|b| (b.r, b.stress)).collect(),
            own.iter().map(|b| b.stress_err).collect(),
        );
        s.color = Some(crate::plot::palette_rgb(gi));
        lin.series.push(s.clone());
        let tensile: Vec<&&StressBinRow> = own.iter().filter(|b| b.fitted).collect();
        s.points = tensile.iter().map(|b| (b.r, b.stress)).collect();
        s.y_errors = tensile.iter().map(|b| b.stress_err).collect();
        s.style = crate::plot::SeriesStyle::Points;
        log.series.push(s);
        let fits: Vec<&FitRow> = analysis
            .fits
            .iter()
            .filter(|f| same_group(&f.limit, f.weibull_shape, g))
            .collect();
        let p = |n| parameter(&fits, STRESS_FORM, n);
        let drawn = DrawnFit {
            form: STRESS_FORM,
            shown: &["omega", "r0", "theta"],
            also: &[],
        };
        if let (Some(a), Some(w), Some(r0), Some(t), Some((label, determined))) = (
            p("a"),
            p("omega"),
            p("r0"),
            p("theta"),
            drawn.legend(&fits, ""),
        ) {
            let mut c = Series::fit(
                label,
                tensile
                    .iter()
                    .map(|b| (b.r, a * b.r.powf(-w) * (-(b.r / r0).powf(t)).exp()))
                    .collect(),
                determined,
            );
            c.color = Some(crate::plot::palette_rgb(gi));
            log.series.push(c);
        }
    }
    Figure {
        panels: vec![lin, log],
    }
}

/// A6: the stress maps, one per group, stacked.
pub fn stress_heatmaps(runs: &[BendRun], analysis: &StressAnalysis) -> Vec<HeatMap> {
    let mut maps = Vec::new();
    for g in group_bend_runs(runs) {
        let cells: Vec<&StressMapRow> = analysis
            .map
            .iter()
            .filter(|c| same_group(&c.limit, c.weibull_shape, &g))
            .collect();
        if cells.is_empty() {
            continue;
        }
        let mut x_edges: Vec<f64> = Vec::new();
        let mut y_edges: Vec<f64> = Vec::new();
        for c in &cells {
            if !x_edges.iter().any(|&x| same_value(x, c.x_lo)) {
                x_edges.push(c.x_lo);
            }
            if !y_edges.iter().any(|&y| same_value(y, c.y_lo)) {
                y_edges.push(c.y_lo);
            }
        }
        x_edges.sort_by(f64::total_cmp);
        y_edges.sort_by(f64::total_cmp);
        let nx = x_edges.len();
        x_edges.push(cells.iter().map(|c| c.x_hi).fold(0.0, f64::max));
        y_edges.push(cells.iter().map(|c| c.y_hi).fold(0.0, f64::max));
        // the rows are in (iy, ix) order from stress_map
        let values = cells.iter().map(|c| c.stress).collect::<Vec<_>>();
        debug_assert_eq!(values.len(), nx * (y_edges.len() - 1));
        maps.push(HeatMap {
            title: format!(
                "A6 axial stress at half height, {} ({} runs)",
                g.label(),
                cells[0].runs
            ),
            x_label: "x / l_p".into(),
            y_label: "y / l_p".into(),
            value_label: "stress (Pa)".into(),
            x_edges,
            y_edges,
            values,
        });
    }
    maps
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};

    use crate::bend_input::{fixture, read_bend_run};
    use shatter_core::events::BreakMode;
    use shatter_io::schema::{
        BendBreakRow, BendTimeseriesRow, HalfHeightRow, InterfaceRow, RowWriter, StressMapRow,
    };
    use shatter_stats::rng::{replica_stream, uniform_open0};

    const L_P: f64 = 1e-3;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "shatter-analysis-bend-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A hand-made bend run directory: interface beams 100 + k at `heights`
    /// (in l_p, ascending), breaks (step, position, height in l_p), a bar of
    /// 20 × `depth` l_p.
    struct Synthetic {
        limit: &'static str,
        m: f64,
        seed: u64,
        depth: f64,
        heights: Vec<f64>,
        breaks: Vec<(u64, usize, f64)>,
        half_height: Option<Vec<(usize, bool, f64)>>,
    }

    impl Synthetic {
        fn new(limit: &'static str, m: f64, seed: u64) -> Synthetic {
            Synthetic {
                limit,
                m,
                seed,
                depth: 10.0,
                heights: (0..10).map(f64::from).collect(),
                breaks: Vec::new(),
                half_height: None,
            }
        }

        fn write(&self, dir: &Path) -> BendRun {
            let mut summary = fixture::summary(self.limit, self.m, self.seed);
            summary.interface_beams = self.heights.len() as u64;
            summary.depth = self.depth * L_P;
            fixture::write_summary(dir, &summary);
            write_force(
                dir,
                (0..=20).map(|k| {
                    let f = if k <= 10 { k as f64 } else { 20.0 - k as f64 };
                    (k * 1000, k as f64 * 1e-5, f)
                }),
            );
            let mut iface = RowWriter::<InterfaceRow>::create(dir).unwrap();
            for (k, h) in self.heights.iter().enumerate() {
                iface
                    .write(&InterfaceRow {
                        beam: 100 + k as u32,
                        y_interface: h * L_P,
                        x_mid: 10.0 * L_P,
                        y_mid: h * L_P,
                        edge_length: L_P,
                        strain_threshold: 0.05,
                        theta_threshold: 1.7,
                    })
                    .unwrap();
            }
            iface.finish().unwrap();
            let mut breaks = RowWriter::<BendBreakRow>::create(dir).unwrap();
            for &(step, p, h) in &self.breaks {
                breaks
                    .write(&BendBreakRow {
                        step,
                        time: step as f64 * fixture::DT,
                        beam: 100 + p as u32,
                        i: p as u32,
                        j: p as u32 + 1,
                        x: 10.0 * L_P,
                        y: h * L_P,
                        z: 0.0,
                        strain: 0.06,
                        theta_i: 0.0,
                        theta_j: 0.0,
                        mode: BreakMode::Stretch,
                        energy: 1e-9,
                        y_interface: h * L_P,
                    })
                    .unwrap();
            }
            breaks.finish().unwrap();
            if let Some(hh) = &self.half_height {
                let mut t = RowWriter::<HalfHeightRow>::create(dir).unwrap();
                let mut map = RowWriter::<StressMapRow>::create(dir).unwrap();
                for &(p, intact, s) in hh {
                    let y = self.heights[p] * L_P;
                    t.write(&HalfHeightRow {
                        beam: 100 + p as u32,
                        y_interface: y,
                        intact,
                        strain: s / 1e10,
                        axial_stress: s,
                    })
                    .unwrap();
                    map.write(&StressMapRow {
                        x: 10.0 * L_P,
                        y,
                        axial_stress: s,
                        intact,
                    })
                    .unwrap();
                }
                t.finish().unwrap();
                map.finish().unwrap();
            }
            read_bend_run(dir, "synthetic").unwrap()
        }
    }

    /// Writes `timeseries.csv` of (step, time, plate force) samples.
    fn write_force(dir: &Path, samples: impl Iterator<Item = (u64, f64, f64)>) {
        let mut ts = RowWriter::<BendTimeseriesRow>::create(dir).unwrap();
        for (step, time, plate_force) in samples {
            ts.write(&BendTimeseriesRow {
                step,
                time,
                plate_force,
                plate_displacement: 0.0,
                interface_damage: 0.0,
                kinetic_energy: 0.0,
                elastic_energy: 0.0,
            })
            .unwrap();
        }
        ts.finish().unwrap();
    }

    /// The hand-made sequence of `crackling`: heights 0..9, this break order.
    const ORDER: [usize; 10] = [0, 3, 5, 2, 1, 4, 9, 7, 6, 8];

    fn sequence() -> Synthetic {
        let mut s = Synthetic::new("stretching", 3.0, 1);
        s.breaks = ORDER
            .iter()
            .enumerate()
            .map(|(k, &p)| (10 * (k as u64 + 1), p, p as f64))
            .collect();
        s
    }

    #[test]
    fn force_curves_are_scaled_and_averaged() {
        assert_eq!(
            interpolate(&[0.0, 1.0, 3.0], &[0.0, 2.0, 6.0], 2.0),
            Some(4.0)
        );
        assert_eq!(interpolate(&[0.0, 1.0], &[0.0, 2.0], 1.5), None);
        let dir = scratch("force");
        let runs = vec![
            sequence().write(&dir.join("a")),
            Synthetic::new("stretching", 3.0, 2).write(&dir.join("b")),
        ];
        let o = BendOptions {
            force_grid: 21,
            ..BendOptions::default()
        };
        let a = bend_force(&runs, &o).unwrap();
        assert_eq!(a.curves.len(), 42);
        // F = 10 at t = 1e-4 = t_peak: F/F_max = 1 at t/t_peak = 1
        let peak = a.curves.iter().find(|c| c.time_over_peak == 1.0).unwrap();
        assert_eq!(peak.force_over_max, 1.0);
        assert_eq!(a.runs[0].last_break_over_peak, 2.0);
        // the mean of two equal curves on the grid 0, 0.1, …, 2: triangle, no scatter
        assert_eq!(a.means.len(), 21);
        let m = &a.means[5];
        assert!((m.time_over_peak - 0.5).abs() < 1e-12);
        assert!((m.force_over_max - 0.5).abs() < 1e-12);
        assert_eq!((m.runs, m.force_over_max_err), (2, 0.0));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A run that ended early counts in the mean with its last F/F_max, so
    /// the mean covers every run of the group at every t/t_peak.
    #[test]
    fn ended_runs_count_with_their_last_force() {
        let dir = scratch("force_ended");
        let a = sequence().write(&dir.join("a"));
        let b_dir = dir.join("b");
        Synthetic::new("stretching", 3.0, 2).write(&b_dir);
        // b ends at t = 1.5e-4 (t/t_peak = 1.5) with F = 5 = F_max/2
        write_force(
            &b_dir,
            (0..=15).map(|k| {
                let f = if k <= 10 { k as f64 } else { 20.0 - k as f64 };
                (k * 1000, k as f64 * 1e-5, f)
            }),
        );
        let b = read_bend_run(&b_dir, "synthetic").unwrap();
        let o = BendOptions {
            force_grid: 21,
            ..BendOptions::default()
        };
        let f = bend_force(&[a, b], &o).unwrap();
        let at = |u: f64| {
            f.means
                .iter()
                .find(|m| (m.time_over_peak - u).abs() < 1e-9)
                .unwrap()
        };
        assert_eq!((at(1.0).runs, at(1.0).ended), (2, 0));
        assert!((at(1.0).force_over_max - 1.0).abs() < 1e-12);
        // at t/t_peak = 1.8: a has F/F_max = 0.2, b ended at 0.5
        let late = at(1.8);
        assert_eq!((late.runs, late.ended), (2, 1));
        assert!((late.force_over_max - 0.35).abs() < 1e-12, "{late:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn run_with_damage(limit: &str, m: f64, d: f64) -> BendRun {
        BendRun {
            dir: PathBuf::new(),
            source: "mem".into(),
            run: "r".into(),
            seed: 0,
            limit: limit.into(),
            weibull_shape: m,
            cell_size: L_P,
            length: 0.02,
            depth: 0.01,
            dt: 1e-8,
            t_corr: 1e-7,
            correlation_steps: 10.0,
            peak_force: 1.0,
            peak_time: 1.0,
            peak_step: 1,
            damage_before_peak: d,
            interface_beams: 10,
            stop_reason: String::new(),
            last_break_time: None,
            half_height_step: None,
            half_height_time: None,
            load_transfer_time: None,
            plate_velocity: 0.5,
        }
    }

    #[test]
    fn damage_fit_recovers_b_a_mu() {
        // D(m) = 0.1 + 0.5 m^(−0.8), two runs at D ± 0.01: mean exact, s.e. 0.01
        let d = |m: f64| 0.1 + 0.5 * m.powf(-0.8);
        let mut runs = Vec::new();
        for m in [1.5, 2.0, 3.0, 5.0, 10.0] {
            runs.push(run_with_damage("stretching", m, d(m) + 0.01));
            runs.push(run_with_damage("stretching", m, d(m) - 0.01));
        }
        for m in [2.0, 3.0, 5.0] {
            runs.push(run_with_damage("bending", m, 0.2));
        }
        let a = bend_damage(&runs);
        assert_eq!(a.points.len(), 8);
        let p = &a.points[3];
        assert_eq!((p.limit.as_str(), p.weibull_shape), ("stretching", 1.5));
        assert!((p.damage - d(1.5)).abs() < 1e-12);
        assert!((p.damage_err - 0.01).abs() < 1e-12);
        let get = |name: &str| {
            a.fits
                .iter()
                .find(|f| f.limit == "stretching" && f.parameter == name)
                .unwrap()
        };
        assert!((get("B").value - 0.1).abs() < 1e-6, "{:?}", get("B"));
        assert!((get("A").value - 0.5).abs() < 1e-6);
        assert!((get("mu").value - 0.8).abs() < 1e-6);
        assert!(get("mu").error > 0.0 && get("mu").error < 0.5);
        for name in ["B", "A", "mu"] {
            assert!(get(name).note.is_empty(), "{:?}", get(name));
        }
        // three m values: no fit, and it says why
        let bending: Vec<&FitRow> = a.fits.iter().filter(|f| f.limit == "bending").collect();
        assert_eq!(bending.len(), 1);
        assert!(bending[0].parameter.is_empty());
        assert!(
            bending[0].note.contains("at least 4"),
            "{}",
            bending[0].note
        );
    }

    #[test]
    fn damage_fit_flags_parameters_the_data_do_not_determine() {
        // D flat within noise of ±0.02 over m: B ≈ 0.3 is measured, A and μ
        // are not (any small A with any μ fits); their rows must say so.
        let mut runs = Vec::new();
        for (m, d) in [
            (1.5, 0.31),
            (2.0, 0.29),
            (3.0, 0.30),
            (5.0, 0.31),
            (10.0, 0.29),
        ] {
            runs.push(run_with_damage("stretching", m, d + 0.02));
            runs.push(run_with_damage("stretching", m, d - 0.02));
        }
        let a = bend_damage(&runs);
        let get = |name: &str| a.fits.iter().find(|f| f.parameter == name).unwrap();
        let b = get("B");
        assert!(is_determined(b.value, b.error), "{b:?}");
        assert!((b.value - 0.3).abs() < 0.05, "{b:?}");
        let undetermined = ["B", "A", "mu"]
            .iter()
            .filter(|n| get(n).note.contains(UNDETERMINED))
            .count();
        assert!(undetermined >= 1, "{:?}", a.fits);
        for name in ["B", "A", "mu"] {
            let f = get(name);
            assert_eq!(
                f.note.contains(UNDETERMINED),
                !is_determined(f.value, f.error),
                "{f:?}"
            );
        }
    }

    #[test]
    fn is_determined_needs_an_error_below_the_magnitude() {
        assert!(is_determined(0.5, 0.1));
        assert!(is_determined(-0.5, 0.1));
        assert!(!is_determined(1e20, 1e25));
        assert!(!is_determined(0.0, 0.0));
        assert!(!is_determined(0.5, f64::NAN));
        assert!(!is_determined(f64::INFINITY, 1.0));
    }

    /// A stretched fit whose exponent is determined but whose cutoff is not
    /// is drawn dashed and names the loose parameter (the numbers are those
    /// of the medium bending campaign's m = 1.5 waiting times,
    /// docs/results/bend-medium/a3_burst_fits.csv, with b's error raised past b).
    #[test]
    fn a_curve_is_determined_only_with_all_its_parameters() {
        let ctx = FitContext {
            limit: "bending",
            weibull_shape: 1.5,
            quantity: "waiting_time",
            form: STRETCHED_FORM,
            points: 12,
        };
        let drawn = DrawnFit {
            form: STRETCHED_FORM,
            shown: &["tau"],
            also: &["b", "delta"],
        };
        let with_b = |b_err: f64| {
            vec![
                ctx.row("a", 0.275, 0.058),
                ctx.row("tau", 1.065, 0.029),
                ctx.row("b", 6.3e4, b_err),
                ctx.row("delta", 3.05, 1.16),
            ]
        };
        let tight = with_b(6.4e3);
        let (text, determined) = drawn
            .legend(&tight.iter().collect::<Vec<_>>(), "fit: ")
            .unwrap();
        assert!(determined, "{text}");
        assert_eq!(text, "fit: tau = 1.065 ± 0.029");
        let loose = with_b(9.0e4);
        let (text, determined) = drawn
            .legend(&loose.iter().collect::<Vec<_>>(), "fit: ")
            .unwrap();
        assert!(!determined, "{text}");
        assert_eq!(text, "fit: tau = 1.065 ± 0.029 (b not determined)");
        // a missing parameter: no curve to draw
        let missing: Vec<FitRow> = with_b(6.4e3)
            .into_iter()
            .filter(|f| f.parameter != "delta")
            .collect();
        assert!(
            drawn
                .legend(&missing.iter().collect::<Vec<_>>(), "")
                .is_none()
        );
    }

    #[test]
    fn crack_events_of_the_hand_made_sequence() {
        let dir = scratch("crack");
        let runs = vec![sequence().write(&dir.join("a"))];
        let a = bend_crack(&runs, &BendOptions::default()).unwrap();
        let classes: Vec<&str> = a.events.iter().map(|e| e.class.as_str()).collect();
        assert_eq!(
            classes,
            [
                "tip_jump",
                "nucleation",
                "nucleation",
                "inside_fpz",
                "tip_jump",
                "tip_jump",
                "nucleation",
                "inside_fpz",
                "tip_jump",
                "tip_jump"
            ]
        );
        // lengths in l_p (heights were written in m)
        let lengths: Vec<f64> = a.events.iter().map(|e| e.length).collect();
        for (got, want) in lengths.iter().zip([1.0, 2.0, 2.0, f64::NAN, 3.0, 2.0, 3.0]) {
            assert!(
                (got - want).abs() < 1e-9 || (got.is_nan() && want.is_nan()),
                "{lengths:?}"
            );
        }
        // the tip window [0.4, 0.6] of the depth 10: the breaks of 4 (tip at 4), 9, 7, 6
        // (tip at 6); of them only 9 is a nucleation
        let near: Vec<bool> = a.events.iter().map(|e| e.near_half_height).collect();
        assert_eq!(
            near,
            [
                false, false, false, false, false, true, true, true, true, false
            ]
        );
        let r = &a.runs[0];
        assert_eq!(
            (
                r.tip_jumps,
                r.nucleations,
                r.nucleations_near_half_height,
                r.inside_fpz
            ),
            (5, 3, 1, 2)
        );
        assert_eq!(r.final_tip_over_depth, 1.0);
        assert!((r.max_fpz_length - 4.0).abs() < 1e-9);
        // one group, two quantities: bins of 5 jumps and 1 nucleation
        let jumps: u64 = a
            .bins
            .iter()
            .filter(|b| b.quantity == "l_ctj")
            .map(|b| b.count)
            .sum();
        assert_eq!(jumps, 5);
        // too few samples for the fits: each says why
        assert!(
            a.fits
                .iter()
                .all(|f| f.parameter.is_empty() && !f.note.is_empty())
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn profile_is_replayed_and_checked_against_half_height_csv() {
        let dir = scratch("profile");
        // tip reaches 6 ≥ 5 after the sixth break (step 60): 0..=5 broken
        let mut s = sequence();
        let state: Vec<(usize, bool, f64)> = (0..10).map(|p| (p, p > 5, 1e6)).collect();
        s.half_height = Some(state.clone());
        let good = s.write(&dir.join("good"));
        let mut wrong = state;
        wrong[8].1 = false;
        s.half_height = Some(wrong);
        s.seed = 2;
        let bad = s.write(&dir.join("bad"));
        let a = bend_profile(&[good, bad], &BendOptions::default()).unwrap();
        assert_eq!(a.runs[0].step, Some(60));
        assert_eq!(a.runs[0].breaks_applied, 6);
        assert!((a.runs[0].tip - 6.0).abs() < 1e-9);
        assert_eq!(a.runs[0].half_height_csv, "agrees");
        assert_eq!(
            (
                a.runs[1].half_height_csv.as_str(),
                a.runs[1].mismatched_beams
            ),
            ("differs", 1)
        );
        // ahead of the tip 6: beams 7, 8, 9 at r = 1, 2, 3 l_p, all intact, two runs
        let bins: Vec<(f64, usize, usize)> =
            a.bins.iter().map(|b| (b.r, b.beams, b.broken)).collect();
        assert_eq!(bins, [(1.5, 2, 0), (2.5, 2, 0), (3.5, 2, 0)]);
        // d = 0: posterior error √(p(1−p)/(n+3)) with p = 1/4, n = 2
        assert!((a.bins[0].damage_err - (0.25f64 * 0.75 / 5.0).sqrt()).abs() < 1e-12);
        assert!(a.notes.iter().any(|n| n.contains("differs")));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn damage_profile_fit_recovers_rho_and_r0() {
        let d = |r: f64| 0.8 * r.powf(-0.5) * (-r / 6.0).exp();
        let r: Vec<f64> = (0..20).map(|k| k as f64 + 0.5).collect();
        let y: Vec<f64> = r.iter().map(|&r| d(r)).collect();
        let e: Vec<f64> = y.iter().map(|y| 0.01 * y).collect();
        let ctx = FitContext {
            limit: "stretching",
            weibull_shape: 3.0,
            quantity: "d(r)",
            form: PROFILE_FORM,
            points: r.len(),
        };
        let rows = fit_profile(&ctx, &r, &y, &e);
        let get = |n: &str| rows.iter().find(|f| f.parameter == n).unwrap().value;
        assert!((get("rho") - 0.5).abs() < 1e-6);
        assert!((get("r0") - 6.0).abs() < 1e-5);
        assert!((get("a") - 0.8).abs() < 1e-6);
        let few = fit_profile(&ctx, &r[..3], &y[..3], &e[..3]);
        assert!(few[0].parameter.is_empty());
    }

    fn group(limit: &str, m: f64) -> BendGroup {
        BendGroup {
            limit: limit.into(),
            weibull_shape: m,
            runs: vec![0],
            source: "s".into(),
        }
    }

    #[test]
    fn stress_bins_average_intact_beams_and_stop_the_fit_at_compression() {
        let g = group("bending", 2.0);
        // (r, stress carried, intact); bin width 1
        let run1 = vec![
            (0.0, 10.0, true),
            (1.2, 6.0, true),
            (1.7, 0.0, false),
            (2.5, -1.0, true),
            (3.1, 2.0, true),
        ];
        let run2 = vec![(0.0, 14.0, true), (1.4, 2.0, true), (2.2, -3.0, true)];
        let bins = stress_bins(&g, &[run1, run2], 1.0);
        let got: Vec<(f64, usize, usize, f64, f64, bool)> = bins
            .iter()
            .map(|b| (b.r, b.beams, b.intact, b.stress, b.stress_all, b.fitted))
            .collect();
        assert_eq!(
            got,
            [
                (0.5, 2, 2, 12.0, 12.0, true),
                (1.5, 3, 2, 4.0, 8.0 / 3.0, true),
                (2.5, 2, 2, -2.0, -2.0, false),
                // tensile again, but above the compressive bin: not fitted
                (3.5, 1, 1, 2.0, 2.0, false)
            ]
        );
        assert_eq!(bins[0].stress_err, 2.0); // s = 2√2, n = 2
    }

    #[test]
    fn stress_fit_recovers_omega_r0_theta() {
        let g = group("stretching", 5.0);
        let sigma = |r: f64| 5e7 * r.powf(-0.4) * (-(r / 8.0).powf(1.5)).exp();
        let bins: Vec<StressBinRow> = (0..16)
            .map(|k| {
                let r = k as f64 + 0.5;
                StressBinRow {
                    source: "s".into(),
                    limit: g.limit.clone(),
                    weibull_shape: 5.0,
                    runs: 1,
                    r_lo: r - 0.5,
                    r_hi: r + 0.5,
                    r,
                    beams: 4,
                    intact: 4,
                    stress: sigma(r),
                    stress_err: 0.02 * sigma(r),
                    stress_all: sigma(r),
                    stress_all_err: 0.02 * sigma(r),
                    fitted: true,
                }
            })
            .collect();
        let rows = fit_stress(&g, &bins);
        let get = |n: &str| rows.iter().find(|f| f.parameter == n).unwrap().value;
        assert!((get("omega") - 0.4).abs() < 1e-5, "{rows:?}");
        assert!((get("r0") - 8.0).abs() < 1e-4);
        assert!((get("theta") - 1.5).abs() < 1e-5);
        assert!((get("a") / 5e7 - 1.0).abs() < 1e-5);
    }

    #[test]
    fn stress_map_bins_beams_on_the_grid() {
        let g = group("stretching", 3.0);
        // bar 4 × 2 l_p, cells of 2 l_p: 2 × 1 cells
        let beams = vec![
            (0.5e-3, 0.5e-3, 1.0),
            (1.5e-3, 1.9e-3, 3.0),
            (3.9e-3, 1.0e-3, -4.0),
        ];
        let map = stress_map(&g, &[beams], (4e-3, 2e-3, L_P), 2e-3);
        assert_eq!(map.len(), 2);
        assert_eq!(
            (map[0].x, map[0].y, map[0].beams, map[0].stress),
            (1.0, 1.0, 2, 2.0)
        );
        assert_eq!((map[1].x, map[1].beams, map[1].stress), (3.0, 1, -4.0));
        // a bar of 5 × 2 l_p: the last column of cells ends at x = 5
        let map = stress_map(&g, &[vec![(4.5e-3, 1e-3, 1.0)]], (5e-3, 2e-3, L_P), 2e-3);
        assert_eq!(map.len(), 3);
        assert!((map[2].x_hi - 5.0).abs() < 1e-12 && (map[2].x - 4.5).abs() < 1e-12);
    }

    /// A geometric size of mean `mean` ≥ 1.
    fn geometric(mean: f64, u: f64) -> u64 {
        1 + (u.ln() / (1.0 - 1.0 / mean).ln()).floor() as u64
    }

    /// The window table: the same breaks grouped at four windows, with gaps
    /// of 20, 50 and 200 steps between the breaks of three clusters.
    #[test]
    fn burst_windows_group_the_same_breaks_by_their_gaps() {
        let dir = scratch("windows");
        let mut s = Synthetic::new("stretching", 3.0, 1);
        let steps = [100, 120, 140, 1000, 1050, 5000, 5200, 9000];
        s.breaks = steps
            .iter()
            .enumerate()
            .map(|(p, &step)| (step, p, p as f64))
            .collect();
        let runs = vec![s.write(&dir.join("a"))];
        let options = BendOptions {
            exponent: ExponentOptions {
                bootstrap: shatter_stats::powerlaw::BootstrapOptions {
                    replicas: 10,
                    ..Default::default()
                },
                ..ExponentOptions::default()
            },
            ..BendOptions::default()
        };
        let BurstWindows { rows, analyses } =
            bend_burst_windows(&runs, &options, &BURST_WINDOWS).unwrap();
        assert_eq!(analyses.len(), 4);
        let got: Vec<(f64, usize, usize, f64)> = rows
            .iter()
            .map(|r| (r.t_corr_steps, r.kept, r.max_size, r.mean_size))
            .collect();
        // 10: every gap ≥ 10, 8 single breaks; 30: the gaps of 20 join the
        // first three; 100: and the gap of 50; 300: and the gap of 200.
        assert_eq!(
            got,
            vec![
                (10.0, 8, 1, 1.0),
                (30.0, 6, 3, 8.0 / 6.0),
                (100.0, 5, 3, 8.0 / 5.0),
                (300.0, 4, 3, 2.0)
            ]
        );
        assert_eq!(rows[0].single_fraction, 1.0);
        assert!((rows[1].single_fraction - 5.0 / 6.0).abs() < 1e-12);
        // t_corr in load-transfer times: the summary's l_p/c is 40 dt.
        assert!((rows[2].t_corr_over_transfer_time - 2.5).abs() < 1e-12);
        // Waiting times at 300, end of one burst to the start of the next:
        // 1000 − 140 = 860, 5000 − 1050 = 3950, 9000 − 5200 = 3800.
        assert_eq!(rows[3].median_waiting_steps, 3800.0);
        assert_eq!(rows[0].breaks, 8);
    }

    #[test]
    fn burst_collapse_recovers_simple_scaling() {
        // sizes geometric with mean 10, 30, 90 for m = 1, 2, 4: P(x) ≈ x̄^(−1) e^(−x/x̄),
        // i.e. α = 1, β = −1. Each burst's breaks at consecutive steps and one height;
        // bursts 100 steps apart; every 30th burst a coincidence of two breaks 10 l_p apart.
        let dir = scratch("bursts");
        let mut runs = Vec::new();
        for (gi, (m, mean)) in [(1.0, 10.0), (2.0, 30.0), (4.0, 90.0)]
            .into_iter()
            .enumerate()
        {
            let mut rng = replica_stream(77, gi as u64);
            let mut s = Synthetic::new("stretching", m, 1);
            let mut step = 0;
            for k in 0..1500 {
                if k % 30 == 29 {
                    s.breaks.push((step, 0, 0.0));
                    s.breaks.push((step + 1, 0, 10.0));
                    step += 100;
                }
                for _ in 0..geometric(mean, uniform_open0(&mut rng)) {
                    s.breaks.push((step, 0, 1.0));
                    step += 1;
                }
                step += 100;
            }
            runs.push(s.write(&dir.join(format!("m{m}"))));
        }
        let mut o = BendOptions::default();
        o.exponent.bootstrap.replicas = 20;
        let a = bend_bursts(&runs, &o).unwrap();
        assert_eq!(
            a.runs.iter().map(|r| r.dropped).collect::<Vec<_>>(),
            [50, 50, 50]
        );
        assert!(a.runs.iter().all(|r| r.kept == 1500));
        // the kept sizes are the geometric ones: the mean of the samples is close to μ
        let mean = |m: f64| {
            a.bins
                .iter()
                .find(|b| b.quantity == "size" && b.weibull_shape == m)
                .unwrap()
                .mean
        };
        assert!((mean(1.0) / 10.0 - 1.0).abs() < 0.1, "{}", mean(1.0));
        assert!((mean(4.0) / 90.0 - 1.0).abs() < 0.1, "{}", mean(4.0));
        let collapse = |q: &str, p: &str| {
            a.fits
                .iter()
                .find(|f| f.quantity == q && f.form == COLLAPSE_FORM && f.parameter == p)
                .unwrap_or_else(|| panic!("no collapse {q} {p}: {:?}", a.fits))
                .value
        };
        let (alpha, beta) = (collapse("size", "alpha"), collapse("size", "beta"));
        assert!((alpha - 1.0).abs() < 0.15, "alpha {alpha}");
        assert!((beta + 1.0).abs() < 0.15, "beta {beta}");
        // waiting times between detected bursts: 100 steps, 99 after the coincidences
        let waits: Vec<u64> = a.bursts.iter().filter_map(|b| b.waiting_steps).collect();
        assert!(
            waits.iter().all(|&w| w == 101 || w == 99),
            "{:?}",
            &waits[..5]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
