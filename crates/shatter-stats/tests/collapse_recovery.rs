//! docs/experiments.md, Validation *Analysis*: "Data collapse recovers known exponents from
//! synthetic families of curves" — within the reported uncertainty.

use shatter_stats::collapse::{
    CollapseErrors, CollapseForm, CollapseOptions, Curve, collapse, collapse_with,
};
use shatter_stats::fss::{
    FssStart, collapse_mean_mass, collapse_order_parameter, fit_critical_velocity,
};
use shatter_stats::rng::{replica_stream, standard_normal};

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// y = p^(−b) g(x p^a) with relative noise `rel` (σ = rel·y) if rel > 0.
fn power_family(a: f64, b: f64, rel: f64, seed: u64) -> Vec<Curve> {
    let g = |u: f64| 1.0 / (1.0 + u * u);
    let mut rng = replica_stream(seed, 0);
    [1.0, 2.0, 4.0, 8.0, 16.0]
        .iter()
        .map(|&p: &f64| {
            let x = log_grid(0.05, 20.0, 30);
            let y: Vec<f64> = x
                .iter()
                .map(|&x| p.powf(-b) * g(x * p.powf(a)) * (1.0 + rel * standard_normal(&mut rng)))
                .collect();
            let err = (rel > 0.0).then(|| y.iter().map(|y| rel * y).collect());
            Curve {
                param: p,
                x,
                y,
                err,
            }
        })
        .collect()
}

#[test]
fn power_collapse_recovers_exponents_exactly_without_noise() {
    let res = collapse(
        &power_family(0.5, 0.3, 0.0, 0),
        CollapseForm::Power,
        &[0.3, 0.1],
    )
    .unwrap();
    eprintln!("noiseless power collapse: {res:?}");
    assert!(
        (res.exponents[0] - 0.5).abs() < 2e-3 && (res.exponents[1] - 0.3).abs() < 2e-3,
        "{res:?}"
    );
    assert!(res.quality < 1e-4);
}

#[test]
fn power_collapse_recovers_exponents_within_errors() {
    // 2% noise with errors: S_min ≈ 1, widths at 2 S_min
    let res = collapse(
        &power_family(0.5, 0.3, 0.02, 1),
        CollapseForm::Power,
        &[0.3, 0.1],
    )
    .unwrap();
    eprintln!("noisy power collapse: {res:?}");
    assert!(
        res.quality > 0.5 && res.quality < 2.0,
        "S_min ≈ 1 for errors that match the noise"
    );
    for (k, &t) in [0.5, 0.3].iter().enumerate() {
        assert!((res.exponents[k] - t).abs() < res.errors[k], "{k}: {res:?}");
        assert!(res.errors[k] < 0.05);
    }
}

#[test]
fn distribution_collapse_recovers_alpha_beta() {
    // P(x) = x̄^β f(x/x̄^α), f(u) = u^(−1.5) e^(−u), α = 2, β = −3 (the exponents a
    // power law with cutoff s and lower bound 1 gives for τ = 1.5: α = 1/(2−τ), β = −τα)
    let (alpha, beta) = (2.0, -3.0);
    let mut rng = replica_stream(2, 0);
    let curves: Vec<Curve> = [3.0, 5.0, 8.0, 13.0]
        .iter()
        .map(|&m: &f64| {
            let x = log_grid(1.0, 5.0 * m.powf(alpha), 40);
            let y: Vec<f64> = x
                .iter()
                .map(|&x| {
                    let u = x / m.powf(alpha);
                    m.powf(beta)
                        * u.powf(-1.5)
                        * (-u).exp()
                        * (1.0 + 0.03 * standard_normal(&mut rng))
                })
                .collect();
            let err = Some(y.iter().map(|y| 0.03 * y).collect());
            Curve {
                param: m,
                x,
                y,
                err,
            }
        })
        .collect();
    let res = collapse(&curves, CollapseForm::Distribution, &[1.5, -2.0]).unwrap();
    eprintln!("distribution collapse: {res:?}");
    assert!((res.exponents[0] - alpha).abs() < res.errors[0], "{res:?}");
    assert!((res.exponents[1] - beta).abs() < res.errors[1], "{res:?}");
}

/// ⟨M_max/M_tot⟩-like family: y = R^(−β/ν) F₁((v − v_c) R^(1/ν)), F₁ a sigmoid;
/// ⟨m⟩-like: y = R^(γ/ν) F₂(…), F₂ a bump.
fn fss_family(nu: f64, expo: f64, v_c: f64, order_parameter: bool, seed: u64) -> Vec<Curve> {
    let mut rng = replica_stream(seed, 0);
    [4.0, 8.0, 16.0, 32.0]
        .iter()
        .map(|&r: &f64| {
            let x: Vec<f64> = (0..41).map(|i| 0.6 + 0.02 * i as f64).collect();
            let y: Vec<f64> = x
                .iter()
                .map(|&v| {
                    let z = (v - v_c) * r.powf(1.0 / nu);
                    let clean = if order_parameter {
                        r.powf(-expo / nu) * (0.05 + 1.0 / (1.0 + (2.0 * z).exp()))
                    } else {
                        r.powf(expo / nu) * (0.2 + (-0.5 * z * z).exp())
                    };
                    clean * (1.0 + 0.01 * standard_normal(&mut rng))
                })
                .collect();
            let err = Some(y.iter().map(|y| 0.01 * y).collect());
            Curve {
                param: r,
                x,
                y,
                err,
            }
        })
        .collect()
}

#[test]
fn fss_order_parameter_collapse_recovers_nu_beta_vc() {
    let curves = fss_family(1.2, 0.4, 1.0, true, 3);
    let start = FssStart {
        nu: 1.0,
        exponent: 0.3,
        v_c: 0.95,
        fit_v_c: true,
    };
    let res = collapse_order_parameter(&curves, &start, &CollapseOptions::default()).unwrap();
    eprintln!(
        "FSS order parameter: nu {:?} beta {:?} v_c {:?} S {}",
        res.nu, res.exponent, res.v_c, res.collapse.quality
    );
    assert!((res.nu.0 - 1.2).abs() < res.nu.1, "{res:?}");
    assert!((res.exponent.0 - 0.4).abs() < res.exponent.1, "{res:?}");
    assert!((res.v_c.0 - 1.0).abs() < res.v_c.1, "{res:?}");
    assert!(
        res.nu.1 < 0.2 && res.exponent.1 < 0.1 && res.v_c.1 < 0.02,
        "useful precision: {res:?}"
    );
}

#[test]
fn fss_mean_mass_collapse_recovers_nu_gamma_with_fixed_vc() {
    let curves = fss_family(1.5, 1.7, 1.0, false, 4);
    let start = FssStart {
        nu: 1.2,
        exponent: 1.3,
        v_c: 1.0,
        fit_v_c: false,
    };
    let res = collapse_mean_mass(&curves, &start, &CollapseOptions::default()).unwrap();
    eprintln!(
        "FSS mean mass: nu {:?} gamma {:?} S {}",
        res.nu, res.exponent, res.collapse.quality
    );
    assert!(res.collapse.quality < 2.0, "S_min ≈ 1: {res:?}");
    assert!((res.nu.0 - 1.5).abs() < res.nu.1, "{res:?}");
    assert!((res.exponent.0 - 1.7).abs() < res.exponent.1, "{res:?}");
}

#[test]
fn fss_form_with_fitted_xc_and_curve_bootstrap() {
    // generic CollapseForm::Fss (a = 1/ν, b = β/ν) with a bootstrap over curves;
    // bootstrap results do not depend on the thread count
    let curves = fss_family(1.2, 0.4, 1.0, true, 5);
    let opts = CollapseOptions {
        errors: CollapseErrors::BootstrapCurves {
            replicas: 20,
            seed: 3,
        },
        ..Default::default()
    };
    let run = || {
        collapse_with(
            &curves,
            CollapseForm::Fss { x_c: None },
            &[0.7, 0.3, 0.95],
            &opts,
        )
        .unwrap()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(run);
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(run);
    assert_eq!(one, two);
    eprintln!("FSS generic + curve bootstrap: {one:?}");
    let truth = [1.0 / 1.2, 0.4 / 1.2, 1.0];
    // a bootstrap over only 4 curves underestimates the spread: 3σ + 0.01
    for (k, t) in truth.iter().enumerate() {
        let (e, s) = (one.exponents[k], one.errors[k]);
        assert!(s.is_finite() && s > 0.0);
        assert!((e - t).abs() < 3.0 * s + 0.01, "{k}: {one:?}");
    }
}

#[test]
fn critical_velocity_fit_recovers_vc_inf_and_nu() {
    // v_c(R) = 1.0 + 2.0 R^(−1/1.5), noise 0.002, 8 sizes. Observed coverage over
    // 200 repetitions of ±1.96σ: v_c(∞) 0.970, ν 0.955.
    let sizes = [4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0];
    let reps = 200;
    let (mut hv, mut hn) = (0, 0);
    for r in 0..reps {
        let mut rng = replica_stream(6, r);
        let vc: Vec<f64> = sizes
            .iter()
            .map(|&s: &f64| 1.0 + 2.0 * s.powf(-1.0 / 1.5) + 0.002 * standard_normal(&mut rng))
            .collect();
        let e = vec![0.002; sizes.len()];
        let f = fit_critical_velocity(&sizes, &vc, Some(&e)).unwrap();
        if (f.v_c_inf.0 - 1.0).abs() < 1.96 * f.v_c_inf.1 {
            hv += 1;
        }
        if (f.nu.0 - 1.5).abs() < 1.96 * f.nu.1 {
            hn += 1;
        }
    }
    let (cv, cn) = (hv as f64 / reps as f64, hn as f64 / reps as f64);
    eprintln!("v_c(R) fit: coverage v_c(∞) {cv:.3}, ν {cn:.3}");
    assert!(cv >= 0.9 && cn >= 0.9);
}

#[test]
fn collapse_refuses_bad_input() {
    let c = power_family(0.5, 0.3, 0.0, 0);
    assert!(collapse(&c[..1], CollapseForm::Power, &[0.0, 0.0]).is_err());
    assert!(collapse(&c, CollapseForm::Power, &[0.0]).is_err());
    let mut bad = c.clone();
    bad[0].x.reverse();
    assert!(collapse(&bad, CollapseForm::Power, &[0.0, 0.0]).is_err());
}
