//! Integrator validation (docs/experiments.md, Validation, Integrators): measured global order on
//! the harmonic oscillator, free rigid rotation, exactness for constant
//! acceleration, and thread-count determinism.

use shatter_core::integrator::{Dof, Scheme};
use shatter_core::math::{DQuat, DVec3, rotation_from_vector};

const OMEGA: f64 = 1.0;
const T_END: f64 = 10.0;

/// |x(T) − cos(ωT)| for x'' = −ω²x, x(0) = 1, v(0) = 0, integrated with `dt`.
/// With `analytic_start`, every stored derivative starts at its analytic value
/// x^(k)(0) = ω^k cos(kπ/2), so the error measured is the scheme's and not the
/// start-up's; otherwise only a(0) = −ω² x(0) is set and higher ones are zero.
fn oscillator_error(scheme: Scheme, dt: f64, analytic_start: bool) -> f64 {
    let mut dof = Dof::new(scheme, vec![1.0], vec![0.0]);
    dof.init_acceleration(&[-OMEGA * OMEGA]);
    if analytic_start {
        let derivs: Vec<f64> = (0..6)
            .map(|k| OMEGA.powi(k) * (k as f64 * std::f64::consts::FRAC_PI_2).cos())
            .collect();
        dof.set_derivatives(0, &derivs);
    }
    let steps = (T_END / dt).round() as usize;
    assert!((steps as f64 * dt - T_END).abs() < 1e-9 * T_END);
    let mut acc = [0.0];
    for _ in 0..steps {
        dof.predict(dt);
        acc[0] = -OMEGA * OMEGA * dof.x[0];
        dof.correct(dt, &acc);
    }
    (dof.x[0] - (OMEGA * T_END).cos()).abs()
}

/// Orders log2(e(dt)/e(dt/2)) and log2(e(dt/2)/e(dt/4)).
fn measured_orders(scheme: Scheme, dt: f64, analytic_start: bool) -> [f64; 2] {
    let e: Vec<f64> = [dt, dt / 2.0, dt / 4.0]
        .iter()
        .map(|&h| oscillator_error(scheme, h, analytic_start))
        .collect();
    let orders = [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()];
    println!(
        "{scheme:?} analytic_start={analytic_start}: errors at dt={dt}, /2, /4: {:.3e} {:.3e} {:.3e} -> orders {orders:.3?}",
        e[0], e[1], e[2]
    );
    orders
}

#[test]
fn harmonic_oscillator_global_order() {
    // dt = 0.1, 0.05, 0.025 (ωdt ≪ 1, 63–250 steps per period) is in the
    // asymptotic regime for all schemes and keeps Gear5/6 errors (≥ 1e-12) well
    // above round-off, which would flatten the ratio at dt ≲ 0.01.
    let dt = 0.1;
    for (scheme, expected) in [
        (Scheme::Verlet, 2.0),
        (Scheme::Gear4, 4.0),
        (Scheme::Gear5, 5.0),
        (Scheme::Gear6, 5.0),
    ] {
        for order in measured_orders(scheme, dt, true) {
            // docs/experiments.md, Validation: Verlet ≈ 2, Gear 4-value ≈ 4, Gear 5-/6-value ≈ 5, ±0.3.
            assert!(
                (order - expected).abs() <= 0.3,
                "{scheme:?}: measured order {order}, expected {expected} ± 0.3"
            );
        }
    }
    // For the record: starting with zero derivatives above a (what a simulation
    // from rest does) adds a start-up error that lowers the observed order of
    // Gear5/6 at small dt; printed, not asserted.
    for scheme in [Scheme::Gear5, Scheme::Gear6] {
        measured_orders(scheme, dt, false);
        measured_orders(scheme, dt / 4.0, false);
    }
}

#[test]
fn gear_corrector_coefficients_match_the_table() {
    // The order test cannot see every coefficient (Gear6 stays fifth order with
    // c_0 = 3/17), so probe them directly: from rest, a correction with
    // Δ = (a_c − a_p)·dt²/2 = 1 leaves the scaled derivatives r_k = c_k
    // (r_2 = 1), and a later prediction over s·dt gives x = Σ r_k s^k.
    let table: [(Scheme, &[f64]); 3] = [
        // docs/model.md §1.1 (Allen & Tildesley, second-order equations).
        (Scheme::Gear4, &[1.0 / 6.0, 5.0 / 6.0, 1.0, 1.0 / 3.0]),
        (
            Scheme::Gear5,
            &[19.0 / 120.0, 3.0 / 4.0, 1.0, 1.0 / 2.0, 1.0 / 12.0],
        ),
        (
            Scheme::Gear6,
            &[
                3.0 / 16.0,
                251.0 / 360.0,
                1.0,
                11.0 / 18.0,
                1.0 / 6.0,
                1.0 / 60.0,
            ],
        ),
    ];
    let dt = 0.25;
    for (scheme, c) in table {
        let mut dof = Dof::new(scheme, vec![0.0], vec![0.0]);
        dof.predict(dt);
        dof.correct(dt, &[2.0 / (dt * dt)]);
        assert!((dof.x[0] - c[0]).abs() < 1e-15, "{scheme:?} c0");
        assert!((dof.v[0] * dt - c[1]).abs() < 1e-15, "{scheme:?} c1");
        for s in [0.5, 1.0, 2.0, 3.0] {
            let mut probe = dof.clone();
            probe.predict(s * dt);
            let expected: f64 = c
                .iter()
                .enumerate()
                .map(|(k, ck)| ck * s.powi(k as i32))
                .sum();
            // Sums of O(1–100) terms: round-off ~1e-14.
            assert!(
                (probe.x[0] - expected).abs() < 1e-12 * expected.abs(),
                "{scheme:?} s={s}: {} vs {expected}",
                probe.x[0]
            );
        }
    }
}

#[test]
fn constant_acceleration_is_integrated_exactly() {
    // x(t) = x0 + v0 t + g t²/2 is a quadratic: every scheme reproduces it to
    // round-off (Taylor predictor exact, corrector Δ = 0).
    let (x0, v0, g) = (
        DVec3::new(1.0, -2.0, 0.5),
        DVec3::new(0.3, 0.1, -4.0),
        DVec3::new(0.0, 0.0, -9.81),
    );
    let dt = 1e-3;
    for scheme in [Scheme::Verlet, Scheme::Gear4, Scheme::Gear5, Scheme::Gear6] {
        let mut dof = Dof::new(scheme, vec![x0], vec![v0]);
        dof.init_acceleration(&[g]);
        for _ in 0..1000 {
            dof.predict(dt);
            dof.correct(dt, &[g]);
        }
        let t = 1.0;
        let exact = x0 + v0 * t + g * (t * t / 2.0);
        // Round-off of 1000 steps on O(10) numbers: 1e-11 is ~100× the expected drift.
        assert!(
            (dof.x[0] - exact).length() < 1e-11,
            "{scheme:?}: {:?}",
            dof.x[0]
        );
        assert!((dof.v[0] - (v0 + g * t)).length() < 1e-11, "{scheme:?}");
        assert_eq!(dof.a[0], g);
    }
}

#[test]
fn verlet_predicted_velocity_is_the_half_step_one() {
    let mut dof = Dof::new(Scheme::Verlet, vec![0.0], vec![1.0]);
    dof.init_acceleration(&[2.0]);
    dof.predict(0.5);
    // v(dt/2) = 1 + 2·0.25, x(dt) = 0.5·1.5 (kick–drift), exact in binary.
    assert_eq!(dof.v[0], 1.5);
    assert_eq!(dof.x[0], 0.75);
    dof.correct(0.5, &[2.0]);
    assert_eq!(dof.v[0], 2.0);
}

#[test]
fn set_velocity_forgets_higher_derivatives() {
    let mut dof = Dof::new(Scheme::Gear6, vec![0.0], vec![0.0]);
    dof.set_derivatives(0, &[0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
    dof.set_velocity(0, 3.0);
    dof.predict(1.0);
    // With x''' .. x^(5) zeroed only a = 1 and v = 3 remain: x = 3 + 1/2, v = 4.
    assert_eq!(dof.x[0], 3.5);
    assert_eq!(dof.v[0], 4.0);
    assert_eq!(dof.a[0], 1.0);
}

/// Angle of the rotation taking `b` to `a`, in [0, π].
fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let d = a * b.conjugate();
    2.0 * d.xyz().length().atan2(d.w.abs())
}

#[test]
fn free_rigid_rotation() {
    // A sphere spinning freely (M = 0) about a fixed axis: φ'' = 0 in the lab
    // frame (docs/model.md App. B); the orientation after t is exp(½ωt) ⊗ q0.
    let omega = DVec3::new(0.3, -0.5, 0.8);
    let q0 = DQuat::from_xyzw(0.1, 0.7, -0.2, 0.5).normalize();
    let dt = 1e-3;
    let steps = 100_000;
    for scheme in [Scheme::Gear6, Scheme::Gear4, Scheme::Verlet] {
        let mut phi = Dof::new(scheme, vec![DVec3::ZERO], vec![omega]);
        let mut q = q0;
        let mut worst_norm_error: f64 = 0.0;
        for _ in 0..steps {
            phi.predict(dt);
            phi.correct(dt, &[DVec3::ZERO]);
            q = (rotation_from_vector(phi.x[0]) * q).normalize();
            phi.x[0] = DVec3::ZERO;
            worst_norm_error = worst_norm_error.max((q.length() - 1.0).abs());
        }
        let t = steps as f64 * dt;
        let exact = rotation_from_vector(omega * t) * q0;
        let error = angle_between(q, exact);
        println!(
            "{scheme:?}: angle {:.6} rad, error {error:.3e} rad, worst ||q|-1| {worst_norm_error:.1e}",
            omega.length() * t
        );
        // docs/experiments.md, Validation: normalised to 1e-12 over 1e5 steps.
        assert!(worst_norm_error < 1e-12);
        // Constant spin is integrated exactly; 1e5 compositions accumulate only
        // round-off (~1e5 · 1e-16 ≪ 1e-9 rad).
        assert!(error < 1e-9, "{scheme:?}: angle error {error}");
    }
}

#[test]
fn rotation_from_vector_matches_axis_angle() {
    for phi in [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1e-12, 0.0, -2e-12),
        DVec3::new(3e-5, 4e-5, 0.0),
        DVec3::new(1.0e-4, 0.0, 0.0),
        DVec3::new(0.3, -1.2, 2.0),
        DVec3::new(0.0, 7.0, 0.0),
    ] {
        let q = rotation_from_vector(phi);
        let reference = if phi == DVec3::ZERO {
            DQuat::IDENTITY
        } else {
            DQuat::from_axis_angle(phi.normalize(), phi.length())
        };
        // Series and closed form agree to round-off (the series' first omitted
        // term is below 1e-26 at |φ| < 1e-4).
        assert!(
            (q - reference).length() < 1e-15,
            "{phi:?}: {q:?} vs {reference:?}"
        );
        assert!((q.length() - 1.0).abs() < 1e-15);
    }
}

#[test]
fn thread_count_does_not_change_results() {
    // More elements than the serial cut-off, so the rayon path runs.
    let n = 20_000;
    let run = |threads: usize, scheme: Scheme| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let x: Vec<DVec3> = (0..n)
                .map(|i| DVec3::new(i as f64, (i as f64).sin(), 0.1 * i as f64))
                .collect();
            let mut dof = Dof::new(scheme, x, vec![DVec3::ONE; n]);
            let mut acc = vec![DVec3::ZERO; n];
            for _ in 0..50 {
                dof.predict(1e-3);
                for (a, &x) in acc.iter_mut().zip(&dof.x) {
                    *a = -x * x.length() + DVec3::new(x.y.cos(), 0.0, 1.0);
                }
                dof.correct(1e-3, &acc);
            }
            (dof.x, dof.v)
        })
    };
    for scheme in [Scheme::Gear6, Scheme::Verlet] {
        let one = run(1, scheme);
        let four = run(4, scheme);
        let bits = |v: &[DVec3]| {
            v.iter()
                .flat_map(|p| p.to_array())
                .map(f64::to_bits)
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&one.0), bits(&four.0), "{scheme:?} positions");
        assert_eq!(bits(&one.1), bits(&four.1), "{scheme:?} velocities");
    }
}
