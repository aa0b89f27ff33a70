//! The overlap from the crossing edges of the last step
//! (`overlap::CrossingEdges`) against the clip it stands in for: the same
//! polygon whenever it is used, for learnt edges and for arbitrary ones.

use glam::DVec2;
use proptest::prelude::*;
use shatter_2d::overlap::{
    BodyState2, ContactLaw2, CrossingEdges, PairConstants, contact_geometry_cached,
    contact_line_cached, contact_loads, contact_loads_of, crossing_edges, overlap_from_crossings,
};
use shatter_2d::polygon::{Bounded, ConvexPolygon, Tolerances, area_centroid};
use shatter_2d::voronoi::{JitteredLattice, Tessellation};
use shatter_core::rng::Streams;

mod common;
use common::{geometry, random_polygon};

/// Agreement with the clip: areas to 1e-12 of the smaller polygon (round-off
/// of two shoelace sums over different vertex orders), crossing points to
/// 1e-9 of the polygon size (the crossing of two nearly parallel edges is
/// ill-conditioned in both methods alike).
const AREA: f64 = 1e-12;
const POINT: f64 = 1e-9;

/// Whether the overlap built from `edges` is the clip's (or is refused).
fn check_against_clip(
    i: &ConvexPolygon,
    j: &ConvexPolygon,
    edges: CrossingEdges,
) -> Result<bool, TestCaseError> {
    let tol = Tolerances::default();
    let Some((vertices, x1, x2)) = overlap_from_crossings(i.vertices(), j.vertices(), edges, &tol)
    else {
        return Ok(false);
    };
    let (area, _) = area_centroid(&vertices);
    let bound = i.area().min(j.area());
    let size = i.equivalent_diameter().min(j.equivalent_diameter());
    match geometry(i, j) {
        Some(g) => {
            prop_assert!(
                (g.area - area).abs() <= AREA * bound,
                "area {} vs clip {}",
                area,
                g.area
            );
            let direct = g.p1.distance(x1).max(g.p2.distance(x2));
            let swapped = g.p1.distance(x2).max(g.p2.distance(x1));
            prop_assert!(
                direct.min(swapped) <= POINT * size,
                "line {x1}–{x2} vs clip {}–{} ({:?})",
                g.p1,
                g.p2,
                g.kind
            );
        }
        // The clip found no contact: what was built is a round-off sliver.
        None => prop_assert!(area <= AREA * bound, "area {area} where the clip has none"),
    }
    Ok(true)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Edges learnt by the clip, then both polygons moved a little (a step):
    /// the overlap from the edges is the clip's whenever it is given.
    #[test]
    fn learnt_edges_after_a_small_move(
        i in random_polygon(),
        j in random_polygon(),
        shift in prop::array::uniform2(-1e-3f64..1e-3),
        turn in -1e-3f64..1e-3,
    ) {
        let edges = crossing_edges(i.vertices(), j.vertices(), &Tolerances::default());
        if edges == CrossingEdges::UNKNOWN {
            // Apart, included or crossing more than twice: nothing learnt.
            return Ok(());
        }
        // The edges describe the unmoved pair exactly.
        prop_assert!(check_against_clip(&i, &j, edges)?, "learnt edges refused unmoved");
        let moved = j.transformed(turn, DVec2::new(shift[0], shift[1]));
        check_against_clip(&i, &moved, edges)?;
    }

    /// Learnt edges with some of them off by one (the structure of a
    /// neighbouring configuration), after a small move: refused, or right.
    #[test]
    fn edges_off_by_one_are_refused_or_right(
        i in random_polygon(),
        j in random_polygon(),
        offsets in prop::array::uniform4(-1i32..=1),
        shift in prop::array::uniform2(-1e-2f64..1e-2),
    ) {
        let edges = crossing_edges(i.vertices(), j.vertices(), &Tolerances::default());
        if edges == CrossingEdges::UNKNOWN {
            return Ok(());
        }
        let (n, m) = (i.vertices().len() as i32, j.vertices().len() as i32);
        let off = |code: u8, by: i32, len: i32| (code as i32 + by).rem_euclid(len) as u8;
        let wrong = CrossingEdges {
            a1: off(edges.a1, offsets[0], n),
            b1: off(edges.b1, offsets[1], m),
            a2: off(edges.a2, offsets[2], n),
            b2: off(edges.b2, offsets[3], m),
        };
        let moved = j.translated(DVec2::new(shift[0], shift[1]));
        check_against_clip(&i, &moved, wrong)?;
    }

    /// Arbitrary edges: most are refused, and any that are not describe the
    /// clip's overlap (the checks are sufficient, not just a heuristic).
    #[test]
    fn arbitrary_edges_are_refused_or_right(
        i in random_polygon(),
        j in random_polygon(),
        codes in prop::array::uniform4(0u8..9),
    ) {
        let edges = CrossingEdges { a1: codes[0], b1: codes[1], a2: codes[2], b2: codes[3] };
        check_against_clip(&i, &j, edges)?;
    }
}

/// Voronoi neighbours pressed together, one turned and moved a little more
/// in each of a series of steps: after the first (clipped) evaluation the
/// edges give the overlap almost always, and always the clip's.
#[test]
fn pressed_voronoi_neighbours_reuse_their_edges() {
    let tol = Tolerances::default();
    let lattice = JitteredLattice::new(30, 15, 1e-3, 0.8).expect("valid lattice");
    let t = Tessellation::generate(&lattice, &Streams::new(3), &tol).expect("tessellation");
    let (mut reused, mut evaluations) = (0, 0);
    for e in &t.edges {
        let (a, b) = (&t.cells[e.i], &t.cells[e.j]);
        let towards = a.centroid() - b.centroid();
        let mut edges = CrossingEdges::UNKNOWN;
        for step in 1..=5 {
            let s = step as f64;
            let moved = b.transformed(2e-4 * s, 1e-3 * s * towards);
            let before = edges;
            let fast = contact_geometry_cached(
                &mut Default::default(),
                Bounded::new(a.vertices()),
                Bounded::new(moved.vertices()),
                a.centroid(),
                moved.centroid(),
                &tol,
                &mut edges,
            );
            let reference = geometry(a, &moved);
            assert_eq!(
                fast.is_some(),
                reference.is_some(),
                "edge {e:?} step {step}"
            );
            if let (Some(f), Some(r)) = (fast, reference) {
                assert!(
                    (f.area - r.area).abs() <= AREA * a.area(),
                    "area {} vs {}",
                    f.area,
                    r.area
                );
                assert!(f.point.distance(r.point) <= POINT * 1e-3, "point");
                assert!(
                    f.normal.distance(r.normal) <= 1e-6,
                    "normal {} vs {}",
                    f.normal,
                    r.normal
                );
                evaluations += 1;
                if before != CrossingEdges::UNKNOWN
                    && overlap_from_crossings(a.vertices(), moved.vertices(), before, &tol)
                        .is_some()
                {
                    reused += 1;
                }
            }
        }
    }
    let share = reused as f64 / evaluations as f64;
    println!("{reused} of {evaluations} overlaps from the last step's edges ({share:.3})");
    // 4 of every 5 evaluations come after a first one; most must reuse.
    assert!(share > 0.7, "only {share:.3} reused");
}

/// The engine's path (`contact_line_cached`, then `contact_loads_of` with the
/// pair's constants computed once) against the public one
/// (`contact_geometry_cached`, then `contact_loads`): the same edges, area,
/// point, normal and loads to the last bit, step after step, for pressed
/// Voronoi neighbours that turn, slide and spin.
#[test]
fn the_engine_path_gives_the_same_bits() {
    let tol = Tolerances::default();
    let lattice = JitteredLattice::new(20, 10, 1e-3, 0.8).expect("valid lattice");
    let t = Tessellation::generate(&lattice, &Streams::new(5), &tol).expect("tessellation");
    let law = ContactLaw2 {
        youngs_modulus: 5e9,
        thickness: 1e-3,
        normal_damping: 2e5,
        tangential_damping: 1e5,
        friction_coefficient: 0.3,
        friction: true,
    };
    let body = |c: &ConvexPolygon, s: f64| BodyState2 {
        centroid: c.centroid(),
        velocity: DVec2::new(0.3 * s, -0.2 + 0.1 * s),
        angular_velocity: 40.0 - 9.0 * s,
        mass: 7.8e3 * c.area() * 1e-3,
        equivalent_diameter: c.equivalent_diameter(),
    };
    let (mut compared, mut fast, mut pushing) = (0, 0, 0);
    for e in &t.edges {
        let (a, b) = (&t.cells[e.i], &t.cells[e.j]);
        let towards = a.centroid() - b.centroid();
        let (mut edges_public, mut edges_engine) = (CrossingEdges::UNKNOWN, CrossingEdges::UNKNOWN);
        for step in 1..=6 {
            let s = step as f64;
            let moved = b.transformed(1.5e-4 * s, 1e-3 * s * towards);
            let (body_i, body_j) = (body(a, s), body(&moved, -s));
            let known = edges_engine != CrossingEdges::UNKNOWN;
            let public = contact_geometry_cached(
                &mut Default::default(),
                Bounded::new(a.vertices()),
                Bounded::new(moved.vertices()),
                body_i.centroid,
                body_j.centroid,
                &tol,
                &mut edges_public,
            );
            let engine = contact_line_cached(
                &mut Default::default(),
                Bounded::new(a.vertices()),
                Bounded::new(moved.vertices()),
                body_i.centroid,
                body_j.centroid,
                &tol,
                &mut edges_engine,
            );
            assert_eq!(edges_public, edges_engine, "edge {e:?} step {step}");
            assert_eq!(public.is_some(), engine.is_some(), "edge {e:?} step {step}");
            let (Some(g), Some(line)) = (public, engine) else {
                continue;
            };
            assert_eq!(g.area.to_bits(), line.area.to_bits(), "area");
            assert_eq!(g.point, line.point, "point");
            assert_eq!(g.normal, line.normal, "normal");
            let reference = contact_loads(&g, &body_i, &body_j, &law);
            let loads = contact_loads_of(
                &line,
                &body_i.motion(),
                &body_j.motion(),
                &law,
                &PairConstants::of(&body_i, &body_j),
            );
            assert_eq!(reference, loads, "loads, edge {e:?} step {step}");
            pushing += usize::from(reference.force != DVec2::ZERO);
            compared += 1;
            fast += usize::from(known);
        }
    }
    println!("{compared} overlaps compared, {fast} with known edges, {pushing} pushing");
    // Most evaluations after the first of a pair take the crossing edges, and
    // most contacts push (the others are cancelled by their damping).
    assert!(
        compared > 200 && fast * 2 > compared && pushing * 2 > compared,
        "{compared} / {fast} / {pushing}"
    );
}
