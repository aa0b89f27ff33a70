//! The beam breaking rules (docs/model.md §1.2 brittle, §4 plastic) and the beam
//! thresholds, fixed or Weibull-distributed.
//!
//! Pure functions of the beam's strain and end rotations, shared by the 2D and 3D
//! models and the tests.

use crate::events::BreakMode;
use crate::rng::{RngCore, weibull};
use serde::{Deserialize, Serialize};

/// Which breaking rule decides the fate of a beam.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BreakRule {
    /// (ε/ε_th)² + Θ/Θ_th ≥ 1, only for a stretched beam (docs/model.md §1.2).
    #[default]
    Brittle,
    /// ε|ε|/ε_th² + Θ/Θ_th ≥ 1 for every sign of ε (docs/model.md §4).
    Plastic,
}

/// The strain term of the rule: (ε/ε_th)² (brittle, ε > 0) or ε|ε|/ε_th²
/// (plastic, negative in compression).
#[inline]
fn strain_term(rule: BreakRule, strain: f64, strain_th: f64) -> f64 {
    let s = strain / strain_th;
    match rule {
        BreakRule::Brittle => s * s,
        BreakRule::Plastic => s * s.abs(),
    }
}

/// The breaking index of a beam: it breaks when the index reaches 1.
///
/// # Model
/// With ε = (l − l₀)/l₀ the axial strain (dimensionless), Θ = max(|Θ_i|, |Θ_j|)
/// the larger end rotation relative to the beam axis (rad), and the beam's
/// thresholds ε_th > 0, Θ_th > 0 (rad):
///
/// - brittle (docs/model.md §1.2): (ε/ε_th)² + Θ/Θ_th for ε > 0. A compressed or
///   unstrained beam (ε ≤ 0) never breaks under this rule; its index is defined
///   as 0 (finite, and "no damage", whatever Θ is).
/// - plastic (docs/model.md §4): ε|ε|/ε_th² + Θ/Θ_th for every ε; compression lowers
///   the index, so a compressed beam fails only by bending/shear, later the more
///   it is compressed.
///
/// `theta_max` is expected ≥ 0 (pass the maximum of the absolute end rotations).
#[inline]
pub fn breaking_index(
    rule: BreakRule,
    strain: f64,
    theta_max: f64,
    strain_th: f64,
    theta_th: f64,
) -> f64 {
    if rule == BreakRule::Brittle && strain <= 0.0 {
        return 0.0;
    }
    strain_term(rule, strain, strain_th) + theta_max / theta_th
}

/// Whether the beam breaks in this step: [`breaking_index`] ≥ 1 (docs/model.md §1.2, §4).
#[inline]
pub fn breaks(rule: BreakRule, strain: f64, theta_max: f64, strain_th: f64, theta_th: f64) -> bool {
    breaking_index(rule, strain, theta_max, strain_th, theta_th) >= 1.0
}

/// Which term of the rule is the larger, for the break event (docs/model.md §1.2):
/// `Stretch` when the strain term ((ε/ε_th)², or ε|ε|/ε_th² for the plastic rule)
/// exceeds the bending term Θ/Θ_th, `Bend` otherwise (ties included, so a
/// compressed beam under the plastic rule always reports `Bend`).
#[inline]
pub fn dominant_mode(
    strain: f64,
    theta_max: f64,
    strain_th: f64,
    theta_th: f64,
    rule: BreakRule,
) -> BreakMode {
    if strain_term(rule, strain, strain_th) > theta_max / theta_th {
        BreakMode::Stretch
    } else {
        BreakMode::Bend
    }
}

/// How each beam gets its thresholds ε_th (dimensionless) and Θ_th (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Thresholds {
    /// The same thresholds for every beam.
    Fixed { strain: f64, theta: f64 },
    /// ε_th and Θ_th drawn independently from Weibull distributions with scales
    /// `strain_scale`, `theta_scale` (rad) and the common shape (Weibull exponent)
    /// `shape` (docs/model.md §1.2).
    Weibull {
        strain_scale: f64,
        theta_scale: f64,
        shape: f64,
    },
}

impl Thresholds {
    /// The thresholds (ε_th, Θ_th) of one beam. Weibull: ε_th first, then Θ_th,
    /// two numbers from `rng`; Fixed draws nothing.
    ///
    /// # Model
    /// p(x) = (m/λ)(x/λ)^(m−1) exp(−(x/λ)^m), sampled by the inverse CDF
    /// ([`crate::rng::weibull`]), docs/model.md §1.2.
    pub fn draw<R: RngCore>(&self, rng: &mut R) -> (f64, f64) {
        match *self {
            Thresholds::Fixed { strain, theta } => (strain, theta),
            Thresholds::Weibull {
                strain_scale,
                theta_scale,
                shape,
            } => {
                let strain = weibull(rng, strain_scale, shape);
                let theta = weibull(rng, theta_scale, shape);
                (strain, theta)
            }
        }
    }
}
