//! The jittered Voronoi tessellation (docs/model.md §2.1; docs/experiments.md, Validation "2D geometry
//! and forces"): the square lattice at a = 0, a tiling for any a, consistent
//! shared edges, agreement with an independent Delaunay triangulation (spade),
//! and thread-count determinism.

use glam::DVec2;
use shatter_2d::polygon::{Tolerances, is_convex_ccw};
use shatter_2d::voronoi::{CellEdge, JitteredLattice, Tessellation, VoronoiError, tessellate};
use shatter_core::rng::Streams;
use spade::{DelaunayTriangulation, Point2, Triangulation};
use std::collections::{BTreeMap, BTreeSet};

fn tessellation(columns: usize, rows: usize, l: f64, a: f64, seed: u64) -> Tessellation {
    let lattice = JitteredLattice::new(columns, rows, l, a).unwrap();
    Tessellation::generate(&lattice, &Streams::new(seed), &Tolerances::default()).unwrap()
}

/// The cell as a set of vertices, for comparisons independent of the start vertex.
fn vertex_set(vertices: &[DVec2]) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = vertices.iter().map(|p| (p.x, p.y)).collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

#[test]
fn zero_disorder_gives_the_square_lattice_exactly() {
    // With l_p = 1 every seed, bisector and corner is a dyadic number: the cells
    // must be the unit squares bit for bit, and the four-fold corners give no
    // diagonal edge.
    let (columns, rows) = (7, 5);
    let t = tessellation(columns, rows, 1.0, 0.0, 3);
    for (k, cell) in t.cells.iter().enumerate() {
        let (c, r) = t.lattice.cell(k);
        let (x, y) = (c as f64, r as f64);
        assert_eq!(
            vertex_set(cell.vertices()),
            vertex_set(&[
                DVec2::new(x, y),
                DVec2::new(x + 1.0, y),
                DVec2::new(x + 1.0, y + 1.0),
                DVec2::new(x, y + 1.0)
            ]),
            "cell {k}"
        );
    }
    assert_eq!(t.edges.len(), 2 * columns * rows - columns - rows);
    for e in &t.edges {
        let ((ci, ri), (cj, rj)) = (t.lattice.cell(e.i), t.lattice.cell(e.j));
        assert_eq!(ci.abs_diff(cj) + ri.abs_diff(rj), 1, "only side neighbours");
        assert_eq!(e.length, 1.0);
    }
}

#[test]
fn zero_disorder_in_millimetres_is_the_lattice_to_round_off() {
    // l_p = 1 mm: coordinates are no longer dyadic; 1e-12 l_p is a few ulps.
    let l = 1e-3;
    let t = tessellation(6, 4, l, 0.0, 9);
    for (k, cell) in t.cells.iter().enumerate() {
        let (c, r) = t.lattice.cell(k);
        assert_eq!(cell.vertices().len(), 4, "cell {k}");
        let (lo, hi) = cell.bounds();
        assert!(lo.distance(DVec2::new(c as f64 * l, r as f64 * l)) < 1e-12 * l);
        assert!(hi.distance(DVec2::new((c + 1) as f64 * l, (r + 1) as f64 * l)) < 1e-12 * l);
    }
    assert_eq!(t.edges.len(), 2 * 6 * 4 - 6 - 4);
    assert!(t.edges.iter().all(|e| (e.length - l).abs() < 1e-12 * l));
}

#[test]
fn cells_are_convex_and_tile_the_rectangle() {
    for (a, seed) in [(0.3, 1), (0.8, 2), (1.0, 3), (1.0, 4)] {
        let l = 1e-3;
        let t = tessellation(40, 20, l, a, seed);
        let tol = Tolerances::default();
        let mut total = 0.0;
        for (k, cell) in t.cells.iter().enumerate() {
            assert!(is_convex_ccw(cell.vertices(), l, &tol), "cell {k} a = {a}");
            assert!(cell.contains(t.seeds[k]), "cell {k} holds its seed");
            total += cell.area();
        }
        // docs/experiments.md, Validation: areas sum to L × L_c within 1e-9 relative.
        let sample = t.lattice.width() * t.lattice.height();
        assert!(
            (total - sample).abs() <= 1e-9 * sample,
            "a = {a}: {total} vs {sample}"
        );
        assert!(t.max_rings <= 3);
    }
}

#[test]
fn every_shared_edge_is_seen_from_both_sides() {
    let l = 1e-3;
    let tol = Tolerances::default();
    for (a, seed) in [(0.5, 11), (0.8, 12), (1.0, 13)] {
        let t = tessellation(30, 15, l, a, seed);
        // Every edge of every cell tagged with a neighbour, keyed (cell, neighbour).
        let mut seen: BTreeMap<(usize, usize), (f64, [DVec2; 2])> = BTreeMap::new();
        for (i, (cell, tags)) in t.cells.iter().zip(&t.cell_edges).enumerate() {
            let v = cell.vertices();
            assert_eq!(v.len(), tags.len());
            for (k, tag) in tags.iter().enumerate() {
                if let CellEdge::Neighbour(j) = *tag {
                    let ends = [v[k], v[(k + 1) % v.len()]];
                    let length = ends[0].distance(ends[1]);
                    assert!(seen.insert((i, j), (length, ends)).is_none());
                }
            }
        }
        for e in &t.edges {
            assert!(e.i < e.j && e.length > tol.min_edge * l);
            let (length, ends) = seen[&(e.j, e.i)];
            // Both sides clip the same bisector by the same lines: equal to round-off.
            assert!((length - e.length).abs() < 1e-12 * l, "{e:?} vs {length}");
            // Counter-clockwise in j means the reverse order of i.
            assert!(ends[0].distance(e.endpoints[1]) < 1e-12 * l);
            assert!(ends[1].distance(e.endpoints[0]) < 1e-12 * l);
        }
        // Conversely every tagged edge above the tolerance is listed.
        let listed: BTreeSet<(usize, usize)> = t.edges.iter().map(|e| (e.i, e.j)).collect();
        for (&(i, j), &(length, _)) in &seen {
            if length > 10.0 * tol.min_edge * l {
                assert!(
                    listed.contains(&(i.min(j), i.max(j))),
                    "edge {i}-{j} of {length}"
                );
            }
        }
    }
}

/// The Voronoi diagram as the dual of spade's Delaunay triangulation: for every
/// Delaunay edge (i, j), the segment between the circumcentres of its two
/// triangles (a ray on the hull), clipped to the sample; and, for cells away from
/// the outline, the cell polygon from the circumcentres around the seed.
struct SpadeVoronoi {
    edge_lengths: BTreeMap<(usize, usize), f64>,
    interior_areas: BTreeMap<usize, f64>,
}

fn clip_segment_to_box(mut p: DVec2, mut q: DVec2, lo: DVec2, hi: DVec2) -> Option<(DVec2, DVec2)> {
    // Liang–Barsky, written independently of the crate's clipper.
    let d = q - p;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (denominator, numerator) in [
        (-d.x, p.x - lo.x),
        (d.x, hi.x - p.x),
        (-d.y, p.y - lo.y),
        (d.y, hi.y - p.y),
    ] {
        if denominator == 0.0 {
            if numerator < 0.0 {
                return None;
            }
        } else {
            let t = numerator / denominator;
            if denominator < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let start = p + d * t0;
    q = p + d * t1;
    p = start;
    Some((p, q))
}

fn spade_voronoi(seeds: &[DVec2], lo: DVec2, hi: DVec2) -> SpadeVoronoi {
    let mut triangulation: DelaunayTriangulation<Point2<f64>> = DelaunayTriangulation::new();
    let mut seed_of = BTreeMap::new();
    for (k, s) in seeds.iter().enumerate() {
        let handle = triangulation.insert(Point2::new(s.x, s.y)).unwrap();
        seed_of.insert(handle.index(), k);
    }
    let to_vec = |p: Point2<f64>| DVec2::new(p.x, p.y);
    let far = 1e3 * (hi - lo).length();
    let mut edge_lengths = BTreeMap::new();
    for edge in triangulation.undirected_edges() {
        let directed = edge.as_directed();
        let [u, v] = edge.vertices();
        let (i, j) = (seed_of[&u.fix().index()], seed_of[&v.fix().index()]);
        let (pu, pv) = (to_vec(u.position()), to_vec(v.position()));
        let left = directed.face().as_inner().map(|f| to_vec(f.circumcenter()));
        let right = directed
            .rev()
            .face()
            .as_inner()
            .map(|f| to_vec(f.circumcenter()));
        // A hull edge's Voronoi edge is a ray away from the hull's inside.
        let normal = (pv - pu).perp().normalize();
        let (p, q) = match (left, right) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, a - far * normal),
            (None, Some(b)) => (b, b + far * normal),
            (None, None) => unreachable!("a triangulation of > 2 points"),
        };
        let length = clip_segment_to_box(p, q, lo, hi).map_or(0.0, |(a, b)| a.distance(b));
        edge_lengths.insert((i.min(j), i.max(j)), length);
    }
    let mut interior_areas = BTreeMap::new();
    for vertex in triangulation.vertices() {
        let mut ring = Vec::new();
        let mut inner = true;
        for edge in vertex.out_edges() {
            match edge.face().as_inner() {
                Some(f) => ring.push(to_vec(f.circumcenter())),
                None => inner = false,
            }
        }
        let inside = ring.iter().all(|p| p.cmpge(lo).all() && p.cmple(hi).all());
        if inner && inside {
            // Out-edges come in a cyclic order; the shoelace sign fixes the sense.
            let n = ring.len();
            let twice: f64 = (1..n - 1)
                .map(|k| (ring[k] - ring[0]).perp_dot(ring[k + 1] - ring[0]))
                .sum();
            interior_areas.insert(seed_of[&vertex.fix().index()], 0.5 * twice.abs());
        }
    }
    SpadeVoronoi {
        edge_lengths,
        interior_areas,
    }
}

#[test]
fn neighbours_and_areas_match_the_delaunay_dual() {
    // Oracle: spade 2 (robust predicates), a different algorithm on the same seeds.
    let l = 1.0;
    let tol = Tolerances::default();
    for (a, seed) in [(0.8, 21), (1.0, 22), (0.4, 23)] {
        let t = tessellation(12, 8, l, a, seed);
        let lo = DVec2::ZERO;
        let hi = DVec2::new(t.lattice.width(), t.lattice.height());
        let oracle = spade_voronoi(&t.seeds, lo, hi);
        let ours: BTreeMap<(usize, usize), f64> =
            t.edges.iter().map(|e| ((e.i, e.j), e.length)).collect();
        for (&pair, &length) in &ours {
            let theirs = oracle.edge_lengths.get(&pair).copied();
            let theirs = theirs.unwrap_or_else(|| panic!("{pair:?} is no Delaunay edge"));
            // Circumcentres of well-shaped triangles: ~1e-15 l_p; 1e-10 leaves room
            // for near-cocircular seeds.
            assert!(
                (theirs - length).abs() < 1e-10 * l,
                "{pair:?}: {length} vs {theirs}"
            );
        }
        for (pair, &length) in &oracle.edge_lengths {
            if !ours.contains_key(pair) {
                assert!(
                    length <= 10.0 * tol.min_edge * l,
                    "missed {pair:?} of {length}"
                );
            }
        }
        assert!(!oracle.interior_areas.is_empty());
        for (&k, &area) in &oracle.interior_areas {
            // Reference: an independent Delaunay triangulation (spade), the same areas to 1e-12.
            let ours = t.cells[k].area();
            assert!(
                (ours - area).abs() <= 1e-12 * area,
                "cell {k}: {ours} vs {area}"
            );
        }
    }
}

#[test]
fn the_same_tessellation_with_one_thread_and_with_several() {
    let lattice = JitteredLattice::new(50, 25, 1e-3, 0.8).unwrap();
    let seeds = lattice.seeds_from(&Streams::new(77));
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| tessellate(&lattice, seeds.clone(), &Tolerances::default()).unwrap())
    };
    let one = run(1);
    for threads in [2, 3, 8] {
        let other = run(threads);
        assert_eq!(one, other, "{threads} threads");
        for (a, b) in one.cells.iter().zip(&other.cells) {
            for (p, q) in a.vertices().iter().zip(b.vertices()) {
                assert_eq!(
                    (p.x.to_bits(), p.y.to_bits()),
                    (q.x.to_bits(), q.y.to_bits())
                );
            }
        }
    }
}

#[test]
fn seeds_depend_only_on_the_seed_and_stay_in_their_jitter_square() {
    let lattice = JitteredLattice::new(10, 10, 2.0, 0.6).unwrap();
    let a = lattice.seeds_from(&Streams::new(5));
    assert_eq!(a, lattice.seeds_from(&Streams::new(5)));
    assert_ne!(a, lattice.seeds_from(&Streams::new(6)));
    for (k, s) in a.iter().enumerate() {
        let (c, r) = lattice.cell(k);
        let centre = DVec2::new((c as f64 + 0.5) * 2.0, (r as f64 + 0.5) * 2.0);
        let offset = (*s - centre).abs();
        assert!(offset.x <= 0.6 && offset.y <= 0.6, "seed {k}");
    }
}

#[test]
fn bad_input_names_the_parameter() {
    assert_eq!(
        JitteredLattice::new(4, 4, 1.0, 1.5),
        Err(VoronoiError::Disorder(1.5))
    );
    assert_eq!(
        JitteredLattice::new(4, 4, -1.0, 0.5),
        Err(VoronoiError::CellSize(-1.0))
    );
    let lattice = JitteredLattice::new(2, 2, 1.0, 0.5).unwrap();
    let far = vec![
        DVec2::new(0.5, 0.5),
        DVec2::new(1.5, 0.5),
        DVec2::new(0.5, 1.5),
        DVec2::new(0.0, 0.0),
    ];
    assert!(matches!(
        tessellate(&lattice, far, &Tolerances::default()),
        Err(VoronoiError::SeedOutsideCell { index: 3, .. })
    ));
}

#[test]
fn the_security_radius_block_equals_clipping_by_every_seed() {
    // Brute force: each cell clipped by the bisectors of all other seeds, from
    // the whole sample. The 5 × 5 block plus the security test must give the
    // same cells (to round-off: the clip order differs).
    use shatter_2d::clip::{HalfPlane, TaggedPolygon, clip_half_plane};
    for (columns, rows, a, seed) in [
        (9, 7, 1.0, 31),
        (8, 8, 0.8, 32),
        (1, 6, 1.0, 33),
        (5, 1, 0.9, 34),
    ] {
        let t = tessellation(columns, rows, 1.0, a, seed);
        let (w, h) = (t.lattice.width(), t.lattice.height());
        for (k, s) in t.seeds.iter().enumerate() {
            let corners = [
                DVec2::ZERO,
                DVec2::new(w, 0.0),
                DVec2::new(w, h),
                DVec2::new(0.0, h),
            ];
            let mut cell = TaggedPolygon::from_vertices(&corners, |_| ());
            let mut scratch = TaggedPolygon::new();
            for (m, other) in t.seeds.iter().enumerate() {
                if m != k {
                    let plane = HalfPlane {
                        origin: 0.5 * (*s + *other),
                        outward_normal: (*other - *s).normalize(),
                    };
                    clip_half_plane(&cell, &plane, 1e-12, (), &mut scratch);
                    std::mem::swap(&mut cell, &mut scratch);
                }
            }
            let brute = shatter_2d::polygon::signed_area(&cell.vertices);
            let ours = t.cells[k].area();
            assert!(
                (brute - ours).abs() <= 1e-12 * brute,
                "cell {k}: {ours} vs {brute}"
            );
        }
    }
}

#[test]
fn full_disorder_needs_at_most_three_rings() {
    // Bound of the construction: a cell lies within √2 l_p of its seed, so ring
    // 3 always completes it; the 5 × 5 block (2 rings) suffices for most cells.
    let t = tessellation(60, 60, 1.0, 1.0, 41);
    assert!((2..=3).contains(&t.max_rings), "{}", t.max_rings);
    let most = t.cells.iter().map(|c| c.vertices().len()).max().unwrap();
    assert!(most <= 12, "{most} vertices");
}
