//! Random streams and sampling (docs/experiments.md, Validation, Breaking and fragments: Weibull
//! sampling; docs/model.md §1.4 reproducibility).

use shatter_core::breaking::Thresholds;
use shatter_core::rng::{RngCore, Streams, normal, uniform01, weibull};

/// Γ(x) for x > 0 by the Lanczos approximation (g = 7, 9 terms; relative error
/// ~1e-15), with the reflection formula below 1/2.
fn gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const P: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma(1.0 - x))
    } else {
        let x = x - 1.0;
        let a = P[1..]
            .iter()
            .enumerate()
            .fold(P[0], |a, (i, &p)| a + p / (x + i as f64 + 1.0));
        let t = x + G + 0.5;
        (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
    }
}

#[test]
fn lanczos_gamma_reproduces_known_values() {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    for (x, exact) in [
        (5.0, 24.0),
        (1.0, 1.0),
        (0.5, sqrt_pi),
        (1.5, sqrt_pi / 2.0),
        (10.0, 362_880.0),
    ] {
        // Lanczos g = 7, n = 9: relative accuracy ~1e-15 (Numerical Recipes §6.1).
        assert!(
            (gamma(x) / exact - 1.0).abs() < 1e-13,
            "Γ({x}) = {}",
            gamma(x)
        );
    }
}

fn weibull_cdf(x: f64, scale: f64, shape: f64) -> f64 {
    1.0 - (-(x / scale).powf(shape)).exp()
}

/// Kolmogorov–Smirnov statistic √N·D of sorted `samples` against `cdf`.
fn ks_statistic(sorted: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let n = sorted.len() as f64;
    let d = sorted.iter().enumerate().fold(0.0f64, |d, (i, &x)| {
        let f = cdf(x);
        d.max(f - i as f64 / n).max((i + 1) as f64 / n - f)
    });
    d * n.sqrt()
}

/// Asymptotic KS critical value of √N·D at the 1% level (Kolmogorov
/// distribution: P(K > 1.6276) = 0.01).
const KS_CRITICAL_1PCT: f64 = 1.6276;

#[test]
fn weibull_moments_and_ks() {
    let streams = Streams::new(20240601);
    let n = 200_000;
    for (scale, shape) in [(0.03, 3.0), (3.0f64.to_radians(), 10.0), (1.0, 1.0)] {
        let mut rng = streams.stream(&format!("weibull-test-{shape}"));
        let mut samples: Vec<f64> = (0..n).map(|_| weibull(&mut rng, scale, shape)).collect();
        let nf = n as f64;
        let mean = samples.iter().sum::<f64>() / nf;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0);
        let m4 = samples.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / nf;

        let g1 = gamma(1.0 + 1.0 / shape);
        let g2 = gamma(1.0 + 2.0 / shape);
        let exact_mean = scale * g1;
        let exact_var = scale * scale * (g2 - g1 * g1);
        let se_mean = (var / nf).sqrt();
        let se_var = ((m4 - var * var) / nf).sqrt();
        println!(
            "Weibull(λ={scale}, m={shape}): mean {mean:.6e} vs {exact_mean:.6e} ({:.2} SE), \
             var {var:.6e} vs {exact_var:.6e} ({:.2} SE)",
            (mean - exact_mean) / se_mean,
            (var - exact_var) / se_var
        );
        // Mean λΓ(1+1/m) and variance λ²[Γ(1+2/m) − Γ²(1+1/m)] (docs/experiments.md, Validation),
        // within 4 standard errors (a 6e-5 two-sided chance of a false alarm).
        assert!((mean - exact_mean).abs() < 4.0 * se_mean);
        assert!((var - exact_var).abs() < 4.0 * se_var);

        samples.sort_by(f64::total_cmp);
        let ks = ks_statistic(&samples, |x| weibull_cdf(x, scale, shape));
        println!("  KS √N·D = {ks:.3} (1% critical {KS_CRITICAL_1PCT})");
        // KS test at the 1% level against F(x) = 1 − exp(−(x/λ)^m).
        assert!(ks < KS_CRITICAL_1PCT);
        // The same test rejects a 5% wrong shape: it has the power to fail.
        let wrong = ks_statistic(&samples, |x| weibull_cdf(x, scale, shape * 1.05));
        assert!(
            wrong > KS_CRITICAL_1PCT,
            "KS cannot tell m from 1.05 m: {wrong}"
        );
    }
}

#[test]
fn weibull_thresholds_draw_strain_then_theta() {
    let streams = Streams::new(7);
    let t = Thresholds::Weibull {
        strain_scale: 0.03,
        theta_scale: 0.05,
        shape: 4.0,
    };
    let mut a = streams.stream("thresholds");
    let mut b = streams.stream("thresholds");
    let (strain, theta) = t.draw(&mut a);
    assert_eq!(strain, weibull(&mut b, 0.03, 4.0));
    assert_eq!(theta, weibull(&mut b, 0.05, 4.0));
    let fixed = Thresholds::Fixed {
        strain: 0.03,
        theta: 0.1,
    };
    let before = a.clone();
    assert_eq!(fixed.draw(&mut a), (0.03, 0.1));
    assert_eq!(
        a.next_u64(),
        before.clone().next_u64(),
        "Fixed consumes nothing"
    );
}

fn first_outputs(mut rng: impl RngCore) -> Vec<u64> {
    (0..8).map(|_| rng.next_u64()).collect()
}

#[test]
fn streams_are_reproducible_and_independent() {
    let s = Streams::new(42);
    assert_eq!(
        first_outputs(s.stream("packing")),
        first_outputs(Streams::new(42).stream("packing"))
    );
    assert_ne!(
        first_outputs(s.stream("packing")),
        first_outputs(s.stream("thresholds"))
    );
    assert_ne!(
        first_outputs(s.stream("packing")),
        first_outputs(Streams::new(43).stream("packing"))
    );
    assert_ne!(first_outputs(s.stream("a")), first_outputs(s.stream("b")));
    // Entity streams: reproducible, distinct per id and from the family's stream.
    assert_eq!(
        first_outputs(s.entity_stream("beam", 5)),
        first_outputs(s.entity_stream("beam", 5))
    );
    assert_ne!(
        first_outputs(s.entity_stream("beam", 5)),
        first_outputs(s.entity_stream("beam", 6))
    );
    assert_ne!(
        first_outputs(s.entity_stream("beam", 0)),
        first_outputs(s.stream("beam"))
    );
    // Drawing from one stream does not shift another (each is its own generator).
    let mut geometry = s.stream("geometry");
    let reference = first_outputs(s.stream("thresholds"));
    for _ in 0..1000 {
        geometry.next_u64();
    }
    assert_eq!(first_outputs(s.stream("thresholds")), reference);
    // Pinned values: a change of the hashing, of the seeding or of the generator
    // (e.g. a value-breaking rand_xoshiro release) would silently change every
    // run's geometry and thresholds; this catches it.
    assert_eq!(
        &first_outputs(s.stream("packing"))[..2],
        &[4219777386331611226, 4963524462596138817]
    );
}

/// Returns a fixed 64-bit word: the extremes of `uniform01`.
struct Constant(u64);
impl RngCore for Constant {
    fn next_u32(&mut self) -> u32 {
        self.0 as u32
    }
    fn next_u64(&mut self) -> u64 {
        self.0
    }
    fn fill_bytes(&mut self, dst: &mut [u8]) {
        dst.fill(0);
    }
}

#[test]
fn uniform01_is_in_the_half_open_unit_interval() {
    assert_eq!(uniform01(&mut Constant(0)), 0.0);
    // The top 53 bits all set: the largest double below 1.
    assert_eq!(uniform01(&mut Constant(u64::MAX)), 1.0 - f64::EPSILON / 2.0);
    assert!(normal(&mut Constant(u64::MAX)).is_finite());
    assert!(weibull(&mut Constant(u64::MAX), 1.0, 3.0).is_finite());
    assert_eq!(weibull(&mut Constant(0), 1.0, 3.0), 0.0);
}

#[test]
fn normal_has_unit_variance() {
    let mut rng = Streams::new(1).stream("normal");
    let n = 200_000;
    let xs: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
    // Standard errors: 1/√N for the mean, √(2/N) for the variance of N(0, 1); 4 SE.
    assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "mean {mean}");
    assert!(
        (var - 1.0).abs() < 4.0 * (2.0 / n as f64).sqrt(),
        "variance {var}"
    );
}
