//! Finite-size scaling of docs/experiments.md B3, as wrappers over [`crate::fit`](mod@crate::fit) and
//! [`crate::collapse`](mod@crate::collapse).
//!
//! - v_c(R) = v_c(∞) + A R^(−1/ν): [`fit_critical_velocity`];
//! - ⟨M_max/M_tot⟩ = R^(−β/ν) F₁((v₀ − v_c(∞)) R^(1/ν)): [`collapse_order_parameter`];
//! - ⟨m⟩ = R^(γ/ν) F₂((v₀ − v_c(∞)) R^(1/ν)): [`collapse_mean_mass`].
//!
//! The collapses are parametrised directly by (ν, β) or (ν, γ) (and v_c(∞) when
//! it is fitted), so the profile widths of [`crate::collapse`](mod@crate::collapse) are the
//! uncertainties of the physical exponents themselves, correlations included.
//! Each curve is one system size: `Curve { param: R, x: v₀, y, err }`.

use serde::{Deserialize, Serialize};

use crate::collapse::{CollapseOptions, CollapseResult, Curve, collapse_general};
use crate::error::StatsError;
use crate::fit::{FitResult, fit_offset_power_law};

/// v_c(∞), A and ν of v_c(R) = v_c(∞) + A R^(−1/ν), with uncertainties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalVelocityFit {
    /// v_c(∞) and its error.
    pub v_c_inf: (f64, f64),
    /// A and its error.
    pub amplitude: (f64, f64),
    /// ν and its error, σ_ν = σ_μ/μ² for μ = 1/ν (delta method).
    pub nu: (f64, f64),
    /// The underlying fit of c + a R^(−μ) (names c, a, mu).
    pub fit: FitResult,
}

/// Fits v_c(R) = v_c(∞) + A R^(−1/ν) to the finite-size critical velocities
/// (docs/experiments.md B3) by [`fit_offset_power_law`] (least squares in linear space,
/// errors as described in [`crate::fit`](mod@crate::fit)). Needs ≥ 3 sizes with errors, ≥ 4 without.
pub fn fit_critical_velocity(
    r: &[f64],
    v_c: &[f64],
    err: Option<&[f64]>,
) -> Result<CriticalVelocityFit, StatsError> {
    let f = fit_offset_power_law(r, v_c, err)?;
    let mu = f.params[2];
    Ok(CriticalVelocityFit {
        v_c_inf: (f.params[0], f.errors[0]),
        amplitude: (f.params[1], f.errors[1]),
        nu: (1.0 / mu, f.errors[2] / (mu * mu)),
        fit: f,
    })
}

/// One point of the χ² profile of v_c(R) = v_c(∞) + A R^(−1/ν) over ν.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VcProfilePoint {
    /// ν, held fixed.
    pub nu: f64,
    /// Best v_c(∞) at this ν and its error (from the 2 × 2 normal equations).
    pub v_c_inf: f64,
    pub v_c_inf_err: f64,
    /// Best A at this ν and its error.
    pub amplitude: f64,
    pub amplitude_err: f64,
    /// χ² = Σ ((v_c,i − v_c(∞) − A R_i^(−1/ν)) / σ_i)² (σ_i = 1 without errors).
    pub chi2: f64,
}

/// The χ² profile of the v_c(R) fit over ν and what it determines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VcProfile {
    /// The profile, ν ascending.
    pub points: Vec<VcProfilePoint>,
    /// Number of radii.
    pub sizes: usize,
    /// Degrees of freedom of the fit with ν free: sizes − 3.
    pub dof: i64,
    /// The grid point of least χ².
    pub best: VcProfilePoint,
    /// ν range with χ² ≤ χ²_min + 1 (the one-sigma profile interval of ν);
    /// an end on the edge of the grid means the interval reaches beyond it.
    pub nu_interval: (f64, f64),
    /// The range of v_c(∞) over that ν interval, widened by each point's own error.
    pub v_c_inf_interval: (f64, f64),
    /// Whether the interval ends inside the ν grid on both sides.
    pub nu_bounded: bool,
}

/// Weighted linear least squares of y = c + a g at fixed g: returns
/// (c, σ_c, a, σ_a, χ²), or `None` when the normal equations are singular.
fn line_fit(g: &[f64], y: &[f64], w: &[f64]) -> Option<(f64, f64, f64, f64, f64)> {
    let (mut s, mut sg, mut sgg, mut sy, mut sgy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for ((&g, &y), &w) in g.iter().zip(y).zip(w) {
        s += w;
        sg += w * g;
        sgg += w * g * g;
        sy += w * y;
        sgy += w * g * y;
    }
    let det = s * sgg - sg * sg;
    if !(det.abs() > 1e-300 * s * sgg) || !det.is_finite() {
        return None;
    }
    let a = (s * sgy - sg * sy) / det;
    let c = (sgg * sy - sg * sgy) / det;
    let chi2 = g
        .iter()
        .zip(y)
        .zip(w)
        .map(|((&g, &y), &w)| w * (y - c - a * g).powi(2))
        .sum();
    Some((c, (sgg / det).sqrt(), a, (s / det).sqrt(), chi2))
}

/// χ² profile of v_c(R) = v_c(∞) + A R^(−1/ν) over the ν values `nus`
/// (docs/experiments.md B3): at each ν the model is linear in (v_c(∞), A), which
/// weighted least squares gives exactly, so the profile shows how well the
/// data fix ν and, through it, v_c(∞).
///
/// # Model
/// χ²(ν) = min over (c, A) of Σ_i w_i (v_i − c − A R_i^(−1/ν))², w_i = 1/σ_i²
/// (1 without errors). The one-sigma interval of ν is χ²(ν) ≤ χ²_min + 1
/// (Wilks; Press et al., *Numerical Recipes* §15.6). With n sizes the fit with
/// ν free has n − 3 degrees of freedom: with three sizes it passes through the
/// points (χ²_min = 0), and only the profile's shape tells what is determined.
pub fn profile_critical_velocity(
    r: &[f64],
    v_c: &[f64],
    err: Option<&[f64]>,
    nus: &[f64],
) -> Result<VcProfile, StatsError> {
    if r.len() != v_c.len() || err.is_some_and(|e| e.len() != r.len()) {
        return Err(StatsError::BadParameter {
            name: "profile_critical_velocity lengths",
            value: r.len() as f64,
            allowed: "r, v_c and err of equal length",
        });
    }
    if r.len() < 2 {
        return Err(StatsError::BadParameter {
            name: "sizes",
            value: r.len() as f64,
            allowed: ">= 2",
        });
    }
    if let Some(&bad) = r.iter().find(|x| !(**x > 0.0)) {
        return Err(StatsError::BadParameter {
            name: "R",
            value: bad,
            allowed: "> 0",
        });
    }
    let w: Vec<f64> = match err {
        Some(e) => e.iter().map(|s| 1.0 / (s * s)).collect(),
        None => vec![1.0; r.len()],
    };
    if w.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(StatsError::BadParameter {
            name: "errors",
            value: f64::NAN,
            allowed: "finite and > 0",
        });
    }
    let mut nus: Vec<f64> = nus.iter().copied().filter(|n| *n > 0.0).collect();
    nus.sort_by(f64::total_cmp);
    let mut points = Vec::with_capacity(nus.len());
    for nu in nus {
        let g: Vec<f64> = r.iter().map(|r| r.powf(-1.0 / nu)).collect();
        if let Some((c, sc, a, sa, chi2)) = line_fit(&g, v_c, &w) {
            points.push(VcProfilePoint {
                nu,
                v_c_inf: c,
                v_c_inf_err: sc,
                amplitude: a,
                amplitude_err: sa,
                chi2,
            });
        }
    }
    let best = *points
        .iter()
        .min_by(|a, b| a.chi2.total_cmp(&b.chi2))
        .ok_or(StatsError::NumericalFailure {
            what: "v_c(R) profile",
            reason: "no ν of the grid gives a fit".into(),
        })?;
    let inside: Vec<&VcProfilePoint> = points
        .iter()
        .filter(|p| p.chi2 <= best.chi2 + 1.0)
        .collect();
    let nu_interval = (
        inside.first().map_or(best.nu, |p| p.nu),
        inside.last().map_or(best.nu, |p| p.nu),
    );
    let v_c_inf_interval = inside
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |acc, p| {
            (
                acc.0.min(p.v_c_inf - p.v_c_inf_err),
                acc.1.max(p.v_c_inf + p.v_c_inf_err),
            )
        });
    let first = points.first().map_or(f64::NAN, |p| p.nu);
    let last = points.last().map_or(f64::NAN, |p| p.nu);
    Ok(VcProfile {
        sizes: r.len(),
        dof: r.len() as i64 - 3,
        best,
        nu_bounded: nu_interval.0 > first && nu_interval.1 < last,
        nu_interval,
        v_c_inf_interval,
        points,
    })
}

/// Start values of an FSS collapse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FssStart {
    /// ν (> 0).
    pub nu: f64,
    /// β (order parameter) or γ (mean mass).
    pub exponent: f64,
    /// v_c(∞): fixed (e.g. from [`fit_critical_velocity`]) or a start value.
    pub v_c: f64,
    /// Whether v_c(∞) is fitted by the collapse too.
    pub fit_v_c: bool,
}

/// Exponents of an FSS collapse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FssCollapse {
    /// ν and its error.
    pub nu: (f64, f64),
    /// β or γ and its error.
    pub exponent: (f64, f64),
    /// v_c(∞) and its error (error 0 when fixed).
    pub v_c: (f64, f64),
    /// The collapse itself (exponents "nu", "beta"/"gamma"[, "v_c"]).
    pub collapse: CollapseResult,
}

fn fss_collapse(
    curves: &[Curve],
    start: &FssStart,
    opts: &CollapseOptions,
    sign: f64,
    name: &str,
) -> Result<FssCollapse, StatsError> {
    if !(start.nu > 0.0) {
        return Err(StatsError::BadParameter {
            name: "FssStart::nu",
            value: start.nu,
            allowed: "> 0",
        });
    }
    if opts.log_x == Some(true) {
        return Err(StatsError::BadParameter {
            name: "log_x",
            value: 1.0,
            allowed: "false for finite-size scaling (v₀ − v_c changes sign)",
        });
    }
    let log_y = opts.log_y.unwrap_or(false);
    // x' = (v − v_c) R^(1/ν), y' = y R^(sign·exponent/ν)
    let v_c_fixed = start.v_c;
    let res = if start.fit_v_c {
        let map = move |t: &[f64]| (1.0 / t[0], sign * t[1] / t[0], t[2]);
        collapse_general(
            curves,
            &map,
            &[start.nu, start.exponent, start.v_c],
            3,
            vec!["nu".into(), name.into(), "v_c".into()],
            false,
            log_y,
            opts,
        )?
    } else {
        let map = move |t: &[f64]| (1.0 / t[0], sign * t[1] / t[0], v_c_fixed);
        collapse_general(
            curves,
            &map,
            &[start.nu, start.exponent],
            2,
            vec!["nu".into(), name.into()],
            false,
            log_y,
            opts,
        )?
    };
    Ok(FssCollapse {
        nu: (res.exponents[0], res.errors[0]),
        exponent: (res.exponents[1], res.errors[1]),
        v_c: if start.fit_v_c {
            (res.exponents[2], res.errors[2])
        } else {
            (v_c_fixed, 0.0)
        },
        collapse: res,
    })
}

/// Collapse ⟨M_max/M_tot⟩(v₀, R) = R^(−β/ν) F₁((v₀ − v_c(∞)) R^(1/ν))
/// (docs/experiments.md B3): x' = (v₀ − v_c) R^(1/ν), y' = y R^(β/ν). Returns ν, β
/// (and v_c(∞) if fitted) with the collapse uncertainties of `opts.errors`.
pub fn collapse_order_parameter(
    curves: &[Curve],
    start: &FssStart,
    opts: &CollapseOptions,
) -> Result<FssCollapse, StatsError> {
    fss_collapse(curves, start, opts, 1.0, "beta")
}

/// Collapse ⟨m⟩(v₀, R) = R^(γ/ν) F₂((v₀ − v_c(∞)) R^(1/ν)) (docs/experiments.md B3):
/// x' = (v₀ − v_c) R^(1/ν), y' = y R^(−γ/ν). Returns ν, γ (and v_c(∞) if fitted).
pub fn collapse_mean_mass(
    curves: &[Curve],
    start: &FssStart,
    opts: &CollapseOptions,
) -> Result<FssCollapse, StatsError> {
    fss_collapse(curves, start, opts, -1.0, "gamma")
}
