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
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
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
}

impl Series {
    /// Markers with error bars.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, y_errors: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            points,
            y_errors,
            style: SeriesStyle::Points,
            color: None,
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

    /// A black line (a fit or a prediction).
    pub fn curve(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            y_errors: Vec::new(),
            style: SeriesStyle::Line,
            color: Some((0, 0, 0)),
        }
    }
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
        let s = format!("{v:.2e}");
        // 1.00e-5 → 1e-5
        match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        }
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

fn draw_panel<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x_spec: X,
    y_spec: Y,
    y_floor: f64,
) -> Result<(), String>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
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
        // few labels: on log axes plotters would label every minor line
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| short_number(*v))
        .y_label_formatter(&|v| short_number(*v))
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
            let drawn = chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(width)))
                .map_err(|e| err(&e))?;
            if !series.label.is_empty() && !markers {
                any_label = true;
                drawn.label(series.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], legend_color.stroke_width(2))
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
        match (panel.x_log, panel.y_log) {
            (false, false) => draw_panel(area, panel, x0..x1, y0..y1, y0)?,
            (true, false) => draw_panel(area, panel, (x0..x1).log_scale(), y0..y1, y0)?,
            (false, true) => draw_panel(area, panel, x0..x1, (y0..y1).log_scale(), y0)?,
            (true, true) => {
                draw_panel(area, panel, (x0..x1).log_scale(), (y0..y1).log_scale(), y0)?
            }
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
