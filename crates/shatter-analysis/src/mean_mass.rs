//! docs/experiments.md B2: the average fragment mass ⟨m⟩ = ⟨M₂/M₁⟩ versus v₀, and the
//! finite-size critical velocity v_c(R) at its maximum.

use serde::Serialize;
use shatter_stats::rng::{replica_stream, uniform_index};

use crate::input::{Fragment, Run};
use crate::order_parameter::radius_label;
use crate::plot::{Figure, Panel, Series};
use crate::points::{MeanSe, Point, by_radius, group_points, same_value};

/// M₂/M₁ of one run, with the moments M_k = Σ_i m_i^k − M_max^k of its
/// fragment masses, the largest fragment excluded (B2).
///
/// A run with a single fragment has M₁ = M₂ = 0; its ratio is taken as 0, the
/// limit of ever smaller chips, so that intact samples pull ⟨m⟩ down rather than
/// being dropped.
pub fn moment_ratio(masses: &[f64]) -> f64 {
    let Some(largest) = masses.iter().copied().reduce(f64::max) else {
        return 0.0;
    };
    // Summing without the largest (rather than subtracting it) avoids cancellation.
    let mut skipped = false;
    let (mut m1, mut m2) = (0.0, 0.0);
    for &m in masses {
        if !skipped && m == largest {
            skipped = true;
            continue;
        }
        m1 += m;
        m2 += m * m;
    }
    if m1 > 0.0 { m2 / m1 } else { 0.0 }
}

/// [`moment_ratio`] of a run's fragments.
pub fn run_mean_mass(fragments: &[Fragment]) -> f64 {
    let masses: Vec<f64> = fragments.iter().map(|f| f.mass).collect();
    moment_ratio(&masses)
}

/// One point (R, v₀) of B2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeanMassRow {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// Number of runs averaged.
    pub runs: usize,
    /// ⟨m⟩ = ⟨M₂/M₁⟩ over the runs (kg).
    pub mean_mass: f64,
    /// Its standard error (kg).
    pub mean_mass_err: f64,
    /// ⟨M₂/(M₁ M_tot)⟩: the same in units of the sample mass.
    pub mean_mass_over_m_tot: f64,
    /// Its standard error.
    pub mean_mass_over_m_tot_err: f64,
}

/// B2 rows, sorted by R then v₀.
pub fn mean_mass(runs: &[Run]) -> Vec<MeanMassRow> {
    group_points(runs)
        .into_iter()
        .map(|p| {
            let m: Vec<f64> = p.runs.iter().map(|&i| runs[i].mean_mass()).collect();
            let rel: Vec<f64> = p
                .runs
                .iter()
                .zip(&m)
                .map(|(&i, m)| m / runs[i].summary.total_mass)
                .collect();
            let (m, rel) = (MeanSe::of(&m), MeanSe::of(&rel));
            MeanMassRow {
                source: p.source,
                radius: p.radius,
                velocity: p.velocity,
                runs: m.n,
                mean_mass: m.mean,
                mean_mass_err: m.se,
                mean_mass_over_m_tot: rel.mean,
                mean_mass_over_m_tot_err: rel.se,
            }
        })
        .collect()
}

/// Abscissa of the vertex of the parabola through three points with distinct
/// x, or `None` if the parabola does not open downwards (no maximum).
///
/// With the divided differences d₀₁ = (y₁−y₀)/(x₁−x₀), d₁₂ = (y₂−y₁)/(x₂−x₁),
/// y = a x² + b x + c has a = (d₁₂ − d₀₁)/(x₂ − x₀), b = d₀₁ − a (x₀ + x₁), and the
/// vertex is at −b/(2a).
pub fn parabola_vertex(x: [f64; 3], y: [f64; 3]) -> Option<f64> {
    let d01 = (y[1] - y[0]) / (x[1] - x[0]);
    let d12 = (y[2] - y[1]) / (x[2] - x[1]);
    let a = (d12 - d01) / (x[2] - x[0]);
    // NaN (coincident x) or a ≥ 0: no maximum
    if a.is_nan() || a >= 0.0 {
        return None;
    }
    let b = d01 - a * (x[0] + x[1]);
    Some(-b / (2.0 * a))
}

/// Interpolated position of the maximum of y(x) sampled at ascending x: the
/// vertex of the parabola through the largest sample and its two neighbours,
/// kept within their span. Returns (position, bracketed): `bracketed` is false
/// when the largest sample is the first or the last (the maximum may lie
/// outside the sampled range; the position is then the end sample) or when the
/// three points have no maximum.
pub fn peak_position(x: &[f64], y: &[f64]) -> (f64, bool) {
    let n = x.len().min(y.len());
    let Some(k) = (0..n).max_by(|&a, &b| y[a].total_cmp(&y[b])) else {
        return (f64::NAN, false);
    };
    if k == 0 || k + 1 == n {
        return (x[k], false);
    }
    match parabola_vertex([x[k - 1], x[k], x[k + 1]], [y[k - 1], y[k], y[k + 1]]) {
        Some(v) => (v.clamp(x[k - 1], x[k + 1]), true),
        None => (x[k], false),
    }
}

/// Spacing of an ascending grid `x` at the maximum of `y`: the mean of the
/// gaps on both sides of the largest sample (the one gap at an end).
pub fn grid_step(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    let Some(k) = (0..n).max_by(|&a, &b| y[a].total_cmp(&y[b])) else {
        return f64::NAN;
    };
    let left = (k > 0).then(|| x[k] - x[k - 1]);
    let right = (k + 1 < n).then(|| x[k + 1] - x[k]);
    match (left, right) {
        (Some(l), Some(r)) => 0.5 * (l + r),
        (Some(g), None) | (None, Some(g)) => g,
        (None, None) => f64::NAN,
    }
}

/// Settings of the bootstrap over seeds of [`critical_velocities`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bootstrap {
    /// Number of resampled replicas.
    pub replicas: usize,
    /// Seed of the replicas' random streams.
    pub seed: u64,
}

impl Default for Bootstrap {
    /// 1000 replicas: the error of a standard deviation from B replicas is about
    /// 1/√(2B), 2 % here.
    fn default() -> Self {
        Bootstrap {
            replicas: 1000,
            seed: 0x005e_edb2,
        }
    }
}

/// The finite-size critical velocity of one radius (B2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriticalVelocity {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// v_c(R): interpolated position of the maximum of ⟨m⟩(v₀) (m/s).
    pub vc: f64,
    /// Its uncertainty (m/s): the bootstrap spread and the grid resolution in
    /// quadrature, √(vc_err_bootstrap² + (grid_step/2)²).
    pub vc_err: f64,
    /// Standard deviation of v_c over bootstrap replicas that resample the runs
    /// (seeds) of each point with replacement (m/s).
    pub vc_err_bootstrap: f64,
    /// Spacing of the velocity grid around the maximum: the mean of the two
    /// gaps next to the largest sample (m/s). The interpolated maximum of a
    /// curve that is not a parabola can be off by up to about half of it.
    pub grid_step: f64,
    /// The largest ⟨m⟩ of the sampled points (kg).
    pub peak_mean_mass: f64,
    /// Whether the maximum lies inside the sampled v₀ range (see [`peak_position`]).
    pub bracketed: bool,
    /// Number of v₀ sampled at this radius.
    pub velocities: usize,
}

/// The standard deviation of the peak position ([`peak_position`]) of the
/// means of `samples` (one set of per-run values per abscissa `x`) over
/// bootstrap replicas that resample each set with replacement.
pub fn peak_bootstrap_spread(x: &[f64], samples: &[Vec<f64>], bootstrap: Bootstrap) -> f64 {
    let replicas: Vec<f64> = (0..bootstrap.replicas)
        .map(|b| {
            let mut rng = replica_stream(bootstrap.seed, b as u64);
            let resampled: Vec<f64> = samples
                .iter()
                .map(|s| {
                    (0..s.len())
                        .map(|_| s[uniform_index(&mut rng, s.len())])
                        .sum::<f64>()
                        / s.len() as f64
                })
                .collect();
            peak_position(x, &resampled).0
        })
        .collect();
    let spread = MeanSe::of(&replicas);
    // s.e. × √n is the standard deviation of the replicas
    spread.se * (spread.n as f64).sqrt()
}

/// v_c(R) for every radius with at least three velocities: the interpolated
/// maximum of ⟨m⟩(v₀) ([`peak_position`]), with a bootstrap error over seeds.
pub fn critical_velocities(runs: &[Run], bootstrap: Bootstrap) -> Vec<CriticalVelocity> {
    let points = group_points(runs);
    let per_run: Vec<Vec<f64>> = points
        .iter()
        .map(|p: &Point| p.runs.iter().map(|&i| runs[i].mean_mass()).collect())
        .collect();
    let mut out = Vec::new();
    for (radius, range) in by_radius(&points, |p| p.radius) {
        if range.len() < 3 {
            continue;
        }
        let v: Vec<f64> = points[range.clone()].iter().map(|p| p.velocity).collect();
        let samples = &per_run[range.clone()];
        let means: Vec<f64> = samples.iter().map(|s| MeanSe::of(s).mean).collect();
        let (vc, bracketed) = peak_position(&v, &means);
        let mut sources: Vec<&str> = Vec::new();
        for p in &points[range] {
            for s in p.source.split(';') {
                if !sources.contains(&s) {
                    sources.push(s);
                }
            }
        }
        let boot = peak_bootstrap_spread(&v, samples, bootstrap);
        let step = grid_step(&v, &means);
        out.push(CriticalVelocity {
            source: sources.join(";"),
            radius,
            vc,
            vc_err: boot.hypot(0.5 * step),
            vc_err_bootstrap: boot,
            grid_step: step,
            peak_mean_mass: means.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            bracketed,
            velocities: v.len(),
        });
    }
    out
}

/// v_c of radius `radius` among `vcs`, if found.
pub fn vc_of(vcs: &[CriticalVelocity], radius: f64) -> Option<f64> {
    vcs.iter()
        .find(|c| same_value(c.radius, radius))
        .map(|c| c.vc)
}

/// ⟨m⟩(v₀) per R on log–log axes, with the interpolated v_c(R) marked.
pub fn plot_mean_mass(rows: &[MeanMassRow], vcs: &[CriticalVelocity]) -> Figure {
    let mut panel = Panel {
        title: "B2 average fragment mass".into(),
        x_label: "v0 (m/s)".into(),
        y_label: "<m> = <M2/M1> (kg)".into(),
        x_log: true,
        y_log: true,
        ..Panel::default()
    };
    for (r, range) in by_radius(rows, |row| row.radius) {
        let rows = &rows[range];
        panel.series.push(Series::line_points(
            radius_label(r),
            rows.iter()
                .map(|row| (row.velocity, row.mean_mass))
                .collect(),
            rows.iter().map(|row| row.mean_mass_err).collect(),
        ));
    }
    if !vcs.is_empty() {
        let mut marks = Series::points(
            "v_c(R) (interpolated)",
            vcs.iter().map(|c| (c.vc, c.peak_mean_mass)).collect(),
            Vec::new(),
        );
        marks.color = Some((0, 0, 0));
        panel.series.push(marks);
    }
    Figure::single(panel)
}
