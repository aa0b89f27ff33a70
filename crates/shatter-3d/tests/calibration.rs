//! The calibration measurements (`shatter_3d::calibration`) on a small bar,
//! 6 × 3 × 3 mm (≈ 530 particles): clamps, the fit of E and ν, the wave speed.
//! The full 16 × 8 × 8 mm figures are in docs/calibration.md.

use glam::DVec3;
use shatter_3d::calibration::{
    Bar, Tension, TensionParams, TensionSample, WaveParams, analyse_tension, bar_sample, slope,
    unbreakable, wave_speed,
};
use shatter_3d::config::ImpactConfig;

const SMALL: Bar = Bar {
    length: 6e-3,
    width: 3e-3,
    height: 3e-3,
};

/// Unbreakable tension of the small bar to a clamp strain of 0.003.
fn elastic_tension(clamp_speed: f64) -> (Tension, Vec<TensionSample>) {
    let cfg = unbreakable(&ImpactConfig::default());
    let (packing, bonds) = bar_sample(&cfg, &SMALL, None);
    let params = TensionParams {
        clamp_speed,
        max_strain: 0.003,
        sample_every: 20,
        ..TensionParams::for_config(&cfg)
    };
    let mut t = Tension::new(&cfg, &packing, &bonds, SMALL, params);
    let samples = t.run(|_| {}).expect("stable");
    (t, samples)
}

#[test]
fn least_squares_slope_of_a_line_is_exact() {
    let x = [0.0, 1.0, 2.0, 3.0];
    let y: Vec<f64> = x.iter().map(|v| 2.5 * v - 1.0).collect();
    assert!((slope(&x, &y).unwrap() - 2.5).abs() < 1e-12);
    assert!(slope(&[1.0, 1.0], &[0.0, 1.0]).is_none());
}

#[test]
fn analysis_of_a_synthetic_brittle_curve() {
    // Linear at E = 7 GPa and ν = 0.25 up to ε = 0.02, then a sudden drop.
    let samples: Vec<TensionSample> = (0..=30)
        .map(|k| {
            let e = k as f64 * 1e-3;
            let stress = if e <= 0.02 { 7e9 * e } else { 1e6 };
            TensionSample {
                step: k,
                strain: e,
                stress,
                axial_strain: e,
                lateral_strain: -0.25 * e,
                ..Default::default()
            }
        })
        .collect();
    let r = analyse_tension(&samples).unwrap();
    assert!((r.youngs_modulus / 7e9 - 1.0).abs() < 1e-9);
    assert!((r.poisson_ratio - 0.25).abs() < 1e-9);
    assert!((r.strength - 1.4e8).abs() < 1.0);
    assert!((r.failure_strain - 0.02).abs() < 1e-12);
    assert!((r.linearity_at_peak - 1.0).abs() < 1e-9);
}

#[test]
fn clamps_move_at_the_prescribed_speed_and_feel_the_bar() {
    let (t, samples) = elastic_tension(0.3);
    let (nl, nr) = t.clamp_sizes();
    assert!(nl > 10 && nr > 10, "clamps of {nl} and {nr} particles");
    // The clamp strain is exactly 2 v t / s0.
    let last = samples.last().unwrap();
    let expected = 2.0 * 0.3 * last.time / t.initial_separation();
    assert!(
        (last.strain - expected).abs() < 1e-9 * expected.max(1e-12) + 1e-12,
        "clamp strain {} vs 2vt/s0 = {expected}",
        last.strain
    );
    // Prescribed particles do not rotate.
    let p = &t.solid.particles;
    for &i in t.solid.prescribed() {
        assert_eq!(p.rotation.v[i as usize], DVec3::ZERO);
    }
    // The bar pulls the clamps inwards: tension is positive stress.
    assert!(last.stress > 0.0);
}

#[test]
fn youngs_modulus_is_rate_independent_and_poisson_ratio_physical() {
    let (_, fast) = elastic_tension(0.3);
    let (_, slow) = elastic_tension(0.15);
    let (fast, slow) = (
        analyse_tension(&fast).unwrap(),
        analyse_tension(&slow).unwrap(),
    );
    eprintln!("fast: {fast:?}\nslow: {slow:?}");
    assert!(fast.youngs_modulus > 1e9 && fast.youngs_modulus < 1e11);
    let change = (fast.youngs_modulus / slow.youngs_modulus - 1.0).abs();
    assert!(change < 0.03, "E changes by {change} when the speed halves");
    assert!(
        slow.poisson_ratio > 0.0 && slow.poisson_ratio < 0.5,
        "ν = {}",
        slow.poisson_ratio
    );
    // Without breaks the curve stays linear.
    assert!((slow.linearity_at_peak - 1.0).abs() < 0.05);
}

#[test]
fn wave_speed_matches_the_bar_modulus() {
    let (_, slow) = elastic_tension(0.15);
    let e = analyse_tension(&slow).unwrap().youngs_modulus_local;
    let cfg = ImpactConfig::default();
    let (packing, bonds) = bar_sample(&cfg, &SMALL, None);
    let (wave, _) = wave_speed(
        &cfg,
        &packing,
        &bonds,
        SMALL,
        WaveParams::for_config(&cfg),
        |_| {},
    )
    .unwrap();
    let bar_speed = (e / wave.density).sqrt();
    let ratio = wave.speed / bar_speed;
    eprintln!("wave {wave:?}, √(E/ρ) = {bar_speed} m/s, ratio {ratio}");
    // Between the thin-bar speed and (with margin for the lattice and the
    // short probe distance) the dilatational speed, +5 % at ν = 0.2.
    assert!((0.9..1.2).contains(&ratio), "c / √(E/ρ) = {ratio}");
}

/// The force pulse ends at the first sample after the peak at or below the
/// fraction of the peak; debris touching the plate later does not lengthen it.
#[test]
fn pulse_ends_where_the_main_pulse_meets_the_debris_level() {
    use shatter_3d::calibration::{ContactSample, pulse_duration};
    let sample = |time: f64, plate_force: f64| ContactSample {
        time,
        plate_force,
        broken: 0,
    };
    // Zero before contact, a triangle 1 → 5 µs peaking at 1000 N, then debris.
    let samples = [
        sample(0.0, 0.0),
        sample(1.0, 10.0),
        sample(2.0, 500.0),
        sample(3.0, 1000.0),
        sample(4.0, 400.0),
        sample(5.0, 0.5),
        sample(6.0, 0.9),
        sample(9.0, 0.7),
        sample(12.0, 0.0),
    ];
    assert_eq!(pulse_duration(&samples, 1e-3), Some(4.0));
    // A higher level ends it one sample earlier.
    assert_eq!(pulse_duration(&samples, 0.5), Some(3.0));
    // A pulse that never falls low enough lasts to the last sample.
    assert_eq!(pulse_duration(&samples[..5], 1e-3), Some(3.0));
    assert_eq!(pulse_duration(&samples[..1], 1e-3), None);
}
