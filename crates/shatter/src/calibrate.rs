//! `shatter calibrate tension|wave|contact`: the calibration measurements of the
//! 3D material (docs/model.md §3.6, docs/experiments.md part E; docs/calibration.md),
//! printed next to the source's figures and written to a run directory
//! (`config.toml`, a CSV table, `calibration.json`).

use std::time::Instant;

use clap::{Args, ValueEnum};
use serde_json::json;
use shatter_3d::cache::{cached_packing, default_cache_dir};
use shatter_3d::calibration::{
    Bar, ContactParams, Tension, TensionParams, WaveParams, analyse_tension, bar_sample,
    contact_time, unbreakable, wave_speed,
};
use shatter_3d::config::ImpactConfig;
use shatter_3d::impact::packing_params;
use shatter_3d::packing::fibonacci_directions;
use shatter_io::config::to_resolved_toml;
use shatter_io::rundir::{RunDir, write_atomic, write_json};
use shatter_io::schema::{ContactRow, RowWriter, SurfaceRow, TensionRow, WaveRow};

use crate::driver::default_out;
use crate::driver::load_config;
use crate::impact_run::{ImpactRun, build_impact};
use crate::progress::Progress;
use crate::{Failure, RunArgs, thread_pool};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Measurement {
    /// Uniaxial tension of the bar: E, ν, tensile strength, failure strain.
    /// Weibull thresholds by default (breaking.thresholds=weibull).
    Tension,
    /// Longitudinal wave speed of the unbreakable bar.
    Wave,
    /// Contact time of the sphere on the plate; R = 8 mm and 117 m/s by
    /// default (sample.radius=8e-3, impact.velocity=117).
    Contact,
    /// The surface the plate meets: how many particles lie within h of the
    /// first one to touch, in the impact direction and over all directions
    /// of the same sample (the roughness behind B7 at small speeds).
    Surface,
}

impl Measurement {
    fn name(self) -> &'static str {
        match self {
            Measurement::Tension => "tension",
            Measurement::Wave => "wave",
            Measurement::Contact => "contact",
            Measurement::Surface => "surface",
        }
    }

    /// Keys set before the user's `--set`s (which override them): the source's
    /// calibration conditions.
    fn preset(self) -> &'static [&'static str] {
        match self {
            Measurement::Tension => &["breaking.thresholds=weibull"],
            Measurement::Wave => &[],
            Measurement::Contact => &["sample.radius=8e-3", "impact.velocity=117"],
            Measurement::Surface => &[],
        }
    }
}

#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// What to measure.
    pub what: Measurement,
    #[command(flatten)]
    pub run: RunArgs,
    /// Bar length, width and height in mm (tension, wave).
    #[arg(long, value_delimiter = ',', default_value = "16,8,8")]
    pub bar: Vec<f64>,
    /// Speed of each clamp in m/s (tension).
    #[arg(long, default_value_t = 0.5)]
    pub clamp_speed: f64,
    /// Stop the tension at this clamp strain in any case.
    #[arg(long, default_value_t = 0.05)]
    pub max_strain: f64,
    /// Steps between recorded samples (tension, contact).
    #[arg(long)]
    pub sample_every: Option<u64>,
    /// Beams that never break (tension, contact; the wave is always unbreakable).
    #[arg(long)]
    pub unbreakable: bool,
    /// Velocity step of the wave in m/s (wave).
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Longest simulated time in s (wave, contact).
    #[arg(long)]
    pub max_time: Option<f64>,
}

pub fn run(args: &CalibrateArgs) -> Result<(), Failure> {
    let mut run_args = args.run.clone();
    let mut sets: Vec<String> = args.what.preset().iter().map(|s| s.to_string()).collect();
    sets.append(&mut run_args.sets);
    run_args.sets = sets;
    let mut cfg = load_config::<ImpactRun>(&run_args)?;
    if args.unbreakable {
        cfg = unbreakable(&cfg);
    }
    let bar = match args.bar.as_slice() {
        &[l, w, h] if [l, w, h].iter().all(|v| v.is_finite() && *v > 0.0) => Bar {
            length: l * 1e-3,
            width: w * 1e-3,
            height: h * 1e-3,
        },
        other => {
            return Err(Failure::input(format!(
                "--bar {other:?}: expected three lengths > 0 in mm, e.g. --bar 16,8,8"
            )));
        }
    };
    if !(args.clamp_speed.is_finite() && args.clamp_speed > 0.0) {
        return Err(Failure::input(format!(
            "--clamp-speed {}: expected a speed > 0 in m/s",
            args.clamp_speed
        )));
    }
    if args.sample_every == Some(0) {
        return Err(Failure::input("--sample-every 0: expected an integer >= 1"));
    }
    let pool = thread_pool(args.run.threads)?;
    let name = format!("calibrate-{}", args.what.name());
    let out = args.run.out.clone().unwrap_or_else(|| default_out(&name));
    let dir = RunDir::create(&out, args.run.force).map_err(|e| Failure::input(e.to_string()))?;
    let resolved = format!(
        "# shatter {}: the resolved config of `shatter calibrate {}`\n{}",
        env!("CARGO_PKG_VERSION"),
        args.what.name(),
        to_resolved_toml(&cfg)
    );
    write_atomic(&dir.path("config.toml"), resolved.as_bytes())?;
    let threads = pool.current_num_threads();
    let started = Instant::now();
    let mut report = pool.install(|| match args.what {
        Measurement::Tension => tension(args, &cfg, bar, &dir),
        Measurement::Wave => wave(args, &cfg, bar, &dir),
        Measurement::Contact => contact(args, &cfg, &dir),
        Measurement::Surface => surface(args, &cfg, &dir),
    })?;
    report["measurement"] = json!(args.what.name());
    report["beam_model"] = json!(cfg.material.beam_model);
    report["thresholds"] = json!(cfg.breaking);
    report["seed"] = json!(cfg.seed);
    report["threads"] = json!(threads);
    report["wall_seconds"] = json!(started.elapsed().as_secs_f64());
    report["shatter_version"] = json!(env!("CARGO_PKG_VERSION"));
    report["shatter_commit"] = json!(env!("SHATTER_COMMIT"));
    write_json(&dir.path("calibration.json"), &report)?;
    if !args.run.quiet {
        println!(
            "  wall time {:.1} s; run directory {}",
            started.elapsed().as_secs_f64(),
            dir.root().display()
        );
    }
    Ok(())
}

fn run_failed(e: impl std::fmt::Display) -> Failure {
    Failure::run(e.to_string())
}

fn tension(
    args: &CalibrateArgs,
    cfg: &ImpactConfig,
    bar: Bar,
    dir: &RunDir,
) -> Result<serde_json::Value, Failure> {
    let (packing, bonds) = bar_sample(cfg, &bar, cache_dir(cfg).as_deref());
    let params = TensionParams {
        clamp_speed: args.clamp_speed,
        max_strain: args.max_strain,
        sample_every: args.sample_every.unwrap_or(100),
        ..TensionParams::for_config(cfg)
    };
    let mut t = Tension::new(cfg, &packing, &bonds, bar, params);
    let (nl, nr) = t.clamp_sizes();
    let quiet = args.run.quiet;
    if !quiet {
        println!(
            "calibrate tension: bar {:.1} × {:.1} × {:.1} mm, {} particles, {} beams, clamps of {nl} + {nr} particles, clamp speed {} m/s, {} thresholds",
            bar.length * 1e3,
            bar.width * 1e3,
            bar.height * 1e3,
            packing.len(),
            bonds.len(),
            params.clamp_speed,
            threshold_words(cfg)
        );
    }
    let mut table = RowWriter::<TensionRow>::create(dir.root())?;
    let expected_time = params.max_strain * t.initial_separation() / (2.0 * params.clamp_speed);
    let progress = Progress::new(quiet, expected_time, "tension");
    let beams = bonds.len().max(1) as f64;
    let mut io_error = None;
    let samples = t
        .run(|s| {
            if io_error.is_none()
                && let Err(e) = table.write(&TensionRow {
                    step: s.step,
                    time: s.time,
                    strain: s.strain,
                    stress: s.stress,
                    axial_strain: s.axial_strain,
                    lateral_strain: s.lateral_strain,
                    broken_beams: s.broken as u64,
                    broken_by_stretch: s.broken_by_stretch as u64,
                })
            {
                io_error = Some(e);
            }
            progress.update(s.time, s.step, s.broken as f64 / beams);
        })
        .map_err(run_failed)?;
    progress.finish();
    if let Some(e) = io_error {
        return Err(e.into());
    }
    table.flush()?;
    let r = analyse_tension(&samples).map_err(run_failed)?;
    if !quiet {
        println!(
            "  Young's modulus E     {:.3} GPa (middle third: {:.3} GPa)   source 7.4 ± 0.5 GPa",
            r.youngs_modulus * 1e-9,
            r.youngs_modulus_local * 1e-9
        );
        println!(
            "  Poisson ratio ν       {:.3}   source ≈ 0.2",
            r.poisson_ratio
        );
        println!(
            "  tensile strength      {:.1} MPa   source ≈ 110 MPa",
            r.strength * 1e-6
        );
        println!(
            "  failure strain        {:.4}   source ≈ 0.019",
            r.failure_strain
        );
        println!(
            "  σ_peak / (E ε_peak)   {:.3} (1 = linear up to failure); {} beams broken at the peak ({:.0} % by stretch), {} at the end",
            r.linearity_at_peak,
            r.broken_at_peak,
            100.0 * r.stretch_fraction_at_peak,
            samples.last().map_or(0, |s| s.broken)
        );
    }
    Ok(json!({
        "bar": bar,
        "particles": packing.len(),
        "beams": bonds.len(),
        "clamp_particles": [nl, nr],
        "initial_clamp_separation": t.initial_separation(),
        "params": params,
        "result": r,
        "final_strain": samples.last().map(|s| s.strain),
        "broken_beams": samples.last().map(|s| s.broken),
        "steps": t.solid.step,
    }))
}

fn wave(
    args: &CalibrateArgs,
    cfg: &ImpactConfig,
    bar: Bar,
    dir: &RunDir,
) -> Result<serde_json::Value, Failure> {
    let (packing, bonds) = bar_sample(cfg, &bar, cache_dir(cfg).as_deref());
    let mut params = WaveParams {
        amplitude: args.amplitude,
        ..WaveParams::for_config(cfg)
    };
    if let Some(t) = args.max_time {
        params.max_time = t;
    }
    if let Some(k) = args.sample_every {
        params.sample_every = k;
    }
    let quiet = args.run.quiet;
    if !quiet {
        println!(
            "calibrate wave: bar {:.1} × {:.1} × {:.1} mm, {} particles, {} beams (unbreakable), step of {} m/s",
            bar.length * 1e3,
            bar.width * 1e3,
            bar.height * 1e3,
            packing.len(),
            bonds.len(),
            params.amplitude
        );
    }
    let mut table = RowWriter::<WaveRow>::create(dir.root())?;
    let mut io_error = None;
    let (r, _) = wave_speed(cfg, &packing, &bonds, bar, params, |s| {
        if io_error.is_none()
            && let Err(e) = table.write(&WaveRow {
                time: s.time,
                near_probe_vx: s.near_probe,
                far_probe_vx: s.far_probe,
                far_end_vx: s.far_end,
            })
        {
            io_error = Some(e);
        }
    })
    .map_err(run_failed)?;
    if let Some(e) = io_error {
        return Err(e.into());
    }
    table.flush()?;
    if !quiet {
        println!(
            "  wave speed (probes at ∓L/4)   {:.0} m/s   source ≈ 2210 ± 100 m/s",
            r.speed
        );
        println!("  wave speed (driven → far end) {:.0} m/s", r.end_speed);
        println!(
            "  ρ_eff = {:.0} kg/m³; ρ_eff c² = {:.3} GPa",
            r.density,
            r.implied_modulus * 1e-9
        );
    }
    Ok(json!({
        "bar": bar,
        "particles": packing.len(),
        "beams": bonds.len(),
        "params": params,
        "result": r,
    }))
}

fn contact(
    args: &CalibrateArgs,
    cfg: &ImpactConfig,
    dir: &RunDir,
) -> Result<serde_json::Value, Failure> {
    let mut impact = build_impact(cfg);
    let mut params = ContactParams::default();
    if let Some(t) = args.max_time {
        params.max_time = t;
    }
    if let Some(k) = args.sample_every {
        params.sample_every = k;
    }
    let quiet = args.run.quiet;
    if !quiet {
        println!(
            "calibrate contact: sphere R = {} mm, {} particles, {} beams, v0 = {} m/s, {} thresholds",
            cfg.sample.radius * 1e3,
            impact.solid.len(),
            impact.solid.beams.len(),
            cfg.impact.velocity,
            if args.unbreakable {
                "unbreakable".to_string()
            } else {
                threshold_words(cfg)
            }
        );
    }
    let mut table = RowWriter::<ContactRow>::create(dir.root())?;
    let progress = Progress::new(quiet, params.max_time, "contact");
    let beams = impact.solid.beams.len().max(1) as f64;
    let mut io_error = None;
    let mut count = 0u64;
    let (r, _) = contact_time(&mut impact, params, |s| {
        if io_error.is_none()
            && let Err(e) = table.write(&ContactRow {
                time: s.time,
                plate_force: s.plate_force,
                broken_beams: s.broken as u64,
            })
        {
            io_error = Some(e);
        }
        count += 1;
        if count.is_multiple_of(200) {
            progress.update(s.time, count, s.broken as f64 / beams);
        }
    })
    .map_err(run_failed)?;
    progress.finish();
    if let Some(e) = io_error {
        return Err(e.into());
    }
    table.flush()?;
    if !quiet {
        println!(
            "  contact time (force pulse)    {:.2} µs   source ≈ 31.4 µs (ends at F ≤ {} F_max)",
            r.pulse_time * 1e6,
            shatter_3d::calibration::PULSE_END_FRACTION
        );
        println!(
            "  contact time (F > 0)          {:.2} µs{}",
            r.contact_time * 1e6,
            if r.ended {
                ""
            } else {
                " (still in contact at --max-time)"
            }
        );
        println!(
            "  contact time (F > 5 % F_max)  {:.2} µs",
            r.contact_time_5pct * 1e6
        );
        println!(
            "  largest plate force           {:.1} kN at {:.2} µs; damage at the end {:.4}",
            r.max_force * 1e-3,
            r.time_of_max * 1e6,
            r.damage
        );
    }
    Ok(json!({
        "radius": cfg.sample.radius,
        "velocity": cfg.impact.velocity,
        "particles": impact.solid.len(),
        "beams": impact.solid.beams.len(),
        "unbreakable": args.unbreakable,
        "params": params,
        "result": r,
        "steps": impact.solid.step,
    }))
}

/// Heights of `calibrate surface`, in units of the mean particle radius.
const SURFACE_HEIGHTS: [f64; 8] = [0.02, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2];

/// Directions over which `calibrate surface` averages (Fibonacci lattice).
const SURFACE_DIRECTIONS: usize = 2000;

/// The quantile q of sorted values (nearest rank).
fn quantile(sorted: &[usize], q: f64) -> usize {
    let k = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

fn surface(
    args: &CalibrateArgs,
    cfg: &ImpactConfig,
    dir: &RunDir,
) -> Result<serde_json::Value, Failure> {
    let packing = cached_packing(&packing_params(cfg), cache_dir(cfg).as_deref());
    let mean_radius = packing.radii.iter().sum::<f64>() / packing.len().max(1) as f64;
    let heights: Vec<f64> = SURFACE_HEIGHTS.iter().map(|f| f * mean_radius).collect();
    // The sample moves along −z onto the plate (impact.rs: Impact::new).
    let impact = packing.leading_counts(-glam::DVec3::Z, &heights);
    let mut per_height: Vec<Vec<usize>> = vec![Vec::new(); heights.len()];
    for d in fibonacci_directions(SURFACE_DIRECTIONS) {
        for (k, n) in packing.leading_counts(d, &heights).into_iter().enumerate() {
            per_height[k].push(n);
        }
    }
    let quiet = args.run.quiet;
    if !quiet {
        println!(
            "calibrate surface: sphere R = {} mm, {} particles (mean radius {:.1} µm), seed {}; \
             particles within h of the first to touch, impact direction and {SURFACE_DIRECTIONS} directions",
            cfg.sample.radius * 1e3,
            packing.len(),
            mean_radius * 1e6,
            cfg.seed
        );
        println!("     h (µm)   h/r   impact   mean   10 %  median  90 %");
    }
    let mut table = RowWriter::<SurfaceRow>::create(dir.root())?;
    let mut rows = Vec::new();
    for (k, counts) in per_height.iter_mut().enumerate() {
        counts.sort_unstable();
        let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
        let (p10, p50, p90) = (
            quantile(counts, 0.1),
            quantile(counts, 0.5),
            quantile(counts, 0.9),
        );
        let row = SurfaceRow {
            height: heights[k],
            height_over_radius: SURFACE_HEIGHTS[k],
            impact_direction: impact[k] as u64,
            mean,
            p10: p10 as u64,
            median: p50 as u64,
            p90: p90 as u64,
        };
        table.write(&row)?;
        if !quiet {
            println!(
                "  {:9.1} {:5.2} {:8} {:6.1} {:6} {:6} {:6}",
                heights[k] * 1e6,
                SURFACE_HEIGHTS[k],
                impact[k],
                mean,
                p10,
                p50,
                p90
            );
        }
        rows.push(row);
    }
    table.flush()?;
    Ok(json!({
        "radius": cfg.sample.radius,
        "particles": packing.len(),
        "mean_particle_radius": mean_radius,
        "directions": SURFACE_DIRECTIONS,
        "rows": rows,
    }))
}

fn cache_dir(cfg: &ImpactConfig) -> Option<std::path::PathBuf> {
    if cfg.sample.cache_packings {
        default_cache_dir()
    } else {
        None
    }
}

fn threshold_words(cfg: &ImpactConfig) -> String {
    let b = &cfg.breaking;
    match b.thresholds {
        shatter_3d::config::ThresholdKind::Fixed => format!(
            "fixed (ε_th = {}, Θ_th = {}°)",
            b.strain_threshold, b.bend_threshold_deg
        ),
        shatter_3d::config::ThresholdKind::Weibull => format!(
            "Weibull (λ_ε = {}, λ_Θ = {}°, m = {})",
            b.weibull_strain_scale, b.weibull_bend_scale_deg, b.weibull_shape
        ),
    }
}
