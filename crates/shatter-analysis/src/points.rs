//! Grouping runs into points (R, v₀) and averaging over seeds.
//!
//! Every table of docs/experiments.md part B has one row per point: the runs with the
//! same sample radius R and impact velocity v₀, whatever their seed or campaign.
//! Averages come with the standard error over those runs, s/√n with s the sample
//! standard deviation (NaN for a single run).

use crate::input::Run;

/// Mean and standard error of the mean of a set of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanSe {
    /// Arithmetic mean (NaN for no values).
    pub mean: f64,
    /// s/√n with s² = Σ(x − x̄)²/(n − 1); NaN for n < 2.
    pub se: f64,
    /// Number of values.
    pub n: usize,
}

impl MeanSe {
    /// Mean and standard error of `values`.
    pub fn of(values: &[f64]) -> MeanSe {
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let se = if n >= 2 {
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            (var / n as f64).sqrt()
        } else {
            f64::NAN
        };
        MeanSe { mean, se, n }
    }
}

/// The runs of one point (R, v₀).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// Indices of its runs in the slice given to [`group_points`].
    pub runs: Vec<usize>,
    /// The distinct sources of its runs, joined by `;`.
    pub source: String,
}

/// Whether two parameters are the same grid value (relative 1e-9, so that
/// values written and read back through decimal text still match).
pub fn same_value(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Groups runs by (R, v₀), sorted by R then v₀.
pub fn group_points(runs: &[Run]) -> Vec<Point> {
    let mut points: Vec<Point> = Vec::new();
    for (i, run) in runs.iter().enumerate() {
        let (r, v) = (run.params.radius, run.params.velocity);
        match points
            .iter_mut()
            .find(|p| same_value(p.radius, r) && same_value(p.velocity, v))
        {
            Some(p) => {
                p.runs.push(i);
                if !p.source.split(';').any(|s| s == run.source) {
                    p.source.push(';');
                    p.source.push_str(&run.source);
                }
            }
            None => points.push(Point {
                radius: r,
                velocity: v,
                runs: vec![i],
                source: run.source.clone(),
            }),
        }
    }
    points.sort_by(|a, b| {
        a.radius
            .total_cmp(&b.radius)
            .then(a.velocity.total_cmp(&b.velocity))
    });
    points
}

/// The distinct radii of `points`, ascending.
pub fn radii(points: &[Point]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for p in points {
        if !out.iter().any(|&r| same_value(r, p.radius)) {
            out.push(p.radius);
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// Slices of consecutive equal-radius entries of a table sorted by radius:
/// (radius, index range).
pub fn by_radius<T>(rows: &[T], radius: impl Fn(&T) -> f64) -> Vec<(f64, std::ops::Range<usize>)> {
    let mut out: Vec<(f64, std::ops::Range<usize>)> = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let r = radius(row);
        match out.last_mut() {
            Some((r0, range)) if same_value(*r0, r) => range.end = i + 1,
            _ => out.push((r, i..i + 1)),
        }
    }
    out
}
