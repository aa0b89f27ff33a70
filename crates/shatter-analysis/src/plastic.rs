//! docs/experiments.md part C: plastic fragmentation. The impact runs of the
//! breaking presets (`breaking.preset`, docs/model.md §4), grouped by (preset,
//! R, v₀) and averaged over seeds:
//!
//! - C1: ⟨M_max/M_tot⟩ and ⟨M_2nd/M_tot⟩ against v₀ (and v₀/v_c), with v_c
//!   of each preset where ⟨M_2nd/M_tot⟩ peaks (the vertex of the parabola
//!   through the largest mean and its neighbours, with a bootstrap error over
//!   seeds and half the grid step in quadrature, as B2 finds v_c from ⟨m⟩); the
//!   permanent deformation (flattening) beside them.
//! - C2: the fragment mass distribution p(m), log-binned, and its exponent τ
//!   (p ∝ m^(−τ)) by the continuous maximum-likelihood fit of Clauset, Shalizi
//!   & Newman (SIAM Rev. 51, 661, 2009) with x_min scanned and a bootstrap
//!   interval. The largest fragment of each run (the residue) is left out, as
//!   in ⟨m⟩ (B2).
//! - C3: the distribution of the splash angle Φ between each fragment's
//!   velocity and the impact direction (`fragments.csv`, `splash_angle_deg`),
//!   by number and weighted by mass, in bins of 10°.

use std::path::PathBuf;

use serde::Serialize;
use shatter_io::column;
use shatter_io::schema::{FragmentRow, ImpactSummary, Row, Summary, SummaryHead, parse_summary};
use shatter_stats::histogram::{linear_binned_density, log_binned_density};
use shatter_stats::powerlaw::{BootstrapOptions, CiMethod, PowerLawOptions, bootstrap_continuous};

use crate::error::AnalysisError;
use crate::input::{discover, format_error, parse_params, read_columns, read_text};
use crate::mean_mass::{Bootstrap, grid_step, peak_bootstrap_spread, peak_position};
use crate::plot::{Figure, Legend, Panel, Series, short_number, value_error};
use crate::points::{MeanSe, same_value};

/// The preset of runs whose config has none (or names none).
pub const NO_PRESET: &str = "none";

/// One fragment of a run's final state, as part C uses it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlasticFragment {
    /// Mass (kg).
    pub mass: f64,
    /// Splash angle Φ (degrees), NaN for a fragment at rest.
    pub splash_angle_deg: f64,
}

/// One impact run, as part C sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlasticRun {
    /// Its run directory.
    pub dir: PathBuf,
    /// `breaking.preset` of its config ([`NO_PRESET`] if none).
    pub preset: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    pub seed: u64,
    pub m_max_over_m_tot: f64,
    pub m_second_over_m_tot: f64,
    /// 1 − H/H₀ of the largest fragment (summary `flattening`; NaN if absent).
    pub flattening: f64,
    /// Beams created by healing (0 if the summary does not say).
    pub healed_beams: f64,
    /// Fragments, most massive first.
    pub fragments: Vec<PlasticFragment>,
}

/// Reads the impact runs of `inputs` (run or campaign directories) with
/// their fragments; runs of other experiments are left out.
pub fn load_plastic_runs(inputs: &[PathBuf]) -> Result<Vec<PlasticRun>, AnalysisError> {
    let mut runs = Vec::new();
    for location in discover(inputs)? {
        let dir = location.dir;
        let summary_path = dir.join("summary.json");
        let text = read_text(&summary_path)?;
        let head = SummaryHead::parse(&text, &summary_path)?;
        if head.experiment.as_deref() != Some(ImpactSummary::EXPERIMENT) {
            continue;
        }
        let summary: ImpactSummary = parse_summary(&text, &summary_path)?;
        let config_path = dir.join("config.toml");
        let text = read_text(&config_path)?;
        let params = parse_params(&text, &config_path)?;
        let config: toml::Table =
            toml::from_str(&text).map_err(|e| format_error(&config_path, e.to_string()))?;
        let preset = config
            .get("breaking")
            .and_then(|b| b.get("preset"))
            .and_then(toml::Value::as_str)
            .unwrap_or(NO_PRESET)
            .to_string();
        let fragments_path = dir.join(FragmentRow::FILE);
        let columns = read_columns(
            &fragments_path,
            &[
                column!(FragmentRow, "mass"),
                column!(FragmentRow, "splash_angle_deg"),
            ],
        )?;
        let mut fragments: Vec<PlasticFragment> = columns[0]
            .iter()
            .zip(&columns[1])
            .map(|(&mass, &splash_angle_deg)| PlasticFragment {
                mass,
                splash_angle_deg,
            })
            .collect();
        fragments.sort_by(|a, b| b.mass.total_cmp(&a.mass));
        runs.push(PlasticRun {
            preset,
            radius: params.radius,
            velocity: params.velocity,
            seed: summary.provenance.seed,
            m_max_over_m_tot: summary.m_max_over_m_tot,
            m_second_over_m_tot: summary.m_second_over_m_tot,
            flattening: summary.flattening.unwrap_or(f64::NAN),
            healed_beams: summary.healed_beams.map_or(0.0, |n| n as f64),
            fragments,
            dir,
        });
    }
    if runs.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "part C plastic fragmentation",
            reason: "no impact run (summary.json with experiment = impact) in the inputs".into(),
        });
    }
    Ok(runs)
}

/// The runs of one (preset, R, v₀).
#[derive(Debug, Clone, PartialEq)]
pub struct PlasticPoint {
    pub preset: String,
    pub radius: f64,
    pub velocity: f64,
    /// Indices into the runs.
    pub runs: Vec<usize>,
}

/// Groups runs by (preset, R, v₀), sorted by preset, R, v₀.
pub fn group_plastic(runs: &[PlasticRun]) -> Vec<PlasticPoint> {
    let mut points: Vec<PlasticPoint> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        match points.iter_mut().find(|p| {
            p.preset == r.preset
                && same_value(p.radius, r.radius)
                && same_value(p.velocity, r.velocity)
        }) {
            Some(p) => p.runs.push(i),
            None => points.push(PlasticPoint {
                preset: r.preset.clone(),
                radius: r.radius,
                velocity: r.velocity,
                runs: vec![i],
            }),
        }
    }
    points.sort_by(|a, b| {
        a.preset
            .cmp(&b.preset)
            .then(a.radius.total_cmp(&b.radius))
            .then(a.velocity.total_cmp(&b.velocity))
    });
    points
}

/// The index ranges of consecutive entries of `items` (sorted by preset
/// and R) with the same (preset, R).
fn preset_radius_groups<T>(
    items: &[T],
    key: impl Fn(&T) -> (&str, f64),
) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < items.len() {
        let (preset, radius) = key(&items[start]);
        let len = items[start..]
            .iter()
            .take_while(|x| {
                let (p, r) = key(x);
                p == preset && same_value(r, radius)
            })
            .count();
        out.push(start..start + len);
        start += len;
    }
    out
}

/// The panel of `panels` titled `title`, appended by `make` if there is none.
fn panel_titled<'p>(
    panels: &'p mut Vec<Panel>,
    title: &str,
    make: impl FnOnce() -> Panel,
) -> &'p mut Panel {
    let k = match panels.iter().position(|p| p.title == title) {
        Some(k) => k,
        None => {
            panels.push(Panel {
                title: title.to_string(),
                ..make()
            });
            panels.len() - 1
        }
    };
    &mut panels[k]
}

/// C1: one (preset, R, v₀).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlasticOrderRow {
    pub preset: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// v₀/v_c with the preset's v_c (NaN where it has none).
    pub velocity_over_vc: f64,
    pub runs: usize,
    pub m_max_over_m_tot: f64,
    pub m_max_over_m_tot_err: f64,
    pub m_second_over_m_tot: f64,
    pub m_second_over_m_tot_err: f64,
    /// ⟨1 − H/H₀⟩ of the largest fragment (permanent deformation).
    pub flattening: f64,
    pub flattening_err: f64,
    /// ⟨healed beams⟩ per run.
    pub healed_beams: f64,
}

/// C1: v_c of one (preset, R), where ⟨M_2nd/M_tot⟩ peaks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlasticVcRow {
    pub preset: String,
    pub radius: f64,
    /// Interpolated position of the maximum of ⟨M_2nd/M_tot⟩(v₀) (m/s).
    pub vc: f64,
    /// √(vc_err_bootstrap² + (grid_step/2)²) (m/s).
    pub vc_err: f64,
    /// Standard deviation of v_c over bootstrap replicas of the seeds (m/s).
    pub vc_err_bootstrap: f64,
    /// Mean spacing of the v₀ grid at the maximum (m/s).
    pub grid_step: f64,
    /// The largest ⟨M_2nd/M_tot⟩ sampled.
    pub peak_m_second_over_m_tot: f64,
    /// Whether the maximum lies inside the sampled v₀ range.
    pub bracketed: bool,
    pub velocities: usize,
}

/// C1 tables.
#[derive(Debug, Clone, PartialEq)]
pub struct PlasticOrder {
    pub rows: Vec<PlasticOrderRow>,
    pub vcs: Vec<PlasticVcRow>,
}

fn mean_se_of(runs: &[PlasticRun], ids: &[usize], f: impl Fn(&PlasticRun) -> f64) -> MeanSe {
    let values: Vec<f64> = ids
        .iter()
        .map(|&i| f(&runs[i]))
        .filter(|v| v.is_finite())
        .collect();
    MeanSe::of(&values)
}

/// C1 over `runs`: the rows per (preset, R, v₀) and v_c per (preset, R) with
/// at least three velocities.
pub fn plastic_order(runs: &[PlasticRun], bootstrap: Bootstrap) -> PlasticOrder {
    let points = group_plastic(runs);
    let mut vcs = Vec::new();
    for range in preset_radius_groups(&points, |p| (p.preset.as_str(), p.radius)) {
        let group = &points[range];
        if group.len() >= 3 {
            let v: Vec<f64> = group.iter().map(|p| p.velocity).collect();
            let samples: Vec<Vec<f64>> = group
                .iter()
                .map(|p| {
                    p.runs
                        .iter()
                        .map(|&i| runs[i].m_second_over_m_tot)
                        .collect()
                })
                .collect();
            let means: Vec<f64> = samples.iter().map(|s| MeanSe::of(s).mean).collect();
            let (vc, bracketed) = peak_position(&v, &means);
            let boot = peak_bootstrap_spread(&v, &samples, bootstrap);
            let step = grid_step(&v, &means);
            vcs.push(PlasticVcRow {
                preset: group[0].preset.clone(),
                radius: group[0].radius,
                vc,
                vc_err: boot.hypot(0.5 * step),
                vc_err_bootstrap: boot,
                grid_step: step,
                peak_m_second_over_m_tot: means.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                bracketed,
                velocities: v.len(),
            });
        }
    }
    let rows = points
        .iter()
        .map(|p| {
            let vc = vcs
                .iter()
                .find(|c| c.preset == p.preset && same_value(c.radius, p.radius))
                .map_or(f64::NAN, |c| c.vc);
            let m_max = mean_se_of(runs, &p.runs, |r| r.m_max_over_m_tot);
            let m_second = mean_se_of(runs, &p.runs, |r| r.m_second_over_m_tot);
            let flattening = mean_se_of(runs, &p.runs, |r| r.flattening);
            PlasticOrderRow {
                preset: p.preset.clone(),
                radius: p.radius,
                velocity: p.velocity,
                velocity_over_vc: p.velocity / vc,
                runs: p.runs.len(),
                m_max_over_m_tot: m_max.mean,
                m_max_over_m_tot_err: m_max.se,
                m_second_over_m_tot: m_second.mean,
                m_second_over_m_tot_err: m_second.se,
                flattening: flattening.mean,
                flattening_err: flattening.se,
                healed_beams: mean_se_of(runs, &p.runs, |r| r.healed_beams).mean,
            }
        })
        .collect();
    PlasticOrder { rows, vcs }
}

fn point_label(preset: &str, radius: f64, velocity: f64, radii: usize) -> String {
    if radii > 1 {
        format!(
            "{preset}, R = {} mm, v0 = {}",
            short_number(radius * 1e3),
            short_number(velocity)
        )
    } else {
        format!("{preset}, v0 = {} m/s", short_number(velocity))
    }
}

fn distinct_radii(runs: &[PlasticRun]) -> usize {
    let mut radii: Vec<f64> = Vec::new();
    for r in runs {
        if !radii.iter().any(|&x| same_value(x, r.radius)) {
            radii.push(r.radius);
        }
    }
    radii.len()
}

/// C1 plot: ⟨M_max/M_tot⟩, ⟨M_2nd/M_tot⟩ and the flattening against v₀/v_c
/// (against v₀ when a preset has no v_c), one curve per (preset, R).
pub fn plot_plastic_order(order: &PlasticOrder) -> Figure {
    let scaled = order.rows.iter().all(|r| r.velocity_over_vc.is_finite());
    let x_label = if scaled { "v0 / v_c" } else { "v0 (m/s)" };
    let panel = |title: &str, y: &str, legend| Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y.into(),
        legend,
        ..Panel::default()
    };
    let mut max = panel("C1 largest fragment", "<M_max/M_tot>", Legend::LowerLeft);
    let mut second = panel(
        "C1 second largest fragment",
        "<M_2nd/M_tot>",
        Legend::UpperLeft,
    );
    let mut flat = panel("C1 permanent deformation", "<1 - H/H0>", Legend::UpperLeft);
    let rows = &order.rows;
    for range in preset_radius_groups(rows, |r| (r.preset.as_str(), r.radius)) {
        let group = &rows[range];
        let x = |r: &PlasticOrderRow| {
            if scaled {
                r.velocity_over_vc
            } else {
                r.velocity
            }
        };
        let vc = order
            .vcs
            .iter()
            .find(|c| c.preset == group[0].preset && same_value(c.radius, group[0].radius));
        let label = match vc {
            Some(c) => format!(
                "{}, R = {} mm, v_c = {} m/s",
                group[0].preset,
                short_number(group[0].radius * 1e3),
                value_error(c.vc, c.vc_err)
            ),
            None => format!(
                "{}, R = {} mm, v_c not determined",
                group[0].preset,
                short_number(group[0].radius * 1e3)
            ),
        };
        let series = |f: &dyn Fn(&PlasticOrderRow) -> (f64, f64)| {
            Series::line_points(
                label.clone(),
                group.iter().map(|r| (x(r), f(r).0)).collect(),
                group.iter().map(|r| f(r).1).collect(),
            )
        };
        max.series
            .push(series(&|r| (r.m_max_over_m_tot, r.m_max_over_m_tot_err)));
        second.series.push(series(&|r| {
            (r.m_second_over_m_tot, r.m_second_over_m_tot_err)
        }));
        flat.series
            .push(series(&|r| (r.flattening, r.flattening_err)));
    }
    Figure {
        panels: vec![max, second, flat],
    }
}

/// C2: one bin of p(m) at one (preset, R, v₀).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlasticMassBinRow {
    pub preset: String,
    pub radius: f64,
    pub velocity: f64,
    /// Bin edges and geometric centre (kg).
    pub lo: f64,
    pub hi: f64,
    pub centre: f64,
    pub count: u64,
    /// Probability density (1/kg) and its error √count/(N·width).
    pub density: f64,
    pub error: f64,
}

/// C2: the exponent of p(m) at one (preset, R, v₀).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlasticExponentRow {
    pub preset: String,
    pub radius: f64,
    pub velocity: f64,
    pub runs: usize,
    /// Fragments pooled (the largest of each run left out).
    pub fragments: usize,
    /// Fragments in the fitted tail m ≥ m_min.
    pub tail: usize,
    /// Lower end of the power law (kg); NaN without a fit.
    pub m_min: f64,
    /// τ of p(m) ∝ m^(−τ) (maximum likelihood); NaN without a fit.
    pub tau: f64,
    /// Standard deviation of τ over the bootstrap replicas.
    pub tau_err: f64,
    /// 95 % bootstrap percentile interval of τ.
    pub tau_ci_lo: f64,
    pub tau_ci_hi: f64,
    /// KS distance of the tail.
    pub ks: f64,
    /// Largest mass of the tail over m_min: a power law needs room to show.
    pub tail_span: f64,
    /// Whether τ is determined: a fit whose bootstrap error is below |τ|
    /// (docs/experiments.md, Statistics conventions), that the KS test does
    /// not reject ([`ks_accepts`]), over a tail that spans at least
    /// [`MIN_TAIL_SPAN`] (fragments of one or two particles alone, of two
    /// particle sizes, fit any exponent).
    pub determined: bool,
    /// Why there is no fit or why it is not determined (empty otherwise).
    pub note: String,
}

/// The least span m_max/m_min of a fitted tail for τ to count as
/// determined: one decade of mass.
pub const MIN_TAIL_SPAN: f64 = 10.0;

/// Whether a power law fitted to a tail of `n` samples passes the one-sample
/// Kolmogorov–Smirnov test at 5 %: its KS distance is at most 1.36/√n. The
/// test is lenient for a law whose parameters were fitted to the same data,
/// so a law that fails it is plainly not the shape of the data (e.g. one huge
/// fragment and hundreds of single particles), and its τ is not quoted.
pub fn ks_accepts(ks: f64, n: usize) -> bool {
    n > 0 && ks <= 1.36 / (n as f64).sqrt()
}

/// C2 tables.
#[derive(Debug, Clone, PartialEq)]
pub struct PlasticMasses {
    pub bins: Vec<PlasticMassBinRow>,
    pub exponents: Vec<PlasticExponentRow>,
}

/// C2 over `runs`: p(m) in `bins_per_decade` logarithmic bins and its CSN
/// exponent with a 95 % bootstrap interval from `replicas` resamples, per
/// (preset, R, v₀).
pub fn plastic_masses(
    runs: &[PlasticRun],
    bins_per_decade: f64,
    replicas: usize,
) -> Result<PlasticMasses, AnalysisError> {
    let bootstrap = BootstrapOptions {
        replicas,
        ..BootstrapOptions::default()
    };
    let mut bins = Vec::new();
    let mut exponents = Vec::new();
    for p in group_plastic(runs) {
        let masses: Vec<f64> = p
            .runs
            .iter()
            .flat_map(|&i| runs[i].fragments.iter().skip(1).map(|f| f.mass))
            .filter(|m| *m > 0.0)
            .collect();
        let mut row = PlasticExponentRow {
            preset: p.preset.clone(),
            radius: p.radius,
            velocity: p.velocity,
            runs: p.runs.len(),
            fragments: masses.len(),
            tail: 0,
            m_min: f64::NAN,
            tau: f64::NAN,
            tau_err: f64::NAN,
            tau_ci_lo: f64::NAN,
            tau_ci_hi: f64::NAN,
            ks: f64::NAN,
            tail_span: f64::NAN,
            determined: false,
            note: String::new(),
        };
        if masses.is_empty() {
            row.note = "no fragment besides the largest".into();
            exponents.push(row);
            continue;
        }
        let density = log_binned_density(&masses, bins_per_decade).map_err(|source| {
            AnalysisError::Stats {
                what: "C2 mass distribution".into(),
                source,
            }
        })?;
        for b in density {
            bins.push(PlasticMassBinRow {
                preset: p.preset.clone(),
                radius: p.radius,
                velocity: p.velocity,
                lo: b.lo,
                hi: b.hi,
                centre: b.centre,
                count: b.count,
                density: b.density,
                error: b.error,
            });
        }
        match bootstrap_continuous(&masses, &PowerLawOptions::default(), &bootstrap) {
            Ok(fit) => {
                row.tail = fit.n_tail;
                row.m_min = fit.x_min;
                row.tau = fit.alpha;
                row.tau_err = match fit.ci_method {
                    CiMethod::Bootstrap { alpha_std, .. } => alpha_std,
                    CiMethod::Normal => fit.alpha_err,
                };
                row.tau_ci_lo = fit.ci.0;
                row.tau_ci_hi = fit.ci.1;
                row.ks = fit.ks;
                let top = masses.iter().copied().fold(0.0, f64::max);
                row.tail_span = top / fit.x_min;
                let error_ok = crate::plot::all_determined(&[(row.tau, row.tau_err)]);
                let shape_ok = ks_accepts(fit.ks, fit.n_tail);
                row.determined = error_ok && shape_ok && row.tail_span >= MIN_TAIL_SPAN;
                if !error_ok {
                    row.note = "not determined: the bootstrap error exceeds tau".into();
                } else if !shape_ok {
                    row.note = format!(
                        "not determined: the KS distance {:.3} rejects a power law (5 % limit {:.3})",
                        fit.ks,
                        1.36 / (fit.n_tail as f64).sqrt()
                    );
                } else if !row.determined {
                    row.note = format!(
                        "not determined: the tail spans a factor {:.2} of mass, less than a decade",
                        row.tail_span
                    );
                }
            }
            Err(e) => row.note = e.to_string(),
        }
        exponents.push(row);
    }
    Ok(PlasticMasses { bins, exponents })
}

/// C2 plot: p(m) per preset, one panel each, a curve per v₀ with its fitted
/// power law over the tail (dashed when τ is not determined).
pub fn plot_plastic_masses(masses: &PlasticMasses, runs: &[PlasticRun]) -> Figure {
    let radii = distinct_radii(runs);
    let mut panels: Vec<Panel> = Vec::new();
    for e in &masses.exponents {
        let title = format!("C2 fragment masses, {}", e.preset);
        let panel = panel_titled(&mut panels, &title, || Panel {
            x_label: "m (kg)".into(),
            y_label: "p(m) (1/kg)".into(),
            x_log: true,
            y_log: true,
            ..Panel::default()
        });
        let bins: Vec<&PlasticMassBinRow> = masses
            .bins
            .iter()
            .filter(|b| {
                b.preset == e.preset
                    && same_value(b.radius, e.radius)
                    && same_value(b.velocity, e.velocity)
            })
            .collect();
        if bins.is_empty() {
            continue;
        }
        panel.series.push(Series::points(
            format!(
                "{} (tau = {})",
                point_label(&e.preset, e.radius, e.velocity, radii),
                if e.determined || !e.tau.is_finite() {
                    value_error(e.tau, e.tau_err)
                } else {
                    format!("{:.2} ({})", e.tau, crate::plot::NOT_DETERMINED)
                }
            ),
            bins.iter().map(|b| (b.centre, b.density)).collect(),
            bins.iter().map(|b| b.error).collect(),
        ));
        if e.tau.is_finite() {
            // The fitted law carries the tail's share of all fragments:
            // p(m) = (tail/n) (τ − 1)/m_min (m/m_min)^(−τ) for m ≥ m_min.
            let top = bins.last().map_or(e.m_min, |b| b.hi);
            let share = e.tail as f64 / e.fragments as f64;
            let law = |m: f64| share * (e.tau - 1.0) / e.m_min * (m / e.m_min).powf(-e.tau);
            panel.series.push(Series::fit(
                String::new(),
                vec![(e.m_min, law(e.m_min)), (top, law(top))],
                e.determined,
            ));
        }
    }
    Figure { panels }
}

/// C3: one bin of the splash-angle distribution at one (preset, R, v₀).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SplashBinRow {
    pub preset: String,
    pub radius: f64,
    pub velocity: f64,
    /// Bin edges (degrees).
    pub phi_lo: f64,
    pub phi_hi: f64,
    /// Fragments in the bin.
    pub count: u64,
    /// Fraction of fragments per degree.
    pub number_density: f64,
    /// Fraction of the fragments' mass per degree.
    pub mass_density: f64,
}

/// C3: the mean splash angle at one (preset, R, v₀).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SplashRow {
    pub preset: String,
    pub radius: f64,
    pub velocity: f64,
    /// Fragments with a direction (moving).
    pub fragments: usize,
    /// Mean Φ over fragments (degrees).
    pub mean_phi: f64,
    /// Mass-weighted mean Φ (degrees).
    pub mass_weighted_mean_phi: f64,
    /// Fraction of fragments (and of mass) within 60°–120°, near the plane of the plate.
    pub lateral_fraction: f64,
    pub lateral_mass_fraction: f64,
}

/// C3 tables.
#[derive(Debug, Clone, PartialEq)]
pub struct Splash {
    pub bins: Vec<SplashBinRow>,
    pub rows: Vec<SplashRow>,
}

/// Width of the splash-angle bins (degrees).
pub const SPLASH_BIN_DEG: f64 = 10.0;

/// C3 over `runs`: every moving fragment, all of them (the largest included),
/// pooled per (preset, R, v₀).
pub fn splash(runs: &[PlasticRun]) -> Result<Splash, AnalysisError> {
    let n_bins = (180.0 / SPLASH_BIN_DEG).round() as usize;
    let mut bins = Vec::new();
    let mut rows = Vec::new();
    for p in group_plastic(runs) {
        let fragments: Vec<PlasticFragment> = p
            .runs
            .iter()
            .flat_map(|&i| runs[i].fragments.iter().copied())
            .filter(|f| f.splash_angle_deg.is_finite())
            .collect();
        if fragments.is_empty() {
            continue;
        }
        let angles: Vec<f64> = fragments.iter().map(|f| f.splash_angle_deg).collect();
        let number =
            linear_binned_density(&angles, n_bins, Some((0.0, 180.0))).map_err(|source| {
                AnalysisError::Stats {
                    what: "C3 splash angle".into(),
                    source,
                }
            })?;
        let total_mass: f64 = fragments.iter().map(|f| f.mass).sum();
        let mut mass = vec![0.0; n_bins];
        for f in &fragments {
            let k = ((f.splash_angle_deg / SPLASH_BIN_DEG).floor() as usize).min(n_bins - 1);
            mass[k] += f.mass;
        }
        for (k, b) in number.iter().enumerate() {
            bins.push(SplashBinRow {
                preset: p.preset.clone(),
                radius: p.radius,
                velocity: p.velocity,
                phi_lo: b.lo,
                phi_hi: b.hi,
                count: b.count,
                number_density: b.density,
                mass_density: mass[k] / total_mass / SPLASH_BIN_DEG,
            });
        }
        let lateral = |f: &PlasticFragment| (60.0..=120.0).contains(&f.splash_angle_deg);
        rows.push(SplashRow {
            preset: p.preset.clone(),
            radius: p.radius,
            velocity: p.velocity,
            fragments: fragments.len(),
            mean_phi: angles.iter().sum::<f64>() / angles.len() as f64,
            mass_weighted_mean_phi: fragments
                .iter()
                .map(|f| f.mass * f.splash_angle_deg)
                .sum::<f64>()
                / total_mass,
            lateral_fraction: fragments.iter().filter(|f| lateral(f)).count() as f64
                / fragments.len() as f64,
            lateral_mass_fraction: fragments
                .iter()
                .filter(|f| lateral(f))
                .map(|f| f.mass)
                .sum::<f64>()
                / total_mass
                + 0.0, // an empty sum is −0
        });
    }
    Ok(Splash { bins, rows })
}

/// C3 plot: the Φ distribution by number (`by_mass` false) or weighted by
/// mass, one panel per preset, a curve per v₀ (and R).
pub fn plot_splash(splash: &Splash, runs: &[PlasticRun], by_mass: bool) -> Figure {
    let radii = distinct_radii(runs);
    let (what, y_label) = if by_mass {
        ("by mass", "fraction of mass per degree")
    } else {
        ("by number", "fraction of fragments per degree")
    };
    let mut panels: Vec<Panel> = Vec::new();
    for r in &splash.rows {
        let title = format!("C3 splash angle {what}, {}", r.preset);
        let panel = panel_titled(&mut panels, &title, || Panel {
            x_label: "splash angle Phi (degrees)".into(),
            y_label: y_label.into(),
            legend: Legend::UpperLeft,
            ..Panel::default()
        });
        let bins: Vec<&SplashBinRow> = splash
            .bins
            .iter()
            .filter(|b| {
                b.preset == r.preset
                    && same_value(b.radius, r.radius)
                    && same_value(b.velocity, r.velocity)
            })
            .collect();
        let centre = |b: &SplashBinRow| 0.5 * (b.phi_lo + b.phi_hi);
        let label = point_label(&r.preset, r.radius, r.velocity, radii);
        panel.series.push(Series::line_points(
            label,
            bins.iter()
                .map(|b| {
                    let y = if by_mass {
                        b.mass_density
                    } else {
                        b.number_density
                    };
                    (centre(b), y)
                })
                .collect(),
            Vec::new(),
        ));
    }
    Figure { panels }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        preset: &str,
        velocity: f64,
        seed: u64,
        m_second: f64,
        fragments: Vec<PlasticFragment>,
    ) -> PlasticRun {
        PlasticRun {
            dir: PathBuf::new(),
            preset: preset.into(),
            radius: 3.5e-3,
            velocity,
            seed,
            m_max_over_m_tot: 1.0 - m_second,
            m_second_over_m_tot: m_second,
            flattening: 0.1,
            healed_beams: 0.0,
            fragments,
        }
    }

    /// A synthetic ⟨M_2nd⟩(v₀) = peak at 200 m/s, parabolic, two seeds each
    /// with ±noise: v_c comes out at the vertex within the grid resolution.
    #[test]
    fn vc_is_the_peak_of_the_second_largest_fragment() {
        let mut runs = Vec::new();
        for (k, v) in [120.0, 160.0, 200.0, 240.0, 280.0].into_iter().enumerate() {
            let y = 0.3 - 1e-5 * (v - 205.0_f64).powi(2);
            let noise = 0.002 * if k % 2 == 0 { 1.0 } else { -1.0 };
            runs.push(run("tension", v, 1, y + noise, Vec::new()));
            runs.push(run("tension", v, 2, y - noise, Vec::new()));
        }
        let order = plastic_order(&runs, Bootstrap::default());
        assert_eq!(order.vcs.len(), 1);
        let vc = &order.vcs[0];
        // The parabola through the three points around the peak is exact here.
        assert!((vc.vc - 205.0).abs() < 1.0, "{vc:?}");
        assert!(vc.bracketed);
        assert!((vc.grid_step - 40.0).abs() < 1e-9);
        assert!(order.rows.iter().all(|r| r.runs == 2));
        assert!((order.rows[2].velocity_over_vc - 200.0 / vc.vc).abs() < 1e-12);
    }

    #[test]
    fn splash_bins_hold_every_fragment_and_its_mass() {
        let f = |mass, splash_angle_deg| PlasticFragment {
            mass,
            splash_angle_deg,
        };
        let runs = vec![run(
            "bending-healing",
            150.0,
            1,
            0.1,
            vec![f(3.0, 95.0), f(1.0, 5.0), f(1.0, 175.0), f(1.0, f64::NAN)],
        )];
        let s = splash(&runs).unwrap();
        assert_eq!(s.bins.len(), 18);
        let count: u64 = s.bins.iter().map(|b| b.count).sum();
        assert_eq!(count, 3, "the fragment at rest has no angle");
        let mass: f64 = s.bins.iter().map(|b| b.mass_density * SPLASH_BIN_DEG).sum();
        assert!((mass - 1.0).abs() < 1e-12);
        let r = &s.rows[0];
        assert!((r.mass_weighted_mean_phi - (3.0 * 95.0 + 5.0 + 175.0) / 5.0).abs() < 1e-12);
        assert!((r.lateral_fraction - 1.0 / 3.0).abs() < 1e-12);
        assert!((r.lateral_mass_fraction - 0.6).abs() < 1e-12);
    }

    /// Masses drawn from p(m) ∝ m^(−1.8) above 1e-8 kg: the fit finds τ.
    #[test]
    fn the_mass_exponent_of_a_known_power_law() {
        use shatter_stats::powerlaw::sample_continuous;
        use shatter_stats::rng::replica_stream;
        let mut rng = replica_stream(7, 0);
        let mut fragments = vec![PlasticFragment {
            mass: 1.0,
            splash_angle_deg: 90.0,
        }];
        fragments.extend((0..3000).map(|_| PlasticFragment {
            mass: sample_continuous(1.8, 1e-8, None, &mut rng),
            splash_angle_deg: 90.0,
        }));
        fragments.sort_by(|a, b| b.mass.total_cmp(&a.mass));
        let runs = vec![run("bending", 200.0, 1, 0.0, fragments)];
        let m = plastic_masses(&runs, 5.0, 50).unwrap();
        let e = &m.exponents[0];
        assert_eq!(e.fragments, 3000, "the residue is left out");
        assert!((e.tau - 1.8).abs() < 3.0 * e.tau_err.max(0.02), "{e:?}");
        assert!(e.tau_err > 0.0 && e.tau_err < 0.1, "{e:?}");
        assert!(e.determined, "{e:?}");
    }

    /// Fragments of one or two particles of two sizes: a fit exists but
    /// spans a factor of about two of mass, so τ is not determined.
    #[test]
    fn a_tail_of_single_particles_is_not_determined() {
        let mut fragments = vec![PlasticFragment {
            mass: 1.0,
            splash_angle_deg: 90.0,
        }];
        for k in 0..400 {
            fragments.push(PlasticFragment {
                mass: [1.0e-7, 1.2e-7, 2.0e-7, 2.4e-7][k % 4],
                splash_angle_deg: 90.0,
            });
        }
        let runs = vec![run("bending", 50.0, 1, 0.0, fragments)];
        let m = plastic_masses(&runs, 5.0, 30).unwrap();
        let e = &m.exponents[0];
        assert!(!e.determined, "{e:?}");
        assert!(e.tail_span < MIN_TAIL_SPAN, "{e:?}");
    }
}
