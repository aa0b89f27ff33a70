//! Automatic data collapse (docs/experiments.md, "Statistics conventions": "the exponents that
//! minimise a collapse quality measure (the mean squared distance between the
//! rescaled curves in their overlap, Houdayer–Hartmann / Bhattacharjee–Seno), with
//! an uncertainty from the curvature of that measure or a bootstrap").
//!
//! A family of curves {(x_k, y_k ± σ_k)}_i, each at a control parameter p_i, is
//! rescaled to x' = (x − x_c) p^a, y' = y p^b (see [`CollapseForm`]), optionally
//! on logarithmic axes (ln x', ln y'). The quality measure, a pairwise variant of
//! Houdayer & Hartmann, PRB 70, 014418 (2004), eq. (4) and of Bhattacharjee &
//! Seno, J. Phys. A 34, 6375 (2001):
//!
//! - with errors on every curve:
//!   S = (1/𝒩) Σ_{i≠j} Σ_{k: x'_ik ∈ range(x'_j)} (y'_ik − Y_j(x'_ik))² / (σ'_ik² + σ_Yj(x'_ik)²),
//!   where Y_j, σ_Yj are the linear interpolations of curve j (value and error,
//!   σ_Y² = (1−t)²σ₁² + t²σ₂²) and 𝒩 the number of terms; S ≈ 1 for a collapse
//!   consistent with the errors;
//! - without errors: the mean of (y'_ik − Y_j(x'_ik))² divided by the variance of
//!   the y'_ik that enter it ("normalised by the spread"), which is invariant
//!   under an overall rescaling of y' and ~1 for no collapse at all.
//!
//! S is minimised by Nelder–Mead from the best point of a grid around the start.
//! Uncertainties ([`CollapseErrors`]): by default the half-widths of the profile
//! of S at the level S = 2 S_min (the width of the minimum, as Houdayer & Hartmann
//! quote; with errors, S_min ≈ 1 and this is S_min + 1, a deliberately
//! conservative width: Δχ² = 𝒩 rather than 1), or a bootstrap over curves.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{StatsError, check_finite, check_positive};
use crate::optimize::{NelderMeadSettings, nelder_mead};
use crate::rng::{replica_stream, uniform_index};

/// One curve of a family: y(x) at the control parameter `param` (system size,
/// velocity, or for [`CollapseForm::Distribution`] the curve's own mean x̄).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Control parameter p (> 0).
    pub param: f64,
    /// Abscissae, strictly increasing.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// One-standard-deviation errors of y (all curves or none).
    pub err: Option<Vec<f64>>,
}

/// The scaling ansatz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum CollapseForm {
    /// x' = x p^a, y' = y p^b. Exponents [a, b]. A family y = p^(−b) g(x p^a)
    /// collapses onto g.
    Power,
    /// Finite-size scaling x' = (x − x_c) p^a, y' = y p^b. Exponents [a, b] with
    /// x_c fixed (`Some`), or [a, b, x_c] with x_c fitted (`None`).
    Fss {
        /// Fixed critical point, or `None` to fit it.
        x_c: Option<f64>,
    },
    /// Distribution collapse P(x) = x̄^β f(x/x̄^α) with p = x̄ the mean of each
    /// curve's samples (docs/experiments.md A3, B4): x' = x x̄^(−α), y' = P x̄^(−β).
    /// Exponents [α, β].
    Distribution,
}

/// How the uncertainties of the exponents are estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum CollapseErrors {
    /// Half-widths of the profile of S (the other exponents re-minimised) at the
    /// level S = factor · S_min, averaged over both sides (both are reported).
    /// Houdayer & Hartmann: factor 2.
    Width {
        /// Level factor (> 1).
        factor: f64,
    },
    /// Standard deviation of the exponents over collapses of resampled families
    /// (curves drawn with replacement; copies of one curve are never compared
    /// with each other).
    BootstrapCurves {
        /// Number of resampled families.
        replicas: usize,
        /// Seed of the replica streams.
        seed: u64,
    },
    /// No uncertainties (NaN).
    Skip,
}

/// Options of [`collapse_with`]. `Default`: axes chosen by form (see fields), a
/// 7-point grid per exponent, width errors at 2 S_min.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollapseOptions {
    /// Compare curves in ln x' (needs x > 0). `None`: true for
    /// [`CollapseForm::Power`] and [`CollapseForm::Distribution`] when every x > 0,
    /// false for [`CollapseForm::Fss`] (x − x_c changes sign).
    pub log_x: Option<bool>,
    /// Compare curves in ln y' (needs y > 0; errors become σ/y). `None`: true for
    /// [`CollapseForm::Power`] and [`CollapseForm::Distribution`] when every
    /// y > 0, false for [`CollapseForm::Fss`].
    pub log_y: Option<bool>,
    /// Uncertainty estimate.
    pub errors: CollapseErrors,
    /// Grid points per exponent for the start of Nelder–Mead (1: start as given).
    pub grid_points: usize,
    /// Half-width of the start grid per exponent; `None`: max(0.5 |start|, 0.25).
    pub grid_half_width: Option<Vec<f64>>,
    /// Minimum number of compared points 𝒩 (fewer: S = ∞, so that exponents
    /// which pull the curves apart are not rewarded). `None`: a quarter of all points.
    pub min_terms: Option<usize>,
}

impl Default for CollapseOptions {
    fn default() -> Self {
        Self {
            log_x: None,
            log_y: None,
            errors: CollapseErrors::Width { factor: 2.0 },
            grid_points: 7,
            grid_half_width: None,
            min_terms: None,
        }
    }
}

/// Result of a collapse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollapseResult {
    /// Exponent names, in order ("a", "b", "x_c"; "alpha", "beta"; FSS wrappers:
    /// "nu", "beta" or "gamma", "v_c").
    pub names: Vec<String>,
    /// Exponents at the minimum of S.
    pub exponents: Vec<f64>,
    /// Uncertainties (mean of the two half-widths, or bootstrap standard deviation).
    pub errors: Vec<f64>,
    /// (lower, upper) half-widths for [`CollapseErrors::Width`] (equal to `errors`
    /// otherwise).
    pub errors_asymmetric: Vec<(f64, f64)>,
    /// S at the minimum.
    pub quality: f64,
    /// Number of compared points 𝒩 at the minimum.
    pub n_terms: usize,
    /// Whether Nelder–Mead met its tolerances.
    pub converged: bool,
}

/// A scaling ansatz as a map from exponents θ to (a, b, x_c) of
/// x' = (x − x_c) p^a, y' = y p^b.
pub(crate) type ScalingMap<'a> = &'a (dyn Fn(&[f64]) -> (f64, f64, f64) + Sync);

/// A curve's (x', y', σ') in the comparison space.
type ScaledCurve = (Vec<f64>, Vec<f64>, Option<Vec<f64>>);

struct Family {
    /// per curve: ln p, x, y, err (in the comparison space of y)
    ln_p: Vec<f64>,
    x: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    err: Option<Vec<Vec<f64>>>,
    log_x: bool,
    log_y: bool,
    min_terms: usize,
}

impl Family {
    /// S(θ) for the curves `use_curves` (indices; pairs of equal indices skipped),
    /// with the number of terms.
    fn quality(&self, map: ScalingMap<'_>, theta: &[f64], use_curves: &[usize]) -> (f64, usize) {
        let (a, b, x_c) = map(theta);
        if !(a.is_finite() && b.is_finite() && x_c.is_finite()) {
            return (f64::INFINITY, 0);
        }
        let scaled: Vec<ScaledCurve> = use_curves
            .iter()
            .map(|&i| {
                let lp = self.ln_p[i];
                let xs: Vec<f64> = if self.log_x {
                    self.x[i].iter().map(|x| x + a * lp).collect()
                } else {
                    let s = (a * lp).exp();
                    self.x[i].iter().map(|x| (x - x_c) * s).collect()
                };
                let (ys, es) = if self.log_y {
                    (
                        self.y[i].iter().map(|y| y + b * lp).collect(),
                        self.err.as_ref().map(|e| e[i].clone()),
                    )
                } else {
                    let s = (b * lp).exp();
                    (
                        self.y[i].iter().map(|y| y * s).collect(),
                        self.err
                            .as_ref()
                            .map(|e| e[i].iter().map(|v| v * s).collect()),
                    )
                };
                (xs, ys, es)
            })
            .collect();
        let mut sum = 0.0;
        let mut n = 0usize;
        let (mut sy, mut syy) = (0.0, 0.0);
        for (ci, (xi, yi, ei)) in scaled.iter().enumerate() {
            for (cj, (xj, yj, ej)) in scaled.iter().enumerate() {
                if use_curves[ci] == use_curves[cj] {
                    continue;
                }
                let (lo, hi) = (xj[0], xj[xj.len() - 1]);
                for k in 0..xi.len() {
                    let xv = xi[k];
                    if !(xv >= lo && xv <= hi) {
                        continue;
                    }
                    let r = xj.partition_point(|&v| v <= xv).clamp(1, xj.len() - 1);
                    let (x1, x2) = (xj[r - 1], xj[r]);
                    let t = if x2 > x1 { (xv - x1) / (x2 - x1) } else { 0.0 };
                    let yv = yj[r - 1] + t * (yj[r] - yj[r - 1]);
                    let d = yi[k] - yv;
                    match (ei, ej) {
                        (Some(ei), Some(ej)) => {
                            let var = ei[k].powi(2)
                                + (1.0 - t).powi(2) * ej[r - 1].powi(2)
                                + t.powi(2) * ej[r].powi(2);
                            sum += d * d / var;
                        }
                        _ => {
                            sum += d * d;
                            sy += yi[k];
                            syy += yi[k] * yi[k];
                        }
                    }
                    n += 1;
                }
            }
        }
        if n < self.min_terms.max(1) {
            return (f64::INFINITY, n);
        }
        let nf = n as f64;
        let s = if self.err.is_some() {
            sum / nf
        } else {
            let var = syy / nf - (sy / nf).powi(2);
            if var > 0.0 {
                sum / nf / var
            } else {
                f64::INFINITY
            }
        };
        (if s.is_finite() { s } else { f64::INFINITY }, n)
    }
}

fn prepare(
    curves: &[Curve],
    log_x: bool,
    log_y: bool,
    min_terms: Option<usize>,
) -> Result<Family, StatsError> {
    if curves.len() < 2 {
        return Err(StatsError::TooFewData {
            what: "collapse curves",
            needed: 2,
            got: curves.len(),
        });
    }
    let with_err = curves.iter().filter(|c| c.err.is_some()).count();
    if with_err != 0 && with_err != curves.len() {
        return Err(StatsError::BadParameter {
            name: "curves with errors",
            value: with_err as f64,
            allowed: "all curves or none",
        });
    }
    let mut fam = Family {
        ln_p: Vec::new(),
        x: Vec::new(),
        y: Vec::new(),
        err: if with_err > 0 { Some(Vec::new()) } else { None },
        log_x,
        log_y,
        min_terms: 0,
    };
    let mut total = 0;
    for c in curves {
        check_positive("collapse curve param", &[c.param])?;
        if c.x.len() != c.y.len() || c.x.len() < 2 {
            return Err(StatsError::LengthMismatch {
                what: "collapse curve x and y (at least 2 points)",
                a: c.x.len(),
                b: c.y.len(),
            });
        }
        check_finite("collapse curve x", &c.x)?;
        check_finite("collapse curve y", &c.y)?;
        if let Some(i) = c.x.windows(2).position(|w| !(w[1] > w[0])) {
            return Err(StatsError::BadValue {
                what: "collapse curve x",
                index: i + 1,
                value: c.x[i + 1],
                reason: "x must be strictly increasing",
            });
        }
        if log_x {
            check_positive("collapse curve x (log_x)", &c.x)?;
        }
        if log_y {
            check_positive("collapse curve y (log_y)", &c.y)?;
        }
        fam.ln_p.push(c.param.ln());
        fam.x.push(if log_x {
            c.x.iter().map(|v| v.ln()).collect()
        } else {
            c.x.clone()
        });
        fam.y.push(if log_y {
            c.y.iter().map(|v| v.ln()).collect()
        } else {
            c.y.clone()
        });
        if let (Some(errs), Some(e)) = (fam.err.as_mut(), c.err.as_ref()) {
            if e.len() != c.y.len() {
                return Err(StatsError::LengthMismatch {
                    what: "collapse curve y and err",
                    a: c.y.len(),
                    b: e.len(),
                });
            }
            check_positive("collapse curve err", e)?;
            errs.push(if log_y {
                e.iter().zip(&c.y).map(|(e, y)| e / y).collect()
            } else {
                e.clone()
            });
        }
        total += c.x.len();
    }
    fam.min_terms = min_terms.unwrap_or((total / 4).max(4));
    Ok(fam)
}

/// Collapse of `curves` with default [`CollapseOptions`]; `start` holds the
/// initial exponents in the order of the form (see [`CollapseForm`]).
pub fn collapse(
    curves: &[Curve],
    form: CollapseForm,
    start: &[f64],
) -> Result<CollapseResult, StatsError> {
    collapse_with(curves, form, start, &CollapseOptions::default())
}

/// Collapse of `curves` with explicit options; see the module documentation for
/// the measure, the minimisation and the uncertainties.
pub fn collapse_with(
    curves: &[Curve],
    form: CollapseForm,
    start: &[f64],
    opts: &CollapseOptions,
) -> Result<CollapseResult, StatsError> {
    let positive_x = curves.iter().all(|c| c.x.iter().all(|&v| v > 0.0));
    let positive_y = curves.iter().all(|c| c.y.iter().all(|&v| v > 0.0));
    let fss = matches!(form, CollapseForm::Fss { .. });
    let log_x = opts.log_x.unwrap_or(!fss && positive_x);
    let log_y = opts.log_y.unwrap_or(!fss && positive_y);
    if fss && log_x {
        return Err(StatsError::BadParameter {
            name: "log_x",
            value: 1.0,
            allowed: "false for CollapseForm::Fss (x − x_c changes sign)",
        });
    }
    match form {
        CollapseForm::Power => {
            let map = |t: &[f64]| (t[0], t[1], 0.0);
            collapse_general(
                curves,
                &map,
                start,
                2,
                names(&["a", "b"]),
                log_x,
                log_y,
                opts,
            )
        }
        CollapseForm::Fss { x_c: Some(xc) } => {
            let map = move |t: &[f64]| (t[0], t[1], xc);
            collapse_general(
                curves,
                &map,
                start,
                2,
                names(&["a", "b"]),
                log_x,
                log_y,
                opts,
            )
        }
        CollapseForm::Fss { x_c: None } => {
            let map = |t: &[f64]| (t[0], t[1], t[2]);
            collapse_general(
                curves,
                &map,
                start,
                3,
                names(&["a", "b", "x_c"]),
                log_x,
                log_y,
                opts,
            )
        }
        CollapseForm::Distribution => {
            let map = |t: &[f64]| (-t[0], -t[1], 0.0);
            collapse_general(
                curves,
                &map,
                start,
                2,
                names(&["alpha", "beta"]),
                log_x,
                log_y,
                opts,
            )
        }
    }
}

fn names(n: &[&str]) -> Vec<String> {
    n.iter().map(|s| s.to_string()).collect()
}

fn nm_settings() -> NelderMeadSettings {
    NelderMeadSettings {
        max_evaluations: 4000,
        f_tol: 1e-9,
        x_tol: 1e-7,
        restarts: 2,
    }
}

/// Minimise S from `start` over the free exponents (those not in `fixed`).
fn minimise(
    fam: &Family,
    map: ScalingMap<'_>,
    start: &[f64],
    step: &[f64],
    fixed: Option<(usize, f64)>,
    use_curves: &[usize],
) -> (Vec<f64>, f64, bool) {
    let full = |free: &[f64]| -> Vec<f64> {
        match fixed {
            None => free.to_vec(),
            Some((k, v)) => {
                let mut t = free.to_vec();
                t.insert(k, v);
                t
            }
        }
    };
    let reduce = |t: &[f64]| -> Vec<f64> {
        let mut t = t.to_vec();
        if let Some((k, _)) = fixed {
            t.remove(k);
        }
        t
    };
    let f = |free: &[f64]| fam.quality(map, &full(free), use_curves).0;
    let x0 = reduce(start);
    let st = reduce(step);
    if x0.is_empty() {
        let t = full(&[]);
        let s = fam.quality(map, &t, use_curves).0;
        return (t, s, true);
    }
    let out = nelder_mead(&f, &x0, &st, &nm_settings());
    (full(&out.x), out.f, out.converged)
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn collapse_general(
    curves: &[Curve],
    map: ScalingMap<'_>,
    start: &[f64],
    n_params: usize,
    names: Vec<String>,
    log_x: bool,
    log_y: bool,
    opts: &CollapseOptions,
) -> Result<CollapseResult, StatsError> {
    if start.len() != n_params {
        return Err(StatsError::LengthMismatch {
            what: "collapse start (one value per exponent)",
            a: start.len(),
            b: n_params,
        });
    }
    check_finite("collapse start", start)?;
    let fam = prepare(curves, log_x, log_y, opts.min_terms)?;
    let all: Vec<usize> = (0..curves.len()).collect();
    let half: Vec<f64> = match &opts.grid_half_width {
        Some(h) if h.len() == n_params => h.clone(),
        Some(h) => {
            return Err(StatsError::LengthMismatch {
                what: "grid_half_width (one per exponent)",
                a: h.len(),
                b: n_params,
            });
        }
        None => start.iter().map(|s| (0.5 * s.abs()).max(0.25)).collect(),
    };
    // grid start
    let g = opts.grid_points.max(1);
    let mut best = (start.to_vec(), fam.quality(map, start, &all).0);
    if g > 1 {
        let total = g.pow(n_params as u32);
        for idx in 0..total {
            let mut rem = idx;
            let t: Vec<f64> = (0..n_params)
                .map(|k| {
                    let i = rem % g;
                    rem /= g;
                    start[k] - half[k] + 2.0 * half[k] * i as f64 / (g - 1) as f64
                })
                .collect();
            let s = fam.quality(map, &t, &all).0;
            if s < best.1 {
                best = (t, s);
            }
        }
    }
    if !best.1.is_finite() {
        return Err(StatsError::NumericalFailure {
            what: "collapse",
            reason: "the curves do not overlap anywhere on the start grid (S = ∞); \
                     give a better start or a wider grid"
                .into(),
        });
    }
    let step: Vec<f64> = half
        .iter()
        .map(|h| {
            if g > 1 {
                2.0 * h / (g - 1) as f64
            } else {
                0.5 * h
            }
        })
        .collect();
    let (theta, s_min, converged) = minimise(&fam, map, &best.0, &step, None, &all);
    let n_terms = fam.quality(map, &theta, &all).1;
    let (errors, errors_asymmetric) = match opts.errors {
        CollapseErrors::Skip => (
            vec![f64::NAN; n_params],
            vec![(f64::NAN, f64::NAN); n_params],
        ),
        CollapseErrors::Width { factor } => {
            if !(factor > 1.0) {
                return Err(StatsError::BadParameter {
                    name: "CollapseErrors::Width factor",
                    value: factor,
                    allowed: "> 1",
                });
            }
            let level = factor * s_min;
            let asym: Vec<(f64, f64)> = (0..n_params)
                .map(|k| {
                    let lo = profile_width(&fam, map, &theta, &step, k, -1.0, level, &all);
                    let hi = profile_width(&fam, map, &theta, &step, k, 1.0, level, &all);
                    (lo, hi)
                })
                .collect();
            (asym.iter().map(|(l, h)| 0.5 * (l + h)).collect(), asym)
        }
        CollapseErrors::BootstrapCurves { replicas, seed } => {
            if replicas < 2 {
                return Err(StatsError::BadParameter {
                    name: "BootstrapCurves replicas",
                    value: replicas as f64,
                    allowed: "≥ 2",
                });
            }
            let k = curves.len();
            let results: Vec<Option<Vec<f64>>> = (0..replicas as u64)
                .into_par_iter()
                .map(|r| {
                    let mut rng = replica_stream(seed, r);
                    let pick: Vec<usize> = (0..k).map(|_| uniform_index(&mut rng, k)).collect();
                    if pick.iter().all(|&p| p == pick[0]) {
                        return None;
                    }
                    let (t, s, _) = minimise(&fam, map, &theta, &step, None, &pick);
                    s.is_finite().then_some(t)
                })
                .collect();
            let ok: Vec<Vec<f64>> = results.into_iter().flatten().collect();
            let errs: Vec<f64> = (0..n_params)
                .map(|p| {
                    let v: Vec<f64> = ok.iter().map(|t| t[p]).collect();
                    let n = v.len() as f64;
                    let m = v.iter().sum::<f64>() / n;
                    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
                })
                .collect();
            let asym = errs.iter().map(|&e| (e, e)).collect();
            (errs, asym)
        }
    };
    Ok(CollapseResult {
        names,
        exponents: theta,
        errors,
        errors_asymmetric,
        quality: s_min,
        n_terms,
        converged,
    })
}

/// Distance from θ̂_k, in direction `sign`, at which the profile
/// min_{θ_j, j≠k} S(θ_k = θ̂_k + sign·δ) first reaches `level`: bracket by doubling,
/// then bisect to 0.1% of δ. ∞ if S stays below the level out to 2³⁰ initial steps.
#[allow(clippy::too_many_arguments)]
fn profile_width(
    fam: &Family,
    map: ScalingMap<'_>,
    theta: &[f64],
    step: &[f64],
    k: usize,
    sign: f64,
    level: f64,
    use_curves: &[usize],
) -> f64 {
    let profile = |delta: f64, warm: &[f64]| -> (f64, Vec<f64>) {
        let v = theta[k] + sign * delta;
        let mut start = warm.to_vec();
        start[k] = v;
        let (t, s, _) = minimise(fam, map, &start, step, Some((k, v)), use_curves);
        (s, t)
    };
    let mut lo = 0.0;
    let mut warm = theta.to_vec();
    let mut hi = 1e-2 * step[k].max(1e-12);
    loop {
        let (s, t) = profile(hi, &warm);
        if s >= level {
            break;
        }
        lo = hi;
        warm = t;
        hi *= 2.0;
        if hi > 1e9 * step[k] {
            return f64::INFINITY;
        }
    }
    while hi - lo > 1e-3 * hi {
        let mid = 0.5 * (lo + hi);
        let (s, t) = profile(mid, &warm);
        if s >= level {
            hi = mid;
        } else {
            lo = mid;
            warm = t;
        }
    }
    0.5 * (lo + hi)
}
