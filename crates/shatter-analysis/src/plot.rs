//! Thin plots over the tables (docs/architecture.md, "Dependencies"): a figure is one or
//! more panels side by side, each with x/y axes (linear or logarithmic) and
//! series of points (with error bars) or lines, written as PNG and SVG.
//!
//! The plots are for looking at; publication figures are meant to be made from
//! the CSV tables. Text uses the embedded DejaVu Sans (`assets/`), registered with
//! plotters' ab_glyph backend so that no system font library is needed.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::error::AnalysisError;

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the embedded font as plotters' "sans-serif" (once per process).
pub(crate) fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "the embedded DejaVu Sans font could not be parsed".to_string())
        })
        .clone()
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Markers (with error bars where given).
    Points,
    /// A line through the points in order (fits, model curves).
    Line,
    /// Markers joined by a line.
    LinePoints,
}

/// One labelled set of (x, y) points.
///
/// Build it with a constructor ([`Series::points`], [`Series::line_points`],
/// [`Series::curve`], [`Series::fit`]) or from [`Series::default`] with
/// `..Series::default()`, so that fields added later need no change.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry (empty: none).
    pub label: String,
    /// The points; those not drawable on the panel's axes (non-finite, or ≤ 0 on
    /// a logarithmic axis) are left out.
    pub points: Vec<(f64, f64)>,
    /// One-sigma errors of y, one per point, or empty for none; NaN: none.
    pub y_errors: Vec<f64>,
    /// Markers or line.
    pub style: SeriesStyle,
    /// Fixed colour (RGB); `None` takes the next colour of the palette.
    pub color: Option<(u8, u8, u8)>,
    /// The line (of [`SeriesStyle::Line`] and [`SeriesStyle::LinePoints`]) is
    /// dashed, as is its legend sample: a fit the data do not determine
    /// ([`Series::fit`]).
    pub dashed: bool,
}

impl Default for Series {
    /// No points, markers, palette colour, solid.
    fn default() -> Series {
        Series {
            label: String::new(),
            points: Vec::new(),
            y_errors: Vec::new(),
            style: SeriesStyle::Points,
            color: None,
            dashed: false,
        }
    }
}

/// What a legend says of a fit the data do not determine.
pub const NOT_DETERMINED: &str = "not determined";

impl Series {
    /// Markers with error bars.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, y_errors: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            points,
            y_errors,
            ..Series::default()
        }
    }

    /// Markers joined by a line, with error bars.
    pub fn line_points(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        y_errors: Vec<f64>,
    ) -> Series {
        Series {
            style: SeriesStyle::LinePoints,
            ..Series::points(label, points, y_errors)
        }
    }

    /// A black line (a prediction, or a fit whose parameters are all
    /// determined; see [`Series::fit`]).
    pub fn curve(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Line,
            color: Some((0, 0, 0)),
            ..Series::default()
        }
    }

    /// A black line of a fit: solid when `determined`, otherwise dashed with
    /// "(not determined)" added to a label that does not say so yet (an empty
    /// label becomes "fit (not determined)", so that the legend tells).
    /// `determined` is normally [`all_determined`] of the fit's parameters.
    pub fn fit(label: impl Into<String>, points: Vec<(f64, f64)>, determined: bool) -> Series {
        let mut label = label.into();
        if !determined && !label.contains(NOT_DETERMINED) {
            label = if label.is_empty() {
                format!("fit ({NOT_DETERMINED})")
            } else {
                format!("{label} (fit {NOT_DETERMINED})")
            };
        }
        Series {
            dashed: !determined,
            ..Series::curve(label, points)
        }
    }
}

pub use crate::bend::is_determined;

/// Whether every (value, error) of a fit is determined ([`is_determined`]).
pub fn all_determined(parameters: &[(f64, f64)]) -> bool {
    parameters.iter().all(|&(v, e)| is_determined(v, e))
}

/// A fitted number for a title or legend: "167 ± 5" (the error to one
/// significant digit, two when it starts with 1 or 2, and the value rounded to
/// the same place; "(1.23 ± 0.05)e-5" for very small or large values), or, when
/// the number is not determined ([`is_determined`]), "1.9 ± 4.2 (not
/// determined)", or "1.9 (not determined)" without a finite error.
pub fn value_error(value: f64, error: f64) -> String {
    if !is_determined(value, error) {
        return if error.is_finite() && value.is_finite() {
            format!(
                "{} ± {} ({NOT_DETERMINED})",
                two_digits(value),
                two_digits(error)
            )
        } else {
            format!("{} ({NOT_DETERMINED})", two_digits(value))
        };
    }
    if error == 0.0 {
        return format!("{} ± 0", short_number(value));
    }
    // the decimal place of the last digit shown
    let e10 = error.log10().floor() as i32;
    let lead = error / 10f64.powi(e10);
    let place = if lead < 3.0 { e10 - 1 } else { e10 };
    let magnitude = value.abs().max(error);
    if (1e-3..1e5).contains(&magnitude) {
        let decimals = (-place).max(0) as usize;
        let unit = 10f64.powi(place);
        let (v, e) = if place > 0 {
            ((value / unit).round() * unit, (error / unit).round() * unit)
        } else {
            (value, error)
        };
        format!("{v:.decimals$} ± {e:.decimals$}")
    } else {
        let exp = magnitude.log10().floor() as i32;
        let scale = 10f64.powi(exp);
        let decimals = (exp - place).max(0) as usize;
        format!(
            "({:.decimals$} ± {:.decimals$})e{exp}",
            value / scale,
            error / scale
        )
    }
}

/// "name = [`value_error`]", e.g. "alpha = 1.52 ± 0.03" or "tau = 1.9 (not
/// determined)".
pub fn fit_label(name: &str, value: f64, error: f64) -> String {
    format!("{name} = {}", value_error(value, error))
}

/// Corner of the legend box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Upper right (decaying curves).
    #[default]
    UpperRight,
    /// Upper left (growing curves).
    UpperLeft,
    /// Lower left (curves falling from the upper left).
    LowerLeft,
    /// Lower right.
    LowerRight,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption above the axes.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// What is drawn.
    pub series: Vec<Series>,
    /// Where the legend goes.
    pub legend: Legend,
}

/// Panels side by side.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Left to right.
    pub panels: Vec<Panel>,
}

impl Figure {
    /// A figure of one panel.
    pub fn single(panel: Panel) -> Figure {
        Figure {
            panels: vec![panel],
        }
    }
}

const PANEL_SIZE: (u32, u32) = (720, 540);

/// Dash and gap of a dashed line, pixels.
const DASH: i32 = 8;
const GAP: i32 = 6;

fn drawable(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// Range of the drawable values of one axis, padded; `None` if there are none.
fn axis_range(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|&v| drawable(v, log))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    Some(if log {
        if hi / lo < 1.0 + 1e-9 {
            (lo / 2.0, hi * 2.0)
        } else {
            let pad = (hi / lo).powf(0.05);
            (lo / pad, hi * pad)
        }
    } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - half, hi + half)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    })
}

/// A number in at most four decimals or three significant digits, trailing
/// zeros dropped (tick labels, legends).
pub(crate) fn short_number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        scientific(v, 2)
    }
}

/// `v` as m e k with `decimals` decimals of m, trailing zeros dropped
/// (1.00e-5 → 1e-5).
fn scientific(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$e}");
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        _ => s,
    }
}

/// A number to two significant digits (an undetermined fitted value and its
/// error: more digits would claim a precision it has not).
fn two_digits(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (1 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        scientific(v, 1)
    }
}

/// Legend text of a fit, and whether the fit is determined: the reported
/// (name, value, error) as [`fit_label`]s joined by ", ", and whether every one
/// of them [`is_determined`]. Only the parameters a fit reports decide: an
/// amplitude or offset (a prefactor at x = 1 far from the data, an offset
/// consistent with zero) can have an error above its magnitude while the curve
/// is well determined.
/// With [`Series::fit`]: `let (text, ok) = fit_legend(..); Series::fit(text, line, ok)`.
pub fn fit_legend(reported: &[(&str, f64, f64)]) -> (String, bool) {
    let text = reported
        .iter()
        .map(|&(n, v, e)| fit_label(n, v, e))
        .collect::<Vec<_>>()
        .join(", ");
    let determined = reported.iter().all(|&(_, v, e)| is_determined(v, e));
    (text, determined)
}

/// The labelled (major) and unlabelled (minor) ticks of one axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ticks {
    /// Positions and labels, increasing; at least two for any axis range of
    /// positive width ([`axis_ticks`]).
    pub major: Vec<(f64, String)>,
    /// Positions of the light grid lines.
    pub minor: Vec<f64>,
}

impl Ticks {
    /// The label of the major tick nearest to `v` (plotters asks by value).
    fn label(&self, v: f64) -> String {
        self.major
            .iter()
            .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
            .map_or_else(|| short_number(v), |t| t.1.clone())
    }
}

/// The step of 1, 2 or 5 × 10^exponent nearest (in ratio) to `span / target`:
/// (mantissa, exponent). It is at most 1.6 `span / target`, so that a range of
/// `span` holds at least three multiples of it for `target` 5.
fn nice_step(span: f64, target: f64) -> (f64, i32) {
    let raw = span / target;
    let mut exponent = raw.log10().floor() as i32;
    let m = raw / 10f64.powi(exponent);
    let mantissa = if m < 2f64.sqrt() {
        1.0
    } else if m < 10f64.sqrt() {
        2.0
    } else if m < 50f64.sqrt() {
        5.0
    } else {
        exponent += 1;
        1.0
    };
    (mantissa, exponent)
}

/// The multiples of `step` in [lo, hi] (a relative tolerance of 1e-9 at the ends).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let tol = 1e-9;
    let first = (lo / step - tol).ceil() as i64;
    let last = (hi / step + tol).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if k == 0 { 0.0 } else { v }
        })
        .collect()
}

/// Linear ticks: three to nine (about five) labelled multiples of 1, 2 or 5 × 10^k, labels
/// with the decimals the step needs (scientific notation below 1e-3 or from
/// 1e5 on), and four or five minor ticks between labels.
fn linear_ticks(lo: f64, hi: f64, target: f64) -> Ticks {
    let (mut mantissa, mut exponent) = nice_step(hi - lo, target);
    let mut step = mantissa * 10f64.powi(exponent);
    let mut values = multiples(lo, hi, step);
    // nice_step leaves three multiples in the range; rounding aside
    while values.len() < 2 {
        (mantissa, exponent) = match mantissa {
            5.0 => (2.0, exponent),
            2.0 => (1.0, exponent),
            _ => (5.0, exponent - 1),
        };
        step = mantissa * 10f64.powi(exponent);
        values = multiples(lo, hi, step);
    }
    let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let decimals = (-exponent).max(0) as usize;
    let fixed = (1e-3..1e5).contains(&largest) && decimals <= 6;
    let label = |v: f64| -> String {
        if fixed {
            format!("{v:.decimals$}")
        } else if v == 0.0 {
            "0".into()
        } else {
            let e = v.abs().log10().floor() as i32;
            scientific(v, (e - exponent).max(0) as usize)
        }
    };
    let minor_step = step / if mantissa == 2.0 { 4.0 } else { 5.0 };
    Ticks {
        major: values.iter().map(|&v| (v, label(v))).collect(),
        minor: multiples(lo, hi, minor_step),
    }
}

/// m × 10^d in [lo, hi] for the mantissas `mantissas`, increasing.
fn mantissa_ticks(lo: f64, hi: f64, mantissas: &[f64]) -> Vec<f64> {
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (d0..=d1)
        .flat_map(|d| mantissas.iter().map(move |m| m * 10f64.powi(d)))
        .filter(|&v| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9))
        .collect()
}

/// The ticks of an axis over [lo, hi] (lo < hi; on a logarithmic axis 0 < lo):
///
/// * linear: multiples of 1, 2 or 5 × 10^k, three to nine of them, with the
///   decimals the step needs (m e k below 1e-3 and from 1e5 on);
/// * logarithmic over two or more decades: the decades (every second or more
///   when there are over eight), with 2…9 × 10^k as minor ticks;
/// * logarithmic over less: 1, 2, 5 × 10^k when that gives three or more
///   labels, else 1…9 × 10^k, else (a range of less than about a factor 1.5)
///   linear ticks; labels plain (0.002, 50) when all lie in [1e-3, 1e4),
///   else all as m e k (1e-4, 2e-4).
///
/// There are always at least two labelled ticks (for lo < hi), distinct.
pub fn axis_ticks(lo: f64, hi: f64, log: bool) -> Ticks {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) || (log && lo <= 0.0) {
        return Ticks::default();
    }
    if !log {
        return linear_ticks(lo, hi, 5.0);
    }
    let decades = mantissa_ticks(lo, hi, &[1.0]);
    let one_to_nine = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
    let (major, minor): (Vec<f64>, Vec<f64>) = if decades.len() >= 2 {
        let stride = decades.len().div_ceil(8);
        let mut minor: Vec<f64> = decades
            .iter()
            .enumerate()
            .filter(|(i, _)| i % stride != 0)
            .map(|(_, &v)| v)
            .collect();
        if decades.len() <= 12 {
            minor.extend(mantissa_ticks(lo, hi, &one_to_nine[1..]));
        }
        (decades.into_iter().step_by(stride).collect(), minor)
    } else {
        let one_two_five = mantissa_ticks(lo, hi, &[1.0, 2.0, 5.0]);
        let all = mantissa_ticks(lo, hi, &one_to_nine);
        if one_two_five.len() >= 3 {
            let minor = all
                .into_iter()
                .filter(|v| !one_two_five.contains(v))
                .collect();
            (one_two_five, minor)
        } else if all.len() >= 3 {
            (all, Vec::new())
        } else {
            return linear_ticks(lo, hi, 5.0);
        }
    };
    // one notation per axis: plain within [1e-3, 1e4), else m e k throughout
    let plain = major.iter().all(|v| (1e-3..1e4).contains(v));
    Ticks {
        major: major
            .into_iter()
            .map(|v| {
                let text = if plain {
                    short_number(v)
                } else {
                    scientific(v, 0)
                };
                (v, text)
            })
            .collect(),
        minor,
    }
}

/// Colour-blind-safe (Okabe–Ito) series colours without black, which is kept
/// for fits.
pub(crate) fn palette_rgb(i: usize) -> (u8, u8, u8) {
    const COLORS: [(u8, u8, u8); 7] = [
        (0, 114, 178),
        (213, 94, 0),
        (0, 158, 115),
        (204, 121, 167),
        (230, 159, 0),
        (86, 180, 233),
        (120, 120, 120),
    ];
    COLORS[i % COLORS.len()]
}

fn palette(i: usize) -> RGBColor {
    let (r, g, b) = palette_rgb(i);
    RGBColor(r, g, b)
}

/// An axis (linear or logarithmic, `R`) with the ticks of [`axis_ticks`]:
/// plotters draws and labels exactly these.
pub(crate) struct Ticked<R> {
    inner: R,
    major: Vec<f64>,
    ticks: Ticks,
}

impl Ticked<RangedCoordf64> {
    /// A linear axis over [lo, hi] with its [`axis_ticks`].
    pub(crate) fn linear(lo: f64, hi: f64) -> Ticked<RangedCoordf64> {
        Ticked::new(RangedCoordf64::from(lo..hi), axis_ticks(lo, hi, false))
    }
}

impl<R: Ranged<ValueType = f64>> Ticked<R> {
    fn new(inner: R, ticks: Ticks) -> Ticked<R> {
        Ticked {
            inner,
            major: ticks.major.iter().map(|t| t.0).collect(),
            ticks,
        }
    }
}

impl<R: Ranged<ValueType = f64>> Ranged for Ticked<R> {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.ticks.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn axis_pixel_range(&self, limit: (i32, i32)) -> std::ops::Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

impl<R: Ranged<ValueType = f64>> ValueFormatter<f64> for Ticked<R> {
    fn format(value: &f64) -> String {
        short_number(*value)
    }

    fn format_ext(&self, value: &f64) -> String {
        self.ticks.label(*value)
    }
}

fn draw_panel<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x_spec: Ticked<X>,
    y_spec: Ticked<Y>,
    y_floor: f64,
) -> Result<(), String>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x_spec, y_spec)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        // the ticks and labels are those of axis_ticks (Ticked)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| err(&e))?;
    let mut palette_index = 0;
    let mut any_label = false;
    for series in &panel.series {
        let color = match series.color {
            Some((r, g, b)) => RGBColor(r, g, b),
            None => {
                palette_index += 1;
                palette(palette_index - 1)
            }
        };
        let keep: Vec<usize> = (0..series.points.len())
            .filter(|&i| {
                let (x, y) = series.points[i];
                drawable(x, panel.x_log) && drawable(y, panel.y_log)
            })
            .collect();
        let pts: Vec<(f64, f64)> = keep.iter().map(|&i| series.points[i]).collect();
        if pts.is_empty() {
            continue;
        }
        let line = series.style != SeriesStyle::Points;
        let markers = series.style != SeriesStyle::Line;
        let legend_color = color;
        if line {
            let width = if series.style == SeriesStyle::Line {
                2
            } else {
                1
            };
            let style = color.stroke_width(width);
            let drawn = if series.dashed {
                chart.draw_series(DashedLineSeries::new(pts.clone(), DASH, GAP, style))
            } else {
                chart.draw_series(LineSeries::new(pts.clone(), style))
            }
            .map_err(|e| err(&e))?;
            if !series.label.is_empty() && !markers {
                any_label = true;
                let dashed = series.dashed;
                drawn.label(series.label.as_str()).legend(move |(x, y)| {
                    let style = legend_color.stroke_width(2);
                    // a dashed sample is two dashes, a solid one a stroke
                    let (dash, gap) = if dashed { (8, 4) } else { (21, 0) };
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], dash, gap, style)
                });
            }
        }
        if markers {
            for &i in &keep {
                let e = series.y_errors.get(i).copied().unwrap_or(f64::NAN);
                if e.is_finite() && e > 0.0 {
                    let (x, y) = series.points[i];
                    let lo = if panel.y_log {
                        (y - e).max(y_floor)
                    } else {
                        y - e
                    };
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            vec![(x, lo), (x, y + e)],
                            color.stroke_width(1),
                        )))
                        .map_err(|e| err(&e))?;
                }
            }
            let drawn = chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(|e| err(&e))?;
            if !series.label.is_empty() {
                any_label = true;
                drawn
                    .label(series.label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, legend_color.filled()));
            }
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .position(match panel.legend {
                Legend::UpperRight => SeriesLabelPosition::UpperRight,
                Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
            })
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, figure.panels.len().max(1)));
    for (area, panel) in areas.iter().zip(&figure.panels) {
        let xs = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let ys = panel.series.iter().flat_map(|s| {
            s.points.iter().enumerate().flat_map(move |(i, p)| {
                let e = s
                    .y_errors
                    .get(i)
                    .copied()
                    .filter(|e| e.is_finite())
                    .unwrap_or(0.0);
                [p.1, p.1 + e]
            })
        });
        let (Some((x0, x1)), Some((y0, y1))) =
            (axis_range(xs, panel.x_log), axis_range(ys, panel.y_log))
        else {
            area.titled(&format!("{} (no data)", panel.title), ("sans-serif", 20))
                .map_err(|e| e.to_string())?;
            continue;
        };
        let xt = axis_ticks(x0, x1, panel.x_log);
        let yt = axis_ticks(y0, y1, panel.y_log);
        let linear = |a: f64, b: f64, t: Ticks| Ticked::new(RangedCoordf64::from(a..b), t);
        let log =
            |a: f64, b: f64, t: Ticks| Ticked::<LogCoord<f64>>::new((a..b).log_scale().into(), t);
        match (panel.x_log, panel.y_log) {
            (false, false) => draw_panel(area, panel, linear(x0, x1, xt), linear(y0, y1, yt), y0)?,
            (true, false) => draw_panel(area, panel, log(x0, x1, xt), linear(y0, y1, yt), y0)?,
            (false, true) => draw_panel(area, panel, linear(x0, x1, xt), log(y0, y1, yt), y0)?,
            (true, true) => draw_panel(area, panel, log(x0, x1, xt), log(y0, y1, yt), y0)?,
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `figure` to `stem.png` and `stem.svg` and returns both paths.
pub fn save(figure: &Figure, stem: &Path) -> Result<[PathBuf; 2], AnalysisError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let plot_error = |path: &Path, reason: String| AnalysisError::Plot {
        path: path.to_path_buf(),
        reason,
    };
    register_font().map_err(|r| plot_error(&png, r))?;
    let n = figure.panels.len().max(1) as u32;
    let size = (PANEL_SIZE.0 * n, PANEL_SIZE.1);
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_figure(&root, figure).map_err(|r| plot_error(&png, r))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_figure(&root, figure).map_err(|r| plot_error(&svg, r))?;
    }
    Ok([png, svg])
}
