//! `shatter bend`: one three-point-bending run of the 2D model written to a
//! run directory (docs/model.md §2.5; same layout as `shatter impact`).

use std::path::Path;

use serde::{Deserialize, Serialize};
use shatter_2d::bending::{Bend, LOADING_PLATE, StopReason, count_bursts};
use shatter_2d::config::{BendConfig, DEFAULT_TOML};
use shatter_io::config::ConfigSource;
use shatter_io::rundir::RunDir;
use shatter_io::schema::{
    BendBreakRow, BendSummary, BendTimeseriesRow, HalfHeightRow, InterfaceRow, RowWriter,
    StressMapRow,
};
use shatter_io::vtk::{CellKind, Encoding, PvdSeries, UnstructuredGrid};

use crate::driver::{
    BeamLines, Clock, Every, Experiment, RunRecord, beam_snapshot, citations, every, tables,
};
use crate::limits::{Estimate, count_of};
use crate::{Failure, RunArgs};

/// The defaults of the bending experiment.
pub const SOURCE: ConfigSource<'static> = ConfigSource {
    name: "bend",
    default_toml: DEFAULT_TOML,
    presets: &[],
};

/// Largest plate overlap over the mean polygon area l_p² that a run may reach
/// without a warning: the source sets the plates' stiffness "high enough to
/// keep the overlap below 20 % of the average polygon area" (docs/model.md §6
/// item 14).
pub const PLATE_OVERLAP_LIMIT: f64 = 0.2;

/// The warning of a run whose largest plate overlap exceeds the limit.
fn plate_overlap_warning(ratio: f64, cfg: &BendConfig) -> Option<String> {
    (ratio > PLATE_OVERLAP_LIMIT).then(|| {
        format!(
            "the largest plate overlap was {ratio:.3} of the mean polygon area (the source's \
             limit {PLATE_OVERLAP_LIMIT}): the plates are too soft for this load; raise \
             plates.youngs_modulus (now {:e} Pa; docs/model.md §6 item 14)",
            cfg.plates.youngs_modulus
        )
    })
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    crate::driver::run::<BendRun>(args)
}

/// The load-transfer time l_p/c (s): how long a wave takes to cross one
/// cell, with c = √(E/ρ) of the beams' Young's modulus and the polygons'
/// density, the nominal wave speed of the lattice (at the defaults 1826 m/s;
/// the measured longitudinal speed is 1650 m/s in tension, docs/calibration.md).
/// The burst window t_corr is reported in these units as well
/// (docs/experiments.md A3).
pub fn load_transfer_time(cfg: &BendConfig) -> f64 {
    let c = (cfg.material.beam_youngs_modulus / cfg.material.density).sqrt();
    cfg.bar.cell_size / c
}

/// The time step of the bar of `cfg` (s), remembered per bar: the configs
/// that differ only in `seed` and `[breaking]` share it.
fn time_step(cfg: &BendConfig) -> Result<f64, Failure> {
    use std::collections::HashMap;
    use std::sync::Mutex;
    static STEPS: Mutex<Option<HashMap<String, f64>>> = Mutex::new(None);
    let mut bar = cfg.clone();
    bar.seed = 0;
    bar.breaking = BendConfig::default().breaking;
    let key = shatter_io::config::to_resolved_toml(&bar);
    let mut steps = STEPS.lock().unwrap_or_else(|e| e.into_inner());
    let steps = steps.get_or_insert_with(HashMap::new);
    if let Some(&dt) = steps.get(&key) {
        return Ok(dt);
    }
    let dt = Bend::new(cfg)
        .map_err(|e| Failure::input(e.to_string()))?
        .dt;
    steps.insert(key, dt);
    Ok(dt)
}

/// The bending experiment as the driver runs it.
#[derive(Serialize, Deserialize)]
pub struct BendRun {
    bend: Bend,
    config: BendConfig,
    /// Reference midpoint of every beam (m, x from the bar's left end, y
    /// from its bottom edge).
    midpoints: Vec<[f64; 2]>,
    snapshot_every: u64,
}

tables! {
    /// The tables a bend run appends to.
    BendTables {
        breaks: BendBreakRow,
        series: BendTimeseriesRow,
    }
}

impl BendRun {
    /// `half_height.csv` and `stress_map.csv`: beam strains and axial
    /// stresses E·ε (tension positive) when the crack tip first reaches half
    /// the depth (docs/experiments.md A5, A6).
    fn write_half_height(&self, dir: &Path) -> Result<(), Failure> {
        let bend = &self.bend;
        let youngs_modulus = self.config.material.beam_youngs_modulus;
        let b = &bend.solid.beams;
        let strain = |k: usize| if b.intact[k] { b.state[k].strain } else { 0.0 };
        let mut table = RowWriter::<HalfHeightRow>::create(dir)?;
        for &k in &bend.interface_order {
            table.write(&HalfHeightRow {
                beam: k,
                y_interface: bend.y_interface[k as usize],
                intact: b.intact[k as usize],
                strain: strain(k as usize),
                axial_stress: youngs_modulus * strain(k as usize),
            })?;
        }
        table.finish()?;
        let mut map = RowWriter::<StressMapRow>::create(dir)?;
        for (k, m) in self.midpoints.iter().enumerate() {
            map.write(&StressMapRow {
                x: m[0],
                y: m[1],
                axial_stress: youngs_modulus * strain(k),
                intact: b.intact[k],
            })?;
        }
        map.finish()?;
        Ok(())
    }
}

impl Experiment for BendRun {
    const NAME: &'static str = "bend";
    const SOURCE: &'static ConfigSource<'static> = &SOURCE;
    const SERIES: &'static [&'static str] = &["polygons", "beams"];
    type Config = BendConfig;
    type Tables = BendTables;
    type Summary = BendSummary;
    /// The medium campaign's bars (100 × 50 cells), one thread on a loaded
    /// core: 590–1150 ns per polygon-step; `shatter bench bend`, thesis bar,
    /// 1 thread: 362 ns (BENCHMARKS.md).
    const CPU_SECONDS_PER_BODY_STEP: f64 = 6.0e-7;

    /// One polygon per cell of the bar.
    fn estimate(cfg: &BendConfig) -> Estimate {
        let polygons = cfg.bar.length_cells as f64 * cfg.bar.depth_cells as f64;
        let (t, o) = (cfg.run.max_time, &cfg.output);
        // base64 VTK: ~7 corners of 24 B per polygon, ~3 beams of 40 B
        Estimate::of("polygons", polygons, 300.0, t, o.snapshot_interval)
            .with_rows(count_of(t, o.timeseries_interval))
            .with_limits(cfg.run.max_memory_gib, o.max_snapshots, o.max_rows)
    }

    /// The time step follows from the fastest beam of the tessellation, so
    /// the bar is built to know it (0.1 s for 5000 polygons); points that
    /// differ only in seed and breaking share one build.
    fn max_steps(cfg: &BendConfig) -> Result<f64, Failure> {
        Ok((cfg.run.max_time / time_step(cfg)?).ceil())
    }

    fn build(cfg: &BendConfig) -> Result<Self, Failure> {
        let bend = Bend::new(cfg).map_err(|e| Failure::input(e.to_string()))?;
        let x = &bend.solid.polygons.translation.x;
        let midpoints = bend
            .solid
            .beams
            .ends
            .iter()
            .map(|&[i, j]| {
                let m = 0.5 * (x[i as usize] + x[j as usize]);
                [m.x, m.y]
            })
            .collect();
        Ok(BendRun {
            snapshot_every: every(cfg.output.snapshot_interval, bend.dt),
            bend,
            config: cfg.clone(),
            midpoints,
        })
    }

    /// `interface.csv`: the interface beams ordered by height (docs/experiments.md A4).
    fn write_static(&self, dir: &RunDir) -> Result<(), Failure> {
        let bend = &self.bend;
        let b = &bend.solid.beams;
        let mut table = RowWriter::<InterfaceRow>::create(dir.root())?;
        for &k in &bend.interface_order {
            let i = k as usize;
            table.write(&InterfaceRow {
                beam: k,
                y_interface: bend.y_interface[i],
                x_mid: self.midpoints[i][0],
                y_mid: self.midpoints[i][1],
                edge_length: bend.edge_length[i],
                strain_threshold: b.strain_threshold[i],
                theta_threshold: b.theta_threshold[i],
            })?;
        }
        table.finish()?;
        Ok(())
    }

    fn step(&mut self) -> Result<Option<&'static str>, Failure> {
        let bend = &mut self.bend;
        bend.step().map_err(|e| Failure::run(e.to_string()))?;
        Ok(bend.stop_reason().map(StopReason::as_str))
    }

    fn clock(&self) -> Clock {
        let solid = &self.bend.solid;
        Clock {
            step: solid.step,
            time: solid.time,
            dt: self.bend.dt,
            max_time: self.config.run.max_time,
        }
    }

    fn damage(&self) -> f64 {
        self.bend.interface_damage()
    }

    /// The rows of the time series are the steps at which the bend samples
    /// its energies.
    fn every(&self) -> Every {
        Every {
            series: self.bend.energy_every,
            snapshot: self.snapshot_every,
        }
    }

    fn record(&mut self, tables: &mut BendTables, _stopping: bool) -> Result<(), Failure> {
        for e in self.bend.solid.events() {
            let y = self.bend.y_interface[e.beam as usize];
            tables.breaks.write(&BendBreakRow::of(e, y))?;
        }
        if self.bend.tip_reached_half_height_now() {
            self.write_half_height(&tables.dir)?;
        }
        Ok(())
    }

    fn series_row(&mut self, tables: &mut BendTables) -> Result<(), Failure> {
        let bend = &self.bend;
        let (kinetic, elastic) = bend.energies();
        tables.series.write(&BendTimeseriesRow {
            step: bend.solid.step,
            time: bend.solid.time,
            plate_force: bend.plate_force(),
            plate_displacement: bend.plate_displacement(),
            interface_damage: bend.interface_damage(),
            kinetic_energy: kinetic,
            elastic_energy: elastic,
        })?;
        Ok(())
    }

    fn snapshot(&self, vtk: &Path, index: usize, series: &mut [PvdSeries]) -> Result<(), Failure> {
        let solid = &self.bend.solid;
        let p = &solid.polygons;
        let mut grid = UnstructuredGrid::new();
        let mut ids = Vec::new();
        let mut velocity = Vec::new();
        let outlines = p
            .world
            .iter()
            .enumerate()
            .map(|(k, w)| (k as i32, w, p.translation.v[k]))
            .chain(
                solid
                    .plates
                    .iter()
                    .enumerate()
                    .map(|(q, plate)| (-1 - q as i32, plate.outline(), plate.velocity)),
            );
        for (id, outline, v) in outlines {
            let corners: Vec<u32> = outline
                .vertices()
                .iter()
                .map(|c| grid.add_point([c.x, c.y, 0.0]))
                .collect();
            grid.add_cell(CellKind::Polygon, &corners);
            ids.push(id);
            velocity.push([v.x, v.y, 0.0]);
        }
        grid.cell_data_i32("id", ids);
        grid.cell_data_vector_f64("velocity", velocity);
        let name = format!("polygons_{index:06}.vtu");
        grid.write(&vtk.join(&name), Encoding::Base64)
            .map_err(|e| Failure::run(format!("writing {name}: {e}")))?;
        series[0].add(solid.time, &name)?;

        let centres: Vec<[f64; 3]> = p.translation.x.iter().map(|x| [x.x, x.y, 0.0]).collect();
        let b = &solid.beams;
        let beams = BeamLines::new(&b.ends, b.state.iter().map(|s| s.strain), &b.intact);
        beam_snapshot(vtk, (index, solid.time), &centres, &beams, &mut series[1])
    }

    fn finish(&mut self, _dir: &RunDir, run: &RunRecord) -> Result<BendSummary, Failure> {
        let bend = &self.bend;
        let cfg = &self.config;
        let dt = bend.dt;
        let t_corr = cfg.output.burst_correlation_steps * dt;
        let transfer = load_transfer_time(cfg);
        let overlap = bend.solid.max_plate_overlap / (cfg.bar.cell_size * cfg.bar.cell_size);
        let mut warnings: Vec<String> = Vec::new();
        if let Some(w) = plate_overlap_warning(overlap, cfg) {
            eprintln!("warning: {w}");
            warnings.push(w);
        }
        Ok(BendSummary {
            provenance: run.provenance("bend", cfg.seed, bend.solid.step, bend.solid.time, dt),
            limit: cfg.breaking.limit.as_str().to_string(),
            weibull_shape: cfg.breaking.weibull_shape,
            cell_size: cfg.bar.cell_size,
            length: cfg.bar.length_cells as f64 * cfg.bar.cell_size,
            depth: bend.depth,
            omega_max: bend.omega_max,
            polygons: bend.solid.len() as u64,
            beams: bend.solid.beams.len() as u64,
            interface_beams: bend.interface_beams() as u64,
            broken_interface_beams: bend.broken as u64,
            interface_damage: bend.interface_damage(),
            peak_force: bend.peak_force,
            peak_time: bend.peak_time,
            peak_step: bend.peak_step,
            peak_displacement: bend.speed * bend.peak_time,
            elastic_energy_at_peak: bend.elastic_energy_at_peak,
            max_kinetic_energy_after_peak: bend.max_kinetic_after_peak,
            kinetic_ratio_after_peak: bend.kinetic_ratio_after_peak(),
            damage_before_peak: bend.damage_before_peak(),
            broken_before_peak: bend.broken_at_peak as u64,
            bursts: count_bursts(&bend.break_steps, cfg.output.burst_correlation_steps) as u64,
            t_corr,
            t_corr_steps: cfg.output.burst_correlation_steps,
            load_transfer_time: transfer,
            t_corr_over_transfer_time: t_corr / transfer,
            max_breaks_per_step: bend.max_breaks_per_step as u64,
            last_break_time: bend.break_steps.last().map(|&s| s as f64 * dt),
            half_height_step: bend.half_height_step,
            half_height_time: bend.half_height_step.map(|s| s as f64 * dt),
            final_plate_force: bend.plate_force(),
            final_plate_displacement: bend.plate_displacement(),
            loading_plate: LOADING_PLATE as u64,
            released_energy: bend.solid.released,
            max_plate_overlap_over_mean_area: overlap,
            warnings,
            max_sideways_shift_cells: Some(bend.max_sideways_shift / cfg.bar.cell_size),
            candidate_rebuilds: bend.solid.rebuilds(),
            cost: run.cost(),
            citations: citations(&[]),
        })
    }

    fn print_summary(s: &BendSummary, dir: &Path) {
        println!(
            "  polygons / beams     {} / {} ({} on the interface)",
            s.polygons, s.beams, s.interface_beams
        );
        println!(
            "  peak force           {:.4e} N at t = {:.4e} s",
            s.peak_force, s.peak_time
        );
        println!("  damage before peak   {:.4}", s.damage_before_peak);
        println!(
            "  broken / bursts      {} / {} (t_corr = {:.3e} s = {} dt = {:.2} l_p/c)",
            s.broken_interface_beams,
            s.bursts,
            s.t_corr,
            s.t_corr_steps,
            s.t_corr_over_transfer_time
        );
        println!(
            "  kinetic energy       at most {:.3} of the elastic energy at the peak, after it",
            s.kinetic_ratio_after_peak
        );
        println!(
            "  max plate overlap    {:.3} of the mean polygon area (the limit is {PLATE_OVERLAP_LIMIT})",
            s.max_plate_overlap_over_mean_area
        );
        println!(
            "  wall time            {:.1} s ({:.0} steps/s)",
            s.cost.wall_seconds, s.cost.steps_per_second
        );
        println!("  run directory        {}", dir.display());
    }
}
