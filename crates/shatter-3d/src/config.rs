//! The configuration of the impact experiment (docs/model.md §3, parameters in §3.5).
//!
//! The embedded, commented TOML file `impact_default.toml` is the single source
//! of the defaults: [`ImpactConfig::default`] parses it, and `shatter config
//! impact` prints it.

use serde::{Deserialize, Serialize};
use shatter_core::integrator::Scheme;
use shatter_core::validate::{
    Invalid, Validate, non_negative, output_limits, poisson_ratio, positive,
};

/// The commented default configuration of the impact experiment.
pub const DEFAULT_TOML: &str = include_str!("impact_default.toml");

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpactConfig {
    pub seed: u64,
    pub sample: SampleConfig,
    pub material: MaterialConfig,
    pub breaking: BreakingConfig,
    pub plate: PlateConfig,
    pub impact: ImpactLoading,
    pub run: RunConfig,
    pub output: OutputConfig,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleConfig {
    pub radius: f64,
    pub diameter_large: f64,
    pub diameter_small: f64,
    pub packing_fraction: f64,
    pub bond_length_ratio: f64,
    pub cache_packings: bool,
}

/// The beam law (docs/model.md §3.3 and Appendix A).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BeamModel {
    EulerBernoulli,
    HalfStiffness,
    Timoshenko,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    pub particle_youngs_modulus: f64,
    pub particle_poisson_ratio: f64,
    pub particle_density: f64,
    pub beam_youngs_modulus: f64,
    pub beam_shear_modulus: f64,
    pub beam_diameter: f64,
    pub beam_model: BeamModel,
    pub shear_coefficient: f64,
    pub friction_coefficient: f64,
    pub normal_damping: f64,
    pub tangential_damping: f64,
}

/// Which breaking rule (docs/model.md §1.2 and §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RuleName {
    Brittle,
    Plastic,
}

/// How each beam's thresholds are set (docs/model.md §1.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThresholdKind {
    Fixed,
    Weibull,
}

/// The named breaking presets of the plastic model (docs/model.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PresetName {
    None,
    Tension,
    Bending,
    BendingHealing,
}

/// The values each preset sets (dotted key, TOML value), unless a key is given
/// explicitly: the source's ε_th = 0.02 with Θ_th = 200° (tension dominated)
/// or 1° (bending dominated), without healing or with t_h = 0, all under the
/// compressive-aware rule (docs/model.md §4). The thresholds are set as fixed
/// values and as Weibull scales, so that a preset means the same under
/// `breaking.thresholds = "weibull"`.
pub const BREAKING_PRESETS: &[(&str, &[(&str, &str)])] = &[
    (
        "tension",
        &[
            ("breaking.rule", "\"plastic\""),
            ("breaking.strain_threshold", "0.02"),
            ("breaking.weibull_strain_scale", "0.02"),
            ("breaking.bend_threshold_deg", "200.0"),
            ("breaking.weibull_bend_scale_deg", "200.0"),
            ("breaking.healing_time", "inf"),
        ],
    ),
    (
        "bending",
        &[
            ("breaking.rule", "\"plastic\""),
            ("breaking.strain_threshold", "0.02"),
            ("breaking.weibull_strain_scale", "0.02"),
            ("breaking.bend_threshold_deg", "1.0"),
            ("breaking.weibull_bend_scale_deg", "1.0"),
            ("breaking.healing_time", "inf"),
        ],
    ),
    (
        "bending-healing",
        &[
            ("breaking.rule", "\"plastic\""),
            ("breaking.strain_threshold", "0.02"),
            ("breaking.weibull_strain_scale", "0.02"),
            ("breaking.bend_threshold_deg", "1.0"),
            ("breaking.weibull_bend_scale_deg", "1.0"),
            ("breaking.healing_time", "0.0"),
        ],
    ),
];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BreakingConfig {
    pub preset: PresetName,
    pub rule: RuleName,
    /// Healing time t_h (s); infinite: no healing (docs/model.md §4).
    pub healing_time: f64,
    pub thresholds: ThresholdKind,
    pub strain_threshold: f64,
    pub bend_threshold_deg: f64,
    pub weibull_strain_scale: f64,
    pub weibull_bend_scale_deg: f64,
    pub weibull_shape: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateConfig {
    /// Effective modulus E*_w of the particle–plate Hertz contact (Pa).
    pub contact_modulus: f64,
    pub friction: bool,
    pub friction_coefficient: f64,
    pub normal_damping: f64,
    pub tangential_damping: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpactLoading {
    pub velocity: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub dt: f64,
    pub integrator: Scheme,
    pub min_steps_per_period: f64,
    pub check_time_step: bool,
    pub quiet_steps: u64,
    pub quiet_time: f64,
    #[serde(default)]
    pub quiet_after_contact: bool,
    pub max_time: f64,
    pub neighbour_skin: f64,
    pub max_memory_gib: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    pub timeseries_interval: f64,
    pub snapshot_interval: f64,
    pub fragment_interval: f64,
    pub max_snapshots: u64,
    pub max_rows: u64,
}

impl Default for ImpactConfig {
    fn default() -> Self {
        toml::from_str(DEFAULT_TOML).expect("the embedded impact_default.toml is valid")
    }
}

impl ImpactConfig {
    /// Estimate of the angular frequency of the fastest mode (docs/model.md App. C):
    /// ω_max ≈ √(z k / m) over the axial beam stiffness k = E_b A / l_min, the
    /// rotational analogues 4 E_b I / l_min (bending) and G_b J / l_min (torsion)
    /// over the moment of inertia I_p = (2/5) m r², and the Hertz stiffness
    /// dF/dξ = 2 E* √(R ξ) of a small sphere hitting the plate at v₀ at its
    /// largest overlap ξ (single-particle estimate), with a typical
    /// coordination z = 12, the shortest bond l_min = d_small (touching small
    /// spheres) and the smallest mass m_min.
    pub fn fastest_omega(&self) -> f64 {
        let m = &self.material;
        let pi = std::f64::consts::PI;
        let d = m.beam_diameter;
        let area = pi * d * d / 4.0;
        let second_moment = pi * d.powi(4) / 64.0;
        let polar_moment = pi * d.powi(4) / 32.0;
        let l_min = self.sample.diameter_small;
        let r_min = 0.5 * self.sample.diameter_small;
        let m_min = m.particle_density * 4.0 / 3.0 * pi * r_min.powi(3);
        let inertia_min = 0.4 * m_min * r_min * r_min;
        let z = 12.0;
        let k_axial = m.beam_youngs_modulus * area / l_min;
        let k_bend = 4.0 * m.beam_youngs_modulus * second_moment / l_min;
        let k_twist = m.beam_shear_modulus * polar_moment / l_min;
        let w_axial = (z * k_axial / m_min).sqrt();
        let w_rotation = (z * k_bend.max(k_twist) / inertia_min).sqrt();
        let e_star = self.plate.contact_modulus;
        let v = self.impact.velocity;
        let overlap = crate::contact::hertz_max_overlap(m_min, e_star, r_min, v);
        let k_hertz = 2.0 * e_star * (r_min * overlap).sqrt();
        let w_hertz = (k_hertz / m_min).sqrt();
        w_axial.max(w_rotation).max(w_hertz)
    }
}

impl Validate for ImpactConfig {
    fn validate(&self) -> Vec<Invalid> {
        let mut out = Vec::new();
        let s = &self.sample;
        positive(&mut out, "sample.radius", s.radius);
        positive(&mut out, "sample.diameter_large", s.diameter_large);
        positive(&mut out, "sample.diameter_small", s.diameter_small);
        if s.diameter_small > s.diameter_large {
            out.push(Invalid::new(
                "sample.diameter_small",
                s.diameter_small,
                format!("a diameter <= sample.diameter_large = {}", s.diameter_large),
            ));
        }
        if !(0.45..=0.66).contains(&s.packing_fraction) {
            out.push(Invalid::new(
                "sample.packing_fraction",
                s.packing_fraction,
                "a number in [0.45, 0.66]",
            ));
        }
        if s.radius.is_finite() && s.diameter_large > 0.0 && s.radius < 2.0 * s.diameter_large {
            out.push(Invalid::new(
                "sample.radius",
                s.radius,
                "a radius of at least two particle diameters",
            ));
        }
        if !(s.bond_length_ratio >= 1.0 && s.bond_length_ratio.is_finite()) {
            out.push(Invalid::new(
                "sample.bond_length_ratio",
                s.bond_length_ratio,
                "a finite number >= 1",
            ));
        }

        let m = &self.material;
        positive(
            &mut out,
            "material.particle_youngs_modulus",
            m.particle_youngs_modulus,
        );
        poisson_ratio(
            &mut out,
            "material.particle_poisson_ratio",
            m.particle_poisson_ratio,
        );
        positive(&mut out, "material.particle_density", m.particle_density);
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
        positive(&mut out, "material.beam_diameter", m.beam_diameter);
        if !(m.shear_coefficient > 0.0 && m.shear_coefficient <= 1.0) {
            out.push(Invalid::new(
                "material.shear_coefficient",
                m.shear_coefficient,
                "a number in (0, 1]",
            ));
        }
        non_negative(
            &mut out,
            "material.friction_coefficient",
            m.friction_coefficient,
        );
        non_negative(&mut out, "material.normal_damping", m.normal_damping);
        non_negative(
            &mut out,
            "material.tangential_damping",
            m.tangential_damping,
        );

        let b = &self.breaking;
        positive(&mut out, "breaking.strain_threshold", b.strain_threshold);
        positive(
            &mut out,
            "breaking.bend_threshold_deg",
            b.bend_threshold_deg,
        );
        positive(
            &mut out,
            "breaking.weibull_strain_scale",
            b.weibull_strain_scale,
        );
        positive(
            &mut out,
            "breaking.weibull_bend_scale_deg",
            b.weibull_bend_scale_deg,
        );
        positive(&mut out, "breaking.weibull_shape", b.weibull_shape);
        if b.healing_time.is_nan() || b.healing_time < 0.0 {
            out.push(Invalid::new(
                "breaking.healing_time",
                b.healing_time,
                "a time >= 0 (s), or inf for no healing",
            ));
        }

        let p = &self.plate;
        positive(&mut out, "plate.contact_modulus", p.contact_modulus);
        non_negative(
            &mut out,
            "plate.friction_coefficient",
            p.friction_coefficient,
        );
        non_negative(&mut out, "plate.normal_damping", p.normal_damping);
        non_negative(&mut out, "plate.tangential_damping", p.tangential_damping);

        positive(&mut out, "impact.velocity", self.impact.velocity);

        let r = &self.run;
        positive(&mut out, "run.dt", r.dt);
        if !(r.min_steps_per_period >= 10.0 && r.min_steps_per_period.is_finite()) {
            out.push(Invalid::new(
                "run.min_steps_per_period",
                r.min_steps_per_period,
                "a finite number >= 10",
            ));
        }
        if r.quiet_steps == 0 {
            out.push(Invalid::new(
                "run.quiet_steps",
                r.quiet_steps,
                "an integer >= 1",
            ));
        }
        non_negative(&mut out, "run.quiet_time", r.quiet_time);
        positive(&mut out, "run.max_time", r.max_time);
        positive(&mut out, "run.neighbour_skin", r.neighbour_skin);
        // A skin beyond a particle diameter multiplies the candidate pairs
        // (and the cell-list work) without need.
        if r.neighbour_skin > self.sample.diameter_large {
            out.push(Invalid::new(
                "run.neighbour_skin",
                r.neighbour_skin,
                format!(
                    "a length in (0, sample.diameter_large = {:e}] m",
                    self.sample.diameter_large
                ),
            ));
        }
        non_negative(&mut out, "run.max_memory_gib", r.max_memory_gib);
        if out.is_empty() && !self.fastest_omega().is_finite() {
            // e.g. a density of 1e-300: the masses underflow and ω overflows;
            // the time step is not what is wrong
            out.push(Invalid::new(
                "material.particle_density",
                self.material.particle_density,
                format!(
                    "a density (kg/m³) for which the particles' masses and the fastest mode \
                     are finite numbers (now ω = {}; the default is 3000)",
                    self.fastest_omega()
                ),
            ));
        }
        if out.is_empty() && r.check_time_step {
            let omega = self.fastest_omega();
            let dt_max = 2.0 * std::f64::consts::PI / (omega * r.min_steps_per_period);
            if r.dt > dt_max {
                out.push(Invalid::new(
                    "run.dt",
                    r.dt,
                    format!(
                        "a time step <= {dt_max:.3e} s: the fastest mode (ω ≈ {omega:.3e} rad/s, \
                         from the beams and the plate contact) needs at least \
                         run.min_steps_per_period = {} steps per period",
                        r.min_steps_per_period
                    ),
                ));
            }
        }

        let o = &self.output;
        positive(
            &mut out,
            "output.timeseries_interval",
            o.timeseries_interval,
        );
        non_negative(&mut out, "output.snapshot_interval", o.snapshot_interval);
        non_negative(&mut out, "output.fragment_interval", o.fragment_interval);
        output_limits(&mut out, o.max_snapshots, o.max_rows);
        out
    }
}
