//! Convex polygons as fixed-capacity counter-clockwise vertex lists, their mass
//! properties (docs/model.md §2.1) and the numerical tolerances of the 2D geometry.
//!
//! Everything here but the construction of [`Outlines`] is a pure function
//! of the vertices and allocates nothing.

use arrayvec::ArrayVec;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Most vertices a polygon of the model may have. Voronoi cells of a jittered
/// square lattice have 4–10, plates 4; 32 leaves a wide margin.
pub const MAX_VERTICES: usize = 32;

/// The vertex list of a [`ConvexPolygon`], without heap allocation.
pub type Vertices = ArrayVec<DVec2, MAX_VERTICES>;

/// Numerical tolerances of the 2D geometry, relative to a length scale of the
/// problem (the lattice spacing l_p, or the size of the polygons in contact), so
/// that they do not depend on the unit of length.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    /// A point whose distance to a line is below `on_line × scale` lies on it:
    /// it is kept by a clip and creates no new vertex. 1e-12 is a few thousand
    /// ulps of O(1) coordinates: round-off, not geometry.
    pub on_line: f64,
    /// Edges, and gaps between crossing points, shorter than `min_edge × scale`
    /// have zero length (cells that meet at a point share no edge; coincident
    /// vertices merge). 1e-9 is far below any physical edge of the model.
    pub min_edge: f64,
    /// An overlap with area below `min_area × scale²` is no contact (slivers of
    /// round-off between touching neighbours). 1e-12.
    pub min_area: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            on_line: 1e-12,
            min_edge: 1e-9,
            min_area: 1e-12,
        }
    }
}

/// z component of the cross product a × b (the 2D "perp dot" product).
#[inline]
pub fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Below this (2⁻²⁷), sin φ rounds to φ and cos φ to 1.
pub const TINY_ANGLE: f64 = 1.0 / 134_217_728.0;

/// The rotation (cos φ, sin φ) by `angle` φ (rad), as [`DVec2::from_angle`].
///
/// # Model
/// Polygons of a bar turn little: for |φ| ≤ 1/32 the Taylor series to φ⁹
/// (sine) and φ⁸ (cosine) leave out less than φ¹⁰/10! < 2.5e-22, far below
/// the rounding, so this agrees with the library's sin_cos to an ulp or so
/// (2 at most, tested) without its call, which was a third of the cost of
/// moving the outlines each step. Larger angles call sin_cos.
#[inline]
pub fn rotation(angle: f64) -> DVec2 {
    if angle.abs() > 1.0 / 32.0 {
        return DVec2::from_angle(angle);
    }
    if angle.abs() < TINY_ANGLE {
        // What the series rounds to; skips the subnormal powers of the
        // ~1e-200 angles that the numerical precursor of a wave leaves in a
        // bar at rest (subnormal arithmetic is a hundred times slower).
        return DVec2::new(1.0, angle);
    }
    let a2 = angle * angle;
    let sin = angle
        + angle * a2 * (-1.0 / 6.0 + a2 * (1.0 / 120.0 + a2 * (-1.0 / 5040.0 + a2 / 362_880.0)));
    let cos = 1.0 + a2 * (-0.5 + a2 * (1.0 / 24.0 + a2 * (-1.0 / 720.0 + a2 / 40_320.0)));
    DVec2::new(cos, sin)
}

/// Twice the signed area of a closed polygon (positive when counter-clockwise).
///
/// # Model
/// Shoelace formula 2A = Σ_k (x_k − o) × (x_{k+1} − o), o = x_0 (the origin is
/// moved to the first vertex so that far-away polygons keep their digits); m².
#[inline]
pub fn twice_signed_area(vertices: &[DVec2]) -> f64 {
    let Some(&origin) = vertices.first() else {
        return 0.0;
    };
    let mut sum = 0.0;
    for k in 1..vertices.len().saturating_sub(1) {
        sum += cross(vertices[k] - origin, vertices[k + 1] - origin);
    }
    sum
}

/// Signed area of a closed polygon (m², positive when counter-clockwise).
#[inline]
pub fn signed_area(vertices: &[DVec2]) -> f64 {
    0.5 * twice_signed_area(vertices)
}

/// Area A and centroid c of a closed polygon (m², m).
///
/// # Model
/// Fan triangulation from x_0: A = Σ A_k, c = Σ A_k (x_0 + x_k + x_{k+1})/3 / A,
/// with A_k = ½ (x_k − x_0) × (x_{k+1} − x_0) signed (the standard shoelace
/// centroid). A degenerate polygon (|A| = 0) returns the mean of its vertices.
pub fn area_centroid(vertices: &[DVec2]) -> (f64, DVec2) {
    let Some(&origin) = vertices.first() else {
        return (0.0, DVec2::ZERO);
    };
    let mut twice_area = 0.0;
    let mut moment = DVec2::ZERO;
    for k in 1..vertices.len().saturating_sub(1) {
        let (p, q) = (vertices[k] - origin, vertices[k + 1] - origin);
        let w = cross(p, q);
        twice_area += w;
        moment += w * (p + q);
    }
    if twice_area == 0.0 {
        let mean = vertices.iter().copied().sum::<DVec2>() / vertices.len() as f64;
        return (0.0, mean);
    }
    // Σ w (p + q) / 3 / (Σ w): the 1/3 of the triangle centroid (0 + p + q)/3.
    (0.5 * twice_area, origin + moment / (3.0 * twice_area))
}

/// Polar second moment of area about the centroid, J = ∫ |r − c|² dA (m⁴).
///
/// # Model
/// For each fan triangle (c, x_k, x_{k+1}) with p = x_k − c, q = x_{k+1} − c:
/// J_k = (p × q)/12 · (p·p + p·q + q·q); J = Σ J_k (e.g. Steger, "On the
/// calculation of arbitrary moments of polygons", 1996). The moment of inertia of
/// a polygon of density ρ and thickness t is ρ t J (docs/model.md §2.1). Positive for
/// a counter-clockwise polygon.
pub fn polar_second_moment(vertices: &[DVec2]) -> f64 {
    let (_, c) = area_centroid(vertices);
    let n = vertices.len();
    let mut sum = 0.0;
    for k in 0..n {
        let p = vertices[k] - c;
        let q = vertices[(k + 1) % n] - c;
        sum += cross(p, q) * (p.dot(p) + p.dot(q) + q.dot(q));
    }
    sum / 12.0
}

/// Diameter of the circle of the same area, d = √(4A/π) (m).
#[inline]
pub fn equivalent_diameter(area: f64) -> f64 {
    (4.0 * area / std::f64::consts::PI).sqrt()
}

/// Mass and moment of inertia of a polygonal plate (kg, kg m²).
///
/// # Model
/// m = ρ A t and I = ρ t J, J the polar second moment of area about the
/// centroid ([`polar_second_moment`]); ρ the density (kg/m³), t the
/// out-of-plane thickness (m) (docs/model.md §2.1, §2.6: t = l_p).
#[inline]
pub fn mass_properties(vertices: &[DVec2], density: f64, thickness: f64) -> (f64, f64) {
    let area = signed_area(vertices);
    (
        density * area * thickness,
        density * thickness * polar_second_moment(vertices),
    )
}

/// Whether the polygon is convex and counter-clockwise: every turn x_{k−1} → x_k
/// → x_{k+1} is a left turn or straight, within `on_line × scale`, and the area
/// is positive.
pub fn is_convex_ccw(vertices: &[DVec2], scale: f64, tolerances: &Tolerances) -> bool {
    let n = vertices.len();
    if n < 3 || twice_signed_area(vertices) <= 0.0 {
        return false;
    }
    let eps = tolerances.on_line * scale;
    (0..n).all(|k| {
        let a = vertices[k];
        let b = vertices[(k + 1) % n];
        let c = vertices[(k + 2) % n];
        let edge = b - a;
        let length = edge.length();
        // Distance of c to the line through a, b (to the left is positive).
        length == 0.0 || cross(edge, c - a) / length >= -eps
    })
}

/// Whether point `p` lies in the closed convex CCW polygon, boundary included
/// within `on_line × scale`.
pub fn contains_point(vertices: &[DVec2], p: DVec2, scale: f64, tolerances: &Tolerances) -> bool {
    let n = vertices.len();
    let eps = tolerances.on_line * scale;
    (0..n).all(|k| {
        let a = vertices[k];
        let edge = vertices[(k + 1) % n] - a;
        let length = edge.length();
        length == 0.0 || cross(edge, p - a) / length >= -eps
    })
}

/// Whether point `p` lies strictly inside the convex CCW polygon: farther than
/// `on_line × scale` from every edge line.
pub fn strictly_contains_point(
    vertices: &[DVec2],
    p: DVec2,
    scale: f64,
    tolerances: &Tolerances,
) -> bool {
    let n = vertices.len();
    let eps = tolerances.on_line * scale;
    n >= 3
        && (0..n).all(|k| {
            let a = vertices[k];
            let edge = vertices[(k + 1) % n] - a;
            let length = edge.length();
            length > 0.0 && cross(edge, p - a) / length > eps
        })
}

/// The ways a vertex list fails to be a [`ConvexPolygon`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolygonError {
    #[error("a polygon needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    #[error("a polygon may have at most {MAX_VERTICES} vertices, got {0}")]
    TooManyVertices(usize),
    #[error("the vertices are not a convex counter-clockwise polygon of positive area")]
    NotConvex,
}

/// A convex polygon: at most [`MAX_VERTICES`] vertices, counter-clockwise, in
/// metres. In the solid it is stored in the body frame (centroid at the origin)
/// and moved to the lab frame with [`ConvexPolygon::transformed`] when needed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ConvexPolygon {
    vertices: Vertices,
}

impl ConvexPolygon {
    /// The polygon with these vertices, checked to be convex and CCW within the
    /// default tolerances, relative to the polygon's own size.
    pub fn new(vertices: &[DVec2]) -> Result<ConvexPolygon, PolygonError> {
        if vertices.len() < 3 {
            return Err(PolygonError::TooFewVertices(vertices.len()));
        }
        if vertices.len() > MAX_VERTICES {
            return Err(PolygonError::TooManyVertices(vertices.len()));
        }
        let polygon = ConvexPolygon::new_unchecked(vertices);
        let scale = polygon.size();
        if !is_convex_ccw(vertices, scale, &Tolerances::default()) {
            return Err(PolygonError::NotConvex);
        }
        Ok(polygon)
    }

    /// The polygon with these vertices, trusted to be convex and CCW (the output
    /// of a clip). Panics when there are more than [`MAX_VERTICES`].
    pub fn new_unchecked(vertices: &[DVec2]) -> ConvexPolygon {
        let mut list = Vertices::new();
        list.try_extend_from_slice(vertices)
            .expect("polygon has more than MAX_VERTICES vertices");
        ConvexPolygon { vertices: list }
    }

    /// Axis-aligned rectangle [min.x, max.x] × [min.y, max.y], CCW from `min`.
    pub fn rectangle(min: DVec2, max: DVec2) -> ConvexPolygon {
        ConvexPolygon::new_unchecked(&[
            min,
            DVec2::new(max.x, min.y),
            max,
            DVec2::new(min.x, max.y),
        ])
    }

    /// Regular polygon with `n` vertices on the circle of radius `radius` about
    /// `center`, the first at angle `phase` (rad).
    pub fn regular(n: usize, center: DVec2, radius: f64, phase: f64) -> ConvexPolygon {
        let mut list = Vertices::new();
        for k in 0..n {
            let angle = phase + std::f64::consts::TAU * k as f64 / n as f64;
            list.push(center + radius * DVec2::from_angle(angle));
        }
        ConvexPolygon { vertices: list }
    }

    #[inline]
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Area (m²).
    #[inline]
    pub fn area(&self) -> f64 {
        signed_area(&self.vertices)
    }

    /// Centroid (m).
    #[inline]
    pub fn centroid(&self) -> DVec2 {
        area_centroid(&self.vertices).1
    }

    /// Polar second moment of area about the centroid (m⁴); see
    /// [`polar_second_moment`].
    #[inline]
    pub fn polar_second_moment(&self) -> f64 {
        polar_second_moment(&self.vertices)
    }

    /// Diameter of the circle of equal area (m); see [`equivalent_diameter`].
    #[inline]
    pub fn equivalent_diameter(&self) -> f64 {
        equivalent_diameter(self.area())
    }

    /// The larger side of the bounding box (m): the length scale of the
    /// tolerances.
    pub fn size(&self) -> f64 {
        let (min, max) = self.bounds();
        (max - min).max_element()
    }

    /// Corners of the axis-aligned bounding box (m).
    pub fn bounds(&self) -> (DVec2, DVec2) {
        self.vertices.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        )
    }

    /// Largest distance from `point` to a vertex (m).
    pub fn radius_about(&self, point: DVec2) -> f64 {
        self.vertices
            .iter()
            .map(|v| v.distance_squared(point))
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// The polygon rotated by `angle` (rad, CCW) about the origin, then moved by
    /// `translation`: x ↦ translation + R(angle) x. With body-frame vertices
    /// (centroid at the origin) this places a polygon at its state (x, φ).
    pub fn transformed(&self, angle: f64, translation: DVec2) -> ConvexPolygon {
        let rotation = DVec2::from_angle(angle);
        let mut list = Vertices::new();
        for &v in &self.vertices {
            list.push(translation + rotation.rotate(v));
        }
        ConvexPolygon { vertices: list }
    }

    /// Overwrites this polygon with `body` placed at (`translation`, `angle`):
    /// [`ConvexPolygon::transformed`] without building a new vertex list, so
    /// that moving every polygon each step touches only the vertices in use.
    #[inline]
    pub fn set_transformed(&mut self, body: &ConvexPolygon, angle: f64, translation: DVec2) {
        let rotation = DVec2::from_angle(angle);
        self.vertices.clear();
        for &v in &body.vertices {
            self.vertices.push(translation + rotation.rotate(v));
        }
    }

    /// The centroid and the polygon moved so that its centroid is the origin:
    /// the body-frame shape of a polygon whose state is (centroid, φ = 0).
    pub fn centred(&self) -> (DVec2, ConvexPolygon) {
        let c = self.centroid();
        (c, self.translated(-c))
    }

    /// The polygon moved by `translation`.
    pub fn translated(&self, translation: DVec2) -> ConvexPolygon {
        self.transformed(0.0, translation)
    }

    /// Whether `p` lies in the closed polygon (boundary within the default
    /// tolerance relative to the polygon's size).
    pub fn contains(&self, p: DVec2) -> bool {
        contains_point(&self.vertices, p, self.size(), &Tolerances::default())
    }
}

/// The vertices of many convex polygons in one array, polygon k at
/// `vertices[start[k]..start[k + 1]]`: the body-frame shapes and lab-frame
/// outlines of a solid in the time step. About 6 vertices a Voronoi cell, so
/// an outline is ~100 contiguous bytes, where a [`ConvexPolygon`] reserves
/// room for [`MAX_VERTICES`]; moving every polygon each step then streams
/// through memory instead of missing the cache on every polygon.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Outlines {
    start: Vec<u32>,
    vertices: Vec<DVec2>,
    /// Bounding box (min, max) of each outline: made with the vertices, used
    /// by every overlap test of the polygon.
    bounds: Vec<(DVec2, DVec2)>,
}

/// A convex polygon's vertices with their bounding box (min, max).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounded<'a> {
    pub vertices: &'a [DVec2],
    pub bounds: (DVec2, DVec2),
}

impl<'a> Bounded<'a> {
    /// The vertices with the box computed here.
    #[inline]
    pub fn new(vertices: &'a [DVec2]) -> Bounded<'a> {
        Bounded {
            vertices,
            bounds: bounding_box(vertices),
        }
    }
}

/// Corners (min, max) of the axis-aligned bounding box of `vertices`.
#[inline]
pub fn bounding_box(vertices: &[DVec2]) -> (DVec2, DVec2) {
    vertices.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &v| (lo.min(v), hi.max(v)),
    )
}

/// Polygons per task of [`Outlines::set_transformed`]: a few microseconds of
/// work. It does not change any result.
const OUTLINES_PER_TASK: usize = 512;

impl Outlines {
    /// The outlines of `polygons`, in order.
    pub fn new(polygons: &[ConvexPolygon]) -> Outlines {
        let mut start = Vec::with_capacity(polygons.len() + 1);
        let mut vertices = Vec::new();
        start.push(0);
        for p in polygons {
            vertices.extend_from_slice(p.vertices());
            start.push(u32::try_from(vertices.len()).expect("too many vertices"));
        }
        let bounds = polygons
            .iter()
            .map(|p| bounding_box(p.vertices()))
            .collect();
        Outlines {
            start,
            vertices,
            bounds,
        }
    }

    pub fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The vertices of polygon `k`, counter-clockwise.
    #[inline]
    pub fn get(&self, k: usize) -> &[DVec2] {
        &self.vertices[self.start[k] as usize..self.start[k + 1] as usize]
    }

    /// The vertices of polygon `k` with their bounding box.
    #[inline]
    pub fn bounded(&self, k: usize) -> Bounded<'_> {
        Bounded {
            vertices: self.get(k),
            bounds: self.bounds[k],
        }
    }

    /// Polygon `k` as a [`ConvexPolygon`].
    pub fn polygon(&self, k: usize) -> ConvexPolygon {
        ConvexPolygon::new_unchecked(self.get(k))
    }

    /// Sets every outline k to outline k of `body` (same vertex counts)
    /// rotated by `angle[k]` and moved by `translation[k]`, exactly as
    /// [`ConvexPolygon::transformed`] does; in parallel, each outline written
    /// by one task, so the result does not depend on the number of threads.
    ///
    /// # Panics
    /// If `body` has other vertex counts or the slices other lengths.
    pub fn set_transformed(&mut self, body: &Outlines, angle: &[f64], translation: &[DVec2]) {
        assert!(
            body.vertices.len() == self.vertices.len()
                && angle.len() == self.len()
                && translation.len() == self.len(),
            "Outlines::set_transformed: mismatched outlines"
        );
        debug_assert!(body.start == self.start);
        transform_range(
            0..self.len(),
            &self.start,
            &mut self.vertices,
            &mut self.bounds,
            &body.vertices,
            angle,
            translation,
        );
    }
}

/// [`Outlines::set_transformed`] of the polygons in `range`, whose vertices
/// are `out` and `body` (starting at vertex `start[range.start]`) and boxes
/// `bounds`: halves in parallel down to [`OUTLINES_PER_TASK`] polygons.
fn transform_range(
    range: std::ops::Range<usize>,
    start: &[u32],
    out: &mut [DVec2],
    bounds: &mut [(DVec2, DVec2)],
    body: &[DVec2],
    angle: &[f64],
    translation: &[DVec2],
) {
    let first = start[range.start] as usize;
    if range.len() <= OUTLINES_PER_TASK {
        for (k, bound) in range.clone().zip(bounds) {
            let rotation = rotation(angle[k]);
            let (a, b) = (start[k] as usize - first, start[k + 1] as usize - first);
            for (w, &v) in out[a..b].iter_mut().zip(&body[a..b]) {
                *w = translation[k] + rotation.rotate(v);
            }
            *bound = bounding_box(&out[a..b]);
        }
        return;
    }
    let mid = range.start + range.len() / 2;
    let split = start[mid] as usize - first;
    let (out_low, out_high) = out.split_at_mut(split);
    let (bounds_low, bounds_high) = bounds.split_at_mut(mid - range.start);
    let (body_low, body_high) = body.split_at(split);
    rayon::join(
        || {
            transform_range(
                range.start..mid,
                start,
                out_low,
                bounds_low,
                body_low,
                angle,
                translation,
            )
        },
        || {
            transform_range(
                mid..range.end,
                start,
                out_high,
                bounds_high,
                body_high,
                angle,
                translation,
            )
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_rotations_agree_with_sin_cos_to_the_last_bits() {
        let mut angles = vec![0.0, -0.0, 1e-300, 1e-9, -0.03, 0.03125, 0.0313, -0.7, 4.0];
        angles.extend((1..2000).map(|k| 0.04 * ((k as f64) * 0.618).sin() / k as f64));
        for angle in angles {
            let (sin, cos) = angle.sin_cos();
            let r = rotation(angle);
            let ulp = |x: f64| f64::EPSILON * x.abs().max(f64::MIN_POSITIVE);
            assert!(
                (r.x - cos).abs() <= 2.0 * ulp(cos),
                "cos {angle}: {} vs {cos}",
                r.x
            );
            assert!(
                (r.y - sin).abs() <= 2.0 * ulp(sin),
                "sin {angle}: {} vs {sin}",
                r.y
            );
        }
    }
}
