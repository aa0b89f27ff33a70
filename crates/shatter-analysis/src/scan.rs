//! docs/experiments.md C4: the scanner analysis of photographed or scanned
//! fragments — light fragments on a dark background, PNG or TIFF, 8 or 16 bit,
//! grey or RGB — labelled as clusters of pixels, measured, and their mass
//! distribution fitted with the statistics of the simulations.
//!
//! # Method
//!
//! 1. **Luminance** Y ∈ [0, 1], a fraction of full scale: a grey pixel v gives
//!    Y = v/(2^bits − 1); a colour pixel Y = 0.2126 R + 0.7152 G + 0.0722 B
//!    (ITU-R BT.709 weights, applied to the stored, gamma-encoded values, each
//!    as a fraction of full scale); alpha is ignored. 8-bit samples are
//!    widened to 16 bit (v·257) first, so that one picture stored at either
//!    depth gives the same Y up to its quantisation ([`load_grey_image`]).
//! 2. **Threshold.** A pixel is *foreground* (part of a fragment) when Y > T,
//!    with T ∈ (0, 1) a fraction of full scale (default 0.5): the same T
//!    means the same grey level at every bit depth.
//! 3. **Clusters** ([`label_clusters`]): maximal sets of foreground pixels
//!    connected through their 8 neighbours (edges *and* corners). Fragments
//!    that touch, even at one corner, are one cluster: lay them apart on the
//!    scanner. Clusters of fewer than `min_pixels` pixels are dropped as noise
//!    (dust, sensor noise).
//! 4. **Measures** ([`measure`]). Pixel (i, j), column i and row j (y grows
//!    downwards, as in the image), is the unit square centred at (i, j); s is
//!    the scale in mm per pixel. For a cluster of N pixels:
//!    - projected area w = A s² (mm²), A the *coverage area* (px², default,
//!      [`AreaMethod::Coverage`]) or the pixel count N ([`AreaMethod::Pixels`]).
//!      The count is off by the pixels the edge cuts — the lattice error of
//!      the Gauss circle problem: a disc of radius 12 px centred on a pixel
//!      has 441 pixels for π r² = 452.4, 2.5 % less. The coverage area reads
//!      the fraction of each edge pixel that the fragment covers from its grey
//!      level, as the anti-aliased edge of a photograph or scan records it
//!      ([`pixel_coverage`]): a pixel that sees a fraction φ of fragment and
//!      1 − φ of background has Y = b + φ (f − b), so
//!      φ = clamp((Y − b)/(f − b), 0, 1), and
//!      A = N_int + Σ_edge φ + Σ_ring φ, with
//!      - *interior* pixels, the N_int of the cluster whose 8 neighbours are all
//!        in it, counted whole: their grey level is fragment plus noise, and
//!        clamping that noise at 1 would bias A low;
//!      - *edge* pixels, the cluster's other pixels;
//!      - the *ring*, the pixels below T that are 8-neighbours of the
//!        cluster: the rest of its edge, covered less than T. A ring pixel
//!        next to k kept clusters gives each 1/k of its φ (for that
//!        cluster's f): its grey level adds up their parts, and no area is
//!        counted twice or lost;
//!      - b, the *background level* of the picture: the median of its pixels
//!        below T that are in no ring (robust to dust and to the fragments'
//!        edges; if there are none, of all pixels below T; 0 in a picture
//!        with none);
//!      - f, the cluster's *foreground level*: the median of its interior
//!        pixels, or its brightest pixel when it has no interior.
//!
//!      Y is taken as linear in the light; the one-pixel ring holds the whole
//!      edge when T lies about half way between b and f. Fragments clipped
//!      at full scale read their edges too bright (f is the clipped level):
//!      with noise of 0.1 of full scale, areas ~0.75 % large at r = 10 px.
//!    - mass m = w^(3/2) ([`mass_from_area`]): fragments alike in shape have a
//!      thickness ∝ √w, so the true mass is ρ c w^(3/2), with ρ c (density ×
//!      shape factor) unknown and left out — m is in units of that factor
//!      (mm³ × ρ c). A power law p(m) ∝ m^(−τ) of these masses is one of the
//!      areas, p(w) ∝ w^(−(3τ − 1)/2);
//!    - centroid (x̄, ȳ), the mean of the pixel centres (px);
//!    - shape parameter √(λ₁/λ₂) ([`shape_parameter`]), λ₁ ≥ λ₂ the
//!      eigenvalues of the second-moment (covariance) tensor of the cluster's
//!      area, C = ⟨(r − r̄)(r − r̄)ᵀ⟩ over the pixel centres + I/12 (each unit
//!      square's own second moment, so that one pixel has C = I/12 and shape
//!      1): λ₁,₂ = (C_xx + C_yy)/2 ± √(((C_xx − C_yy)/2)² + C_xy²). A filled
//!      ellipse of semi-axes a ≥ b has λ₁ = a²/4 and λ₂ = b²/4, so its shape
//!      parameter is a/b, whatever its orientation; 1 for a disc or a square.
//! 5. **Mass distribution** ([`analyze_scans`]) of all fragments of all images
//!    pooled: the density p(m), log-binned (`bins_per_decade`) and normalised
//!    as in docs/experiments.md "Statistics conventions", and the cumulative
//!    F(m) = fraction of the fragments with mass ≥ m (the complementary
//!    distribution, 1 at the smallest mass). The exponent τ of
//!    p(m) ∝ m^(−τ), m ≥ m_min, is the continuous CSN maximum-likelihood
//!    estimate τ̂ = 1 + n / Σ ln(m_i/m_min) (Clauset, Shalizi & Newman, SIAM
//!    Rev. 51, 661 (2009), eq. 3.1), m_min by the smallest Kolmogorov–Smirnov
//!    distance, with a bootstrap percentile interval that reselects m_min on
//!    every resample — the estimator of the simulations' exponents
//!    ([`crate::fbm::ExponentOptions`], [`crate::bend::CONTINUOUS_MLE`]). Above
//!    m_min, F(m) = (n/N)(m/m_min)^(1−τ). With fewer than
//!    [`MIN_FRAGMENTS_FOR_FIT`] fragments τ is *not determined*.
//! 6. **Input checks** ([`scan_picture`]): a picture with more than
//!    [`MAX_FOREGROUND_FRACTION`] of its pixels above T has no dark background
//!    (all white, or inverted: dark fragments on a light ground); a picture
//!    without a cluster of `min_pixels` has no fragments (all black, or T too
//!    high). Both are errors naming the file.
//!
//! [`synthetic_fragments_image`] draws test pictures of separate discs and
//! ellipses whose masses follow a known power law (`shatter scan --synthetic`),
//! anti-aliased ([`fill_ellipse_antialiased`]) as a camera records an edge.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use image::{DynamicImage, ImageBuffer, ImageFormat, Luma};
use serde::Serialize;
use shatter_stats::histogram::log_binned_density;
use shatter_stats::powerlaw::{
    BootstrapOptions, CiMethod, PowerLawFit, PowerLawOptions, XMin, bootstrap_continuous,
    sample_continuous,
};
use shatter_stats::rng::{replica_stream, uniform_open0};
use thiserror::Error;

use crate::bend::{CONTINUOUS_MLE, is_determined};
use crate::error::AnalysisError;
use crate::fbm::ExponentOptions;
use crate::plot::{Figure, Legend, NOT_DETERMINED, Panel, Series, fit_label, short_number};

/// A picture whose background is mostly light is refused: fragments are light
/// on a dark ground that covers more than this fraction of the pixels.
pub const MAX_FOREGROUND_FRACTION: f64 = 0.5;

/// Fewest fragments for which the mass exponent is fitted: the CSN scan needs a
/// tail of at least 10 fragments and at most half of them.
pub const MIN_FRAGMENTS_FOR_FIT: usize = 20;

/// Why an image could not be scanned, or a parameter is refused: always bad
/// input (`shatter scan` exits 2), naming the file or the parameter.
#[derive(Debug, Error)]
pub enum ScanError {
    /// The file could not be opened or read (missing, a permission).
    #[error("{}: cannot read the image: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The file has no bytes.
    #[error("{}: empty file (0 bytes), not an image", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file is not a PNG or TIFF image that can be decoded.
    #[error("{}: not a PNG or TIFF image: {reason}", path.display())]
    NotAnImage {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// Too many pixels are above the threshold (all white, or inverted).
    #[error(
        "{}: the background is not dark: {:.1} % of the pixels are above the threshold {threshold} \
         (at most {:.0} % may be; expected light fragments on a dark background — invert a picture \
         of dark fragments, or raise --threshold)",
        path.display(), 100.0 * fraction, 100.0 * MAX_FOREGROUND_FRACTION
    )]
    BackgroundNotDark {
        /// The file.
        path: PathBuf,
        /// The threshold T (fraction of full scale).
        threshold: f64,
        /// The fraction of pixels above it.
        fraction: f64,
    },
    /// No cluster of `min_pixels` pixels above the threshold.
    #[error(
        "{}: no fragments: no cluster of at least {min_pixels} pixels above the threshold \
         {threshold} ({dropped} smaller cluster(s) dropped as noise; the brightest pixel is {} of \
         full scale)",
        path.display(), short_number(*brightest)
    )]
    NoFragments {
        /// The file.
        path: PathBuf,
        /// The threshold T (fraction of full scale).
        threshold: f64,
        /// The smallest cluster kept.
        min_pixels: u64,
        /// Clusters below `min_pixels`.
        dropped: usize,
        /// The largest luminance of the picture.
        brightest: f64,
    },
    /// A parameter out of its range.
    #[error("{name} {value} is not allowed: {allowed}")]
    BadParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
}

// ---------------------------------------------------------------- images

/// A luminance picture, every value a fraction of full scale in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct GreyImage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Row by row: pixel (x, y) is `values[y * width + x]`.
    pub values: Vec<f32>,
}

impl GreyImage {
    /// A picture of one grey level.
    pub fn filled(width: usize, height: usize, value: f32) -> GreyImage {
        GreyImage {
            width,
            height,
            values: vec![value; width * height],
        }
    }

    /// The value of pixel (x, y).
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> f32 {
        self.values[y * self.width + x]
    }

    /// Sets pixel (x, y).
    #[inline]
    pub fn set(&mut self, x: usize, y: usize, value: f32) {
        self.values[y * self.width + x] = value;
    }

    /// The largest value (0 for an empty picture).
    pub fn brightest(&self) -> f32 {
        self.values.iter().copied().fold(0.0, f32::max)
    }

    /// The luminance of a decoded image (module docs, step 1): grey samples
    /// as they are, colour ones weighted by BT.709, both through 16 bit.
    pub fn from_dynamic(image: &DynamicImage) -> GreyImage {
        let (width, height) = (image.width() as usize, image.height() as usize);
        const FULL: f64 = u16::MAX as f64;
        let values = if image.color().has_color() {
            image
                .to_rgb16()
                .pixels()
                .map(|p| {
                    let [r, g, b] = p.0.map(f64::from);
                    ((0.2126 * r + 0.7152 * g + 0.0722 * b) / FULL) as f32
                })
                .collect()
        } else {
            image
                .to_luma16()
                .pixels()
                .map(|p| (f64::from(p.0[0]) / FULL) as f32)
                .collect()
        };
        GreyImage {
            width,
            height,
            values,
        }
    }
}

fn format_name(format: ImageFormat) -> &'static str {
    match format {
        ImageFormat::Png => "PNG",
        ImageFormat::Tiff => "TIFF",
        ImageFormat::Jpeg => "JPEG",
        ImageFormat::Gif => "GIF",
        ImageFormat::WebP => "WebP",
        ImageFormat::Bmp => "BMP",
        _ => "this format's",
    }
}

/// Reads a PNG or TIFF (8 or 16 bit, grey or colour) as its luminance
/// (module docs, step 1). The format comes from the file's signature, else
/// its extension. Errors name the file: missing or unreadable, empty, another
/// format, not decodable, no pixels.
pub fn load_grey_image(path: &Path) -> Result<GreyImage, ScanError> {
    let io = |source| ScanError::Io {
        path: path.to_path_buf(),
        source,
    };
    let not_an_image = |reason: String| ScanError::NotAnImage {
        path: path.to_path_buf(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(not_an_image("it is a directory".into()));
    }
    if meta.len() == 0 {
        return Err(ScanError::Empty {
            path: path.to_path_buf(),
        });
    }
    let reader = image::io::Reader::open(path)
        .map_err(io)?
        .with_guessed_format()
        .map_err(io)?;
    let format = match reader.format() {
        Some(f @ (ImageFormat::Png | ImageFormat::Tiff)) => f,
        Some(other) => {
            return Err(not_an_image(format!(
                "{} images are not read: convert it to PNG or TIFF",
                format_name(other)
            )));
        }
        None => {
            return Err(not_an_image(
                "its contents have no PNG or TIFF signature and its name no .png, .tif or .tiff \
                 extension"
                    .into(),
            ));
        }
    };
    let decoded = reader.decode().map_err(|e| {
        not_an_image(format!(
            "it cannot be decoded as {}: {e}",
            format_name(format)
        ))
    })?;
    if decoded.width() == 0 || decoded.height() == 0 {
        return Err(not_an_image("it has no pixels".into()));
    }
    Ok(GreyImage::from_dynamic(&decoded))
}

/// Sample depth of a written picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BitDepth {
    /// 8 bit: round(255 Y).
    Eight,
    /// 16 bit: round(65535 Y).
    Sixteen,
}

/// Writes `image` as a grey PNG (`.png`) or TIFF (`.tif`, `.tiff`) of `depth`,
/// atomically (values clamped to [0, 1]).
pub fn save_grey_image(
    image: &GreyImage,
    path: &Path,
    depth: BitDepth,
) -> Result<(), AnalysisError> {
    let format_error = |reason: String| AnalysisError::Format {
        path: path.to_path_buf(),
        reason,
    };
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let format = match extension.as_deref() {
        Some("png") => ImageFormat::Png,
        Some("tif" | "tiff") => ImageFormat::Tiff,
        _ => {
            return Err(format_error(
                "expected a name ending in .png, .tif or .tiff".into(),
            ));
        }
    };
    let (w, h) = (image.width as u32, image.height as u32);
    let quantise = |v: f32, full: f64| (f64::from(v).clamp(0.0, 1.0) * full).round();
    let dynamic = match depth {
        BitDepth::Eight => {
            let data = image.values.iter().map(|&v| quantise(v, 255.0) as u8);
            ImageBuffer::<Luma<u8>, Vec<u8>>::from_raw(w, h, data.collect())
                .map(DynamicImage::ImageLuma8)
        }
        BitDepth::Sixteen => {
            let data = image.values.iter().map(|&v| quantise(v, 65535.0) as u16);
            ImageBuffer::<Luma<u16>, Vec<u16>>::from_raw(w, h, data.collect())
                .map(DynamicImage::ImageLuma16)
        }
    }
    .ok_or_else(|| format_error("the picture's size does not match its values".into()))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    dynamic
        .write_to(&mut bytes, format)
        .map_err(|e| format_error(e.to_string()))?;
    shatter_io::rundir::write_atomic(path, bytes.get_ref()).map_err(|e| AnalysisError::io(path, e))
}

// ---------------------------------------------------------------- clusters

/// Second moments of a cluster's area about its centroid (px²), the unit
/// squares' own 1/12 included (module docs, step 4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SecondMoment {
    /// C_xx = ⟨(x − x̄)²⟩ + 1/12.
    pub xx: f64,
    /// C_yy = ⟨(y − ȳ)²⟩ + 1/12.
    pub yy: f64,
    /// C_xy = ⟨(x − x̄)(y − ȳ)⟩.
    pub xy: f64,
}

/// The eigenvalues λ₁ ≥ λ₂ of the second-moment tensor.
///
/// # Model
/// λ₁,₂ = (C_xx + C_yy)/2 ± √(((C_xx − C_yy)/2)² + C_xy²) (px²).
#[inline]
pub fn principal_moments(c: &SecondMoment) -> (f64, f64) {
    let mean = 0.5 * (c.xx + c.yy);
    let half_diff = (0.5 * (c.xx - c.yy)).hypot(c.xy);
    (mean + half_diff, mean - half_diff)
}

/// The shape parameter √(λ₁/λ₂) ≥ 1 of [`principal_moments`].
///
/// # Model
/// For a filled ellipse of semi-axes a ≥ b, C has eigenvalues a²/4 and b²/4,
/// so the shape parameter is a/b at any orientation; 1 for a disc, a square
/// or a single pixel (C = I/12). +inf for a degenerate tensor (λ₂ ≤ 0, which
/// the 1/12 term excludes for pixel clusters).
#[inline]
pub fn shape_parameter(c: &SecondMoment) -> f64 {
    let (major, minor) = principal_moments(c);
    if minor > 0.0 {
        (major / minor).sqrt()
    } else {
        f64::INFINITY
    }
}

/// One 8-connected cluster of foreground pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Pixels N.
    pub pixels: u64,
    /// Coverage area A = N_int + Σ_edge φ + Σ_ring φ (px²; module docs,
    /// step 4).
    pub area_px: f64,
    /// Mean of the pixel centres (x̄, ȳ) (px; x to the right, y down).
    pub centroid: (f64, f64),
    /// Second moments about the centroid (px²).
    pub second_moment: SecondMoment,
    /// Smallest and largest column.
    pub x_range: (usize, usize),
    /// Smallest and largest row.
    pub y_range: (usize, usize),
}

impl Cluster {
    /// Whether the cluster reaches the edge of a `width` × `height` picture
    /// (the fragment may be cut by it, its area too small).
    pub fn touches_border(&self, width: usize, height: usize) -> bool {
        self.x_range.0 == 0
            || self.y_range.0 == 0
            || self.x_range.1 + 1 >= width
            || self.y_range.1 + 1 >= height
    }
}

/// Exact integer sums of a cluster's pixel offsets from its first pixel.
#[derive(Default)]
struct Sums {
    n: i128,
    x: i128,
    y: i128,
    xx: i128,
    yy: i128,
    xy: i128,
}

impl Sums {
    fn add(&mut self, dx: i128, dy: i128) {
        self.n += 1;
        self.x += dx;
        self.y += dy;
        self.xx += dx * dx;
        self.yy += dy * dy;
        self.xy += dx * dy;
    }

    /// Centroid offset and second moments: n Σxx − (Σx)² is exact, so the
    /// central moments lose nothing to cancellation.
    fn moments(&self) -> ((f64, f64), SecondMoment) {
        let n = self.n as f64;
        let n2 = n * n;
        let central = |sab: i128, sa: i128, sb: i128| (self.n * sab - sa * sb) as f64 / n2;
        (
            (self.x as f64 / n, self.y as f64 / n),
            SecondMoment {
                xx: central(self.xx, self.x, self.x) + 1.0 / 12.0,
                yy: central(self.yy, self.y, self.y) + 1.0 / 12.0,
                xy: central(self.xy, self.x, self.y),
            },
        )
    }
}

/// The clusters of a picture and the label of every pixel: k + 1 for a pixel
/// of `clusters[k]`, 0 for one in none.
struct Labelling {
    clusters: Vec<Cluster>,
    labels: Vec<u32>,
}

/// Every 8-connected cluster of pixels with Y > `threshold`, in the raster
/// order of their first pixel (top to bottom, left to right), small ones
/// included; their coverage areas not yet measured (0).
fn all_clusters(image: &GreyImage, threshold: f64) -> Labelling {
    let (w, h) = (image.width, image.height);
    let foreground = |k: usize| f64::from(image.values[k]) > threshold;
    let mut labels = vec![0u32; w * h];
    let mut stack = Vec::new();
    let mut clusters = Vec::new();
    for seed in 0..w * h {
        if labels[seed] != 0 || !foreground(seed) {
            continue;
        }
        let label = u32::try_from(clusters.len() + 1).expect("fewer than 2^32 clusters");
        let (sx, sy) = (seed % w, seed / w);
        let mut sums = Sums::default();
        let (mut x_range, mut y_range) = ((sx, sx), (sy, sy));
        labels[seed] = label;
        stack.push(seed);
        while let Some(k) = stack.pop() {
            let (x, y) = (k % w, k / w);
            sums.add(x as i128 - sx as i128, y as i128 - sy as i128);
            x_range = (x_range.0.min(x), x_range.1.max(x));
            y_range = (y_range.0.min(y), y_range.1.max(y));
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                    let j = ny * w + nx;
                    if labels[j] == 0 && foreground(j) {
                        labels[j] = label;
                        stack.push(j);
                    }
                }
            }
        }
        let ((dx, dy), second_moment) = sums.moments();
        clusters.push(Cluster {
            pixels: sums.n as u64,
            area_px: 0.0,
            centroid: (sx as f64 + dx, sy as f64 + dy),
            second_moment,
            x_range,
            y_range,
        });
    }
    Labelling { clusters, labels }
}

impl Labelling {
    /// Drops the clusters of fewer than `min_pixels` pixels (their pixels
    /// get label 0) and numbers the others anew; returns how many it dropped.
    fn keep_at_least(&mut self, min_pixels: u64) -> usize {
        let mut renumber = vec![0u32; self.clusters.len() + 1];
        let mut kept = 0u32;
        for (k, c) in self.clusters.iter().enumerate() {
            if c.pixels >= min_pixels {
                kept += 1;
                renumber[k + 1] = kept;
            }
        }
        for label in &mut self.labels {
            *label = renumber[*label as usize];
        }
        let before = self.clusters.len();
        self.clusters.retain(|c| c.pixels >= min_pixels);
        before - self.clusters.len()
    }
}

/// The median of `values` (NaN for none); reorders them.
fn median(values: &mut [f32]) -> f64 {
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    let (_, &mut upper, _) = values.select_nth_unstable_by(n / 2, f32::total_cmp);
    if n % 2 == 1 {
        return f64::from(upper);
    }
    let lower = values[..n / 2]
        .iter()
        .copied()
        .fold(f32::NEG_INFINITY, f32::max);
    0.5 * (f64::from(lower) + f64::from(upper))
}

/// The fraction of a pixel's square that a fragment covers, from its
/// luminance (module docs, step 4).
///
/// # Model
/// φ = clamp((Y − b)/(f − b), 0, 1), b the background level and f > b the
/// fragment's: a pixel that sees a fraction φ of fragment and 1 − φ of
/// background has Y = b + φ (f − b) for a sensor linear in the light, or an
/// anti-aliased drawing ([`fill_ellipse_antialiased`]).
#[inline]
pub fn pixel_coverage(luminance: f64, background: f64, foreground: f64) -> f64 {
    ((luminance - background) / (foreground - background)).clamp(0.0, 1.0)
}

/// Measures the coverage area of every kept cluster of `labelling` (module
/// docs, step 4) and returns the background level b of the picture.
fn measure_coverage(image: &GreyImage, threshold: f64, labelling: &mut Labelling) -> f64 {
    let (w, h) = (image.width, image.height);
    let labels = &labelling.labels;
    let n = labelling.clusters.len();
    let mut background: Vec<f32> = Vec::new();
    let mut interior: Vec<Vec<f32>> = vec![Vec::new(); n];
    let mut brightest = vec![f32::NEG_INFINITY; n];
    // pixels of a cluster not interior, and ring pixels with the distinct
    // clusters they touch: their φ needs b and f, known at the end
    let mut edge: Vec<(usize, u32)> = Vec::new();
    let mut ring: Vec<(usize, [u32; 8], usize)> = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let k = y * w + x;
            let label = labels[k];
            let mut touched = [0u32; 8];
            let mut n_touched = 0;
            let mut all_alike = x > 0 && y > 0 && x + 1 < w && y + 1 < h;
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                    let other = labels[ny * w + nx];
                    if (nx, ny) == (x, y) {
                        continue;
                    }
                    all_alike &= other == label;
                    if other != 0 && !touched[..n_touched].contains(&other) {
                        touched[n_touched] = other;
                        n_touched += 1;
                    }
                }
            }
            let v = image.values[k];
            if label != 0 {
                let c = label as usize - 1;
                brightest[c] = brightest[c].max(v);
                if all_alike {
                    interior[c].push(v);
                } else {
                    edge.push((k, label));
                }
            } else if n_touched > 0 {
                ring.push((k, touched, n_touched));
            } else if f64::from(v) <= threshold {
                background.push(v);
            }
        }
    }
    if background.is_empty() {
        background = ring.iter().map(|&(k, _, _)| image.values[k]).collect();
    }
    let b = if background.is_empty() {
        0.0
    } else {
        median(&mut background)
    };
    let foreground: Vec<f64> = interior
        .iter_mut()
        .zip(&brightest)
        .map(|(pixels, &top)| {
            if pixels.is_empty() {
                f64::from(top)
            } else {
                median(pixels)
            }
        })
        .collect();
    let mut area: Vec<f64> = interior.iter().map(|pixels| pixels.len() as f64).collect();
    let phi = |k: usize, label: u32| {
        pixel_coverage(
            f64::from(image.values[k]),
            b,
            foreground[label as usize - 1],
        )
    };
    for &(k, label) in &edge {
        area[label as usize - 1] += phi(k, label);
    }
    for &(k, touched, n_touched) in &ring {
        for &label in &touched[..n_touched] {
            area[label as usize - 1] += phi(k, label) / n_touched as f64;
        }
    }
    for (cluster, a) in labelling.clusters.iter_mut().zip(area) {
        cluster.area_px = a;
    }
    b
}

/// The fragments of a picture: the 8-connected clusters of pixels with
/// Y > `threshold` (a fraction of full scale) of at least `min_pixels`
/// pixels, in the raster order of their first pixel, with their coverage
/// areas (module docs, steps 2–4). Touching shapes, even at a corner, are one
/// cluster.
pub fn label_clusters(image: &GreyImage, threshold: f64, min_pixels: u64) -> Vec<Cluster> {
    let mut labelling = all_clusters(image, threshold);
    labelling.keep_at_least(min_pixels);
    measure_coverage(image, threshold, &mut labelling);
    labelling.clusters
}

/// The fraction of the pixels with Y > `threshold`.
pub fn foreground_fraction(image: &GreyImage, threshold: f64) -> f64 {
    if image.values.is_empty() {
        return 0.0;
    }
    let above = image
        .values
        .iter()
        .filter(|&&v| f64::from(v) > threshold)
        .count();
    above as f64 / image.values.len() as f64
}

/// The mass of a fragment of projected area `area_mm2` (module docs, step 4).
///
/// # Model
/// m = w^(3/2), in mm³ × the unknown density × shape factor ρ c.
#[inline]
pub fn mass_from_area(area_mm2: f64) -> f64 {
    area_mm2 * area_mm2.sqrt()
}

/// Which area a scan reports as w (module docs, step 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AreaMethod {
    /// The coverage area A from the grey levels of the edge: sub-pixel.
    #[default]
    Coverage,
    /// The pixel count N: off by the lattice error of the edge.
    Pixels,
}

impl AreaMethod {
    /// Its name in summary.json and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            AreaMethod::Coverage => "coverage",
            AreaMethod::Pixels => "pixels",
        }
    }

    /// What w is, in words (summary.json).
    pub fn definition(self) -> &'static str {
        match self {
            AreaMethod::Coverage => {
                "area_mm2 = area_px x mm_per_pixel^2, area_px = interior pixels + the covered \
                 fractions clamp((Y - b)/(f - b), 0, 1) of the cluster's other pixels and of its \
                 one-pixel ring below the threshold (shared equally by the clusters a ring pixel \
                 touches); b = median of the background pixels, f = median of the cluster's \
                 interior pixels"
            }
            AreaMethod::Pixels => "area_mm2 = pixels x mm_per_pixel^2",
        }
    }
}

/// What is measured of one fragment (module docs, step 4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FragmentMeasure {
    /// Pixels N.
    pub pixels: u64,
    /// Coverage area A (px²), whichever area w is.
    pub area_px: f64,
    /// Projected area w = A s² or N s² (mm²).
    pub area_mm2: f64,
    /// m = w^(3/2) (mm³ × the unknown ρ c).
    pub mass: f64,
    /// Centroid x̄ (px).
    pub centroid_x_px: f64,
    /// Centroid ȳ (px, downwards).
    pub centroid_y_px: f64,
    /// √(λ₁/λ₂) of the second-moment tensor (a/b of an ellipse).
    pub shape: f64,
}

/// The measures of a cluster at `mm_per_pixel` (s), its area w by `area`.
pub fn measure(cluster: &Cluster, mm_per_pixel: f64, area: AreaMethod) -> FragmentMeasure {
    let area_in_px = match area {
        AreaMethod::Coverage => cluster.area_px,
        AreaMethod::Pixels => cluster.pixels as f64,
    };
    let area_mm2 = area_in_px * mm_per_pixel * mm_per_pixel;
    FragmentMeasure {
        pixels: cluster.pixels,
        area_px: cluster.area_px,
        area_mm2,
        mass: mass_from_area(area_mm2),
        centroid_x_px: cluster.centroid.0,
        centroid_y_px: cluster.centroid.1,
        shape: shape_parameter(&cluster.second_moment),
    }
}

// ---------------------------------------------------------------- scans

/// Settings of the scanner analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanOptions {
    /// T: foreground is Y > T, a fraction of full scale in (0, 1).
    pub threshold: f64,
    /// s: the scale, mm per pixel (> 0).
    pub mm_per_pixel: f64,
    /// Clusters with fewer pixels are noise (≥ 1).
    pub min_pixels: u64,
    /// The area w: coverage (default) or pixel count.
    pub area: AreaMethod,
    /// Logarithmic bins per decade of p(m).
    pub bins_per_decade: f64,
    /// The exponent fit (as the simulations').
    pub exponent: ExponentOptions,
}

impl Default for ScanOptions {
    /// T = 0.5 (half way between black and white), 1 mm per pixel (areas in
    /// px²), clusters of 4 pixels and more (a 2 × 2 square: isolated hot
    /// pixels and specks of dust are smaller), the coverage area (sub-pixel),
    /// 5 bins per decade, and the exponent settings of the simulations with a
    /// seed of its own.
    fn default() -> Self {
        ScanOptions {
            threshold: 0.5,
            mm_per_pixel: 1.0,
            min_pixels: 4,
            area: AreaMethod::Coverage,
            bins_per_decade: 5.0,
            exponent: ExponentOptions {
                bootstrap: BootstrapOptions {
                    seed: 0x5ca0_00c4,
                    ..ExponentOptions::default().bootstrap
                },
                ..ExponentOptions::default()
            },
        }
    }
}

impl ScanOptions {
    /// Refuses a threshold outside (0, 1), a scale ≤ 0, `min_pixels` 0,
    /// `bins_per_decade` ≤ 0 and fewer than 2 bootstrap replicas.
    pub fn check(&self) -> Result<(), ScanError> {
        let bad = |name, value, allowed| {
            Err(ScanError::BadParameter {
                name,
                value,
                allowed,
            })
        };
        if !(self.threshold > 0.0 && self.threshold < 1.0) {
            return bad(
                "threshold",
                self.threshold,
                "expected a fraction of full scale between 0 and 1 (exclusive)",
            );
        }
        if !(self.mm_per_pixel.is_finite() && self.mm_per_pixel > 0.0) {
            return bad("mm per pixel", self.mm_per_pixel, "expected a number > 0");
        }
        if self.min_pixels == 0 {
            return bad("min pixels", 0.0, "expected an integer >= 1");
        }
        if !(self.bins_per_decade.is_finite() && self.bins_per_decade > 0.0) {
            return bad(
                "bins per decade",
                self.bins_per_decade,
                "expected a number > 0",
            );
        }
        if self.exponent.bootstrap.replicas < 2 {
            return bad(
                "bootstrap replicas",
                self.exponent.bootstrap.replicas as f64,
                "expected an integer >= 2",
            );
        }
        Ok(())
    }
}

/// The fragments of one picture.
#[derive(Debug, Clone, PartialEq)]
pub struct ScannedImage {
    /// The file.
    pub path: PathBuf,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The clusters kept (≥ `min_pixels`), in raster order.
    pub clusters: Vec<Cluster>,
    /// Clusters dropped as noise.
    pub dropped: usize,
    /// Fraction of the pixels above the threshold.
    pub foreground_fraction: f64,
    /// The background level b of the coverage areas (module docs, step 4).
    pub background: f64,
}

/// Labels a picture read from `path` and checks it (module docs, step 6):
/// a background that is not dark, or no fragment, is an error naming `path`.
pub fn scan_picture(
    path: &Path,
    image: &GreyImage,
    options: &ScanOptions,
) -> Result<ScannedImage, ScanError> {
    options.check()?;
    let fraction = foreground_fraction(image, options.threshold);
    if fraction > MAX_FOREGROUND_FRACTION {
        return Err(ScanError::BackgroundNotDark {
            path: path.to_path_buf(),
            threshold: options.threshold,
            fraction,
        });
    }
    let mut labelling = all_clusters(image, options.threshold);
    let dropped = labelling.keep_at_least(options.min_pixels);
    if labelling.clusters.is_empty() {
        return Err(ScanError::NoFragments {
            path: path.to_path_buf(),
            threshold: options.threshold,
            min_pixels: options.min_pixels,
            dropped,
            brightest: f64::from(image.brightest()),
        });
    }
    let background = measure_coverage(image, options.threshold, &mut labelling);
    Ok(ScannedImage {
        path: path.to_path_buf(),
        width: image.width,
        height: image.height,
        clusters: labelling.clusters,
        dropped,
        foreground_fraction: fraction,
        background,
    })
}

/// [`load_grey_image`] and [`scan_picture`].
pub fn scan_image(path: &Path, options: &ScanOptions) -> Result<ScannedImage, ScanError> {
    options.check()?;
    let image = load_grey_image(path)?;
    scan_picture(path, &image, options)
}

/// One fragment: a row of `fragments.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FragmentRow {
    /// The image file it came from.
    pub image: String,
    /// Its number in that image, from 1, in raster order of its first pixel.
    pub fragment: usize,
    /// Pixels N.
    pub pixels: u64,
    /// Coverage area A (px²), whichever area w is.
    pub area_px: f64,
    /// Projected area w = A s² (`--area coverage`) or N s² (`--area pixels`)
    /// (mm²).
    pub area_mm2: f64,
    /// m = w^(3/2) (mm³ × the unknown density × shape factor).
    pub mass: f64,
    /// Centroid x̄ (px, from the left).
    pub centroid_x_px: f64,
    /// Centroid ȳ (px, from the top).
    pub centroid_y_px: f64,
    /// √(λ₁/λ₂) of the second-moment tensor (a/b of an ellipse).
    pub shape: f64,
    /// The cluster reaches the picture's edge (it may be cut).
    pub touches_border: bool,
}

/// One logarithmic bin of the pooled mass distribution: a row of
/// `mass_distribution.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanMassBinRow {
    /// Lower edge (mm³ ρc).
    pub mass_lo: f64,
    /// Upper edge.
    pub mass_hi: f64,
    /// Geometric centre.
    pub mass: f64,
    /// Fragments in [mass_lo, mass_hi).
    pub count: u64,
    /// p(m) = count/(N Δm).
    pub density: f64,
    /// √count/(N Δm).
    pub density_err: f64,
    /// F(mass_lo): the fraction of fragments with mass ≥ mass_lo.
    pub cumulative: f64,
}

/// The exponent τ of p(m) ∝ m^(−τ): `mass_exponent.csv` and summary.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MassExponentRow {
    /// Fragments N (all images).
    pub fragments: usize,
    /// MLE τ̂ (NaN: no fit).
    pub tau: f64,
    /// Fisher-information standard error (τ̂ − 1)/√n.
    pub tau_err: f64,
    /// Lower end of the bootstrap interval.
    pub ci_low: f64,
    /// Upper end.
    pub ci_high: f64,
    /// Its confidence level.
    pub ci_level: f64,
    /// Standard deviation of τ̂ over the replicas.
    pub bootstrap_std: f64,
    /// Replicas requested.
    pub replicas: usize,
    /// Replicas that could not be fitted.
    pub replicas_failed: usize,
    /// m_min chosen by the KS distance.
    pub mass_min: f64,
    /// Fragments n with m ≥ m_min.
    pub n_tail: usize,
    /// KS distance of the tail.
    pub ks: f64,
    /// Whether τ is determined (a fit, τ_err < τ, not rejected by the KS test,
    /// over a tail spanning at least a decade of mass, as in C2).
    pub determined: bool,
    /// How τ was estimated.
    pub method: String,
    /// Why τ is not determined (empty when it is).
    pub note: String,
}

/// The C4 results.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanAnalysis {
    /// Every fragment of every image.
    pub fragments: Vec<FragmentRow>,
    /// p(m) and F(m) in logarithmic bins.
    pub bins: Vec<ScanMassBinRow>,
    /// τ.
    pub exponent: MassExponentRow,
    /// The fit behind `exponent`, if there is one.
    pub fit: Option<PowerLawFit>,
}

/// τ̂ of p(m) ∝ m^(−τ) by the continuous CSN MLE with its bootstrap interval
/// (module docs, step 5): m_min among 200 candidates, tails of
/// `options.min_tail` fragments but at most half of them and at least 10.
/// An error says why there is no fit (fewer than [`MIN_FRAGMENTS_FOR_FIT`]
/// fragments, all of one mass, a failed bootstrap).
pub fn mass_exponent(masses: &[f64], options: &ExponentOptions) -> Result<PowerLawFit, String> {
    let n = masses.len();
    if n < MIN_FRAGMENTS_FOR_FIT {
        return Err(format!(
            "{n} fragment(s); the power-law fit needs at least {MIN_FRAGMENTS_FOR_FIT}"
        ));
    }
    if masses.iter().all(|&m| m == masses[0]) {
        return Err(format!(
            "all {n} fragments have the same mass: no power law to fit"
        ));
    }
    let opts = PowerLawOptions {
        x_min: XMin::ScanAmong(200),
        x_max: None,
        min_tail: options.min_tail.min(n / 2).max(10),
    };
    bootstrap_continuous(masses, &opts, &options.bootstrap).map_err(|e| e.to_string())
}

fn exponent_row(masses: &[f64], fit: &Result<PowerLawFit, String>) -> MassExponentRow {
    let mut row = MassExponentRow {
        fragments: masses.len(),
        tau: f64::NAN,
        tau_err: f64::NAN,
        ci_low: f64::NAN,
        ci_high: f64::NAN,
        ci_level: f64::NAN,
        bootstrap_std: f64::NAN,
        replicas: 0,
        replicas_failed: 0,
        mass_min: f64::NAN,
        n_tail: 0,
        ks: f64::NAN,
        determined: false,
        method: CONTINUOUS_MLE.into(),
        note: String::new(),
    };
    match fit {
        Err(reason) => row.note = format!("{NOT_DETERMINED}: {reason}"),
        Ok(f) => {
            if let CiMethod::Bootstrap {
                replicas,
                failed,
                alpha_std,
                ..
            } = f.ci_method
            {
                (row.replicas, row.replicas_failed, row.bootstrap_std) =
                    (replicas, failed, alpha_std);
            }
            (row.tau, row.tau_err, row.ci_low, row.ci_high, row.ci_level) =
                (f.alpha, f.alpha_err, f.ci.0, f.ci.1, f.ci_level);
            (row.mass_min, row.n_tail, row.ks) = (f.x_min, f.n_tail, f.ks);
            let span = masses.iter().copied().fold(0.0, f64::max) / f.x_min;
            let shape_ok = crate::plastic::ks_accepts(f.ks, f.n_tail);
            row.determined = is_determined(f.alpha, f.alpha_err)
                && shape_ok
                && span >= crate::plastic::MIN_TAIL_SPAN;
            if !is_determined(f.alpha, f.alpha_err) {
                row.note = format!("{NOT_DETERMINED}: error >= |value|");
            } else if !shape_ok {
                row.note = format!(
                    "{NOT_DETERMINED}: the KS distance {:.3} rejects a power law (5 % limit {:.3})",
                    f.ks,
                    1.36 / (f.n_tail as f64).sqrt()
                );
            } else if !row.determined {
                // e.g. a tail of single particles of two sizes, which fits
                // any exponent
                row.note = format!(
                    "{NOT_DETERMINED}: the tail spans a factor {span:.2} of mass, less than a decade"
                );
            }
        }
    }
    row
}

/// The fragments of `images` (in the order given), their pooled mass
/// distribution and its exponent (module docs, step 5). Too few fragments for
/// a fit is no error: the exponent row says "not determined" and why.
pub fn analyze_scans(
    images: &[ScannedImage],
    options: &ScanOptions,
) -> Result<ScanAnalysis, AnalysisError> {
    options.check().map_err(|e| AnalysisError::NoData {
        measurement: "C4 scan",
        reason: e.to_string(),
    })?;
    let mut fragments = Vec::new();
    for image in images {
        let name = image.path.display().to_string();
        for (k, cluster) in image.clusters.iter().enumerate() {
            let m = measure(cluster, options.mm_per_pixel, options.area);
            fragments.push(FragmentRow {
                image: name.clone(),
                fragment: k + 1,
                pixels: m.pixels,
                area_px: m.area_px,
                area_mm2: m.area_mm2,
                mass: m.mass,
                centroid_x_px: m.centroid_x_px,
                centroid_y_px: m.centroid_y_px,
                shape: m.shape,
                touches_border: cluster.touches_border(image.width, image.height),
            });
        }
    }
    if fragments.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "C4 scan",
            reason: "no fragments in the images".into(),
        });
    }
    let masses: Vec<f64> = fragments.iter().map(|f| f.mass).collect();
    let mut sorted = masses.clone();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len() as f64;
    let at_least = |m: f64| (sorted.len() - sorted.partition_point(|&x| x < m)) as f64 / n;
    let bins = log_binned_density(&masses, options.bins_per_decade)
        .map_err(|e| AnalysisError::stats("C4 p(m)", e))?
        .iter()
        .map(|b| ScanMassBinRow {
            mass_lo: b.lo,
            mass_hi: b.hi,
            mass: b.centre,
            count: b.count,
            density: b.density,
            density_err: b.error,
            cumulative: at_least(b.lo),
        })
        .collect();
    let fit = mass_exponent(&masses, &options.exponent);
    Ok(ScanAnalysis {
        exponent: exponent_row(&masses, &fit),
        fit: fit.ok(),
        fragments,
        bins,
    })
}

/// The complementary cumulative F(m) = fraction of fragments with mass ≥ m at
/// every distinct mass, increasing in m.
pub fn cumulative_points(masses: &[f64]) -> Vec<(f64, f64)> {
    let mut sorted = masses.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len() as f64;
    let mut points = Vec::new();
    for (i, &m) in sorted.iter().enumerate() {
        if i == 0 || m != sorted[i - 1] {
            points.push((m, (sorted.len() - i) as f64 / n));
        }
    }
    points
}

/// `v` to three significant digits (interval ends, m_min: more would claim a
/// precision they have not).
fn three_digits(v: f64) -> String {
    if v.is_finite() && v != 0.0 && (1e-3..1e5).contains(&v.abs()) {
        let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

/// p(m) with its fit (left) and F(m) with the fit's F = (n/N)(m/m_min)^(1−τ)
/// (right), log–log; τ in the titles with its error, or "not determined".
pub fn plot_scan(analysis: &ScanAnalysis) -> Figure {
    let e = &analysis.exponent;
    let tau_text = if e.tau.is_finite() {
        let ci = if e.ci_low.is_finite() && e.ci_high.is_finite() {
            format!(
                ", {:.0} % CI [{}, {}]",
                100.0 * e.ci_level,
                three_digits(e.ci_low),
                three_digits(e.ci_high)
            )
        } else {
            String::new()
        };
        format!("{}{ci}", fit_label("tau", e.tau, e.tau_err))
    } else {
        format!("tau {NOT_DETERMINED}")
    };
    let mass_label = "m = w^(3/2) (mm^3 x density x shape factor)";
    let bins: Vec<&ScanMassBinRow> = analysis.bins.iter().filter(|b| b.count > 0).collect();
    let mut density = Panel {
        title: format!("C4 p(m), {} fragments: {tau_text}", e.fragments),
        x_label: mass_label.into(),
        y_label: "p(m)".into(),
        x_log: true,
        y_log: true,
        legend: Legend::UpperRight,
        ..Panel::default()
    };
    density.series.push(Series::points(
        "fragments",
        bins.iter().map(|b| (b.mass, b.density)).collect(),
        bins.iter().map(|b| b.density_err).collect(),
    ));
    let masses: Vec<f64> = analysis.fragments.iter().map(|f| f.mass).collect();
    let mut cumulative = Panel {
        title: format!("C4 F(m) = fraction with mass >= m: {tau_text}"),
        x_label: mass_label.into(),
        y_label: "F(m)".into(),
        x_log: true,
        y_log: true,
        legend: Legend::LowerLeft,
        ..Panel::default()
    };
    cumulative.series.push(Series::points(
        "fragments",
        cumulative_points(&masses),
        Vec::new(),
    ));
    if let Some(fit) = &analysis.fit {
        let top = masses.iter().copied().fold(fit.x_min, f64::max);
        let tail = fit.n_tail as f64 / fit.n_total as f64;
        let (tau, m_min) = (fit.alpha, fit.x_min);
        let ends = [m_min, top];
        let label = format!("CSN fit above m_min = {}", three_digits(m_min));
        density.series.push(Series::fit(
            label.clone(),
            ends.iter()
                .map(|&m| (m, tail * (tau - 1.0) / m_min * (m / m_min).powf(-tau)))
                .collect(),
            e.determined,
        ));
        cumulative.series.push(Series::fit(
            label,
            ends.iter()
                .map(|&m| (m, tail * (m / m_min).powf(1.0 - tau)))
                .collect(),
            e.determined,
        ));
    }
    Figure {
        panels: vec![density, cumulative],
    }
}

// ---------------------------------------------------------------- synthetic pictures

/// Sets every pixel whose centre lies in the ellipse of `semi_axes` (a, b)
/// centred at `centre` (px), its a axis at `angle` (radians, from +x towards
/// +y), to `value`; returns how many pixels of the picture it covers.
///
/// # Model
/// Pixel (i, j) is inside when (u/a)² + (v/b)² ≤ 1, with
/// u = (i − x₀) cos θ + (j − y₀) sin θ and v = −(i − x₀) sin θ + (j − y₀) cos θ.
pub fn fill_ellipse(
    image: &mut GreyImage,
    centre: (f64, f64),
    semi_axes: (f64, f64),
    angle: f64,
    value: f32,
) -> u64 {
    let (a, b) = semi_axes;
    let reach = a.max(b);
    let (sin, cos) = angle.sin_cos();
    let lo = |c: f64| (c - reach).floor().max(0.0) as usize;
    let hi = |c: f64, size: usize| ((c + reach).ceil().max(-1.0) as usize).min(size - 1);
    if image.width == 0 || image.height == 0 || a <= 0.0 || b <= 0.0 {
        return 0;
    }
    let mut covered = 0;
    for y in lo(centre.1)..=hi(centre.1, image.height) {
        for x in lo(centre.0)..=hi(centre.0, image.width) {
            let (dx, dy) = (x as f64 - centre.0, y as f64 - centre.1);
            let u = dx * cos + dy * sin;
            let v = -dx * sin + dy * cos;
            if (u / a).powi(2) + (v / b).powi(2) <= 1.0 {
                image.set(x, y, value);
                covered += 1;
            }
        }
    }
    covered
}

/// Sub-samples per side of a pixel that [`fill_ellipse_antialiased`] tests
/// on the edge: 16 × 16, so that a disc's drawn area is π r² to well within
/// 0.1 % from r = 10 px (the Gauss lattice error on a 16 times finer grid).
pub const ANTIALIAS_SUBSAMPLES: usize = 16;

/// Draws the ellipse of [`fill_ellipse`] anti-aliased: every pixel becomes
/// the larger of its value and φ × `value`, φ the fraction of its unit square
/// inside the ellipse; returns Σ φ over the picture's pixels, the area drawn
/// (px², π a b for an ellipse wholly inside the picture).
///
/// On a black picture, shapes drawn one after another make their union (max,
/// not sum, where they overlap), each pixel at φ × `value`; on a background
/// b, draw on black with `value` 1 and set Y = b + φ (f − b).
///
/// # Model
/// A pixel is wholly inside when its four corners are (the ellipse is
/// convex), wholly outside when its centre has q = (u/a)² + (v/b)² >
/// (1 + (√2/2)/min(a, b))² (the ellipse scaled so that it holds every point
/// within √2/2, the half-diagonal, of itself); otherwise φ is the fraction of
/// the [`ANTIALIAS_SUBSAMPLES`]² sub-pixel centres with q ≤ 1.
pub fn fill_ellipse_antialiased(
    image: &mut GreyImage,
    centre: (f64, f64),
    semi_axes: (f64, f64),
    angle: f64,
    value: f32,
) -> f64 {
    let (a, b) = semi_axes;
    if image.width == 0 || image.height == 0 || !(a > 0.0 && b > 0.0) {
        return 0.0;
    }
    let (sin, cos) = angle.sin_cos();
    let q = |x: f64, y: f64| {
        let (dx, dy) = (x - centre.0, y - centre.1);
        let u = dx * cos + dy * sin;
        let v = -dx * sin + dy * cos;
        (u / a).powi(2) + (v / b).powi(2)
    };
    let outside = (1.0 + std::f64::consts::FRAC_1_SQRT_2 / a.min(b)).powi(2);
    let n = ANTIALIAS_SUBSAMPLES;
    let step = 1.0 / n as f64;
    let reach = a.max(b) + 1.0;
    let lo = |c: f64| (c - reach).floor().max(0.0) as usize;
    let hi = |c: f64, size: usize| ((c + reach).ceil().max(0.0) as usize).min(size - 1);
    let mut drawn = 0.0;
    for y in lo(centre.1)..=hi(centre.1, image.height) {
        for x in lo(centre.0)..=hi(centre.0, image.width) {
            let (px, py) = (x as f64, y as f64);
            if q(px, py) > outside {
                continue;
            }
            let corners = [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)];
            let phi = if corners.iter().all(|&(dx, dy)| q(px + dx, py + dy) <= 1.0) {
                1.0
            } else {
                let mut inside = 0usize;
                for j in 0..n {
                    let sy = py - 0.5 + (j as f64 + 0.5) * step;
                    for i in 0..n {
                        let sx = px - 0.5 + (i as f64 + 0.5) * step;
                        inside += usize::from(q(sx, sy) <= 1.0);
                    }
                }
                inside as f64 / (n * n) as f64
            };
            if phi > 0.0 {
                drawn += phi;
                let level = (phi * f64::from(value)) as f32;
                if level > image.get(x, y) {
                    image.set(x, y, level);
                }
            }
        }
    }
    drawn
}

/// Settings of [`synthetic_fragments_image`].
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticOptions {
    /// Seed of the picture's random streams.
    pub seed: u64,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Fragments drawn from the distribution (those that find no free place
    /// are left out and counted).
    pub fragments: usize,
    /// τ of the masses' p(m) ∝ m^(−τ) (> 1).
    pub mass_exponent: f64,
    /// Smallest area (px²; mass min_area^(3/2)).
    pub min_area: f64,
    /// Largest area (px²).
    pub max_area: f64,
    /// Axis ratios a/b are uniform in [1, max_aspect].
    pub max_aspect: f64,
    /// Least distance between the circles around two shapes, and between a
    /// shape and the edge (px; ≥ 2 keeps 8-connected clusters apart).
    pub gap: f64,
    /// Luminance of the background.
    pub background: f32,
    /// Luminance of the fragments.
    pub foreground: f32,
    /// Half-width of the uniform noise added to every pixel.
    pub noise: f32,
}

impl Default for SyntheticOptions {
    /// 600 × 600 px, 300 fragments of τ = 1.8 (of the order of the impact
    /// simulations' p(m)) between 20 and 4000 px², axis ratios up to 2.5, gaps
    /// of 3 px, grey levels 0.1 and 0.9 with ±0.05 noise (well clear of
    /// T = 0.5).
    fn default() -> Self {
        SyntheticOptions {
            seed: 1,
            width: 600,
            height: 600,
            fragments: 300,
            mass_exponent: 1.8,
            min_area: 20.0,
            max_area: 4000.0,
            max_aspect: 2.5,
            gap: 3.0,
            background: 0.1,
            foreground: 0.9,
            noise: 0.05,
        }
    }
}

/// One shape of a synthetic picture: a row of its truth table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SyntheticFragment {
    /// Its number, in the order drawn (largest first).
    pub fragment: usize,
    /// Centre x₀ (px).
    pub centre_x_px: f64,
    /// Centre y₀ (px, downwards).
    pub centre_y_px: f64,
    /// Semi-major axis a (px).
    pub semi_major_px: f64,
    /// Semi-minor axis b (px).
    pub semi_minor_px: f64,
    /// Angle of the major axis from +x towards +y (degrees).
    pub angle_deg: f64,
    /// The area drawn from the distribution, π a b (px²).
    pub area_px: f64,
    /// The area drawn, Σ φ over its pixels ([`fill_ellipse_antialiased`]):
    /// what a coverage scan measures, up to the noise.
    pub covered_px: f64,
    /// The mass drawn from p(m), area_px^(3/2).
    pub mass: f64,
    /// a/b, the shape parameter of the exact ellipse.
    pub axis_ratio: f64,
}

/// A synthetic picture and what is on it.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticImage {
    /// The luminance.
    pub image: GreyImage,
    /// The shapes drawn.
    pub fragments: Vec<SyntheticFragment>,
    /// Fragments drawn from the distribution that found no free place.
    pub not_placed: usize,
}

/// Tries of a random centre for one shape before it is left out.
const PLACEMENT_TRIES: usize = 500;

/// A picture of separate ellipses with masses of a known power law, for tests
/// and for checking `shatter scan` end to end.
///
/// Masses m are drawn from the truncated power law p(m) ∝ m^(−τ) on
/// [min_area^(3/2), max_area^(3/2)] by inversion (CSN eq. D.4); the area is
/// w = m^(2/3), so that m = w^(3/2) as a scan measures it; the axis ratio
/// r = a/b is uniform in [1, max_aspect], the orientation uniform, a = √(w r/π),
/// b = √(w/(π r)). Shapes are placed largest first at uniform random centres
/// whose circles of radius a keep `gap` from each other and from the edge
/// (rejection, 500 tries each) and drawn anti-aliased
/// ([`fill_ellipse_antialiased`]): a pixel covered by a fraction φ is
/// background + φ (foreground − background). Then uniform noise of
/// half-width `noise` is added to every pixel (clamped to [0, 1]). Large
/// shapes left out bias the placed masses: keep `not_placed` 0 (a larger
/// picture or fewer fragments).
/// Random streams: [`replica_stream`]`(seed, 0)` masses, `1` shapes and
/// places, `2` noise.
pub fn synthetic_fragments_image(options: &SyntheticOptions) -> Result<SyntheticImage, ScanError> {
    let o = options;
    let bad = |name, value: f64, allowed| {
        Err(ScanError::BadParameter {
            name,
            value,
            allowed,
        })
    };
    if o.width < 8 || o.height < 8 {
        return bad(
            "synthetic width and height",
            o.width.min(o.height) as f64,
            "expected at least 8 px",
        );
    }
    if !(o.mass_exponent > 1.0 && o.mass_exponent.is_finite()) {
        return bad("mass exponent", o.mass_exponent, "expected a number > 1");
    }
    if !(o.min_area >= 1.0 && o.max_area > o.min_area && o.max_area.is_finite()) {
        return bad(
            "synthetic area range",
            o.max_area,
            "expected 1 <= min_area < max_area (px^2)",
        );
    }
    if !(o.max_aspect >= 1.0 && o.max_aspect.is_finite()) {
        return bad("max aspect", o.max_aspect, "expected a number >= 1");
    }
    if !(o.gap >= 0.0 && o.gap.is_finite()) {
        return bad("gap", o.gap, "expected a number >= 0 (px)");
    }
    if !(o.noise >= 0.0 && o.background + o.noise < o.foreground - o.noise) {
        return bad(
            "synthetic noise",
            f64::from(o.noise),
            "expected background + noise < foreground - noise",
        );
    }
    let mut masses_rng = replica_stream(o.seed, 0);
    let mut shapes_rng = replica_stream(o.seed, 1);
    let mut noise_rng = replica_stream(o.seed, 2);
    let (m_min, m_max) = (mass_from_area(o.min_area), mass_from_area(o.max_area));
    let mut masses: Vec<f64> = (0..o.fragments)
        .map(|_| sample_continuous(o.mass_exponent, m_min, Some(m_max), &mut masses_rng))
        .collect();
    masses.sort_by(|a, b| b.total_cmp(a));
    let mut coverage = GreyImage::filled(o.width, o.height, 0.0);
    let mut fragments: Vec<SyntheticFragment> = Vec::new();
    let mut not_placed = 0;
    for mass in masses {
        let area = mass.powf(2.0 / 3.0);
        let ratio = 1.0 + (o.max_aspect - 1.0) * uniform_open0(&mut shapes_rng);
        let angle = PI * uniform_open0(&mut shapes_rng);
        let (a, b) = ((area * ratio / PI).sqrt(), (area / (PI * ratio)).sqrt());
        let reach = a + o.gap;
        let (x_span, y_span) = (
            o.width as f64 - 1.0 - 2.0 * reach,
            o.height as f64 - 1.0 - 2.0 * reach,
        );
        let mut place = None;
        if x_span > 0.0 && y_span > 0.0 {
            for _ in 0..PLACEMENT_TRIES {
                let x = reach + x_span * uniform_open0(&mut shapes_rng);
                let y = reach + y_span * uniform_open0(&mut shapes_rng);
                let free = fragments.iter().all(|f| {
                    (f.centre_x_px - x).hypot(f.centre_y_px - y) >= f.semi_major_px + a + o.gap
                });
                if free {
                    place = Some((x, y));
                    break;
                }
            }
        }
        let Some((x, y)) = place else {
            not_placed += 1;
            continue;
        };
        let covered_px = fill_ellipse_antialiased(&mut coverage, (x, y), (a, b), angle, 1.0);
        fragments.push(SyntheticFragment {
            fragment: fragments.len() + 1,
            centre_x_px: x,
            centre_y_px: y,
            semi_major_px: a,
            semi_minor_px: b,
            angle_deg: angle.to_degrees(),
            area_px: area,
            covered_px,
            mass,
            axis_ratio: ratio,
        });
    }
    let mut image = coverage;
    for v in &mut image.values {
        let level = o.background + *v * (o.foreground - o.background);
        let jitter = o.noise * (2.0 * uniform_open0(&mut noise_rng) as f32 - 1.0);
        *v = (level + jitter).clamp(0.0, 1.0);
    }
    Ok(SyntheticImage {
        image,
        fragments,
        not_placed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_pixel_has_shape_one_and_its_own_second_moment() {
        let mut image = GreyImage::filled(5, 5, 0.0);
        image.set(2, 3, 1.0);
        let clusters = label_clusters(&image, 0.5, 1);
        assert_eq!(clusters.len(), 1);
        let c = &clusters[0];
        assert_eq!((c.pixels, c.centroid), (1, (2.0, 3.0)));
        assert_eq!(c.second_moment.xx, 1.0 / 12.0);
        assert_eq!(c.second_moment.xy, 0.0);
        assert_eq!(shape_parameter(&c.second_moment), 1.0);
        assert!(c.touches_border(5, 4) && !c.touches_border(5, 5));
    }

    #[test]
    fn a_bar_of_pixels_has_the_moments_of_a_rectangle() {
        // 8 × 2 pixels: a rectangle of sides 8 and 2, C = diag(64, 4)/12, shape 4
        let mut image = GreyImage::filled(12, 6, 0.0);
        for x in 2..10 {
            for y in 2..4 {
                image.set(x, y, 1.0);
            }
        }
        let c = &label_clusters(&image, 0.5, 1)[0];
        assert!((c.second_moment.xx - 64.0 / 12.0).abs() < 1e-12);
        assert!((c.second_moment.yy - 4.0 / 12.0).abs() < 1e-12);
        assert!((shape_parameter(&c.second_moment) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn mass_is_the_area_to_the_three_halves_in_mm() {
        let cluster = Cluster {
            pixels: 400,
            area_px: 441.0,
            centroid: (1.0, 2.0),
            second_moment: SecondMoment {
                xx: 1.0,
                yy: 1.0,
                xy: 0.0,
            },
            x_range: (0, 1),
            y_range: (0, 1),
        };
        let m = measure(&cluster, 0.5, AreaMethod::Pixels);
        assert_eq!((m.pixels, m.area_px), (400, 441.0));
        assert_eq!(m.area_mm2, 100.0);
        assert_eq!(m.mass, 1000.0);
        assert_eq!(m.shape, 1.0);
        let m = measure(&cluster, 0.5, AreaMethod::Coverage);
        assert_eq!(m.area_mm2, 110.25);
        assert_eq!(m.mass, 110.25 * 10.5);
    }

    #[test]
    fn coverage_counts_the_interior_whole_and_the_edge_and_ring_by_their_grey() {
        // A 6 × 6 block at f = 0.9 on b = 0.1, a column beside it a quarter
        // covered (Y = 0.3) and one pixel of its upper edge half covered
        // (Y = 0.5, below T = 0.6, so in the ring): A = 36 + 6/4 + 1/2.
        let mut image = GreyImage::filled(20, 14, 0.1);
        for y in 4..10 {
            for x in 4..10 {
                image.set(x, y, 0.9);
            }
            image.set(10, y, 0.3);
        }
        image.set(6, 3, 0.5);
        // a bright speck far away: not background, dropped as noise
        image.set(17, 11, 1.0);
        let clusters = label_clusters(&image, 0.6, 4);
        assert_eq!(clusters.len(), 1);
        assert_eq!(clusters[0].pixels, 36);
        assert!(
            (clusters[0].area_px - 38.0).abs() < 1e-6,
            "{:?}",
            clusters[0]
        );
        // the edge pixels themselves carry their grey too: dim one of them
        image.set(4, 4, 0.7);
        let dimmed = label_clusters(&image, 0.6, 4)[0].area_px;
        assert!((dimmed - (38.0 - 0.25)).abs() < 1e-6, "{dimmed}");
    }

    #[test]
    fn a_ring_pixel_between_two_clusters_is_shared_equally() {
        // Two 4 × 4 blocks (f = 1 via their interiors) one column apart; the
        // column between them at Y = 0.4 (φ = 0.4, b = 0) is shared: 0.2 each.
        let mut image = GreyImage::filled(16, 10, 0.0);
        for y in 3..7 {
            for x in (3..7).chain(8..12) {
                image.set(x, y, 1.0);
            }
            image.set(7, y, 0.4);
        }
        let clusters = label_clusters(&image, 0.5, 4);
        assert_eq!(clusters.len(), 2);
        let total: f64 = clusters.iter().map(|c| c.area_px).sum();
        assert!((total - (32.0 + 4.0 * 0.4)).abs() < 1e-6, "{total}");
        for c in &clusters {
            assert!((c.area_px - (16.0 + 4.0 * 0.2)).abs() < 1e-6, "{c:?}");
        }
    }

    #[test]
    fn an_antialiased_disc_has_the_area_pi_r_squared_and_union_by_max() {
        for (centre, r) in [
            ((20.0, 20.0), 10.0),
            ((20.37, 19.81), 12.0),
            ((21.5, 20.5), 3.3),
        ] {
            let mut image = GreyImage::filled(44, 44, 0.0);
            let drawn = fill_ellipse_antialiased(&mut image, centre, (r, r), 0.0, 1.0);
            let sum: f64 = image.values.iter().map(|&v| f64::from(v)).sum();
            assert!(
                (drawn / (PI * r * r) - 1.0).abs() < 1e-3,
                "r = {r}: {drawn}"
            );
            assert!((sum - drawn).abs() < 1e-4, "{sum} {drawn}");
            assert!(image.values.iter().all(|&v| (0.0..=1.0).contains(&v)));
            let again = image.clone();
            fill_ellipse_antialiased(&mut image, centre, (r, r), 0.0, 1.0);
            assert_eq!(image, again, "drawing a disc twice changes nothing");
        }
        // a tilted ellipse: π a b
        let mut image = GreyImage::filled(80, 60, 0.0);
        let drawn = fill_ellipse_antialiased(&mut image, (40.2, 30.7), (25.0, 9.0), 0.6, 1.0);
        assert!((drawn / (PI * 25.0 * 9.0) - 1.0).abs() < 1e-3, "{drawn}");
    }

    #[test]
    fn options_outside_their_range_are_refused() {
        for threshold in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
            let o = ScanOptions {
                threshold,
                ..ScanOptions::default()
            };
            let e = o.check().unwrap_err().to_string();
            assert!(e.starts_with("threshold "), "{e}");
            assert!(e.contains("between 0 and 1"), "{e}");
        }
        let o = ScanOptions {
            mm_per_pixel: 0.0,
            ..ScanOptions::default()
        };
        assert!(o.check().is_err());
        assert!(ScanOptions::default().check().is_ok());
    }
}
