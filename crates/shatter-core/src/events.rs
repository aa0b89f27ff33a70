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
