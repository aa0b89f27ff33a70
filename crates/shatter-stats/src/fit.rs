//! Nonlinear least squares with parameter uncertainties, and the functional forms
//! of docs/experiments.md with automatic starting values.
//!
//! Minimised: χ² = Σ_i ((y_i − f(p; x_i)) / σ_i)², by Levenberg–Marquardt
//! ([`crate::optimize::levenberg_marquardt`]). Covariance of the parameters
//! (Numerical Recipes §15.5; Bevington & Robinson ch. 8): C = (JᵀWJ)⁻¹ with J the
//! Jacobian ∂f/∂p and W = diag(1/σ_i²) at the optimum. With σ given, C is used as
//! is (the σ are taken as absolute errors); with σ absent all σ_i = 1 and C is
//! multiplied by the reduced χ²/dof (dof = points − parameters), i.e. the scatter
//! of the residuals estimates the noise. errors = √diag C.
//!
//! Forms spanning decades are fitted in log space: the residuals are
//! ln y_i − ln f(p; x_i) with σ_ln,i = σ_i / y_i (first-order propagation).
//! Positive parameters are fitted as logarithms internally; the reported
//! covariance is transformed back by the delta method C' = D C Dᵀ,
//! D = ∂(public)/∂(internal), which is exact at the optimum to the same (linear)
//! order as C itself.

use serde::{Deserialize, Serialize};

use crate::error::{StatsError, check_finite, check_len, check_positive};
use crate::linalg;
use crate::optimize::{LmSettings, levenberg_marquardt};

/// Result of a least-squares fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitResult {
    /// Parameter names, in the order of `params` (for the generic [`fit`]: p0, p1, …).
    pub names: Vec<String>,
    /// Best-fit parameters.
    pub params: Vec<f64>,
    /// One-standard-deviation errors √C_jj.
    pub errors: Vec<f64>,
    /// Covariance matrix C (rows in the order of `params`).
    pub covariance: Vec<Vec<f64>>,
    /// χ² at the optimum (with σ_i = 1 when no errors were given; in log space
    /// for the log-space forms).
    pub chi2: f64,
    /// Degrees of freedom: points − parameters.
    pub dof: usize,
    /// Whether C was scaled by χ²/dof (no errors given).
    pub scaled_by_reduced_chi2: bool,
    /// Whether Levenberg–Marquardt met a convergence criterion.
    pub converged: bool,
    /// Levenberg–Marquardt steps.
    pub iterations: usize,
}

impl FitResult {
    /// χ²/dof (NaN for dof = 0).
    pub fn reduced_chi2(&self) -> f64 {
        if self.dof == 0 {
            f64::NAN
        } else {
            self.chi2 / self.dof as f64
        }
    }

    /// Value and error of the parameter called `name`.
    pub fn get(&self, name: &str) -> Option<(f64, f64)> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| (self.params[i], self.errors[i]))
    }
}

fn check_data(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    n_params: usize,
) -> Result<(), StatsError> {
    check_len("fit x and y", x.len(), y.len())?;
    check_finite("fit x", x)?;
    check_finite("fit y", y)?;
    if let Some(s) = sigma {
        check_len("fit y and sigma", y.len(), s.len())?;
        check_positive("fit sigma", s)?;
    }
    let needed = if sigma.is_some() {
        n_params
    } else {
        n_params + 1
    };
    if x.len() < needed {
        return Err(StatsError::TooFewData {
            what: "least-squares fit (points; one more than parameters when no errors are given)",
            needed,
            got: x.len(),
        });
    }
    Ok(())
}

/// Core: least squares of `model(q, x)` against y with weights 1/σ, then maps the
/// internal parameters q to the public ones with `to_public` (covariance by the
/// delta method).
fn fit_internal(
    model: &dyn Fn(&[f64], f64) -> f64,
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    q0: &[f64],
    to_public: &dyn Fn(&[f64]) -> Vec<f64>,
    names: Vec<String>,
) -> Result<FitResult, StatsError> {
    let m = x.len();
    let n = q0.len();
    let res = |q: &[f64], r: &mut [f64]| {
        for i in 0..m {
            let s = sigma.map_or(1.0, |s| s[i]);
            r[i] = (y[i] - model(q, x[i])) / s;
        }
    };
    let out = levenberg_marquardt(&res, m, q0, &LmSettings::default());
    if !out.chi2.is_finite() {
        return Err(StatsError::NumericalFailure {
            what: "least-squares fit",
            reason: "the model is not finite at the starting values".into(),
        });
    }
    let mut jtj = vec![0.0; n * n];
    for i in 0..m {
        for a in 0..n {
            for b in 0..n {
                jtj[a * n + b] += out.jacobian[i * n + a] * out.jacobian[i * n + b];
            }
        }
    }
    let mut cov = linalg::spd_inverse(&jtj, n).ok_or_else(|| StatsError::NumericalFailure {
        what: "least-squares fit",
        reason: format!(
            "JᵀWJ is singular at the optimum {:?}: parameters not determined by the data",
            to_public(&out.params)
        ),
    })?;
    let dof = m - n;
    let scaled = sigma.is_none();
    if scaled {
        let s = if dof > 0 {
            out.chi2 / dof as f64
        } else {
            f64::NAN
        };
        cov.iter_mut().for_each(|c| *c *= s);
    }
    // delta method: D_kj = ∂P_k/∂q_j by central differences
    let q = &out.params;
    let p = to_public(q);
    let np = p.len();
    let mut d = vec![0.0; np * n];
    let mut qq = q.clone();
    for j in 0..n {
        let h = 1e-6 * q[j].abs().max(1e-3);
        qq[j] = q[j] + h;
        let pp = to_public(&qq);
        qq[j] = q[j] - h;
        let pm = to_public(&qq);
        qq[j] = q[j];
        for k in 0..np {
            d[k * n + j] = (pp[k] - pm[k]) / (2.0 * h);
        }
    }
    let covariance: Vec<Vec<f64>> = (0..np)
        .map(|k| {
            (0..np)
                .map(|l| {
                    let mut s = 0.0;
                    for a in 0..n {
                        for b in 0..n {
                            s += d[k * n + a] * cov[a * n + b] * d[l * n + b];
                        }
                    }
                    s
                })
                .collect()
        })
        .collect();
    let errors = (0..np).map(|k| covariance[k][k].sqrt()).collect();
    Ok(FitResult {
        names,
        params: p,
        errors,
        covariance,
        chi2: out.chi2,
        dof,
        scaled_by_reduced_chi2: scaled,
        converged: out.converged,
        iterations: out.iterations,
    })
}

/// Generic nonlinear least squares of y ≈ model(p, x) from the start `p0`.
///
/// Minimises χ² = Σ ((y_i − model(p, x_i))/σ_i)² by Levenberg–Marquardt; the
/// covariance is (JᵀWJ)⁻¹, scaled by χ²/dof when `sigma` is `None` (see the
/// module documentation). Needs at least as many points as parameters (one more
/// without σ).
pub fn fit(
    model: &dyn Fn(&[f64], f64) -> f64,
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    p0: &[f64],
) -> Result<FitResult, StatsError> {
    check_data(x, y, sigma, p0.len())?;
    check_finite("fit p0", p0)?;
    let names = (0..p0.len()).map(|i| format!("p{i}")).collect();
    fit_internal(model, x, y, sigma, p0, &|q| q.to_vec(), names)
}

/// ln y and σ/y for the log-space fits; y and x must be positive.
fn log_data(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<(Vec<f64>, Option<Vec<f64>>), StatsError> {
    check_positive("log-space fit x", x)?;
    check_positive("log-space fit y (drop empty bins first)", y)?;
    let ly = y.iter().map(|v| v.ln()).collect();
    let ls = sigma.map(|s| s.iter().zip(y).map(|(s, y)| s / y).collect());
    Ok((ly, ls))
}

/// Weighted linear least squares on rows of regressors (weights 1/σ²); returns the
/// coefficients and χ².
fn linear_fit(rows: &[Vec<f64>], t: &[f64], sigma: Option<&[f64]>) -> Option<(Vec<f64>, f64)> {
    let w: Vec<f64> = (0..t.len())
        .map(|i| sigma.map_or(1.0, |s| 1.0 / s[i]))
        .collect();
    let wr: Vec<Vec<f64>> = rows
        .iter()
        .zip(&w)
        .map(|(r, w)| r.iter().map(|v| v * w).collect())
        .collect();
    let wt: Vec<f64> = t.iter().zip(&w).map(|(a, b)| a * b).collect();
    let beta = linalg::least_squares(&wr, &wt)?;
    let chi2 = wr
        .iter()
        .zip(&wt)
        .map(|(r, t)| (t - r.iter().zip(&beta).map(|(a, b)| a * b).sum::<f64>()).powi(2))
        .sum();
    Some((beta, chi2))
}

fn log_spaced(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

fn range(x: &[f64]) -> (f64, f64) {
    (
        x.iter().copied().fold(f64::INFINITY, f64::min),
        x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

fn names(n: &[&str]) -> Vec<String> {
    n.iter().map(|s| s.to_string()).collect()
}

/// Plain power law y = a x^(−τ), fitted in log space (ln y = ln a − τ ln x; a
/// linear problem, solved exactly). Parameters (a, τ).
///
/// This is least squares on (binned) data: a secondary estimate only
/// (docs/experiments.md, "Statistics conventions"); for exponents of samples use
/// [`crate::powerlaw::fit_continuous`] / [`crate::powerlaw::fit_discrete`].
pub fn fit_power_law_least_squares(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<FitResult, StatsError> {
    check_data(x, y, sigma, 2)?;
    let (ly, ls) = log_data(x, y, sigma)?;
    let rows: Vec<Vec<f64>> = x.iter().map(|v| vec![1.0, -v.ln()]).collect();
    let (q0, _) = linear_fit(&rows, &ly, ls.as_deref()).ok_or(StatsError::NumericalFailure {
        what: "power-law least squares",
        reason: "all x equal".into(),
    })?;
    let model = |q: &[f64], x: f64| q[0] - q[1] * x.ln();
    fit_internal(
        &model,
        x,
        &ly,
        ls.as_deref(),
        &q0,
        &|q| vec![q[0].exp(), q[1]],
        names(&["a", "tau"]),
    )
}

/// Power law with an exponential cutoff, f(x) = a x^(−τ) exp(−x/x₀)
/// (docs/experiments.md B4 p(m) ∝ m^(−τ) exp(−m/m₀); A5 d(r) ∝ r^(−ρ) exp(−r/r₀)),
/// fitted in log space: ln f = ln a − τ ln x − x/x₀, linear in (ln a, τ, 1/x₀),
/// so the start is the exact linear solution. Parameters (a, tau, x0).
///
/// Errors with [`StatsError::NumericalFailure`] if the data show no cutoff
/// (fitted 1/x₀ ≤ 0): fit [`fit_power_law_least_squares`] instead.
pub fn fit_power_law_cutoff(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<FitResult, StatsError> {
    check_data(x, y, sigma, 3)?;
    let (ly, ls) = log_data(x, y, sigma)?;
    let rows: Vec<Vec<f64>> = x.iter().map(|v| vec![1.0, -v.ln(), -v]).collect();
    let (q0, _) = linear_fit(&rows, &ly, ls.as_deref()).ok_or(StatsError::NumericalFailure {
        what: "power law with cutoff",
        reason: "degenerate x values".into(),
    })?;
    if !(q0[2] > 0.0) {
        return Err(StatsError::NumericalFailure {
            what: "power law with cutoff",
            reason: format!("no cutoff in the data: fitted 1/x0 = {} ≤ 0", q0[2]),
        });
    }
    let model = |q: &[f64], x: f64| q[0] - q[1] * x.ln() - x * q[2];
    fit_internal(
        &model,
        x,
        &ly,
        ls.as_deref(),
        &q0,
        &|q| vec![q[0].exp(), q[1], 1.0 / q[2]],
        names(&["a", "tau", "x0"]),
    )
}

/// Power law with a stretched-exponential cutoff, f(x) = a x^(−τ) exp(−(x/b)^δ)
/// (docs/experiments.md A3 burst distributions, A6 σ(r) ∝ r^(−ω) exp(−(r/r₀)^ϑ)),
/// fitted in log space: ln f = ln a − τ ln x − (x/b)^δ, with b, δ > 0 fitted as
/// logarithms. Parameters (a, tau, b, delta).
///
/// Start: for δ ∈ {0.5, 1, 1.5, 2, 3} and b on a logarithmic grid over
/// [x_min, 10 x_max], (ln a, τ) by linear least squares; the best of these starts
/// is refined by Levenberg–Marquardt.
pub fn fit_stretched_power_law(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<FitResult, StatsError> {
    check_data(x, y, sigma, 4)?;
    let (ly, ls) = log_data(x, y, sigma)?;
    let (lo, hi) = range(x);
    let rows: Vec<Vec<f64>> = x.iter().map(|v| vec![1.0, -v.ln()]).collect();
    let mut best: Option<(Vec<f64>, f64)> = None;
    for &delta in &[0.5, 1.0, 1.5, 2.0, 3.0] {
        for b in log_spaced(lo, 10.0 * hi, 16) {
            let t: Vec<f64> = x
                .iter()
                .zip(&ly)
                .map(|(x, l)| l + (x / b).powf(delta))
                .collect();
            if let Some((beta, chi2)) = linear_fit(&rows, &t, ls.as_deref())
                && best.as_ref().is_none_or(|bst| chi2 < bst.1)
            {
                best = Some((vec![beta[0], beta[1], b.ln(), delta.ln()], chi2));
            }
        }
    }
    let q0 = best
        .ok_or(StatsError::NumericalFailure {
            what: "stretched power law",
            reason: "no starting value".into(),
        })?
        .0;
    let model = |q: &[f64], x: f64| q[0] - q[1] * x.ln() - ((x.ln() - q[2]) * q[3].exp()).exp();
    fit_internal(
        &model,
        x,
        &ly,
        ls.as_deref(),
        &q0,
        &|q| vec![q[0].exp(), q[1], q[2].exp(), q[3].exp()],
        names(&["a", "tau", "b", "delta"]),
    )
}

/// Power law plus exponential, p(l) = a l^(−γ) + c e^(−l/b) (docs/experiments.md A4,
/// crack-tip jump lengths), fitted in log space with a, c, b > 0 fitted as
/// logarithms. Parameters (a, gamma, c, b).
///
/// Start: for γ on a grid over [0.2, 5] and b on a logarithmic grid over the x
/// range, (a, c) by linear least squares on relative residuals; the best start with
/// a, c > 0 is refined by Levenberg–Marquardt.
pub fn fit_power_law_plus_exponential(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<FitResult, StatsError> {
    check_data(x, y, sigma, 4)?;
    let (ly, ls) = log_data(x, y, sigma)?;
    let (lo, hi) = range(x);
    let model = |q: &[f64], x: f64| {
        let pl = q[0] - q[1] * x.ln();
        let ex = q[2] - x / q[3].exp();
        // ln(e^pl + e^ex) without overflow
        let m = pl.max(ex);
        m + ((pl - m).exp() + (ex - m).exp()).ln()
    };
    let log_cost = |q: &[f64]| -> f64 {
        (0..x.len())
            .map(|i| ((ly[i] - model(q, x[i])) / ls.as_ref().map_or(1.0, |s| s[i])).powi(2))
            .sum()
    };
    let mut best: Option<(Vec<f64>, f64)> = None;
    for gi in 0..25 {
        let gamma = 0.2 + 0.2 * gi as f64;
        for b in log_spaced(lo.max(1e-300), hi, 16) {
            // y_i ≈ a x^−γ + c e^(−x/b), residuals relative to y_i
            let rows: Vec<Vec<f64>> = x
                .iter()
                .zip(y)
                .map(|(x, y)| vec![x.powf(-gamma) / y, (-x / b).exp() / y])
                .collect();
            let ones = vec![1.0; x.len()];
            if let Some((beta, _)) = linear_fit(&rows, &ones, None)
                && beta[0] > 0.0
                && beta[1] > 0.0
            {
                let q = vec![beta[0].ln(), gamma, beta[1].ln(), b.ln()];
                let c = log_cost(&q);
                if c.is_finite() && best.as_ref().is_none_or(|bst| c < bst.1) {
                    best = Some((q, c));
                }
            }
        }
    }
    let q0 = best
        .ok_or(StatsError::NumericalFailure {
            what: "power law plus exponential",
            reason: "no start with both amplitudes positive: the data do not show two regimes"
                .into(),
        })?
        .0;
    fit_internal(
        &model,
        x,
        &ly,
        ls.as_deref(),
        &q0,
        &|q| vec![q[0].exp(), q[1], q[2].exp(), q[3].exp()],
        names(&["a", "gamma", "c", "b"]),
    )
}

/// Power law with an offset, y = c + a x^(−μ), fitted in linear space
/// (docs/experiments.md A2 D(m) = B + A m^(−μ); B3 v_c(R) = v_c(∞) + A R^(−1/ν)).
/// Parameters (c, a, mu).
///
/// Start: for μ on a grid over [0.02, 6], (c, a) by linear least squares; the best
/// start is refined by Levenberg–Marquardt. Needs x > 0.
pub fn fit_offset_power_law(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<FitResult, StatsError> {
    check_data(x, y, sigma, 3)?;
    check_positive("offset power-law x", x)?;
    let mut best: Option<(Vec<f64>, f64)> = None;
    for i in 0..300 {
        let mu = 0.02 * (i + 1) as f64;
        let rows: Vec<Vec<f64>> = x.iter().map(|x| vec![1.0, x.powf(-mu)]).collect();
        if let Some((beta, chi2)) = linear_fit(&rows, y, sigma)
            && best.as_ref().is_none_or(|b| chi2 < b.1)
        {
            best = Some((vec![beta[0], beta[1], mu], chi2));
        }
    }
    let q0 = best
        .ok_or(StatsError::NumericalFailure {
            what: "offset power law",
            reason: "degenerate x values".into(),
        })?
        .0;
    let model = |q: &[f64], x: f64| q[0] + q[1] * x.powf(-q[2]);
    fit_internal(
        &model,
        x,
        y,
        sigma,
        &q0,
        &|q| q.to_vec(),
        names(&["c", "a", "mu"]),
    )
}
