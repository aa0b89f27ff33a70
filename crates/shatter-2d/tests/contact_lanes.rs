//! The overlap and loads of pressed pairs over lanes
//! (`shatter_2d::contact_lanes`) give the bits of the scalar path
//! (`contact_line_cached`, then `contact_loads_of`) wherever a lane reports
//! them, and report them for nearly every pair of a pressed tessellation
//! (BENCHMARKS.md, "the 2D contact kernel").

use glam::DVec2;
use proptest::prelude::*;
use shatter_2d::contact_lanes::{LanePair, contact_loads_lanes};
use shatter_2d::lanes::Real;
use shatter_2d::overlap::{
    BodyMotion2, ContactLaw2, CrossingEdges, PairConstants, contact_line_cached, contact_loads_of,
    crossing_edges, overlap_from_crossings,
};
use shatter_2d::polygon::{Bounded, ConvexPolygon, Tolerances, area_centroid, bounding_box};
use shatter_2d::solid::BeamKernel;
use shatter_2d::voronoi::{JitteredLattice, Tessellation};
use shatter_core::rng::Streams;

mod common;
use common::random_polygon;

/// One pair after a small move: its polygons, edges learnt at the step
/// before, motions and constants.
#[derive(Debug)]
struct Case {
    i: ConvexPolygon,
    j: ConvexPolygon,
    edges: CrossingEdges,
    motion_i: BodyMotion2,
    motion_j: BodyMotion2,
    constants: PairConstants,
}

fn scale(i: &[DVec2], j: &[DVec2]) -> f64 {
    let (a, b) = (bounding_box(i), bounding_box(j));
    (a.1 - a.0).max_element().min((b.1 - b.0).max_element())
}

/// Neighbours of a jittered Voronoi tessellation pressed together, turned
/// and sliding, each evaluated once to learn its edges and then moved once
/// more: the state in which the engine meets a pair at a step.
fn cases() -> Vec<Case> {
    let tol = Tolerances::default();
    let lattice = JitteredLattice::new(30, 15, 1e-3, 0.8).expect("valid lattice");
    let t = Tessellation::generate(&lattice, &Streams::new(11), &tol).expect("tessellation");
    let mut out = Vec::new();
    for (k, e) in t.edges.iter().enumerate() {
        let (a, b) = (&t.cells[e.i], &t.cells[e.j]);
        let towards = a.centroid() - b.centroid();
        // Pressed by 0.05–1.5 % of the centre distance, turned ±3·10⁻⁴ rad.
        let s = 0.05 + 1.45 * ((k * 7919) % 101) as f64 / 100.0;
        let turn = 3e-4 * (((k * 104_729) % 13) as f64 / 6.0 - 1.0);
        let first = b.transformed(turn, 1e-2 * s * towards);
        let mut edges = CrossingEdges::UNKNOWN;
        contact_line_cached(
            &mut Default::default(),
            Bounded::new(a.vertices()),
            Bounded::new(first.vertices()),
            a.centroid(),
            first.centroid(),
            &tol,
            &mut edges,
        );
        let moved = b.transformed(1.02 * turn, 1.02e-2 * s * towards);
        // One pair in four with an edge off by one, as after a change of the
        // crossing structure: most of them fail the checks.
        if k % 4 == 3 && edges != CrossingEdges::UNKNOWN {
            let n = a.vertices().len() as u8;
            match k % 3 {
                0 => edges.a2 = (edges.a2 + 1) % n,
                1 => edges.a1 = (edges.a1 + n - 1) % n,
                _ => edges.b2 = (edges.b2 + 1) % moved.vertices().len() as u8,
            }
        }
        let w = 1e2 * (((k * 31) % 17) as f64 - 8.0);
        out.push(Case {
            motion_i: BodyMotion2 {
                centroid: a.centroid(),
                velocity: DVec2::new(0.2, -0.1 * s),
                angular_velocity: w,
            },
            motion_j: BodyMotion2 {
                centroid: moved.centroid(),
                velocity: DVec2::new(-0.3 * s, 0.05),
                angular_velocity: -0.5 * w,
            },
            constants: PairConstants {
                characteristic_length: 2.0 * a.equivalent_diameter() * moved.equivalent_diameter()
                    / (a.equivalent_diameter() + moved.equivalent_diameter()),
                reduced_mass: 1e-6 * (1.0 + s),
            },
            i: a.clone(),
            j: moved,
            edges,
        });
    }
    out
}

fn law(friction: bool) -> ContactLaw2 {
    ContactLaw2 {
        youngs_modulus: 5e9,
        thickness: 1e-3,
        normal_damping: 2e5,
        tangential_damping: 1e5,
        friction_coefficient: 0.3,
        friction,
    }
}

/// The scalar path's loads (force x, y, torque i, torque j), or `None`.
fn scalar(c: &Case, law: &ContactLaw2) -> Option<[f64; 4]> {
    let mut edges = c.edges;
    let line = contact_line_cached(
        &mut Default::default(),
        Bounded::new(c.i.vertices()),
        Bounded::new(c.j.vertices()),
        c.motion_i.centroid,
        c.motion_j.centroid,
        &Tolerances::default(),
        &mut edges,
    )?;
    let l = contact_loads_of(&line, &c.motion_i, &c.motion_j, law, &c.constants);
    Some([l.force.x, l.force.y, l.torque_i, l.torque_j])
}

/// Whether the scalar path takes the crossing edges for the pair and finds
/// an area above the threshold: then, and only then, a lane must report it.
fn fast_path(c: &Case) -> bool {
    let tol = Tolerances::default();
    overlap_from_crossings(c.i.vertices(), c.j.vertices(), c.edges, &tol).is_some_and(
        |(vertices, _, _)| {
            let s = scale(c.i.vertices(), c.j.vertices());
            area_centroid(&vertices).0 > tol.min_area * s * s
        },
    )
}

/// Runs the cases that fit through the lanes in batches of `batch` (the
/// last one shorter); a lane reports exactly where the scalar path takes
/// the crossing edges, with its bits; returns (lanes reported, pairs that
/// fit, cases).
fn check<T: Real>(cases: &[Case], law: &ContactLaw2, batch: usize) -> (usize, usize, usize) {
    let tol = Tolerances::default();
    let pairs: Vec<(usize, LanePair)> = cases
        .iter()
        .enumerate()
        .map(|(k, c)| {
            (
                k,
                LanePair {
                    polygon_i: c.i.vertices(),
                    polygon_j: c.j.vertices(),
                    edges: c.edges,
                    scale: scale(c.i.vertices(), c.j.vertices()),
                    motion_i: c.motion_i,
                    motion_j: c.motion_j,
                    constants: c.constants,
                },
            )
        })
        .filter(|(_, p)| p.fits())
        .collect();
    let mut reported = 0;
    for group in pairs.chunks(batch) {
        let lanes: Vec<LanePair> = group.iter().map(|(_, p)| *p).collect();
        let (mask, rows) = contact_loads_lanes::<T>(&lanes, law, &tol);
        assert_eq!(
            mask >> group.len().min(T::LANES),
            0,
            "mask beyond the lanes"
        );
        for (l, (k, _)) in group.iter().enumerate().take(T::LANES) {
            assert_eq!(mask & (1 << l) != 0, fast_path(&cases[*k]), "case {k}");
            if mask & (1 << l) == 0 {
                continue;
            }
            let expected = scalar(&cases[*k], law).expect("a reported lane has a contact");
            let bits = |v: [f64; 4]| v.map(f64::to_bits);
            assert_eq!(
                bits(rows[l]),
                bits(expected),
                "case {k}: {:?} vs {expected:?}",
                rows[l]
            );
            reported += 1;
        }
    }
    (reported, pairs.len(), cases.len())
}

#[test]
fn f64_lanes_give_the_scalar_bits() {
    let cases = cases();
    for friction in [true, false] {
        let (reported, fit, all) = check::<f64>(&cases, &law(friction), 1);
        println!("f64: {reported} reported of {fit} that fit, {all} cases");
        // Nearly every pressed pair fits (an edge off by one may make an arc
        // too long); of those with an edge off by one
        // most fail the checks, the others pass.
        assert!(fit * 5 > all * 4, "{fit} / {all}");
        assert!(
            reported * 5 > fit * 4 && reported * 20 < fit * 19,
            "{reported} / {fit}"
        );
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
    fn run(cases: &[Case], law: &ContactLaw2, batch: usize) -> (usize, usize, usize) {
        check::<shatter_2d::lanes::F64x4>(cases, law, batch)
    }
    let cases = cases();
    for friction in [true, false] {
        // Full batches, and batches that leave lanes empty.
        for batch in [4, 3, 1] {
            // SAFETY: AVX2 is available (checked above).
            let (reported, fit, all) = unsafe { run(&cases, &law(friction), batch) };
            println!("avx2, batch {batch}: {reported} reported of {fit} that fit, {all} cases");
            assert!(fit * 5 > all * 4, "{fit} / {all}");
            assert!(
                reported * 5 > fit * 4 && reported * 20 < fit * 19,
                "{reported} / {fit}"
            );
        }
    }
}

/// A random pair after a move of random size from where its edges were
/// learnt: small moves keep the crossing structure, large ones change it in
/// every way (crossings leave their edges, vertices leave the other polygon,
/// vertices come close), so every check of the lanes meets its failures.
fn moved_pair() -> impl Strategy<Value = Case> {
    (
        random_polygon(),
        random_polygon(),
        -0.3f64..0.3,
        -0.3f64..0.3,
        -0.2f64..0.2,
        0.0f64..1.0,
    )
        .prop_map(|(i, j, dx, dy, turn, size)| {
            let edges = crossing_edges(i.vertices(), j.vertices(), &Tolerances::default());
            let by = size * size * size;
            let moved = j.transformed(by * turn, by * DVec2::new(dx, dy));
            Case {
                motion_i: BodyMotion2 {
                    centroid: i.centroid(),
                    velocity: DVec2::new(dx, 0.1),
                    angular_velocity: 3.0 * turn,
                },
                motion_j: BodyMotion2 {
                    centroid: moved.centroid(),
                    velocity: DVec2::new(-0.2, dy),
                    angular_velocity: -turn,
                },
                constants: PairConstants {
                    characteristic_length: 0.5 + size,
                    reduced_mass: 1.0 + dx,
                },
                i,
                j: moved,
                edges,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Lanes report exactly the pairs the scalar path takes by their edges,
    /// with its bits, for pairs that fit, alone or four at a time.
    #[test]
    fn lanes_report_exactly_the_scalar_fast_path(
        cases in prop::collection::vec(moved_pair(), 1..=4),
        friction in any::<bool>(),
    ) {
        check::<f64>(&cases, &law(friction), 1);
        #[cfg(target_arch = "x86_64")]
        if BeamKernel::Avx2.available() {
            #[target_feature(enable = "avx2")]
            fn run(cases: &[Case], law: &ContactLaw2) {
                check::<shatter_2d::lanes::F64x4>(cases, law, 4);
            }
            // SAFETY: AVX2 is available (checked above).
            unsafe { run(&cases, &law(friction)) };
        }
    }
}

/// A triangle's corner pressed into a square's top edge, from deep to
/// round-off depths: the overlap's area falls through the threshold, its
/// vertices come within the merging length of each other, and with the two
/// crossings swapped the crossing order of an arc without vertices is
/// wrong. The lanes report exactly where the scalar path takes the edges.
#[test]
fn shallow_pokes_meet_every_threshold() {
    let tol = Tolerances::default();
    let square = ConvexPolygon::new(&[
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(0.0, 1.0),
    ])
    .unwrap();
    let mut cases = Vec::new();
    for step in 0..=110 {
        let depth = 10f64.powf(-12.0 + 0.1 * step as f64);
        for (k, width) in [0.3, 1.0, 3.0].into_iter().enumerate() {
            let triangle = |depth: f64| {
                let apex = DVec2::new(0.41 + 0.07 * k as f64, 1.0 - depth);
                ConvexPolygon::new(&[
                    apex,
                    apex + DVec2::new(0.2 * width, 0.2),
                    apex + DVec2::new(-0.2 * width, 0.2),
                ])
                .unwrap()
            };
            // The edges as a deeper poke of the step before left them.
            let edges = crossing_edges(square.vertices(), triangle(0.05).vertices(), &tol);
            assert_ne!(edges, CrossingEdges::UNKNOWN);
            let triangle = triangle(depth);
            let swapped = CrossingEdges {
                a1: edges.a2,
                b1: edges.b2,
                a2: edges.a1,
                b2: edges.b1,
            };
            for edges in [edges, swapped] {
                cases.push(Case {
                    i: square.clone(),
                    j: triangle.clone(),
                    edges,
                    motion_i: BodyMotion2 {
                        centroid: square.centroid(),
                        velocity: DVec2::new(0.0, 0.5),
                        angular_velocity: 1.0,
                    },
                    motion_j: BodyMotion2 {
                        centroid: triangle.centroid(),
                        velocity: DVec2::new(0.1, -0.5),
                        angular_velocity: -2.0,
                    },
                    constants: PairConstants {
                        characteristic_length: 0.8,
                        reduced_mass: 2.0,
                    },
                });
            }
        }
    }
    // A blunt corner of two vertices a short edge apart, deep inside: the
    // vertices are closer than the spacing of the checks when the edge is
    // below ≈ 10⁻⁸ of the size.
    for step in 0..=40 {
        let edge = 10f64.powf(-10.0 + 0.1 * step as f64);
        let blunt = ConvexPolygon::new(&[
            DVec2::new(0.5, 0.7),
            DVec2::new(0.5 + edge, 0.7),
            DVec2::new(0.8, 1.3),
            DVec2::new(0.2, 1.3),
        ]);
        let Ok(blunt) = blunt else { continue };
        let edges = crossing_edges(square.vertices(), blunt.vertices(), &tol);
        if edges == CrossingEdges::UNKNOWN {
            continue;
        }
        cases.push(Case {
            i: square.clone(),
            j: blunt.clone(),
            edges,
            motion_i: BodyMotion2 {
                centroid: square.centroid(),
                velocity: DVec2::ZERO,
                angular_velocity: 0.0,
            },
            motion_j: BodyMotion2 {
                centroid: blunt.centroid(),
                velocity: DVec2::new(0.0, -1.0),
                angular_velocity: 0.5,
            },
            constants: PairConstants {
                characteristic_length: 0.8,
                reduced_mass: 2.0,
            },
        });
    }
    for friction in [true, false] {
        let (reported, fit, all) = check::<f64>(&cases, &law(friction), 1);
        println!("f64: {reported} reported of {fit} that fit, {all} cases");
        // The swapped edges never give the overlap, the deep pokes do, the
        // shallowest do not.
        assert!(
            fit == all && reported > fit / 8 && reported < fit / 2,
            "{reported} / {fit}"
        );
        #[cfg(target_arch = "x86_64")]
        if BeamKernel::Avx2.available() {
            #[target_feature(enable = "avx2")]
            fn run(cases: &[Case], law: &ContactLaw2) -> (usize, usize, usize) {
                check::<shatter_2d::lanes::F64x4>(cases, law, 4)
            }
            // SAFETY: AVX2 is available (checked above).
            let lanes = unsafe { run(&cases, &law(friction)) };
            assert_eq!(lanes, (reported, fit, all));
        }
    }
}
