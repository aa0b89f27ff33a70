//! The experiments a campaign can run: the driver's registry
//! ([`crate::driver::EXPERIMENTS`]), so that every experiment the driver
//! runs can be swept.

pub use crate::driver::{EXPERIMENTS, Registered as Experiment};

/// The experiment called `name`.
pub fn find(name: &str) -> Option<&'static Experiment> {
    EXPERIMENTS.iter().find(|e| e.name == name)
}

/// The names of all experiments, for messages: `"impact"`.
pub fn names() -> String {
    EXPERIMENTS
        .iter()
        .map(|e| format!("\"{}\"", e.name))
        .collect::<Vec<_>>()
        .join(", ")
}
