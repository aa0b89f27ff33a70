//! Pictures of a run's final fragments for the scanner (docs/experiments.md
//! C4, "closing the loop"): each fragment seen along the impact axis (its
//! particles' discs of radius r_i at (x_i, y_i)), the fragments laid apart on
//! shelves so that none touches another, white on black. `shatter scan` then
//! measures the picture as it measures a photograph, and [`compare`] sets the
//! masses it finds beside the true ones.
//!
//! Layout: fragments sorted by the height of their bounding box (tallest
//! first, ties by rank) fill rows left to right; a row is as wide as
//! 1.3 √(Σ box areas) (or the widest box), and `gap` pixels of black separate
//! boxes and frame the picture, so 8-connected clusters never merge.

use std::path::Path;

use serde::Serialize;
use shatter_io::column;
use shatter_io::schema::{FragmentRow, ParticleRow, Row, read_rows};

use crate::error::AnalysisError;
use crate::input::read_columns;
use crate::scan::{Cluster, GreyImage, fill_ellipse_antialiased, mass_from_area};

/// How a run is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Scale s (mm per pixel).
    pub mm_per_pixel: f64,
    /// Black pixels between fragments and around the picture.
    pub gap: usize,
}

impl Default for RenderOptions {
    /// 0.02 mm per pixel: a particle of the default sample (r ≈ 0.24 mm) is a
    /// disc of radius 12 px; gaps of 8 px.
    fn default() -> Self {
        RenderOptions {
            mm_per_pixel: 0.02,
            gap: 8,
        }
    }
}

/// One particle as the picture sees it (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectedParticle {
    pub x: f64,
    pub y: f64,
    pub radius: f64,
    /// Its fragment's rank (0 the largest).
    pub fragment: u32,
}

/// Where a fragment was drawn, with its true mass.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RenderedFragment {
    /// Rank in the run's fragments.csv.
    pub fragment: u32,
    pub particles: u64,
    /// True mass (kg).
    pub mass: f64,
    /// Its box in the picture: first column and row, width and height (px).
    pub x_px: usize,
    pub y_px: usize,
    pub width_px: usize,
    pub height_px: usize,
}

/// Draws the fragments of `particles` (masses by rank in `masses`).
pub fn render_fragments(
    particles: &[ProjectedParticle],
    masses: &[f64],
    options: &RenderOptions,
) -> Result<(GreyImage, Vec<RenderedFragment>), AnalysisError> {
    let s = options.mm_per_pixel * 1e-3; // m per pixel
    if !(s.is_finite() && s > 0.0) {
        return Err(AnalysisError::NoData {
            measurement: "C4 render",
            reason: format!("mm per pixel {} must be > 0", options.mm_per_pixel),
        });
    }
    let n = masses.len();
    // Bounding box of each fragment (m): x0, y0, x1, y1; and its particle count.
    let mut boxes = vec![
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY
        ];
        n
    ];
    let mut counts = vec![0u64; n];
    for p in particles {
        let f = p.fragment as usize;
        if f >= n {
            return Err(AnalysisError::NoData {
                measurement: "C4 render",
                reason: format!("particle of fragment {f}, but fragments.csv has {n}"),
            });
        }
        let b = &mut boxes[f];
        b[0] = b[0].min(p.x - p.radius);
        b[1] = b[1].min(p.y - p.radius);
        b[2] = b[2].max(p.x + p.radius);
        b[3] = b[3].max(p.y + p.radius);
        counts[f] += 1;
    }
    let size = |b: &[f64; 4]| {
        (
            ((b[2] - b[0]) / s).ceil() as usize + 1,
            ((b[3] - b[1]) / s).ceil() as usize + 1,
        )
    };
    let mut order: Vec<usize> = (0..n).filter(|&f| counts[f] > 0).collect();
    order.sort_by(|&a, &b| size(&boxes[b]).1.cmp(&size(&boxes[a]).1).then(a.cmp(&b)));
    let gap = options.gap.max(2);
    let area: f64 = order
        .iter()
        .map(|&f| {
            let (w, h) = size(&boxes[f]);
            ((w + gap) * (h + gap)) as f64
        })
        .sum();
    let widest = order.iter().map(|&f| size(&boxes[f]).0).max().unwrap_or(1);
    let row_width = ((1.3 * area.sqrt()) as usize).max(widest + 2 * gap);
    // Shelves.
    let mut placed = Vec::with_capacity(order.len());
    let (mut x, mut y, mut row_height, mut width) = (gap, gap, 0, 0);
    for &f in &order {
        let (w, h) = size(&boxes[f]);
        if x + w + gap > row_width && x > gap {
            y += row_height + gap;
            x = gap;
            row_height = 0;
        }
        placed.push(RenderedFragment {
            fragment: f as u32,
            particles: counts[f],
            mass: masses[f],
            x_px: x,
            y_px: y,
            width_px: w,
            height_px: h,
        });
        x += w + gap;
        width = width.max(x);
        row_height = row_height.max(h);
    }
    let height = y + row_height + gap;
    let mut image = GreyImage::filled(width.max(1), height.max(1), 0.0);
    let mut origin = vec![(0usize, 0usize); n];
    for r in &placed {
        origin[r.fragment as usize] = (r.x_px, r.y_px);
    }
    for p in particles {
        let f = p.fragment as usize;
        let (ox, oy) = origin[f];
        let b = &boxes[f];
        // The box corner at the origin pixel's centre: every disc, edge
        // included, lies in the box's pixels. Anti-aliased discs combine by
        // max, not sum, so the picture is their union (a pixel that two rims
        // cross gets the larger fraction, a little under the union's).
        let cx = ox as f64 + (p.x - b[0]) / s;
        let cy = oy as f64 + (p.y - b[1]) / s;
        let r = p.radius / s;
        fill_ellipse_antialiased(&mut image, (cx, cy), (r, r), 0.0, 1.0);
    }
    placed.sort_by_key(|r| r.fragment);
    Ok((image, placed))
}

/// Reads a run's final particles (`particles.csv`) and fragment masses
/// (`fragments.csv`) and draws them ([`render_fragments`]).
pub fn render_run(
    run: &Path,
    options: &RenderOptions,
) -> Result<(GreyImage, Vec<RenderedFragment>), AnalysisError> {
    let particles: Vec<ProjectedParticle> = read_rows::<ParticleRow>(run)?
        .into_iter()
        .map(|p| ProjectedParticle {
            x: p.x,
            y: p.y,
            radius: p.radius,
            fragment: p.fragment,
        })
        .collect();
    // the columns that a light copy (`shatter collect --export-masses`) keeps
    let frag = read_columns(
        &run.join(FragmentRow::FILE),
        &[
            column!(FragmentRow, "fragment"),
            column!(FragmentRow, "mass"),
        ],
    )?;
    let mut masses = vec![0.0; frag[0].len()];
    for (id, mass) in frag[0].iter().zip(&frag[1]) {
        let id = *id as usize;
        if id < masses.len() {
            masses[id] = *mass;
        }
    }
    render_fragments(&particles, &masses, options)
}

/// One fragment's true mass beside what the scanner found in its box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanComparisonRow {
    pub fragment: u32,
    pub particles: u64,
    /// True mass (kg).
    pub mass: f64,
    /// Clusters found in its box (1 when the picture is read right).
    pub clusters: usize,
    /// Their projected area w, the coverage area (mm²).
    pub area_mm2: f64,
    /// The scanner's mass estimate w^(3/2) (mm³).
    pub scan_mass: f64,
    /// mass / scan_mass (kg/mm³): the factor ρ c of m = ρ c w^(3/2).
    pub ratio: f64,
}

/// Summary of a comparison: how well m ∝ w^(3/2) follows the true masses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanComparison {
    /// Fragments drawn, and clusters found in all.
    pub fragments: usize,
    pub clusters: usize,
    /// Fragments found as exactly one cluster.
    pub matched: usize,
    /// Median of mass/scan_mass over matched fragments (kg/mm³).
    pub median_ratio: f64,
    /// Standard deviation of ln(ratio): the scatter of the estimate.
    pub log_ratio_std: f64,
    /// Least-squares slope of ln(scan_mass) against ln(mass) (1 for an
    /// estimate proportional to the mass).
    pub log_slope: f64,
}

/// Matches each cluster to the fragment whose box holds its centroid.
pub fn compare(
    rendered: &[RenderedFragment],
    clusters: &[Cluster],
    mm_per_pixel: f64,
) -> (Vec<ScanComparisonRow>, ScanComparison) {
    let mut rows: Vec<ScanComparisonRow> = rendered
        .iter()
        .map(|r| ScanComparisonRow {
            fragment: r.fragment,
            particles: r.particles,
            mass: r.mass,
            clusters: 0,
            area_mm2: 0.0,
            scan_mass: 0.0,
            ratio: f64::NAN,
        })
        .collect();
    for c in clusters {
        let (x, y) = c.centroid;
        if let Some(k) = rendered.iter().position(|r| {
            x >= r.x_px as f64
                && x < (r.x_px + r.width_px) as f64
                && y >= r.y_px as f64
                && y < (r.y_px + r.height_px) as f64
        }) {
            rows[k].clusters += 1;
            rows[k].area_mm2 += c.area_px * mm_per_pixel * mm_per_pixel;
        }
    }
    for r in &mut rows {
        r.scan_mass = mass_from_area(r.area_mm2);
        if r.clusters == 1 {
            r.ratio = r.mass / r.scan_mass;
        }
    }
    let matched: Vec<&ScanComparisonRow> = rows.iter().filter(|r| r.clusters == 1).collect();
    let mut ratios: Vec<f64> = matched.iter().map(|r| r.ratio).collect();
    ratios.sort_by(f64::total_cmp);
    let median = if ratios.is_empty() {
        f64::NAN
    } else {
        let m = ratios.len();
        0.5 * (ratios[(m - 1) / 2] + ratios[m / 2])
    };
    let logs: Vec<f64> = ratios.iter().map(|r| r.ln()).collect();
    let mean = logs.iter().sum::<f64>() / logs.len() as f64;
    let std = (logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>()
        / (logs.len().max(2) - 1) as f64)
        .sqrt();
    let (lx, ly): (Vec<f64>, Vec<f64>) = matched
        .iter()
        .map(|r| (r.mass.ln(), r.scan_mass.ln()))
        .unzip();
    let mx = lx.iter().sum::<f64>() / lx.len() as f64;
    let my = ly.iter().sum::<f64>() / ly.len() as f64;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    let summary = ScanComparison {
        fragments: rendered.len(),
        clusters: clusters.len(),
        matched: matched.len(),
        median_ratio: median,
        log_ratio_std: std,
        log_slope: sxy / sxx,
    };
    (rows, summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::label_clusters;

    /// Three fragments (a lone particle, a pair, a row of three) drawn apart:
    /// the scanner finds exactly three clusters, each in its own box, with
    /// the coverage area of the union of its discs.
    #[test]
    fn fragments_are_drawn_apart_and_found_one_by_one() {
        let r = 0.25e-3;
        let mut particles = vec![ProjectedParticle {
            x: 0.0,
            y: 0.0,
            radius: r,
            fragment: 2,
        }];
        for k in 0..2 {
            particles.push(ProjectedParticle {
                x: 1e-3 + 1.8 * r * k as f64,
                y: 0.0,
                radius: r,
                fragment: 1,
            });
        }
        for k in 0..3 {
            particles.push(ProjectedParticle {
                x: 1.8 * r * k as f64,
                y: 2e-3 + 0.5 * r * k as f64,
                radius: r,
                fragment: 0,
            });
        }
        let masses = [3.0, 2.0, 1.0];
        let options = RenderOptions::default();
        let (image, rendered) = render_fragments(&particles, &masses, &options).unwrap();
        assert_eq!(rendered.len(), 3);
        assert_eq!(
            rendered.iter().map(|r| r.particles).collect::<Vec<_>>(),
            [3, 2, 1]
        );
        let clusters = label_clusters(&image, 0.5, 4);
        assert_eq!(clusters.len(), 3);
        let (rows, summary) = compare(&rendered, &clusters, options.mm_per_pixel);
        assert_eq!(summary.matched, 3);
        // The lone particle: a disc of radius 12.5 px, area π r² within 0.5 %.
        let disc = std::f64::consts::PI * (0.25f64 / 0.02).powi(2) * 0.02 * 0.02;
        assert!(
            (rows[2].area_mm2 / disc - 1.0).abs() < 0.005,
            "{:?}",
            rows[2]
        );
        // More particles, more area.
        assert!(rows[0].area_mm2 > rows[1].area_mm2 && rows[1].area_mm2 > rows[2].area_mm2);
    }
}
