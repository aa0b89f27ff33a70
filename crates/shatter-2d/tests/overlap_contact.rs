//! The overlap of two convex polygons and its contact force (docs/model.md §2.2;
//! docs/experiments.md, Validation "2D geometry and forces"): hand-computed areas and contact
//! lines, the degenerate cases, and Newton's third law.

use glam::DVec2;
use proptest::prelude::*;
use shatter_2d::overlap::{
    BodyState2, ContactGeometry, ContactLaw2, ContactLineKind, characteristic_length,
    contact_loads, intersection, outline_crossings, overlap_force, polygon_contact, reduced_mass,
};
use shatter_2d::polygon::{ConvexPolygon, Tolerances, cross};

mod common;
use common::{geometry, random_polygon};

/// Hand-computed cases are exact to a few ulps; 1e-12 per docs/experiments.md, Validation.
const EXACT: f64 = 1e-12;

fn square(min: (f64, f64), max: (f64, f64)) -> ConvexPolygon {
    ConvexPolygon::rectangle(DVec2::new(min.0, min.1), DVec2::new(max.0, max.1))
}

fn polygon(points: &[(f64, f64)]) -> ConvexPolygon {
    let v: Vec<DVec2> = points.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
    ConvexPolygon::new(&v).unwrap()
}

/// The contact line as an unordered pair.
fn assert_line(g: &ContactGeometry, a: (f64, f64), b: (f64, f64)) {
    let (a, b) = (DVec2::new(a.0, a.1), DVec2::new(b.0, b.1));
    let direct = g.p1.distance(a).max(g.p2.distance(b));
    let swapped = g.p1.distance(b).max(g.p2.distance(a));
    assert!(
        direct.min(swapped) < EXACT,
        "line {:?}–{:?}, expected {a}–{b}",
        g.p1,
        g.p2
    );
    assert!(g.point.distance(0.5 * (a + b)) < EXACT);
}

fn assert_normal(g: &ContactGeometry, n: (f64, f64)) {
    assert!(
        g.normal.distance(DVec2::new(n.0, n.1)) < EXACT,
        "normal {:?}",
        g.normal
    );
}

#[test]
fn two_squares_offset() {
    // [0,1]² ∩ [0.5,1.5]×[0.25,1.25] = [0.5,1]×[0.25,1]: A = 0.5 · 0.75; the
    // outlines cross at (1, 0.25) and (0.5, 1).
    let i = square((0.0, 0.0), (1.0, 1.0));
    let j = square((0.5, 0.25), (1.5, 1.25));
    let g = geometry(&i, &j).unwrap();
    assert_eq!(g.kind, ContactLineKind::Crossing);
    assert!((g.area - 0.375).abs() < EXACT);
    assert!(g.overlap_centroid.distance(DVec2::new(0.75, 0.625)) < EXACT);
    assert_line(&g, (1.0, 0.25), (0.5, 1.0));
    // ⟂ (−0.5, 0.75), pointing from j's centroid (1, 0.75) toward i's (0.5, 0.5).
    let s = 0.8125f64.sqrt();
    assert_normal(&g, (-0.75 / s, -0.5 / s));
}

#[test]
fn square_and_a_square_rotated_by_45_degrees() {
    // The diamond |x − 0.5| + |y − 1.3| ≤ 0.5 dips its corner 0.2 into [0,1]²:
    // a triangle of base 0.4 (x from 0.3 to 0.7 at y = 1) and height 0.2.
    let i = square((0.0, 0.0), (1.0, 1.0));
    let j = ConvexPolygon::regular(4, DVec2::new(0.5, 1.3), 0.5, -std::f64::consts::FRAC_PI_2);
    let g = geometry(&i, &j).unwrap();
    assert_eq!(g.kind, ContactLineKind::Crossing);
    assert!((g.area - 0.04).abs() < EXACT);
    assert_line(&g, (0.3, 1.0), (0.7, 1.0));
    assert_normal(&g, (0.0, -1.0));

    // Shifted right to (0.9, 1.3): the overlap (0.9,0.8), (1,0.9), (1,1), (0.7,1)
    // has A = 0.035 by the shoelace; crossings (1, 0.9) and (0.7, 1).
    let j = ConvexPolygon::regular(4, DVec2::new(0.9, 1.3), 0.5, -std::f64::consts::FRAC_PI_2);
    let g = geometry(&i, &j).unwrap();
    assert!((g.area - 0.035).abs() < EXACT);
    assert_line(&g, (1.0, 0.9), (0.7, 1.0));
    // ⟂ (0.3, −0.1), toward i's centroid (0.5, 0.5) from (0.9, 1.3).
    let s = 10f64.sqrt();
    assert_normal(&g, (-1.0 / s, -3.0 / s));
}

#[test]
fn triangle_poking_into_a_square() {
    // The tip (1, 1.5) of the triangle enters [0,2]² by 0.5; its sides (slope ±2)
    // cross y = 2 at x = 0.75 and 1.25: A = ½ · 0.5 · 0.5.
    let triangle = polygon(&[(1.0, 1.5), (1.5, 2.5), (0.5, 2.5)]);
    let box_ = square((0.0, 0.0), (2.0, 2.0));
    for (i, j, n) in [(&triangle, &box_, 1.0), (&box_, &triangle, -1.0)] {
        let g = geometry(i, j).unwrap();
        assert_eq!(g.kind, ContactLineKind::Crossing);
        assert!((g.area - 0.125).abs() < EXACT);
        assert_line(&g, (0.75, 2.0), (1.25, 2.0));
        assert_normal(&g, (0.0, n));
    }
}

#[test]
fn vertices_on_the_other_outline() {
    // The diamond centred on the corner (1, 1) has two vertices on the square's
    // edges: overlap (1,1), (0.5,1), (1,0.5), A = 1/8; crossings at those two.
    let i = square((0.0, 0.0), (1.0, 1.0));
    let j = ConvexPolygon::regular(4, DVec2::new(1.0, 1.0), 0.5, 0.0);
    let g = geometry(&i, &j).unwrap();
    assert!((g.area - 0.125).abs() < EXACT);
    assert_line(&g, (0.5, 1.0), (1.0, 0.5));
    let s = 0.5f64.sqrt();
    assert_normal(&g, (-s, -s));
}

#[test]
fn coincident_vertices() {
    // The triangle shares the vertex (1, 0) with the square: overlap (1,0),
    // (1,0.5), (0.5,0.5), A = 1/8; the outlines meet at (1, 0) and (1, 0.5).
    let i = square((0.0, 0.0), (1.0, 1.0));
    let j = polygon(&[(1.0, 0.0), (1.5, 0.5), (0.5, 0.5)]);
    let g = geometry(&i, &j).unwrap();
    assert_eq!(g.kind, ContactLineKind::Crossing);
    assert!((g.area - 0.125).abs() < EXACT);
    assert_line(&g, (1.0, 0.0), (1.0, 0.5));
    assert_normal(&g, (-1.0, 0.0));
}

#[test]
fn collinear_edges() {
    // [0,1]² and [0.5,1.5]×[0,1] share the lines y = 0 and y = 1: the overlap is
    // [0.5,1]×[0,1] and the contact line the vertical x = 0.5.
    let i = square((0.0, 0.0), (1.0, 1.0));
    let j = square((0.5, 0.0), (1.5, 1.0));
    let g = geometry(&i, &j).unwrap();
    assert!((g.area - 0.5).abs() < EXACT);
    assert_line(&g, (0.5, 0.0), (0.5, 1.0));
    assert_normal(&g, (-1.0, 0.0));
    // Same width, offset vertically: both side lines shared, contact line horizontal.
    let j = square((0.0, 0.5), (1.0, 1.5));
    let g = geometry(&i, &j).unwrap();
    assert!((g.area - 0.5).abs() < EXACT);
    assert!((g.p1.y - g.p2.y).abs() < EXACT && (g.p1.x - g.p2.x).abs() > 0.5);
    assert_normal(&g, (0.0, -1.0));
}

#[test]
fn touching_and_disjoint_polygons_do_not_interact() {
    let i = square((0.0, 0.0), (1.0, 1.0));
    // A shared edge, a shared corner, a gap, and a sliver of round-off.
    for j in [
        square((1.0, 0.0), (2.0, 1.0)),
        square((1.0, 1.0), (2.0, 2.0)),
        square((1.1, 0.0), (2.0, 1.0)),
        square((1.0 - 1e-15, 0.2), (2.0, 0.7)),
    ] {
        assert_eq!(geometry(&i, &j), None, "{j:?}");
        assert_eq!(geometry(&j, &i), None, "{j:?}");
    }
}

#[test]
fn full_inclusion() {
    // No crossing: the force acts at the overlap's centroid along the centres.
    let big = square((0.0, 0.0), (4.0, 4.0));
    let small = square((1.0, 2.0), (2.0, 3.0));
    let g = geometry(&small, &big).unwrap();
    assert_eq!(g.kind, ContactLineKind::Inclusion);
    assert!((g.area - 1.0).abs() < EXACT);
    assert!(g.point.distance(DVec2::new(1.5, 2.5)) < EXACT);
    let s = 0.5f64.sqrt();
    assert_normal(&g, (-s, s));
    let g = geometry(&big, &small).unwrap();
    assert_eq!(g.kind, ContactLineKind::Inclusion);
    assert!((g.area - 1.0).abs() < EXACT);
    assert_normal(&g, (s, -s));
    // Concentric: no direction is defined, and there is no force.
    let centred = square((1.0, 1.0), (3.0, 3.0));
    let g = geometry(&centred, &big).unwrap();
    assert_eq!(g.normal, DVec2::ZERO);
    let body = |p: &ConvexPolygon| BodyState2 {
        centroid: p.centroid(),
        velocity: DVec2::ZERO,
        angular_velocity: 0.0,
        mass: 1.0,
        equivalent_diameter: p.equivalent_diameter(),
    };
    let loads = contact_loads(&g, &body(&centred), &body(&big), &law(true));
    assert_eq!(loads.force, DVec2::ZERO);
}

#[test]
fn many_crossings_take_the_widest_pair() {
    // A diamond and a square, nearly concentric, each corner outside the other:
    // an octagon with eight crossings, of which the farthest pair is taken.
    let i = ConvexPolygon::regular(4, DVec2::new(0.1, 0.0), 1.0, 0.0);
    let j = ConvexPolygon::regular(4, DVec2::ZERO, 1.0, std::f64::consts::FRAC_PI_4);
    let g = geometry(&i, &j).unwrap();
    assert_eq!(g.kind, ContactLineKind::Widest);
    let tol = Tolerances::default();
    let overlap = intersection(i.vertices(), j.vertices(), 2.0, &tol);
    let crossings = outline_crossings(&overlap, 1e-9);
    assert_eq!(crossings.len(), 8);
    let widest = crossings
        .iter()
        .flat_map(|a| crossings.iter().map(move |b| a.distance(*b)))
        .fold(0.0, f64::max);
    assert!((g.p1.distance(g.p2) - widest).abs() < EXACT);
    assert!(g.normal.dot(i.centroid() - j.centroid()) >= 0.0);
}

#[test]
fn the_normal_pushes_the_polygons_apart() {
    // Moving i a little along n must shrink the overlap, for every hand case.
    let cases = [
        (
            square((0.0, 0.0), (1.0, 1.0)),
            square((0.5, 0.25), (1.5, 1.25)),
        ),
        (
            square((0.0, 0.0), (1.0, 1.0)),
            ConvexPolygon::regular(4, DVec2::new(0.9, 1.3), 0.5, -std::f64::consts::FRAC_PI_2),
        ),
        (
            polygon(&[(1.0, 1.5), (1.5, 2.5), (0.5, 2.5)]),
            square((0.0, 0.0), (2.0, 2.0)),
        ),
    ];
    for (i, j) in cases {
        let g = geometry(&i, &j).unwrap();
        let moved = i.translated(1e-3 * g.normal);
        let after = geometry(&moved, &j).unwrap();
        assert!(after.area < g.area);
    }
}

#[test]
fn force_magnitude_and_characteristic_length() {
    // [resolved] docs/model.md §2.2: 1/L_c = ½(1/d_i + 1/d_j); F = Y A t / L_c.
    let (d_i, d_j) = (1.0e-3, 3.0e-3);
    let l_c = characteristic_length(d_i, d_j);
    assert!((1.0 / l_c - 0.5 * (1.0 / d_i + 1.0 / d_j)).abs() < 1e-12 / l_c);
    let f = overlap_force(2e-8, 1e10, 1e-3, d_i, d_j);
    assert!((f - 1e10 * 2e-8 * 1e-3 / l_c).abs() < 1e-12 * f);
    assert_eq!(reduced_mass(2.0, f64::INFINITY), 2.0);
    assert_eq!(reduced_mass(f64::INFINITY, 3.0), 3.0);
    assert!((reduced_mass(2.0, 2.0) - 1.0).abs() < 1e-15);
}

fn law(friction: bool) -> ContactLaw2 {
    ContactLaw2 {
        youngs_modulus: 1e10,
        thickness: 1e-3,
        normal_damping: 2e5,
        tangential_damping: 1e5,
        friction_coefficient: 0.3,
        friction,
    }
}

/// A polygon of 3 mg moving at `v` without spin.
fn small_body(p: &ConvexPolygon, v: DVec2) -> BodyState2 {
    BodyState2 {
        centroid: p.centroid(),
        velocity: v,
        angular_velocity: 0.0,
        mass: 3e-6,
        equivalent_diameter: p.equivalent_diameter(),
    }
}

#[test]
fn damping_and_friction() {
    let l = 1e-3;
    let i = square((0.0, 0.0), (l, l));
    let j = square((0.9 * l, -0.2 * l), (1.9 * l, 1.2 * l));
    let at_rest = polygon_contact(
        i.vertices(),
        j.vertices(),
        &small_body(&i, DVec2::ZERO),
        &small_body(&j, DVec2::ZERO),
        &law(true),
        &Tolerances::default(),
    )
    .unwrap()
    .1;
    assert!(at_rest.dissipation == 0.0);
    assert!((at_rest.force.length() - at_rest.elastic).abs() < 1e-12 * at_rest.elastic);
    // Approaching along n (i moves toward +x): damping adds repulsion.
    let (g, approaching) = polygon_contact(
        i.vertices(),
        j.vertices(),
        &small_body(&i, DVec2::new(1.0, 0.0)),
        &small_body(&j, DVec2::ZERO),
        &law(false),
        &Tolerances::default(),
    )
    .unwrap();
    assert_eq!(g.normal, DVec2::new(-1.0, 0.0));
    let m_star = 1.5e-6;
    let expected = at_rest.elastic + 2e5 * m_star * 1.0;
    assert!((approaching.force.x + expected).abs() < 1e-12 * expected);
    assert!((approaching.dissipation - 2e5 * m_star).abs() < 1e-12 * 2e5 * m_star);
    // A fast slip along the contact line: friction at the Coulomb cap, opposing it.
    let (_, sliding) = polygon_contact(
        i.vertices(),
        j.vertices(),
        &small_body(&i, DVec2::new(0.0, 1e4)),
        &small_body(&j, DVec2::ZERO),
        &law(true),
        &Tolerances::default(),
    )
    .unwrap();
    assert!(sliding.force.y < 0.0, "{sliding:?}");
    assert!(
        (sliding.force.y.abs() - 0.3 * sliding.elastic).abs() < 1e-12 * sliding.elastic,
        "{sliding:?}"
    );
    assert!(sliding.dissipation > 0.0);
}

/// A contact never pulls (docs/model.md §2.2, "exert repulsive forces"): two
/// polygons pulled apart fast through a shrinking overlap, at zero overlap and
/// beyond, get a normal force ≥ 0 at every stage, and exactly zero where the
/// damping of the separation exceeds the elastic part (which would pull
/// without the clamp); the dissipation stays ≥ 0, and friction has no normal
/// force to act with.
#[test]
fn a_pair_pulled_apart_through_zero_overlap_is_never_attracted() {
    let l = 1e-3;
    let i = square((0.0, 0.0), (l, l));
    let mut clamped = 0;
    // j's left edge at x = 0.996 l … 1.0 l (overlap width 4 µm … 0, elastic
    // part ≈ 8.2e6 N/m × width: 33 N … 0), then apart.
    for k in 0..=12 {
        let left = (0.996 + 0.0004 * k as f64) * l;
        let j = square((left, -0.2 * l), (left + l, 1.2 * l));
        // i moves away from j (−x) at 50 m/s, sliding along the line as well.
        let contact = polygon_contact(
            i.vertices(),
            j.vertices(),
            &small_body(&i, DVec2::new(-50.0, 5.0)),
            &small_body(&j, DVec2::ZERO),
            &law(true),
            &Tolerances::default(),
        );
        let Some((g, loads)) = contact else {
            assert!(
                left >= l * (1.0 - 1e-12),
                "no contact at overlap {}",
                (l - left) / l
            );
            continue;
        };
        assert_eq!(g.normal, DVec2::new(-1.0, 0.0));
        // the normal component along n (from j toward i) is never negative
        let normal = loads.force.dot(g.normal);
        assert!(
            normal >= 0.0,
            "pulls at overlap {}: {loads:?}",
            (l - left) / l
        );
        assert!(loads.dissipation >= 0.0, "{loads:?}");
        // damping of the separation: γ_n m* v = 2e5 · 1.5e-6 · 50 = 15 N
        let elastic_plus_damping = loads.elastic - 2e5 * 1.5e-6 * 50.0;
        if elastic_plus_damping < 0.0 {
            assert_eq!(loads.force, DVec2::ZERO, "clamped contacts carry nothing");
            clamped += 1;
        } else {
            assert!((normal - elastic_plus_damping).abs() < 1e-9 * loads.elastic);
        }
    }
    assert!(
        clamped >= 3,
        "the test must reach the clamped range ({clamped})"
    );
    assert_eq!(
        shatter_2d::overlap::repulsive_normal(2.0, -3.0),
        0.0,
        "max(F_e + F_d, 0)"
    );
    assert_eq!(shatter_2d::overlap::repulsive_normal(2.0, -0.5), 1.5);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn overlap_is_symmetric_and_bounded(i in random_polygon(), j in random_polygon()) {
        let tol = Tolerances::default();
        let a = geometry(&i, &j);
        let b = geometry(&j, &i);
        prop_assert_eq!(a.is_some(), b.is_some());
        if let (Some(a), Some(b)) = (a, b) {
            let bound = i.area().min(j.area());
            prop_assert!((a.area - b.area).abs() <= 1e-12 * bound);
            prop_assert!(a.area <= bound * (1.0 + 1e-12));
            // The contact line lies on both outlines; the normals are opposite.
            if a.kind != ContactLineKind::Inclusion {
                for p in [a.p1, a.p2] {
                    prop_assert!(i.contains(p) && j.contains(p));
                    prop_assert!(!shatter_2d::polygon::strictly_contains_point(i.vertices(), p, 1.0, &tol)
                        || !shatter_2d::polygon::strictly_contains_point(j.vertices(), p, 1.0, &tol));
                }
            }
            prop_assert!(a.normal.dot(i.centroid() - j.centroid()) >= 0.0);
            if a.kind == ContactLineKind::Crossing && b.kind == ContactLineKind::Crossing {
                prop_assert!((a.normal + b.normal).length() < 1e-9);
            }
        }
    }

    #[test]
    fn newtons_third_law(
        i in random_polygon(),
        j in random_polygon(),
        v in prop::array::uniform4(-1.0f64..1.0),
        w in prop::array::uniform2(-3.0f64..3.0),
        origin in prop::array::uniform2(-10.0f64..10.0),
    ) {
        let body = |p: &ConvexPolygon, vx: f64, vy: f64, spin: f64| BodyState2 {
            centroid: p.centroid(),
            velocity: DVec2::new(vx, vy),
            angular_velocity: spin,
            mass: p.area(),
            equivalent_diameter: p.equivalent_diameter(),
        };
        let (bi, bj) = (body(&i, v[0], v[1], w[0]), body(&j, v[2], v[3], w[1]));
        if let Some((g, loads)) = polygon_contact(
            i.vertices(), j.vertices(), &bi, &bj, &law(true), &Tolerances::default())
        {
            // Forces: j gets −F by construction, so the sum is zero exactly.
            let (f_i, f_j) = (loads.force, -loads.force);
            prop_assert_eq!(f_i + f_j, DVec2::ZERO);
            // Torques about an arbitrary point O: τ_i + τ_j + (c_i − O)×F_i + (c_j − O)×F_j = 0.
            let o = DVec2::new(origin[0], origin[1]);
            let total = loads.torque_i + loads.torque_j
                + cross(bi.centroid - o, f_i) + cross(bj.centroid - o, f_j);
            let scale = f_i.length() * (1.0 + (g.point - o).length());
            prop_assert!(total.abs() <= 1e-13 * scale, "{} vs {}", total, scale);
            prop_assert!(loads.dissipation >= -1e-12 * loads.elastic);
        }
    }
}
