//! `shatter analyze`: the measurements of docs/experiments.md parts A (`shatter
//! bend` runs), B (`shatter impact` runs) and D (`shatter fbm` runs) from run
//! directories and campaigns, as tidy CSV tables, PNG + SVG plots and the key
//! numbers on the terminal. All the work is in `shatter-analysis`; this is the
//! command line over it.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use shatter_analysis::{
    AnalysisError, Bootstrap, Contents, CriticalVelocity, DamageRateOptions, Figure, FssOptions,
    MassDistributionOptions, MeanMassRow, OrderParameterRow, Run, SampleElasticity,
    critical_velocities, damage_rate, fit_elastic, fit_total_damage, fss, load_runs,
    mass_distribution, mean_mass, order_parameter, total_damage, write_csv,
};

use crate::Failure;
use shatter_analysis::BendOptions;

/// Part A: the `bend-*` measurements.
mod bend;

use shatter_analysis::fbm::{
    AvalancheOptions as FbmAvalancheOptions, fbm_avalanches, fbm_damage, load_fbm_runs,
    plot_fbm_avalanches, plot_fbm_damage,
};

/// Which measurement to make.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measurement {
    /// A1: F(t)/F_max against t/t_peak of every `shatter bend` run and the mean
    /// per (limit, m); F_max, t_peak and t_tot (time of the last break).
    /// Tables a1_force*.csv, plot a1_force.
    BendForce,
    /// A2: damage before the peak D against the Weibull m per limit (mean and
    /// standard error over runs), fit D(m) = B + A m^(-mu) (needs 4 values of m).
    /// Tables a2_damage*.csv, plot a2_damage.
    BendDamage,
    /// A3: bursts (breaks closer than t_corr; h/Delta > 2 l_p dropped, see
    /// --burst-spread, --t-corr-steps, --waiting-after-filter): P(size),
    /// P(duration), P(waiting time) per (limit, m), discrete MLE exponents with
    /// bootstrap CI, the collapse P(x) = mean^beta f(x/mean^alpha) over m, and
    /// fits of a x^(-tau) exp(-(x/b)^delta). Tables a3_*.csv, plots a3_bursts,
    /// a3_burst_collapse.
    BendBursts,
    /// A4: crack tip (first intact interface beam from the bottom) and process
    /// zone after every break; crack-tip jumps l_CTJ (whole run) and nucleations
    /// l_nucl (tip within --tip-window of the depth), their distributions, fits
    /// a l^(-gamma) + c exp(-l/b) and l^(-kappa). Needs interface.csv.
    /// Tables a4_*.csv, plot a4_crack.
    BendCrack,
    /// A5: damage profile d(r) ahead of the tip when it passes half height,
    /// replayed from breaks.csv (checked against half_height.csv), pooled per
    /// (limit, m) in bins of --profile-bin l_p; fit r^(-rho) exp(-r/r0).
    /// Tables a5_*.csv, plot a5_damage_profile.
    BendProfile,
    /// A6: mean axial stress of the intact interface beams against the distance
    /// ahead of the tip at half height (half_height.csv), fit
    /// r^(-omega) exp(-(r/r0)^theta) over the tensile zone; stress map of the bar
    /// (stress_map.csv) on cells of --map-cell l_p, drawn as a heat map.
    /// Tables a6_*.csv, plots a6_stress_profile, a6_stress_map.
    BendStress,
    /// Every measurement of part A (A1-A6) the bend runs allow.
    BendAll,
    /// B1: <M_max/M_tot> and <M_2nd/M_tot> versus v0 per R.
    OrderParameter,
    /// B2: <m> = <M2/M1> versus v0 per R, and v_c(R) at its maximum.
    MeanMass,
    /// B3: v_c(R) = v_c(inf) + A R^(-1/nu) and the collapses giving nu, beta, gamma.
    Fss,
    /// B4: p(m) at each v0 of one R, its fit and collapse, delta = tau kappa.
    MassDistribution,
    /// B5: dD/dt(t), its collapse below and above v_c, t_c ~ v^(-eta).
    DamageRate,
    /// B6: D_tot(v0), power laws below and above v_c.
    TotalDamage,
    /// B7: compression and contact time of unbroken runs against Hertz.
    Elastic,
    /// The stop rule's effect: fragments (count, M_max/M_tot, <m>/M_tot) at
    /// the end of the contact, at --at times and at the end of each run, from
    /// fragment_history.csv; the breaking rate after the contact in bins of
    /// --rate-bin. Tables stop_rule_runs.csv, stop_rule_rate.csv, plot
    /// stop_rule_rate.
    StopRule,
    /// C1: <M_max/M_tot>, <M_2nd/M_tot> and the flattening 1 - H/H0 against v0
    /// (and v0/v_c) per breaking preset, v_c where <M_2nd/M_tot> peaks (bootstrap
    /// over seeds and half the grid step). Tables c1_order_parameter.csv,
    /// c1_critical_velocity.csv, plot c1_order_parameter.
    PlasticOrder,
    /// C2: p(m) per (preset, v0), the largest fragment of each run left out, and
    /// its exponent tau by maximum likelihood with a bootstrap interval. Tables
    /// c2_mass_distribution.csv, c2_mass_exponents.csv, plot c2_mass_distribution.
    PlasticMasses,
    /// C3: distribution of the splash angle Phi between fragment velocity and
    /// impact direction, by number and by mass, in 10 degree bins. Tables
    /// c3_splash_angle.csv, c3_splash_summary.csv, plots c3_splash_angle (by
    /// number) and c3_splash_angle_mass.
    Splash,
    /// C1-C3 from the same runs.
    Plastic,
    /// D1: fiber-bundle avalanche sizes P(Delta) and their exponent, whole loading
    /// and near failure (load-controlled `shatter fbm` runs).
    FbmAvalanches,
    /// D2: fiber-bundle damage at the peak of sigma(epsilon) against 1 - exp(-1/m)
    /// (strain-controlled `shatter fbm` runs).
    FbmDamage,
    /// Every measurement of part B the runs allow.
    All,
}

/// Arguments of `shatter analyze`.
#[derive(Args, Debug, Clone)]
pub struct AnalyzeArgs {
    /// The measurement (docs/experiments.md parts A, B and D).
    #[arg(value_enum)]
    pub measurement: Measurement,
    /// Campaign directories and/or run directories (or directories of run
    /// directories), or collected tables (`collected.csv` of `shatter
    /// collect`: enough for order-parameter, mean-mass, fss, total-damage and
    /// elastic, which need only the summary scalars).
    #[arg(required = true, value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,
    /// Output directory of the tables and plots (default: FIRST_INPUT/analysis).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Critical velocity v_c (m/s) for B4-B6, instead of v_c(R) from B2.
    #[arg(long)]
    pub vc: Option<f64>,
    /// Sample radius R (m) for B4 and B5 (default: the largest).
    #[arg(long)]
    pub radius: Option<f64>,
    /// Young's modulus E_s of the sample (Pa) for the Hertz predictions of B7.
    #[arg(long, default_value_t = SampleElasticity::default().youngs_modulus)]
    pub sample_modulus: f64,
    /// B7 takes the runs whose final damage is at most this (0: only runs
    /// without any broken beam).
    #[arg(long, value_name = "D", default_value_t = 1e-3)]
    pub elastic_max_damage: f64,
    /// Poisson ratio nu_s of the sample for B7.
    #[arg(long, default_value_t = SampleElasticity::default().poisson_ratio)]
    pub sample_poisson: f64,
    /// Logarithmic bins per decade of the mass distribution (B4), the burst
    /// distributions (A3) and the jump and nucleation lengths (A4).
    #[arg(long, default_value_t = 5.0)]
    pub bins_per_decade: f64,
    /// Time bin of dD/dt (s) for B5 (default: 1/100 of the longest run).
    #[arg(long)]
    pub time_bin: Option<f64>,
    /// Bootstrap replicas over seeds for the error of v_c(R) (B2).
    #[arg(long, default_value_t = Bootstrap::default().replicas)]
    pub bootstrap: usize,
    /// D1: near failure means a trigger load >= FRACTION of the peak load sigma_c.
    #[arg(long, value_name = "FRACTION", default_value_t = FbmAvalancheOptions::default().near_failure)]
    pub near_failure: f64,
    /// D1, A3, A4: bootstrap replicas of the power-law exponent interval.
    #[arg(long, default_value_t = FbmAvalancheOptions::default().exponent.bootstrap.replicas)]
    pub powerlaw_replicas: usize,
    /// A3: correlation time t_corr of bursts in time steps dt, for every run
    /// (default: each run's own, summary t_corr / dt, i.e. output.burst_correlation_steps).
    #[arg(long, value_name = "STEPS")]
    pub t_corr_steps: Option<f64>,
    /// A3: spatial filter, bursts with h/Delta above this many cell sizes l_p are
    /// dropped as coincidences (h = sum of |y_k - y_(k+1)| over the burst).
    #[arg(long, value_name = "L_P", default_value_t = BendOptions::default().max_spread_per_break)]
    pub burst_spread: f64,
    /// A3: waiting times between the kept bursts only (default: between all
    /// detected bursts, before the spatial filter: a dropped burst still ends a
    /// quiet period).
    #[arg(long)]
    pub waiting_after_filter: bool,
    /// Part A: analyse runs that stopped `interrupted` as they stand (t_tot is
    /// their last break so far) instead of leaving them out; they are listed.
    #[arg(long, conflicts_with = "source_ends_only")]
    pub include_interrupted: bool,
    /// Part A: analyse only the runs that ended by the source's rules (cut
    /// through or relaxed); runs that reached `run.max_time` are left out and
    /// listed, as are escaped and interrupted ones.
    #[arg(long)]
    pub source_ends_only: bool,
    /// A4: p(l_nucl) counts nucleations while the tip lies within LO,HI of the
    /// bar depth (fractions).
    #[arg(long, value_name = "LO,HI", value_delimiter = ',',
          default_values_t = [BendOptions::default().tip_window.0, BendOptions::default().tip_window.1])]
    pub tip_window: Vec<f64>,
    /// A5, A6: width of the bins of the distance r ahead of the tip, in l_p.
    #[arg(long, value_name = "L_P", default_value_t = BendOptions::default().profile_bin)]
    pub profile_bin: f64,
    /// Stop rule: times (s) at which the fragments are compared with those at
    /// the end of the contact and at the end of the run.
    #[arg(long, value_name = "T,…", value_delimiter = ',', default_values_t = [1.0e-4, 2.0e-4])]
    pub at: Vec<f64>,
    /// Stop rule: width (s) of the bins of the breaking rate after the contact.
    #[arg(long, value_name = "S", default_value_t = 1.0e-5)]
    pub rate_bin: f64,
    /// A6: side of the square cells of the stress map, in l_p.
    #[arg(long, value_name = "L_P", default_value_t = BendOptions::default().map_cell)]
    pub map_cell: f64,
}

pub(crate) fn fail(e: AnalysisError) -> Failure {
    match e {
        AnalysisError::NotARun { .. } | AnalysisError::Schema(_) => Failure::input(e.to_string()),
        AnalysisError::Io { ref source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            Failure::input(e.to_string())
        }
        _ => Failure::run(e.to_string()),
    }
}

fn check_args(args: &AnalyzeArgs) -> Result<(), Failure> {
    let positive = |name: &str, v: Option<f64>| match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(Failure::input(format!(
            "{name} {x} is not allowed: expected a number > 0"
        ))),
        _ => Ok(()),
    };
    positive("--vc", args.vc)?;
    positive("--radius", args.radius)?;
    positive("--sample-modulus", Some(args.sample_modulus))?;
    positive("--bins-per-decade", Some(args.bins_per_decade))?;
    positive("--time-bin", args.time_bin)?;
    if !(args.sample_poisson > -1.0 && args.sample_poisson < 0.5) {
        return Err(Failure::input(format!(
            "--sample-poisson {} is not allowed: Poisson's ratio must be between -1 and 0.5",
            args.sample_poisson
        )));
    }
    Ok(())
}

/// Writes a table and reports it.
pub(crate) fn table<T: serde::Serialize>(
    out: &Path,
    name: &str,
    rows: &[T],
) -> Result<(), Failure> {
    let path = out.join(format!("{name}.csv"));
    write_csv(&path, rows).map_err(fail)?;
    println!("  table  {}", path.display());
    Ok(())
}

/// Draws a figure and reports it.
pub(crate) fn figure(out: &Path, name: &str, figure: &Figure) -> Result<(), Failure> {
    let [png, svg] = shatter_analysis::save(figure, &out.join(name)).map_err(fail)?;
    println!(
        "  plot   {} (+ {})",
        png.display(),
        svg.file_name().unwrap_or_default().to_string_lossy()
    );
    Ok(())
}

pub(crate) fn pm(value: f64, err: f64) -> String {
    if err.is_finite() {
        format!("{value:.4} ± {err:.2e}")
    } else {
        format!("{value:.4}")
    }
}

/// [`pm`] of a fitted parameter, marked "(not determined)" when its error is
/// not below its magnitude ([`shatter_analysis::bend::is_determined`]); a
/// value without an error estimate prints alone, as with [`pm`].
pub(crate) fn fit_pm(value: f64, err: f64) -> String {
    if err.is_nan() || shatter_analysis::bend::is_determined(value, err) {
        pm(value, err)
    } else {
        format!("{} (not determined)", pm(value, err))
    }
}

fn mm(radius: f64) -> String {
    format!("{:.4} mm", radius * 1e3)
}

/// Results shared between measurements, computed once.
struct Shared<'a> {
    runs: &'a [Run],
    order: Vec<OrderParameterRow>,
    mean_mass: Option<Vec<MeanMassRow>>,
    vcs: Option<Vec<CriticalVelocity>>,
    bootstrap: Bootstrap,
}

impl Shared<'_> {
    fn mean_mass(&mut self) -> &[MeanMassRow] {
        let runs = self.runs;
        self.mean_mass.get_or_insert_with(|| mean_mass(runs))
    }
    fn vcs(&mut self) -> &[CriticalVelocity] {
        let (runs, b) = (self.runs, self.bootstrap);
        self.vcs.get_or_insert_with(|| critical_velocities(runs, b))
    }
    /// v_c of one radius: `--vc`, else B2's.
    fn vc(&mut self, given: Option<f64>, radius: f64) -> Option<f64> {
        given.or_else(|| shatter_analysis::mean_mass::vc_of(self.vcs(), radius))
    }
}

/// Refuses runs read from a collected table for a measurement that needs a
/// per-run file the table does not carry.
fn needs_run_dirs(runs: &[Run], what: &str, file: &str) -> Result<(), Failure> {
    if runs.iter().any(Run::from_table) {
        return Err(Failure::input(format!(
            "{what} needs each run's {file}; a collected table (collected.csv) has only the \
             summary scalars: give the campaign or run directories instead"
        )));
    }
    Ok(())
}

fn largest_radius(runs: &[Run]) -> f64 {
    runs.iter()
        .map(|r| r.params.radius)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn b1(s: &mut Shared, out: &Path) -> Result<(), Failure> {
    println!("B1 order parameter");
    table(out, "b1_order_parameter", &s.order)?;
    figure(
        out,
        "b1_order_parameter",
        &shatter_analysis::order_parameter::plot_order_parameter(&s.order),
    )?;
    println!(
        "  {:>12} {:>10} {:>5} {:>24} {:>24}",
        "R", "v0 (m/s)", "runs", "<M_max/M_tot>", "<M_2nd/M_tot>"
    );
    for r in &s.order {
        println!(
            "  {:>12} {:>10.4} {:>5} {:>24} {:>24}",
            mm(r.radius),
            r.velocity,
            r.runs,
            pm(r.m_max_over_m_tot, r.m_max_over_m_tot_err),
            pm(r.m_second_over_m_tot, r.m_second_over_m_tot_err)
        );
    }
    Ok(())
}

fn b2(s: &mut Shared, out: &Path) -> Result<(), Failure> {
    println!("B2 average fragment mass");
    let rows = s.mean_mass().to_vec();
    let vcs = s.vcs().to_vec();
    table(out, "b2_mean_mass", &rows)?;
    table(out, "b2_critical_velocity", &vcs)?;
    figure(
        out,
        "b2_mean_mass",
        &shatter_analysis::mean_mass::plot_mean_mass(&rows, &vcs),
    )?;
    for c in &vcs {
        println!(
            "  R = {}: v_c = {} m/s (bootstrap {:.2}, grid step {:.1}){} (peak <m> = {:.4e} kg, {} velocities)",
            mm(c.radius),
            fit_pm(c.vc, c.vc_err),
            c.vc_err_bootstrap,
            c.grid_step,
            if c.bracketed {
                ""
            } else {
                " — maximum at the edge of the sampled v0 range"
            },
            c.peak_mean_mass,
            c.velocities
        );
    }
    if vcs.is_empty() {
        println!("  no radius has three velocities: no v_c");
    }
    Ok(())
}

fn b3(s: &mut Shared, out: &Path) -> Result<(), Failure> {
    println!("B3 finite-size scaling");
    let rows = s.mean_mass().to_vec();
    let vcs = s.vcs().to_vec();
    let analysis = fss(&s.order, &rows, &vcs, &FssOptions::default()).map_err(fail)?;
    let exponents = analysis.exponent_rows();
    let points = analysis.collapse_points(&s.order, &rows);
    table(out, "b3_exponents", &exponents)?;
    table(out, "b3_collapse", &points)?;
    use shatter_analysis::fss::{plot_collapse, plot_vc_fit};
    figure(out, "b3_vc_fit", &plot_vc_fit(&vcs, &analysis))?;
    figure(
        out,
        "b3_collapse_m_max",
        &plot_collapse(
            &points,
            "m_max_over_m_tot",
            "<M_max/M_tot>",
            "<M_max/M_tot> R^(beta/nu)",
        ),
    )?;
    figure(
        out,
        "b3_collapse_mean_mass",
        &plot_collapse(&points, "mean_mass", "<m> (kg)", "<m> R^(-gamma/nu) (kg)"),
    )?;
    if vcs.len() < 4 {
        println!(
            "  caution: {} radii only; the exponents are not reliable with fewer than four",
            vcs.len()
        );
    }
    if let Some(e) = &analysis.vc_fit_error {
        println!("  v_c(R) fit not possible ({e}); v_c(inf) fitted by the collapses");
    }
    if let Some(p) = &analysis.vc_profile {
        table(out, "b3_vc_profile", &p.points)?;
        figure(
            out,
            "b3_vc_profile",
            &shatter_analysis::fss::plot_vc_profile(p),
        )?;
        println!(
            "  v_c(R) = v_c(inf) + A R^(-1/nu), chi2 profile over nu: {} radii, {} degrees of freedom with nu free",
            p.sizes, p.dof
        );
        println!(
            "    least chi2 = {:.4} at nu = {:.3}: v_c(inf) = {} m/s, A = {}",
            p.best.chi2,
            p.best.nu,
            fit_pm(p.best.v_c_inf, p.best.v_c_inf_err),
            fit_pm(p.best.amplitude, p.best.amplitude_err)
        );
        println!(
            "    chi2 <= chi2_min + 1 for nu in [{:.3}, {:.3}]{}; v_c(inf) over that range: [{:.1}, {:.1}] m/s",
            p.nu_interval.0,
            p.nu_interval.1,
            if p.nu_bounded {
                ""
            } else {
                " (the interval reaches the edge of the grid 0.1–10: nu not determined)"
            },
            p.v_c_inf_interval.0,
            p.v_c_inf_interval.1
        );
    }
    for e in &exponents {
        println!(
            "  {:<8} {:<20} {}",
            e.parameter,
            e.method,
            fit_pm(e.value, e.error)
        );
    }
    Ok(())
}

fn stop_rule(s: &mut Shared, args: &AnalyzeArgs, out: &Path) -> Result<(), Failure> {
    println!("The stop rule's effect on the fragments");
    needs_run_dirs(
        s.runs,
        "stop-rule",
        "fragment_history.csv and timeseries.csv",
    )?;
    if !(args.rate_bin.is_finite() && args.rate_bin > 0.0) {
        return Err(Failure::input(format!(
            "--rate-bin {} is not allowed: expected a time > 0 in s",
            args.rate_bin
        )));
    }
    if let Some(t) = args.at.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
        return Err(Failure::input(format!(
            "--at {t} is not allowed: expected times > 0 in s"
        )));
    }
    use shatter_analysis::stop_rule::{plot_break_rate, stop_rule};
    let (rows, rates) = stop_rule(s.runs, &args.at, args.rate_bin).map_err(fail)?;
    table(out, "stop_rule_runs", &rows)?;
    table(out, "stop_rule_rate", &rates)?;
    figure(out, "stop_rule_rate", &plot_break_rate(&rates))?;
    println!(
        "  {:>10} {:>8} {:>4} {:>12} {:>10} {:>9} {:>12} {:>12} {:>8}",
        "R", "v0", "seed", "moment", "t (us)", "fragments", "M_max/M_tot", "<m>/M_tot", "broken"
    );
    for r in &rows {
        println!(
            "  {:>10} {:>8.1} {:>4} {:>12} {:>10.1} {:>9} {:>12.4} {:>12.5} {:>8}",
            mm(r.radius),
            r.velocity,
            r.seed,
            r.moment,
            r.time * 1e6,
            r.fragments,
            r.m_max_over_m_tot,
            r.mean_mass_over_m_tot,
            r.broken_beams
        );
    }
    Ok(())
}

fn b4(s: &mut Shared, args: &AnalyzeArgs, out: &Path) -> Result<(), Failure> {
    println!("B4 fragment mass distribution");
    needs_run_dirs(s.runs, "B4", "fragments.csv")?;
    let radius = args.radius.unwrap_or_else(|| largest_radius(s.runs));
    let vc = s.vc(args.vc, radius);
    let rows = s.mean_mass().to_vec();
    let options = MassDistributionOptions {
        bins_per_decade: args.bins_per_decade,
        radius: Some(radius),
        vc,
        ..MassDistributionOptions::default()
    };
    let result = mass_distribution(s.runs, &rows, &options).map_err(fail)?;
    table(out, "b4_mass_distribution", &result.bins)?;
    table(out, "b4_mass_distribution_fits", &result.points)?;
    if let Some(c) = &result.collapse {
        table(out, "b4_mass_collapse", std::slice::from_ref(c))?;
    }
    figure(
        out,
        "b4_mass_distribution",
        &shatter_analysis::mass_distribution::plot_mass_distribution(&result),
    )?;
    println!(
        "  R = {}, v_c = {}",
        mm(radius),
        vc.map_or("unknown".into(), |v| format!("{v:.4} m/s"))
    );
    for p in result.points.iter().filter(|p| p.fragments > 0) {
        let cutoff = match p.fit.as_str() {
            "cutoff" => format!("m0 = {:.3e} kg", p.m0),
            "power_law" => "no cutoff in the fitted bins (plain power law)".into(),
            _ => "no fit".into(),
        };
        println!(
            "  v0 = {:.4}: {} fragments, {:.3} single-particle; tau = {}, {cutoff}",
            p.velocity,
            p.fragments,
            p.single_particle_fraction,
            fit_pm(p.tau, p.tau_err),
        );
    }
    match (&result.collapse, &result.collapse_error) {
        (Some(c), _) => println!(
            "  collapse of {} curves: kappa = {}, delta = {}; tau kappa = {} (δ = τκ?)",
            c.curves,
            fit_pm(c.kappa, c.kappa_err),
            fit_pm(c.delta, c.delta_err),
            fit_pm(c.tau_kappa, c.tau_kappa_err)
        ),
        (None, Some(e)) => println!("  no collapse: {e}"),
        (None, None) => {}
    }
    Ok(())
}

/// B5; returns α = ξ − η per regime for B6.
fn b5(
    s: &mut Shared,
    args: &AnalyzeArgs,
    out: &Path,
    write: bool,
) -> Result<Vec<(String, f64, f64)>, Failure> {
    needs_run_dirs(s.runs, "B5", "timeseries.csv")?;
    let radius = args.radius.unwrap_or_else(|| largest_radius(s.runs));
    let vc = s.vc(args.vc, radius);
    let options = DamageRateOptions {
        radius: Some(radius),
        vc,
        time_bin: args.time_bin,
    };
    let result = damage_rate(s.runs, &options).map_err(fail)?;
    if write {
        println!("B5 damage rate");
        table(out, "b5_damage_rate", &result.rows)?;
        table(out, "b5_damage_rate_points", &result.points)?;
        table(out, "b5_damage_rate_collapse", &result.collapses)?;
        figure(
            out,
            "b5_damage_rate",
            &shatter_analysis::damage_rate::plot_damage_rate(&result),
        )?;
        println!(
            "  R = {}, v_c = {}, time bin {:.3e} s",
            mm(radius),
            vc.map_or("unknown".into(), |v| format!("{v:.4} m/s")),
            result.time_bin
        );
        for p in result.points.iter().filter(|p| p.peak_rate > 0.0) {
            println!(
                "  v0 = {:.4} ({}, v = {:.4}): t_c = {:.4e} s, peak dD/dt = {:.4e} 1/s",
                p.velocity, p.regime, p.scale_velocity, p.t_c, p.peak_rate
            );
        }
        for c in &result.collapses {
            println!(
                "  {} v_c: xi = {}, eta = {} (eta from t_c: {}), alpha = xi - eta = {}",
                c.regime,
                fit_pm(c.xi, c.xi_err),
                fit_pm(c.eta, c.eta_err),
                fit_pm(c.eta_from_t_c, c.eta_from_t_c_err),
                fit_pm(c.alpha, c.alpha_err)
            );
        }
        for n in &result.notes {
            println!("  note: {n}");
        }
    }
    Ok(result
        .collapses
        .iter()
        .map(|c| (c.regime.clone(), c.alpha, c.alpha_err))
        .collect())
}

fn b6(
    s: &mut Shared,
    args: &AnalyzeArgs,
    out: &Path,
    alphas: &[(String, f64, f64)],
) -> Result<(), Failure> {
    println!("B6 total damage");
    let vcs = if args.vc.is_some() {
        Vec::new()
    } else {
        s.vcs().to_vec()
    };
    let rows = total_damage(s.runs, &vcs, args.vc);
    let fits = fit_total_damage(&rows, &vcs, args.vc);
    table(out, "b6_total_damage", &rows)?;
    table(out, "b6_total_damage_fits", &fits)?;
    figure(
        out,
        "b6_total_damage",
        &shatter_analysis::total_damage::plot_total_damage(&rows, &fits),
    )?;
    for f in &fits {
        let b5 = alphas
            .iter()
            .find(|a| a.0 == f.regime)
            .map_or(String::new(), |a| {
                format!("; B5 xi - eta = {}", fit_pm(a.1, a.2))
            });
        println!(
            "  R = {}, {} v_c (v_c = {:.4}): D_tot ∝ v^alpha, alpha = {}{b5}",
            mm(f.radius),
            f.regime,
            f.vc,
            fit_pm(f.alpha, f.alpha_err)
        );
    }
    if fits.is_empty() {
        println!("  no regime with two velocities of positive damage: no fit");
    }
    Ok(())
}

fn b7(s: &mut Shared, args: &AnalyzeArgs, out: &Path) -> Result<(), Failure> {
    println!("B7 elastic (Hertz) regime");
    let sample = SampleElasticity {
        youngs_modulus: args.sample_modulus,
        poisson_ratio: args.sample_poisson,
    };
    let rows = shatter_analysis::elastic::elastic_below(s.runs, sample, args.elastic_max_damage);
    if rows.is_empty() {
        return Err(fail(AnalysisError::NoData {
            measurement: "B7 elastic",
            reason: format!(
                "no run with a damage of at most --elastic-max-damage {} (and with \
                 max_compression, last_contact_time)",
                args.elastic_max_damage
            ),
        }));
    }
    let fits = fit_elastic(&rows).map_err(fail)?;
    table(out, "b7_elastic", &rows)?;
    table(out, "b7_elastic_fits", &fits)?;
    let per_seed =
        shatter_analysis::elastic::fit_elastic_per_seed(s.runs, sample, args.elastic_max_damage)
            .map_err(fail)?;
    table(out, "b7_elastic_seeds", &per_seed)?;
    figure(
        out,
        "b7_elastic",
        &shatter_analysis::elastic::plot_elastic(&rows),
    )?;
    println!(
        "  sample E_s = {:.3e} Pa, nu_s = {}; E* = {:.3e} Pa",
        sample.youngs_modulus, sample.poisson_ratio, rows[0].e_star
    );
    for r in &rows {
        println!(
            "  R = {}, v0 = {:.4}: h = {:.4e} m (Hertz {:.4e}, ratio {:.3}), tau = {:.4e} s (Hertz {:.4e}, ratio {:.3})",
            mm(r.radius),
            r.velocity,
            r.max_compression,
            r.hertz_compression,
            r.max_compression / r.hertz_compression,
            r.contact_time,
            r.hertz_contact_time,
            r.contact_time / r.hertz_contact_time
        );
    }
    for f in &fits {
        println!(
            "  R = {}: h ∝ v0^{} (Hertz 0.8), C_h = {:.4e} (Hertz {:.4e}); tau ∝ v0^{} (Hertz -0.2), C_tau = {:.4e} (Hertz {:.4e})",
            mm(f.radius),
            fit_pm(f.compression_exponent, f.compression_exponent_err),
            f.compression_prefactor,
            f.hertz_compression_prefactor,
            fit_pm(f.contact_exponent, f.contact_exponent_err),
            f.contact_prefactor,
            f.hertz_contact_prefactor
        );
    }
    for f in &per_seed {
        println!(
            "  R = {}, seed {}: h ∝ v0^{}, tau ∝ v0^{}; at the lowest v0 h/h_Hertz = {:.3} (h - h_Hertz = {:.1} µm)",
            mm(f.radius),
            f.seed,
            fit_pm(f.compression_exponent, f.compression_exponent_err),
            fit_pm(f.contact_exponent, f.contact_exponent_err),
            f.compression_ratio_at_lowest,
            f.compression_excess_at_lowest * 1e6
        );
    }
    Ok(())
}

/// The default output directory: INPUT/analysis, or beside a collected table.
fn default_out(input: &Path) -> PathBuf {
    if input.is_file() {
        input
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join("analysis")
    } else {
        input.join("analysis")
    }
}

/// `provenance_<measurement>.json` in the output directory: what made its
/// tables (the analysis binary's commit, the inputs, the options) and the
/// commits of the binaries that made the runs.
fn write_provenance(out: &Path, args: &AnalyzeArgs, runs: &[Run]) -> Result<(), Failure> {
    let mut run_commits: Vec<&str> = runs
        .iter()
        .map(|r| r.summary.shatter_commit.as_deref().unwrap_or("unknown"))
        .collect();
    run_commits.sort_unstable();
    run_commits.dedup();
    let name = args
        .measurement
        .to_possible_value()
        .map_or_else(|| "analysis".to_string(), |v| v.get_name().to_string());
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "measurement": name,
        "analysis_shatter_version": env!("CARGO_PKG_VERSION"),
        "analysis_shatter_commit": env!("SHATTER_COMMIT"),
        "inputs": args.inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "runs": runs.len(),
        "run_shatter_commits": run_commits,
        "options": format!("{args:?}"),
    }))
    .map_err(|e| Failure::run(e.to_string()))?;
    shatter_io::rundir::write_atomic(
        &out.join(format!("provenance_{name}.json")),
        format!("{text}\n").as_bytes(),
    )
    .map_err(|e| {
        Failure::run(format!(
            "cannot write the provenance in {}: {e}",
            out.display()
        ))
    })
}

/// The output directory of an analysis (`--out`, else FIRST_INPUT/analysis),
/// made, and said on the terminal with the number of `what` read.
pub(crate) fn output_dir(args: &AnalyzeArgs, count: usize, what: &str) -> Result<PathBuf, Failure> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.inputs[0]));
    std::fs::create_dir_all(&out)
        .map_err(|e| Failure::run(format!("cannot create {}: {e}", out.display())))?;
    println!(
        "{count} {what} from {} input(s); output in {}",
        args.inputs.len(),
        out.display()
    );
    Ok(out)
}

/// Part C: the plastic presets' runs (docs/experiments.md C1-C3).
fn plastic(args: &AnalyzeArgs) -> Result<(), Failure> {
    use shatter_analysis::plastic::{
        load_plastic_runs, plastic_masses, plastic_order, plot_plastic_masses, plot_plastic_order,
        plot_splash, splash,
    };
    let m = args.measurement;
    let runs = load_plastic_runs(&args.inputs).map_err(fail)?;
    let out = output_dir(args, runs.len(), "impact runs")?;
    let all = m == Measurement::Plastic;
    if all || m == Measurement::PlasticOrder {
        println!("C1 largest fragments against v0 per preset");
        let bootstrap = Bootstrap {
            replicas: args.bootstrap,
            ..Bootstrap::default()
        };
        let order = plastic_order(&runs, bootstrap);
        table(&out, "c1_order_parameter", &order.rows)?;
        table(&out, "c1_critical_velocity", &order.vcs)?;
        figure(&out, "c1_order_parameter", &plot_plastic_order(&order))?;
        println!(
            "  {:<16} {:>10} {:>5} {:>22} {:>22} {:>20} {:>9}",
            "preset", "v0 (m/s)", "runs", "<M_max/M_tot>", "<M_2nd/M_tot>", "flattening", "healed"
        );
        for r in &order.rows {
            println!(
                "  {:<16} {:>10.4} {:>5} {:>22} {:>22} {:>20} {:>9.0}",
                r.preset,
                r.velocity,
                r.runs,
                pm(r.m_max_over_m_tot, r.m_max_over_m_tot_err),
                pm(r.m_second_over_m_tot, r.m_second_over_m_tot_err),
                pm(r.flattening, r.flattening_err),
                r.healed_beams
            );
        }
        for c in &order.vcs {
            println!(
                "  {} (R = {}): v_c = {} m/s (bootstrap {:.2}, grid step {:.1}){}",
                c.preset,
                mm(c.radius),
                fit_pm(c.vc, c.vc_err),
                c.vc_err_bootstrap,
                c.grid_step,
                if c.bracketed {
                    ""
                } else {
                    " — maximum at the edge of the sampled v0 range: v_c not determined"
                }
            );
        }
    }
    if all || m == Measurement::PlasticMasses {
        println!("C2 fragment mass distributions per preset");
        let masses =
            plastic_masses(&runs, args.bins_per_decade, args.powerlaw_replicas).map_err(fail)?;
        table(&out, "c2_mass_distribution", &masses.bins)?;
        table(&out, "c2_mass_exponents", &masses.exponents)?;
        figure(
            &out,
            "c2_mass_distribution",
            &plot_plastic_masses(&masses, &runs),
        )?;
        for e in &masses.exponents {
            let fit = if e.tau.is_finite() {
                format!(
                    "tau = {}{} (95 % [{:.3}, {:.3}]), tail {} from m_min = {:.3e} kg",
                    pm(e.tau, e.tau_err),
                    if e.determined {
                        String::new()
                    } else {
                        format!(" ({})", e.note)
                    },
                    e.tau_ci_lo,
                    e.tau_ci_hi,
                    e.tail,
                    e.m_min
                )
            } else {
                format!("tau not determined ({})", e.note)
            };
            println!(
                "  {:<16} v0 = {:>8.4}: {} fragments; {fit}",
                e.preset, e.velocity, e.fragments
            );
        }
    }
    if all || m == Measurement::Splash {
        println!("C3 splash angle per preset");
        let s = splash(&runs).map_err(fail)?;
        table(&out, "c3_splash_angle", &s.bins)?;
        table(&out, "c3_splash_summary", &s.rows)?;
        figure(&out, "c3_splash_angle", &plot_splash(&s, &runs, false))?;
        figure(&out, "c3_splash_angle_mass", &plot_splash(&s, &runs, true))?;
        for r in &s.rows {
            println!(
                "  {:<16} v0 = {:>8.4}: {} moving fragments, mean Phi {:.1} deg (mass-weighted {:.1}), within 60-120 deg: {:.3} of fragments, {:.3} of mass",
                r.preset,
                r.velocity,
                r.fragments,
                r.mean_phi,
                r.mass_weighted_mean_phi,
                r.lateral_fraction,
                r.lateral_mass_fraction
            );
        }
    }
    Ok(())
}

pub fn run(args: &AnalyzeArgs) -> Result<(), Failure> {
    use Measurement::*;
    check_args(args)?;
    let m = args.measurement;
    if matches!(m, FbmAvalanches | FbmDamage) {
        return fbm(args);
    }
    if matches!(
        m,
        BendForce | BendDamage | BendBursts | BendCrack | BendProfile | BendStress | BendAll
    ) {
        return bend::run(args);
    }
    if matches!(m, PlasticOrder | PlasticMasses | Splash | Plastic) {
        return plastic(args);
    }
    // v_c from B2 needs the fragments unless given
    let needs_vc = matches!(m, MassDistribution | DamageRate | TotalDamage) && args.vc.is_none();
    let contents = Contents {
        fragments: matches!(m, MeanMass | Fss | MassDistribution | All) || needs_vc,
        damage_series: matches!(m, DamageRate | TotalDamage | All),
    };
    let runs = load_runs(&args.inputs, contents).map_err(fail)?;
    let out = output_dir(args, runs.len(), "runs")?;
    write_provenance(&out, args, &runs)?;
    let mut shared = Shared {
        runs: &runs,
        order: order_parameter(&runs),
        mean_mass: None,
        vcs: None,
        bootstrap: Bootstrap {
            replicas: args.bootstrap,
            ..Bootstrap::default()
        },
    };
    let s = &mut shared;
    match m {
        OrderParameter => b1(s, &out),
        MeanMass => b2(s, &out),
        Fss => b3(s, &out),
        MassDistribution => b4(s, args, &out),
        DamageRate => b5(s, args, &out, true).map(|_| ()),
        TotalDamage => {
            // α = ξ − η of B5 for comparison, when the runs allow it
            let alphas = b5(s, args, &out, false).unwrap_or_default();
            b6(s, args, &out, &alphas)
        }
        Elastic => b7(s, args, &out),
        StopRule => stop_rule(s, args, &out),
        FbmAvalanches | FbmDamage | BendForce | BendDamage | BendBursts | BendCrack
        | BendProfile | BendStress | BendAll | PlasticOrder | PlasticMasses | Splash | Plastic => {
            unreachable!("handled before the impact runs are read")
        }
        All => {
            let mut skipped = Skipped::default();
            skipped.note("B1", b1(s, &out));
            skipped.note("B2", b2(s, &out));
            skipped.note("B3", b3(s, &out));
            skipped.note("B4", b4(s, args, &out));
            let alphas = match b5(s, args, &out, true) {
                Ok(a) => a,
                Err(f) => {
                    skipped.note("B5", Err(f));
                    Vec::new()
                }
            };
            skipped.note("B6", b6(s, args, &out, &alphas));
            skipped.note("B7", b7(s, args, &out));
            skipped.report();
            Ok(())
        }
    }
}

/// The measurements that `all` / `bend-all` skipped because the runs do not
/// allow them: each is said when it happens and listed again at the end.
#[derive(Default)]
struct Skipped(Vec<String>);

impl Skipped {
    fn note(&mut self, name: &str, result: Result<(), Failure>) {
        if let Err(f) = result {
            for msg in f.messages {
                println!("  skipped: {msg}");
                self.0.push(format!("{name}: {msg}"));
            }
        }
    }

    fn report(&self) {
        if !self.0.is_empty() {
            println!("skipped {} measurement(s):", self.0.len());
            for s in &self.0 {
                println!("  {s}");
            }
        }
    }
}

/// D1 or D2 over `shatter fbm` run directories (docs/experiments.md part D).
fn fbm(args: &AnalyzeArgs) -> Result<(), Failure> {
    if !(args.near_failure > 0.0 && args.near_failure < 1.0) {
        return Err(Failure::input(format!(
            "--near-failure {} is not allowed: expected a fraction of sigma_c in (0, 1)",
            args.near_failure
        )));
    }
    if args.powerlaw_replicas < 2 {
        return Err(Failure::input(format!(
            "--powerlaw-replicas {} is not allowed: expected at least 2",
            args.powerlaw_replicas
        )));
    }
    let runs = load_fbm_runs(&args.inputs).map_err(fail)?;
    let out = output_dir(args, runs.len(), "fbm runs")?;
    if args.measurement == Measurement::FbmDamage {
        println!("D2 damage at the peak of sigma(epsilon)");
        let rows = fbm_damage(&runs).map_err(fail)?;
        table(&out, "d2_fbm_damage", &rows)?;
        figure(&out, "d2_fbm_damage", &plot_fbm_damage(&rows))?;
        println!(
            "  {:>6} {:>9} {:>10} {:>13} {:>12} {:>10}",
            "m", "N", "D", "1-exp(-1/m)", "rel. error", "D (grid)"
        );
        for r in &rows {
            println!(
                "  {:>6} {:>9} {:>10.6} {:>13.6} {:>12.3e} {:>10.6}",
                r.shape, r.fibers, r.damage, r.damage_mean_field, r.relative_error, r.damage_grid
            );
        }
        return Ok(());
    }
    println!("D1 avalanche sizes");
    let mut options = FbmAvalancheOptions {
        bins_per_decade: args.bins_per_decade,
        near_failure: args.near_failure,
        ..FbmAvalancheOptions::default()
    };
    options.exponent.bootstrap.replicas = args.powerlaw_replicas;
    let analysis = fbm_avalanches(&runs, &options).map_err(fail)?;
    table(&out, "d1_fbm_avalanches", &analysis.bins)?;
    table(&out, "d1_fbm_avalanche_exponents", &analysis.exponents)?;
    figure(
        &out,
        "d1_fbm_avalanches",
        &plot_fbm_avalanches(&analysis, args.near_failure),
    )?;
    let level = analysis.exponents.first().map_or(0.95, |e| e.ci_level);
    println!(
        "  {:<5} {:>9} {:<13} {:>10} {:>8} {:>28} {:>6} {:>7}",
        "rule",
        "N",
        "window",
        "avalanches",
        "x_min",
        format!("alpha [{:.0} % CI]", 100.0 * level),
        "exact",
        "tail"
    );
    for e in &analysis.exponents {
        println!(
            "  {:<5} {:>9} {:<13} {:>10} {:>8} {:>28} {:>6} {:>7}",
            e.sharing,
            e.fibers,
            e.window,
            e.avalanches,
            e.x_min,
            format!("{:.3} [{:.3}, {:.3}]", e.alpha, e.ci_low, e.ci_high),
            if e.exact.is_finite() {
                format!("{}", e.exact)
            } else {
                "-".into()
            },
            e.n_tail
        );
    }
    for n in &analysis.notes {
        println!("  note: {n}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fitted_values_with_errors_above_them_are_marked() {
        assert_eq!(fit_pm(0.5, 0.1), "0.5000 ± 1.00e-1");
        assert_eq!(fit_pm(0.1222, 1.2), "0.1222 ± 1.20e0 (not determined)");
        assert!(fit_pm(1e20, 1e25).ends_with("(not determined)"));
        assert_eq!(fit_pm(0.5, f64::NAN), "0.5000");
        assert!(fit_pm(f64::NAN, 0.1).ends_with("(not determined)"));
    }
}
