//! Whether the plate drives the crack after the peak (docs/experiments.md A1,
//! "Quasi-static check"): the phase after the fracture peak, t_tot − t_peak,
//! over runs of the same bar at two or more plate speeds v₀.
//!
//! If the growth after the peak follows the plate (stable, displacement
//! controlled), the crack reaches each depth at the same plate travel
//! δ = v₀ (t − t_peak) whatever v₀, so the phase lasts T ∝ 1/v₀: doubling v₀
//! halves it. If it is set by inertia or by a viscous relaxation, T does not
//! scale so (T independent of v₀ for a dynamic crack). For each pair of
//! neighbouring speeds v_lo < v_hi of a group (limit, m) the check gives the
//! ratio R = T̄(v_lo) / T̄(v_hi) of the mean phases, the 1/v₀ expectation
//! v_hi / v_lo, their relative deviation, and the exponent p of T ∝ v₀^p
//! (1/v₀: p = −1). The bar passes when |R / (v_hi/v_lo) − 1| ≤ 0.25.
//!
//! Only runs ended by the source's rules (`cut_through` or `relaxed`) count:
//! a run cut at `max_time`, interrupted or escaped has no t_tot.

use serde::Serialize;

use crate::bend_input::BendRun;
use crate::points::MeanSe;

/// The tolerance of the 1/v₀ check on the ratio of the mean phases.
pub const QUASI_STATIC_TOLERANCE: f64 = 0.25;

/// Stop reasons of runs that ended as the source's runs end: the crack cut
/// the bar through, or the bar relaxed (docs/model.md §2.5, stop rule).
pub const SOURCE_ENDS: [&str; 2] = ["cut_through", "relaxed"];

/// One (limit, m, v₀) of the check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseRow {
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// Plate speed v₀ (m/s).
    pub plate_velocity: f64,
    /// Runs ended by the source's rules, which count.
    pub runs: usize,
    /// Runs left out (ended otherwise).
    pub left_out: usize,
    /// Mean phase after the peak, t_tot − t_peak (s), and its standard error.
    pub phase: f64,
    pub phase_err: f64,
    /// Mean plate travel over that phase, v₀ (t_tot − t_peak) (m), and its
    /// standard error.
    pub travel: f64,
    pub travel_err: f64,
}

/// One pair of neighbouring speeds of a group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseRatioRow {
    /// Limit.
    pub limit: String,
    /// Weibull exponent m.
    pub weibull_shape: f64,
    /// The slower and the faster plate speed (m/s).
    pub v_low: f64,
    pub v_high: f64,
    /// R = T̄(v_low) / T̄(v_high) and its error (standard errors propagated).
    pub ratio: f64,
    pub ratio_err: f64,
    /// What 1/v₀ gives: v_high / v_low.
    pub expected: f64,
    /// R / expected − 1.
    pub deviation: f64,
    /// p of T ∝ v₀^p from the two means (1/v₀: −1) and its error.
    pub exponent: f64,
    pub exponent_err: f64,
    /// |deviation| ≤ [`QUASI_STATIC_TOLERANCE`].
    pub plate_driven: bool,
}

/// The check over a set of runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct QuasiStaticAnalysis {
    /// Per (limit, m, v₀), sorted by limit, m, v₀.
    pub phases: Vec<PhaseRow>,
    /// Per neighbouring pair of speeds of a (limit, m) with two or more.
    pub ratios: Vec<PhaseRatioRow>,
}

/// Whether two plate speeds are the same (relative 10⁻⁶: v₀ is recovered as
/// the plate travel over the time at the peak, exact to round-off).
fn same_speed(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs())
}

/// The phase after the peak of one run, if it ended by the source's rules.
fn phase_of(run: &BendRun) -> Option<f64> {
    if !SOURCE_ENDS.contains(&run.stop_reason.as_str()) {
        return None;
    }
    let t = run.last_break_time? - run.peak_time;
    (t.is_finite() && t >= 0.0).then_some(t)
}

/// The quasi-static check of the runs (module docs).
pub fn quasi_static(runs: &[BendRun]) -> QuasiStaticAnalysis {
    // (limit, m, v0) -> (phases, left out)
    let mut keys: Vec<(String, f64, f64, Vec<f64>, usize)> = Vec::new();
    for run in runs.iter().filter(|r| r.plate_velocity.is_finite()) {
        let v = run.plate_velocity;
        let k = match keys.iter().position(|(l, m, u, _, _)| {
            *l == run.limit && crate::points::same_value(*m, run.weibull_shape) && same_speed(*u, v)
        }) {
            Some(k) => k,
            None => {
                keys.push((run.limit.clone(), run.weibull_shape, v, Vec::new(), 0));
                keys.len() - 1
            }
        };
        match phase_of(run) {
            Some(t) => keys[k].3.push(t),
            None => keys[k].4 += 1,
        }
    }
    keys.sort_by(|a, b| {
        a.0.cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
    });
    let phases: Vec<PhaseRow> = keys
        .iter()
        .map(|(limit, m, v, ts, left_out)| {
            let t = MeanSe::of(ts);
            PhaseRow {
                limit: limit.clone(),
                weibull_shape: *m,
                plate_velocity: *v,
                runs: ts.len(),
                left_out: *left_out,
                phase: t.mean,
                phase_err: t.se,
                travel: v * t.mean,
                travel_err: v * t.se,
            }
        })
        .collect();
    let mut ratios = Vec::new();
    for w in phases.windows(2) {
        let (lo, hi) = (&w[0], &w[1]);
        if lo.limit != hi.limit
            || !crate::points::same_value(lo.weibull_shape, hi.weibull_shape)
            || lo.runs == 0
            || hi.runs == 0
        {
            continue;
        }
        ratios.push(ratio_row(lo, hi));
    }
    QuasiStaticAnalysis { phases, ratios }
}

/// R = T̄_lo / T̄_hi with relative errors added in quadrature, and
/// p = ln(T̄_hi / T̄_lo) / ln(v_hi / v_lo).
fn ratio_row(lo: &PhaseRow, hi: &PhaseRow) -> PhaseRatioRow {
    let ratio = lo.phase / hi.phase;
    let rel = ((lo.phase_err / lo.phase).powi(2) + (hi.phase_err / hi.phase).powi(2)).sqrt();
    let expected = hi.plate_velocity / lo.plate_velocity;
    let deviation = ratio / expected - 1.0;
    let log_speeds = expected.ln();
    PhaseRatioRow {
        limit: lo.limit.clone(),
        weibull_shape: lo.weibull_shape,
        v_low: lo.plate_velocity,
        v_high: hi.plate_velocity,
        ratio,
        ratio_err: ratio * rel,
        expected,
        deviation,
        exponent: -ratio.ln() / log_speeds,
        exponent_err: rel / log_speeds,
        plate_driven: deviation.abs() <= QUASI_STATIC_TOLERANCE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn run(v: f64, seed: u64, peak: f64, last: Option<f64>, stop: &str) -> BendRun {
        BendRun {
            dir: PathBuf::new(),
            source: "test".into(),
            run: format!("v{v}-s{seed}"),
            seed,
            limit: "bending".into(),
            weibull_shape: 3.0,
            cell_size: 1e-3,
            length: 0.05,
            depth: 0.025,
            dt: 1e-8,
            t_corr: 1e-6,
            correlation_steps: 100.0,
            peak_force: 1e3,
            peak_time: peak,
            peak_step: 0,
            damage_before_peak: 0.2,
            interface_beams: 50,
            stop_reason: stop.into(),
            last_break_time: last,
            half_height_step: None,
            half_height_time: None,
            load_transfer_time: None,
            plate_velocity: v,
        }
    }

    /// Phases that follow the plate (same travel 0.5 mm after the peak at
    /// every speed, with ±10 % scatter) halve when v₀ doubles: R = 2, p = −1.
    #[test]
    fn a_plate_driven_phase_halves_at_twice_the_speed() {
        let mut runs = Vec::new();
        for (seed, f) in [(1, 0.9), (2, 1.0), (3, 1.1)] {
            for v in [0.5, 1.0] {
                let t_peak = 2e-3 / v;
                runs.push(run(v, seed, t_peak, Some(t_peak + f * 5e-4 / v), "relaxed"));
            }
        }
        let a = quasi_static(&runs);
        assert_eq!(a.phases.len(), 2);
        assert!((a.phases[0].travel - 5e-4).abs() < 1e-12);
        assert!((a.phases[1].travel - 5e-4).abs() < 1e-12);
        let r = &a.ratios[0];
        assert!((r.ratio - 2.0).abs() < 1e-9, "{r:?}");
        assert!((r.exponent + 1.0).abs() < 1e-9, "{r:?}");
        assert!(r.deviation.abs() < 1e-9 && r.plate_driven);
        // Errors: 10 % scatter over 3 runs at each speed, ≈ 5.8 % each.
        let rel = (0.1 / 3f64.sqrt()) * 2f64.sqrt();
        assert!((r.ratio_err / r.ratio - rel).abs() < 1e-9, "{r:?}");
    }

    /// A crack that runs in a time set by inertia (the same 1 ms at either
    /// speed) gives R = 1, p = 0, and fails the check; so does R = 1.25
    /// (outside 25 % of 2) while R = 1.6 passes.
    #[test]
    fn a_dynamic_phase_fails_the_check() {
        let cases = [
            (1e-3, 1e-3, false),
            (1.25e-3, 1e-3, false),
            (1.6e-3, 1e-3, true),
        ];
        for (t_slow, t_fast, passes) in cases {
            let runs = vec![
                run(0.5, 1, 4e-3, Some(4e-3 + t_slow), "cut_through"),
                run(1.0, 1, 2e-3, Some(2e-3 + t_fast), "relaxed"),
            ];
            let a = quasi_static(&runs);
            let r = &a.ratios[0];
            assert!((r.ratio - t_slow / t_fast).abs() < 1e-9);
            assert_eq!(r.plate_driven, passes, "{r:?}");
            assert!(r.ratio_err.is_nan(), "one run per speed has no error");
        }
    }

    /// Runs not ended by the source's rules are counted as left out, and a
    /// group with a single speed has no ratio.
    #[test]
    fn runs_cut_short_are_left_out() {
        let runs = vec![
            run(0.5, 1, 4e-3, Some(6e-3), "relaxed"),
            run(0.5, 2, 4e-3, Some(9e-3), "max_time"),
            run(0.5, 3, 4e-3, None, "interrupted"),
            run(1.0, 1, 2e-3, Some(3e-3), "escaped"),
        ];
        let a = quasi_static(&runs);
        assert_eq!(a.phases.len(), 2);
        assert_eq!((a.phases[0].runs, a.phases[0].left_out), (1, 2));
        assert_eq!((a.phases[1].runs, a.phases[1].left_out), (0, 1));
        assert!(a.ratios.is_empty(), "no counted run at 1 m/s");
        assert!((a.phases[0].phase - 2e-3).abs() < 1e-15);
    }
}
