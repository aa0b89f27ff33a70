//! The measurements of docs/experiments.md part B on synthetic runs with known answers.

mod common;

use approx::assert_relative_eq;
use common::{Synthetic, scratch};
use shatter_analysis::damage_rate::binned_rate;
use shatter_analysis::elastic::{
    fit_elastic_per_seed, hertz_compression, hertz_contact_time, rigid_wall_modulus,
};
use shatter_analysis::input::{Contents, load_runs};
use shatter_analysis::mean_mass::{moment_ratio, parabola_vertex, peak_position};
use shatter_analysis::{
    Bootstrap, SampleElasticity, critical_velocities, elastic, fit_elastic, mean_mass,
    order_parameter,
};

#[test]
fn moment_ratio_excludes_the_largest_fragment() {
    // M₁ = 3 + 2 + 1 = 6, M₂ = 9 + 4 + 1 = 14
    assert_relative_eq!(
        moment_ratio(&[10.0, 3.0, 2.0, 1.0]),
        14.0 / 6.0,
        max_relative = 1e-15
    );
    // order does not matter
    assert_relative_eq!(
        moment_ratio(&[1.0, 3.0, 10.0, 2.0]),
        14.0 / 6.0,
        max_relative = 1e-15
    );
    // two equal largest: only one is excluded; M₁ = 5 + 1, M₂ = 25 + 1
    assert_relative_eq!(
        moment_ratio(&[5.0, 5.0, 1.0]),
        26.0 / 6.0,
        max_relative = 1e-15
    );
    // an intact sample, and no fragments at all
    assert_eq!(moment_ratio(&[7.0]), 0.0);
    assert_eq!(moment_ratio(&[]), 0.0);
    // n equal pieces besides the largest: ⟨m⟩ is their mass
    assert_relative_eq!(
        moment_ratio(&[0.5, 0.1, 0.1, 0.1, 0.1, 0.1]),
        0.1,
        max_relative = 1e-14
    );
}

#[test]
fn mean_mass_is_averaged_over_seeds() {
    let runs: Vec<_> = [(1, 0.2), (2, 0.4)]
        .iter()
        .map(|&(seed, m)| {
            Synthetic {
                seed,
                total_mass: 2.0,
                fragments: vec![(500, 1.0), (10, m), (10, m)],
                ..Synthetic::default()
            }
            .run()
        })
        .collect();
    let rows = mean_mass(&runs);
    assert_eq!(rows.len(), 1);
    assert_relative_eq!(rows[0].mean_mass, 0.3, max_relative = 1e-14);
    // s = √0.02, s.e. = s/√2 = 0.1
    assert_relative_eq!(rows[0].mean_mass_err, 0.1, max_relative = 1e-12);
    assert_relative_eq!(rows[0].mean_mass_over_m_tot, 0.15, max_relative = 1e-14);
}

#[test]
fn parabola_vertex_on_a_known_parabola() {
    let f = |x: f64| -2.0 * (x - 3.3) * (x - 3.3) + 7.0;
    let v = parabola_vertex([2.0, 4.0, 5.0], [f(2.0), f(4.0), f(5.0)]).unwrap();
    assert_relative_eq!(v, 3.3, max_relative = 1e-12);
    // no maximum for an upward parabola
    assert!(parabola_vertex([0.0, 1.0, 2.0], [1.0, 0.0, 1.0]).is_none());
    // non-uniform samples; the largest sample (x = 4) is not at the vertex
    let x = [1.0, 2.0, 4.0, 5.0, 6.0];
    let y: Vec<f64> = x.iter().map(|&x| f(x)).collect();
    let (peak, bracketed) = peak_position(&x, &y);
    assert!(bracketed);
    assert_relative_eq!(peak, 3.3, max_relative = 1e-12);
    // a maximum at the end of the sampled range is flagged
    let (edge, bracketed) = peak_position(&x[..2], &y[..2]);
    assert!(!bracketed);
    assert_eq!(edge, 2.0);
}

/// A run at v₀ whose ⟨m⟩ = M₂/M₁ without the largest fragment is `m`: a big
/// fragment and two of mass m.
fn run_with_mean_mass(velocity: f64, seed: u64, m: f64) -> shatter_analysis::Run {
    Synthetic {
        velocity,
        seed,
        fragments: vec![(1000, 10.0), (5, m), (5, m)],
        ..Synthetic::default()
    }
    .run()
}

#[test]
fn critical_velocity_from_the_peak_of_mean_mass() {
    // ⟨m⟩(v₀) = 0.1 − 1e-5 (v₀ − 137)² at every seed, with ± noise that averages out
    let mut runs = Vec::new();
    for &v in &[100.0, 120.0, 130.0, 150.0, 170.0] {
        for (seed, noise) in [(1, 1.0e-3), (2, -1.0e-3), (3, 0.0)] {
            let m = 0.1 - 1e-5 * (v - 137.0) * (v - 137.0) + noise;
            runs.push(run_with_mean_mass(v, seed, m));
        }
    }
    let vcs = critical_velocities(
        &runs,
        Bootstrap {
            replicas: 200,
            seed: 7,
        },
    );
    assert_eq!(vcs.len(), 1);
    assert!(vcs[0].bracketed);
    assert_relative_eq!(vcs[0].vc, 137.0, max_relative = 1e-9);
    let c = &vcs[0];
    assert!(c.vc_err_bootstrap.is_finite() && c.vc_err_bootstrap > 0.0 && c.vc_err_bootstrap < 5.0);
    // the grid around the maximum (130 between 120 and 150) is 15 m/s: the
    // error holds half of it in quadrature with the bootstrap spread
    assert_eq!(c.grid_step, 15.0);
    assert_relative_eq!(
        c.vc_err,
        c.vc_err_bootstrap.hypot(7.5),
        max_relative = 1e-12
    );
    // the same seed gives the same error
    let again = critical_velocities(
        &runs,
        Bootstrap {
            replicas: 200,
            seed: 7,
        },
    );
    assert_eq!(vcs[0].vc_err, again[0].vc_err);
}

#[test]
fn hertz_law_is_recovered_exactly() {
    let root = scratch("hertz");
    let sample = SampleElasticity::default();
    let e_star = rigid_wall_modulus(sample.youngs_modulus, sample.poisson_ratio);
    let (radius, mass) = (2.0e-3, 1.0e-4);
    for (k, v) in [0.5, 1.0, 2.0, 4.0, 8.0].into_iter().enumerate() {
        Synthetic {
            radius,
            velocity: v,
            total_mass: mass,
            broken_beams: 0,
            damage: 0.0,
            fragments: vec![(800, mass)],
            max_compression: hertz_compression(mass, radius, e_star, v),
            last_contact_time: hertz_contact_time(mass, radius, e_star, v),
            ..Synthetic::default()
        }
        .write(&root.join(format!("run{k}")));
    }
    // a broken run is left out of B7
    Synthetic {
        radius,
        velocity: 16.0,
        total_mass: mass,
        max_compression: 1.0,
        ..Synthetic::default()
    }
    .write(&root.join("run_broken"));
    let runs = load_runs(std::slice::from_ref(&root), Contents::default()).unwrap();
    assert_eq!(runs.len(), 6);
    let rows = elastic(&runs, sample);
    assert_eq!(rows.len(), 5);
    let fits = fit_elastic(&rows).unwrap();
    assert_eq!(fits.len(), 1);
    let f = &fits[0];
    assert_relative_eq!(f.compression_exponent, 0.8, max_relative = 1e-9);
    assert_relative_eq!(f.contact_exponent, -0.2, max_relative = 1e-9);
    let c_h = (15.0 * mass / (16.0 * e_star * radius.sqrt())).powf(0.4);
    assert_relative_eq!(f.hertz_compression_prefactor, c_h, max_relative = 1e-12);
    assert_relative_eq!(f.compression_prefactor, c_h, max_relative = 1e-8);
    assert_relative_eq!(f.contact_prefactor, 2.9432 * c_h, max_relative = 1e-8);
    assert_relative_eq!(
        f.hertz_contact_prefactor,
        2.9432 * c_h,
        max_relative = 1e-12
    );
    for r in &rows {
        assert_relative_eq!(r.max_compression, r.hertz_compression, max_relative = 1e-12);
        assert_relative_eq!(r.contact_time, r.hertz_contact_time, max_relative = 1e-12);
    }
}

/// Per seed, B7 separates a sample that follows Hertz from one whose first
/// contact adds a constant δ to h (a particle that sticks out of the rough
/// surface): the first keeps p_h = 4/5 exactly, the second has a smaller
/// exponent and an excess of exactly δ at the lowest speed.
#[test]
fn hertz_per_seed_separates_a_rough_sample() {
    let root = scratch("hertz_seeds");
    let sample = SampleElasticity::default();
    let e_star = rigid_wall_modulus(sample.youngs_modulus, sample.poisson_ratio);
    let (radius, mass, delta) = (8.0e-3, 5.0e-3, 30.0e-6);
    for (k, v) in [2.0, 5.0, 10.0, 20.0, 40.0].into_iter().enumerate() {
        for (seed, offset) in [(1, 0.0), (2, delta)] {
            let h = hertz_compression(mass, radius, e_star, v);
            Synthetic {
                seed,
                radius,
                velocity: v,
                total_mass: mass,
                broken_beams: 0,
                damage: 0.0,
                fragments: vec![(20000, mass)],
                max_compression: h + offset,
                last_contact_time: hertz_contact_time(mass, radius, e_star, v) + 2.0 * offset / v,
                ..Synthetic::default()
            }
            .write(&root.join(format!("run{k}_s{seed}")));
        }
    }
    let runs = load_runs(std::slice::from_ref(&root), Contents::default()).unwrap();
    let fits = fit_elastic_per_seed(&runs, sample, 0.0).unwrap();
    assert_eq!(fits.len(), 2);
    assert_eq!((fits[0].seed, fits[1].seed), (1, 2));
    assert_relative_eq!(fits[0].compression_exponent, 0.8, max_relative = 1e-9);
    assert_relative_eq!(fits[0].contact_exponent, -0.2, max_relative = 1e-9);
    assert_relative_eq!(fits[0].compression_excess_at_lowest, 0.0, epsilon = 1e-15);
    // h(2 m/s) ≈ 50 µm here, so δ = 30 µm lowers the slope well below 4/5
    assert!(
        fits[1].compression_exponent < 0.75,
        "{}",
        fits[1].compression_exponent
    );
    assert!(
        fits[1].contact_exponent < -0.25,
        "{}",
        fits[1].contact_exponent
    );
    assert_relative_eq!(
        fits[1].compression_excess_at_lowest,
        delta,
        max_relative = 1e-9
    );
    assert!(fits[1].compression_ratio_at_lowest > 1.3);
}

#[test]
fn campaign_layout_is_read() {
    let campaign = scratch("campaign").join("sweep-a");
    let points = campaign.join("points");
    let grid = [(3.5e-3, 100.0), (3.5e-3, 200.0), (5.0e-3, 100.0)];
    let mut manifest_points = Vec::new();
    let mut index = 0;
    for &(radius, velocity) in &grid {
        for seed in [1u64, 2] {
            let dir = format!("{index:04}_r{radius}_v{velocity}_s{seed}");
            // M_max/M_tot = 0.9 for seed 1, 0.7 for seed 2
            let big = if seed == 1 { 0.9 } else { 0.7 };
            Synthetic {
                radius,
                velocity,
                seed,
                fragments: vec![(900, big), (50, 1.0 - big)],
                ..Synthetic::default()
            }
            .write(&points.join(&dir));
            manifest_points.push(serde_json::json!({
                "index": index, "dir": dir, "seed": seed,
                "values": {"sample.radius": radius, "impact.velocity": velocity}, "sets": []
            }));
            index += 1;
        }
    }
    // an unfinished point has no summary and is skipped
    std::fs::create_dir_all(points.join("0099_x.partial")).unwrap();
    std::fs::write(
        campaign.join("manifest.json"),
        serde_json::json!({"format": 1, "points": manifest_points}).to_string(),
    )
    .unwrap();
    let runs = load_runs(
        std::slice::from_ref(&campaign),
        Contents {
            fragments: true,
            damage_series: true,
        },
    )
    .unwrap();
    assert_eq!(runs.len(), 6);
    assert!(runs.iter().all(|r| r.source == "sweep-a"));
    let mut indices: Vec<usize> = runs.iter().map(|r| r.point.unwrap()).collect();
    indices.sort();
    assert_eq!(indices, (0..6).collect::<Vec<_>>());
    assert_eq!(runs[0].fragments.len(), 2);
    assert_eq!(runs[0].damage_series.time.len(), 2);
    let rows = order_parameter(&runs);
    assert_eq!(rows.len(), 3);
    assert_eq!((rows[0].radius, rows[0].velocity), (3.5e-3, 100.0));
    assert_eq!((rows[2].radius, rows[2].velocity), (5.0e-3, 100.0));
    for r in &rows {
        assert_eq!(r.runs, 2);
        assert_eq!(r.source, "sweep-a");
        assert_relative_eq!(r.m_max_over_m_tot, 0.8, max_relative = 1e-14);
        assert_relative_eq!(r.m_max_over_m_tot_err, 0.1, max_relative = 1e-12);
        assert_relative_eq!(r.m_second_over_m_tot, 0.2, max_relative = 1e-12);
    }
    // a run directory given directly works too, and names itself as the source
    let one = load_runs(
        &[points.join(runs[0].dir.file_name().unwrap())],
        Contents::default(),
    )
    .unwrap();
    assert_eq!(one.len(), 1);
    assert!(one[0].source.ends_with("_s1"));
    // something else is refused with a message naming it
    let err = load_runs(
        &[campaign.join("points/0099_x.partial")],
        Contents::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("0099_x.partial"), "{err}");
}

#[test]
fn damage_rate_of_a_linear_ramp() {
    // D(t) = 1e3 t up to 1 ms, then constant
    let series = shatter_analysis::DamageSeries {
        time: vec![0.0, 0.25e-3, 1e-3, 2e-3],
        damage: vec![0.0, 0.25, 1.0, 1.0],
    };
    let rate = binned_rate(&series, 0.1e-3, 20);
    for (k, r) in rate.iter().enumerate() {
        let expected = if k < 10 { 1e3 } else { 0.0 };
        assert_relative_eq!(*r, expected, epsilon = 1e-9, max_relative = 1e-9);
    }
}

/// The v_c estimator on synthetic ⟨m⟩(v₀) curves with a known peak that is not
/// a parabola (a Gaussian bump of width 12 m/s at v* = 138.3 m/s on a 5 m/s
/// grid) and seed-to-seed noise of 8 % of the peak, 5 seeds a point: over 200
/// independent campaigns the estimate is unbiased within its spread and the
/// quoted error covers the truth at least as often as a one-sigma interval.
#[test]
fn critical_velocity_estimator_on_noisy_synthetic_curves() {
    use shatter_stats::rng::{replica_stream, standard_normal};
    let truth = 138.3;
    let width = 12.0;
    let grid: Vec<f64> = (0..11).map(|k| 115.0 + 5.0 * k as f64).collect();
    let mut estimates = Vec::new();
    let mut covered = 0;
    let mut boot_errors = Vec::new();
    let campaigns = 200;
    for c in 0..campaigns {
        let mut rng = replica_stream(0xC0FFEE, c);
        let mut runs = Vec::new();
        for &v in &grid {
            for seed in 1..=5 {
                let peak = 0.02 * (-(v - truth) * (v - truth) / (2.0 * width * width)).exp();
                let m = (0.002 + peak + 0.08 * 0.022 * standard_normal(&mut rng)).max(1e-6);
                runs.push(run_with_mean_mass(v, seed, m));
            }
        }
        let vcs = critical_velocities(
            &runs,
            Bootstrap {
                replicas: 200,
                seed: c,
            },
        );
        let e = &vcs[0];
        assert_eq!(e.grid_step, 5.0);
        estimates.push(e.vc);
        boot_errors.push(e.vc_err_bootstrap);
        if (e.vc - truth).abs() <= e.vc_err {
            covered += 1;
        }
    }
    let n = estimates.len() as f64;
    let mean = estimates.iter().sum::<f64>() / n;
    let spread = (estimates.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let mean_boot = boot_errors.iter().sum::<f64>() / n;
    // unbiased: |mean − v*| within 3 standard errors of the mean (plus the
    // parabola's own bias on a Gaussian, well below 0.5 m/s on this grid)
    assert!(
        (mean - truth).abs() < 3.0 * spread / n.sqrt() + 0.5,
        "mean {mean} vs {truth}, spread {spread}"
    );
    // the bootstrap spread estimates the true scatter of the estimate (a
    // bootstrap of 5 seeds underestimates it by about √(4/5); allow 0.6–1.5)
    let ratio = mean_boot / spread;
    assert!(
        (0.6..1.5).contains(&ratio),
        "bootstrap {mean_boot} vs scatter {spread}"
    );
    // coverage of the quoted error (bootstrap ⊕ half the grid step): at least
    // the 68 % of one sigma, with a binomial allowance of 3σ (≈ 10 %)
    let coverage = covered as f64 / n;
    eprintln!(
        "mean {mean:.3} (truth {truth}), scatter {spread:.3}, bootstrap {mean_boot:.3}, coverage {coverage:.3}"
    );
    assert!(coverage >= 0.58, "coverage {coverage}");
    // and it is not so wide as to mean nothing: the quoted error (here ≈ 2.7
    // m/s, dominated by half the 5 m/s step) stays within 3× the true scatter
    let quoted = (mean_boot * mean_boot + 2.5 * 2.5).sqrt();
    assert!(quoted < 3.0 * spread, "quoted {quoted} vs scatter {spread}");
}

/// The stop-rule analysis on a hand-made run: the contact ends at the first
/// row after the force peak at ≤ 10⁻³ of it (debris later is ignored); the
/// fragments at a time come from the first history row at or after it; the
/// breaking rate counts the breaks per bin after the contact's end.
#[test]
fn stop_rule_on_a_hand_made_run() {
    use shatter_analysis::stop_rule::{pulse_end, stop_rule};
    assert_eq!(
        pulse_end(
            &[0.0, 1.0, 2.0, 3.0, 4.0],
            &[0.0, 5.0, 1000.0, 0.5, 0.9],
            1e-3
        ),
        Some(3.0)
    );
    let root = scratch("stop-rule");
    let dir = root.join("run");
    Synthetic::default().write(&dir);
    // contact 0–30 µs (peak 1000 N at 10 µs, 0.5 N at 30 µs, debris 0.8 N
    // at 40 µs); 10 breaks in 30–50 µs, 2 in 50–70 µs
    let rows = [
        (0.0, 0, 0.0),
        (10e-6, 0, 1000.0),
        (30e-6, 5, 0.5),
        (40e-6, 10, 0.8),
        (50e-6, 15, 0.0),
        (60e-6, 16, 0.0),
        (70e-6, 17, 0.0),
    ];
    let mut ts = String::from(
        "step,time,damage,broken_beams,kinetic_energy,elastic_energy,dissipated_energy,released_energy,plate_force,cm_velocity_z,compression\n",
    );
    for (k, (t, b, f)) in rows.iter().enumerate() {
        ts.push_str(&format!("{k},{t:?},0,{b},0,0,0,0,{f:?},0,0\n"));
    }
    std::fs::write(dir.join("timeseries.csv"), ts).unwrap();
    let mut fh = String::from(
        "step,time,damage,fragments,single_particle_fragments,m_max_over_m_tot,m_second_over_m_tot,mean_mass_over_m_tot\n",
    );
    for (k, (t, n, m)) in [
        (0.0, 1, 1.0),
        (30e-6, 4, 0.7),
        (60e-6, 9, 0.6),
        (70e-6, 9, 0.6),
    ]
    .iter()
    .enumerate()
    {
        fh.push_str(&format!("{k},{t:?},0,{n},0,{m:?},0,0.01\n"));
    }
    std::fs::write(dir.join("fragment_history.csv"), fh).unwrap();
    let runs = load_runs(&[dir], Contents::default()).unwrap();
    let (moments, rates) = stop_rule(&runs, &[50e-6, 1.0], 20e-6).unwrap();
    let labels: Vec<&str> = moments.iter().map(|m| m.moment.as_str()).collect();
    // 1 s is past the end of the run: left out
    assert_eq!(labels, ["contact_end", "t=5.000e-5", "end"]);
    assert_eq!(moments[0].contact_end, 30e-6);
    assert_eq!((moments[0].time, moments[0].fragments), (30e-6, 4.0));
    assert_eq!((moments[1].time, moments[1].fragments), (60e-6, 9.0));
    assert_eq!(moments[1].broken_beams, 16.0);
    assert_eq!(moments[2].m_max_over_m_tot, 0.6);
    // bins [30, 50) and [50, 70) µs: 10 and 2 breaks per 20 µs
    assert_eq!(rates.len(), 2);
    assert_relative_eq!(rates[0].rate, 10.0 / 20e-6, max_relative = 1e-9);
    assert_relative_eq!(rates[1].rate, 2.0 / 20e-6, max_relative = 1e-9);
}
