//! Distributions of fiber thresholds.

use serde::{Deserialize, Serialize};
use shatter_core::rng::{RngCore, Streams, uniform01, weibull};

use crate::THRESHOLD_STREAM;

/// A parameter outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FbmError {
    /// A distribution parameter out of range; names the parameter and the range.
    #[error("{name} = {value} is not allowed: expected {allowed}")]
    Parameter {
        /// The parameter, e.g. `shape`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
}

/// The distribution fiber thresholds are drawn from. A threshold is a breaking
/// strain, equal to the breaking stress since E = 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "lowercase")]
pub enum Thresholds {
    /// Weibull with scale λ and shape m: P(x) = 1 − exp(−(x/λ)^m).
    Weibull {
        /// λ > 0.
        scale: f64,
        /// m > 0.
        shape: f64,
    },
    /// Uniform on [low, high]: P(x) = (x − low)/(high − low).
    Uniform {
        /// 0 ≤ low < high.
        low: f64,
        /// high > low.
        high: f64,
    },
}

impl Thresholds {
    /// Weibull thresholds; scale and shape must be finite and positive.
    pub fn weibull(scale: f64, shape: f64) -> Result<Thresholds, FbmError> {
        let t = Thresholds::Weibull { scale, shape };
        t.validate()?;
        Ok(t)
    }

    /// Uniform thresholds on [low, high], 0 ≤ low < high, both finite.
    pub fn uniform(low: f64, high: f64) -> Result<Thresholds, FbmError> {
        let t = Thresholds::Uniform { low, high };
        t.validate()?;
        Ok(t)
    }

    /// Checks the parameters (a value built directly or deserialized may be bad).
    pub fn validate(&self) -> Result<(), FbmError> {
        let bad = |name, value, allowed| {
            Err(FbmError::Parameter {
                name,
                value,
                allowed,
            })
        };
        match *self {
            Thresholds::Weibull { scale, shape } => {
                if !(scale.is_finite() && scale > 0.0) {
                    return bad("scale", scale, "a finite number > 0");
                }
                if !(shape.is_finite() && shape > 0.0) {
                    return bad("shape", shape, "a finite number > 0");
                }
            }
            Thresholds::Uniform { low, high } => {
                // Negative thresholds would be fibers broken before any load.
                if !(low.is_finite() && low >= 0.0) {
                    return bad("low", low, "a finite number >= 0");
                }
                if !(high.is_finite() && high > low) {
                    return bad("high", high, "a finite number > low");
                }
            }
        }
        Ok(())
    }

    /// The name used on the command line and in output files.
    pub fn name(&self) -> &'static str {
        match self {
            Thresholds::Weibull { .. } => "weibull",
            Thresholds::Uniform { .. } => "uniform",
        }
    }

    /// The cumulative distribution P(x): the probability that a threshold is
    /// below x, i.e. the damage of a bundle under uniform strain x.
    ///
    /// # Model
    /// Weibull: P(x) = 1 − exp(−(x/λ)^m) for x ≥ 0; uniform on [a, b]:
    /// P(x) = (x − a)/(b − a) clamped to [0, 1] (docs/model.md §5).
    #[inline]
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Thresholds::Weibull { scale, shape } => {
                if x <= 0.0 {
                    0.0
                } else {
                    // −expm1 keeps the digits of small P, the weak tail.
                    -(-(x / scale).powf(shape)).exp_m1()
                }
            }
            Thresholds::Uniform { low, high } => ((x - low) / (high - low)).clamp(0.0, 1.0),
        }
    }

    /// Draws one threshold.
    #[inline]
    pub fn draw<R: RngCore>(&self, rng: &mut R) -> f64 {
        match *self {
            Thresholds::Weibull { scale, shape } => weibull(rng, scale, shape),
            Thresholds::Uniform { low, high } => low + (high - low) * uniform01(rng),
        }
    }

    /// Draws `n` thresholds, fiber 0 first.
    pub fn sample<R: RngCore>(&self, n: usize, rng: &mut R) -> Vec<f64> {
        (0..n).map(|_| self.draw(rng)).collect()
    }

    /// Draws `n` thresholds from the run's `thresholds` stream: the bundle of a
    /// seed, the same on every machine.
    pub fn sample_seeded(&self, n: usize, seed: u64) -> Vec<f64> {
        self.sample(n, &mut Streams::new(seed).stream(THRESHOLD_STREAM))
    }
}
