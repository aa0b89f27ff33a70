//! The impact experiment (docs/model.md §3.4): the sample, internally at rest, moves
//! with speed v₀ towards a fixed plate whose surface touches it at t = 0.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use shatter_core::breaking::{BreakRule, Thresholds};
use shatter_core::rng::Streams;

use crate::beam::{BeamMaterial, BendingCoefficients, CoefficientLaw};
use crate::config::{BeamModel, ImpactConfig, RuleName, ThresholdKind};
use crate::contact::{ContactLaw, effective_modulus};
use crate::fragments::{Fragment, FragmentInput, fragments};
use crate::packing::{Packing, PackingParams};
use crate::solid::{Healing, InitialParticles, NewBeam, Plate, Solid, StepParams};

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// No beam broke for `run.quiet_steps` steps (and `run.quiet_time`) after the
    /// first break (and, with `run.quiet_after_contact`, nothing touches the plate).
    Quiet,
    /// Nothing broke and the sample has left the plate.
    Rebound,
    /// `run.max_time` was reached.
    MaxTime,
}

impl StopReason {
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Quiet => "quiet",
            StopReason::Rebound => "rebound",
            StopReason::MaxTime => "max_time",
        }
    }
}

/// The run became numerically unstable.
#[derive(Debug, Clone, thiserror::Error)]
#[error(
    "the run became unstable at t = {time:.4e} s (step {step}): {what}. \
     Reduce run.dt (now {dt:e} s), e.g. --set run.dt={suggested:.2e}, or choose run.integrator = \"verlet\""
)]
pub struct Unstable {
    pub time: f64,
    pub step: u64,
    pub what: String,
    pub dt: f64,
    pub suggested: f64,
}

/// The packing parameters of a config.
pub fn packing_params(cfg: &ImpactConfig) -> PackingParams {
    PackingParams {
        sample_radius: cfg.sample.radius,
        diameter_large: cfg.sample.diameter_large,
        diameter_small: cfg.sample.diameter_small,
        packing_fraction: cfg.sample.packing_fraction,
        seed: cfg.seed,
    }
}

/// The beams' material of a config (docs/model.md §3.3).
pub fn beam_material(cfg: &ImpactConfig) -> BeamMaterial {
    let m = &cfg.material;
    BeamMaterial {
        youngs_modulus: m.beam_youngs_modulus,
        shear_modulus: m.beam_shear_modulus,
        diameter: m.beam_diameter,
        law: match m.beam_model {
            BeamModel::EulerBernoulli => {
                CoefficientLaw::Fixed(BendingCoefficients::EULER_BERNOULLI)
            }
            BeamModel::HalfStiffness => CoefficientLaw::Fixed(BendingCoefficients::HALF_STIFFNESS),
            BeamModel::Timoshenko => CoefficientLaw::Timoshenko {
                shear_coefficient: m.shear_coefficient,
            },
        },
    }
}

/// The beam law's bending coefficients for a beam of rest length `l0`.
pub fn coefficients(cfg: &ImpactConfig, l0: f64) -> BendingCoefficients {
    beam_material(cfg).coefficients(l0)
}

/// The breaking rule named in the config.
pub fn break_rule(cfg: &ImpactConfig) -> BreakRule {
    match cfg.breaking.rule {
        RuleName::Brittle => BreakRule::Brittle,
        RuleName::Plastic => BreakRule::Plastic,
    }
}

/// The threshold distribution named in the config (angles in radians).
pub fn thresholds(cfg: &ImpactConfig) -> Thresholds {
    let b = &cfg.breaking;
    match b.thresholds {
        ThresholdKind::Fixed => Thresholds::Fixed {
            strain: b.strain_threshold,
            theta: b.bend_threshold_deg.to_radians(),
        },
        ThresholdKind::Weibull => Thresholds::Weibull {
            strain_scale: b.weibull_strain_scale,
            theta_scale: b.weibull_bend_scale_deg.to_radians(),
            shape: b.weibull_shape,
        },
    }
}

/// Builds a solid of the config's material from a packing and its bonds, with
/// the given velocities, and an optional plate. Thresholds are drawn in bond
/// order from the run's `thresholds` stream.
pub fn build_solid(
    cfg: &ImpactConfig,
    packing: &Packing,
    bonds: &[(u32, u32)],
    velocities: Vec<DVec3>,
    plate: Option<Plate>,
) -> Solid {
    let m = &cfg.material;
    let streams = Streams::new(cfg.seed);
    let mut rng = streams.stream("thresholds");
    let dist = thresholds(cfg);
    let material = beam_material(cfg);
    let beams: Vec<NewBeam> = bonds
        .iter()
        .map(|&(i, j)| {
            let l0 = packing.positions[i as usize].distance(packing.positions[j as usize]);
            let (strain_threshold, theta_threshold) = dist.draw(&mut rng);
            NewBeam {
                ends: [i, j],
                stiffness: material.stiffness(l0),
                strain_threshold,
                theta_threshold,
            }
        })
        .collect();
    let e = m.particle_youngs_modulus;
    let nu = m.particle_poisson_ratio;
    let params = StepParams {
        dt: cfg.run.dt,
        rule: break_rule(cfg),
        e_star: effective_modulus(e, nu, e, nu),
        law: ContactLaw {
            normal_damping: m.normal_damping,
            tangential_damping: m.tangential_damping,
            friction_coefficient: m.friction_coefficient,
            friction: true,
        },
        plate,
    };
    Solid::new(
        InitialParticles {
            positions: packing.positions.clone(),
            velocities,
            radii: packing.radii.clone(),
            density: m.particle_density,
        },
        cfg.run.integrator,
        cfg.run.neighbour_skin,
        beams,
        params,
    )
}

/// The plate of the config, through `point` with normal +z.
///
/// # Model
/// A rigid plane. A particle of radius r_i whose centre is at height h above it
/// overlaps it by ξ = r_i − h and feels the Hertz force
/// F = (4/3) E*_w √r_i ξ^(3/2) along the normal, with damping (and friction
/// when `plate.friction` is on) as in [`crate::contact::sphere_plate`].
/// E*_w is the key `plate.contact_modulus`, the wall's own stiffness: the
/// source's E* from the particle and wall moduli (≈ 3 GPa) is softer than the
/// beams that hold the particle, so the bottom layer sinks into the wall by up
/// to 1.8 r at 150 m/s (docs/model.md, "Where shatter departs from or
/// interprets the source"; the default's calibration in docs/calibration.md).
pub fn plate(cfg: &ImpactConfig, point: DVec3) -> Plate {
    let p = &cfg.plate;
    Plate {
        point,
        normal: DVec3::Z,
        e_star: p.contact_modulus,
        law: ContactLaw {
            normal_damping: p.normal_damping,
            tangential_damping: p.tangential_damping,
            friction_coefficient: p.friction_coefficient,
            friction: p.friction,
        },
    }
}

/// The impact experiment in progress.
///
/// Serialisable as a whole: a deserialised `Impact` continues the run step
/// for step, byte for byte, as the one it was serialised from (checkpoints;
/// only the wall-clock [`StageTimers`](crate::solid::StageTimers) restart at
/// zero).
#[derive(Serialize, Deserialize)]
pub struct Impact {
    pub solid: Solid,
    pub config: ImpactConfig,
    /// Mean coordination of the sample, 2 × beams / particles.
    pub coordination: f64,
    first_break: Option<u64>,
    last_break_step: u64,
    last_break_time: f64,
    /// Initial kinetic energy (J).
    pub initial_energy: f64,
    /// Largest plate force so far (N).
    pub max_plate_force: f64,
    /// Largest approach of the centre of mass towards the plate since t = 0 (m).
    pub max_compression: f64,
    /// Last time the plate pushed the sample (s).
    pub last_contact_time: f64,
    /// Largest overlap of a particle with the plate over its radius so far (1).
    pub max_plate_overlap_over_radius: f64,
    initial_cm_z: f64,
    /// Height of the sample along the impact axis at t = 0 (m), as
    /// [`Impact::fragment_height`] measures it.
    pub initial_height: f64,
    touched: bool,
    /// Centre-of-mass velocity along the plate normal (m/s).
    pub cm_velocity: f64,
}

impl Impact {
    /// Sets up the experiment on a given packing and bond list: the sample moves
    /// with −v₀ ẑ and its lowest point touches the plate at z = 0.
    pub fn new(cfg: &ImpactConfig, mut packing: Packing, bonds: &[(u32, u32)]) -> Impact {
        let lowest = packing
            .positions
            .iter()
            .zip(&packing.radii)
            .map(|(x, r)| x.z - r)
            .fold(f64::INFINITY, f64::min);
        for x in &mut packing.positions {
            x.z -= lowest;
        }
        let initial_height = packing
            .positions
            .iter()
            .zip(&packing.radii)
            .map(|(x, r)| x.z + r)
            .fold(0.0, f64::max);
        let v0 = DVec3::new(0.0, 0.0, -cfg.impact.velocity);
        let velocities = vec![v0; packing.positions.len()];
        let solid = build_solid(
            cfg,
            &packing,
            bonds,
            velocities,
            Some(plate(cfg, DVec3::ZERO)),
        );
        let mut solid = solid;
        if cfg.breaking.healing_time.is_finite() {
            solid.set_healing(Healing {
                time: cfg.breaking.healing_time,
                material: beam_material(cfg),
                thresholds: thresholds(cfg),
                rng: Streams::new(cfg.seed).stream("healing"),
            });
        }
        let mass = solid.total_mass();
        let cm_z = solid
            .particles
            .mass
            .iter()
            .zip(&solid.particles.translation.x)
            .map(|(m, x)| m * x.z)
            .sum::<f64>()
            / mass;
        let coordination = 2.0 * bonds.len() as f64 / packing.positions.len() as f64;
        Impact {
            solid,
            config: cfg.clone(),
            coordination,
            first_break: None,
            last_break_step: 0,
            last_break_time: 0.0,
            initial_energy: 0.5 * mass * cfg.impact.velocity * cfg.impact.velocity,
            max_plate_force: 0.0,
            max_compression: 0.0,
            last_contact_time: 0.0,
            max_plate_overlap_over_radius: 0.0,
            initial_cm_z: cm_z,
            initial_height,
            touched: false,
            cm_velocity: -cfg.impact.velocity,
        }
    }

    /// Damage D = broken beams / all beams ever created, the initial and the
    /// healed ones (docs/experiments.md, "Damage").
    pub fn damage(&self) -> f64 {
        let b = &self.solid.beams;
        if b.is_empty() {
            0.0
        } else {
            b.broken() as f64 / b.len() as f64
        }
    }

    /// Damage over the initial beams, D₀ = broken beams / initial beams; it
    /// can exceed 1 when healed beams break (docs/experiments.md, "Damage").
    /// Without healing it equals [`Impact::damage`].
    pub fn damage_initial(&self) -> f64 {
        let initial = self.solid.initial_beams();
        if initial == 0 {
            0.0
        } else {
            self.solid.beams.broken() as f64 / initial as f64
        }
    }

    /// Height along the impact axis of the particles of fragment `fragment`
    /// (m): H = max(z_i + r_i) − min(z_i − r_i) over them (docs/experiments.md,
    /// C: permanent deformation); 0 if it has no particle.
    pub fn fragment_height(&self, fragment_of: &[u32], fragment: u32) -> f64 {
        let p = &self.solid.particles;
        let (lo, hi) = fragment_of
            .iter()
            .zip(p.translation.x.iter().zip(&p.radius))
            .filter(|(f, _)| **f == fragment)
            .fold(
                (f64::INFINITY, f64::NEG_INFINITY),
                |(lo, hi), (_, (x, r))| (lo.min(x.z - r), hi.max(x.z + r)),
            );
        if hi > lo { hi - lo } else { 0.0 }
    }

    /// Advances one step and updates the stop-rule bookkeeping.
    pub fn step(&mut self) -> Result<(), Unstable> {
        self.solid.step();
        if !self.solid.events().is_empty() {
            self.first_break.get_or_insert(self.solid.step);
            self.last_break_step = self.solid.step;
            self.last_break_time = self.solid.time;
        }
        let force = self.solid.plate_force();
        if force > 0.0 {
            self.touched = true;
            self.last_contact_time = self.solid.time;
            self.max_plate_force = self.max_plate_force.max(force);
            self.max_plate_overlap_over_radius = self
                .max_plate_overlap_over_radius
                .max(self.solid.max_plate_overlap_over_radius());
        }
        let p = &self.solid.particles;
        let mass = self.solid.total_mass();
        let (mz, mv) = p
            .mass
            .iter()
            .zip(&p.translation.x)
            .zip(&p.translation.v)
            .fold((0.0, 0.0), |(a, b), ((m, x), v)| (a + m * x.z, b + m * v.z));
        self.cm_velocity = mv / mass;
        self.max_compression = self.max_compression.max(self.initial_cm_z - mz / mass);
        if self.solid.step.is_multiple_of(64) && !self.solid.is_finite() {
            return Err(self.unstable("positions or velocities became NaN or infinite".into()));
        }
        Ok(())
    }

    /// Checks the energy balance: the mechanical energy may not grow beyond the
    /// initial kinetic energy (there is no energy source).
    pub fn check_energy(&mut self, kinetic: f64, elastic: f64) -> Result<(), Unstable> {
        let total = kinetic + elastic;
        if !total.is_finite() || total > 1.5 * self.initial_energy {
            return Err(self.unstable(format!(
                "the mechanical energy grew from {:.4e} J to {:.4e} J",
                self.initial_energy, total
            )));
        }
        Ok(())
    }

    fn unstable(&self, what: String) -> Unstable {
        Unstable {
            time: self.solid.time,
            step: self.solid.step,
            what,
            dt: self.config.run.dt,
            suggested: (self.config.run.dt / 2.0).min(
                2.0 * std::f64::consts::PI
                    / (self.config.fastest_omega() * self.config.run.min_steps_per_period),
            ),
        }
    }

    /// Whether the run is over, and why (docs/model.md §3.4).
    pub fn stop_reason(&self) -> Option<StopReason> {
        let r = &self.config.run;
        let s = &self.solid;
        if let Some(_first) = self.first_break {
            if s.step - self.last_break_step >= r.quiet_steps
                && s.time - self.last_break_time >= r.quiet_time
                && (!r.quiet_after_contact || (self.touched && s.particles_touching_plate() == 0))
            {
                return Some(StopReason::Quiet);
            }
        } else if self.touched && s.particles_touching_plate() == 0 && self.cm_velocity > 0.0 {
            return Some(StopReason::Rebound);
        }
        if s.time >= r.max_time {
            return Some(StopReason::MaxTime);
        }
        None
    }

    /// Fragment id per particle and the fragments, ranked by mass.
    pub fn fragments(&self) -> (Vec<u32>, Vec<Fragment>) {
        let p = &self.solid.particles;
        fragments(
            &FragmentInput {
                positions: &p.translation.x,
                velocities: &p.translation.v,
                masses: &p.mass,
                inertia: &p.inertia,
            },
            self.solid.intact_bonds(),
        )
    }

    /// Step of the first break, if any.
    pub fn first_break(&self) -> Option<u64> {
        self.first_break
    }
}
