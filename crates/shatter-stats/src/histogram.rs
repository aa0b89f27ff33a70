//! Binned probability densities (docs/experiments.md, "Statistics conventions":
//! "histograms of quantities spanning decades use logarithmic bins and are
//! normalised as probability densities (counts / (N · bin width))").

use serde::{Deserialize, Serialize};

use crate::error::{StatsError, check_finite, check_positive};

/// One bin of a binned probability density.
///
/// For N samples of which `count` fall in [lo, hi):
/// density = count / (N · (hi − lo)), error = √count / (N · (hi − lo)) (Poisson
/// error of the count), so that Σ density · (hi − lo) = (samples in range) / N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    /// Lower edge (included).
    pub lo: f64,
    /// Upper edge (excluded; the last bin of a linear histogram includes it).
    pub hi: f64,
    /// Where to plot the bin: the geometric centre √(lo·hi) for logarithmic bins
    /// (√(n_lo·n_hi) of the first and last integer for discrete bins), the
    /// arithmetic centre for linear bins.
    pub centre: f64,
    /// count / (N · width).
    pub density: f64,
    /// Number of samples in the bin.
    pub count: u64,
    /// √count / (N · width).
    pub error: f64,
}

impl Bin {
    /// hi − lo (for discrete bins: the number of integers in the bin).
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

fn make_bin(lo: f64, hi: f64, centre: f64, count: u64, n: usize) -> Bin {
    let norm = n as f64 * (hi - lo);
    Bin {
        lo,
        hi,
        centre,
        density: count as f64 / norm,
        count,
        error: (count as f64).sqrt() / norm,
    }
}

fn check_bins_per_decade(bins_per_decade: f64) -> Result<(), StatsError> {
    if bins_per_decade.is_finite() && bins_per_decade > 0.0 {
        Ok(())
    } else {
        Err(StatsError::BadParameter {
            name: "bins_per_decade",
            value: bins_per_decade,
            allowed: "finite and > 0",
        })
    }
}

/// Index k of the decade-aligned logarithmic bin [10^(k/b), 10^((k+1)/b)) that
/// holds x, corrected for rounding in log10.
fn log_bin_index(x: f64, b: f64) -> i64 {
    let mut k = (x.log10() * b).floor() as i64;
    let edge = |k: i64| 10f64.powf(k as f64 / b);
    while x < edge(k) {
        k -= 1;
    }
    while x >= edge(k + 1) {
        k += 1;
    }
    k
}

/// Logarithmically binned probability density of positive samples.
///
/// Bin edges are 10^(k/b) for integer k and b = `bins_per_decade`, aligned to
/// decades so that histograms of different data sets share edges. Every bin from
/// the one holding min(samples) to the one holding max(samples) is returned,
/// empty ones included (density 0), so that Σ density·width = 1 exactly.
/// density = count/(N·width), error = √count/(N·width) (docs/experiments.md, "Statistics conventions").
///
/// Errors: empty input, a non-finite or non-positive sample, bins_per_decade ≤ 0.
pub fn log_binned_density(samples: &[f64], bins_per_decade: f64) -> Result<Vec<Bin>, StatsError> {
    check_bins_per_decade(bins_per_decade)?;
    if samples.is_empty() {
        return Err(StatsError::TooFewData {
            what: "log_binned_density",
            needed: 1,
            got: 0,
        });
    }
    check_positive("log_binned_density samples", samples)?;
    let b = bins_per_decade;
    let ks: Vec<i64> = samples.iter().map(|&x| log_bin_index(x, b)).collect();
    let k_lo = *ks.iter().min().unwrap();
    let k_hi = *ks.iter().max().unwrap();
    let mut counts = vec![0u64; (k_hi - k_lo + 1) as usize];
    for k in ks {
        counts[(k - k_lo) as usize] += 1;
    }
    Ok(counts
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let k = k_lo + i as i64;
            let lo = 10f64.powf(k as f64 / b);
            let hi = 10f64.powf((k + 1) as f64 / b);
            make_bin(lo, hi, (lo * hi).sqrt(), c, samples.len())
        })
        .collect())
}

/// Logarithmically binned probability mass of positive integer samples,
/// with bins aligned to integers.
///
/// Bin k holds the integers n with 10^(k/b) ≤ n < 10^((k+1)/b); bins that hold no
/// integer (possible at small n for large b) are skipped. For a bin holding
/// n_lo..=n_hi the edges are reported as lo = n_lo − ½ and hi = n_hi + ½, so that
/// the width hi − lo is the number of integers in the bin and density =
/// count/(N·width) estimates the probability mass P(n) per integer; Σ density·width = 1.
/// centre = √(n_lo·n_hi).
///
/// Errors: empty input, a zero sample, bins_per_decade ≤ 0.
pub fn log_binned_density_discrete(
    samples: &[u64],
    bins_per_decade: f64,
) -> Result<Vec<Bin>, StatsError> {
    check_bins_per_decade(bins_per_decade)?;
    if samples.is_empty() {
        return Err(StatsError::TooFewData {
            what: "log_binned_density_discrete",
            needed: 1,
            got: 0,
        });
    }
    if let Some(index) = samples.iter().position(|&x| x == 0) {
        return Err(StatsError::BadValue {
            what: "log_binned_density_discrete samples",
            index,
            value: 0.0,
            reason: "must be ≥ 1 for logarithmic bins",
        });
    }
    let b = bins_per_decade;
    let min = *samples.iter().min().unwrap();
    let max = *samples.iter().max().unwrap();
    // integer ranges [n_lo, n_hi] of the bins, from the one holding `min`
    let mut ranges: Vec<(u64, u64)> = Vec::new();
    let mut k = log_bin_index(min as f64, b);
    loop {
        let lo_edge = 10f64.powf(k as f64 / b);
        let hi_edge = 10f64.powf((k + 1) as f64 / b);
        let n_lo = lo_edge.ceil().max(1.0) as u64;
        // smallest integer ≥ hi_edge, minus one
        let n_hi = (hi_edge.ceil() as u64).saturating_sub(1);
        if n_lo <= n_hi {
            ranges.push((n_lo, n_hi));
        }
        if n_hi >= max {
            break;
        }
        k += 1;
    }
    let mut counts = vec![0u64; ranges.len()];
    for &x in samples {
        let i = ranges.partition_point(|&(_, hi)| hi < x);
        counts[i] += 1;
    }
    Ok(ranges
        .iter()
        .zip(&counts)
        .map(|(&(n_lo, n_hi), &c)| {
            make_bin(
                n_lo as f64 - 0.5,
                n_hi as f64 + 0.5,
                ((n_lo * n_hi) as f64).sqrt(),
                c,
                samples.len(),
            )
        })
        .collect())
}

/// Linearly binned probability density: `n_bins` equal bins over `range`
/// (default [min, max] of the samples; the last bin includes its upper edge).
///
/// density = count/(N·width), error = √count/(N·width), N = all samples, so that
/// Σ density·width is the fraction of samples inside the range (1 for the default
/// range). Samples outside an explicit range are not counted in any bin.
///
/// Errors: empty input, a non-finite sample, n_bins = 0, an empty range.
pub fn linear_binned_density(
    samples: &[f64],
    n_bins: usize,
    range: Option<(f64, f64)>,
) -> Result<Vec<Bin>, StatsError> {
    if samples.is_empty() {
        return Err(StatsError::TooFewData {
            what: "linear_binned_density",
            needed: 1,
            got: 0,
        });
    }
    if n_bins == 0 {
        return Err(StatsError::BadParameter {
            name: "n_bins",
            value: 0.0,
            allowed: "≥ 1",
        });
    }
    check_finite("linear_binned_density samples", samples)?;
    let (lo, hi) = range.unwrap_or_else(|| {
        let lo = samples.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, lo + 0.5)
        }
    });
    if !(hi > lo) || !lo.is_finite() || !hi.is_finite() {
        return Err(StatsError::BadParameter {
            name: "range upper edge",
            value: hi,
            allowed: "finite and above the lower edge",
        });
    }
    let width = (hi - lo) / n_bins as f64;
    let mut counts = vec![0u64; n_bins];
    for &x in samples {
        if x < lo || x > hi {
            continue;
        }
        let i = (((x - lo) / width).floor() as usize).min(n_bins - 1);
        counts[i] += 1;
    }
    Ok(counts
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let a = lo + i as f64 * width;
            let b = if i + 1 == n_bins {
                hi
            } else {
                lo + (i + 1) as f64 * width
            };
            make_bin(a, b, 0.5 * (a + b), c, samples.len())
        })
        .collect())
}
