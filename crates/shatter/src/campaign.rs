//! Campaigns: a grid of configs × seeds run as many independent run
//! directories (`shatter sweep`), gathered into one tidy table
//! (`shatter collect`). The file format, the directory layout and the resume
//! rules are described in `campaigns/README.md`.
//!
//! A campaign is reproducible because the manifest written at its start fixes
//! every point (its config overrides and seed), and resumable because a point's
//! run directory appears under its final name only once the run is complete.

mod collect;
mod cost;
mod experiment;
mod layout;
mod manifest;
mod slurm;
mod spec;
mod sweep;

pub use collect::{CollectArgs, collect};
pub use spec::Campaign;
pub use sweep::{SweepArgs, sweep};
