//! The configuration of the three-point-bending experiment (docs/model.md §2.5,
//! §2.6).
//!
//! The embedded, commented TOML file `bend_default.toml` is the single source
//! of the defaults: [`BendConfig::default`] parses it, and `shatter config
//! bend` prints it.

use serde::{Deserialize, Serialize};
use shatter_core::breaking::Thresholds;
use shatter_core::integrator::Scheme;
use shatter_core::validate::{Invalid, Validate, non_negative, output_limits, positive};

/// The commented default configuration of the bending experiment.
pub const DEFAULT_TOML: &str = include_str!("bend_default.toml");

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BendConfig {
    pub seed: u64,
    pub bar: BarConfig,
    pub material: MaterialConfig,
    pub contact: ContactConfig,
    pub damping: DampingConfig,
    pub breaking: BreakingConfig,
    pub plates: PlatesConfig,
    pub run: RunConfig,
    pub output: OutputConfig,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarConfig {
    pub length_cells: usize,
    pub depth_cells: usize,
    pub cell_size: f64,
    pub disorder: f64,
    pub thickness: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    pub polygon_youngs_modulus: f64,
    pub beam_youngs_modulus: f64,
    pub beam_shear_modulus: f64,
    pub density: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    pub restitution: f64,
    pub friction_coefficient: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingConfig {
    pub beam_damping_ratio: f64,
    pub background_damping: f64,
    pub background_frame: DampingFrame,
}

/// What the background damping acts on (docs/model.md §2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingFrame {
    /// The motion relative to the bar's rigid-body motion.
    Relative,
    /// The motion of each half of the bar (the polygons on either side of
    /// the weak interface) relative to that half's rigid-body motion.
    Halves,
    /// The lab-frame velocities: −γ_b m v, −γ_b I ω (also drags rigid motion).
    Lab,
}

/// The Weibull scales of the thresholds (docs/experiments.md A2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Limit {
    /// λ_ε = 0.05, λ_Θ = 100°: beams fail by stretching.
    Stretching,
    /// λ_ε = 100, λ_Θ = 1°: beams fail by bending.
    Bending,
    /// `breaking.strain_scale` and `breaking.bend_scale_deg`.
    Explicit,
}

impl Limit {
    /// The name in configs and summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            Limit::Stretching => "stretching",
            Limit::Bending => "bending",
            Limit::Explicit => "explicit",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BreakingConfig {
    pub limit: Limit,
    pub strain_scale: f64,
    pub bend_scale_deg: f64,
    pub weibull_shape: f64,
}

impl BreakingConfig {
    /// The Weibull scales (λ_ε, λ_Θ in rad) of the chosen limit.
    pub fn scales(&self) -> (f64, f64) {
        match self.limit {
            Limit::Stretching => (0.05, 100f64.to_radians()),
            Limit::Bending => (100.0, 1f64.to_radians()),
            Limit::Explicit => (self.strain_scale, self.bend_scale_deg.to_radians()),
        }
    }

    /// The threshold distribution of the interface beams (docs/model.md §1.2).
    pub fn thresholds(&self) -> Thresholds {
        let (strain_scale, theta_scale) = self.scales();
        Thresholds::Weibull {
            strain_scale,
            theta_scale,
            shape: self.weibull_shape,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatesConfig {
    pub side_cells: f64,
    pub support_inset_cells: f64,
    pub youngs_modulus: f64,
    pub velocity: f64,
    /// Coulomb coefficient of the plates' contact with the bar; 0 (default):
    /// frictionless plates that only push.
    #[serde(default)]
    pub friction_coefficient: f64,
    /// Whether the supports get that friction too (default), or only the
    /// loading plate: the bar then rests on rollers and is held sideways at
    /// one point.
    #[serde(default = "yes")]
    pub friction_on_supports: bool,
}

fn yes() -> bool {
    true
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub integrator: Scheme,
    pub steps_per_period: f64,
    pub max_time: f64,
    pub relax_travel_cells: f64,
    pub relax_kinetic_fraction: f64,
    pub stop_force_fraction: f64,
    pub neighbour_skin_cells: f64,
    pub max_memory_gib: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    pub timeseries_interval: f64,
    pub snapshot_interval: f64,
    pub burst_correlation_steps: f64,
    pub max_snapshots: u64,
    pub max_rows: u64,
}

impl Default for BendConfig {
    fn default() -> Self {
        toml::from_str(DEFAULT_TOML).expect("the embedded bend_default.toml is valid")
    }
}

impl Validate for BendConfig {
    fn validate(&self) -> Vec<Invalid> {
        let mut out = Vec::new();
        let b = &self.bar;
        if b.length_cells < 20 {
            out.push(Invalid::new(
                "bar.length_cells",
                b.length_cells,
                "an integer >= 20",
            ));
        }
        if b.depth_cells < 2 {
            out.push(Invalid::new(
                "bar.depth_cells",
                b.depth_cells,
                "an integer >= 2",
            ));
        }
        positive(&mut out, "bar.cell_size", b.cell_size);
        if !(0.0..=1.0).contains(&b.disorder) {
            out.push(Invalid::new(
                "bar.disorder",
                b.disorder,
                "a number in [0, 1]",
            ));
        }
        positive(&mut out, "bar.thickness", b.thickness);

        let m = &self.material;
        positive(
            &mut out,
            "material.polygon_youngs_modulus",
            m.polygon_youngs_modulus,
        );
        positive(
            &mut out,
            "material.beam_youngs_modulus",
            m.beam_youngs_modulus,
        );
        positive(
            &mut out,
            "material.beam_shear_modulus",
            m.beam_shear_modulus,
        );
        positive(&mut out, "material.density", m.density);

        let c = &self.contact;
        if !(c.restitution > 0.0 && c.restitution <= 1.0) {
            out.push(Invalid::new(
                "contact.restitution",
                c.restitution,
                "a number in (0, 1]",
            ));
        }
        non_negative(
            &mut out,
            "contact.friction_coefficient",
            c.friction_coefficient,
        );

        let d = &self.damping;
        if !(0.0..1.0).contains(&d.beam_damping_ratio) {
            out.push(Invalid::new(
                "damping.beam_damping_ratio",
                d.beam_damping_ratio,
                "a number in [0, 1)",
            ));
        }
        non_negative(&mut out, "damping.background_damping", d.background_damping);

        let k = &self.breaking;
        positive(&mut out, "breaking.strain_scale", k.strain_scale);
        positive(&mut out, "breaking.bend_scale_deg", k.bend_scale_deg);
        positive(&mut out, "breaking.weibull_shape", k.weibull_shape);

        let p = &self.plates;
        positive(&mut out, "plates.side_cells", p.side_cells);
        let half_length = 0.5 * b.length_cells as f64;
        if p.side_cells.is_finite()
            && !(p.support_inset_cells > 0.5 * p.side_cells
                && p.support_inset_cells < half_length - 0.5 * p.side_cells)
        {
            out.push(Invalid::new(
                "plates.support_inset_cells",
                p.support_inset_cells,
                format!(
                    "a number in ({}, {}): the supports lie under the bar, clear of the top plate",
                    0.5 * p.side_cells,
                    half_length - 0.5 * p.side_cells
                ),
            ));
        }
        positive(&mut out, "plates.youngs_modulus", p.youngs_modulus);
        positive(&mut out, "plates.velocity", p.velocity);
        non_negative(
            &mut out,
            "plates.friction_coefficient",
            p.friction_coefficient,
        );

        let r = &self.run;
        if !(r.steps_per_period >= 50.0 && r.steps_per_period.is_finite()) {
            out.push(Invalid::new(
                "run.steps_per_period",
                r.steps_per_period,
                "a finite number >= 50 (docs/model.md App. C)",
            ));
        }
        positive(&mut out, "run.max_time", r.max_time);
        positive(&mut out, "run.relax_travel_cells", r.relax_travel_cells);
        if !(r.relax_kinetic_fraction > 0.0 && r.relax_kinetic_fraction < 1.0) {
            out.push(Invalid::new(
                "run.relax_kinetic_fraction",
                r.relax_kinetic_fraction,
                "a number in (0, 1)",
            ));
        }
        if !(0.0..1.0).contains(&r.stop_force_fraction) {
            out.push(Invalid::new(
                "run.stop_force_fraction",
                r.stop_force_fraction,
                "a number in [0, 1)",
            ));
        }
        if !(r.neighbour_skin_cells > 0.0 && r.neighbour_skin_cells <= 2.0) {
            out.push(Invalid::new(
                "run.neighbour_skin_cells",
                r.neighbour_skin_cells,
                "a number of cells in (0, 2]",
            ));
        }
        non_negative(&mut out, "run.max_memory_gib", r.max_memory_gib);

        let o = &self.output;
        positive(
            &mut out,
            "output.timeseries_interval",
            o.timeseries_interval,
        );
        non_negative(&mut out, "output.snapshot_interval", o.snapshot_interval);
        output_limits(&mut out, o.max_snapshots, o.max_rows);
        if !(o.burst_correlation_steps >= 1.0 && o.burst_correlation_steps.is_finite()) {
            out.push(Invalid::new(
                "output.burst_correlation_steps",
                o.burst_correlation_steps,
                "a finite number >= 1",
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_config_is_valid() {
        assert_eq!(BendConfig::default().validate(), Vec::new());
    }

    #[test]
    fn refused_values_name_their_keys() {
        let mut cfg = BendConfig::default();
        cfg.bar.length_cells = 4;
        cfg.run.steps_per_period = 20.0;
        cfg.contact.restitution = 0.0;
        cfg.plates.friction_coefficient = -0.1;
        let keys: Vec<String> = cfg.validate().into_iter().map(|i| i.key).collect();
        assert!(keys.contains(&"bar.length_cells".to_string()));
        assert!(keys.contains(&"run.steps_per_period".to_string()));
        assert!(keys.contains(&"contact.restitution".to_string()));
        assert!(keys.contains(&"plates.friction_coefficient".to_string()));
    }
}
