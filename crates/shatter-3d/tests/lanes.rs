//! The SIMD beam kernels give the bits of the scalar beam law (`src/lanes.rs`):
//! for single beams with small and large deformations, and for whole impact
//! runs with breaking, whichever kernel the step runs.

mod common;

use glam::{DMat3, DQuat, DVec3};
use shatter_3d::beam::{BeamRest, BeamStiffness, BendingCoefficients, beam_loads_rotated};
use shatter_3d::impact::Impact;
use shatter_3d::lanes::{LoadLanes, M3, Real, RestLanes, StiffnessLanes, V3, beam_loads_lanes};
use shatter_3d::solid::BeamKernel;

/// Deterministic pseudo-random numbers in [-1, 1).
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// One beam's inputs: rest state from a random pair, then a deformation whose
/// rotations are up to `angle` (rad) and stretch up to `stretch`.
struct Case {
    rest: BeamRest,
    stiffness: BeamStiffness,
    x_i: DVec3,
    x_j: DVec3,
    r_i: DMat3,
    r_j: DMat3,
}

fn case(s: &mut u64, angle: f64, stretch: f64) -> Case {
    let mut v = || DVec3::new(noise(s), noise(s), noise(s));
    let l0 = 0.4e-3 * (1.0 + 0.3 * v().x);
    let x_i = v() * 1e-2;
    let x_j = x_i + v().normalize() * l0;
    let q_i = DQuat::from_scaled_axis(v() * 3.0);
    let q_j = DQuat::from_scaled_axis(v() * 3.0);
    let rest = BeamRest::from_current(x_i, x_j, q_i, q_j);
    let coefficients = if v().x > 0.0 {
        BendingCoefficients::HALF_STIFFNESS
    } else {
        BendingCoefficients::timoshenko(0.5 + v().y.abs())
    };
    let stiffness = BeamStiffness::circular(6e9, 2.5e9, 0.5e-3 * l0 / 0.4e-3, l0, coefficients);
    let y_i = x_i + v() * stretch * l0;
    let y_j = x_j + v() * stretch * l0;
    let q_i = DQuat::from_scaled_axis(v() * angle) * q_i;
    let q_j = DQuat::from_scaled_axis(v() * angle) * q_j;
    Case {
        rest,
        stiffness,
        x_i: y_i,
        x_j: y_j,
        r_i: DMat3::from_quat(q_i),
        r_j: DMat3::from_quat(q_j),
    }
}

/// The lane law over `cases` (`T::LANES` of them): per lane, the nine loads
/// and four deformation numbers, and whether the lane is in the series' range.
fn lanes<T: Real>(cases: &[Case]) -> Vec<([f64; 13], bool)> {
    let (loads, ok): (LoadLanes<T>, u32) = beam_loads_lanes(
        &RestLanes::<T>::load(|l| &cases[l].rest),
        &StiffnessLanes::<T>::load(|l| &cases[l].stiffness),
        V3::load(|l| &cases[l].x_i),
        V3::load(|l| &cases[l].x_j),
        &M3::load(|l| &cases[l].r_i),
        &M3::load(|l| &cases[l].r_j),
    );
    let (f, mi, mj) = (loads.force_j, loads.moment_i, loads.moment_j);
    let cols = [
        f.x,
        f.y,
        f.z,
        mi.x,
        mi.y,
        mi.z,
        mj.x,
        mj.y,
        mj.z,
        loads.strain,
        loads.theta_i,
        loads.theta_j,
        loads.energy,
    ];
    let mut rows = vec![[0.0; 13]; T::LANES];
    T::store_rows(&cols, u32::MAX, &mut rows, row);
    rows.into_iter()
        .enumerate()
        .map(|(l, r)| (r, ok & (1 << l) != 0))
        .collect()
}

fn row(r: &mut [f64; 13]) -> &mut [f64; 13] {
    r
}

/// The scalar law's numbers in the order of [`lanes`].
fn scalar(c: &Case) -> [f64; 13] {
    let l = beam_loads_rotated(&c.rest, &c.stiffness, c.x_i, c.x_j, &c.r_i, &c.r_j);
    let [a, b, d] = [l.force_j, l.moment_i, l.moment_j];
    [
        a.x,
        a.y,
        a.z,
        b.x,
        b.y,
        b.z,
        d.x,
        d.y,
        d.z,
        l.strain,
        l.theta_i.length(),
        l.theta_j.length(),
        l.energy,
    ]
}

/// Checks `run` (the lane law over LANES cases) against the scalar law on
/// intact-beam deformations (all in range) and on large ones (some out of
/// range, where only in-range lanes must agree). Returns the in-range count.
fn check(lanes_per_call: usize, run: impl Fn(&[Case]) -> Vec<([f64; 13], bool)>) -> usize {
    let mut s = 11u64;
    let mut in_range = 0;
    // Intact beams rotate by at most ~Θ_th ≈ 0.04 rad and stretch by ~ε_th.
    for (angle, stretch, all_in_range) in
        [(1e-6, 1e-6, true), (0.01, 0.01, true), (0.06, 0.05, false)]
    {
        for _ in 0..400 {
            let cases: Vec<Case> = (0..lanes_per_call)
                .map(|_| case(&mut s, angle, stretch))
                .collect();
            for (c, (got, ok)) in cases.iter().zip(run(&cases)) {
                if all_in_range {
                    assert!(ok, "a small deformation left the series' range");
                }
                if ok {
                    in_range += 1;
                    let want = scalar(c);
                    for (k, (g, w)) in got.iter().zip(want).enumerate() {
                        assert_eq!(g.to_bits(), w.to_bits(), "number {k}: {g:e} vs {w:e}");
                    }
                }
            }
        }
    }
    in_range
}

#[test]
fn one_lane_law_has_the_bits_of_the_scalar_law() {
    let in_range = check(1, lanes::<f64>);
    // Every small case and some of the large ones are in range.
    assert!(in_range > 800 && in_range < 1200, "{in_range}");
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_lanes_have_the_bits_of_the_scalar_law() {
    use shatter_3d::lanes::F64x4;
    if !std::arch::is_x86_feature_detected!("avx2") {
        eprintln!("this CPU has no AVX2: nothing to check");
        return;
    }
    /// [`lanes`] compiled with AVX2, as the solid's kernel is.
    #[target_feature(enable = "avx2")]
    fn avx2(cases: &[Case]) -> Vec<([f64; 13], bool)> {
        lanes::<F64x4>(cases)
    }
    // SAFETY: the CPU has AVX2 (checked above).
    let in_range = check(4, |c| unsafe { avx2(c) });
    assert!(in_range > 3200 && in_range < 4800, "{in_range}");
}

/// A 2 mm sample (about 330 particles) at 120 m/s: beams break.
fn impact() -> Impact {
    common::small_impact(120.0)
}

#[test]
fn every_kernel_runs_the_same_impact() {
    let kernels: Vec<BeamKernel> = BeamKernel::ALL
        .into_iter()
        .filter(|k| k.available())
        .collect();
    let mut runs: Vec<Impact> = kernels
        .iter()
        .map(|&k| {
            let mut run = impact();
            assert!(run.solid.set_beam_kernel(k));
            run
        })
        .collect();
    let mut breaks = 0;
    for _ in 0..1500 {
        for run in &mut runs {
            run.step().unwrap();
        }
        let first = &runs[0];
        breaks += first.solid.events().len();
        for (run, k) in runs.iter().zip(&kernels).skip(1) {
            assert_eq!(
                run.solid.events(),
                first.solid.events(),
                "{}: breaks of step {}",
                k.name(),
                first.solid.step
            );
        }
    }
    assert!(
        breaks > 10,
        "only {breaks} breaks: the test does not break beams"
    );
    let bits = |run: &Impact| {
        let p = &run.solid.particles;
        let x = p.translation.x.iter().flat_map(|v| v.to_array());
        let w = p.rotation.v.iter().flat_map(|v| v.to_array());
        let q = p.orientation.iter().flat_map(|q| q.to_array());
        x.chain(w).chain(q).map(f64::to_bits).collect::<Vec<u64>>()
    };
    for (run, k) in runs.iter().zip(&kernels).skip(1) {
        assert!(
            bits(run) == bits(&runs[0]),
            "{}: the state differs",
            k.name()
        );
    }
}
