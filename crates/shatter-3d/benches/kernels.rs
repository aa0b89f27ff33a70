//! Criterion benchmarks of the 3D kernels and of one full time step of the
//! default impact sample (R = 3.5 mm). `shatter bench impact` measures the
//! 22k-particle sample; these track the pieces.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DQuat, DVec3};
use shatter_3d::beam::{BeamRest, BeamStiffness, BendingCoefficients, beam_loads};
use shatter_3d::bonds::bond_pairs;
use shatter_3d::config::ImpactConfig;
use shatter_3d::contact::{ContactLaw, SphereState, sphere_sphere};
use shatter_3d::impact::{Impact, packing_params};
use shatter_3d::packing::bimodal_sphere_packing;
use shatter_3d::solid::BeamKernel;
use std::hint::black_box;

fn kernels(c: &mut Criterion) {
    let n = 4096;
    let dir = DVec3::new(0.3, 0.2, 0.35).normalize();
    let cases: Vec<(BeamRest, DVec3, DVec3, DQuat, DQuat)> = (0..n)
        .map(|k| {
            let x_i = DVec3::new(k as f64 * 1e-3, 0.0, 0.0);
            let x_j = x_i + dir * 5e-4;
            let rest = BeamRest::from_current(x_i, x_j, DQuat::IDENTITY, DQuat::IDENTITY);
            let q_i = DQuat::from_rotation_x(1e-3 * (k % 7) as f64);
            let q_j = DQuat::from_rotation_y(2e-3);
            (rest, x_i, x_i + dir * 5.001e-4, q_i, q_j)
        })
        .collect();
    let k = BeamStiffness::circular(6e9, 6e9, 5e-4, 5e-4, BendingCoefficients::EULER_BERNOULLI);
    c.bench_function("beam_loads x4096", |b| {
        b.iter(|| {
            let mut acc = DVec3::ZERO;
            for (rest, a, bb, qa, qb) in &cases {
                let l = beam_loads(rest, &k, *a, *bb, *qa, *qb);
                acc += l.force_j + l.moment_i;
            }
            black_box(acc)
        })
    });
    let law = ContactLaw {
        normal_damping: 0.25,
        tangential_damping: 0.05,
        friction_coefficient: 1.0,
        friction: true,
    };
    let s = |x: f64, v: f64| SphereState {
        position: DVec3::new(x, 0.0, 0.0),
        velocity: DVec3::new(v, 0.1, 0.0),
        spin: DVec3::new(0.0, 0.0, 10.0),
        radius: 2.5e-4,
        mass: 2e-7,
    };
    let (a, b2) = (s(0.0, 1.0), s(4.9e-4, -1.0));
    c.bench_function("sphere_sphere", |b| {
        b.iter(|| black_box(sphere_sphere(black_box(&a), black_box(&b2), 1.5e9, &law)))
    });
}

fn impact_step(c: &mut Criterion) {
    let cfg = ImpactConfig::default();
    let packing = bimodal_sphere_packing(&packing_params(&cfg));
    let bonds = bond_pairs(&packing, cfg.sample.bond_length_ratio);
    let mut impact = Impact::new(&cfg, packing, &bonds);
    for _ in 0..100 {
        impact.step().expect("stable");
    }
    let mut group = c.benchmark_group("impact R=3.5mm");
    group.sample_size(20);
    // One step with each beam kernel this CPU runs (the same bits; `src/lanes.rs`).
    for kernel in BeamKernel::ALL.into_iter().filter(|k| k.available()) {
        impact.solid.set_beam_kernel(kernel);
        group.bench_function(format!("step {}", kernel.name()), |b| {
            b.iter(|| impact.step().expect("stable"))
        });
    }
    group.finish();
}

criterion_group!(benches, kernels, impact_step);
criterion_main!(benches);
