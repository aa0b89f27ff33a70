//! `shatter render-scan`: a picture of a run's final fragments for the scanner
//! (docs/experiments.md C4, "closing the loop"), white on black, each fragment
//! seen along the impact axis and laid apart; then the scanner's reading of it
//! beside the true masses. All the work is in `shatter_analysis::render` and
//! `shatter_analysis::scan`; this is the command line over them.

use std::path::PathBuf;

use clap::Args;
use shatter_analysis::render::{RenderOptions, compare, render_run};
use shatter_analysis::scan::{BitDepth, ScanOptions, save_grey_image, scan_picture};
use shatter_analysis::write_csv;
use shatter_io::rundir::write_json;

use crate::Failure;
use crate::analyze::fail;

/// Options of `shatter render-scan`.
#[derive(Args, Debug, Clone)]
#[command(
    after_help = "Reads RUN/particles.csv and RUN/fragments.csv of a `shatter impact` run and \
writes OUT (an 8-bit PNG): every fragment's particles as discs seen along the impact axis, the \
fragments laid on shelves with --gap black pixels between them. Beside it: OUT.csv (each \
fragment's true mass and its box in the picture) and OUT_comparison.csv / \
OUT_comparison.json (the scanner's clusters, threshold 0.5, matched to the fragments by box: \
area w, m = w^(3/2), and the ratio of true to scanned mass). Scan the picture yourself with \
`shatter scan OUT --mm-per-pixel S --out DIR`."
)]
pub struct RenderArgs {
    /// The run directory of a `shatter impact` run.
    #[arg(value_name = "RUN")]
    pub run: PathBuf,
    /// The picture to write (PNG).
    #[arg(long, short)]
    pub out: PathBuf,
    /// Scale: mm per pixel.
    #[arg(long, value_name = "S", default_value_t = RenderOptions::default().mm_per_pixel)]
    pub mm_per_pixel: f64,
    /// Black pixels between fragments and around the picture (at least 2).
    #[arg(long, value_name = "PX", default_value_t = RenderOptions::default().gap)]
    pub gap: usize,
}

pub fn run(args: &RenderArgs) -> Result<(), Failure> {
    if !(args.mm_per_pixel.is_finite() && args.mm_per_pixel > 0.0) {
        return Err(Failure::input(format!(
            "--mm-per-pixel {} is not allowed: expected a number > 0",
            args.mm_per_pixel
        )));
    }
    let ext = args.out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !ext.eq_ignore_ascii_case("png") {
        return Err(Failure::input(format!(
            "--out {}: expected a .png file name",
            args.out.display()
        )));
    }
    if !args.run.join("particles.csv").is_file() {
        return Err(Failure::input(format!(
            "{} has no particles.csv: give the run directory of a `shatter impact` run \
             (runs write it since the scanner loop exists)",
            args.run.display()
        )));
    }
    let options = RenderOptions {
        mm_per_pixel: args.mm_per_pixel,
        gap: args.gap.max(2),
    };
    let (image, rendered) = render_run(&args.run, &options).map_err(fail)?;
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| Failure::run(format!("cannot create {}: {e}", parent.display())))?;
    }
    save_grey_image(&image, &args.out, BitDepth::Eight).map_err(fail)?;
    let stem = args.out.with_extension("");
    let side = |suffix: &str| PathBuf::from(format!("{}{suffix}", stem.display()));
    write_csv(&side(".csv"), &rendered).map_err(fail)?;
    let scan_options = ScanOptions {
        mm_per_pixel: args.mm_per_pixel,
        ..ScanOptions::default()
    };
    let scanned =
        scan_picture(&args.out, &image, &scan_options).map_err(|e| Failure::run(e.to_string()))?;
    let (rows, summary) = compare(&rendered, &scanned.clusters, args.mm_per_pixel);
    write_csv(&side("_comparison.csv"), &rows).map_err(fail)?;
    write_json(&side("_comparison.json"), &summary)?;
    println!(
        "render-scan: {} fragments drawn in {} x {} px ({} mm per pixel) to {}",
        rendered.len(),
        image.width,
        image.height,
        args.mm_per_pixel,
        args.out.display()
    );
    println!(
        "  the scanner finds {} clusters; {} fragments as exactly one",
        summary.clusters, summary.matched
    );
    println!(
        "  true mass / w^(3/2): median {:.4e} kg/mm^3, scatter of ln {:.3}; slope of ln w^(3/2) against ln m {:.3} (1: proportional)",
        summary.median_ratio, summary.log_ratio_std, summary.log_slope
    );
    Ok(())
}
