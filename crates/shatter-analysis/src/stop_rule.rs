//! The stop rule's effect on the impact's fragments (docs/experiments.md,
//! "The stop rule"): from runs that went on well past the contact (a large
//! `run.quiet_steps`, recorded with `output.fragment_interval`), the fragments
//! at the end of the contact, at chosen later times and at the end, and the
//! breaking rate against the time after the contact.
//!
//! # Model
//! The end of the contact is the end of the main plate-force pulse: the first
//! `timeseries.csv` row after the force maximum whose force is at most
//! [`PULSE_END_FRACTION`] of it (debris that keeps touching the plate is
//! ignored). The fragments at a time t are those of the first
//! `fragment_history.csv` row at or after t. The breaking rate in a bin is
//! the number of beams broken in it divided by its width, from the
//! `broken_beams` column of `timeseries.csv`.

use std::path::Path;

use serde::Serialize;
use shatter_io::column;
use shatter_io::schema::{FragmentHistoryRow, ImpactTimeseriesRow, Row, read_rows};

use crate::error::AnalysisError;
use crate::input::{Run, format_error, read_columns};
use crate::order_parameter::radius_label;
use crate::plot::{Figure, Panel, Series};
use crate::points::{MeanSe, group_points};

pub use shatter_core::events::{PULSE_END_FRACTION, pulse_end};

/// One row of `fragment_history.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistoryRow {
    pub time: f64,
    pub fragments: f64,
    pub m_max_over_m_tot: f64,
    pub mean_mass_over_m_tot: f64,
}

/// The fragments of one run at the end of the contact, at each requested
/// time and at the end of the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StopRuleRun {
    pub source: String,
    pub radius: f64,
    pub velocity: f64,
    pub seed: u64,
    /// End of the contact pulse (s).
    pub contact_end: f64,
    /// Label of the moment: `contact_end`, `t=2.000e-4`, …, `end` (a requested
    /// time past the end of the run is left out).
    pub moment: String,
    /// Time of the fragment_history row used (s).
    pub time: f64,
    pub fragments: f64,
    pub m_max_over_m_tot: f64,
    pub mean_mass_over_m_tot: f64,
    /// Beams broken by then.
    pub broken_beams: f64,
}

/// The breaking rate after the contact, averaged over the runs of a point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BreakRateRow {
    pub source: String,
    pub radius: f64,
    pub velocity: f64,
    pub runs: usize,
    /// Bin centre, time after the end of the contact (s).
    pub time_after_contact: f64,
    /// Mean breaks per second in the bin, and its standard error.
    pub rate: f64,
    pub rate_err: f64,
}

/// The fragment history of a run directory.
pub fn read_history(dir: &Path) -> Result<Vec<HistoryRow>, AnalysisError> {
    Ok(read_rows::<FragmentHistoryRow>(dir)?
        .into_iter()
        .map(|r| HistoryRow {
            time: r.time,
            fragments: r.fragments as f64,
            m_max_over_m_tot: r.m_max_over_m_tot,
            mean_mass_over_m_tot: r.mean_mass_over_m_tot,
        })
        .collect())
}

/// Per run: the fragments at the end of the contact, at each of `times` (s)
/// and at the end; and per point, the breaking rate in bins of `bin` (s)
/// after the end of the contact.
pub fn stop_rule(
    runs: &[Run],
    times: &[f64],
    bin: f64,
) -> Result<(Vec<StopRuleRun>, Vec<BreakRateRow>), AnalysisError> {
    let mut rows = Vec::new();
    let mut rates_per_run: Vec<Vec<f64>> = Vec::new();
    for run in runs {
        // runs before healing lack the last columns of ImpactTimeseriesRow
        let series = run.dir.join(ImpactTimeseriesRow::FILE);
        let cols = read_columns(
            &series,
            &[
                column!(ImpactTimeseriesRow, "time"),
                column!(ImpactTimeseriesRow, "broken_beams"),
                column!(ImpactTimeseriesRow, "plate_force"),
            ],
        )?;
        let (t, broken, force) = (&cols[0], &cols[1], &cols[2]);
        let end = pulse_end(t, force, PULSE_END_FRACTION)
            .ok_or_else(|| format_error(&series, "no rows"))?;
        let history = read_history(&run.dir)?;
        if history.is_empty() {
            return Err(format_error(
                &run.dir.join(FragmentHistoryRow::FILE),
                "no rows: run with output.fragment_interval > 0",
            ));
        }
        let broken_at = |time: f64| {
            let i = t.partition_point(|x| *x <= time);
            if i == 0 { 0.0 } else { broken[i - 1] }
        };
        let at = |time: f64| {
            *history
                .iter()
                .find(|h| h.time >= time - 1e-12)
                .unwrap_or(history.last().expect("not empty"))
        };
        let mut moments: Vec<(String, HistoryRow)> = vec![("contact_end".into(), at(end))];
        let run_end = history.last().expect("not empty").time;
        // a time past the end of the run has no state of its own: only "end"
        for &time in times.iter().filter(|t| **t <= run_end + 1e-12) {
            moments.push((format!("t={time:.3e}"), at(time)));
        }
        moments.push(("end".into(), *history.last().expect("not empty")));
        for (moment, h) in moments {
            rows.push(StopRuleRun {
                source: run.source.clone(),
                radius: run.params.radius,
                velocity: run.params.velocity,
                seed: run.summary.seed,
                contact_end: end,
                moment,
                time: h.time,
                fragments: h.fragments,
                m_max_over_m_tot: h.m_max_over_m_tot,
                mean_mass_over_m_tot: h.mean_mass_over_m_tot,
                broken_beams: broken_at(h.time),
            });
        }
        let last = *t.last().unwrap_or(&end);
        // whole bins only; the 1e-9 absorbs the round-off of times like 7e-5 − 3e-5
        let bins = (((last - end) / bin + 1e-9).floor().max(0.0)) as usize;
        rates_per_run.push(
            (0..bins)
                .map(|k| {
                    let a = end + k as f64 * bin;
                    (broken_at(a + bin) - broken_at(a)) / bin
                })
                .collect(),
        );
    }
    let mut rates = Vec::new();
    for p in group_points(runs) {
        let per_run: Vec<&Vec<f64>> = p.runs.iter().map(|&i| &rates_per_run[i]).collect();
        let bins = per_run.iter().map(|r| r.len()).min().unwrap_or(0);
        for k in 0..bins {
            let s = MeanSe::of(&per_run.iter().map(|r| r[k]).collect::<Vec<_>>());
            rates.push(BreakRateRow {
                source: p.source.clone(),
                radius: p.radius,
                velocity: p.velocity,
                runs: s.n,
                time_after_contact: (k as f64 + 0.5) * bin,
                rate: s.mean,
                rate_err: s.se,
            });
        }
    }
    Ok((rows, rates))
}

/// The breaking rate against the time after the contact (log rate), one curve
/// per point.
pub fn plot_break_rate(rates: &[BreakRateRow]) -> Figure {
    let mut panel = Panel {
        title: "Breaking rate after the end of the contact".into(),
        x_label: "time after the contact (us)".into(),
        y_label: "breaks per second".into(),
        y_log: true,
        ..Panel::default()
    };
    let mut keys: Vec<(f64, f64)> = Vec::new();
    for r in rates {
        if !keys.contains(&(r.radius, r.velocity)) {
            keys.push((r.radius, r.velocity));
        }
    }
    for (radius, velocity) in keys {
        let pts: Vec<&BreakRateRow> = rates
            .iter()
            .filter(|r| r.radius == radius && r.velocity == velocity && r.rate > 0.0)
            .collect();
        panel.series.push(Series::line_points(
            format!("{}, v0 = {velocity} m/s", radius_label(radius)),
            pts.iter()
                .map(|r| (r.time_after_contact * 1e6, r.rate))
                .collect(),
            pts.iter().map(|r| r.rate_err).collect(),
        ));
    }
    Figure::single(panel)
}
