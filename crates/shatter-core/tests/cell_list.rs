//! The cell-list neighbour list against brute force (docs/architecture.md,
//! "Dependencies"): uniform, bimodal and spread-out clouds, rebuild logic, determinism.

use shatter_core::cell_list::NeighbourList;
use shatter_core::math::DVec3;
use shatter_core::rng::{Streams, Xoshiro256PlusPlus, uniform01};

fn brute_force(positions: &[DVec3], radii: &[f64], skin: f64) -> Vec<(u32, u32)> {
    let mut pairs = Vec::new();
    for i in 0..positions.len() {
        for j in i + 1..positions.len() {
            let range = radii[i] + radii[j] + skin;
            if (positions[j] - positions[i]).length_squared() < range * range {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    pairs
}

fn point_in_box(rng: &mut Xoshiro256PlusPlus, side: f64) -> DVec3 {
    DVec3::new(uniform01(rng), uniform01(rng), uniform01(rng)) * side
}

fn check(positions: &[DVec3], radii: &[f64], skin: f64, what: &str) -> NeighbourList {
    let mut list = NeighbourList::new(skin);
    list.build(positions, radii);
    let expected = brute_force(positions, radii, skin);
    println!(
        "{what}: {} points, {} pairs, grid {:?}",
        positions.len(),
        expected.len(),
        list.grid_dims()
    );
    assert!(
        !expected.is_empty() || positions.len() < 2,
        "{what}: test has no pairs"
    );
    assert_eq!(list.pairs, expected, "{what}");
    list
}

#[test]
fn uniform_cloud_matches_brute_force() {
    let mut rng = Streams::new(3).stream("cells-uniform");
    let positions: Vec<DVec3> = (0..3000).map(|_| point_in_box(&mut rng, 10.0)).collect();
    let radii = vec![0.25; positions.len()];
    check(&positions, &radii, 0.1, "uniform");
}

#[test]
fn bimodal_radii_match_brute_force() {
    // 1:1 mixture of radii 0.2 and 0.4 (size ratio 2, as in the packings).
    let mut rng = Streams::new(4).stream("cells-bimodal");
    let positions: Vec<DVec3> = (0..2500).map(|_| point_in_box(&mut rng, 8.0)).collect();
    let radii: Vec<f64> = (0..positions.len())
        .map(|i| if i % 2 == 0 { 0.2 } else { 0.4 })
        .collect();
    check(&positions, &radii, 0.05, "bimodal");
}

#[test]
fn spread_out_cloud_matches_brute_force_with_a_capped_grid() {
    // A dense core with fragments flown far away: the bounding box is ~1e4 times
    // the cell size per axis, so the grid must be capped (≤ 8 N cells).
    let mut rng = Streams::new(5).stream("cells-spread");
    let mut positions: Vec<DVec3> = (0..2000).map(|_| point_in_box(&mut rng, 5.0)).collect();
    for k in 0..40 {
        let far = point_in_box(&mut rng, 2.0e3) - DVec3::splat(1.0e3);
        positions.push(far);
        positions.push(far + DVec3::new(0.3, 0.0, 0.1 * k as f64 / 40.0)); // a touching pair
    }
    let radii: Vec<f64> = (0..positions.len())
        .map(|i| if i % 3 == 0 { 0.3 } else { 0.15 })
        .collect();
    let list = check(&positions, &radii, 0.02, "spread");
    let [nx, ny, nz] = list.grid_dims();
    assert!(
        nx * ny * nz <= 8 * positions.len(),
        "grid not capped: {:?}",
        list.grid_dims()
    );
}

#[test]
fn degenerate_inputs() {
    check(&[], &[], 0.1, "empty");
    check(&[DVec3::ONE], &[0.5], 0.1, "single");
    // Coincident points and a flat (2D) layer.
    let positions = vec![
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::new(0.5, 0.0, 0.0),
        DVec3::new(5.0, 0.0, 0.0),
    ];
    check(&positions, &[0.3; 4], 0.0, "coincident and collinear");
    let flat: Vec<DVec3> = (0..400)
        .map(|i| DVec3::new((i % 20) as f64, (i / 20) as f64, 0.0))
        .collect();
    check(&flat, &vec![0.45; 400], 0.2, "square lattice in a plane");
    // Zero radii and zero skin: no pair can be in range.
    let mut list = NeighbourList::new(0.0);
    list.build(&flat, &[0.0; 400]);
    assert!(list.pairs.is_empty());
}

#[test]
fn rebuild_on_half_skin_and_buffer_reuse() {
    let mut rng = Streams::new(6).stream("cells-rebuild");
    let skin = 0.1;
    let mut positions: Vec<DVec3> = (0..1500).map(|_| point_in_box(&mut rng, 6.0)).collect();
    let radii = vec![0.2; positions.len()];
    let mut list = NeighbourList::new(skin);
    assert!(list.needs_rebuild(&positions), "never built");
    list.build(&positions, &radii);
    assert!(!list.needs_rebuild(&positions));
    positions[17].x += 0.49 * skin;
    assert!(!list.needs_rebuild(&positions), "moved less than skin/2");
    // While nobody moved more than skin/2, every touching pair is in the list.
    let touching = brute_force(&positions, &radii, 0.0);
    assert!(touching.iter().all(|p| list.pairs.binary_search(p).is_ok()));
    positions[17].x += 0.02 * skin;
    assert!(list.needs_rebuild(&positions), "moved more than skin/2");
    assert!(list.needs_rebuild(&positions[..100]), "count changed");
    // Rebuilding with other points into the same buffers gives the new answer.
    let moved: Vec<DVec3> = positions
        .iter()
        .map(|&x| x * 1.1 + DVec3::splat(-3.0))
        .collect();
    list.build(&moved, &radii);
    assert_eq!(list.pairs, brute_force(&moved, &radii, skin));
    list.build(&positions[..700], &radii[..700]);
    assert_eq!(
        list.pairs,
        brute_force(&positions[..700], &radii[..700], skin)
    );
}

#[test]
fn thread_count_does_not_change_the_pairs() {
    // Several work items (1024 points each), built on 1 and on 4 threads.
    let mut rng = Streams::new(8).stream("cells-threads");
    let positions: Vec<DVec3> = (0..9000).map(|_| point_in_box(&mut rng, 16.0)).collect();
    let radii: Vec<f64> = (0..positions.len())
        .map(|i| 0.2 + 0.2 * (i % 2) as f64)
        .collect();
    let build = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut list = NeighbourList::new(0.05);
            list.build(&positions, &radii);
            list.pairs
        })
    };
    let one = build(1);
    assert_eq!(one, build(4));
    assert_eq!(one, brute_force(&positions, &radii, 0.05));
}
