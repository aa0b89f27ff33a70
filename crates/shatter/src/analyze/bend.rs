//! `shatter analyze bend-*`: docs/experiments.md part A (A1–A6) over `shatter bend`
//! run directories, with tables, plots and the key numbers printed.

use std::path::{Path, PathBuf};

use shatter_analysis::bend::{
    self, BendGroup, BurstAnalysis, CrackAnalysis, DamageAnalysis, ForceAnalysis, ProfileAnalysis,
    StressAnalysis,
};
use shatter_analysis::fbm::ExponentOptions;
use shatter_analysis::{BendOptions, BendRun, FitRow, SOURCE_ENDS, WaitingTimes, load_bend_runs};

use super::{AnalyzeArgs, Measurement, Skipped, fail, figure, pm, table};
use crate::Failure;

fn options(args: &AnalyzeArgs) -> Result<BendOptions, Failure> {
    if args.powerlaw_replicas < 2 {
        return Err(Failure::input(format!(
            "--powerlaw-replicas {} is not allowed: expected at least 2",
            args.powerlaw_replicas
        )));
    }
    let mut exponent = ExponentOptions::default();
    exponent.bootstrap.replicas = args.powerlaw_replicas;
    let tip_window = match args.tip_window[..] {
        [lo, hi] => (lo, hi),
        _ => {
            return Err(Failure::input(format!(
                "--tip-window {:?} is not allowed: expected two fractions LO,HI",
                args.tip_window
            )));
        }
    };
    let o = BendOptions {
        t_corr_steps: args.t_corr_steps,
        max_spread_per_break: args.burst_spread,
        waiting: if args.waiting_after_filter {
            WaitingTimes::AfterFilter
        } else {
            WaitingTimes::BeforeFilter
        },
        bins_per_decade: args.bins_per_decade,
        tip_window,
        profile_bin: args.profile_bin,
        map_cell: args.map_cell,
        exponent,
        ..BendOptions::default()
    };
    o.check().map_err(|e| {
        Failure::input(format!(
            "{e} (options --t-corr-steps, --burst-spread, --bins-per-decade, --tip-window, --profile-bin, --map-cell)"
        ))
    })?;
    Ok(o)
}

fn number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "-".into()
    }
}

/// Prints fit rows: one line per parameter, or the reason of a failed fit.
fn print_fits(fits: &[&FitRow]) {
    let mut last_form = String::new();
    for f in fits {
        let head = format!(
            "{} {}{} {}",
            f.limit,
            if f.weibull_shape.is_finite() {
                format!("m = {} ", f.weibull_shape)
            } else {
                "all m ".into()
            },
            f.quantity,
            f.form
        );
        if head != last_form {
            println!("  {head} ({} points)", f.points);
            last_form = head;
        }
        if f.parameter.is_empty() {
            println!("      no fit: {}", f.note);
            continue;
        }
        let ci = if f.ci_low.is_finite() {
            format!(" [{:.4}, {:.4}]", f.ci_low, f.ci_high)
        } else {
            String::new()
        };
        let chi = if f.reduced_chi2.is_finite() {
            format!(" (chi2/dof {:.3})", f.reduced_chi2)
        } else {
            String::new()
        };
        let note = if f.note.contains(bend::UNDETERMINED) {
            " (not determined)"
        } else {
            ""
        };
        println!(
            "      {:<8} = {}{ci}{chi}{note}",
            f.parameter,
            pm(f.value, f.error)
        );
    }
}

fn groups_line(runs: &[BendRun]) {
    for g in bend::group_bend_runs(runs) {
        println!("  {}: {} run(s)", g.label(), g.runs.len());
    }
}

fn a1(runs: &[BendRun], o: &BendOptions, out: &Path) -> Result<ForceAnalysis, Failure> {
    println!("A1 constitutive curve F(t)/F_max");
    let a = bend::bend_force(runs, o).map_err(fail)?;
    table(out, "a1_force", &a.curves)?;
    table(out, "a1_force_runs", &a.runs)?;
    table(out, "a1_force_mean", &a.means)?;
    figure(out, "a1_force", &bend::plot_force(runs, &a))?;
    println!(
        "  {:<22} {:>5} {:>24} {:>24} {:>24}",
        "group", "runs", "F_max (N)", "t_peak (s)", "t_tot (s)"
    );
    for g in bend::group_bend_runs(runs) {
        let rows: Vec<_> = a
            .runs
            .iter()
            .filter(|r| r.limit == g.limit && r.weibull_shape == g.weibull_shape)
            .collect();
        let mean = |f: &dyn Fn(&&bend::ForceRunRow) -> f64| {
            let v: Vec<f64> = rows.iter().map(f).filter(|v| v.is_finite()).collect();
            let m = shatter_analysis::points::MeanSe::of(&v);
            format!("{:.4e} ± {:.1e}", m.mean, m.se)
        };
        println!(
            "  {:<22} {:>5} {:>24} {:>24} {:>24}",
            g.label(),
            rows.len(),
            mean(&|r| r.peak_force),
            mean(&|r| r.peak_time),
            mean(&|r| r.last_break_time)
        );
    }
    quasi_static_check(runs, out)?;
    Ok(a)
}

/// The quasi-static check of A1 (docs/experiments.md A1): the phase after the
/// peak against the plate speed, where a group has runs at two or more.
fn quasi_static_check(runs: &[BendRun], out: &Path) -> Result<(), Failure> {
    let q = shatter_analysis::quasi_static(runs);
    table(out, "a1_quasi_static", &q.phases)?;
    if !q.ratios.is_empty() {
        table(out, "a1_quasi_static_ratio", &q.ratios)?;
    }
    let speeds = |r: &shatter_analysis::PhaseRow| {
        q.phases
            .iter()
            .filter(|p| p.limit == r.limit && p.weibull_shape == r.weibull_shape)
            .count()
    };
    if q.phases.iter().all(|p| speeds(p) < 2) {
        println!(
            "  quasi-static check: one plate speed per group (it compares runs at two or more)"
        );
        return Ok(());
    }
    println!("  quasi-static check: phase after the peak t_tot - t_peak against v0");
    for p in q.phases.iter().filter(|p| speeds(p) >= 2) {
        println!(
            "    {} m = {} v0 = {} m/s: {} run(s) ({} left out), phase {} ms, plate travel {} mm",
            p.limit,
            p.weibull_shape,
            p.plate_velocity,
            p.runs,
            p.left_out,
            pm(1e3 * p.phase, 1e3 * p.phase_err),
            pm(1e3 * p.travel, 1e3 * p.travel_err)
        );
    }
    for r in &q.ratios {
        println!(
            "    {} m = {} {} -> {} m/s: phase ratio {} (1/v0: {:.3}; off by {:+.0} %), T ~ v0^{} -> {}",
            r.limit,
            r.weibull_shape,
            r.v_low,
            r.v_high,
            pm(r.ratio, r.ratio_err),
            r.expected,
            100.0 * r.deviation,
            pm(r.exponent, r.exponent_err),
            if r.plate_driven {
                "plate-driven (within 25 %)"
            } else {
                "not plate-driven (outside 25 %)"
            }
        );
    }
    println!("    (A1 to A6 pool the speeds of a group)");
    Ok(())
}

fn a2(runs: &[BendRun], out: &Path) -> Result<DamageAnalysis, Failure> {
    println!("A2 damage before the peak D(m)");
    let a = bend::bend_damage(runs);
    table(out, "a2_damage", &a.points)?;
    table(out, "a2_damage_fit", &a.fits)?;
    figure(out, "a2_damage", &bend::plot_damage(&a))?;
    for p in &a.points {
        println!(
            "  {:<11} m = {:<6} D = {} ({} runs)",
            p.limit,
            p.weibull_shape,
            pm(p.damage, p.damage_err),
            p.runs
        );
    }
    print_fits(&a.fits.iter().collect::<Vec<_>>());
    Ok(a)
}

fn a3(runs: &[BendRun], o: &BendOptions, out: &Path) -> Result<BurstAnalysis, Failure> {
    println!("A3 bursts");
    let a = bend::bend_bursts(runs, o).map_err(fail)?;
    table(out, "a3_bursts", &a.bursts)?;
    table(out, "a3_burst_runs", &a.runs)?;
    table(out, "a3_burst_distributions", &a.bins)?;
    table(out, "a3_burst_fits", &a.fits)?;
    table(out, "a3_burst_collapse", &a.collapsed)?;
    figure(out, "a3_bursts", &bend::plot_bursts(runs, &a))?;
    if !a.collapsed.is_empty() {
        figure(out, "a3_burst_collapse", &bend::plot_burst_collapse(&a))?;
    }
    let (bursts, dropped) = a
        .runs
        .iter()
        .fold((0, 0), |(b, d), r| (b + r.bursts, d + r.dropped));
    println!(
        "  {} bursts in {} runs; {} dropped by the spatial filter h/Delta > {} l_p; waiting times {}",
        bursts,
        a.runs.len(),
        dropped,
        o.max_spread_per_break,
        o.waiting.name().replace('_', " ")
    );
    let shown: Vec<&FitRow> = a
        .fits
        .iter()
        .filter(|f| {
            f.form == bend::DISCRETE_MLE && matches!(f.parameter.as_str(), "alpha" | "x_min" | "")
                || f.form == bend::COLLAPSE_FORM
                || f.form.contains("collapsed")
        })
        .collect();
    print_fits(&shown);
    for n in &a.notes {
        println!("  note: {n}");
    }
    windows(runs, o, out)?;
    Ok(a)
}

/// A3 at the four windows of [`bend::BURST_WINDOWS`]: the window table
/// `a3_windows.csv`, and the distributions, fits and plot of each window
/// (`…_tcorr<N>`).
fn windows(runs: &[BendRun], o: &BendOptions, out: &Path) -> Result<(), Failure> {
    println!(
        "A3 windows: t_corr = {:?} dt (10 dt is the source's literal value)",
        bend::BURST_WINDOWS
    );
    let bend::BurstWindows { rows, analyses } =
        bend::bend_burst_windows(runs, o, &bend::BURST_WINDOWS).map_err(fail)?;
    table(out, "a3_windows", &rows)?;
    for (w, a) in &analyses {
        let tag = format!("tcorr{w}");
        table(out, &format!("a3_burst_distributions_{tag}"), &a.bins)?;
        table(out, &format!("a3_burst_fits_{tag}"), &a.fits)?;
        figure(
            out,
            &format!("a3_bursts_{tag}"),
            &bend::plot_bursts(runs, a),
        )?;
    }
    println!(
        "  {:<22} {:>6} {:>9} {:>6} {:>7} {:>7} {:>6} {:>8} {:>16}",
        "group", "t_corr", "l_p/c", "bursts", "single", "mean", "max", "T_med", "alpha(size)"
    );
    for r in &rows {
        println!(
            "  {:<22} {:>6} {:>9} {:>6} {:>7.2} {:>7.2} {:>6} {:>8} {:>16}",
            format!("{} m = {}", r.limit, r.weibull_shape),
            r.t_corr_steps,
            number(r.t_corr_over_transfer_time),
            r.kept,
            r.single_fraction,
            r.mean_size,
            r.max_size,
            number(r.median_waiting_steps),
            pm(r.size_alpha, r.size_alpha_error)
        );
    }
    Ok(())
}

fn a4(runs: &[BendRun], o: &BendOptions, out: &Path) -> Result<CrackAnalysis, Failure> {
    println!("A4 crack tip and process zone");
    let a = bend::bend_crack(runs, o).map_err(fail)?;
    table(out, "a4_crack_events", &a.events)?;
    table(out, "a4_crack_runs", &a.runs)?;
    table(out, "a4_crack_lengths", &a.bins)?;
    table(out, "a4_crack_fits", &a.fits)?;
    figure(out, "a4_crack", &bend::plot_crack(runs, &a))?;
    for g in bend::group_bend_runs(runs) {
        let rows: Vec<_> = a
            .runs
            .iter()
            .filter(|r| r.limit == g.limit && r.weibull_shape == g.weibull_shape)
            .collect();
        let sum = |f: &dyn Fn(&&bend::CrackRunRow) -> usize| rows.iter().map(f).sum::<usize>();
        println!(
            "  {}: {} breaks = {} tip jumps + {} nucleations ({} with the tip in [{}, {}] of the depth) + {} inside the FPZ",
            g.label(),
            sum(&|r| r.breaks),
            sum(&|r| r.tip_jumps),
            sum(&|r| r.nucleations),
            sum(&|r| r.nucleations_near_half_height),
            o.tip_window.0,
            o.tip_window.1,
            sum(&|r| r.inside_fpz)
        );
    }
    let shown: Vec<&FitRow> = a
        .fits
        .iter()
        .filter(|f| !matches!(f.parameter.as_str(), "n_tail" | "ks"))
        .collect();
    print_fits(&shown);
    for n in &a.notes {
        println!("  note: {n}");
    }
    Ok(a)
}

fn a5(runs: &[BendRun], o: &BendOptions, out: &Path) -> Result<ProfileAnalysis, Failure> {
    println!("A5 damage profile at half height");
    let a = bend::bend_profile(runs, o).map_err(fail)?;
    table(out, "a5_profile_runs", &a.runs)?;
    table(out, "a5_damage_profile", &a.bins)?;
    table(out, "a5_damage_profile_fit", &a.fits)?;
    figure(out, "a5_damage_profile", &bend::plot_profile(runs, &a))?;
    let reached = a.runs.iter().filter(|r| r.reached).count();
    let agree = a
        .runs
        .iter()
        .filter(|r| r.half_height_csv == "agrees")
        .count();
    let checked = a
        .runs
        .iter()
        .filter(|r| r.half_height_csv != "absent")
        .count();
    println!(
        "  {reached} of {} runs reached half height; the replay agrees with half_height.csv in {agree} of {checked}",
        a.runs.len()
    );
    print_fits(&a.fits.iter().collect::<Vec<_>>());
    for n in &a.notes {
        println!("  note: {n}");
    }
    Ok(a)
}

fn a6(runs: &[BendRun], o: &BendOptions, out: &Path) -> Result<StressAnalysis, Failure> {
    println!("A6 stress ahead of the tip and stress map");
    let a = bend::bend_stress(runs, o).map_err(fail)?;
    table(out, "a6_stress_profile", &a.bins)?;
    table(out, "a6_stress_profile_fit", &a.fits)?;
    table(out, "a6_stress_map", &a.map)?;
    figure(out, "a6_stress_profile", &bend::plot_stress(runs, &a))?;
    let maps = bend::stress_heatmaps(runs, &a);
    if !maps.is_empty() {
        let [png, svg] =
            shatter_analysis::save_heatmaps(&maps, &out.join("a6_stress_map")).map_err(fail)?;
        println!(
            "  plot   {} (+ {})",
            png.display(),
            svg.file_name().unwrap_or_default().to_string_lossy()
        );
    }
    for g in bend::group_bend_runs(runs) {
        let tip = a
            .bins
            .iter()
            .find(|b| b.limit == g.limit && b.weibull_shape == g.weibull_shape);
        if let Some(b) = tip {
            println!(
                "  {}: stress at the tip bin {} Pa ({} runs)",
                g.label(),
                number(b.stress),
                b.runs
            );
        }
    }
    print_fits(&a.fits.iter().collect::<Vec<_>>());
    for n in &a.notes {
        println!("  note: {n}");
    }
    Ok(a)
}

fn out_dir(args: &AnalyzeArgs) -> Result<PathBuf, Failure> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.inputs[0].join("analysis"));
    std::fs::create_dir_all(&out)
        .map_err(|e| Failure::run(format!("cannot create {}: {e}", out.display())))?;
    Ok(out)
}

/// Why a run that stopped for `stop_reason` is left out of the analyses, or
/// `None` for a run that ended (by the source's rules, or at `run.max_time`,
/// which the tables show, unless `--source-ends-only` asks for the source's
/// ends alone).
fn left_out_because(stop_reason: &str, args: &AnalyzeArgs) -> Option<&'static str> {
    match stop_reason {
        "escaped" => Some(
            "the bar left its fixture (no plate touched it, or it slid off a support): no fracture to measure",
        ),
        "interrupted" if !args.include_interrupted => Some(
            "the run has not finished; `shatter resume` it first, or analyse it as it stands \
             with --include-interrupted",
        ),
        _ if args.source_ends_only && !SOURCE_ENDS.contains(&stop_reason) => Some(
            "not ended by the source's rules (cut through or relaxed), and --source-ends-only asks for those alone",
        ),
        _ => None,
    }
}

/// A1–A6 over `shatter bend` run directories.
pub fn run(args: &AnalyzeArgs) -> Result<(), Failure> {
    use Measurement::*;
    let o = options(args)?;
    let (runs, left_out): (Vec<BendRun>, Vec<BendRun>) = load_bend_runs(&args.inputs)
        .map_err(fail)?
        .into_iter()
        .partition(|r| left_out_because(&r.stop_reason, args).is_none());
    for r in &left_out {
        println!(
            "  left out: {} (stop `{}`: {})",
            r.dir.display(),
            r.stop_reason,
            left_out_because(&r.stop_reason, args).unwrap_or_default()
        );
    }
    for r in runs.iter().filter(|r| r.stop_reason == "interrupted") {
        println!(
            "  as it stands: {} (stop `interrupted`, --include-interrupted)",
            r.dir.display()
        );
    }
    if runs.is_empty() {
        return Err(Failure::input(
            "every bend run of the inputs ended `escaped` (the bar left its fixture) or `interrupted` \
             (not finished: `shatter resume` it, or give --include-interrupted): nothing to analyse",
        ));
    }
    let out = out_dir(args)?;
    let groups: Vec<BendGroup> = bend::group_bend_runs(&runs);
    println!(
        "{} bend runs in {} group(s) (limit, m) from {} input(s); output in {}",
        runs.len(),
        groups.len(),
        args.inputs.len(),
        out.display()
    );
    groups_line(&runs);
    match args.measurement {
        BendForce => a1(&runs, &o, &out).map(drop),
        BendDamage => a2(&runs, &out).map(drop),
        BendBursts => a3(&runs, &o, &out).map(drop),
        BendCrack => a4(&runs, &o, &out).map(drop),
        BendProfile => a5(&runs, &o, &out).map(drop),
        BendStress => a6(&runs, &o, &out).map(drop),
        BendAll => {
            let mut skipped = Skipped::default();
            skipped.note("A1", a1(&runs, &o, &out).map(drop));
            skipped.note("A2", a2(&runs, &out).map(drop));
            skipped.note("A3", a3(&runs, &o, &out).map(drop));
            skipped.note("A4", a4(&runs, &o, &out).map(drop));
            skipped.note("A5", a5(&runs, &o, &out).map(drop));
            skipped.note("A6", a6(&runs, &o, &out).map(drop));
            skipped.report();
            Ok(())
        }
        _ => unreachable!("only the bend measurements come here"),
    }
}
