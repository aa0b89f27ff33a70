//! Helpers shared by the integration tests of shatter-2d (not every test
//! file uses every helper).
#![allow(dead_code)]

use glam::DVec2;
use proptest::prelude::*;
use shatter_2d::overlap::{ContactGeometry, contact_geometry};
use shatter_2d::polygon::{ConvexPolygon, Tolerances};

/// A random convex polygon: a regular polygon under a random affine map of
/// positive determinant (which keeps convexity and orientation).
pub fn random_polygon() -> impl Strategy<Value = ConvexPolygon> {
    (
        3usize..9,
        0.3f64..1.5,
        0.4f64..1.0,
        0.0f64..std::f64::consts::TAU,
        0.0f64..std::f64::consts::TAU,
        -1.0f64..1.0,
        -1.0f64..1.0,
    )
        .prop_map(|(n, r, aspect, phase, turn, x, y)| {
            let base = ConvexPolygon::regular(n, DVec2::ZERO, r, phase);
            let squashed: Vec<DVec2> = base
                .vertices()
                .iter()
                .map(|v| DVec2::new(v.x, aspect * v.y))
                .collect();
            ConvexPolygon::new(&squashed)
                .unwrap()
                .transformed(turn, DVec2::new(x, y))
        })
}

/// The contact geometry of i and j by the clip, default tolerances.
pub fn geometry(i: &ConvexPolygon, j: &ConvexPolygon) -> Option<ContactGeometry> {
    contact_geometry(
        i.vertices(),
        j.vertices(),
        i.centroid(),
        j.centroid(),
        &Tolerances::default(),
    )
}
