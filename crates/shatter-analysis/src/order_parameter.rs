//! docs/experiments.md B1: the order parameter ⟨M_max/M_tot⟩ and the second largest
//! fragment ⟨M_2nd/M_tot⟩ versus v₀, for each sample radius R.

use serde::Serialize;

use crate::input::Run;
use crate::plot::{Figure, Legend, Panel, Series, short_number};
use crate::points::{MeanSe, by_radius, group_points};

/// One point (R, v₀) of B1, averaged over its runs (seeds).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderParameterRow {
    /// Campaign(s) or run directory the runs came from.
    pub source: String,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    /// Number of runs averaged.
    pub runs: usize,
    /// ⟨M_max/M_tot⟩.
    pub m_max_over_m_tot: f64,
    /// Its standard error over the runs.
    pub m_max_over_m_tot_err: f64,
    /// ⟨M_2nd/M_tot⟩.
    pub m_second_over_m_tot: f64,
    /// Its standard error over the runs.
    pub m_second_over_m_tot_err: f64,
}

/// B1 rows, sorted by R then v₀: ⟨M_max/M_tot⟩ and ⟨M_2nd/M_tot⟩ = (1/n) Σ over
/// the n runs of each point, with standard errors s/√n.
pub fn order_parameter(runs: &[Run]) -> Vec<OrderParameterRow> {
    group_points(runs)
        .into_iter()
        .map(|p| {
            let max: Vec<f64> = p
                .runs
                .iter()
                .map(|&i| runs[i].summary.m_max_over_m_tot)
                .collect();
            let second: Vec<f64> = p
                .runs
                .iter()
                .map(|&i| runs[i].summary.m_second_over_m_tot)
                .collect();
            let (max, second) = (MeanSe::of(&max), MeanSe::of(&second));
            OrderParameterRow {
                source: p.source,
                radius: p.radius,
                velocity: p.velocity,
                runs: max.n,
                m_max_over_m_tot: max.mean,
                m_max_over_m_tot_err: max.se,
                m_second_over_m_tot: second.mean,
                m_second_over_m_tot_err: second.se,
            }
        })
        .collect()
}

/// Label of a radius in legends, in mm.
pub(crate) fn radius_label(radius: f64) -> String {
    format!("R = {} mm", short_number(radius * 1e3))
}

/// Two panels: ⟨M_max/M_tot⟩(v₀) and ⟨M_2nd/M_tot⟩(v₀), one curve per R
/// (log v₀ axis: the sweeps span decades of velocity or are dense near v_c).
pub fn plot_order_parameter(rows: &[OrderParameterRow]) -> Figure {
    let mut max = Panel {
        title: "B1 largest fragment".into(),
        x_label: "v0 (m/s)".into(),
        y_label: "<M_max/M_tot>".into(),
        x_log: true,
        legend: Legend::LowerLeft,
        ..Panel::default()
    };
    let mut second = Panel {
        title: "B1 second largest fragment".into(),
        y_label: "<M_2nd/M_tot>".into(),
        legend: Legend::UpperLeft,
        ..max.clone()
    };
    for (r, range) in by_radius(rows, |row| row.radius) {
        let rows = &rows[range];
        let v: Vec<f64> = rows.iter().map(|row| row.velocity).collect();
        max.series.push(Series::line_points(
            radius_label(r),
            v.iter()
                .zip(rows)
                .map(|(&v, row)| (v, row.m_max_over_m_tot))
                .collect(),
            rows.iter().map(|row| row.m_max_over_m_tot_err).collect(),
        ));
        second.series.push(Series::line_points(
            radius_label(r),
            v.iter()
                .zip(rows)
                .map(|(&v, row)| (v, row.m_second_over_m_tot))
                .collect(),
            rows.iter().map(|row| row.m_second_over_m_tot_err).collect(),
        ));
    }
    Figure {
        panels: vec![max, second],
    }
}
