//! `shatter bench`: cost per element-step of the engines, for 1 and 2 threads.
//!
//! - `impact`: the 3D engine on the R = 8.12 mm sample (about 22k particles,
//!   136k beams), timed from the moment of impact; per particle-step and per
//!   beam-step.
//! - `bend`: the 2D engine on the thesis bar (200 × 100 cells, about 20k
//!   polygons), timed on a pre-bent bar with the plates in contact; per
//!   polygon-step, per candidate-pair-step and per beam-step.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use shatter_2d::bending::{Bend, LOADING_PLATE};
use shatter_2d::config::BendConfig;
use shatter_2d::solid::StageTimers;
use shatter_3d::config::ImpactConfig;
use shatter_3d::solid::BeamKernel;
use shatter_core::integrator::Scheme;
use shatter_io::config::load;

use crate::impact_run::build_impact;
use crate::{Failure, thread_pool};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Benchmark {
    /// The impact engine (3D bonded spheres).
    Impact,
    /// The three-point-bending engine (2D Voronoi polygons).
    Bend,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// What to benchmark.
    pub what: Benchmark,
    /// Thread counts to time, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Steps timed per thread count [default: impact 2000, bend 1000].
    #[arg(long)]
    pub steps: Option<u64>,
    /// Steps run before timing [default: impact 200 (from the moment of
    /// impact), bend 200 (from the pre-bent state)].
    #[arg(long)]
    pub warmup: Option<u64>,
    /// Impact: sample radius (m).
    #[arg(long, default_value_t = 8.12e-3)]
    pub radius: f64,
    /// Impact: impact speed (m/s).
    #[arg(long, default_value_t = 150.0)]
    pub velocity: f64,
    /// Integrator: gear6 (the default of runs), gear5, gear4 or verlet (LAMMPS's).
    #[arg(long, default_value = "gear6")]
    pub integrator: String,
    /// Impact: also write the sample as a LAMMPS data file (bench/lammps).
    #[arg(long)]
    pub export_lammps: Option<PathBuf>,
    /// Impact: override a key of the default config, e.g. `--set
    /// breaking.preset=bending-healing` (repeatable); --radius, --velocity and
    /// --integrator still apply.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Bend: length of the bar in cells (`bar.length_cells`).
    #[arg(long, default_value_t = 200)]
    pub length_cells: usize,
    /// Bend: depth of the bar in cells (`bar.depth_cells`).
    #[arg(long, default_value_t = 100)]
    pub depth_cells: usize,
    /// Bend: strain of the outer fibres of the pre-bent bar (1); 0 starts
    /// from the bar at rest, with only the plates touching.
    #[arg(long, default_value_t = 1e-3)]
    pub prestrain: f64,
    /// Bend: do not time the reference algorithm (every overlap clipped)
    /// next to the engine: half the run time, and a profile of the engine
    /// alone.
    #[arg(long)]
    pub no_reference: bool,
    /// Impact: run the whole run, to its stop rule or `run.max_time`, instead
    /// of a fixed number of steps (the warm-up is then 0): the cost of a real run.
    #[arg(long, conflicts_with_all = ["steps", "warmup"])]
    pub until_stop: bool,
    /// Impact: write the time of each stage per window of `--stages-every`
    /// steps, with the intact beams, contact pairs and fragments, to this CSV
    /// (one file per thread count: `NAME.t<threads>.csv`).
    #[arg(long)]
    pub stages: Option<PathBuf>,
    /// Implementations of the beam law (bend: and of the contact law of
    /// pressed pairs) to time, comma-separated: scalar, avx2, or auto (the
    /// widest this CPU runs). They give the same bits.
    /// Several are timed in one run, switching every `--alternate-every`
    /// steps; the first is the baseline of the "vs the first kernel" column.
    #[arg(long, value_delimiter = ',', default_value = "auto")]
    pub kernels: Vec<String>,
    /// With several `--kernels`: steps between switches of kernel in the one
    /// timed run.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..))]
    pub alternate_every: u64,
    /// Steps per row of `--stages`.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..))]
    pub stages_every: u64,
}

/// The header of `--stages`: the window's end, then seconds per stage in the window.
const STAGES_HEADER: &str = "step,time,wall_seconds,predict,neighbours,beams,breaks,contacts,gather,correct,heal,intact_beams,contact_pairs,fragments,damage,rebuilds";

/// One row of `--stages`: the stage seconds since `before`, and the state now.
fn stages_row(impact: &shatter_3d::impact::Impact, before: &Timers3, wall: f64) -> String {
    let t = &impact.solid.timers;
    let d = [
        t.predict - before.predict,
        t.neighbours - before.neighbours,
        t.beams - before.beams,
        t.breaks - before.breaks,
        t.contacts - before.contacts,
        t.gather - before.gather,
        t.correct - before.correct,
        t.heal - before.heal,
    ];
    let solid = &impact.solid;
    let intact = solid.beams.len() - solid.beams.broken();
    let cells: Vec<String> = [solid.step as f64, solid.time, wall]
        .into_iter()
        .chain(d)
        .map(|x| format!("{x:e}"))
        .chain([
            intact.to_string(),
            solid.contact_pairs().to_string(),
            impact.fragments().1.len().to_string(),
            format!("{:e}", impact.damage()),
            solid.rebuilds.to_string(),
        ])
        .collect();
    cells.join(",")
}

type Timers3 = shatter_3d::solid::StageTimers;

/// The kernels named by `--kernels`, each checked against this CPU.
fn kernels(names: &[String]) -> Result<Vec<BeamKernel>, Failure> {
    names
        .iter()
        .map(|name| {
            let kernel = match name.as_str() {
                "auto" => BeamKernel::detect(),
                other => *BeamKernel::ALL
                    .iter()
                    .find(|k| k.name() == other)
                    .ok_or_else(|| {
                        Failure::input(format!(
                            "--kernels {other} is not allowed: expected scalar, avx2 or auto"
                        ))
                    })?,
            };
            if kernel.available() {
                Ok(kernel)
            } else {
                Err(Failure::input(format!(
                    "--kernels {name}: this CPU does not run it (it runs {})",
                    BeamKernel::detect().name()
                )))
            }
        })
        .collect()
}

fn scheme(name: &str) -> Result<Scheme, Failure> {
    match name {
        "gear4" => Ok(Scheme::Gear4),
        "gear5" => Ok(Scheme::Gear5),
        "gear6" => Ok(Scheme::Gear6),
        "verlet" => Ok(Scheme::Verlet),
        other => Err(Failure::input(format!(
            "--integrator {other} is not allowed: expected gear4, gear5, gear6 or verlet"
        ))),
    }
}

pub fn run(args: &BenchArgs) -> Result<(), Failure> {
    match args.what {
        Benchmark::Impact => impact(args),
        Benchmark::Bend => bend(args),
    }
}

fn impact(args: &BenchArgs) -> Result<(), Failure> {
    let steps = args.steps.unwrap_or(2000);
    let warmup = args.warmup.unwrap_or(200);
    let mut cfg: ImpactConfig =
        load(&crate::impact_run::SOURCE, None, &args.sets, None).map_err(|e| Failure {
            code: 2,
            messages: e.messages(),
        })?;
    cfg.sample.radius = args.radius;
    cfg.impact.velocity = args.velocity;
    cfg.run.integrator = scheme(&args.integrator)?;
    let kernels = kernels(&args.kernels)?;
    // Benchmarks time the engine alone; the run is long enough to break beams.
    // With --until-stop it is the real run, to its stop rule or run.max_time.
    let warmup = if args.until_stop { 0 } else { warmup };
    if !args.until_stop {
        cfg.run.max_time = f64::INFINITY;
    }
    let template = build_impact(&cfg);
    let n = template.solid.len();
    let beams = template.solid.beams.len();
    println!(
        "bench impact: R = {} m, {} particles, {} beams (coordination {:.2}), dt = {} s, {}, {}",
        args.radius,
        n,
        beams,
        template.coordination,
        cfg.run.dt,
        args.integrator,
        if args.until_stop {
            "the whole run".to_string()
        } else {
            format!("{warmup} warm-up + {steps} timed steps")
        }
    );
    if let Some(path) = &args.export_lammps {
        let p = &template.solid.particles;
        let positions: Vec<[f64; 3]> = p.translation.x.iter().map(|x| x.to_array()).collect();
        let bonds: Vec<(u32, u32)> = template
            .solid
            .beams
            .ends
            .iter()
            .map(|e| (e[0], e[1]))
            .collect();
        shatter_io::lammps::write_lammps_data(
            path,
            &positions,
            &p.radius,
            cfg.material.particle_density,
            &bonds,
            [0.0, 0.0, -args.velocity],
        )?;
        println!("wrote the sample as LAMMPS data to {}", path.display());
    }
    drop(template);
    let mut baseline = None;
    for &threads in &args.threads {
        let pool = thread_pool(Some(threads))?;
        let (timings, broken) = pool.install(|| {
            let mut impact = build_impact(&cfg);
            for _ in 0..warmup {
                impact.step().map_err(|e| Failure::run(e.to_string()))?;
            }
            let mut table = args
                .stages
                .as_ref()
                .map(|_| vec![STAGES_HEADER.to_string()]);
            let memory_start = (impact.solid.memory(), impact.solid.contact_pairs());
            let mut before = impact.solid.timers;
            let start = Instant::now();
            // Per kernel: wall seconds of its steps, seconds of their beam
            // stage, steps. With several kernels the run switches between them
            // every `--alternate-every` steps, so that each meets the same
            // state of the run and of the machine.
            let mut timings = vec![(0.0, 0.0, 0_u64); kernels.len()];
            let mut timed = 0;
            while if args.until_stop {
                impact.stop_reason().is_none()
            } else {
                timed < steps
            } {
                let which = (timed / args.alternate_every) as usize % kernels.len();
                impact.solid.set_beam_kernel(kernels[which]);
                let beams_before = impact.solid.timers.beams;
                let step_start = Instant::now();
                impact.step().map_err(|e| Failure::run(e.to_string()))?;
                let t = &mut timings[which];
                t.0 += step_start.elapsed().as_secs_f64();
                t.1 += impact.solid.timers.beams - beams_before;
                t.2 += 1;
                timed += 1;
                if let Some(rows) = table.as_mut()
                    && impact.solid.step.is_multiple_of(args.stages_every)
                {
                    rows.push(stages_row(&impact, &before, start.elapsed().as_secs_f64()));
                    before = impact.solid.timers;
                }
            }
            let seconds = start.elapsed().as_secs_f64();
            if let (Some(rows), Some(path)) = (table.as_mut(), &args.stages) {
                rows.push(stages_row(&impact, &before, seconds));
                let path = path.with_extension(format!("t{threads}.csv"));
                shatter_io::rundir::write_atomic(&path, (rows.join("\n") + "\n").as_bytes())?;
                println!(
                    "  stages per {} steps: {}",
                    args.stages_every,
                    path.display()
                );
            }
            if args.until_stop {
                println!(
                    "  the whole run: {timed} steps to t = {:.4e} s ({}), {seconds:.1} s",
                    impact.solid.time,
                    impact.stop_reason().map_or("?", |r| r.as_str())
                );
            }
            println!(
                "  stage seconds (warm-up included): {:?}",
                impact.solid.timers
            );
            let memory_end = (impact.solid.memory(), impact.solid.contact_pairs());
            for (when, (m, pairs)) in [("start", memory_start), ("end", memory_end)] {
                let per = |bytes: usize| bytes as f64 / n as f64;
                println!(
                    "  memory at the {when} of the timed steps: {:.0} B per particle (particles {:.0}, beams {:.0}, contacts {:.0}; {:.0} B per beam, {} contact pairs)",
                    per(m.total()),
                    per(m.particles),
                    per(m.beams),
                    per(m.contacts),
                    m.beams as f64 / beams as f64,
                    pairs,
                );
            }
            if impact.solid.healed() > 0 {
                println!(
                    "  healed beams: {} (beams now {})",
                    impact.solid.healed(),
                    impact.solid.beams.len()
                );
            }
            Ok::<_, Failure>((timings, impact.solid.beams.broken()))
        })?;
        let bandwidth = pool.install(copy_bandwidth);
        let ns_limit = BYTES_PER_BEAM_STEP / bandwidth * 1e9;
        println!(
            "  memory: STREAM-like copy {:.1} GB/s on {threads} thread(s); {BYTES_PER_BEAM_STEP} B per beam-step at that rate = {ns_limit:.2} ns",
            bandwidth * 1e-9,
        );
        let mut first_kernel = None;
        for (kernel, &(seconds, beam_seconds, steps)) in kernels.iter().zip(&timings) {
            let steps = steps.max(1);
            let per_step = seconds / steps as f64;
            let ns_particle = per_step * 1e9 / n as f64;
            let ns_beam = per_step * 1e9 / beams as f64;
            let ns_beam_stage = beam_seconds / steps as f64 * 1e9 / beams as f64;
            let base = *baseline.get_or_insert(per_step);
            let kernel_base = *first_kernel.get_or_insert(per_step);
            println!(
                "kernel = {}, threads = {threads}: {:.3} ms/step, {:.2} ns per particle-step, {:.2} ns per beam-step (beam stage {:.2}), {:.2}x the memory limit, speed-up vs first = {:.2}x, vs the first kernel = {:.2}x, broken beams = {broken}",
                kernel.name(),
                per_step * 1e3,
                ns_particle,
                ns_beam,
                ns_beam_stage,
                ns_beam / ns_limit,
                base / per_step,
                kernel_base / per_step,
            );
            println!(
                "SHATTER_BENCH kernel={} threads={threads} ns_per_beam_step={ns_beam:.4} ns_per_particle_step={ns_particle:.4} ns_per_beam_step_beam_stage={ns_beam_stage:.4} memory_limit_ns_per_beam_step={ns_limit:.4} steps={steps} particles={n} beams={beams}",
                kernel.name(),
            );
        }
    }
    Ok(())
}

/// The bar of the bend benchmark: the default config at the asked size.
fn bend_config(args: &BenchArgs) -> Result<BendConfig, Failure> {
    let mut cfg = BendConfig::default();
    cfg.bar.length_cells = args.length_cells;
    cfg.bar.depth_cells = args.depth_cells;
    cfg.run.integrator = scheme(&args.integrator)?;
    if !(args.prestrain.is_finite() && (0.0..0.05).contains(&args.prestrain)) {
        return Err(Failure::input(format!(
            "--prestrain {} is not allowed: expected a strain in [0, 0.05)",
            args.prestrain
        )));
    }
    Ok(cfg)
}

/// Puts the bar into the pure-bending state of outer-fibre strain `strain`,
/// sagging between the supports (Euler–Bernoulli: u_x = −κ (y − D/2)(x − L/2),
/// u_y = κ/2 ((x − L/2)² − (L/2 − inset)²), φ = κ (x − L/2), κ = 2ε/D), and
/// lowers the loading plate onto the sagged top: the top half in compression
/// (polygons overlapping their neighbours), the bottom half in tension, every
/// plate in contact. A state of the kind a run reaches before the force peak,
/// without the ~10⁵ steps of loading.
fn prebend(bend: &mut Bend, cfg: &BendConfig, strain: f64) {
    let lp = cfg.bar.cell_size;
    let (length, depth) = (
        cfg.bar.length_cells as f64 * lp,
        cfg.bar.depth_cells as f64 * lp,
    );
    let inset = cfg.plates.support_inset_cells * lp;
    let kappa = 2.0 * strain / depth;
    let (mid_x, mid_y) = (0.5 * length, 0.5 * depth);
    let span2 = (mid_x - inset).powi(2);
    let p = &mut bend.solid.polygons;
    for (x, phi) in p.translation.x.iter_mut().zip(p.rotation.x.iter_mut()) {
        let (dx, dy) = (x.x - mid_x, x.y - mid_y);
        x.x -= kappa * dy * dx;
        x.y += 0.5 * kappa * (dx * dx - span2);
        *phi = kappa * dx;
    }
    bend.solid.plates[LOADING_PLATE].initial_position.y -= 0.5 * kappa * span2;
}

/// Bytes a beam-step must move at the least, as the issue of the second speed
/// round estimated it: the beam's rest state, stiffness, ends and thresholds
/// read, its loads and state written, and its share of the particle data read
/// and of the loads read again by the gather (about 300 B).
pub const BYTES_PER_BEAM_STEP: f64 = 300.0;

/// A STREAM-like copy (`b[i] = a[i]` over 2 × 128 MiB, best of 5) on the
/// current rayon pool: bytes read plus bytes written per second.
fn copy_bandwidth() -> f64 {
    use rayon::prelude::*;
    let n = 16 << 20;
    let a = vec![1.0_f64; n];
    let mut b = vec![0.0_f64; n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        b.par_chunks_mut(1 << 16)
            .zip(a.par_chunks(1 << 16))
            .for_each(|(b, a)| b.copy_from_slice(a));
        best = best.min(start.elapsed().as_secs_f64());
        std::hint::black_box(&b);
    }
    2.0 * (n * 8) as f64 / best
}

/// CPU time used by this process so far (s), from `/proc/self/stat` (Linux;
/// USER_HZ = 100 ticks per second there); `None` elsewhere. The timed window
/// divided by it tells whether other work on the machine took the cores.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name "(...)": state is field 3, utime 14, stime 15.
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// The stage timers as (name, seconds) pairs, in the order of the step.
fn stages(t: &StageTimers) -> [(&'static str, f64); 8] {
    [
        ("predict", t.predict),
        ("neighbours", t.neighbours),
        ("world", t.world),
        ("beams", t.beams),
        ("breaks", t.breaks),
        ("contacts", t.contacts),
        ("gather", t.gather),
        ("correct", t.correct),
    ]
}

/// Blocks of the timed window in which `bench bend` alternates the reference
/// (every overlap clipped) and the engine.
const REFERENCE_BLOCKS: u64 = 4;

fn bend(args: &BenchArgs) -> Result<(), Failure> {
    let steps = args.steps.unwrap_or(1000);
    let warmup = args.warmup.unwrap_or(200);
    let kernel_list = kernels(&args.kernels)?;
    let cfg = bend_config(args)?;
    let build = |cfg: &BendConfig| {
        let mut bend = Bend::new(cfg).map_err(|e| Failure::input(e.to_string()))?;
        bend.solid.set_beam_kernel(kernel_list[0]);
        if args.prestrain > 0.0 {
            prebend(&mut bend, cfg, args.prestrain);
        }
        Ok::<_, Failure>(bend)
    };
    let template = build(&cfg)?;
    let n = template.solid.len();
    let beams = template.solid.beams.len();
    println!(
        "bench bend: {} × {} cells, {} polygons, {} beams, dt = {:.3e} s, {}, outer-fibre prestrain {}, {} warm-up + {} timed steps, beam kernel {}",
        cfg.bar.length_cells,
        cfg.bar.depth_cells,
        n,
        beams,
        template.dt,
        args.integrator,
        args.prestrain,
        warmup,
        steps,
        kernel_list
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    drop(template);
    let mut baseline = None;
    for &threads in &args.threads {
        let pool = thread_pool(Some(threads))?;
        let (seconds, reference_seconds, per_kernel, window) = pool.install(|| {
            // The same bar twice: with the overlaps from the last step's
            // crossing edges (the engine) and with every overlap clipped (the
            // reference algorithm), timed in alternating blocks so that both
            // meet the same state of the machine.
            let mut bend = build(&cfg)?;
            let mut reference = if args.no_reference {
                None
            } else {
                let mut reference = build(&cfg)?;
                reference.solid.reuse_crossing_edges = false;
                Some(reference)
            };
            for _ in 0..warmup {
                bend.step().map_err(|e| Failure::run(e.to_string()))?;
                if let Some(reference) = &mut reference {
                    reference.step().map_err(|e| Failure::run(e.to_string()))?;
                }
            }
            let before = bend.solid.timers;
            let rebuilds = bend.solid.rebuilds();
            let broken = bend.broken;
            // Pairs and overlaps sampled through the window (the lists may be
            // rebuilt in it).
            let (mut pairs, mut overlaps) = ((0, 0), (0, 0));
            let (samples, mut taken) = (10.min(steps.max(1)), 0);
            let cpu_start = process_cpu_seconds();
            let (mut seconds, mut reference_seconds) = (0.0, 0.0);
            let blocks = REFERENCE_BLOCKS.min(steps.max(1));
            let mut k = 0;
            // Per kernel: seconds, beam-stage seconds, steps.
            let mut per_kernel = vec![(0.0, 0.0, 0.0, 0u64); kernel_list.len()];
            for block in 0..blocks {
                let block_steps = steps * (block + 1) / blocks - steps * block / blocks;
                if let Some(reference) = &mut reference {
                    let start = Instant::now();
                    for _ in 0..block_steps {
                        reference.step().map_err(|e| Failure::run(e.to_string()))?;
                    }
                    reference_seconds += start.elapsed().as_secs_f64();
                }
                let start = Instant::now();
                for _ in 0..block_steps {
                    // The kernels (the same bits) take turns every
                    // --alternate-every steps.
                    let which = ((k / args.alternate_every) as usize) % kernel_list.len();
                    bend.solid.set_beam_kernel(kernel_list[which]);
                    let timers = &bend.solid.timers;
                    let (step_start, beams_before, contacts_before) =
                        (Instant::now(), timers.beams, timers.contacts);
                    bend.step().map_err(|e| Failure::run(e.to_string()))?;
                    let slot = &mut per_kernel[which];
                    slot.0 += step_start.elapsed().as_secs_f64();
                    slot.1 += bend.solid.timers.beams - beams_before;
                    slot.2 += bend.solid.timers.contacts - contacts_before;
                    slot.3 += 1;
                    k += 1;
                    if k % (steps.max(1) / samples).max(1) == 0 {
                        // Ten scans of the lists per window: negligible.
                        let (a, b) = bend.solid.candidate_pairs();
                        let (c, d) = bend.solid.overlapping_pairs();
                        pairs = (pairs.0 + a, pairs.1 + b);
                        overlaps = (overlaps.0 + c, overlaps.1 + d);
                        taken += 1;
                    }
                }
                seconds += start.elapsed().as_secs_f64();
            }
            let cpu = cpu_start.zip(process_cpu_seconds()).map(|(a, b)| b - a);
            let after = bend.solid.timers;
            let s = taken.max(1);
            Ok::<_, Failure>((
                seconds,
                reference_seconds,
                per_kernel,
                (
                    stages(&before),
                    stages(&after),
                    (pairs.0 / s, pairs.1 / s),
                    (overlaps.0 / s, overlaps.1 / s),
                    bend.solid.rebuilds() - rebuilds,
                    bend.broken - broken,
                    bend.plate_force(),
                    cpu,
                ),
            ))
        })?;
        let (before, after, pairs, overlaps, rebuilds, broken, force, cpu) = window;
        let per_step = seconds / steps as f64;
        let ns = |count: usize| per_step * 1e9 / count.max(1) as f64;
        let base = *baseline.get_or_insert(per_step);
        println!(
            "threads = {threads}: {:.3} ms/step, {:.1} ns per polygon-step, {:.1} ns per contact-pair-step, {:.1} ns per beam-step, speed-up vs first = {:.2}x",
            per_step * 1e3,
            ns(n),
            ns(pairs.0 + pairs.1),
            ns(beams),
            base / per_step
        );
        let reference_per_step = reference_seconds / steps as f64;
        if !args.no_reference {
            println!(
                "  reference (every overlap clipped, same run, alternating blocks): {:.3} ms/step; crossing edges {:.2}x faster",
                reference_per_step * 1e3,
                reference_per_step / per_step
            );
        }
        println!(
            "  contact pairs (candidates examined per step, mean of the window): {} polygon-polygon ({} overlapping), {} polygon-plate ({} overlapping)",
            pairs.0, overlaps.0, pairs.1, overlaps.1
        );
        // The ticks are 10 ms: a shorter window says nothing.
        let cpu_use =
            cpu.filter(|_| seconds + reference_seconds >= 1.0)
                .map_or("unknown".to_string(), |c| {
                    let wall = seconds + reference_seconds;
                    format!("{:.0} %", 100.0 * c / (wall * threads as f64))
                });
        println!(
            "  window: {rebuilds} candidate rebuilds, {broken} beams broken, plate force {force:.3e} N, CPU use {cpu_use} of {threads} core(s)"
        );
        let stage_text: Vec<String> = before
            .iter()
            .zip(&after)
            .map(|((name, a), (_, b))| {
                let share = 100.0 * (b - a) / seconds;
                format!(
                    "{name} {:.3} ms ({share:.0} %)",
                    (b - a) * 1e3 / steps as f64
                )
            })
            .collect();
        println!("  per step: {}", stage_text.join(", "));
        if kernel_list.len() > 1 {
            let first = per_kernel[0].0 / per_kernel[0].3.max(1) as f64;
            for (kernel, &(secs, beam_secs, contact_secs, count)) in
                kernel_list.iter().zip(&per_kernel)
            {
                let count = count.max(1) as f64;
                let (per, beam_per, contact_per) =
                    (secs / count, beam_secs / count, contact_secs / count);
                println!(
                    "  kernel = {}: {:.3} ms/step, beam stage {:.3} ms ({:.1} ns per beam), contact stage {:.3} ms ({:.1} ns per overlapping pair), vs the first kernel = {:.2}x ({} steps, alternating every {})",
                    kernel.name(),
                    per * 1e3,
                    beam_per * 1e3,
                    beam_per * 1e9 / beams.max(1) as f64,
                    contact_per * 1e3,
                    contact_per * 1e9 / overlaps.0.max(1) as f64,
                    first / per,
                    count,
                    args.alternate_every
                );
                println!(
                    "SHATTER_BENCH bench=bend kernel={} threads={threads} ms_per_step={:.4} beam_stage_ms_per_step={:.4} contact_stage_ms_per_step={:.4} steps={} polygons={n} beams={beams}",
                    kernel.name(),
                    per * 1e3,
                    beam_per * 1e3,
                    contact_per * 1e3,
                    count
                );
            }
        }
        let reference_field = if args.no_reference {
            String::new()
        } else {
            format!(" reference_ms_per_step={:.4}", reference_per_step * 1e3)
        };
        println!(
            "SHATTER_BENCH bench=bend threads={threads} ms_per_step={:.4}{reference_field} ns_per_polygon_step={:.4} ns_per_pair_step={:.4} ns_per_beam_step={:.4} steps={steps} polygons={n} beams={beams} pairs={} overlapping={}",
            per_step * 1e3,
            ns(n),
            ns(pairs.0 + pairs.1),
            ns(beams),
            pairs.0 + pairs.1,
            overlaps.0 + overlaps.1
        );
    }
    Ok(())
}
