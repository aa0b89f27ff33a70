//! Semantic validation of configurations: each model's config reports every
//! value it refuses, by its dotted key, so that the loader can point at the file
//! and line (docs/architecture.md, "Conventions": errors are for people).

/// One refused value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Invalid {
    /// Dotted key, e.g. `material.particle_poisson_ratio`.
    pub key: String,
    /// The value as written, e.g. `0.7`.
    pub value: String,
    /// What is allowed, e.g. `a number in (-1, 0.5)`.
    pub allowed: String,
}

impl Invalid {
    pub fn new(key: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        Invalid {
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// A configuration that can check its own values after deserialisation.
pub trait Validate {
    /// Every refused value; empty when the config is valid.
    fn validate(&self) -> Vec<Invalid>;
}

/// Refuses `value` unless it is finite and > 0.
pub fn positive(out: &mut Vec<Invalid>, key: &str, value: f64) {
    if !(value.is_finite() && value > 0.0) {
        out.push(Invalid::new(key, value, "a finite number > 0"));
    }
}

/// Refuses `value` unless it is finite and >= 0.
pub fn non_negative(out: &mut Vec<Invalid>, key: &str, value: f64) {
    if !(value.is_finite() && value >= 0.0) {
        out.push(Invalid::new(key, value, "a finite number >= 0"));
    }
}

/// Refuses output limits that would refuse every run: `output.max_snapshots`
/// below 2 (the first and the last state) and `output.max_rows` below 1.
pub fn output_limits(out: &mut Vec<Invalid>, max_snapshots: u64, max_rows: u64) {
    if max_snapshots < 2 {
        out.push(Invalid::new(
            "output.max_snapshots",
            max_snapshots,
            "an integer >= 2 (the first and the last state)",
        ));
    }
    if max_rows < 1 {
        out.push(Invalid::new("output.max_rows", max_rows, "an integer >= 1"));
    }
}

/// Refuses a Poisson ratio outside (−1, 0.5), the range of an isotropic elastic solid.
pub fn poisson_ratio(out: &mut Vec<Invalid>, key: &str, value: f64) {
    if !(value > -1.0 && value < 0.5) {
        out.push(Invalid::new(key, value, "a number in (-1, 0.5)"));
    }
}
