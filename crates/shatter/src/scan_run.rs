//! `shatter scan`: docs/experiments.md C4, the scanner analysis of photographs
//! or scans of fragments (light on a dark background, PNG or TIFF, 8 or 16
//! bit), and `shatter scan --synthetic` to draw a test picture of known
//! fragments. All the work is in `shatter_analysis::scan`; this is the command
//! line over it. Every image is read and checked before the output directory
//! is made, so bad input (exit 2) leaves nothing behind.

use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::json;
use shatter_analysis::scan::{
    AreaMethod, BitDepth, MIN_FRAGMENTS_FOR_FIT, ScanAnalysis, ScanError, ScanOptions,
    ScannedImage, SyntheticOptions, analyze_scans, plot_scan, save_grey_image, scan_image,
    synthetic_fragments_image,
};
use shatter_analysis::write_csv;
use shatter_io::rundir::write_json;

use crate::Failure;
use crate::analyze::{figure, fit_pm, table};

/// The area of a fragment (`--area`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum AreaArg {
    /// Sub-pixel: interior pixels whole, the edge and its one-pixel ring by
    /// their grey level between background and fragment.
    Coverage,
    /// The pixel count (off by the pixels the edge cuts).
    Pixels,
}

impl From<AreaArg> for AreaMethod {
    fn from(area: AreaArg) -> AreaMethod {
        match area {
            AreaArg::Coverage => AreaMethod::Coverage,
            AreaArg::Pixels => AreaMethod::Pixels,
        }
    }
}

/// Options of `shatter scan`.
#[derive(Args, Debug, Clone)]
#[command(
    after_help = "Pixels brighter than --threshold (a fraction of full scale, the same for 8 and \
16 bit) form fragments: clusters of 8-connected pixels (edges and corners), so fragments that \
touch are one cluster. Per fragment: area w = A x (mm per pixel)^2, mass m = w^(3/2) (in units \
of the unknown density x shape factor), centroid, and the shape parameter \
sqrt(lambda_1/lambda_2) of its second-moment tensor (a/b of an ellipse with semi-axes a >= b). \
A is the coverage area (--area coverage, the default): the interior pixels (all 8 neighbours \
in the fragment) count 1, every other pixel of the fragment and of its one-pixel ring (the \
pixels below the threshold next to it) the fraction clamp((Y - b)/(f - b), 0, 1) it covers; b \
is the background level (median of the pixels below the threshold outside every ring), f the \
fragment's (median of its interior, else its brightest pixel); a ring pixel next to several \
fragments is shared equally. --area pixels takes A = the pixel count instead; fragments.csv \
has both (area_px, pixels). \
The exponent tau of p(m) ~ m^(-tau) is the continuous maximum-likelihood fit of the simulations \
(Clauset-Shalizi-Newman, bootstrap interval). Writes OUT/fragments.csv, mass_distribution.csv, \
mass_exponent.csv, summary.json and mass_distribution.png/.svg (docs/experiments.md, C4).

Test pictures: `shatter scan --synthetic PICTURE.png [--seed N] [--fragments K] \
[--mass-exponent TAU] [--size W,H]` draws separate anti-aliased discs and ellipses whose masses \
follow p(m) ~ m^(-TAU) (8-bit PNG, or 16-bit TIFF for a .tif/.tiff name) and writes their true \
sizes and drawn areas to PICTURE.csv."
)]
pub struct ScanArgs {
    /// Pictures of fragments: PNG or TIFF, 8 or 16 bit, grey or RGB (luminance).
    #[arg(value_name = "IMAGE", required_unless_present = "synthetic")]
    pub images: Vec<PathBuf>,
    /// Foreground threshold T: pixels with luminance > T are fragments, T a
    /// fraction of full scale in (0, 1).
    #[arg(long, value_name = "T", default_value_t = ScanOptions::default().threshold)]
    pub threshold: f64,
    /// Scale of the pictures, mm per pixel (areas in mm^2 = A x S^2, A in px^2).
    #[arg(long, value_name = "S", default_value_t = ScanOptions::default().mm_per_pixel)]
    pub mm_per_pixel: f64,
    /// Clusters with fewer pixels are noise and dropped.
    #[arg(long, value_name = "N", default_value_t = ScanOptions::default().min_pixels)]
    pub min_pixels: u64,
    /// The fragment area w: the sub-pixel coverage area, or the pixel count.
    #[arg(long, value_enum, default_value_t = AreaArg::Coverage)]
    pub area: AreaArg,
    /// Logarithmic bins per decade of p(m).
    #[arg(long, default_value_t = ScanOptions::default().bins_per_decade)]
    pub bins_per_decade: f64,
    /// Bootstrap replicas of the interval of tau.
    #[arg(long, default_value_t = ScanOptions::default().exponent.bootstrap.replicas)]
    pub powerlaw_replicas: usize,
    /// Output directory of the tables and plots (made after every image has
    /// been read and checked).
    #[arg(long, short, value_name = "DIR", required_unless_present = "synthetic")]
    pub out: Option<PathBuf>,
    /// Instead of a scan, draw a synthetic test picture into PICTURE (.png:
    /// 8 bit, .tif/.tiff: 16 bit) and its true fragments into PICTURE.csv.
    #[arg(long, value_name = "PICTURE", conflicts_with_all = ["images", "out"])]
    pub synthetic: Option<PathBuf>,
    /// --synthetic: seed of the picture's random streams [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// --synthetic: fragments drawn [default: 300].
    #[arg(long)]
    pub fragments: Option<usize>,
    /// --synthetic: exponent TAU of the masses' p(m) ~ m^(-TAU), > 1 [default: 1.8].
    #[arg(long, value_name = "TAU")]
    pub mass_exponent: Option<f64>,
    /// --synthetic: width and height of the picture in px [default: 600,600].
    #[arg(long, value_name = "W,H", value_delimiter = ',')]
    pub size: Option<Vec<usize>>,
}

fn bad_input(e: ScanError) -> Failure {
    Failure::input(e.to_string())
}

/// The options, with the flags named in the messages.
fn options(args: &ScanArgs) -> Result<ScanOptions, Failure> {
    if !(args.threshold > 0.0 && args.threshold < 1.0) {
        return Err(Failure::input(format!(
            "--threshold {} is not allowed: expected a fraction of full scale between 0 and 1 \
             (exclusive)",
            args.threshold
        )));
    }
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Failure::input(format!(
                "{name} {v} is not allowed: expected a number > 0"
            )))
        }
    };
    positive("--mm-per-pixel", args.mm_per_pixel)?;
    positive("--bins-per-decade", args.bins_per_decade)?;
    if args.min_pixels == 0 {
        return Err(Failure::input(
            "--min-pixels 0 is not allowed: expected an integer >= 1",
        ));
    }
    if args.powerlaw_replicas < 2 {
        return Err(Failure::input(format!(
            "--powerlaw-replicas {} is not allowed: expected an integer >= 2",
            args.powerlaw_replicas
        )));
    }
    let defaults = ScanOptions::default();
    let mut options = ScanOptions {
        threshold: args.threshold,
        mm_per_pixel: args.mm_per_pixel,
        min_pixels: args.min_pixels,
        area: args.area.into(),
        bins_per_decade: args.bins_per_decade,
        ..defaults
    };
    options.exponent.bootstrap.replicas = args.powerlaw_replicas;
    options.check().map_err(bad_input)?;
    Ok(options)
}

pub fn run(args: &ScanArgs) -> Result<(), Failure> {
    if let Some(picture) = &args.synthetic {
        return synthetic(args, picture);
    }
    // clap waives `requires` of an argument that conflicts with those given
    if args.seed.is_some()
        || args.fragments.is_some()
        || args.mass_exponent.is_some()
        || args.size.is_some()
    {
        return Err(Failure::input(
            "--seed, --fragments, --mass-exponent and --size apply to --synthetic only",
        ));
    }
    let options = options(args)?;
    let Some(out) = &args.out else {
        return Err(Failure::input("--out DIR is required"));
    };
    // Every image is read and checked before anything is written.
    let images = args
        .images
        .iter()
        .map(|path| scan_image(path, &options).map_err(bad_input))
        .collect::<Result<Vec<_>, _>>()?;
    let analysis = analyze_scans(&images, &options).map_err(crate::analyze::fail)?;
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::run(format!("cannot create {}: {e}", out.display())))?;
    report(out, &images, &options, &analysis)
}

fn report(
    out: &Path,
    images: &[ScannedImage],
    options: &ScanOptions,
    analysis: &ScanAnalysis,
) -> Result<(), Failure> {
    let dropped: usize = images.iter().map(|i| i.dropped).sum();
    println!(
        "C4 scanner analysis: {} fragment(s) in {} image(s), threshold {}, {} mm per pixel, \
         clusters of at least {} pixels ({dropped} smaller dropped), area by {}; output in {}",
        analysis.fragments.len(),
        images.len(),
        options.threshold,
        options.mm_per_pixel,
        options.min_pixels,
        match options.area {
            AreaMethod::Coverage => "coverage",
            AreaMethod::Pixels => "pixel count",
        },
        out.display()
    );
    table(out, "fragments", &analysis.fragments)?;
    table(out, "mass_distribution", &analysis.bins)?;
    table(
        out,
        "mass_exponent",
        std::slice::from_ref(&analysis.exponent),
    )?;
    figure(out, "mass_distribution", &plot_scan(analysis))?;
    let per_image: Vec<_> = images
        .iter()
        .map(|i| {
            let name = i.path.display().to_string();
            let border = analysis
                .fragments
                .iter()
                .filter(|f| f.image == name && f.touches_border)
                .count();
            println!(
                "  {name}: {} x {} px, {} fragment(s), {} touching the edge, {:.2} % of the \
                 pixels above the threshold, background level {:.4}",
                i.width,
                i.height,
                i.clusters.len(),
                border,
                100.0 * i.foreground_fraction,
                i.background
            );
            json!({
                "image": name,
                "width_px": i.width,
                "height_px": i.height,
                "fragments": i.clusters.len(),
                "dropped_clusters": i.dropped,
                "fragments_touching_border": border,
                "foreground_fraction": i.foreground_fraction,
                "background_level": i.background,
            })
        })
        .collect();
    let e = &analysis.exponent;
    if e.tau.is_finite() {
        println!(
            "  tau = {} ({:.0} % bootstrap CI [{:.4}, {:.4}]), m_min = {:.4e}, {} of {} fragments \
             in the tail",
            fit_pm(e.tau, e.tau_err),
            100.0 * e.ci_level,
            e.ci_low,
            e.ci_high,
            e.mass_min,
            e.n_tail,
            e.fragments
        );
        if !e.determined {
            println!("    {}", e.note);
        }
    } else {
        println!("  tau {}", e.note);
    }
    let summary = json!({
        "measurement": "C4 scanner analysis",
        "shatter_version": env!("CARGO_PKG_VERSION"),
        "shatter_commit": env!("SHATTER_COMMIT"),
        "threshold": options.threshold,
        "threshold_meaning": "foreground: luminance > threshold, a fraction of full scale",
        "connectivity": 8,
        "mm_per_pixel": options.mm_per_pixel,
        "min_pixels": options.min_pixels,
        "area": options.area.name(),
        "area_definition": options.area.definition(),
        "mass_definition": "m = area_mm2^(3/2), in units of the unknown density x shape factor",
        "cumulative_definition": "F(m) = fraction of the fragments with mass >= m",
        "min_fragments_for_fit": MIN_FRAGMENTS_FOR_FIT,
        "images": per_image,
        "fragments": analysis.fragments.len(),
        "dropped_clusters": images.iter().map(|i| i.dropped).sum::<usize>(),
        "mass_exponent": e,
    });
    let path = out.join("summary.json");
    write_json(&path, &summary)
        .map_err(|e| Failure::run(format!("cannot write {}: {e}", path.display())))?;
    println!("  json   {}", path.display());
    Ok(())
}

/// `--synthetic PICTURE`: the picture and PICTURE.csv of its fragments.
fn synthetic(args: &ScanArgs, picture: &Path) -> Result<(), Failure> {
    let extension = picture
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let depth = match extension.as_deref() {
        Some("png") => BitDepth::Eight,
        Some("tif" | "tiff") => BitDepth::Sixteen,
        _ => {
            return Err(Failure::input(format!(
                "--synthetic {}: expected a name ending in .png (8 bit) or .tif/.tiff (16 bit)",
                picture.display()
            )));
        }
    };
    let defaults = SyntheticOptions::default();
    let (width, height) = match args.size.as_deref() {
        None => (defaults.width, defaults.height),
        Some(&[w, h]) => (w, h),
        Some(other) => {
            return Err(Failure::input(format!(
                "--size {other:?} is not allowed: expected two numbers W,H (px)"
            )));
        }
    };
    let options = SyntheticOptions {
        seed: args.seed.unwrap_or(defaults.seed),
        fragments: args.fragments.unwrap_or(defaults.fragments),
        mass_exponent: args.mass_exponent.unwrap_or(defaults.mass_exponent),
        width,
        height,
        ..defaults
    };
    let drawn = synthetic_fragments_image(&options).map_err(|e| {
        Failure::input(format!(
            "--synthetic: {e} (--size, --mass-exponent, --fragments)"
        ))
    })?;
    let truth = picture.with_extension("csv");
    let write_error = |e: shatter_analysis::AnalysisError| Failure::run(e.to_string());
    save_grey_image(&drawn.image, picture, depth).map_err(write_error)?;
    write_csv(&truth, &drawn.fragments).map_err(write_error)?;
    println!(
        "synthetic picture {} ({} x {} px, {} bit): {} fragment(s) with p(m) ~ m^(-{}), seed {}; \
         their true sizes in {}",
        picture.display(),
        options.width,
        options.height,
        if depth == BitDepth::Eight { 8 } else { 16 },
        drawn.fragments.len(),
        options.mass_exponent,
        options.seed,
        truth.display()
    );
    if drawn.not_placed > 0 {
        println!(
            "  caution: {} fragment(s) found no free place and were left out, which biases the \
             masses: use a larger --size or fewer --fragments",
            drawn.not_placed
        );
    }
    Ok(())
}
