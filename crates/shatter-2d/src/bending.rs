//! The three-point-bending experiment (docs/model.md §2.5): a Voronoi bar on two
//! fixed square plates, loaded at mid-span by a third plate moving down at
//! constant speed, breaking only along the weak interface (the beams that cross
//! the vertical mid-line).
//!
//! The run records what the crackling-noise measurements (docs/experiments.md
//! A1–A6, in `shatter-analysis`) need: the loading curve, every break with its
//! height on the interface, the interface beams ordered by height, and the beam
//! stresses at the moment the crack tip first reaches half the depth.
//!
//! A run ends as the source's do: when the bar is cut through, or when it has
//! relaxed (no break and no new force maximum while the plate travels
//! `run.relax_travel_cells` cells, and a kinetic energy below
//! `run.relax_kinetic_fraction` of the elastic energy at the peak).
//!
//! Open: energy bookkeeping of the contact and damping dissipation (the time
//! series reports the kinetic energy and the beams' elastic energy only).

use glam::DVec2;
use serde::{Deserialize, Serialize};
use shatter_core::rng::Streams;
use shatter_core::validate::Validate;
use thiserror::Error;

use crate::beam::BeamMaterial2;
use crate::config::{BendConfig, DampingFrame};
use crate::overlap::ContactLaw2;
use crate::polygon::{ConvexPolygon, Tolerances};
use crate::solid::{NewBeam, Plate, Solid, StepParams, fastest_omega};
use crate::voronoi::{JitteredLattice, Tessellation, VoronoiError};

/// Index of the moving (top) plate in [`Solid::plates`]; 0 and 1 are the
/// left and right supports.
pub const LOADING_PLATE: usize = 2;

#[derive(Debug, Error)]
pub enum BendError {
    #[error("invalid config: {0}")]
    Config(String),
    #[error("tessellation failed: {0}")]
    Voronoi(#[from] VoronoiError),
    #[error("the simulation became unstable (non-finite state) at step {0}")]
    Unstable(u64),
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// No intact beam crosses the weak interface.
    CutThrough,
    /// After the peak and at least one break, no beam broke and the force did
    /// not exceed its maximum while the plate travelled `run.relax_travel_cells`
    /// cells, and the kinetic energy fell below `run.relax_kinetic_fraction` of
    /// the elastic energy at the peak ([`is_relaxed`]).
    Relaxed,
    /// After the peak and at least one break, the plate force fell below
    /// `run.stop_force_fraction` of the peak (an option, off by default).
    Unloaded,
    /// The bar has left its fixture (frictionless plates can squeeze a stiff
    /// bar out sideways): after the peak, no plate touched it while the
    /// loading plate travelled `run.relax_travel_cells` cells, or (at any
    /// time, checked at the energy samples) its centre of mass has moved
    /// sideways by more than the supports' inset plus half their side, so
    /// that one end no longer rests on its support. Nothing loads it as a
    /// bent bar any more.
    Escaped,
    /// `run.max_time` reached.
    MaxTime,
}

impl StopReason {
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::CutThrough => "cut_through",
            StopReason::Relaxed => "relaxed",
            StopReason::Unloaded => "unloaded",
            StopReason::Escaped => "escaped",
            StopReason::MaxTime => "max_time",
        }
    }
}

/// The running experiment: the solid and the record of the loading curve.
///
/// Serialisable as a whole: a deserialised `Bend` continues the run step for
/// step, byte for byte, as the one it was serialised from (checkpoints; only
/// the wall-clock [`StageTimers`](crate::solid::StageTimers) restart at zero).
#[derive(Serialize, Deserialize)]
pub struct Bend {
    pub solid: Solid,
    /// Height of each beam's crossing of the mid-line above the bar's bottom
    /// edge, at construction (m); NaN for beams off the interface.
    pub y_interface: Vec<f64>,
    /// Length of the Voronoi edge each beam crosses (m): its section S/t.
    pub edge_length: Vec<f64>,
    /// Broken interface beams so far.
    pub broken: usize,
    /// The fracture peak: the largest plate force (N) until the crack tip
    /// first reaches half the depth (after that the force of two halves
    /// pressed onto the supports is not the fracture's), its time and step,
    /// and the number of interface beams broken by then (breaks of the peak
    /// step included).
    pub peak_force: f64,
    pub peak_time: f64,
    pub peak_step: u64,
    pub broken_at_peak: usize,
    /// Steps of all breaks, in order (one entry per break).
    pub break_steps: Vec<u64>,
    /// The most breaks in one step (the source asks for at most 1 after the
    /// peak, docs/model.md §2.6, `plates.velocity`).
    pub max_breaks_per_step: usize,
    pub dt: f64,
    /// ω_max of the built bar (rad/s), which set dt.
    pub omega_max: f64,
    pub max_time: f64,
    pub stop_force_fraction: f64,
    /// Steps without a break after which a run with little kinetic energy
    /// has relaxed: the loading plate's travel of `run.relax_travel_cells`
    /// cells, in steps.
    pub relax_steps: u64,
    pub relax_kinetic_fraction: f64,
    /// The beams' elastic energy at the last energy sample at or before the
    /// peak step (J; samples are the rows of `timeseries.csv`).
    pub elastic_energy_at_peak: f64,
    /// The largest kinetic energy sampled after the peak step (J).
    pub max_kinetic_after_peak: f64,
    /// Steps between energy samples (`output.timeseries_interval` / dt).
    pub energy_every: u64,
    /// Whether the last energy sample found the bar relaxed.
    relaxed: bool,
    /// The last step in which a plate touched the bar.
    last_plate_contact: u64,
    /// The x of the bar's centre of mass at the start (m).
    start_centre_x: f64,
    /// The sideways shift of the centre of mass beyond which the bar has
    /// slid off its fixture: (`plates.support_inset_cells` +
    /// `plates.side_cells`/2) · l_p, where one end of the bar has passed the
    /// inner edge of its support and no longer rests on it (m).
    pub slide_limit: f64,
    /// The largest |x − x₀| of the centre of mass at the energy samples (m).
    pub max_sideways_shift: f64,
    /// The last energy sample: step, kinetic and elastic energy (J).
    last_sample: (u64, f64, f64),
    pub speed: f64,
    /// Depth L_c of the bar (m).
    pub depth: f64,
    /// The interface beams ordered by `y_interface`, bottom (tensile edge)
    /// first: the order that defines the crack tip (docs/experiments.md A4).
    pub interface_order: Vec<u32>,
    /// Position in `interface_order` of the crack tip, the first intact beam
    /// from the bottom (`interface_order.len()` once all are broken).
    pub tip: usize,
    /// The step at which the crack tip first lay at or above half the depth
    /// (the moment of the profiles of docs/experiments.md A5, A6).
    pub half_height_step: Option<u64>,
}

/// Normal damping rate of a linear spring–dashpot with restitution `e`.
///
/// # Model
/// ξ'' + γ ξ' + ω₀² ξ = 0 rebounds with e = exp(−γ π / (2 ω_d)),
/// ω_d = √(ω₀² − γ²/4), so γ = −2 ln(e) ω₀ / √(π² + ln² e) (1/s).
pub fn damping_rate(restitution: f64, omega0: f64) -> f64 {
    let l = -restitution.ln();
    2.0 * l * omega0 / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// The relaxation window in steps: the plate's travel of `travel_cells`
/// cells of size `cell_size` at `velocity`, travel·l_p/(v₀ Δt), rounded, at
/// least one step (`run.relax_travel_cells`, docs/model.md §2.5).
pub fn relax_steps(travel_cells: f64, cell_size: f64, velocity: f64, dt: f64) -> u64 {
    (travel_cells * cell_size / velocity / dt).round().max(1.0) as u64
}

/// The source's relaxed state ("a relaxed state is achieved where no beams
/// break anymore", docs/model.md §2.5): at least one beam has broken, no beam
/// has broken for `relax_steps` steps, the force maximum (the peak) lies at
/// least `relax_steps` steps in the past, and the kinetic energy is below
/// `kinetic_limit` (`run.relax_kinetic_fraction` times the elastic energy at
/// the peak).
///
/// The peak's age matters: a bar whose few weakest beams broke early and that
/// then loads elastically for a long quiet time has its force maximum *now*,
/// not behind it, and is not relaxed (until 2026-12-25 such a run could end
/// `relaxed` while its force still rose, docs/results.md part A).
pub fn is_relaxed(
    any_break: bool,
    step: u64,
    peak_step: u64,
    last_break_step: u64,
    relax_steps: u64,
    kinetic: f64,
    kinetic_limit: f64,
) -> bool {
    any_break && step >= peak_step.max(last_break_step) + relax_steps && kinetic < kinetic_limit
}

/// Number of bursts among the steps of the breaks, in ascending order:
/// consecutive breaks closer in time than t_corr = `correlation_steps`·dt
/// belong to one burst, so a gap of exactly t_corr starts a new one
/// (docs/experiments.md A3, without the spatial filter; the same rule as
/// `shatter analyze bend-bursts`). Counted in steps, so no rounding of times
/// can move a break across the boundary.
pub fn count_bursts(break_steps: &[u64], correlation_steps: f64) -> usize {
    if break_steps.is_empty() {
        return 0;
    }
    1 + break_steps
        .windows(2)
        .filter(|w| (w[1] - w[0]) as f64 >= correlation_steps)
        .count()
}

/// The square plate of side `side` centred at `centre`.
fn square(centre: DVec2, side: f64) -> ConvexPolygon {
    let h = DVec2::splat(0.5 * side);
    ConvexPolygon::rectangle(centre - h, centre + h)
}

impl Bend {
    /// Builds the bar, its beams and plates from a validated config.
    pub fn new(cfg: &BendConfig) -> Result<Bend, BendError> {
        let invalid = cfg.validate();
        if !invalid.is_empty() {
            let text: Vec<String> = invalid
                .iter()
                .map(|i| format!("{} = {}: expected {}", i.key, i.value, i.allowed))
                .collect();
            return Err(BendError::Config(text.join("; ")));
        }
        let b = &cfg.bar;
        let lp = b.cell_size;
        let lattice = JitteredLattice::new(b.length_cells, b.depth_cells, lp, b.disorder)?;
        let streams = Streams::new(cfg.seed);
        let tolerances = Tolerances::default();
        let tessellation = Tessellation::generate(&lattice, &streams, &tolerances)?;
        let length = lattice.width();
        let depth = lattice.height();
        let mid = 0.5 * length;

        let centroids: Vec<DVec2> = tessellation.cells.iter().map(|c| c.centroid()).collect();
        let mut beams = Vec::with_capacity(tessellation.edges.len());
        let mut y_interface = Vec::with_capacity(tessellation.edges.len());
        for e in &tessellation.edges {
            let (ci, cj) = (centroids[e.i], centroids[e.j]);
            let crosses = (ci.x < mid) != (cj.x < mid);
            beams.push(NewBeam {
                i: e.i as u32,
                j: e.j as u32,
                edge_length: e.length,
                breakable: crosses,
            });
            y_interface.push(if crosses {
                ci.y + (mid - ci.x) * (cj.y - ci.y) / (cj.x - ci.x)
            } else {
                f64::NAN
            });
        }

        let m = &cfg.material;
        let material = BeamMaterial2 {
            youngs_modulus: m.beam_youngs_modulus,
            shear_modulus: m.beam_shear_modulus,
            thickness: b.thickness,
        };
        let p = &cfg.plates;
        let side = p.side_cells * lp;
        let inset = p.support_inset_cells * lp;

        // Mean polygon mass ρ l_p² t: the nominal contact of the restitution.
        let mean_mass = m.density * lp * lp * b.thickness;
        let omega0 = (m.polygon_youngs_modulus * b.thickness / (0.5 * mean_mass)).sqrt();
        let gamma_n = damping_rate(cfg.contact.restitution, omega0);
        let mu = cfg.contact.friction_coefficient;
        let contact = ContactLaw2 {
            youngs_modulus: m.polygon_youngs_modulus,
            thickness: b.thickness,
            normal_damping: gamma_n,
            tangential_damping: gamma_n,
            friction_coefficient: mu,
            friction: mu > 0.0,
        };
        // The plates touch the bar by the overlap force alone (docs/model.md
        // §2.5: they "interact with the particles of the bar via the overlap
        // force"): no damping, and no friction unless
        // `plates.friction_coefficient` asks for the bar's; the supports slide
        // freely under `plates.friction_on_supports = false`.
        let plate_law = |friction: bool| ContactLaw2 {
            youngs_modulus: p.youngs_modulus,
            thickness: b.thickness,
            normal_damping: 0.0,
            tangential_damping: gamma_n,
            friction_coefficient: p.friction_coefficient,
            friction: friction && p.friction_coefficient > 0.0,
        };
        let support = plate_law(p.friction_on_supports);
        let plates = vec![
            Plate::new(
                &square(DVec2::new(inset, -0.5 * side), side),
                DVec2::ZERO,
                support,
            ),
            Plate::new(
                &square(DVec2::new(length - inset, -0.5 * side), side),
                DVec2::ZERO,
                support,
            ),
            Plate::new(
                &square(DVec2::new(mid, depth + 0.5 * side), side),
                DVec2::new(0.0, -p.velocity),
                plate_law(true),
            ),
        ];
        let params = StepParams {
            dt: 0.0,
            contact,
            beam_damping: 0.0,
            background_damping: cfg.damping.background_damping,
            background_relative: cfg.damping.background_frame != DampingFrame::Lab,
            skin: cfg.run.neighbour_skin_cells * lp,
            tolerances,
        };
        let mut solid = Solid::new(
            &tessellation,
            &beams,
            &material,
            m.density,
            &cfg.breaking.thresholds(),
            &streams,
            plates,
            cfg.run.integrator,
            params,
        );
        if cfg.damping.background_frame == DampingFrame::Halves {
            // the two halves, the sides of the weak interface (as the
            // breakable beams are chosen above)
            let halves: Vec<u32> = centroids.iter().map(|c| u32::from(c.x >= mid)).collect();
            solid.set_damping_bodies(&halves);
        }
        let omega_max = fastest_omega(
            &solid.polygons.mass,
            &solid.polygons.inertia,
            &solid.beams.ends,
            &solid.beams.rest,
            m.polygon_youngs_modulus,
            p.youngs_modulus,
            b.thickness,
        );
        let dt = std::f64::consts::TAU / (cfg.run.steps_per_period * omega_max);
        solid.params.dt = dt;
        solid.params.beam_damping = 2.0 * cfg.damping.beam_damping_ratio / omega_max;
        let mut interface_order = solid.breakable_beams().to_vec();
        interface_order.sort_by(|&a, &b| {
            y_interface[a as usize]
                .total_cmp(&y_interface[b as usize])
                .then(a.cmp(&b))
        });
        let start_centre_x = solid.centre_of_mass().x;
        Ok(Bend {
            solid,
            y_interface,
            edge_length: tessellation.edges.iter().map(|e| e.length).collect(),
            broken: 0,
            peak_force: 0.0,
            peak_time: 0.0,
            peak_step: 0,
            broken_at_peak: 0,
            break_steps: Vec::new(),
            max_breaks_per_step: 0,
            dt,
            omega_max,
            max_time: cfg.run.max_time,
            stop_force_fraction: cfg.run.stop_force_fraction,
            relax_steps: relax_steps(cfg.run.relax_travel_cells, lp, p.velocity, dt),
            relax_kinetic_fraction: cfg.run.relax_kinetic_fraction,
            elastic_energy_at_peak: 0.0,
            max_kinetic_after_peak: 0.0,
            energy_every: ((cfg.output.timeseries_interval / dt).round() as u64).max(1),
            relaxed: false,
            last_plate_contact: 0,
            start_centre_x,
            slide_limit: (p.support_inset_cells + 0.5 * p.side_cells) * lp,
            max_sideways_shift: 0.0,
            last_sample: (u64::MAX, 0.0, 0.0),
            speed: p.velocity,
            depth,
            interface_order,
            tip: 0,
            half_height_step: None,
        })
    }

    /// One time step, then the loading curve's record.
    pub fn step(&mut self) -> Result<(), BendError> {
        self.solid.step();
        if !self.solid.is_finite() {
            return Err(BendError::Unstable(self.solid.step));
        }
        let events = self.solid.events();
        self.broken += events.len();
        self.max_breaks_per_step = self.max_breaks_per_step.max(events.len());
        self.break_steps.extend(events.iter().map(|e| e.step));
        if !events.is_empty() {
            self.advance_tip();
        }
        if self.solid.plates.iter().any(|p| p.force != DVec2::ZERO) {
            self.last_plate_contact = self.solid.step;
        }
        let force = self.plate_force();
        if force > self.peak_force && self.half_height_step.is_none() {
            self.peak_force = force;
            self.peak_time = self.solid.time;
            self.peak_step = self.solid.step;
            self.broken_at_peak = self.broken;
            self.elastic_energy_at_peak = self.last_sample.2;
            self.max_kinetic_after_peak = 0.0;
        }
        if self.solid.step.is_multiple_of(self.energy_every) {
            self.sample_energies();
        }
        Ok(())
    }

    /// The kinetic and the beams' elastic energy now (J): the sample of this
    /// step when [`Bend::step`] took one, else computed.
    pub fn energies(&self) -> (f64, f64) {
        match self.last_sample {
            (step, kinetic, elastic) if step == self.solid.step => (kinetic, elastic),
            _ => (self.solid.kinetic_energy(), self.solid.elastic_energy()),
        }
    }

    /// Samples the energies (every `energy_every` steps, the rows of
    /// `timeseries.csv`), updates those at and after the peak and decides
    /// whether the bar has relaxed.
    fn sample_energies(&mut self) {
        let kinetic = self.solid.kinetic_energy();
        let elastic = self.solid.elastic_energy();
        let step = self.solid.step;
        self.last_sample = (step, kinetic, elastic);
        if step == self.peak_step {
            self.elastic_energy_at_peak = elastic;
        } else if step > self.peak_step {
            self.max_kinetic_after_peak = self.max_kinetic_after_peak.max(kinetic);
        }
        let shift = (self.solid.centre_of_mass().x - self.start_centre_x).abs();
        self.max_sideways_shift = self.max_sideways_shift.max(shift);
        let last_break = self.break_steps.last().copied().unwrap_or(0);
        self.relaxed = is_relaxed(
            self.broken > 0,
            step,
            self.peak_step,
            last_break,
            self.relax_steps,
            kinetic,
            self.relax_kinetic_fraction * self.elastic_energy_at_peak,
        );
    }

    /// The largest kinetic energy after the peak over the elastic energy at
    /// the peak (1): small when the plate, not inertia, drives the crack.
    pub fn kinetic_ratio_after_peak(&self) -> f64 {
        if self.elastic_energy_at_peak > 0.0 {
            self.max_kinetic_after_peak / self.elastic_energy_at_peak
        } else {
            f64::NAN
        }
    }

    /// Moves the crack tip past the broken beams and records the step at
    /// which it first reaches half the depth.
    fn advance_tip(&mut self) {
        let intact = &self.solid.beams.intact;
        while self.tip < self.interface_order.len()
            && !intact[self.interface_order[self.tip] as usize]
        {
            self.tip += 1;
        }
        if self.half_height_step.is_none()
            && self
                .crack_tip_height()
                .is_none_or(|y| y >= 0.5 * self.depth)
        {
            self.half_height_step = Some(self.solid.step);
        }
    }

    /// Height of the crack tip (the lowest intact interface beam) above the
    /// bottom edge (m); `None` once the bar is cut through.
    pub fn crack_tip_height(&self) -> Option<f64> {
        self.interface_order
            .get(self.tip)
            .map(|&k| self.y_interface[k as usize])
    }

    /// Number of interface (breakable) beams.
    pub fn interface_beams(&self) -> usize {
        self.interface_order.len()
    }

    /// True in the step at which the crack tip first reached half the depth.
    pub fn tip_reached_half_height_now(&self) -> bool {
        self.half_height_step == Some(self.solid.step)
    }

    /// The force of the bar on the loading plate, upward positive (N): F(t).
    pub fn plate_force(&self) -> f64 {
        self.solid.plates[LOADING_PLATE].force.y
    }

    /// How far the loading plate has moved down (m).
    pub fn plate_displacement(&self) -> f64 {
        self.speed * self.solid.time
    }

    /// Fraction of the interface beams broken.
    pub fn interface_damage(&self) -> f64 {
        self.broken as f64 / self.interface_beams().max(1) as f64
    }

    /// Fraction of the interface beams broken up to the force peak.
    pub fn damage_before_peak(&self) -> f64 {
        self.broken_at_peak as f64 / self.interface_beams().max(1) as f64
    }

    /// Why the run should end now, if it should.
    pub fn stop_reason(&self) -> Option<StopReason> {
        if self.broken >= self.interface_beams() {
            Some(StopReason::CutThrough)
        } else if self.relaxed {
            Some(StopReason::Relaxed)
        } else if self.stop_force_fraction > 0.0
            && self.broken > 0
            && self.solid.step > self.peak_step
            && self.plate_force() < self.stop_force_fraction * self.peak_force
        {
            Some(StopReason::Unloaded)
        } else if self.solid.step > self.peak_step
            && self.peak_step > 0
            && self.solid.step - self.last_plate_contact.max(self.peak_step) >= self.relax_steps
            || self.max_sideways_shift > self.slide_limit
        {
            Some(StopReason::Escaped)
        } else if self.solid.time >= self.max_time - 0.5 * self.dt {
            Some(StopReason::MaxTime)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relaxed_needs_the_peak_behind_and_quiet() {
        // 2 ms of quiet at dt = 2e-8 s: 100 000 steps.
        let w = 100_000;
        // After the fracture peak: peak and last break a window back, little
        // kinetic energy.
        assert!(is_relaxed(true, 700_000, 500_000, 590_000, w, 0.01, 0.1));
        // Point 0023 of the medium stretching campaign: four beams broke at
        // step 418 000, the force still rose (its maximum is this step's).
        assert!(!is_relaxed(true, 542_245, 542_227, 418_000, w, 0.01, 0.1));
        // A break inside the window, no break at all, or too much motion.
        assert!(!is_relaxed(true, 700_000, 500_000, 650_000, w, 0.01, 0.1));
        assert!(!is_relaxed(false, 700_000, 500_000, 0, w, 0.01, 0.1));
        assert!(!is_relaxed(true, 700_000, 500_000, 590_000, w, 0.2, 0.1));
    }

    /// The crack tip is the lowest intact interface beam (docs/experiments.md A4),
    /// whatever the order in which the beams break; the half-height moment is
    /// the first step with the tip at or above L_c/2.
    #[test]
    fn crack_tip_is_the_lowest_intact_interface_beam() {
        let mut cfg = BendConfig::default();
        cfg.bar.length_cells = 24;
        cfg.bar.depth_cells = 10;
        let mut bend = Bend::new(&cfg).unwrap();
        let order = bend.interface_order.clone();
        let heights: Vec<f64> = order
            .iter()
            .map(|&k| bend.y_interface[k as usize])
            .collect();
        assert!(heights.len() >= 10 && heights.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(bend.crack_tip_height(), Some(heights[0]));

        // A break above the tip leaves the tip where it is.
        bend.solid.beams.intact[order[3] as usize] = false;
        bend.advance_tip();
        assert_eq!(bend.crack_tip_height(), Some(heights[0]));
        // Breaking the three below it moves the tip past all four.
        for &k in &order[..3] {
            bend.solid.beams.intact[k as usize] = false;
        }
        bend.advance_tip();
        assert_eq!(bend.crack_tip_height(), Some(heights[4]));
        assert_eq!(bend.half_height_step, None);

        let half = heights.iter().position(|&y| y >= 0.5 * bend.depth).unwrap();
        for &k in &order[..half] {
            bend.solid.beams.intact[k as usize] = false;
        }
        bend.advance_tip();
        assert_eq!(bend.crack_tip_height(), Some(heights[half]));
        assert_eq!(bend.half_height_step, Some(bend.solid.step));
        assert!(bend.tip_reached_half_height_now());

        for &k in &order {
            bend.solid.beams.intact[k as usize] = false;
        }
        bend.advance_tip();
        assert_eq!(bend.crack_tip_height(), None);
    }
}
