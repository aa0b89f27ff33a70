//! `shatter impact`: one impact run written to a run directory
//! (docs/architecture.md, data flow; README, run-directory format).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use glam::DVec3;
use serde_json::json;
use shatter_3d::bonds::bond_pairs;
use shatter_3d::cache::{cached_packing, default_cache_dir};
use shatter_3d::config::{BREAKING_PRESETS, DEFAULT_TOML, ImpactConfig};
use shatter_3d::fragments::splash_angle;
use shatter_3d::impact::{Impact, StopReason, packing_params};
use shatter_analysis::mean_mass::moment_ratio;
use shatter_core::events::BreakEvent;
use shatter_io::config::{ConfigSource, Preset, load, to_resolved_toml};
use shatter_io::rundir::{CsvTable, Field, RunDir, write_atomic, write_json};
use shatter_io::vtk::{Encoding, PvdSeries, write_lines, write_spheres};

use crate::progress::Progress;
use crate::{Failure, RunArgs, interrupt_flag, thread_pool};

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

pub const BREAKS_HEADER: &[&str] = &[
    "step", "time", "beam", "i", "j", "x", "y", "z", "strain", "theta_i", "theta_j", "mode",
    "energy",
];
pub const TIMESERIES_HEADER: &[&str] = &[
    "step",
    "time",
    "damage",
    "broken_beams",
    "kinetic_energy",
    "elastic_energy",
    "dissipated_energy",
    "released_energy",
    "plate_force",
    "cm_velocity_z",
    "compression",
    "damage_initial",
    "beams",
    "healed_beams",
];
/// The final state of every particle: position, radius and fragment (the
/// rank of `fragments.csv`), e.g. for `shatter render-scan`.
pub const PARTICLES_HEADER: &[&str] = &["particle", "x", "y", "z", "radius", "fragment"];
/// Healed beams (docs/model.md §4): the step and time at whose end the beam was
/// created, its two particles and its index among all beams.
pub const HEALS_HEADER: &[&str] = &["step", "time", "i", "j", "beam"];
pub const FRAGMENT_HISTORY_HEADER: &[&str] = &[
    "step",
    "time",
    "damage",
    "fragments",
    "single_particle_fragments",
    "m_max_over_m_tot",
    "m_second_over_m_tot",
    "mean_mass_over_m_tot",
];
pub const FRAGMENTS_HEADER: &[&str] = &[
    "fragment",
    "particles",
    "mass",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "inertia_1",
    "inertia_2",
    "inertia_3",
    "direction_x",
    "direction_y",
    "direction_z",
    "splash_angle_deg",
];

/// The columns of `BREAKS_HEADER` for one break event (docs/model.md §1.2), shared
/// by every experiment's `breaks.csv`.
pub fn break_fields(e: &BreakEvent) -> [Field<'static>; 13] {
    [
        Field::U64(e.step),
        Field::F64(e.time),
        Field::U64(e.beam.into()),
        Field::U64(e.i.into()),
        Field::U64(e.j.into()),
        Field::F64(e.midpoint[0]),
        Field::F64(e.midpoint[1]),
        Field::F64(e.midpoint[2]),
        Field::F64(e.strain),
        Field::F64(e.theta_i),
        Field::F64(e.theta_j),
        Field::Str(e.mode.as_str()),
        Field::F64(e.energy),
    ]
}

/// The sample moves towards the plate along −z (docs/model.md §3.4).
const IMPACT_DIRECTION: DVec3 = DVec3::NEG_Z;

/// Loads the impact config of the command line; errors exit with code 2.
pub fn load_config(args: &RunArgs) -> Result<ImpactConfig, Failure> {
    load::<ImpactConfig>(&SOURCE, args.config.as_deref(), &args.sets, args.seed).map_err(|e| {
        Failure {
            code: 2,
            messages: e.messages(),
        }
    })
}

/// `runs/<experiment>-<UTC time>`, with a suffix if that exists already.
pub fn default_out(experiment: &str) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86400, secs % 86400);
    let (y, m, d) = civil_from_days(days as i64);
    let stamp = format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    );
    let base = PathBuf::from("runs").join(format!("{experiment}-{stamp}"));
    let mut path = base.clone();
    let mut k = 1;
    while path.exists() {
        path = PathBuf::from(format!("{}-{k}", base.display()));
        k += 1;
    }
    path
}

/// Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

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
    let cfg = load_config(args)?;
    let pool = thread_pool(args.threads)?;
    let out = args.out.clone().unwrap_or_else(|| default_out("impact"));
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

fn print_summary(s: &serde_json::Value, dir: &Path) {
    println!(
        "impact finished ({}) after {} steps, t = {:.3e} s",
        s["stop_reason"].as_str().unwrap_or("?"),
        s["steps"],
        s["time"].as_f64().unwrap_or(0.0)
    );
    println!("  particles            {}", s["particles"]);
    println!(
        "  beams                {} (mean coordination {:.2})",
        s["beams"],
        s["coordination"].as_f64().unwrap_or(0.0)
    );
    println!("  fragments            {}", s["fragments"]);
    if s["healed_beams"].as_u64().unwrap_or(0) > 0 {
        println!(
            "  healed beams         {} (damage over the initial beams {:.4})",
            s["healed_beams"],
            s["damage_initial"].as_f64().unwrap_or(0.0)
        );
    }
    // The flattening describes a sample that stayed mostly whole; the
    // largest fragment of a shattered one is a piece (docs/model.md §4).
    if s["m_max_over_m_tot"].as_f64().unwrap_or(0.0) >= 0.5 {
        println!(
            "  flattening           {:.4} (1 − H/H₀ of the largest fragment along the impact axis)",
            s["flattening"].as_f64().unwrap_or(0.0)
        );
    }
    println!(
        "  max plate overlap    {:.3} r (largest ξ/r_i; the limit is {PLATE_OVERLAP_LIMIT})",
        s["max_plate_overlap_over_radius"].as_f64().unwrap_or(0.0)
    );
    println!(
        "  M_max/M_tot          {:.4}",
        s["m_max_over_m_tot"].as_f64().unwrap_or(0.0)
    );
    println!(
        "  final damage         {:.5} ({} broken beams)",
        s["damage"].as_f64().unwrap_or(0.0),
        s["broken_beams"]
    );
    println!(
        "  wall time            {:.1} s ({:.0} steps/s)",
        s["wall_seconds"].as_f64().unwrap_or(0.0),
        s["steps_per_second"].as_f64().unwrap_or(0.0)
    );
    println!("  run directory        {}", dir.display());
}

/// Writes one VTK snapshot pair and records it in the series.
fn snapshot(
    impact: &Impact,
    vtk_dir: &Path,
    index: usize,
    particles_pvd: &mut PvdSeries,
    beams_pvd: &mut PvdSeries,
) -> Result<(), Failure> {
    let p = &impact.solid.particles;
    let centres: Vec<[f64; 3]> = p.translation.x.iter().map(|x| x.to_array()).collect();
    let velocities: Vec<[f64; 3]> = p.translation.v.iter().map(|v| v.to_array()).collect();
    let (ids, _) = impact.fragments();
    let ids: Vec<i32> = ids.iter().map(|&f| f as i32).collect();
    let name = format!("particles_{index:06}.vtu");
    write_spheres(
        &vtk_dir.join(&name),
        &centres,
        &p.radius,
        &velocities,
        &ids,
        Encoding::Base64,
    )
    .map_err(|e| Failure::run(format!("writing {name}: {e}")))?;
    particles_pvd.add(impact.solid.time, &name)?;
    let b = &impact.solid.beams;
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
    beams_pvd.add(impact.solid.time, &name)?;
    Ok(())
}

/// One row of `fragment_history.csv`: the fragments of the present state.
fn fragment_history_row(impact: &Impact, table: &mut CsvTable) -> Result<(), Failure> {
    let (_, fragments) = impact.fragments();
    let total = impact.solid.total_mass();
    let masses: Vec<f64> = fragments.iter().map(|f| f.mass).collect();
    table.row(&[
        Field::U64(impact.solid.step),
        Field::F64(impact.solid.time),
        Field::F64(impact.damage()),
        Field::U64(fragments.len() as u64),
        Field::U64(fragments.iter().filter(|f| f.particles == 1).count() as u64),
        Field::F64(masses.first().map_or(0.0, |m| m / total)),
        Field::F64(masses.get(1).map_or(0.0, |m| m / total)),
        Field::F64(moment_ratio(&masses) / total),
    ])?;
    Ok(())
}

fn timeseries_row(impact: &mut Impact, table: &mut CsvTable) -> Result<(), Failure> {
    let kinetic = impact.solid.kinetic_energy();
    let elastic = impact.solid.elastic_energy();
    let force = impact.solid.plate_force();
    table.row(&[
        Field::U64(impact.solid.step),
        Field::F64(impact.solid.time),
        Field::F64(impact.damage()),
        Field::U64(impact.solid.beams.broken() as u64),
        Field::F64(kinetic),
        Field::F64(elastic),
        Field::F64(impact.solid.dissipated),
        Field::F64(impact.solid.released),
        Field::F64(force),
        Field::F64(impact.cm_velocity),
        Field::F64(impact.max_compression),
        Field::F64(impact.damage_initial()),
        Field::U64(impact.solid.beams.len() as u64),
        Field::U64(impact.solid.healed() as u64),
    ])?;
    impact
        .check_energy(kinetic, elastic)
        .map_err(|e| Failure::run(e.to_string()))
}

/// Runs the experiment into `dir` and returns the summary.
pub fn execute(
    cfg: &ImpactConfig,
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

    let mut impact = build_impact(cfg);
    let built = started.elapsed().as_secs_f64();
    let dt = cfg.run.dt;
    let series_every = ((cfg.output.timeseries_interval / dt).round() as u64).max(1);
    let snapshot_every = if cfg.output.snapshot_interval > 0.0 {
        ((cfg.output.snapshot_interval / dt).round() as u64).max(1)
    } else {
        u64::MAX
    };

    let mut breaks = CsvTable::create(&dir.path("breaks.csv"), BREAKS_HEADER)?;
    let mut heals = CsvTable::create(&dir.path("heals.csv"), HEALS_HEADER)?;
    let mut series = CsvTable::create(&dir.path("timeseries.csv"), TIMESERIES_HEADER)?;
    let vtk_dir = dir.subdir("vtk")?;
    let mut particles_pvd = PvdSeries::new(vtk_dir.join("particles.pvd"))?;
    let mut beams_pvd = PvdSeries::new(vtk_dir.join("beams.pvd"))?;
    let mut snapshots = 0;
    snapshot(
        &impact,
        &vtk_dir,
        snapshots,
        &mut particles_pvd,
        &mut beams_pvd,
    )?;
    snapshots += 1;
    timeseries_row(&mut impact, &mut series)?;

    let fragment_every = if cfg.output.fragment_interval > 0.0 {
        ((cfg.output.fragment_interval / dt).round() as u64).max(1)
    } else {
        u64::MAX
    };
    let mut history = CsvTable::create(&dir.path("fragment_history.csv"), FRAGMENT_HISTORY_HEADER)?;
    if fragment_every != u64::MAX {
        fragment_history_row(&impact, &mut history)?;
    }

    let progress = Progress::new(quiet, cfg.run.max_time, "impact");
    let loop_start = Instant::now();
    let mut stop = None;
    let mut last_row = 0;
    while stop.is_none() {
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
        impact.step().map_err(|e| Failure::run(e.to_string()))?;
        for e in impact.solid.events() {
            breaks.row(&break_fields(e))?;
        }
        for h in impact.solid.heal_events() {
            heals.row(&[
                Field::U64(h.step),
                Field::F64(h.time),
                Field::U64(h.i.into()),
                Field::U64(h.j.into()),
                Field::U64(h.beam.into()),
            ])?;
        }
        let step = impact.solid.step;
        stop = impact.stop_reason();
        if step.is_multiple_of(series_every) || stop.is_some() {
            timeseries_row(&mut impact, &mut series)?;
            last_row = step;
        }
        if step.is_multiple_of(fragment_every) || (stop.is_some() && fragment_every != u64::MAX) {
            fragment_history_row(&impact, &mut history)?;
        }
        if step.is_multiple_of(snapshot_every) && stop.is_none() {
            snapshot(
                &impact,
                &vtk_dir,
                snapshots,
                &mut particles_pvd,
                &mut beams_pvd,
            )?;
            snapshots += 1;
        }
        if step.is_multiple_of(200) {
            progress.update(impact.solid.time, step, impact.damage());
        }
    }
    progress.finish();
    if last_row != impact.solid.step {
        timeseries_row(&mut impact, &mut series)?;
    }
    snapshot(
        &impact,
        &vtk_dir,
        snapshots,
        &mut particles_pvd,
        &mut beams_pvd,
    )?;
    breaks.flush()?;
    heals.flush()?;
    series.flush()?;
    history.flush()?;
    let loop_seconds = loop_start.elapsed().as_secs_f64();

    let (fragment_of, fragments) = impact.fragments();
    let mut table = CsvTable::create(&dir.path("fragments.csv"), FRAGMENTS_HEADER)?;
    for f in &fragments {
        let direction = f.velocity.normalize_or(DVec3::splat(f64::NAN));
        let angle = splash_angle(f.velocity, IMPACT_DIRECTION).to_degrees();
        table.row(&[
            Field::U64(f.id.into()),
            Field::U64(f.particles.into()),
            Field::F64(f.mass),
            Field::F64(f.centre.x),
            Field::F64(f.centre.y),
            Field::F64(f.centre.z),
            Field::F64(f.velocity.x),
            Field::F64(f.velocity.y),
            Field::F64(f.velocity.z),
            Field::F64(f.principal_moments[0]),
            Field::F64(f.principal_moments[1]),
            Field::F64(f.principal_moments[2]),
            Field::F64(direction.x),
            Field::F64(direction.y),
            Field::F64(direction.z),
            Field::F64(angle),
        ])?;
    }
    table.flush()?;
    let mut particles = CsvTable::create(&dir.path("particles.csv"), PARTICLES_HEADER)?;
    let p = &impact.solid.particles;
    for (i, (x, f)) in p.translation.x.iter().zip(&fragment_of).enumerate() {
        particles.row(&[
            Field::U64(i as u64),
            Field::F64(x.x),
            Field::F64(x.y),
            Field::F64(x.z),
            Field::F64(p.radius[i]),
            Field::U64((*f).into()),
        ])?;
    }
    particles.flush()?;

    let total_mass = impact.solid.total_mass();
    let m_max = fragments.first().map_or(0.0, |f| f.mass);
    let m_second = fragments.get(1).map_or(0.0, |f| f.mass);
    let mean_mass = moment_ratio(&fragments.iter().map(|f| f.mass).collect::<Vec<_>>());
    let kinetic = impact.solid.kinetic_energy();
    let elastic = impact.solid.elastic_energy();
    let steps = impact.solid.step;
    let stop_reason = if interrupted.load(Ordering::Relaxed) {
        "interrupted"
    } else {
        stop.map_or("interrupted", StopReason::as_str)
    };
    let mut warnings: Vec<String> = Vec::new();
    if let Some(w) = plate_overlap_warning(impact.max_plate_overlap_over_radius, cfg) {
        eprintln!("warning: {w}");
        warnings.push(w);
    }
    // Permanent deformation: the largest fragment's height along the impact
    // axis after the run, over 2R and over the sample's height at t = 0.
    let height = impact.fragment_height(&fragment_of, 0);
    let flattening = 1.0 - height / impact.initial_height;
    let summary = json!({
        "shatter_version": version,
        "shatter_commit": env!("SHATTER_COMMIT"),
        "radius": cfg.sample.radius,
        "velocity": cfg.impact.velocity,
        "experiment": "impact",
        "seed": cfg.seed,
        "stop_reason": stop_reason,
        "steps": steps,
        "time": impact.solid.time,
        "dt": dt,
        "particles": impact.solid.len(),
        "beams": impact.solid.beams.len(),
        "broken_beams": impact.solid.beams.broken(),
        "initial_beams": impact.solid.initial_beams(),
        "healed_beams": impact.solid.healed(),
        "damage": impact.damage(),
        "damage_initial": impact.damage_initial(),
        "height_over_diameter": height / (2.0 * cfg.sample.radius),
        "flattening": flattening,
        "coordination": impact.coordination,
        "first_break_step": impact.first_break(),
        "fragments": fragments.len(),
        "single_particle_fragments": fragments.iter().filter(|f| f.particles == 1).count(),
        "total_mass": total_mass,
        "m_max": m_max,
        "m_max_over_m_tot": m_max / total_mass,
        "m_second": m_second,
        "m_second_over_m_tot": m_second / total_mass,
        "mean_mass": mean_mass,
        "mean_mass_over_m_tot": mean_mass / total_mass,
        "initial_kinetic_energy": impact.initial_energy,
        "kinetic_energy": kinetic,
        "elastic_energy": elastic,
        "dissipated_energy": impact.solid.dissipated,
        "released_energy": impact.solid.released,
        "max_plate_force": impact.max_plate_force,
        "max_plate_overlap_over_radius": impact.max_plate_overlap_over_radius,
        "warnings": warnings,
        "max_compression": impact.max_compression,
        "last_contact_time": impact.last_contact_time,
        "neighbour_rebuilds": impact.solid.rebuilds,
        "snapshots": snapshots + 1,
        "threads": threads,
        "build_seconds": built,
        "wall_seconds": started.elapsed().as_secs_f64(),
        "steps_per_second": steps as f64 / loop_seconds.max(1e-9),
        "citations": [
            "F. Kun, H. J. Herrmann, Phys. Rev. B 59, 2623 (1999)",
            "H. A. Carmona, F. K. Wittel, F. Kun, H. J. Herrmann, Phys. Rev. E 77, 051302 (2008)",
            "G. Timár, PhD thesis, University of Debrecen (2012)"
        ],
    });
    write_json(&dir.path("summary.json"), &summary)?;
    Ok(summary)
}
