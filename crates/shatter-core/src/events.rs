//! The break event (docs/model.md §1.2): one record per beam that breaks.

use serde::{Deserialize, Serialize};

/// Which term of the breaking rule was the larger at the break.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BreakMode {
    /// The strain term ε|ε|/ε_th² (or (ε/ε_th)²) dominated.
    Stretch,
    /// The bending term max(|Θ_i|, |Θ_j|)/Θ_th dominated.
    Bend,
}

impl BreakMode {
    /// The name written in `breaks.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            BreakMode::Stretch => "stretch",
            BreakMode::Bend => "bend",
        }
    }
}

/// One beam break. Positions in m, time in s, angles in rad, energy in J.
/// 2D models leave `midpoint[2] = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BreakEvent {
    pub step: u64,
    pub time: f64,
    pub beam: u32,
    pub i: u32,
    pub j: u32,
    pub midpoint: [f64; 3],
    pub strain: f64,
    pub theta_i: f64,
    pub theta_j: f64,
    pub mode: BreakMode,
    pub energy: f64,
}

/// The force level, as a fraction of the peak, that ends an impact's force
/// pulse in [`pulse_end`].
pub const PULSE_END_FRACTION: f64 = 1e-3;

/// End of the main force pulse of an impact: the first time at or after the
/// maximum of `force` at which it is at most `fraction` of that maximum; the
/// last time when it never falls that low; `None` without samples.
///
/// # Model
/// A sample that breaks leaves debris on the plate: after the main pulse has
/// returned to (almost) zero, fragments of a few particles keep touching the
/// plate with forces of 10⁻⁴–10⁻³ of the peak for tens of µs. The contact of
/// the sphere is the main pulse, which ends where it meets that level
/// (docs/experiments.md, E3 and "The stop rule").
pub fn pulse_end(time: &[f64], force: &[f64], fraction: f64) -> Option<f64> {
    let n = time.len().min(force.len());
    let k = (0..n).max_by(|&a, &b| force[a].total_cmp(&force[b]))?;
    let level = fraction * force[k];
    (k..n)
        .find(|&i| force[i] <= level)
        .map(|i| time[i])
        .or_else(|| time[..n].last().copied())
}
