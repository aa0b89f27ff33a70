//! `shatter fbm`: one fiber bundle run (docs/model.md §5, docs/experiments.md part D) written
//! to a run directory: `config.toml`, `avalanches.csv` (load control) or
//! `constitutive.csv` (strain control), and `summary.json`.

use std::path::{Path, PathBuf};

use serde::Serialize;
use shatter_analysis::fbm::{EXPONENT_METHOD, ExponentOptions, avalanche_exponent};
use shatter_fbm::strain::{
    Peak, analytic_curve, analytic_peak, sample_curve, sample_peak, strain_grid,
};
use shatter_fbm::{Avalanche, Sharing, Thresholds, els, lls, sort_thresholds};
use shatter_io::rundir::{RunDir, write_atomic, write_json};
use shatter_io::schema::{
    AvalancheRow, ConstitutiveRow, FbmAvalanches, FbmExponent, FbmPeak, FbmSummary, RowWriter,
    SCHEMA_VERSION, Summary,
};

use crate::Failure;
use crate::driver::default_out;

/// Points of the strain grid of `constitutive.csv`, from 0 to the largest threshold.
const STRAIN_POINTS: usize = 1001;
/// A bound that turns an impossible allocation into an input error.
const MAX_FIBERS: usize = 1_000_000_000;

/// How the load of a broken fiber is redistributed.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SharingArg {
    /// Equal load sharing: to every intact fiber alike (mean field).
    Els,
    /// Local load sharing on a 1D ring: to the nearest intact neighbours.
    Lls,
}

/// What is controlled while the bundle is loaded.
#[derive(clap::ValueEnum, Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Loading {
    /// Quasi-static load increase, avalanche by avalanche.
    Load,
    /// Imposed strain on a grid: the constitutive curve σ(ε).
    Strain,
}

/// The threshold distribution.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ThresholdsArg {
    /// Weibull with --scale λ and --shape m.
    Weibull,
    /// Uniform on --uniform-range a,b.
    Uniform,
}

/// Options of `shatter fbm`.
#[derive(clap::Args, Debug, Clone)]
pub struct FbmArgs {
    /// Number of fibers N (>= 1; `1e6` is accepted).
    #[arg(long, default_value = "1000000", allow_negative_numbers = true, value_parser = parse_count)]
    pub fibers: usize,
    /// Load sharing rule.
    #[arg(long, value_enum, default_value_t = SharingArg::Els)]
    pub sharing: SharingArg,
    /// Loading: quasi-static load increase (avalanches) or imposed strain (σ(ε)).
    #[arg(long, value_enum, default_value_t = Loading::Load)]
    pub loading: Loading,
    /// Threshold distribution.
    #[arg(long, value_enum, default_value_t = ThresholdsArg::Weibull)]
    pub thresholds: ThresholdsArg,
    /// Weibull shape m > 0 [default: 3].
    #[arg(long, allow_negative_numbers = true)]
    pub shape: Option<f64>,
    /// Weibull scale λ > 0 [default: 1].
    #[arg(long, allow_negative_numbers = true)]
    pub scale: Option<f64>,
    /// Uniform thresholds on [a, b], 0 <= a < b [default: 0,1].
    #[arg(long, value_name = "A,B")]
    pub uniform_range: Option<String>,
    /// Seed of the run's random streams.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = crate::limits::parse_seed)]
    pub seed: u64,
    /// Output run directory (default: runs/fbm-<time>).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Overwrite a non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// No summary on the terminal.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A count such as `100000` or `1e5`.
fn parse_count(text: &str) -> Result<usize, String> {
    if let Ok(n) = text.parse::<usize>() {
        return Ok(n);
    }
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x <= usize::MAX as f64 => {
            Ok(x as usize)
        }
        _ => Err(format!(
            "`{text}` is not a whole number of fibers: expected an integer between 1 and {MAX_FIBERS} (e.g. 100000 or 1e5)"
        )),
    }
}

/// The resolved parameters of a run, written to `config.toml`.
#[derive(Serialize, Debug, Clone)]
struct FbmConfig {
    fibers: usize,
    sharing: Sharing,
    loading: Loading,
    seed: u64,
    /// Only for strain control.
    #[serde(skip_serializing_if = "Option::is_none")]
    strain_points: Option<usize>,
    thresholds: Thresholds,
}

/// Checks the arguments and resolves the defaults; nothing is written on error.
fn resolve(args: &FbmArgs) -> Result<FbmConfig, Failure> {
    if args.fibers == 0 || args.fibers > MAX_FIBERS {
        return Err(Failure::input(format!(
            "--fibers {}: expected an integer between 1 and {MAX_FIBERS}",
            args.fibers
        )));
    }
    let thresholds = match args.thresholds {
        ThresholdsArg::Weibull => {
            if args.uniform_range.is_some() {
                return Err(Failure::input(
                    "--uniform-range applies to --thresholds uniform only",
                ));
            }
            Thresholds::weibull(args.scale.unwrap_or(1.0), args.shape.unwrap_or(3.0))
        }
        ThresholdsArg::Uniform => {
            if args.shape.is_some() || args.scale.is_some() {
                return Err(Failure::input(
                    "--shape and --scale apply to --thresholds weibull only; use --uniform-range a,b",
                ));
            }
            let (low, high) = match args.uniform_range.as_deref() {
                None => (0.0, 1.0),
                Some(text) => parse_range(text)?,
            };
            Thresholds::uniform(low, high)
        }
    }
    .map_err(|e| Failure::input(format!("threshold distribution: {e}")))?;
    let sharing = match args.sharing {
        SharingArg::Els => Sharing::Els,
        SharingArg::Lls => Sharing::Lls,
    };
    if args.loading == Loading::Strain && sharing == Sharing::Lls {
        return Err(Failure::input(
            "--sharing lls needs --loading load: under strain control every fiber has the \
             same strain and no load is redistributed",
        ));
    }
    Ok(FbmConfig {
        fibers: args.fibers,
        sharing,
        loading: args.loading,
        seed: args.seed,
        strain_points: (args.loading == Loading::Strain).then_some(STRAIN_POINTS),
        thresholds,
    })
}

fn parse_range(text: &str) -> Result<(f64, f64), Failure> {
    let bad = || {
        Failure::input(format!(
            "--uniform-range {text}: expected two numbers a,b with 0 <= a < b, e.g. 0,1"
        ))
    };
    let (a, b) = text.split_once(',').ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    Ok((a, b))
}

pub fn run(args: &FbmArgs) -> Result<(), Failure> {
    let cfg = resolve(args)?;
    let out = args.out.clone().unwrap_or_else(|| default_out("fbm"));
    let dir = RunDir::create(&out, args.force).map_err(|e| Failure::input(e.to_string()))?;
    let config_text = toml::to_string(&cfg)
        .map_err(|e| Failure::run(format!("cannot write config.toml: {e}")))?;
    let resolved = format!(
        "# shatter {}: the resolved parameters of `shatter fbm`\n{config_text}",
        env!("CARGO_PKG_VERSION")
    );
    write_atomic(&dir.path("config.toml"), resolved.as_bytes())?;

    let thresholds = cfg.thresholds.sample_seeded(cfg.fibers, cfg.seed);
    let summary = match cfg.loading {
        Loading::Load => load_controlled(&cfg, thresholds, &dir)?,
        Loading::Strain => strain_controlled(&cfg, thresholds, &dir)?,
    };
    write_json(&dir.path("summary.json"), &summary)?;
    if !args.quiet {
        print_summary(&summary, dir.root());
    }
    Ok(())
}

fn load_controlled(
    cfg: &FbmConfig,
    mut thresholds: Vec<f64>,
    dir: &RunDir,
) -> Result<FbmSummary, Failure> {
    let n = cfg.fibers;
    let (avalanches, peak): (Vec<Avalanche>, Option<Peak>) = match cfg.sharing {
        Sharing::Els => {
            sort_thresholds(&mut thresholds);
            (
                els::avalanches_sorted(&thresholds),
                Some(sample_peak(&thresholds)),
            )
        }
        // The ring order of the thresholds matters: no sorting.
        Sharing::Lls => (lls::avalanches_ring(&thresholds).avalanches, None),
    };
    let mut table = RowWriter::<AvalancheRow>::create(dir.root())?;
    for a in &avalanches {
        table.write(&AvalancheRow {
            index: a.index as u64,
            size: a.size as u64,
            load: a.load,
            intact: a.intact as u64,
        })?;
    }
    table.finish()?;

    let last = avalanches
        .last()
        .expect("a bundle of N >= 1 has an avalanche");
    // Quasi-static loads increase, so the last avalanche starts at the maximum.
    let sigma_c = last.load;
    let damage_at_peak = (n - last.intact - last.size) as f64 / n as f64;
    let before_failure = &avalanches[..avalanches.len() - 1];
    let largest = before_failure.iter().map(|a| a.size).max().unwrap_or(0);
    // The same estimate as `shatter analyze fbm-avalanches` (docs/experiments.md D1),
    // whole loading; a bundle too small for a tail gets none.
    let sizes: Vec<u64> = before_failure.iter().map(|a| a.size as u64).collect();
    let exponent_options = ExponentOptions::default();
    let exponent = avalanche_exponent(&sizes, &exponent_options).ok();
    Ok(FbmSummary {
        avalanches: Some(FbmAvalanches {
            avalanches: avalanches.len() as u64,
            largest_avalanche: largest as u64,
            final_avalanche: last.size as u64,
            avalanche_exponent: exponent.map(|fit| FbmExponent {
                alpha: fit.alpha,
                error: fit.alpha_err,
                ci: [fit.ci.0, fit.ci.1],
                ci_level: fit.ci_level,
                x_min: fit.x_min,
                tail: fit.n_tail as u64,
                ks: fit.ks,
                bootstrap_replicas: exponent_options.bootstrap.replicas as u64,
                bootstrap_seed: exponent_options.bootstrap.seed,
                min_tail: exponent_options.min_tail as u64,
                method: format!("{EXPONENT_METHOD}; final avalanche excluded"),
            }),
        }),
        sigma_c,
        // Fibers share one strain only under ELS.
        epsilon_c: peak.map(|p| p.strain),
        damage_at_peak,
        ..summary_of(cfg)
    })
}

/// The summary of a run of `cfg` without its results, which the loading
/// fills in.
fn summary_of(cfg: &FbmConfig) -> FbmSummary {
    FbmSummary {
        schema_version: SCHEMA_VERSION,
        experiment: FbmSummary::EXPERIMENT.into(),
        fibers: cfg.fibers as u64,
        sharing: cfg.sharing,
        loading: match cfg.loading {
            Loading::Load => "load",
            Loading::Strain => "strain",
        }
        .into(),
        thresholds: cfg.thresholds,
        seed: cfg.seed,
        avalanches: None,
        sigma_c: f64::NAN,
        epsilon_c: None,
        damage_at_peak: f64::NAN,
        mean_field: mean_field(&analytic_peak(&cfg.thresholds)),
    }
}

fn strain_controlled(
    cfg: &FbmConfig,
    mut thresholds: Vec<f64>,
    dir: &RunDir,
) -> Result<FbmSummary, Failure> {
    sort_thresholds(&mut thresholds);
    let max_strain = *thresholds.last().expect("N >= 1");
    let grid = strain_grid(max_strain, STRAIN_POINTS);
    let sample = sample_curve(&thresholds, &grid);
    let analytic = analytic_curve(&cfg.thresholds, &grid);
    let mut table = RowWriter::<ConstitutiveRow>::create(dir.root())?;
    for (s, a) in sample.iter().zip(&analytic) {
        table.write(&ConstitutiveRow {
            strain: s.strain,
            stress: s.stress,
            damage: s.damage,
            stress_analytic: a.stress,
            damage_analytic: a.damage,
        })?;
    }
    table.finish()?;
    let peak = sample_peak(&thresholds);
    Ok(FbmSummary {
        sigma_c: peak.stress,
        epsilon_c: Some(peak.strain),
        damage_at_peak: peak.damage,
        ..summary_of(cfg)
    })
}

fn mean_field(peak: &Peak) -> FbmPeak {
    FbmPeak {
        sigma_c: peak.stress,
        epsilon_c: peak.strain,
        damage_at_peak: peak.damage,
    }
}

fn print_summary(s: &FbmSummary, dir: &Path) {
    let distribution = match s.thresholds {
        Thresholds::Weibull { .. } => "weibull",
        Thresholds::Uniform { .. } => "uniform",
    };
    println!(
        "fbm: {} fibers, {} sharing, {} control, {distribution} thresholds",
        s.fibers,
        s.sharing.name(),
        s.loading
    );
    if let Some(a) = &s.avalanches {
        println!(
            "  avalanches           {} (largest before failure {}, final {})",
            a.avalanches, a.largest_avalanche, a.final_avalanche
        );
        match &a.avalanche_exponent {
            Some(e) => println!(
                "  size exponent        {:.3}, {:.0} % CI [{:.3}, {:.3}] (Δ >= {:.0}, {} avalanches)",
                e.alpha,
                100.0 * e.ci_level,
                e.ci[0],
                e.ci[1],
                e.x_min,
                e.tail
            ),
            None => println!("  size exponent        (too few avalanches for a power-law fit)"),
        }
    }
    println!(
        "  sigma_c              {:.6} (mean field {:.6})",
        s.sigma_c, s.mean_field.sigma_c
    );
    if let Some(eps) = s.epsilon_c {
        println!(
            "  epsilon_c            {eps:.6} (mean field {:.6})",
            s.mean_field.epsilon_c
        );
    }
    println!(
        "  damage at peak       {:.6} (mean field {:.6})",
        s.damage_at_peak, s.mean_field.damage_at_peak
    );
    println!("  run directory        {}", dir.display());
}
