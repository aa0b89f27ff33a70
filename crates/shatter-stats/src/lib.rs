//! Statistics of crackling noise and fragmentation, as pure functions of numbers.
//!
//! The conventions are those of docs/experiments.md ("Statistics conventions"):
//!
//! - [`histogram`]: logarithmically (and linearly) binned probability densities,
//!   normalised so that Σ density·width = 1;
//! - [`powerlaw`]: maximum-likelihood power-law exponents after Clauset, Shalizi &
//!   Newman, SIAM Rev. 51, 661 (2009) ("CSN"), with x_min chosen by the
//!   Kolmogorov–Smirnov distance, bootstrap confidence intervals and the
//!   semi-parametric goodness-of-fit p-value;
//! - [`fit`](mod@fit): nonlinear least squares (Levenberg–Marquardt) with parameter
//!   covariances, and the functional forms of docs/experiments.md with automatic starts;
//! - [`collapse`](mod@collapse): automatic data collapse by minimising the Houdayer–Hartmann /
//!   Bhattacharjee–Seno quality measure;
//! - [`fss`]: finite-size scaling of docs/experiments.md B3 as wrappers over the above.
//!
//! Nothing here knows about particles or beams. Every random number comes from a
//! seeded [`rand_xoshiro::Xoshiro256PlusPlus`] stream per bootstrap replica
//! (see [`rng`]), so results do not depend on the number of threads.

// `!(x > 0.0)` is how this crate rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod collapse;
pub mod error;
pub mod fit;
pub mod fss;
pub mod histogram;
mod linalg;
pub mod optimize;
pub mod powerlaw;
pub mod rng;
pub mod special;

pub use collapse::{
    CollapseErrors, CollapseForm, CollapseOptions, CollapseResult, Curve, collapse, collapse_with,
};
pub use error::StatsError;
pub use fit::{FitResult, fit};
pub use histogram::{Bin, linear_binned_density, log_binned_density, log_binned_density_discrete};
pub use powerlaw::{PowerLawFit, PowerLawOptions, XMin};
