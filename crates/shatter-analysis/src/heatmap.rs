//! Heat maps of a scalar on a regular grid, with a colour bar, written as PNG and
//! SVG (the A6 stress map of the bar). A diverging blue–white–red scale
//! symmetric about zero, so that compression (blue) and tension (red) read at a
//! glance, ending at the 98th percentile of |value| ([`HeatMap::scale`]); empty
//! cells are grey. Several maps are stacked top to bottom.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::AnalysisError;
use crate::plot::{Ticked, register_font};

/// One map: `values[iy * nx + ix]` over the cell `x_edges[ix]..x_edges[ix + 1]`
/// × `y_edges[iy]..y_edges[iy + 1]`; NaN for an empty cell.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeatMap {
    /// Caption.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Label of the colour bar.
    pub value_label: String,
    /// nx + 1 ascending edges.
    pub x_edges: Vec<f64>,
    /// ny + 1 ascending edges.
    pub y_edges: Vec<f64>,
    /// ny · nx values, row by row from the bottom.
    pub values: Vec<f64>,
}

/// Quantile of |value| at which the colour scale ends: the few cells under the
/// plates carry contact stresses far above the rest of the bar and would wash
/// out the map; cells beyond saturate.
pub const SCALE_QUANTILE: f64 = 0.98;

impl HeatMap {
    /// Half-range of the symmetric colour scale: the [`SCALE_QUANTILE`]
    /// quantile of |value| over the non-empty cells (1 if all are 0 or empty).
    pub fn scale(&self) -> f64 {
        let mut a: Vec<f64> = self
            .values
            .iter()
            .filter(|v| v.is_finite())
            .map(|v| v.abs())
            .collect();
        if a.is_empty() {
            return 1.0;
        }
        a.sort_by(f64::total_cmp);
        let m = a[((a.len() - 1) as f64 * SCALE_QUANTILE).round() as usize];
        if m > 0.0 { m } else { 1.0 }
    }
}

/// Diverging colour of t ∈ [−1, 1]: blue (−1), white (0), red (+1).
pub fn diverging(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let (blue, red) = ((33.0, 102.0, 172.0), (178.0, 24.0, 43.0));
    let (c, s) = if t < 0.0 { (blue, -t) } else { (red, t) };
    let mix = |a: f64| (255.0 + (a - 255.0) * s).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

const EMPTY: RGBColor = RGBColor(200, 200, 200);

fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &HeatMap,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let nx = map.x_edges.len().saturating_sub(1);
    let ny = map.y_edges.len().saturating_sub(1);
    if nx == 0 || ny == 0 || map.values.len() != nx * ny {
        area.titled(&format!("{} (no data)", map.title), ("sans-serif", 20))
            .map_err(|e| err(&e))?;
        return Ok(());
    }
    let scale = map.scale();
    let (w, _) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(w.saturating_sub(130));
    let (x0, x1) = (map.x_edges[0], map.x_edges[nx]);
    let (y0, y1) = (map.y_edges[0], map.y_edges[ny]);
    let mut chart = ChartBuilder::on(&main)
        .caption(&map.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(Ticked::linear(x0, x1), Ticked::linear(y0, y1))
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(map.x_label.as_str())
        .y_desc(map.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(&e))?;
    chart
        .draw_series((0..ny).flat_map(|iy| {
            (0..nx).map(move |ix| {
                let v = map.values[iy * nx + ix];
                let color = if v.is_finite() {
                    diverging(v / scale)
                } else {
                    EMPTY
                };
                Rectangle::new(
                    [
                        (map.x_edges[ix], map.y_edges[iy]),
                        (map.x_edges[ix + 1], map.y_edges[iy + 1]),
                    ],
                    color.filled(),
                )
            })
        }))
        .map_err(|e| err(&e))?;
    // colour bar: −scale … +scale
    let steps = 64;
    let mut bar_chart = ChartBuilder::on(&bar)
        .caption(map.value_label.as_str(), ("sans-serif", 14))
        .margin_top(12)
        .margin_bottom(60)
        .margin_right(8)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, Ticked::linear(-scale, scale))
        .map_err(|e| err(&e))?;
    bar_chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    bar_chart
        .draw_series((0..steps).map(|k| {
            let a = -scale + 2.0 * scale * k as f64 / steps as f64;
            let b = -scale + 2.0 * scale * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                diverging(0.5 * (a + b) / scale).filled(),
            )
        }))
        .map_err(|e| err(&e))?;
    Ok(())
}

fn draw_all<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    maps: &[HeatMap],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((maps.len().max(1), 1));
    for (area, map) in areas.iter().zip(maps) {
        draw_map(area, map)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Width of a map image (pixels).
const WIDTH: u32 = 1100;

/// Height of one map of the given aspect (height / width of the data), within
/// bounds that keep the axes readable.
fn map_height(map: &HeatMap) -> u32 {
    let span = |e: &[f64]| match (e.first(), e.last()) {
        (Some(a), Some(b)) if b > a => b - a,
        _ => 1.0,
    };
    let aspect = span(&map.y_edges) / span(&map.x_edges);
    let plot_width = f64::from(WIDTH - 130 - 100);
    ((plot_width * aspect) as u32 + 110).clamp(260, 900)
}

/// Writes `maps` (stacked) to `stem.png` and `stem.svg` and returns both paths.
pub fn save_heatmaps(maps: &[HeatMap], stem: &Path) -> Result<[PathBuf; 2], AnalysisError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let plot_error = |path: &Path, reason: String| AnalysisError::Plot {
        path: path.to_path_buf(),
        reason,
    };
    register_font().map_err(|r| plot_error(&png, r))?;
    let height = maps.iter().map(map_height).max().unwrap_or(300) * maps.len().max(1) as u32;
    let size = (WIDTH, height);
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        draw_all(&root, maps).map_err(|r| plot_error(&png, r))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        draw_all(&root, maps).map_err(|r| plot_error(&svg, r))?;
    }
    Ok([png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diverging_scale_ends_and_middle() {
        assert_eq!(diverging(0.0), RGBColor(255, 255, 255));
        assert_eq!(diverging(1.0), RGBColor(178, 24, 43));
        assert_eq!(diverging(-1.0), RGBColor(33, 102, 172));
        assert_eq!(diverging(5.0), diverging(1.0));
        assert_eq!(diverging(f64::NAN), diverging(0.0));
    }

    #[test]
    fn scale_ignores_empty_cells_and_outliers() {
        let map = HeatMap {
            values: vec![f64::NAN, -3.0, 2.0],
            ..HeatMap::default()
        };
        assert_eq!(map.scale(), 3.0);
        // 100 cells of |v| = 1..=100: the 98th percentile (rank 97 of 0..99) is 98
        let map = HeatMap {
            values: (1..=100)
                .map(|v| if v % 2 == 0 { v as f64 } else { -v as f64 })
                .collect(),
            ..HeatMap::default()
        };
        assert_eq!(map.scale(), 98.0);
        assert_eq!(HeatMap::default().scale(), 1.0);
    }
}
