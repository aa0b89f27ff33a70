//! Fiber bundle models (docs/model.md §5): the mean-field reference of shatter.
//!
//! N parallel fibers, linear elastic with unit stiffness (E = 1, so a fiber's
//! stress equals its strain), each breaking irreversibly when its stress reaches
//! its threshold. Thresholds come from [`Thresholds`] (Weibull or uniform).
//!
//! - [`els`]: quasi-static load-controlled loading with equal (global) load
//!   sharing, exact by a sort and one scan.
//! - [`lls`]: the same loading with local load sharing on a 1D ring.
//! - [`strain`]: strain-controlled loading, σ(ε) = [1 − P(ε)] E ε, its peak and
//!   the analytic curves.
//!
//! Loads are always the external load **per fiber**, σ = F / N, so that bundles
//! of different sizes compare directly.
//!
//! ```
//! use shatter_core::rng::Streams;
//! use shatter_fbm::{Thresholds, els};
//!
//! let thresholds = Thresholds::weibull(1.0, 3.0).unwrap();
//! let mut x = thresholds.sample(10_000, &mut Streams::new(7).stream("thresholds"));
//! shatter_fbm::sort_thresholds(&mut x);
//! let avalanches = els::avalanches_sorted(&x);
//! assert_eq!(avalanches.iter().map(|a| a.size).sum::<usize>(), 10_000);
//! ```

pub mod els;
pub mod lls;
pub mod strain;
mod thresholds;

use serde::{Deserialize, Serialize};

pub use thresholds::{FbmError, Thresholds};

/// Name of the random stream the thresholds are drawn from (docs/model.md §1.4).
pub const THRESHOLD_STREAM: &str = "thresholds";

/// One avalanche of a quasi-static load-controlled run: the fibers that break at
/// one value of the external load, the first because the load was raised to its
/// threshold, the others because of the load it and its successors shed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Avalanche {
    /// Position in the run, 0 for the first.
    pub index: usize,
    /// Number of fibers broken, Δ ≥ 1.
    pub size: usize,
    /// External load per fiber σ = F / N that triggered it.
    pub load: f64,
    /// Intact fibers left after it (0 for the avalanche of global failure).
    pub intact: usize,
}

/// How the load of a broken fiber is redistributed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sharing {
    /// Equal (global) load sharing: to all intact fibers alike.
    Els,
    /// Local load sharing on a 1D ring: to the nearest intact neighbours.
    Lls,
}

impl Sharing {
    /// The name used on the command line and in output files.
    pub fn name(self) -> &'static str {
        match self {
            Sharing::Els => "els",
            Sharing::Lls => "lls",
        }
    }
}

/// Sorts thresholds in increasing order (NaN last, though [`Thresholds`] never
/// draws one), the form [`els`] and [`strain`] work on.
pub fn sort_thresholds(thresholds: &mut [f64]) {
    thresholds.sort_unstable_by(f64::total_cmp);
}
