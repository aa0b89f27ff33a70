//! C4 scanner analysis (docs/experiments.md) on pictures drawn in the test with
//! known answers: separate shapes are counted exactly and touching ones merge
//! (8-connectivity); the coverage area of every anti-aliased disc from r =
//! 10 px is π r² within 1 %, the pixel count within 1 % from r = 20 px and on
//! average; shape parameters are a/b; 8-bit PNG and 16-bit RGB TIFF of one
//! picture give the same clusters and areas up to the 8-bit round-off; a
//! synthetic picture is recovered fragment by fragment and its exponent
//! fitted; bad pictures are refused with a message naming the file.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use common::scratch;
use image::{ImageBuffer, Rgb};
use shatter_analysis::plot::NOT_DETERMINED;
use shatter_analysis::scan::{
    AreaMethod, BitDepth, Cluster, GreyImage, ScanError, ScanOptions, SyntheticOptions,
    analyze_scans, fill_ellipse, fill_ellipse_antialiased, label_clusters, load_grey_image,
    mass_exponent, measure, plot_scan, save_grey_image, scan_image, scan_picture, shape_parameter,
    synthetic_fragments_image,
};
use shatter_stats::rng::{replica_stream, uniform_open0};

/// Background level and half-width of its noise: at most 0.2, far below T = 0.5.
const BACKGROUND: f32 = 0.12;
const NOISE: f32 = 0.08;
/// Fragment level: with noise at least 0.77.
const FOREGROUND: f32 = 0.85;

/// A noisy dark picture.
fn dark(width: usize, height: usize, seed: u64) -> GreyImage {
    let mut rng = replica_stream(seed, 0);
    let mut image = GreyImage::filled(width, height, BACKGROUND);
    for v in &mut image.values {
        *v += NOISE * (2.0 * uniform_open0(&mut rng) as f32 - 1.0);
    }
    image
}

/// Draws an ellipse with noisy fragment levels; returns the pixels it covers.
fn draw(image: &mut GreyImage, centre: (f64, f64), axes: (f64, f64), angle_deg: f64) -> u64 {
    let mut shape = GreyImage::filled(image.width, image.height, 0.0);
    let covered = fill_ellipse(&mut shape, centre, axes, angle_deg.to_radians(), 1.0);
    let mut rng = replica_stream(covered, 1);
    for (v, s) in image.values.iter_mut().zip(&shape.values) {
        if *s > 0.0 {
            *v = FOREGROUND + NOISE * (2.0 * uniform_open0(&mut rng) as f32 - 1.0);
        }
    }
    covered
}

/// How an anti-aliased picture is exposed: Y of a pixel covered by a
/// fraction φ, before its noise u.
#[derive(Clone, Copy, Debug)]
enum Exposure {
    /// Y = B + φ (F − B) + u, u uniform in ±NOISE: fragment and background
    /// both noisy, nothing clipped.
    Noisy,
    /// Y = φ + (1 − φ) u, u uniform in [0, 0.1]: white fragments on a black
    /// background whose noise is seen by the uncovered part of a pixel.
    BackgroundNoise,
    /// Y = min(φ + u, 1): the noise on every pixel, the fragments clipped at
    /// full scale (which biases the edge up).
    Clipped,
}

/// An ellipse: centre (px), semi-axes (px), angle of the first axis (degrees).
type Ellipse = ((f64, f64), (f64, f64), f64);

/// A picture of ellipses drawn anti-aliased.
fn antialiased(
    width: usize,
    height: usize,
    shapes: &[Ellipse],
    exposure: Exposure,
    seed: u64,
) -> GreyImage {
    let mut image = GreyImage::filled(width, height, 0.0);
    for &(c, axes, angle) in shapes {
        fill_ellipse_antialiased(&mut image, c, axes, angle.to_radians(), 1.0);
    }
    let mut rng = replica_stream(seed, 2);
    for v in &mut image.values {
        let u = uniform_open0(&mut rng) as f32;
        *v = match exposure {
            Exposure::Noisy => {
                BACKGROUND + *v * (FOREGROUND - BACKGROUND) + NOISE * (2.0 * u - 1.0)
            }
            Exposure::BackgroundNoise => *v + (1.0 - *v) * 0.1 * u,
            Exposure::Clipped => (*v + 0.1 * u).min(1.0),
        };
    }
    image
}

#[test]
fn separate_discs_and_ellipses_are_counted_exactly() {
    let mut image = dark(320, 240, 1);
    // (centre, semi-axes, angle): three discs, three ellipses
    let shapes = [
        ((50.3, 50.0), (10.0, 10.0), 0.0),
        ((130.0, 60.6), (15.0, 15.0), 0.0),
        ((250.5, 60.5), (20.5, 20.5), 0.0),
        ((60.0, 170.0), (30.0, 12.0), 0.0),
        ((170.2, 175.0), (25.0, 10.0), 45.0),
        ((270.0, 180.0), (20.0, 15.0), 100.0),
    ];
    let covered: Vec<u64> = shapes
        .iter()
        .map(|&(c, axes, angle)| draw(&mut image, c, axes, angle))
        .collect();
    // specks of dust below --min-pixels 4: single pixels and a pair
    for (x, y) in [(5, 5), (300, 10), (160, 120), (100, 230)] {
        image.set(x, y, 1.0);
    }
    image.set(200, 120, 1.0);
    image.set(201, 120, 1.0);

    let scanned = scan_picture(Path::new("shapes.png"), &image, &ScanOptions::default()).unwrap();
    assert_eq!(scanned.clusters.len(), shapes.len(), "six fragments");
    assert_eq!(scanned.dropped, 5, "the specks are dropped as noise");
    for (&(centre, _, _), &pixels) in shapes.iter().zip(&covered) {
        let found = scanned
            .clusters
            .iter()
            .find(|c| (c.centroid.0 - centre.0).hypot(c.centroid.1 - centre.1) < 1.0)
            .unwrap_or_else(|| panic!("no cluster at {centre:?}"));
        assert_eq!(found.pixels, pixels, "the shape at {centre:?} is whole");
    }
    // with min_pixels 1 the specks count too
    assert_eq!(label_clusters(&image, 0.5, 1).len(), shapes.len() + 5);
}

#[test]
fn touching_shapes_merge_into_one_cluster() {
    // Two discs whose rims meet (centres 2r apart) share pixels: one fragment.
    let mut image = dark(120, 80, 2);
    let a = draw(&mut image, (40.0, 40.0), (10.0, 10.0), 0.0);
    draw(&mut image, (60.0, 40.0), (10.0, 10.0), 0.0);
    let clusters = label_clusters(&image, 0.5, 4);
    assert_eq!(clusters.len(), 1, "touching discs are one cluster");
    assert!(clusters[0].pixels < 2 * a, "they share the contact pixel");
    assert!((clusters[0].centroid.0 - 50.0).abs() < 1e-9);

    // One dark column between them keeps them apart.
    let mut image = dark(120, 80, 3);
    draw(&mut image, (40.0, 40.0), (10.0, 10.0), 0.0);
    draw(&mut image, (62.0, 40.0), (10.0, 10.0), 0.0);
    assert_eq!(label_clusters(&image, 0.5, 4).len(), 2);

    // Squares that meet only at a corner are 8-connected: one cluster.
    let mut image = dark(40, 40, 4);
    for (x0, y0) in [(10, 10), (13, 13)] {
        for y in y0..y0 + 3 {
            for x in x0..x0 + 3 {
                image.set(x, y, FOREGROUND);
            }
        }
    }
    let clusters = label_clusters(&image, 0.5, 1);
    assert_eq!(clusters.len(), 1, "corner contact merges (8-connectivity)");
    assert_eq!(clusters[0].pixels, 18);
}

/// The relative errors of the coverage areas of 20 anti-aliased discs of
/// radius `r` at random sub-pixel centres, each alone in a picture.
fn disc_area_errors(r: f64, exposure: Exposure) -> Vec<f64> {
    let mut rng = replica_stream(13, r as u64);
    let size = (2.0 * r) as usize + 24;
    (0..20)
        .map(|k| {
            let centre = (
                size as f64 / 2.0 + uniform_open0(&mut rng),
                size as f64 / 2.0 + uniform_open0(&mut rng),
            );
            let seed = 1000 * r as u64 + k;
            let image = antialiased(size, size, &[(centre, (r, r), 0.0)], exposure, seed);
            let scanned =
                scan_picture(Path::new("disc.png"), &image, &ScanOptions::default()).unwrap();
            assert_eq!(scanned.clusters.len(), 1, "r = {r}, centre {centre:?}");
            scanned.clusters[0].area_px / (PI * r * r) - 1.0
        })
        .collect()
}

/// The largest |error| and the mean error.
fn worst_and_mean(errors: &[f64]) -> (f64, f64) {
    let worst = errors.iter().fold(0.0, |w: f64, e| w.max(e.abs()));
    (worst, errors.iter().sum::<f64>() / errors.len() as f64)
}

#[test]
fn every_antialiased_disc_has_its_coverage_area_within_one_percent() {
    // The worst and mean errors of each radius are printed (`--nocapture`).
    for exposure in [Exposure::Noisy, Exposure::BackgroundNoise] {
        for r in [10.0, 12.0, 15.0, 20.0, 30.0] {
            let errors = disc_area_errors(r, exposure);
            let (worst, mean) = worst_and_mean(&errors);
            eprintln!(
                "{exposure:?} r = {r}: worst coverage-area error {worst:.4}, mean {mean:+.4}"
            );
            assert!(worst < 0.01, "{exposure:?} r = {r}: {errors:+.4?}");
        }
    }
}

#[test]
fn clipped_fragments_read_their_edges_too_bright() {
    // Fragments clipped at full scale hide the noise of their interior: f is
    // 1, not 1 + the mean noise, and every edge pixel reads too bright. With
    // noise of 0.1 of full scale the areas come out ~0.75 % large at r = 10 px
    // (the docs' caution), less for larger discs.
    for r in [10.0, 30.0] {
        let errors = disc_area_errors(r, Exposure::Clipped);
        let (worst, mean) = worst_and_mean(&errors);
        eprintln!("Clipped r = {r}: worst coverage-area error {worst:.4}, mean {mean:+.4}");
        assert!(mean > 0.0 && worst < 0.015, "r = {r}: {errors:+.4?}");
    }
}

/// The pixel count of one disc of radius `r` centred at (50, 50) + `offset`
/// (centre inclusion, [`fill_ellipse`]).
fn disc_pixels(r: f64, offset: (f64, f64)) -> u64 {
    let mut image = dark(110, 110, 5);
    draw(&mut image, (50.0 + offset.0, 50.0 + offset.1), (r, r), 0.0);
    let clusters = label_clusters(&image, 0.5, 4);
    assert_eq!(clusters.len(), 1);
    clusters[0].pixels
}

#[test]
fn pixel_count_areas_are_pi_r_squared_within_one_percent_from_r_20() {
    let mut rng = replica_stream(6, 0);
    let mut offset = || (uniform_open0(&mut rng), uniform_open0(&mut rng));
    // Every disc of r >= 20 px, wherever its centre lies in the pixel.
    for r in [20.0, 25.0, 32.0, 40.0] {
        for _ in 0..8 {
            let o = offset();
            let error = disc_pixels(r, o) as f64 / (PI * r * r) - 1.0;
            assert!(error.abs() < 0.01, "r = {r}, offset {o:?}: {error:+.4}");
        }
    }
    // From r = 10 px the lattice count of one disc can be off by up to ~3 %
    // (Gauss's circle problem: r = 12 centred on a pixel gives 441 for 452.4),
    // but it is unbiased: the mean over centres is within 1 %.
    for r in [10.0, 12.0, 15.0] {
        let n = 64;
        let counts: Vec<f64> = (0..n).map(|_| disc_pixels(r, offset()) as f64).collect();
        let mean = counts.iter().sum::<f64>() / n as f64;
        let error = mean / (PI * r * r) - 1.0;
        assert!(error.abs() < 0.01, "r = {r}: mean error {error:+.4}");
        for c in counts {
            assert!((c / (PI * r * r) - 1.0).abs() < 0.03, "r = {r}: {c}");
        }
    }
    // `--area pixels`: mm^2 = pixels x s^2, m = w^(3/2).
    let mut image = dark(110, 110, 7);
    draw(&mut image, (50.0, 50.0), (20.0, 20.0), 0.0);
    let cluster = &label_clusters(&image, 0.5, 4)[0];
    let m = measure(cluster, 0.1, AreaMethod::Pixels);
    assert!((m.area_mm2 - cluster.pixels as f64 * 0.01).abs() < 1e-12);
    assert!((m.mass - m.area_mm2.powf(1.5)).abs() < 1e-9 * m.mass);
    // and the default, the coverage area: mm^2 = area_px x s^2
    let m = measure(cluster, 0.1, AreaMethod::default());
    assert!((m.area_mm2 - cluster.area_px * 0.01).abs() < 1e-12);
    assert_eq!(m.pixels, cluster.pixels);
}

#[test]
fn shape_parameter_is_the_axis_ratio_of_an_ellipse() {
    // The shape parameter is of the pixel moments: the same for ellipses
    // drawn by centre inclusion and anti-aliased.
    for (axes, angle, ratio) in [
        ((40.0, 20.0), 0.0, 2.0),
        ((40.0, 20.0), 30.0, 2.0),
        ((40.0, 20.0), 90.0, 2.0),
        ((30.0, 10.0), 60.0, 3.0),
        ((20.0, 20.0), 0.0, 1.0),
    ] {
        let mut image = dark(140, 140, 8);
        draw(&mut image, (70.3, 69.8), axes, angle);
        let smooth = antialiased(140, 140, &[((70.3, 69.8), axes, angle)], Exposure::Noisy, 8);
        for (drawing, picture) in [("centre inclusion", &image), ("anti-aliased", &smooth)] {
            let clusters = label_clusters(picture, 0.5, 4);
            assert_eq!(clusters.len(), 1);
            let shape = shape_parameter(&clusters[0].second_moment);
            assert!(
                (shape / ratio - 1.0).abs() < 0.02,
                "{drawing}: a, b = {axes:?} at {angle} deg: shape {shape}, expected {ratio}"
            );
        }
    }
}

#[test]
fn eight_bit_png_and_sixteen_bit_rgb_tiff_give_the_same_clusters() {
    let dir = scratch("scan-depths");
    let drawn = synthetic_fragments_image(&SyntheticOptions {
        seed: 9,
        width: 300,
        height: 240,
        fragments: 60,
        ..SyntheticOptions::default()
    })
    .unwrap();
    let png = dir.join("picture.png");
    save_grey_image(&drawn.image, &png, BitDepth::Eight).unwrap();
    // the same picture as 16-bit RGB, grey in every channel
    let tiff = dir.join("picture.tif");
    let rgb = ImageBuffer::from_fn(300, 240, |x, y| {
        let v = (f64::from(drawn.image.get(x as usize, y as usize)) * 65535.0).round() as u16;
        Rgb([v, v, v])
    });
    image::DynamicImage::ImageRgb16(rgb).save(&tiff).unwrap();

    let eight = load_grey_image(&png).unwrap();
    let sixteen = load_grey_image(&tiff).unwrap();
    assert_eq!((eight.width, eight.height), (300, 240));
    let largest_difference = eight
        .values
        .iter()
        .zip(&sixteen.values)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    assert!(
        largest_difference <= 0.5 / 255.0 + 1e-6,
        "{largest_difference}"
    );

    let options = ScanOptions::default();
    let a = scan_image(&png, &options).unwrap();
    let b = scan_image(&tiff, &options).unwrap();
    assert_eq!(a.clusters.len(), drawn.fragments.len());
    // T = 0.5 lies half way between two levels at both depths, so no pixel
    // changes side: the clusters are identical, pixels and moments.
    let without_area = |c: &Cluster| Cluster {
        area_px: 0.0,
        ..c.clone()
    };
    assert!(
        a.clusters
            .iter()
            .zip(&b.clusters)
            .all(|(x, y)| without_area(x) == without_area(y)),
        "identical clusters, moments and all"
    );
    // The coverage areas differ by the 8-bit round-off: |dY|, |db|, |df| are
    // at most q = 0.5/255, so a pixel's φ = (Y - b)/(f - b) moves by at most
    // 4 q/(f - b) (first order), and only edge and ring pixels have a φ of
    // their grey (interior ones count 1 at both depths). A convex fragment
    // in a box of W x H pixels has at most 2 (W + H + 2) edge pixels and as
    // many in its ring: |dA| <= 4 q/(f - b) x 4 (W + H + 2), with
    // f - b >= foreground - background - 2 noise. The largest |dA| over its
    // bound is printed.
    let q = 0.5 / 255.0;
    let o = SyntheticOptions::default();
    let contrast = f64::from(o.foreground - o.background - 2.0 * o.noise);
    assert!((a.background - b.background).abs() <= q + 1e-6);
    let (mut largest, mut largest_px): (f64, f64) = (0.0, 0.0);
    for (x, y) in a.clusters.iter().zip(&b.clusters) {
        let difference = (x.area_px - y.area_px).abs();
        let (width, height) = (x.x_range.1 - x.x_range.0 + 1, x.y_range.1 - x.y_range.0 + 1);
        let bound = 4.0 * q / contrast * 4.0 * (width + height + 2) as f64;
        assert!(
            difference <= bound,
            "{} px^2 at 8 bit, {} at 16: {difference} > {bound}",
            x.area_px,
            y.area_px
        );
        largest = largest.max(difference / bound);
        largest_px = largest_px.max(difference);
    }
    eprintln!("8 vs 16 bit: largest |dA| {largest_px:.4} px^2, largest |dA| / bound {largest:.3}");
}

#[test]
fn bad_images_are_refused_with_a_message_naming_the_file() {
    let dir = scratch("scan-bad");
    let options = ScanOptions::default();
    let error = |path: &Path| -> String {
        let e = scan_image(path, &options).expect_err("a bad image");
        let text = e.to_string();
        assert!(
            text.contains(&path.display().to_string()),
            "names the file: {text}"
        );
        text
    };

    let missing = dir.join("missing.png");
    assert!(error(&missing).contains("cannot read the image"));

    let empty = dir.join("empty.tif");
    std::fs::write(&empty, b"").unwrap();
    assert!(error(&empty).contains("empty file"));

    let text = dir.join("notes.png");
    std::fs::write(&text, "these are not pixels\n").unwrap();
    let e = error(&text);
    assert!(
        e.contains("not a PNG or TIFF image") && e.contains("decoded as PNG"),
        "{e}"
    );

    let unknown = dir.join("data.bin");
    std::fs::write(&unknown, [7u8; 64]).unwrap();
    assert!(error(&unknown).contains("no PNG or TIFF signature"));

    let jpeg = dir.join("photo.png");
    std::fs::write(
        &jpeg,
        [0xFF, 0xD8, 0xFF, 0xE0, 0, 0x10, b'J', b'F', b'I', b'F', 0],
    )
    .unwrap();
    assert!(error(&jpeg).contains("JPEG images are not read"));

    let black = dir.join("black.png");
    save_grey_image(&GreyImage::filled(64, 48, 0.0), &black, BitDepth::Eight).unwrap();
    let e = error(&black);
    assert!(e.contains("no fragments"), "{e}");
    assert!(matches!(
        scan_image(&black, &options),
        Err(ScanError::NoFragments { .. })
    ));

    let white = dir.join("white.tif");
    save_grey_image(&GreyImage::filled(64, 48, 1.0), &white, BitDepth::Sixteen).unwrap();
    assert!(error(&white).contains("the background is not dark"));

    // an inverted picture (dark fragments on white) is refused the same way
    let mut inverted = dark(64, 48, 10);
    for v in &mut inverted.values {
        *v = 1.0 - *v;
    }
    let e = scan_picture(Path::new("inverted.png"), &inverted, &options).unwrap_err();
    assert!(matches!(e, ScanError::BackgroundNotDark { .. }), "{e}");

    let bad_threshold = ScanOptions {
        threshold: 1.5,
        ..options
    };
    let e = scan_image(&black, &bad_threshold).unwrap_err().to_string();
    assert!(e.contains("threshold 1.5 is not allowed"), "{e}");
}

#[test]
fn synthetic_picture_is_recovered_and_its_exponent_fitted() {
    let dir = scratch("scan-synthetic");
    let tau = 1.8;
    let drawn = synthetic_fragments_image(&SyntheticOptions {
        seed: 11,
        width: 500,
        height: 500,
        fragments: 250,
        mass_exponent: tau,
        max_area: 3000.0,
        ..SyntheticOptions::default()
    })
    .unwrap();
    assert_eq!(drawn.not_placed, 0);
    let path = dir.join("synthetic.png");
    save_grey_image(&drawn.image, &path, BitDepth::Eight).unwrap();
    let options = ScanOptions::default();
    let scanned = scan_image(&path, &options).unwrap();

    // every fragment found whole, at its centre, with its area: within 1 %
    // from 314 px^2 (a disc of r = 10 px), and for the smallest (20 px^2,
    // no interior to speak of, the noise of +-0.05 on every edge pixel)
    // within 0.3 sqrt(A) px^2, 7 % at 20 px^2
    assert_eq!(scanned.clusters.len(), drawn.fragments.len());
    let mut worst_small: f64 = 0.0;
    let mut worst_large: f64 = 0.0;
    for f in &drawn.fragments {
        let c = scanned
            .clusters
            .iter()
            .find(|c| (c.centroid.0 - f.centre_x_px).hypot(c.centroid.1 - f.centre_y_px) < 0.5)
            .unwrap_or_else(|| panic!("fragment {}: no cluster at its centre", f.fragment));
        let (error, area) = (c.area_px - f.covered_px, f.covered_px);
        if area >= PI * 100.0 {
            assert!(
                error.abs() < 0.01 * area,
                "fragment {}: {error:+} px^2 of {area}",
                f.fragment
            );
            worst_large = worst_large.max(error.abs() / area);
        } else {
            assert!(
                error.abs() < 0.3 * area.sqrt(),
                "fragment {}: {error:+} px^2 of {area}",
                f.fragment
            );
            worst_small = worst_small.max(error.abs() / area);
        }
        if area < 400.0 {
            continue;
        }
        let shape = shape_parameter(&c.second_moment);
        assert!(
            (shape / f.axis_ratio - 1.0).abs() < 0.03,
            "fragment {}: {shape} for a/b = {}",
            f.fragment,
            f.axis_ratio
        );
    }

    eprintln!("synthetic: worst area error {worst_large:.4} from 314 px^2, {worst_small:.4} below");

    let analysis = analyze_scans(std::slice::from_ref(&scanned), &options).unwrap();
    assert_eq!(analysis.fragments.len(), drawn.fragments.len());
    let e = &analysis.exponent;
    assert!(e.determined, "{e:?}");
    // the scan loses next to nothing: the fit is that of the true drawn
    // areas to a tenth of its error
    let true_masses: Vec<f64> = drawn
        .fragments
        .iter()
        .map(|f| f.covered_px.powf(1.5))
        .collect();
    let direct = mass_exponent(&true_masses, &options.exponent).unwrap();
    assert!(
        (e.tau - direct.alpha).abs() < 0.1 * e.tau_err,
        "tau = {} scanned, {} of the drawn areas, error {}",
        e.tau,
        direct.alpha,
        e.tau_err
    );
    assert!(e.ci_low < e.tau && e.tau < e.ci_high);
    // and it finds the generator's exponent (a seeded draw; 3 standard errors)
    let sigma = e.bootstrap_std.max(e.tau_err);
    assert!(
        (e.tau - tau).abs() < 3.0 * sigma,
        "tau = {} ± {sigma}",
        e.tau
    );
    // the binned density is normalised and F(m) starts at 1
    let total: f64 = analysis
        .bins
        .iter()
        .map(|b| b.density * (b.mass_hi - b.mass_lo))
        .sum();
    assert!((total - 1.0).abs() < 1e-9);
    assert_eq!(analysis.bins[0].cumulative, 1.0);

    let figure = plot_scan(&analysis);
    assert!(
        figure.panels[0].title.contains("tau = "),
        "{}",
        figure.panels[0].title
    );
    assert!(!figure.panels[0].title.contains(NOT_DETERMINED));
    let [png, svg] = shatter_analysis::save(&figure, &dir.join("mass_distribution")).unwrap();
    assert!(png.exists() && svg.exists());
}

#[test]
fn too_few_fragments_leave_the_exponent_not_determined() {
    let dir = scratch("scan-few");
    let mut image = dark(200, 100, 12);
    for (k, r) in [8.0, 12.0, 16.0].iter().enumerate() {
        draw(&mut image, (30.0 + 60.0 * k as f64, 50.0), (*r, *r), 0.0);
    }
    let scanned = scan_picture(Path::new("three.png"), &image, &ScanOptions::default()).unwrap();
    let analysis = analyze_scans(&[scanned], &ScanOptions::default()).unwrap();
    assert_eq!(analysis.fragments.len(), 3);
    let e = &analysis.exponent;
    assert!(!e.determined && e.tau.is_nan());
    assert!(e.note.starts_with("not determined"), "{}", e.note);
    assert!(analysis.fit.is_none());
    let figure = plot_scan(&analysis);
    assert!(figure.panels[0].title.contains(NOT_DETERMINED));
    let [png, svg] = shatter_analysis::save(&figure, &dir.join("few")).unwrap();
    assert!(png.exists() && svg.exists());
}
