//! Our power-law fits of synthetic samples (a uniform body below x_min and a
//! power-law tail above it) recover the exponents they were drawn with, and
//! agree with the Python `powerlaw` package (Alstott et al., PLoS ONE 9,
//! e85777 (2014)): `scripts/compare_powerlaw.py` refits the same samples and
//! checks |α_ours − α_powerlaw| < 0.02.
//!
//! The comparison needs `SHATTER_PYTHON`, a Python with
//! scripts/requirements-ci.txt: it is ignored by a plain `cargo test` and run
//! by `-- --include-ignored` (what `.ci/run` calls), where it fails without
//! that Python.

use std::fmt::Write as _;

use shatter_stats::powerlaw::{
    PowerLawFit, PowerLawOptions, XMin, fit_continuous, fit_discrete, sample_continuous,
    sample_discrete,
};
use shatter_stats::rng::{replica_stream, uniform_index, uniform_open0};

fn json(name: &str, f: &PowerLawFit) -> String {
    format!(
        "\"{name}\": {{\"alpha\": {:.17e}, \"alpha_err\": {:.17e}, \"x_min\": {:.17e}, \"n_tail\": {}, \"ks\": {:.17e}}}",
        f.alpha, f.alpha_err, f.x_min, f.n_tail, f.ks
    )
}

/// The samples and our fits of them.
struct Fits {
    cont: Vec<f64>,
    disc: Vec<u64>,
    fc: PowerLawFit,
    fd: PowerLawFit,
    fc_fixed: PowerLawFit,
    fd_fixed: PowerLawFit,
}

fn fits() -> Fits {
    let n = 10_000;
    let mut rng = replica_stream(2024, 0);
    // continuous: 30% uniform body on [1, 5), 70% power law α = 2.5 from x_min = 5
    let cont: Vec<f64> = (0..n)
        .map(|_| {
            if uniform_open0(&mut rng) < 0.3 {
                1.0 + 4.0 * uniform_open0(&mut rng)
            } else {
                sample_continuous(2.5, 5.0, None, &mut rng)
            }
        })
        .collect();
    // discrete: 30% uniform body on 1..=9, 70% discrete power law α = 2.2 from x_min = 10
    let disc: Vec<u64> = (0..n)
        .map(|_| {
            if uniform_open0(&mut rng) < 0.3 {
                1 + uniform_index(&mut rng, 9) as u64
            } else {
                sample_discrete(2.2, 10, None, &mut rng)
            }
        })
        .collect();
    // powerlaw scans every distinct value but the largest, with no minimum tail
    let scan = PowerLawOptions {
        x_min: XMin::Scan,
        x_max: None,
        min_tail: 2,
    };
    let fc = fit_continuous(&cont, &scan).unwrap();
    let fd = fit_discrete(&disc, &scan).unwrap();
    let fc_fixed = fit_continuous(
        &cont,
        &PowerLawOptions {
            x_min: XMin::Fixed(5.0),
            ..scan
        },
    )
    .unwrap();
    let fd_fixed = fit_discrete(
        &disc,
        &PowerLawOptions {
            x_min: XMin::Fixed(10.0),
            ..scan
        },
    )
    .unwrap();
    Fits {
        cont,
        disc,
        fc,
        fd,
        fc_fixed,
        fd_fixed,
    }
}

/// The fits at the true x_min recover α = 2.5 and 2.2 within 4 standard
/// errors, (α − 1)/√n_tail ≈ 0.018 and 0.015 for the 7000 tail points
/// (Clauset, Shalizi, Newman, SIAM Rev. 51, 661 (2009), eq. 3.2); the
/// KS-selected x_min stays near the true one and its α within 0.1.
#[test]
fn fits_recover_the_exponents_they_were_drawn_with() {
    let f = fits();
    for (fit, alpha, name) in [
        (&f.fc_fixed, 2.5, "continuous, x_min = 5"),
        (&f.fd_fixed, 2.2, "discrete, x_min = 10"),
    ] {
        let sigma = (alpha - 1.0) / (fit.n_tail as f64).sqrt();
        assert!(
            (fit.alpha - alpha).abs() < 4.0 * sigma,
            "{name}: α = {} for the true {alpha} (σ = {sigma:.3})",
            fit.alpha
        );
        assert!(
            (fit.alpha_err - sigma).abs() < 0.2 * sigma,
            "{name}: error {}",
            fit.alpha_err
        );
    }
    assert!(
        (f.fc.alpha - 2.5).abs() < 0.1 && (3.0..8.0).contains(&f.fc.x_min),
        "{:?}",
        f.fc.alpha
    );
    assert!(
        (f.fd.alpha - 2.2).abs() < 0.1 && (5.0..16.0).contains(&f.fd.x_min),
        "{:?}",
        f.fd.alpha
    );
}

#[test]
#[ignore = "needs SHATTER_PYTHON, a Python with scripts/requirements-ci.txt (.ci/run sets it)"]
fn fits_agree_with_the_python_powerlaw_package() {
    let python = std::env::var("SHATTER_PYTHON").expect(
        "SHATTER_PYTHON is not set: this test needs a Python with scripts/requirements-ci.txt",
    );
    let dir = std::env::temp_dir().join(format!("shatter-powerlaw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let Fits {
        cont,
        disc,
        fc,
        fd,
        fc_fixed,
        fd_fixed,
    } = fits();
    let mut c = String::new();
    for v in &cont {
        writeln!(c, "{v:.17e}").unwrap();
    }
    std::fs::write(dir.join("continuous.csv"), c).unwrap();
    let mut d = String::new();
    for v in &disc {
        writeln!(d, "{v}").unwrap();
    }
    std::fs::write(dir.join("discrete.csv"), d).unwrap();
    let body = [
        json("continuous_scan", &fc),
        json("discrete_scan", &fd),
        json("continuous_fixed", &fc_fixed),
        json("discrete_fixed", &fd_fixed),
    ]
    .join(",\n  ");
    std::fs::write(dir.join("ours.json"), format!("{{\n  {body}\n}}\n")).unwrap();
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/compare_powerlaw.py");
    let output = std::process::Command::new(&python)
        .arg(&script)
        .arg(&dir)
        .output()
        .unwrap_or_else(|e| panic!("cannot start {python}: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        output.status.success(),
        "compare_powerlaw.py: {}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}
