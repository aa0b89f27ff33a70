//! The 2D beam law over lanes (`shatter_2d::lanes`) gives the bits of the
//! scalar law, beam by beam and over a whole breaking run, whichever kernel
//! runs (BENCHMARKS.md, "the 2D beam kernel").

use glam::DVec2;
use shatter_2d::beam::{BeamEnd2, BeamMaterial2, BeamRest2, Chord, beam_loads_along};
use shatter_2d::bending::Bend;
use shatter_2d::lanes::{BeamLanes2, EndLanes2, Real, RestLanes2, V2, beam_loads_lanes2};
use shatter_2d::solid::{BeamKernel, beam_damping_loads_along};

mod bars;

const MATERIAL: BeamMaterial2 = BeamMaterial2 {
    youngs_modulus: 1e10,
    shear_modulus: 5e9,
    thickness: 1e-3,
};

/// A small deterministic generator (splitmix64) of numbers in [-1, 1).
struct Numbers(u64);

impl Numbers {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        2.0 * (z >> 11) as f64 / (1u64 << 53) as f64 - 1.0
    }
}

/// One beam: its rest state, and its ends deformed by `size` (a strain and
/// angles of that order), with velocities.
struct Case {
    rest: BeamRest2,
    x: [DVec2; 2],
    phi: [f64; 2],
    v: [DVec2; 2],
    w: [f64; 2],
}

fn case(rng: &mut Numbers, size: f64) -> Case {
    let xi = DVec2::new(rng.next(), rng.next()) * 1e-2;
    let angle = std::f64::consts::PI * rng.next();
    let xj = xi + DVec2::from_angle(angle) * (1e-3 * (1.0 + 0.3 * rng.next()));
    let (pi, pj) = (3.0 * rng.next(), 3.0 * rng.next());
    let rest = BeamRest2::from_current(
        &BeamEnd2 {
            position: xi,
            angle: pi,
        },
        &BeamEnd2 {
            position: xj,
            angle: pj,
        },
        6e-4 * (1.0 + 0.5 * rng.next()),
        &MATERIAL,
    );
    // Deform: stretch the chord, turn it and both ends.
    let turn = size * rng.next();
    let d = DVec2::from_angle(turn).rotate(xj - xi) * (1.0 + size * rng.next());
    Case {
        rest,
        x: [xi, xi + d],
        phi: [pi + turn + size * rng.next(), pj + turn + size * rng.next()],
        v: [
            DVec2::new(rng.next(), rng.next()),
            DVec2::new(rng.next(), rng.next()),
        ],
        w: [1e3 * rng.next(), 1e3 * rng.next()],
    }
}

/// The scalar law as the load loop runs it: loads, then the damping added.
fn scalar(c: &Case, eta: f64) -> ([f64; 4], [f64; 4]) {
    let end = |k: usize| BeamEnd2 {
        position: c.x[k],
        angle: c.phi[k],
    };
    let chord = Chord::between(c.x[0], c.x[1]);
    let l = beam_loads_along(&c.rest, &end(0), &end(1), &chord);
    let mut force = l.force_i;
    let mut torque = [l.torque_i, l.torque_j];
    if eta > 0.0 {
        let (f, ti, tj) =
            beam_damping_loads_along(&c.rest, &chord, (c.v[0], c.w[0]), (c.v[1], c.w[1]), eta);
        force += f;
        torque[0] += ti;
        torque[1] += tj;
    }
    (
        [force.x, force.y, torque[0], torque[1]],
        [l.strain, l.theta_i, l.theta_j, l.energy],
    )
}

/// Lanes of `T` over `cases`, as [`scalar`] per lane: the lanes in range
/// must give the same bits; returns how many were in range.
fn check_lanes<T: Real>(cases: &[Case], eta: f64, lane: impl Fn(T, usize) -> f64) -> usize {
    let n = T::LANES;
    let mut in_range = 0;
    for group in cases.chunks_exact(n) {
        let ends = EndLanes2 {
            x_i: V2::load(|l| &group[l].x[0]),
            x_j: V2::load(|l| &group[l].x[1]),
            phi_i: T::from_fn(|l| group[l].phi[0]),
            phi_j: T::from_fn(|l| group[l].phi[1]),
            v_i: V2::load(|l| &group[l].v[0]),
            v_j: V2::load(|l| &group[l].v[1]),
            w_i: T::from_fn(|l| group[l].w[0]),
            w_j: T::from_fn(|l| group[l].w[1]),
        };
        let (out, ok): (BeamLanes2<T>, u32) =
            beam_loads_lanes2(&RestLanes2::load(|l| &group[l].rest), &ends, eta);
        for (l, c) in group.iter().enumerate() {
            if ok & (1 << l) == 0 {
                continue;
            }
            in_range += 1;
            let (load, state) = scalar(c, eta);
            for (q, (a, b)) in out.load.iter().zip(load).enumerate() {
                assert_eq!(lane(*a, l).to_bits(), b.to_bits(), "load {q}, lane {l}");
            }
            for (q, (a, b)) in out.state.iter().zip(state).enumerate() {
                assert_eq!(lane(*a, l).to_bits(), b.to_bits(), "state {q}, lane {l}");
            }
        }
    }
    in_range
}

fn cases() -> Vec<Case> {
    let mut rng = Numbers(7);
    // Tiny (below 2⁻²⁷: the sine itself), intact-size, and out-of-range
    // (|sin ψ| > 1/32, or end angles past ±π: recomputed by the scalar law).
    [1e-10, 1e-3, 2e-2, 0.5, 3.0]
        .into_iter()
        .flat_map(|size| (0..240).map(move |_| size))
        .map(|size| case(&mut rng, size))
        .collect()
}

#[test]
fn f64_lanes_give_the_scalar_bits() {
    let cases = cases();
    for eta in [0.0, 2e-7] {
        let in_range = check_lanes::<f64>(&cases, eta, |x, _| x);
        // The small deformations are in range, the large ones mostly not.
        assert!(in_range >= 700 && in_range < cases.len(), "{in_range}");
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_lanes_give_the_scalar_bits() {
    if !BeamKernel::Avx2.available() {
        eprintln!("no AVX2 on this CPU: nothing to check");
        return;
    }
    #[target_feature(enable = "avx2")]
    fn run(cases: &[Case], eta: f64) -> usize {
        use shatter_2d::lanes::F64x4;
        check_lanes::<F64x4>(cases, eta, |x, l| {
            let mut out = [[0.0; 1]; 4];
            F64x4::store_rows(&[x], 0b1111, &mut out, |r| r);
            out[l][0]
        })
    }
    let cases = cases();
    for eta in [0.0, 2e-7] {
        // SAFETY: AVX2 is available (checked above).
        let in_range = unsafe { run(&cases, eta) };
        assert!(in_range >= 700 && in_range < cases.len(), "{in_range}");
    }
}

/// A small bar loaded fast until it breaks, with the given kernel: the break
/// events and the final positions' bits.
fn breaking_run(kernel: BeamKernel) -> (Vec<String>, Vec<u64>) {
    let mut cfg = bars::small_bar();
    cfg.run.max_time = 3.0e-4;
    let mut bend = Bend::new(&cfg).unwrap();
    assert!(bend.solid.set_beam_kernel(kernel));
    let mut events = Vec::new();
    while bend.stop_reason().is_none() {
        bend.step().unwrap();
        events.extend(bend.solid.events().iter().map(|e| format!("{e:?}")));
    }
    let bits = bend
        .solid
        .polygons
        .translation
        .x
        .iter()
        .flat_map(|x| [x.x.to_bits(), x.y.to_bits()])
        .collect();
    (events, bits)
}

#[test]
fn every_kernel_gives_the_same_run() {
    let (events, bits) = breaking_run(BeamKernel::Scalar);
    assert!(!events.is_empty(), "the test should see breaks");
    for kernel in BeamKernel::ALL.into_iter().filter(|k| k.available()) {
        let (e, b) = breaking_run(kernel);
        assert_eq!(e, events, "{}", kernel.name());
        assert!(b == bits, "positions differ with {}", kernel.name());
    }
}
