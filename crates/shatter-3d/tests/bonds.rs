//! The beam network (docs/experiments.md, Validation "3D geometry": Delaunay bonds).

use glam::{DMat3, DVec3};
use shatter_3d::bonds::{
    SOURCE_BOND_LENGTH_RATIO, bond_pairs, delaunay_edges, delaunay_tetrahedra, mean_coordination,
};
use shatter_3d::packing::{Packing, PackingParams, bimodal_sphere_packing};
use std::collections::{BTreeSet, HashMap};
use std::time::Instant;

/// The source's 22013-particle sample has 135948 beams (docs/model.md §3.3).
const SOURCE_COORDINATION: f64 = 2.0 * 135948.0 / 22013.0;

/// A small standard packing (R = 2 mm, ~330 particles).
fn small_packing() -> Packing {
    bimodal_sphere_packing(&PackingParams::standard(2.0e-3, 21))
}

/// Centre and squared radius of the sphere through four points (the
/// perpendicular-bisector equations 2(b − a)·c = |b|² − |a|², solved by
/// Cramer's rule via glam's inverse), relative to `a` for accuracy.
fn circumsphere(p: [DVec3; 4]) -> (DVec3, f64) {
    let [a, b, c, d] = p.map(|x| x - p[0]);
    let m = DMat3::from_cols(b, c, d).transpose() * 2.0;
    let rhs = DVec3::new(b.length_squared(), c.length_squared(), d.length_squared());
    let centre = m.inverse() * rhs;
    (centre + p[0], (centre - a).length_squared())
}

fn signed_volume(p: [DVec3; 4]) -> f64 {
    (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) / 6.0
}

#[test]
fn tetrahedra_have_empty_circumspheres_and_tile_the_hull() {
    let packing = small_packing();
    let x = &packing.positions;
    let tetrahedra = delaunay_tetrahedra(x);
    println!("{} points, {} tetrahedra", x.len(), tetrahedra.len());
    assert!(
        tetrahedra.len() > 3 * x.len(),
        "a 3D tetrahedralisation has ~6.5 per point"
    );

    let mut faces: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (t, tet) in tetrahedra.iter().enumerate() {
        let p = tet.map(|i| x[i as usize]);
        let volume = signed_volume(p).abs();
        // Non-degenerate: the mean tetrahedron has volume ~V/(6.5 N) ≈ 0.01 mm³.
        assert!(
            volume > 1e-9 * 1e-9,
            "tetrahedron {tet:?} is flat: {volume}"
        );
        let (centre, radius2) = circumsphere(p);
        for (k, point) in x.iter().enumerate() {
            if tet.contains(&(k as u32)) {
                continue;
            }
            // Strictly inside with a relative tolerance of 1e-9 on ρ², far
            // below the packing's positional randomness, far above rounding.
            let d2 = point.distance_squared(centre);
            assert!(
                d2 >= radius2 * (1.0 - 1e-9),
                "point {k} inside the circumsphere of {tet:?}: {d2} < {radius2}"
            );
        }
        for skip in 0..4 {
            let mut face: Vec<u32> = (0..4).filter(|&a| a != skip).map(|a| tet[a]).collect();
            face.sort_unstable();
            faces
                .entry([face[0], face[1], face[2]])
                .or_default()
                .push(t);
        }
    }

    // A tetrahedralisation of the convex hull: every face is shared by two
    // tetrahedra, or by one if it is a hull face, i.e. all points on one side.
    let mut hull_faces = 0;
    for (face, owners) in &faces {
        assert!(
            owners.len() <= 2,
            "face {face:?} in {} tetrahedra",
            owners.len()
        );
        if owners.len() == 1 {
            hull_faces += 1;
            let [a, b, c] = face.map(|i| x[i as usize]);
            let normal = (b - a).cross(c - a);
            let sides: Vec<f64> = x.iter().map(|p| normal.dot(*p - a)).collect();
            let scale = normal.length() * 1e-9;
            let above = sides.iter().any(|&s| s > scale);
            let below = sides.iter().any(|&s| s < -scale);
            assert!(!(above && below), "open face {face:?} is not on the hull");
        }
    }
    println!("{} faces, {hull_faces} on the hull", faces.len());

    // The edges are exactly those of the tetrahedra.
    let mut expected = BTreeSet::new();
    for tet in &tetrahedra {
        for a in 0..4 {
            for b in a + 1..4 {
                expected.insert((tet[a].min(tet[b]), tet[a].max(tet[b])));
            }
        }
    }
    let edges = delaunay_edges(x);
    assert_eq!(edges, expected.into_iter().collect::<Vec<_>>());
}

#[test]
fn bonds_are_the_short_delaunay_edges() {
    let packing = small_packing();
    let (x, r) = (&packing.positions, &packing.radii);
    let edges: BTreeSet<(u32, u32)> = delaunay_edges(x).into_iter().collect();
    for ratio in [1.0, 1.2, 1.4, f64::INFINITY] {
        let bonds = bond_pairs(&packing, ratio);
        assert!(bonds.windows(2).all(|w| w[0] < w[1]), "sorted, unique");
        let short: Vec<(u32, u32)> = edges
            .iter()
            .copied()
            .filter(|&(i, j)| {
                let (i, j) = (i as usize, j as usize);
                x[i].distance(x[j]) <= ratio * (r[i] + r[j])
            })
            .collect();
        assert_eq!(bonds, short, "ratio {ratio}");
    }
    assert_eq!(bond_pairs(&packing, f64::INFINITY).len(), edges.len());
}

#[test]
fn bonds_per_interior_particle_in_the_expected_range() {
    let packing = bimodal_sphere_packing(&PackingParams::standard(3.5e-3, 1));
    for ratio in [SOURCE_BOND_LENGTH_RATIO, f64::INFINITY] {
        let bonds = bond_pairs(&packing, ratio);
        let mut degree = vec![0usize; packing.len()];
        for &(i, j) in &bonds {
            degree[i as usize] += 1;
            degree[j as usize] += 1;
        }
        let interior: Vec<usize> = (0..packing.len())
            .filter(|&i| packing.positions[i].length() < 3.5e-3 - 1.0e-3)
            .map(|i| degree[i])
            .collect();
        let (lo, hi) = (
            interior.iter().min().unwrap(),
            interior.iter().max().unwrap(),
        );
        let mean = interior.iter().sum::<usize>() as f64 / interior.len() as f64;
        println!("ratio {ratio}: interior degree {lo}..{hi}, mean {mean:.2}");
        // Delaunay graphs of random 3D packings: degrees ~8–25 about a mean of
        // 13–15 (the Poisson point process has 15.54; denser packings less).
        assert!(*lo >= 6 && *hi <= 25, "degrees {lo}..{hi}");
        assert!((10.0..16.0).contains(&mean), "mean degree {mean}");
    }
}

#[test]
fn coordination_of_the_22k_sample_matches_the_source() {
    let start = Instant::now();
    let packing = bimodal_sphere_packing(&PackingParams::standard(8.12e-3, 1));
    let packing_time = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let edges = delaunay_edges(&packing.positions);
    let delaunay_time = start.elapsed().as_secs_f64();
    println!(
        "{} particles (packing {packing_time:.2} s), {} Delaunay edges in {delaunay_time:.3} s",
        packing.len(),
        edges.len()
    );
    let n = packing.len();
    println!(
        "all Delaunay edges: coordination {:.3}",
        mean_coordination(n, &edges)
    );
    let (x, r) = (&packing.positions, &packing.radii);
    let mut gaps: Vec<f64> = edges
        .iter()
        .map(|&(i, j)| {
            let (i, j) = (i as usize, j as usize);
            x[i].distance(x[j]) / (r[i] + r[j])
        })
        .collect();
    gaps.sort_unstable_by(f64::total_cmp);
    // The ratio at which the number of beams equals the source's 135948/22013 per particle.
    let wanted = (0.5 * SOURCE_COORDINATION * n as f64).round() as usize;
    println!(
        "ratio for the source's coordination {SOURCE_COORDINATION:.3}: {:.4}",
        gaps[wanted - 1]
    );
    for ratio in [
        1.1,
        1.2,
        1.3,
        1.35,
        1.4,
        1.45,
        1.5,
        SOURCE_BOND_LENGTH_RATIO,
    ] {
        let bonds = gaps.partition_point(|&g| g <= ratio);
        println!(
            "ratio {ratio}: {bonds} bonds, coordination {:.3}",
            mean_coordination(n, &vec![(0, 0); bonds])
        );
    }
    let bonds = bond_pairs(&packing, SOURCE_BOND_LENGTH_RATIO);
    let z = mean_coordination(n, &bonds);
    println!("SOURCE_BOND_LENGTH_RATIO = {SOURCE_BOND_LENGTH_RATIO}: coordination {z:.3}");
    // Source: 12.35. Seeds 1–5 give 12.33–12.38 at 1.43; ±0.1 is three times
    // that spread (one hundredth in the ratio moves z by ~0.15).
    assert!((z - SOURCE_COORDINATION).abs() < 0.1, "coordination {z}");
    // Well under a second or two in an optimised build, even on a loaded machine.
    assert!(delaunay_time < 5.0, "Delaunay took {delaunay_time} s");
}
