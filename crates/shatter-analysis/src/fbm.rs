//! docs/experiments.md part D, the fiber bundle reference (docs/model.md §5), from the run
//! directories of `shatter fbm`:
//!
//! - **D1** ([`fbm_avalanches`]): the avalanche-size distribution P(Δ) of
//!   load-controlled runs, log-binned as a discrete density, and its exponent by
//!   the discrete Clauset–Shalizi–Newman MLE (x_min by KS distance, bootstrap
//!   percentile interval), over the whole loading and close to global failure.
//!   Exact ELS values: P(Δ) ∝ Δ^(−5/2) over the whole loading (Hemmer & Hansen,
//!   J. Appl. Mech. 59, 909 (1992)); P(Δ) ∝ Δ^(−3/2) for avalanches triggered
//!   close to the peak load σ_c (Pradhan, Hansen & Hemmer, PRL 95, 125501 (2005)).
//! - **D2** ([`fbm_damage`]): the damage D at the peak of σ(ε) of strain-controlled
//!   Weibull runs against the mean-field D = 1 − e^(−1/m) (docs/model.md §5).
//!
//! **Near failure** means: avalanches triggered at a load σ ≥ f σ_c, σ_c the
//! largest load of the run, with f = [`AvalancheOptions::near_failure`] (0.999 by
//! default). Why not 0.98: near the peak σ_c − σ ≈ ½|σ''(x_c)| (x_c − x)² and the
//! ELS branching ratio μ = x p(x)/(1 − P(x)) goes to 1 linearly in x_c − x, so an
//! avalanche triggered at σ is cut off at Δ* ≈ 2/(1 − μ)² ∝ 1/(σ_c − σ); the
//! window's distribution is Δ^(−3/2) below Δ*(f σ_c) and Δ^(−5/2) above. For
//! Weibull m = 3, f = 0.98 gives Δ* ≈ 16 (no visible 3/2 regime); f = 0.999 gives
//! Δ* ≈ 300 with about 10³ avalanches in the window at N = 10⁶.
//!
//! In every window the **last avalanche**, the one that breaks the whole bundle
//! (`intact` = 0), is left out: it is the global failure, not a sample of P(Δ).

use std::path::{Path, PathBuf};

use serde::Serialize;
use shatter_io::schema::{
    AvalancheRow, ConstitutiveRow, FbmSummary, Thresholds, read_rows_from, read_summary,
};
use shatter_stats::StatsError;
use shatter_stats::histogram::log_binned_density_discrete;
use shatter_stats::powerlaw::{
    BootstrapOptions, CiMethod, PowerLawFit, PowerLawOptions, XMin, bootstrap_discrete,
};

use crate::error::AnalysisError;
use crate::input::{discover, format_error};
use crate::plot::{Figure, Legend, Panel, Series, fit_label, short_number};

/// Exact ELS avalanche exponent over the whole quasi-static loading (D1).
pub const ELS_EXPONENT: f64 = 2.5;
/// Exact ELS exponent of the avalanches triggered close to σ_c (D1).
pub const ELS_NEAR_FAILURE_EXPONENT: f64 = 1.5;

/// A `shatter fbm` run directory, as its `summary.json` ([`FbmSummary`]) says.
#[derive(Debug, Clone, PartialEq)]
pub struct FbmRun {
    /// The run directory.
    pub dir: PathBuf,
    /// Where it came from (the run directory as given or found).
    pub source: String,
    /// Number of fibers N.
    pub fibers: u64,
    /// `els` or `lls`.
    pub sharing: String,
    /// `load` (avalanches.csv) or `strain` (constitutive.csv).
    pub loading: String,
    /// Seed of the run.
    pub seed: u64,
    /// Threshold distribution, `weibull` or `uniform`.
    pub distribution: String,
    /// Weibull shape m (`thresholds.shape`), for Weibull thresholds.
    pub shape: Option<f64>,
    /// Weibull scale λ (`thresholds.scale`), for Weibull thresholds.
    pub scale: Option<f64>,
    /// `damage_at_peak` of `summary.json`: the damage at the exact sample peak.
    pub damage_at_peak: Option<f64>,
    /// `sigma_c` of `summary.json`.
    pub sigma_c: Option<f64>,
}

impl FbmRun {
    /// Legend label: sharing rule and N (and m for Weibull thresholds).
    pub fn label(&self) -> String {
        let m = self.shape.map_or(String::new(), |m| format!(", m = {m}"));
        format!("{} N = {}{m}", self.sharing.to_uppercase(), self.fibers)
    }
}

/// One avalanche of `avalanches.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvalancheRecord {
    /// Position in the loading sequence.
    pub index: u64,
    /// Number of fibers broken, Δ ≥ 1.
    pub size: u64,
    /// External load per fiber σ that triggered it.
    pub load: f64,
    /// Intact fibers after it.
    pub intact: u64,
}

/// One point of σ(ε) of `constitutive.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstitutivePoint {
    /// Imposed strain ε.
    pub strain: f64,
    /// Stress σ per fiber of the initial bundle.
    pub stress: f64,
    /// Damage D = broken fibers / N.
    pub damage: f64,
}

/// Reads the `summary.json` of one `shatter fbm` run directory.
pub fn read_fbm_run(dir: &Path, source: &str) -> Result<FbmRun, AnalysisError> {
    let s: FbmSummary = read_summary(dir)?;
    let (distribution, shape, scale) = match s.thresholds {
        Thresholds::Weibull { scale, shape } => ("weibull", Some(shape), Some(scale)),
        Thresholds::Uniform { .. } => ("uniform", None, None),
    };
    Ok(FbmRun {
        dir: dir.to_path_buf(),
        source: source.to_string(),
        fibers: s.fibers,
        sharing: s.sharing.name().to_string(),
        loading: s.loading,
        seed: s.seed,
        distribution: distribution.to_string(),
        shape,
        scale,
        damage_at_peak: Some(s.damage_at_peak),
        sigma_c: Some(s.sigma_c),
    })
}

/// Every `shatter fbm` run under `inputs` (run directories or directories of
/// run directories), in input order.
pub fn load_fbm_runs(inputs: &[PathBuf]) -> Result<Vec<FbmRun>, AnalysisError> {
    let locations = discover(inputs)?;
    if locations.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "input",
            reason: format!("no finished run under {inputs:?}"),
        });
    }
    locations
        .iter()
        .map(|l| read_fbm_run(&l.dir, &l.source))
        .collect()
}

/// Reads `avalanches.csv`.
pub fn read_avalanches(path: &Path) -> Result<Vec<AvalancheRecord>, AnalysisError> {
    Ok(read_rows_from::<AvalancheRow>(path)?
        .into_iter()
        .map(|r| AvalancheRecord {
            index: r.index,
            size: r.size,
            load: r.load,
            intact: r.intact,
        })
        .collect())
}

/// Reads `constitutive.csv` (the sample's columns `strain`, `stress`, `damage`).
pub fn read_constitutive(path: &Path) -> Result<Vec<ConstitutivePoint>, AnalysisError> {
    Ok(read_rows_from::<ConstitutiveRow>(path)?
        .into_iter()
        .map(|r| ConstitutivePoint {
            strain: r.strain,
            stress: r.stress,
            damage: r.damage,
        })
        .collect())
}

// ---------------------------------------------------------------- D1

/// The part of the loading whose avalanches are counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    /// Every avalanche but the last.
    Whole,
    /// Those triggered at σ ≥ f σ_c, the last excepted.
    NearFailure,
}

impl Window {
    /// Name in the tables: `whole` or `near_failure`.
    pub fn name(self) -> &'static str {
        match self {
            Window::Whole => "whole",
            Window::NearFailure => "near_failure",
        }
    }
}

/// Settings of the exponent fit ([`avalanche_exponent`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentOptions {
    /// Smallest tail a candidate x_min may leave (CSN §3.3 scan).
    pub min_tail: usize,
    /// Bootstrap of the interval (CSN §3.4).
    pub bootstrap: BootstrapOptions,
}

impl Default for ExponentOptions {
    /// 200 replicas at 95 % (the interval ends to about ±0.1 σ), a fixed seed so
    /// that summaries are reproducible, and tails of at least 50 avalanches: the
    /// KS distance of smaller tails wins by chance.
    fn default() -> Self {
        ExponentOptions {
            min_tail: 50,
            bootstrap: BootstrapOptions {
                replicas: 200,
                confidence: 0.95,
                seed: 0x00fb_0d01,
            },
        }
    }
}

/// Name of the method of [`avalanche_exponent`], for tables and summaries.
pub const EXPONENT_METHOD: &str = "discrete power-law MLE, x_min by KS distance, bootstrap \
     percentile CI with x_min reselected per replica (Clauset, Shalizi & Newman 2009)";

/// The exponent α of P(Δ) ∝ Δ^(−α), Δ ≥ x_min, by the discrete MLE
/// ℓ(α) = −n ln ζ(α, x_min) − α Σ ln Δ_i (CSN eq. 3.5) with x_min minimising the KS
/// distance (CSN §3.3), and a bootstrap percentile interval (CSN §3.4).
pub fn avalanche_exponent(
    sizes: &[u64],
    options: &ExponentOptions,
) -> Result<PowerLawFit, StatsError> {
    let opts = PowerLawOptions {
        x_min: XMin::Scan,
        x_max: None,
        min_tail: options.min_tail,
    };
    bootstrap_discrete(sizes, &opts, &options.bootstrap)
}

/// Settings of D1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvalancheOptions {
    /// Logarithmic bins per decade of P(Δ).
    pub bins_per_decade: f64,
    /// f of the near-failure window σ ≥ f σ_c, in (0, 1) (see the module docs).
    pub near_failure: f64,
    /// The exponent fit.
    pub exponent: ExponentOptions,
}

impl Default for AvalancheOptions {
    fn default() -> Self {
        AvalancheOptions {
            bins_per_decade: 5.0,
            near_failure: 0.999,
            exponent: ExponentOptions::default(),
        }
    }
}

/// The sizes of the avalanches of `window`, and σ_c = the largest load.
/// The last avalanche (global failure) is never included.
pub fn window_sizes(
    avalanches: &[AvalancheRecord],
    window: Window,
    near_failure: f64,
) -> (Vec<u64>, f64) {
    let sigma_c = avalanches
        .iter()
        .map(|a| a.load)
        .fold(f64::NEG_INFINITY, f64::max);
    let before_failure = &avalanches[..avalanches.len().saturating_sub(1)];
    let from = match window {
        Window::Whole => f64::NEG_INFINITY,
        Window::NearFailure => near_failure * sigma_c,
    };
    let sizes = before_failure
        .iter()
        .filter(|a| a.load >= from)
        .map(|a| a.size)
        .collect();
    (sizes, sigma_c)
}

/// One logarithmic bin of P(Δ) of one run and window (D1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AvalancheBinRow {
    /// Run directory.
    pub source: String,
    /// `els` or `lls`.
    pub sharing: String,
    /// Number of fibers N.
    pub fibers: u64,
    /// `whole` or `near_failure`.
    pub window: String,
    /// Lower edge (smallest size in the bin − ½).
    pub size_lo: f64,
    /// Upper edge (largest size in the bin + ½).
    pub size_hi: f64,
    /// Geometric centre of the bin's sizes.
    pub size: f64,
    /// P(Δ): count / (n · number of sizes in the bin).
    pub density: f64,
    /// Its Poisson error √count / (n · width).
    pub density_err: f64,
    /// Avalanches in the bin.
    pub count: u64,
}

/// The exponent of one run and window (D1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AvalancheExponentRow {
    /// Run directory.
    pub source: String,
    /// `els` or `lls`.
    pub sharing: String,
    /// Number of fibers N.
    pub fibers: u64,
    /// `whole` or `near_failure`.
    pub window: String,
    /// Smallest trigger load counted (−∞ for the whole loading).
    pub load_from: f64,
    /// σ_c, the largest load of the run.
    pub sigma_c: f64,
    /// Avalanches in the window.
    pub avalanches: usize,
    /// Largest of them.
    pub largest: u64,
    /// MLE α̂.
    pub alpha: f64,
    /// Fisher-information standard error of α̂ at the chosen x_min.
    pub alpha_err: f64,
    /// Lower end of the bootstrap interval.
    pub ci_low: f64,
    /// Upper end.
    pub ci_high: f64,
    /// Its confidence level.
    pub ci_level: f64,
    /// Standard deviation of α̂ over the replicas.
    pub bootstrap_std: f64,
    /// Replicas requested.
    pub replicas: usize,
    /// Replicas that could not be fitted.
    pub replicas_failed: usize,
    /// x_min chosen by the KS distance.
    pub x_min: f64,
    /// Avalanches ≥ x_min.
    pub n_tail: usize,
    /// KS distance of the tail.
    pub ks: f64,
    /// The exact ELS value (5/2 whole, 3/2 near failure); NaN for LLS.
    pub exact: f64,
    /// How α was estimated.
    pub method: String,
}

/// D1 tables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AvalancheAnalysis {
    /// P(Δ) of every run and window.
    pub bins: Vec<AvalancheBinRow>,
    /// The exponents.
    pub exponents: Vec<AvalancheExponentRow>,
    /// Windows that could not be fitted, and why.
    pub notes: Vec<String>,
}

/// The exact exponent of a sharing rule and window, NaN where none is known.
pub fn exact_exponent(sharing: &str, window: Window) -> f64 {
    match (sharing, window) {
        ("els", Window::Whole) => ELS_EXPONENT,
        ("els", Window::NearFailure) => ELS_NEAR_FAILURE_EXPONENT,
        _ => f64::NAN,
    }
}

/// D1 over the load-controlled runs of `runs` (strain-controlled ones are skipped).
pub fn fbm_avalanches(
    runs: &[FbmRun],
    options: &AvalancheOptions,
) -> Result<AvalancheAnalysis, AnalysisError> {
    if !(options.near_failure > 0.0 && options.near_failure < 1.0) {
        return Err(AnalysisError::NoData {
            measurement: "D1 fbm avalanches",
            reason: format!(
                "near-failure fraction {} is not allowed: expected a number in (0, 1)",
                options.near_failure
            ),
        });
    }
    let mut out = AvalancheAnalysis::default();
    let load_runs: Vec<&FbmRun> = runs.iter().filter(|r| r.loading == "load").collect();
    if load_runs.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "D1 fbm avalanches",
            reason: "no load-controlled run (`shatter fbm --loading load`)".into(),
        });
    }
    for run in load_runs {
        let path = run.dir.join("avalanches.csv");
        let avalanches = read_avalanches(&path)?;
        if avalanches.len() < 2 {
            out.notes.push(format!(
                "{}: {} avalanche(s), nothing before failure",
                run.source,
                avalanches.len()
            ));
            continue;
        }
        for window in [Window::Whole, Window::NearFailure] {
            let (sizes, sigma_c) = window_sizes(&avalanches, window, options.near_failure);
            let what = format!("{} {}", run.source, window.name());
            if sizes.is_empty() {
                out.notes
                    .push(format!("{what}: no avalanche in the window"));
                continue;
            }
            let bins = log_binned_density_discrete(&sizes, options.bins_per_decade)
                .map_err(|e| AnalysisError::stats(format!("D1 P(Δ) of {what}"), e))?;
            out.bins.extend(bins.iter().map(|b| AvalancheBinRow {
                source: run.source.clone(),
                sharing: run.sharing.clone(),
                fibers: run.fibers,
                window: window.name().into(),
                size_lo: b.lo,
                size_hi: b.hi,
                size: b.centre,
                density: b.density,
                density_err: b.error,
                count: b.count,
            }));
            let fit = match avalanche_exponent(&sizes, &options.exponent) {
                Ok(fit) => fit,
                Err(e) => {
                    out.notes.push(format!("{what}: no exponent ({e})"));
                    continue;
                }
            };
            let (bootstrap_std, replicas, replicas_failed) = match fit.ci_method {
                CiMethod::Bootstrap {
                    replicas,
                    failed,
                    alpha_std,
                    ..
                } => (alpha_std, replicas, failed),
                CiMethod::Normal => (f64::NAN, 0, 0),
            };
            out.exponents.push(AvalancheExponentRow {
                source: run.source.clone(),
                sharing: run.sharing.clone(),
                fibers: run.fibers,
                window: window.name().into(),
                load_from: match window {
                    Window::Whole => f64::NEG_INFINITY,
                    Window::NearFailure => options.near_failure * sigma_c,
                },
                sigma_c,
                avalanches: sizes.len(),
                largest: sizes.iter().copied().max().unwrap_or(0),
                alpha: fit.alpha,
                alpha_err: fit.alpha_err,
                ci_low: fit.ci.0,
                ci_high: fit.ci.1,
                ci_level: fit.ci_level,
                bootstrap_std,
                replicas,
                replicas_failed,
                x_min: fit.x_min,
                n_tail: fit.n_tail,
                ks: fit.ks,
                exact: exact_exponent(&run.sharing, window),
                method: EXPONENT_METHOD.into(),
            });
        }
    }
    Ok(out)
}

/// P(Δ) on log–log axes, the whole loading (left) and near failure (right), one
/// series per run, with the reference lines Δ^(−5/2) and Δ^(−3/2) through the
/// first bin of the first ELS run (or of the first run).
pub fn plot_fbm_avalanches(analysis: &AvalancheAnalysis, near_failure: f64) -> Figure {
    let mut panels = Vec::new();
    for (window, title) in [
        (
            Window::Whole,
            "D1 avalanche sizes, whole loading".to_string(),
        ),
        (
            Window::NearFailure,
            format!("D1 avalanche sizes, load >= {near_failure} sigma_c"),
        ),
    ] {
        let rows: Vec<&AvalancheBinRow> = analysis
            .bins
            .iter()
            .filter(|b| b.window == window.name() && b.density > 0.0)
            .collect();
        let mut panel = Panel {
            title,
            x_label: "avalanche size Delta".into(),
            y_label: "P(Delta)".into(),
            x_log: true,
            y_log: true,
            legend: Legend::UpperRight,
            ..Panel::default()
        };
        let mut sources: Vec<&str> = Vec::new();
        for b in &rows {
            if !sources.contains(&b.source.as_str()) {
                sources.push(&b.source);
            }
        }
        for source in &sources {
            let own: Vec<&&AvalancheBinRow> = rows.iter().filter(|b| b.source == *source).collect();
            let fit = analysis
                .exponents
                .iter()
                .find(|e| e.source == *source && e.window == window.name());
            let label = format!(
                "{} N = {}{}",
                own[0].sharing.to_uppercase(),
                own[0].fibers,
                fit.map_or(String::new(), |f| {
                    let ci = if f.ci_low.is_finite() && f.ci_high.is_finite() {
                        format!(
                            ", {:.0} % CI [{}, {}]",
                            100.0 * f.ci_level,
                            short_number(f.ci_low),
                            short_number(f.ci_high)
                        )
                    } else {
                        String::new()
                    };
                    format!(": {}{ci}", fit_label("alpha", f.alpha, f.alpha_err))
                })
            );
            panel.series.push(Series::points(
                label,
                own.iter().map(|b| (b.size, b.density)).collect(),
                own.iter().map(|b| b.density_err).collect(),
            ));
        }
        let anchor = rows
            .iter()
            .find(|b| b.sharing == "els")
            .or_else(|| rows.first());
        if let Some(a) = anchor {
            let top = rows
                .iter()
                .filter(|b| b.source == a.source)
                .map(|b| b.size)
                .fold(a.size, f64::max);
            for (exponent, label, color) in [
                (ELS_EXPONENT, "Delta^(-5/2)", (0, 0, 0)),
                (ELS_NEAR_FAILURE_EXPONENT, "Delta^(-3/2)", (120, 120, 120)),
            ] {
                let mut line = Series::curve(
                    label,
                    vec![
                        (a.size, a.density),
                        (top, a.density * (top / a.size).powf(-exponent)),
                    ],
                );
                line.color = Some(color);
                panel.series.push(line);
            }
        }
        panels.push(panel);
    }
    Figure { panels }
}

// ---------------------------------------------------------------- D2

/// Mean-field damage at the peak of σ(ε) for Weibull thresholds of shape m:
/// D = P(ε_c) = 1 − e^(−1/m), since ε_c = λ m^(−1/m) (docs/model.md §5).
#[inline]
pub fn weibull_damage_at_peak(shape: f64) -> f64 {
    -(-1.0 / shape).exp_m1()
}

/// The peak of a sampled σ(ε): the vertex of the parabola through the largest
/// stress and its two neighbours, and D interpolated linearly there. Returns
/// (ε_c, σ_c, D_c); `None` for an empty table.
pub fn grid_peak(curve: &[ConstitutivePoint]) -> Option<(f64, f64, f64)> {
    let k = (0..curve.len()).max_by(|&a, &b| curve[a].stress.total_cmp(&curve[b].stress))?;
    let p = curve[k];
    if k == 0 || k + 1 == curve.len() {
        return Some((p.strain, p.stress, p.damage));
    }
    let (a, c) = (curve[k - 1], curve[k + 1]);
    // Lagrange parabola through (x_a, y_a), (x_k, y_k), (x_c, y_c): its vertex.
    let (x0, x1, x2) = (a.strain, p.strain, c.strain);
    let (y0, y1, y2) = (a.stress, p.stress, c.stress);
    let num = (x1 - x0).powi(2) * (y1 - y2) - (x1 - x2).powi(2) * (y1 - y0);
    let den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0);
    if den == 0.0 {
        return Some((p.strain, p.stress, p.damage));
    }
    let x = (x1 - 0.5 * num / den).clamp(x0, x2);
    let y = y0 * (x - x1) * (x - x2) / ((x0 - x1) * (x0 - x2))
        + y1 * (x - x0) * (x - x2) / ((x1 - x0) * (x1 - x2))
        + y2 * (x - x0) * (x - x1) / ((x2 - x0) * (x2 - x1));
    let (lo, hi) = if x <= x1 { (a, p) } else { (p, c) };
    let t = if hi.strain > lo.strain {
        (x - lo.strain) / (hi.strain - lo.strain)
    } else {
        0.0
    };
    Some((x, y, lo.damage + t * (hi.damage - lo.damage)))
}

/// D at the peak of σ(ε) of one strain-controlled Weibull run (D2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamageAtPeakRow {
    /// Run directory.
    pub source: String,
    /// Number of fibers N.
    pub fibers: u64,
    /// Weibull shape m.
    pub shape: f64,
    /// Weibull scale λ.
    pub scale: f64,
    /// D at the peak: `damage_at_peak` of summary.json (the exact sample peak),
    /// else `damage_grid`.
    pub damage: f64,
    /// `summary` or `constitutive` (which `damage` is).
    pub damage_from: String,
    /// D at the peak of the tabulated σ(ε) (parabolic vertex, see [`grid_peak`]).
    pub damage_grid: f64,
    /// Strain of that peak.
    pub strain_grid: f64,
    /// 1 − e^(−1/m).
    pub damage_mean_field: f64,
    /// (D − (1 − e^(−1/m))) / (1 − e^(−1/m)).
    pub relative_error: f64,
}

/// D2 over the strain-controlled Weibull runs of `runs`, sorted by m.
pub fn fbm_damage(runs: &[FbmRun]) -> Result<Vec<DamageAtPeakRow>, AnalysisError> {
    let mut rows = Vec::new();
    for run in runs.iter().filter(|r| r.loading == "strain") {
        let Some(shape) = run.shape else {
            continue;
        };
        let path = run.dir.join("constitutive.csv");
        let curve = read_constitutive(&path)?;
        let (strain_grid, _, damage_grid) =
            grid_peak(&curve).ok_or_else(|| format_error(&path, "no rows"))?;
        let (damage, damage_from) = match run.damage_at_peak {
            Some(d) => (d, "summary"),
            None => (damage_grid, "constitutive"),
        };
        let predicted = weibull_damage_at_peak(shape);
        rows.push(DamageAtPeakRow {
            source: run.source.clone(),
            fibers: run.fibers,
            shape,
            scale: run.scale.unwrap_or(f64::NAN),
            damage,
            damage_from: damage_from.into(),
            damage_grid,
            strain_grid,
            damage_mean_field: predicted,
            relative_error: (damage - predicted) / predicted,
        });
    }
    if rows.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "D2 fbm damage",
            reason: "no strain-controlled Weibull run (`shatter fbm --loading strain`)".into(),
        });
    }
    rows.sort_by(|a, b| a.shape.total_cmp(&b.shape));
    Ok(rows)
}

/// D(m) of the runs (points) against 1 − e^(−1/m) (line), logarithmic m axis.
pub fn plot_fbm_damage(rows: &[DamageAtPeakRow]) -> Figure {
    let lo = rows.iter().map(|r| r.shape).fold(f64::INFINITY, f64::min) / 1.2;
    let hi = rows
        .iter()
        .map(|r| r.shape)
        .fold(f64::NEG_INFINITY, f64::max)
        * 1.2;
    let steps = 100;
    let line: Vec<(f64, f64)> = (0..=steps)
        .map(|i| {
            let m = lo * (hi / lo).powf(i as f64 / steps as f64);
            (m, weibull_damage_at_peak(m))
        })
        .collect();
    Figure::single(Panel {
        title: "D2 damage at the peak of sigma(epsilon)".into(),
        x_label: "Weibull shape m".into(),
        y_label: "D at the peak".into(),
        x_log: true,
        y_log: false,
        legend: Legend::UpperRight,
        series: vec![
            Series::points(
                "ELS runs",
                rows.iter().map(|r| (r.shape, r.damage)).collect(),
                Vec::new(),
            ),
            Series::curve("1 - exp(-1/m)", line),
        ],
    })
}
