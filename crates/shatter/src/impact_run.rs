//! `shatter impact`: one impact run written to a run directory
//! (docs/architecture.md, data flow; README, run-directory format).

use std::path::Path;

use glam::DVec3;
use serde::{Deserialize, Serialize};
use shatter_3d::bonds::bond_pairs;
use shatter_3d::cache::{cached_packing, default_cache_dir};
use shatter_3d::config::{BREAKING_PRESETS, DEFAULT_TOML, ImpactConfig};
use shatter_3d::fragments::splash_angle;
use shatter_3d::impact::{Impact, StopReason, packing_params};
use shatter_analysis::mean_mass::moment_ratio;
use shatter_io::config::{ConfigSource, Preset};
use shatter_io::rundir::RunDir;
use shatter_io::schema::{
    BreakRow, FragmentHistoryRow, FragmentRow, HealRow, ImpactSummary, ImpactTimeseriesRow,
    ParticleRow, RowWriter,
};
use shatter_io::vtk::{Encoding, PvdSeries, write_spheres};

use crate::driver::{
    BeamLines, Clock, Every, Experiment, RunRecord, beam_snapshot, citations, every, tables,
};
use crate::limits::{Estimate, count_of};
use crate::{Failure, RunArgs};

/// The defaults of the impact experiment.
pub const SOURCE: ConfigSource<'static> = ConfigSource {
    name: "impact",
    default_toml: DEFAULT_TOML,
    presets: &PRESETS,
};

/// `breaking.preset` (docs/model.md §4).
const PRESETS: [Preset<'static>; 3] = [preset(0), preset(1), preset(2)];

const fn preset(k: usize) -> Preset<'static> {
    Preset {
        key: "breaking.preset",
        name: BREAKING_PRESETS[k].0,
        values: BREAKING_PRESETS[k].1,
    }
}

/// The sample moves towards the plate along −z (docs/model.md §3.4).
const IMPACT_DIRECTION: DVec3 = DVec3::NEG_Z;

/// Builds the sample of a config: the packing (from the cache when allowed)
/// and its Delaunay bonds.
pub fn build_impact(cfg: &ImpactConfig) -> Impact {
    let params = packing_params(cfg);
    let cache = if cfg.sample.cache_packings {
        default_cache_dir()
    } else {
        None
    };
    let packing = cached_packing(&params, cache.as_deref());
    let bonds = bond_pairs(&packing, cfg.sample.bond_length_ratio);
    Impact::new(cfg, packing, &bonds)
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    crate::driver::run::<ImpactRun>(args)
}

/// Largest plate overlap over the particle radius that a run may reach
/// without a warning, as the 2D plates' 20 % rule (docs/model.md).
pub const PLATE_OVERLAP_LIMIT: f64 = 0.2;

/// The warning of a run whose largest plate overlap exceeds the limit.
fn plate_overlap_warning(ratio: f64, cfg: &ImpactConfig) -> Option<String> {
    (ratio > PLATE_OVERLAP_LIMIT).then(|| {
        format!(
            "the largest plate overlap was {ratio:.3} particle radii (limit {PLATE_OVERLAP_LIMIT}): \
             the plate contact cushions the sample; raise plate.contact_modulus \
             (now {:e} Pa; docs/model.md, \"The plate\")",
            cfg.plate.contact_modulus
        )
    })
}

/// The impact experiment as the driver runs it.
#[derive(Serialize, Deserialize)]
pub struct ImpactRun {
    impact: Impact,
    every: Every,
    fragment_every: u64,
}

tables! {
    /// The tables an impact appends to.
    ImpactTables {
        breaks: BreakRow,
        heals: HealRow,
        series: ImpactTimeseriesRow,
        history: FragmentHistoryRow,
    }
}

impl ImpactRun {
    /// One row of `fragment_history.csv`: the fragments of the present state.
    fn fragment_history_row(&self, tables: &mut ImpactTables) -> Result<(), Failure> {
        let impact = &self.impact;
        let (_, fragments) = impact.fragments();
        let total = impact.solid.total_mass();
        let masses: Vec<f64> = fragments.iter().map(|f| f.mass).collect();
        tables.history.write(&FragmentHistoryRow {
            step: impact.solid.step,
            time: impact.solid.time,
            damage: impact.damage(),
            fragments: fragments.len() as u64,
            single_particle_fragments: fragments.iter().filter(|f| f.particles == 1).count() as u64,
            m_max_over_m_tot: masses.first().map_or(0.0, |m| m / total),
            m_second_over_m_tot: masses.get(1).map_or(0.0, |m| m / total),
            mean_mass_over_m_tot: moment_ratio(&masses) / total,
        })?;
        Ok(())
    }
}

impl Experiment for ImpactRun {
    const NAME: &'static str = "impact";
    const SOURCE: &'static ConfigSource<'static> = &SOURCE;
    const SERIES: &'static [&'static str] = &["particles", "beams"];
    /// An impact stops when breaking has ceased, usually long before `run.max_time`.
    const RUNS_TO_MAX_TIME: bool = false;
    /// `shatter bench impact`, R = 8.12 mm, Gear 6, 1 thread: 709–860 ns per
    /// particle-step (BENCHMARKS.md, 2026-12-13 and 2026-12-21).
    const CPU_SECONDS_PER_BODY_STEP: f64 = 8.0e-7;
    type Config = ImpactConfig;
    type Tables = ImpactTables;
    type Summary = ImpactSummary;

    /// N = φ (R/r̄)³ particles of mean radius r̄ = (d_large + d_small)/4.
    fn estimate(cfg: &ImpactConfig) -> Estimate {
        let s = &cfg.sample;
        let mean_radius = 0.25 * (s.diameter_large + s.diameter_small);
        let particles = s.packing_fraction * (s.radius / mean_radius).powi(3);
        let (t, o) = (cfg.run.max_time, &cfg.output);
        // base64 VTK: ~80 B per sphere, ~40 B per beam, 6 beams per sphere
        Estimate::of("particles", particles, 320.0, t, o.snapshot_interval)
            .with_rows(count_of(t, o.timeseries_interval) + count_of(t, o.fragment_interval))
            .with_limits(cfg.run.max_memory_gib, o.max_snapshots, o.max_rows)
    }

    fn max_steps(cfg: &ImpactConfig) -> Result<f64, Failure> {
        Ok((cfg.run.max_time / cfg.run.dt).ceil())
    }

    fn build(cfg: &ImpactConfig) -> Result<Self, Failure> {
        let dt = cfg.run.dt;
        Ok(ImpactRun {
            impact: build_impact(cfg),
            every: Every {
                series: ((cfg.output.timeseries_interval / dt).round() as u64).max(1),
                snapshot: every(cfg.output.snapshot_interval, dt),
            },
            fragment_every: every(cfg.output.fragment_interval, dt),
        })
    }

    fn step(&mut self) -> Result<Option<&'static str>, Failure> {
        let impact = &mut self.impact;
        impact.step().map_err(|e| Failure::run(e.to_string()))?;
        Ok(impact.stop_reason().map(StopReason::as_str))
    }

    fn clock(&self) -> Clock {
        let (solid, run) = (&self.impact.solid, &self.impact.config.run);
        Clock {
            step: solid.step,
            time: solid.time,
            dt: run.dt,
            max_time: run.max_time,
        }
    }

    fn damage(&self) -> f64 {
        self.impact.damage()
    }

    fn every(&self) -> Every {
        self.every
    }

    fn initial_rows(&mut self, tables: &mut ImpactTables) -> Result<(), Failure> {
        if self.fragment_every != u64::MAX {
            self.fragment_history_row(tables)?;
        }
        Ok(())
    }

    fn record(&mut self, tables: &mut ImpactTables, stopping: bool) -> Result<(), Failure> {
        for e in self.impact.solid.events() {
            tables.breaks.write(&BreakRow::of(e))?;
        }
        for h in self.impact.solid.heal_events() {
            tables.heals.write(&HealRow {
                step: h.step,
                time: h.time,
                i: h.i,
                j: h.j,
                beam: h.beam,
            })?;
        }
        let step = self.impact.solid.step;
        if self.fragment_every != u64::MAX && (step.is_multiple_of(self.fragment_every) || stopping)
        {
            self.fragment_history_row(tables)?;
        }
        Ok(())
    }

    fn series_row(&mut self, tables: &mut ImpactTables) -> Result<(), Failure> {
        let impact = &mut self.impact;
        let kinetic = impact.solid.kinetic_energy();
        let elastic = impact.solid.elastic_energy();
        tables.series.write(&ImpactTimeseriesRow {
            step: impact.solid.step,
            time: impact.solid.time,
            damage: impact.damage(),
            broken_beams: impact.solid.beams.broken() as u64,
            kinetic_energy: kinetic,
            elastic_energy: elastic,
            dissipated_energy: impact.solid.dissipated,
            released_energy: impact.solid.released,
            plate_force: impact.solid.plate_force(),
            cm_velocity_z: impact.cm_velocity,
            compression: impact.max_compression,
            damage_initial: impact.damage_initial(),
            beams: impact.solid.beams.len() as u64,
            healed_beams: impact.solid.healed() as u64,
        })?;
        impact
            .check_energy(kinetic, elastic)
            .map_err(|e| Failure::run(e.to_string()))
    }

    fn snapshot(&self, vtk: &Path, index: usize, series: &mut [PvdSeries]) -> Result<(), Failure> {
        let impact = &self.impact;
        let p = &impact.solid.particles;
        let centres: Vec<[f64; 3]> = p.translation.x.iter().map(|x| x.to_array()).collect();
        let velocities: Vec<[f64; 3]> = p.translation.v.iter().map(|v| v.to_array()).collect();
        let (ids, _) = impact.fragments();
        let ids: Vec<i32> = ids.iter().map(|&f| f as i32).collect();
        let name = format!("particles_{index:06}.vtu");
        write_spheres(
            &vtk.join(&name),
            &centres,
            &p.radius,
            &velocities,
            &ids,
            Encoding::Base64,
        )
        .map_err(|e| Failure::run(format!("writing {name}: {e}")))?;
        series[0].add(impact.solid.time, &name)?;
        let b = &impact.solid.beams;
        let beams = BeamLines::new(&b.ends, b.state.iter().map(|s| s.strain), &b.intact);
        beam_snapshot(
            vtk,
            (index, impact.solid.time),
            &centres,
            &beams,
            &mut series[1],
        )
    }

    fn finish(&mut self, dir: &RunDir, run: &RunRecord) -> Result<ImpactSummary, Failure> {
        let kinetic_energy = self.impact.solid.kinetic_energy();
        let elastic_energy = self.impact.solid.elastic_energy();
        let impact = &self.impact;
        let cfg = &impact.config;
        let (fragment_of, fragments) = impact.fragments();
        let mut table = RowWriter::<FragmentRow>::create(dir.root())?;
        for f in &fragments {
            let direction = f.velocity.normalize_or(DVec3::splat(f64::NAN));
            table.write(&FragmentRow {
                fragment: f.id,
                particles: f.particles,
                mass: f.mass,
                x: f.centre.x,
                y: f.centre.y,
                z: f.centre.z,
                vx: f.velocity.x,
                vy: f.velocity.y,
                vz: f.velocity.z,
                inertia_1: f.principal_moments[0],
                inertia_2: f.principal_moments[1],
                inertia_3: f.principal_moments[2],
                direction_x: direction.x,
                direction_y: direction.y,
                direction_z: direction.z,
                splash_angle_deg: splash_angle(f.velocity, IMPACT_DIRECTION).to_degrees(),
            })?;
        }
        table.finish()?;
        let mut particles = RowWriter::<ParticleRow>::create(dir.root())?;
        let p = &impact.solid.particles;
        for (i, (x, f)) in p.translation.x.iter().zip(&fragment_of).enumerate() {
            particles.write(&ParticleRow {
                particle: i as u64,
                x: x.x,
                y: x.y,
                z: x.z,
                radius: p.radius[i],
                fragment: *f,
            })?;
        }
        particles.finish()?;

        let total_mass = impact.solid.total_mass();
        let m_max = fragments.first().map_or(0.0, |f| f.mass);
        let m_second = fragments.get(1).map_or(0.0, |f| f.mass);
        let mean_mass = moment_ratio(&fragments.iter().map(|f| f.mass).collect::<Vec<_>>());
        let mut warnings: Vec<String> = Vec::new();
        if let Some(w) = plate_overlap_warning(impact.max_plate_overlap_over_radius, cfg) {
            eprintln!("warning: {w}");
            warnings.push(w);
        }
        // Permanent deformation: the largest fragment's height along the impact
        // axis after the run, over 2R and over the sample's height at t = 0.
        let height = impact.fragment_height(&fragment_of, 0);
        Ok(ImpactSummary {
            provenance: run.provenance(
                "impact",
                cfg.seed,
                impact.solid.step,
                impact.solid.time,
                cfg.run.dt,
            ),
            radius: cfg.sample.radius,
            velocity: cfg.impact.velocity,
            particles: impact.solid.len() as u64,
            beams: impact.solid.beams.len() as u64,
            broken_beams: impact.solid.beams.broken() as u64,
            initial_beams: Some(impact.solid.initial_beams() as u64),
            healed_beams: Some(impact.solid.healed() as u64),
            damage: impact.damage(),
            damage_initial: Some(impact.damage_initial()),
            height_over_diameter: Some(height / (2.0 * cfg.sample.radius)),
            flattening: Some(1.0 - height / impact.initial_height),
            coordination: impact.coordination,
            first_break_step: impact.first_break(),
            fragments: fragments.len() as u64,
            single_particle_fragments: fragments.iter().filter(|f| f.particles == 1).count() as u64,
            total_mass,
            m_max,
            m_max_over_m_tot: m_max / total_mass,
            m_second,
            m_second_over_m_tot: m_second / total_mass,
            mean_mass,
            mean_mass_over_m_tot: mean_mass / total_mass,
            initial_kinetic_energy: impact.initial_energy,
            kinetic_energy,
            elastic_energy,
            dissipated_energy: impact.solid.dissipated,
            released_energy: impact.solid.released,
            max_plate_force: impact.max_plate_force,
            max_plate_overlap_over_radius: impact.max_plate_overlap_over_radius,
            warnings,
            max_compression: Some(impact.max_compression),
            last_contact_time: Some(impact.last_contact_time),
            neighbour_rebuilds: impact.solid.rebuilds,
            cost: run.cost(),
            citations: citations(&[
                "H. A. Carmona, F. K. Wittel, F. Kun, H. J. Herrmann, Phys. Rev. E 77, 051302 (2008)",
            ]),
        })
    }

    fn print_summary(s: &ImpactSummary, dir: &Path) {
        println!("  particles            {}", s.particles);
        println!(
            "  beams                {} (mean coordination {:.2})",
            s.beams, s.coordination
        );
        println!("  fragments            {}", s.fragments);
        if s.healed_beams.unwrap_or(0) > 0 {
            println!(
                "  healed beams         {} (damage over the initial beams {:.4})",
                s.healed_beams.unwrap_or(0),
                s.damage_initial.unwrap_or(0.0)
            );
        }
        // The flattening describes a sample that stayed mostly whole; the
        // largest fragment of a shattered one is a piece (docs/model.md §4).
        if s.m_max_over_m_tot >= 0.5 {
            println!(
                "  flattening           {:.4} (1 − H/H₀ of the largest fragment along the impact axis)",
                s.flattening.unwrap_or(0.0)
            );
        }
        println!(
            "  max plate overlap    {:.3} r (largest ξ/r_i; the limit is {PLATE_OVERLAP_LIMIT})",
            s.max_plate_overlap_over_radius
        );
        println!("  M_max/M_tot          {:.4}", s.m_max_over_m_tot);
        println!(
            "  final damage         {:.5} ({} broken beams)",
            s.damage, s.broken_beams
        );
        println!(
            "  wall time            {:.1} s ({:.0} steps/s)",
            s.cost.wall_seconds, s.cost.steps_per_second
        );
        println!("  run directory        {}", dir.display());
    }
}
