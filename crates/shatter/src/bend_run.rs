//! `shatter bend`: one three-point-bending run of the 2D model written to a
//! run directory (docs/model.md §2.5; same layout as `shatter impact`).

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde_json::json;
use shatter_2d::bending::{Bend, LOADING_PLATE, StopReason, count_bursts};
use shatter_2d::config::{BendConfig, DEFAULT_TOML};
use shatter_io::config::{ConfigSource, load, to_resolved_toml};
use shatter_io::rundir::{CsvTable, Field, RunDir, write_atomic, write_json};
use shatter_io::vtk::{CellKind, Encoding, PvdSeries, UnstructuredGrid, write_lines};

use crate::impact_run::{break_fields, default_out};
use crate::progress::Progress;
use crate::{Failure, RunArgs, interrupt_flag, thread_pool};

/// The defaults of the bending experiment.
pub const SOURCE: ConfigSource<'static> = ConfigSource {
    name: "bend",
    default_toml: DEFAULT_TOML,
    presets: &[],
};

/// The columns of `impact`'s breaks.csv, plus the height of the break along
/// the interface.
pub const BREAKS_HEADER: &[&str] = &[
    "step",
    "time",
    "beam",
    "i",
    "j",
    "x",
    "y",
    "z",
    "strain",
    "theta_i",
    "theta_j",
    "mode",
    "energy",
    "y_interface",
];
/// One row per interface beam, bottom first: the order of the crack tip.
pub const INTERFACE_HEADER: &[&str] = &[
    "beam",
    "y_interface",
    "x_mid",
    "y_mid",
    "edge_length",
    "strain_threshold",
    "theta_threshold",
];
/// The interface beams at the moment the crack tip reaches half height.
pub const HALF_HEIGHT_HEADER: &[&str] =
    &["beam", "y_interface", "intact", "strain", "axial_stress"];
/// Every beam at the moment the crack tip reaches half height.
pub const STRESS_MAP_HEADER: &[&str] = &["x", "y", "axial_stress", "intact"];
pub const TIMESERIES_HEADER: &[&str] = &[
    "step",
    "time",
    "plate_force",
    "plate_displacement",
    "interface_damage",
    "kinetic_energy",
    "elastic_energy",
];

/// Loads the bend config of the command line; errors exit with code 2.
pub fn load_config(args: &RunArgs) -> Result<BendConfig, Failure> {
    load::<BendConfig>(&SOURCE, args.config.as_deref(), &args.sets, args.seed).map_err(|e| {
        Failure {
            code: 2,
            messages: e.messages(),
        }
    })
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let cfg = load_config(args)?;
    let pool = thread_pool(args.threads)?;
    let out = args.out.clone().unwrap_or_else(|| default_out("bend"));
    let dir = RunDir::create(&out, args.force).map_err(|e| Failure::input(e.to_string()))?;
    let interrupted = interrupt_flag();
    let threads = pool.current_num_threads();
    let summary = pool.install(|| execute(&cfg, &dir, args.quiet, threads, &interrupted))?;
    if !args.quiet {
        print_summary(&summary, dir.root());
    }
    if interrupted.load(Ordering::SeqCst) {
        return Err(crate::interrupted(&summary, dir.root()));
    }
    Ok(())
}

fn print_summary(s: &serde_json::Value, dir: &Path) {
    println!(
        "bend finished ({}) after {} steps, t = {:.3e} s",
        s["stop_reason"].as_str().unwrap_or("?"),
        s["steps"],
        s["time"].as_f64().unwrap_or(0.0)
    );
    println!(
        "  polygons / beams     {} / {} ({} on the interface)",
        s["polygons"], s["beams"], s["interface_beams"]
    );
    println!(
        "  peak force           {:.4e} N at t = {:.4e} s",
        s["peak_force"].as_f64().unwrap_or(0.0),
        s["peak_time"].as_f64().unwrap_or(0.0)
    );
    println!(
        "  damage before peak   {:.4}",
        s["damage_before_peak"].as_f64().unwrap_or(0.0)
    );
    println!(
        "  broken / bursts      {} / {} (t_corr = {:.3e} s = {} dt = {:.2} l_p/c)",
        s["broken_interface_beams"],
        s["bursts"],
        s["t_corr"].as_f64().unwrap_or(0.0),
        s["t_corr_steps"],
        s["t_corr_over_transfer_time"].as_f64().unwrap_or(f64::NAN)
    );
    println!(
        "  kinetic energy       at most {:.3} of the elastic energy at the peak, after it",
        s["kinetic_ratio_after_peak"].as_f64().unwrap_or(f64::NAN)
    );
    println!(
        "  wall time            {:.1} s ({:.0} steps/s)",
        s["wall_seconds"].as_f64().unwrap_or(0.0),
        s["steps_per_second"].as_f64().unwrap_or(0.0)
    );
    println!("  run directory        {}", dir.display());
}

/// Writes one VTK snapshot pair (polygons, beams) and records it.
fn snapshot(
    bend: &Bend,
    vtk_dir: &Path,
    index: usize,
    polygons_pvd: &mut PvdSeries,
    beams_pvd: &mut PvdSeries,
) -> Result<(), Failure> {
    let solid = &bend.solid;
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
    grid.write(&vtk_dir.join(&name), Encoding::Base64)
        .map_err(|e| Failure::run(format!("writing {name}: {e}")))?;
    polygons_pvd.add(solid.time, &name)?;

    let centres: Vec<[f64; 3]> = p.translation.x.iter().map(|x| [x.x, x.y, 0.0]).collect();
    let b = &solid.beams;
    let lines: Vec<(u32, u32)> = b.ends.iter().map(|e| (e[0], e[1])).collect();
    let strain: Vec<f64> = b.state.iter().map(|s| s.strain).collect();
    let intact: Vec<i32> = b.intact.iter().map(|&ok| i32::from(ok)).collect();
    let name = format!("beams_{index:06}.vtu");
    write_lines(
        &vtk_dir.join(&name),
        &centres,
        &lines,
        &[("strain", &strain)],
        &[("intact", &intact)],
        Encoding::Base64,
    )
    .map_err(|e| Failure::run(format!("writing {name}: {e}")))?;
    beams_pvd.add(solid.time, &name)?;
    Ok(())
}

/// Reference midpoint of every beam (m, x from the bar's left end, y from its
/// bottom edge).
fn beam_midpoints(bend: &Bend) -> Vec<[f64; 2]> {
    let x = &bend.solid.polygons.translation.x;
    bend.solid
        .beams
        .ends
        .iter()
        .map(|&[i, j]| {
            let m = 0.5 * (x[i as usize] + x[j as usize]);
            [m.x, m.y]
        })
        .collect()
}

/// `interface.csv`: the interface beams ordered by height (docs/experiments.md A4).
fn write_interface(bend: &Bend, midpoints: &[[f64; 2]], dir: &RunDir) -> Result<(), Failure> {
    let b = &bend.solid.beams;
    let mut table = CsvTable::create(&dir.path("interface.csv"), INTERFACE_HEADER)?;
    for &k in &bend.interface_order {
        let k = k as usize;
        table.row(&[
            Field::U64(k as u64),
            Field::F64(bend.y_interface[k]),
            Field::F64(midpoints[k][0]),
            Field::F64(midpoints[k][1]),
            Field::F64(bend.edge_length[k]),
            Field::F64(b.strain_threshold[k]),
            Field::F64(b.theta_threshold[k]),
        ])?;
    }
    table.finish()?;
    Ok(())
}

/// `half_height.csv` and `stress_map.csv`: beam strains and axial stresses
/// E·ε (tension positive) when the crack tip first reaches half the depth
/// (docs/experiments.md A5, A6).
fn write_half_height(
    bend: &Bend,
    youngs_modulus: f64,
    midpoints: &[[f64; 2]],
    dir: &RunDir,
) -> Result<(), Failure> {
    let b = &bend.solid.beams;
    let mut table = CsvTable::create(&dir.path("half_height.csv"), HALF_HEIGHT_HEADER)?;
    for &k in &bend.interface_order {
        let k = k as usize;
        let strain = if b.intact[k] { b.state[k].strain } else { 0.0 };
        table.row(&[
            Field::U64(k as u64),
            Field::F64(bend.y_interface[k]),
            Field::Bool(b.intact[k]),
            Field::F64(strain),
            Field::F64(youngs_modulus * strain),
        ])?;
    }
    table.finish()?;
    let mut map = CsvTable::create(&dir.path("stress_map.csv"), STRESS_MAP_HEADER)?;
    for (k, m) in midpoints.iter().enumerate() {
        let strain = if b.intact[k] { b.state[k].strain } else { 0.0 };
        map.row(&[
            Field::F64(m[0]),
            Field::F64(m[1]),
            Field::F64(youngs_modulus * strain),
            Field::Bool(b.intact[k]),
        ])?;
    }
    map.finish()?;
    Ok(())
}

fn timeseries_row(bend: &Bend, table: &mut CsvTable) -> Result<(), Failure> {
    let (kinetic, elastic) = bend.energies();
    table.row(&[
        Field::U64(bend.solid.step),
        Field::F64(bend.solid.time),
        Field::F64(bend.plate_force()),
        Field::F64(bend.plate_displacement()),
        Field::F64(bend.interface_damage()),
        Field::F64(kinetic),
        Field::F64(elastic),
    ])?;
    Ok(())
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

/// Runs the experiment into `dir` and returns the summary.
pub fn execute(
    cfg: &BendConfig,
    dir: &RunDir,
    quiet: bool,
    threads: usize,
    interrupted: &AtomicBool,
) -> Result<serde_json::Value, Failure> {
    let started = Instant::now();
    let version = env!("CARGO_PKG_VERSION");
    let resolved = format!(
        "# shatter {version}: the fully resolved config of this run (load it with --config)\n{}",
        to_resolved_toml(cfg)
    );
    write_atomic(&dir.path("config.toml"), resolved.as_bytes())?;

    let mut bend = Bend::new(cfg).map_err(|e| Failure::input(e.to_string()))?;
    let built = started.elapsed().as_secs_f64();
    let dt = bend.dt;
    // the rows of the time series are the steps at which the bend samples its energies
    let series_every = bend.energy_every;
    let snapshot_every = if cfg.output.snapshot_interval > 0.0 {
        ((cfg.output.snapshot_interval / dt).round() as u64).max(1)
    } else {
        u64::MAX
    };

    let midpoints = beam_midpoints(&bend);
    write_interface(&bend, &midpoints, dir)?;
    let mut breaks = CsvTable::create(&dir.path("breaks.csv"), BREAKS_HEADER)?;
    let mut series = CsvTable::create(&dir.path("timeseries.csv"), TIMESERIES_HEADER)?;
    let vtk_dir = dir.subdir("vtk")?;
    let mut polygons_pvd = PvdSeries::new(vtk_dir.join("polygons.pvd"))?;
    let mut beams_pvd = PvdSeries::new(vtk_dir.join("beams.pvd"))?;
    let mut snapshots = 0;
    snapshot(
        &bend,
        &vtk_dir,
        snapshots,
        &mut polygons_pvd,
        &mut beams_pvd,
    )?;
    snapshots += 1;
    timeseries_row(&bend, &mut series)?;

    let progress = Progress::new(quiet, cfg.run.max_time, "bend");
    let loop_start = Instant::now();
    let mut stop = None;
    let mut last_row = 0;
    while stop.is_none() {
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
        bend.step().map_err(|e| Failure::run(e.to_string()))?;
        for e in bend.solid.events() {
            let mut fields = break_fields(e).to_vec();
            fields.push(Field::F64(bend.y_interface[e.beam as usize]));
            breaks.row(&fields)?;
        }
        if bend.tip_reached_half_height_now() {
            write_half_height(&bend, cfg.material.beam_youngs_modulus, &midpoints, dir)?;
        }
        let step = bend.solid.step;
        stop = bend.stop_reason();
        if step.is_multiple_of(series_every) || stop.is_some() {
            timeseries_row(&bend, &mut series)?;
            last_row = step;
        }
        if step.is_multiple_of(snapshot_every) && stop.is_none() {
            snapshot(
                &bend,
                &vtk_dir,
                snapshots,
                &mut polygons_pvd,
                &mut beams_pvd,
            )?;
            snapshots += 1;
        }
        if step.is_multiple_of(200) {
            progress.update(bend.solid.time, step, bend.interface_damage());
        }
    }
    progress.finish();
    if last_row != bend.solid.step {
        timeseries_row(&bend, &mut series)?;
    }
    snapshot(
        &bend,
        &vtk_dir,
        snapshots,
        &mut polygons_pvd,
        &mut beams_pvd,
    )?;
    breaks.flush()?;
    series.flush()?;
    let loop_seconds = loop_start.elapsed().as_secs_f64();

    let steps = bend.solid.step;
    let stop_reason = if interrupted.load(Ordering::Relaxed) {
        "interrupted"
    } else {
        stop.map_or("interrupted", StopReason::as_str)
    };
    let t_corr = cfg.output.burst_correlation_steps * dt;
    let transfer = load_transfer_time(cfg);
    let mut summary = json!({
        "shatter_version": version,
        "shatter_commit": env!("SHATTER_COMMIT"),
        "experiment": "bend",
        "seed": cfg.seed,
        "stop_reason": stop_reason,
        "steps": steps,
        "time": bend.solid.time,
        "dt": dt,
        "omega_max": bend.omega_max,
        "polygons": bend.solid.len(),
        "beams": bend.solid.beams.len(),
        "interface_beams": bend.interface_beams(),
        "broken_interface_beams": bend.broken,
        "interface_damage": bend.interface_damage(),
        "peak_force": bend.peak_force,
        "peak_time": bend.peak_time,
        "peak_step": bend.peak_step,
        "peak_displacement": bend.speed * bend.peak_time,
        "elastic_energy_at_peak": bend.elastic_energy_at_peak,
        "max_kinetic_energy_after_peak": bend.max_kinetic_after_peak,
        "kinetic_ratio_after_peak": bend.kinetic_ratio_after_peak(),
        "damage_before_peak": bend.damage_before_peak(),
        "broken_before_peak": bend.broken_at_peak,
        "bursts": count_bursts(&bend.break_steps, cfg.output.burst_correlation_steps),
        "t_corr": t_corr,
        "t_corr_steps": cfg.output.burst_correlation_steps,
        "load_transfer_time": transfer,
        "t_corr_over_transfer_time": t_corr / transfer,
        "max_breaks_per_step": bend.max_breaks_per_step,
        "last_break_time": bend.break_steps.last().map(|&s| s as f64 * dt),
        "final_plate_force": bend.plate_force(),
        "final_plate_displacement": bend.plate_displacement(),
        "loading_plate": LOADING_PLATE,
        "released_energy": bend.solid.released,
        "max_plate_overlap_over_mean_area": bend.solid.max_plate_overlap
            / (cfg.bar.cell_size * cfg.bar.cell_size),
        "candidate_rebuilds": bend.solid.rebuilds(),
        "snapshots": snapshots + 1,
        "threads": threads,
        "build_seconds": built,
        "wall_seconds": started.elapsed().as_secs_f64(),
        "steps_per_second": steps as f64 / loop_seconds.max(1e-9),
        "citations": [
            "F. Kun, H. J. Herrmann, Phys. Rev. B 59, 2623 (1999)",
            "G. Timár, PhD thesis, University of Debrecen (2012)"
        ],
    });
    // The bar and the crack tip at half height (docs/experiments.md A4–A6).
    summary["limit"] = json!(cfg.breaking.limit);
    summary["weibull_shape"] = json!(cfg.breaking.weibull_shape);
    summary["cell_size"] = json!(cfg.bar.cell_size);
    summary["length"] = json!(cfg.bar.length_cells as f64 * cfg.bar.cell_size);
    summary["depth"] = json!(bend.depth);
    summary["half_height_step"] = json!(bend.half_height_step);
    summary["half_height_time"] = json!(bend.half_height_step.map(|s| s as f64 * dt));
    write_json(&dir.path("summary.json"), &summary)?;
    Ok(summary)
}
