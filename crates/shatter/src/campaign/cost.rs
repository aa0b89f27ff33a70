//! What a campaign will cost, before it runs (`shatter sweep --dry-run`).
//!
//! A point costs `bodies × steps × c` CPU seconds. `bodies` and the largest
//! number of steps (`run.max_time` over the time step) follow from its config.
//! Where points of the campaign have finished, their summaries give the two
//! unknowns: `c`, the median CPU seconds per body-step, and the median share
//! of the largest number of steps that a run takes (impacts stop early, when
//! breaking has ceased). Before any point has finished, `c` is the
//! experiment's reference figure (BENCHMARKS.md) and every run is taken to
//! last until `run.max_time`: an upper bound.

use super::layout::Layout;
use super::spec::{Campaign, Point};
use crate::Failure;
use crate::driver::{Measured, Plan};

/// The estimate of a whole campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct CostEstimate {
    /// CPU seconds of the points still to run.
    pub to_run_seconds: f64,
    /// CPU seconds the finished points took.
    pub finished_seconds: f64,
    /// The CPU seconds per body-step used, and from how many finished points (0: the reference figure).
    pub per_body_step: (f64, usize),
    /// The median share of the largest number of steps that finished points
    /// took, and from how many (0: none finished, 1.0 assumed).
    pub step_share: (f64, usize),
}

/// The median of `values` (which it sorts); `None` when empty.
fn median(values: &mut [f64]) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(values[n / 2]),
        _ => Some(0.5 * (values[n / 2 - 1] + values[n / 2])),
    }
}

/// The estimate of `points` of `campaign`, reading the finished ones in `layout`.
pub fn estimate(
    campaign: &Campaign,
    points: &[Point],
    layout: &Layout,
) -> Result<CostEstimate, Failure> {
    let experiment = campaign.experiment;
    let base = campaign.base.as_ref().map(|b| b.path.as_path());
    let mut plans: Vec<Plan> = Vec::with_capacity(points.len());
    for point in points {
        plans.push((experiment.plan)(base, &campaign.sets(point), point.seed)?);
    }
    let measured: Vec<Option<Measured>> = points
        .iter()
        .map(|p| {
            layout
                .is_finished(&p.dir)
                .then(|| (experiment.measured)(&layout.point(&p.dir)))
                .flatten()
        })
        .collect();
    let finished: Vec<(&Plan, &Measured)> = plans
        .iter()
        .zip(&measured)
        .filter_map(|(p, m)| m.as_ref().map(|m| (p, m)))
        .collect();
    let mut rates: Vec<f64> = finished
        .iter()
        .filter(|(_, m)| m.steps > 0.0 && m.bodies > 0.0)
        .map(|(_, m)| m.cpu_seconds / (m.steps * m.bodies))
        .collect();
    let mut shares: Vec<f64> = finished
        .iter()
        .filter(|(p, _)| p.max_steps > 0.0)
        .map(|(p, m)| (m.steps / p.max_steps).min(1.0))
        .collect();
    let per_body_step = match median(&mut rates) {
        Some(c) => (c, rates.len()),
        None => (experiment.cpu_seconds_per_body_step, 0),
    };
    let step_share = median(&mut shares).map_or((1.0, 0), |s| (s, shares.len()));
    let to_run_seconds = plans
        .iter()
        .zip(&measured)
        .filter(|(_, m)| m.is_none())
        .map(|(p, _)| p.bodies * p.max_steps * step_share.0 * per_body_step.0)
        .fold(0.0, |a, b| a + b);
    let finished_seconds = finished.iter().fold(0.0, |a, (_, m)| a + m.cpu_seconds);
    Ok(CostEstimate {
        to_run_seconds,
        finished_seconds,
        per_body_step,
        step_share,
    })
}

impl CostEstimate {
    /// The estimate in a few lines, for `--dry-run`, with the wall time on
    /// `cores` cores (one point per core, `--jobs cores`).
    pub fn describe(&self, cores: usize) -> String {
        let hours = self.to_run_seconds / 3600.0;
        let (c, rate_points) = self.per_body_step;
        let (share, share_points) = self.step_share;
        let rate_source = if rate_points == 0 {
            "the experiment's reference figure, BENCHMARKS.md".to_string()
        } else {
            format!("median of {rate_points} finished points")
        };
        let steps_source = if share_points == 0 {
            "every run to run.max_time, an upper bound until a point has finished".to_string()
        } else {
            format!(
                "{:.0} % of the steps to run.max_time, median of {share_points} finished points",
                100.0 * share
            )
        };
        format!(
            "estimated cost: {} CPU hours for the points to run \
             ({} h on the {cores} cores of this machine with --jobs {cores}); \
             finished points took {} CPU hours\n  \
             at {:.0} ns per body-step ({rate_source}); {steps_source}",
            significant(hours),
            significant(hours / cores as f64),
            significant(self.finished_seconds / 3600.0),
            c * 1e9,
        )
    }
}

/// `x` with three significant digits (at least one decimal): `1234`, `12.3`, `0.00456`.
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x:.1}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(1) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::{median, significant};

    #[test]
    fn three_significant_digits() {
        assert_eq!(significant(1234.5), "1234.5");
        assert_eq!(significant(12.345), "12.3");
        assert_eq!(significant(0.0045678), "0.00457");
        assert_eq!(significant(0.0), "0.0");
    }

    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
    }
}
