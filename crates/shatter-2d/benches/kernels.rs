//! Criterion benchmarks of the 2D kernels and of one time step of the default
//! bending bar (50 × 25 cells). `shatter bench bend` measures the thesis bar
//! (200 × 100); these track the pieces.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use shatter_2d::beam::{BeamEnd2, BeamMaterial2, BeamRest2, beam_loads};
use shatter_2d::bending::Bend;
use shatter_2d::config::BendConfig;
use shatter_2d::overlap::{
    BodyState2, ContactLaw2, CrossingEdges, OverlapScratch, polygon_contact_cached,
    polygon_contact_in,
};
use shatter_2d::polygon::{Bounded, ConvexPolygon, Tolerances};
use shatter_2d::solid::{axis_separates, separating_axis};
use shatter_2d::voronoi::{JitteredLattice, Tessellation};
use shatter_core::rng::Streams;
use std::hint::black_box;

/// Voronoi neighbours of a 40 × 20 bar, j moved toward i by `shift` of the
/// centroid distance: > 0 overlapping (compressed), < 0 apart (stretched).
fn neighbour_pairs(shift: f64) -> Vec<(ConvexPolygon, ConvexPolygon)> {
    let lattice = JitteredLattice::new(40, 20, 1e-3, 0.8).expect("valid lattice");
    let t = Tessellation::generate(&lattice, &Streams::new(1), &Tolerances::default())
        .expect("tessellation");
    t.edges
        .iter()
        .map(|e| {
            let (a, b) = (&t.cells[e.i], &t.cells[e.j]);
            let d = b.centroid() - a.centroid();
            (a.clone(), b.translated(-shift * d))
        })
        .collect()
}

fn kernels(c: &mut Criterion) {
    let material = BeamMaterial2 {
        youngs_modulus: 1e10,
        shear_modulus: 5e9,
        thickness: 1e-3,
    };
    let end = |x: f64, y: f64, angle: f64| BeamEnd2 {
        position: DVec2::new(x, y),
        angle,
    };
    let beams: Vec<(BeamRest2, BeamEnd2, BeamEnd2)> = (0..4096)
        .map(|k| {
            let x = k as f64 * 1e-3;
            let rest = BeamRest2::from_current(
                &end(x, 0.0, 0.0),
                &end(x + 1e-3, 2e-4, 0.0),
                8e-4,
                &material,
            );
            let turn = 1e-4 * (k % 7) as f64;
            (rest, end(x, 1e-7, turn), end(x + 1.0002e-3, 2e-4, -turn))
        })
        .collect();
    c.bench_function("beam_loads x4096", |b| {
        b.iter(|| {
            let mut acc = DVec2::ZERO;
            for (rest, i, j) in &beams {
                let l = beam_loads(rest, i, j);
                acc += l.force_i + DVec2::splat(l.torque_i);
            }
            black_box(acc)
        })
    });

    let law = ContactLaw2 {
        youngs_modulus: 1e10,
        thickness: 1e-3,
        normal_damping: 1e5,
        tangential_damping: 1e5,
        friction_coefficient: 0.3,
        friction: true,
    };
    let body = |p: &ConvexPolygon| BodyState2 {
        centroid: p.centroid(),
        velocity: DVec2::new(0.01, 0.0),
        angular_velocity: 1.0,
        mass: 3e-6,
        equivalent_diameter: p.equivalent_diameter(),
    };
    let tolerances = Tolerances::default();
    let compressed = neighbour_pairs(1e-3);
    let bodies: Vec<(BodyState2, BodyState2)> =
        compressed.iter().map(|(a, b)| (body(a), body(b))).collect();
    let mut scratch = OverlapScratch::new();
    let per_pair = format!(
        "polygon_contact, overlapping neighbours x{}",
        compressed.len()
    );
    c.bench_function(&per_pair, |b| {
        b.iter(|| {
            let mut area = 0.0;
            for ((i, j), (bi, bj)) in compressed.iter().zip(&bodies) {
                let (i, j) = (Bounded::new(i.vertices()), Bounded::new(j.vertices()));
                if let Some((g, _)) =
                    polygon_contact_in(&mut scratch, i, j, bi, bj, &law, &tolerances)
                {
                    area += g.area;
                }
            }
            black_box(area)
        })
    });

    // The same pairs from the crossing edges of a first (clipped) evaluation,
    // as in every step after the first of a run.
    let mut edges = vec![CrossingEdges::UNKNOWN; compressed.len()];
    let per_pair = format!(
        "polygon_contact from the last step's crossing edges, overlapping neighbours x{}",
        compressed.len()
    );
    c.bench_function(&per_pair, |b| {
        b.iter(|| {
            let mut area = 0.0;
            for (((i, j), (bi, bj)), edges) in compressed.iter().zip(&bodies).zip(&mut edges) {
                let (i, j) = (Bounded::new(i.vertices()), Bounded::new(j.vertices()));
                if let Some((g, _)) =
                    polygon_contact_cached(&mut scratch, i, j, bi, bj, &law, &tolerances, edges)
                {
                    area += g.area;
                }
            }
            black_box(area)
        })
    });

    let apart = neighbour_pairs(-1e-3);
    let margin = 1e-15;
    let hints: Vec<u8> = apart
        .iter()
        .map(|(i, j)| separating_axis(i.vertices(), j.vertices(), margin).expect("apart"))
        .collect();
    let per_pair = format!("separating axis, neighbours apart x{}", apart.len());
    c.bench_function(&per_pair, |b| {
        b.iter(|| {
            let mut found = 0;
            for (i, j) in &apart {
                found += usize::from(separating_axis(i.vertices(), j.vertices(), margin).is_some());
            }
            black_box(found)
        })
    });
    let per_pair = format!(
        "last step's separating axis, neighbours apart x{}",
        apart.len()
    );
    c.bench_function(&per_pair, |b| {
        b.iter(|| {
            let mut found = 0;
            for ((i, j), &hint) in apart.iter().zip(&hints) {
                found += usize::from(axis_separates(i.vertices(), j.vertices(), hint, margin));
            }
            black_box(found)
        })
    });
}

/// One step of the default bar, loaded: after 3000 steps from rest the
/// compression wave has crossed the bar and ~40 % of the candidate pairs
/// overlap (as in a run).
fn bend_step(c: &mut Criterion) {
    let mut bend = Bend::new(&BendConfig::default()).expect("default config");
    for _ in 0..3000 {
        bend.step().expect("stable");
    }
    let mut group = c.benchmark_group("bend 50x25");
    group.sample_size(20);
    group.bench_function("step", |b| b.iter(|| bend.step().expect("stable")));
    group.finish();
}

criterion_group!(benches, kernels, bend_step);
criterion_main!(benches);
