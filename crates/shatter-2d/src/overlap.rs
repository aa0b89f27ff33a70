//! The overlap (repulsion) force between two convex polygons (docs/model.md §2.2):
//! their intersection polygon, its area, the contact line between the two points
//! where the outlines cross, and the loads with damping and Coulomb friction.
//!
//! Sign convention, as in the 3D contacts (`shatter_3d::contact`): every load is
//! the one **on polygon i** (the first argument); polygon j receives the opposite
//! force, applied at the same point, and its own torque.

use crate::clip::{CLIP_CAPACITY, Side, TaggedPolygon};
use crate::polygon::{Bounded, Tolerances, area_centroid, bounding_box, cross, twice_signed_area};
use arrayvec::ArrayVec;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Which outline an edge of the intersection polygon lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outline {
    /// An edge (or piece of one) of polygon i.
    I,
    /// An edge (or piece of one) of polygon j.
    J,
}

/// The intersection of two convex CCW polygons i and j, each edge tagged by the
/// outline it lies on; near-duplicate vertices (closer than `min_edge · scale`)
/// are merged.
///
/// # Model
/// Sutherland–Hodgman: polygon i clipped by the inner half-plane of every edge
/// of j, with the cases and the tolerance band of
/// [`clip_half_plane`](crate::clip::clip_half_plane) (distances measured along
/// the unnormalised edge normal, which saves a division per edge). O(n m), no
/// allocation. The result is empty when the polygons are disjoint; it is
/// polygon i (j) when i lies inside j (j in i).
pub fn intersection(
    polygon_i: &[DVec2],
    polygon_j: &[DVec2],
    scale: f64,
    tolerances: &Tolerances,
) -> TaggedPolygon<Outline> {
    let mut scratch = OverlapScratch::new();
    let box_i = bounding_box(polygon_i);
    let overlap = scratch.intersect(polygon_i, box_i, polygon_j, scale, tolerances);
    let mut out = TaggedPolygon::new();
    for (&v, &code) in overlap.vertices().iter().zip(overlap.tags()) {
        out.push(v, outline_of(code));
    }
    out
}

/// Edge codes of the clip buffers: code k < [`J_EDGE`] is edge k of polygon
/// i (from vertex k to k + 1), code `J_EDGE + k` edge k of polygon j.
const J_EDGE: u8 = 128;

/// The outline an edge code lies on.
#[inline]
fn outline_of(code: u8) -> Outline {
    if code >= J_EDGE {
        Outline::J
    } else {
        Outline::I
    }
}

/// Room for the intersection of two [`crate::polygon::MAX_VERTICES`]-gons
/// (at most n + m vertices), plus the one slot a clip writes ahead.
const OVERLAP_CAPACITY: usize = 2 * crate::polygon::MAX_VERTICES + 2;

/// A clip buffer: vertices and the code of the edge leaving each (which
/// outline and which of its edges, see [`J_EDGE`]).
#[derive(Clone, Debug)]
struct ClipBuffer {
    vertices: [DVec2; OVERLAP_CAPACITY],
    tags: [u8; OVERLAP_CAPACITY],
    len: usize,
}

impl ClipBuffer {
    fn new() -> ClipBuffer {
        ClipBuffer {
            vertices: [DVec2::ZERO; OVERLAP_CAPACITY],
            tags: [0; OVERLAP_CAPACITY],
            len: 0,
        }
    }

    #[inline]
    fn vertices(&self) -> &[DVec2] {
        &self.vertices[..self.len]
    }

    #[inline]
    fn tags(&self) -> &[u8] {
        &self.tags[..self.len]
    }
}

/// The working memory of the overlap kernel, made once and reused for many
/// pairs (a worker's share of a step): its buffers keep their length in a
/// register while a clip fills them, which makes the clip about a tenth
/// faster than with growable lists.
#[derive(Clone, Debug)]
pub struct OverlapScratch {
    buffers: [ClipBuffer; 2],
    distances: [f64; OVERLAP_CAPACITY],
}

impl Default for OverlapScratch {
    fn default() -> Self {
        OverlapScratch::new()
    }
}

impl OverlapScratch {
    pub fn new() -> OverlapScratch {
        OverlapScratch {
            buffers: [ClipBuffer::new(), ClipBuffer::new()],
            distances: [0.0; OVERLAP_CAPACITY],
        }
    }

    /// [`intersection`] of i (with bounding box `box_i`) and j. An edge of j
    /// whose line cuts nothing off (the box of i inside it, or every vertex
    /// inside or on it: most edges, for neighbours that overlap by a sliver)
    /// costs no clip — the clip would return its input unchanged.
    fn intersect(
        &mut self,
        polygon_i: &[DVec2],
        box_i: (DVec2, DVec2),
        polygon_j: &[DVec2],
        scale: f64,
        tolerances: &Tolerances,
    ) -> &ClipBuffer {
        let on_line = tolerances.on_line * scale;
        let (centre, half) = (0.5 * (box_i.0 + box_i.1), 0.5 * (box_i.1 - box_i.0));
        let [a, b] = &mut self.buffers;
        let (mut input, mut output) = (a, b);
        // Until the first cut the polygon is i itself, read in place.
        let mut cut = false;
        let distances = &mut self.distances;
        let m = polygon_j.len();
        for k in 0..m {
            let vertices = if cut { input.vertices() } else { polygon_i };
            if vertices.is_empty() {
                break;
            }
            let (p, q) = (polygon_j[k], polygon_j[if k + 1 == m { 0 } else { k + 1 }]);
            if p == q {
                continue;
            }
            // The farthest corner of the box beyond the line, times |q − p|:
            // at least on_line inside, and every vertex of the clipped polygon
            // (within the box, up to round-off far below on_line) is inside.
            let edge = q - p;
            let length2 = edge.length_squared();
            let beyond = cross(centre - p, edge) + half.x * edge.y.abs() + half.y * edge.x.abs();
            if beyond <= 0.0 && beyond * beyond >= on_line * on_line * length2 {
                continue;
            }
            // Distances times |q − p|, along the unnormalised outward normal,
            // against the band on_line in the same units: no division.
            let normal = DVec2::new(edge.y, -edge.x);
            let band = on_line * length2.sqrt();
            let mut outside = false;
            for (d, &v) in distances.iter_mut().zip(vertices) {
                *d = normal.dot(v - p);
                outside |= *d > band;
            }
            if outside {
                let line = Line {
                    origin: p,
                    normal,
                    inverse_length2: 1.0 / length2,
                };
                if cut {
                    let tags = &input.tags;
                    clip_into(
                        input.vertices(),
                        |k| tags[k],
                        distances,
                        &line,
                        band,
                        J_EDGE + k as u8,
                        output,
                    );
                    std::mem::swap(&mut input, &mut output);
                } else {
                    clip_into(
                        polygon_i,
                        |k| k as u8,
                        distances,
                        &line,
                        band,
                        J_EDGE + k as u8,
                        input,
                    );
                    cut = true;
                }
            }
        }
        if !cut {
            // i lies in j (or they coincide): the overlap is i.
            let n = polygon_i.len();
            input.vertices[..n].copy_from_slice(polygon_i);
            for (k, tag) in input.tags[..n].iter_mut().enumerate() {
                *tag = k as u8;
            }
            input.len = n;
        }
        merge_close_vertices(input, tolerances.min_edge * scale);
        input
    }
}

/// A clipping line through `origin` with the unnormalised outward normal
/// `normal` (1/|normal|² = `inverse_length2`, so that projecting a crossing
/// back onto the line needs no second division): the inside is
/// normal·(p − origin) ≤ 0.
#[derive(Clone, Copy, Debug)]
struct Line {
    origin: DVec2,
    normal: DVec2,
    inverse_length2: f64,
}

/// [`clip_by_distances`](crate::clip::clip_by_distances) of the polygon
/// `vertices` (edge k tagged `tag_of(k)`) by a [`Line`] into `output`,
/// `distances` and `on_line` in the line's units (the same cases, in the same
/// order), the new edge tagged `new_tag` (the code of the line's edge of j).
#[inline]
fn clip_into(
    vertices: &[DVec2],
    tag_of: impl Fn(usize) -> u8,
    distances: &[f64; OVERLAP_CAPACITY],
    line: &Line,
    on_line: f64,
    new_tag: u8,
    output: &mut ClipBuffer,
) {
    let side = |d: f64| Side::of(d, on_line);
    let n = vertices.len();
    let mut len = 0;
    for k in 0..n {
        let next = if k + 1 == n { 0 } else { k + 1 };
        let (p, q) = (vertices[k], vertices[next]);
        let (dp, dq) = (distances[k], distances[next]);
        let tag = tag_of(k);
        let crossing = || {
            let x = p + (q - p) * (dp / (dp - dq));
            // Back onto the line (see clip_by_distances).
            x - (line.normal.dot(x - line.origin) * line.inverse_length2) * line.normal
        };
        let (vertex, vertex_tag, count) = match (side(dp), side(dq)) {
            (Side::Outside, Side::Inside) => (crossing(), tag, 1),
            (Side::Outside, _) => continue,
            (Side::Inside, Side::Outside) => {
                output.vertices[len + 1] = crossing();
                output.tags[len + 1] = new_tag;
                (p, tag, 2)
            }
            (Side::On, Side::Outside) => (p, new_tag, 1),
            (_, _) => (p, tag, 1),
        };
        output.vertices[len] = vertex;
        output.tags[len] = vertex_tag;
        len += count;
    }
    output.len = len;
}

/// [`TaggedPolygon::merge_close_vertices`] of a [`ClipBuffer`] (with squared
/// distances: no square root per vertex).
fn merge_close_vertices(polygon: &mut ClipBuffer, min_edge: f64) {
    let min_edge2 = min_edge * min_edge;
    let mut kept = 0;
    for k in 0..polygon.len {
        let (v, tag) = (polygon.vertices[k], polygon.tags[k]);
        if kept > 0 && polygon.vertices[kept - 1].distance_squared(v) < min_edge2 {
            polygon.tags[kept - 1] = tag;
        } else {
            polygon.vertices[kept] = v;
            polygon.tags[kept] = tag;
            kept += 1;
        }
    }
    while kept > 1 && polygon.vertices[kept - 1].distance_squared(polygon.vertices[0]) < min_edge2 {
        kept -= 1;
    }
    polygon.len = kept;
}

/// How the contact line was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactLineKind {
    /// The outlines cross in exactly two points P₁, P₂ (every shallow overlap).
    Crossing,
    /// They cross in more than two (a deep or sliver-like overlap): P₁, P₂ are
    /// the two crossings farthest apart.
    Widest,
    /// They do not cross: one polygon lies inside the other (or they
    /// coincide). There is no contact line; the force acts at the overlap's
    /// centroid along the line of centres, and is zero when the centroids
    /// coincide.
    Inclusion,
}

/// The geometry of one overlap: everything the force law needs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactGeometry {
    /// Area A of the intersection polygon (m²).
    pub area: f64,
    /// Centroid of the intersection polygon (m).
    pub overlap_centroid: DVec2,
    /// End points of the contact line (m); both equal `point` for
    /// [`ContactLineKind::Inclusion`].
    pub p1: DVec2,
    pub p2: DVec2,
    /// Where the force acts: the midpoint of P₁P₂, or the overlap's centroid for
    /// an inclusion (m).
    pub point: DVec2,
    /// Unit normal, from j toward i: the direction of the force on i. Zero when
    /// no direction is defined (coinciding centroids in an inclusion).
    pub normal: DVec2,
    pub kind: ContactLineKind,
}

/// The points where the two outlines cross: vertices of the intersection
/// polygon whose incoming and outgoing edges lie on different outlines, with
/// crossings closer than `min_edge` merged.
pub fn outline_crossings(
    overlap: &TaggedPolygon<Outline>,
    min_edge: f64,
) -> ArrayVec<DVec2, CLIP_CAPACITY> {
    let mut crossings = ArrayVec::new();
    let tags = &overlap.tags;
    outline_crossings_in(&overlap.vertices, |k| tags[k], min_edge, &mut crossings);
    crossings
}

/// [`outline_crossings`] of the polygon (`vertices`, `tags`) into `crossings`
/// (cleared first), without moving a full-capacity list on return.
fn outline_crossings_in(
    vertices: &[DVec2],
    outline: impl Fn(usize) -> Outline,
    min_edge: f64,
    crossings: &mut ArrayVec<DVec2, CLIP_CAPACITY>,
) {
    crossings.clear();
    let n = vertices.len();
    for (k, &v) in vertices.iter().enumerate() {
        let incoming = outline(if k == 0 { n - 1 } else { k - 1 });
        if incoming != outline(k)
            && crossings
                .last()
                .is_none_or(|last| last.distance(v) >= min_edge)
        {
            crossings.push(v);
        }
    }
    while crossings.len() > 1 && crossings[0].distance(crossings[crossings.len() - 1]) < min_edge {
        crossings.pop();
    }
}

/// The overlap of polygons i and j (lab-frame CCW vertices) and its contact
/// line; `None` when they do not overlap by more than `min_area · scale²`, with
/// scale the smaller bounding-box size of the two.
///
/// # Model
/// docs/model.md §2.2 (Tillemans & Herrmann, Physica A 217, 261 (1995); Kun &
/// Herrmann, Comput. Methods Appl. Mech. Eng. 138, 3 (1996)): the intersection
/// polygon gives the area A; its outline crosses from one polygon's boundary to
/// the other's at P₁, P₂, the contact line. The normal is ⟂ P₁P₂ with the sign
/// that points from j's centroid toward i's, n·(c_i − c_j) ≥ 0 (it pushes the
/// polygons apart; a perpendicular tie takes the (P₂ − P₁) rotated by −90°).
/// Degenerate cases, handled by the tolerances:
/// - touching (a shared edge, a common vertex, a sliver of round-off): area
///   below the threshold, `None`;
/// - coincident vertices and vertices on the other's edges: merged or kept as
///   *on* the line by the clip, so they neither add nor lose crossings;
/// - more than two crossings: the farthest pair ([`ContactLineKind::Widest`]);
/// - no crossing (inclusion): see [`ContactLineKind::Inclusion`].
pub fn contact_geometry(
    polygon_i: &[DVec2],
    polygon_j: &[DVec2],
    centroid_i: DVec2,
    centroid_j: DVec2,
    tolerances: &Tolerances,
) -> Option<ContactGeometry> {
    contact_geometry_in(
        &mut OverlapScratch::new(),
        Bounded::new(polygon_i),
        Bounded::new(polygon_j),
        centroid_i,
        centroid_j,
        tolerances,
    )
}

/// [`contact_geometry`] with reused working memory and known bounding boxes.
#[inline]
pub fn contact_geometry_in(
    scratch: &mut OverlapScratch,
    polygon_i: Bounded<'_>,
    polygon_j: Bounded<'_>,
    centroid_i: DVec2,
    centroid_j: DVec2,
    tolerances: &Tolerances,
) -> Option<ContactGeometry> {
    // No edges known: the clip decides.
    let mut edges = CrossingEdges::UNKNOWN;
    contact_geometry_cached(
        scratch, polygon_i, polygon_j, centroid_i, centroid_j, tolerances, &mut edges,
    )
}

/// [`contact_geometry_in`] that first tries the edges on which the outlines
/// crossed at the last evaluation (`edges`), and updates them.
///
/// # Model
/// The same overlap polygon as the clip (up to round-off), found in O(n + m)
/// when the crossing structure is unchanged — as it is from one step to the
/// next for nearly every pair of pressed neighbours: see
/// [`CrossingEdges`]. When the test fails (the structure changed, a crossing
/// came near a vertex, vertices came near each other or near the other
/// outline), the clip of [`contact_geometry`] decides, and its crossing edges
/// are kept for the next step.
#[inline]
pub fn contact_geometry_cached(
    scratch: &mut OverlapScratch,
    polygon_i: Bounded<'_>,
    polygon_j: Bounded<'_>,
    centroid_i: DVec2,
    centroid_j: DVec2,
    tolerances: &Tolerances,
    edges: &mut CrossingEdges,
) -> Option<ContactGeometry> {
    let centre_line = centroid_i - centroid_j;
    cached_overlap(
        scratch,
        polygon_i,
        polygon_j,
        centre_line,
        tolerances,
        edges,
        |overlap, x1, x2| {
            let (area, overlap_centroid) = area_centroid(overlap);
            (
                area,
                line_geometry(area, overlap_centroid, x1, x2, centre_line),
            )
        },
        |g| g,
    )
}

/// The body of [`contact_geometry_cached`] and [`contact_line_cached`]: the
/// overlap from the crossing edges where they hold, read by `fast` (the
/// overlap's vertices and the crossing points P₁, P₂, giving the area and the
/// result), else the clip, read by `slow`. `None` for no overlap or one of
/// area at most `tolerances.min_area` times the pair's scale squared.
#[inline]
#[allow(clippy::too_many_arguments)]
fn cached_overlap<T>(
    scratch: &mut OverlapScratch,
    polygon_i: Bounded<'_>,
    polygon_j: Bounded<'_>,
    centre_line: DVec2,
    tolerances: &Tolerances,
    edges: &mut CrossingEdges,
    fast: impl FnOnce(&[DVec2], DVec2, DVec2) -> (f64, T),
    slow: impl FnOnce(ContactGeometry) -> T,
) -> Option<T> {
    let scale = pair_scale(polygon_i.bounds, polygon_j.bounds);
    if *edges != CrossingEdges::UNKNOWN
        && let Some((x1, x2)) = scratch.overlap_from_crossings(
            polygon_i.vertices,
            polygon_j.vertices,
            *edges,
            scale,
            tolerances,
        )
    {
        let (area, result) = fast(scratch.buffers[0].vertices(), x1, x2);
        if area <= tolerances.min_area * scale * scale {
            return None;
        }
        return Some(result);
    }
    clipped_geometry(
        scratch,
        polygon_i,
        polygon_j,
        scale,
        centre_line,
        tolerances,
        edges,
    )
    .map(slow)
}

/// What the force law reads of an overlap: its area, the point where the
/// force acts and the unit normal from j toward i (the fields of
/// [`ContactGeometry`] of the same name).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLine {
    /// Area A of the intersection polygon (m²).
    pub area: f64,
    /// Where the force acts (m).
    pub point: DVec2,
    /// Unit normal from j toward i; zero when none is defined.
    pub normal: DVec2,
}

impl From<ContactGeometry> for ContactLine {
    #[inline]
    fn from(g: ContactGeometry) -> ContactLine {
        ContactLine {
            area: g.area,
            point: g.point,
            normal: g.normal,
        }
    }
}

/// [`contact_geometry_cached`] for the force law alone: the same area, point
/// and normal to the last bit, without the overlap's centroid where the
/// crossing edges give the overlap (the centroid is only the force's point of
/// an inclusion, which the clip handles).
#[inline]
pub fn contact_line_cached(
    scratch: &mut OverlapScratch,
    polygon_i: Bounded<'_>,
    polygon_j: Bounded<'_>,
    centroid_i: DVec2,
    centroid_j: DVec2,
    tolerances: &Tolerances,
    edges: &mut CrossingEdges,
) -> Option<ContactLine> {
    let centre_line = centroid_i - centroid_j;
    cached_overlap(
        scratch,
        polygon_i,
        polygon_j,
        centre_line,
        tolerances,
        edges,
        |overlap, x1, x2| {
            // The area's sum as `area_centroid` forms it: the same bits.
            let area = 0.5 * twice_signed_area(overlap);
            let (point, normal) = line_point_normal(x1, x2, centre_line);
            (
                area,
                ContactLine {
                    area,
                    point,
                    normal,
                },
            )
        },
        ContactLine::from,
    )
}

/// The scale of a pair: the smaller bounding-box size of the two (m).
#[inline]
pub(crate) fn pair_scale(box_i: (DVec2, DVec2), box_j: (DVec2, DVec2)) -> f64 {
    (box_i.1 - box_i.0)
        .max_element()
        .min((box_j.1 - box_j.0).max_element())
}

/// The geometry of [`contact_geometry`] by the clip (`scale` the
/// [`pair_scale`]); `edges` gets the crossing edges of the overlap when its
/// outlines cross in exactly two points, [`CrossingEdges::UNKNOWN`] otherwise.
#[inline]
fn clipped_geometry(
    scratch: &mut OverlapScratch,
    polygon_i: Bounded<'_>,
    polygon_j: Bounded<'_>,
    scale: f64,
    centre_line: DVec2,
    tolerances: &Tolerances,
    edges: &mut CrossingEdges,
) -> Option<ContactGeometry> {
    *edges = CrossingEdges::UNKNOWN;
    let box_i = polygon_i.bounds;
    let overlap = scratch.intersect(
        polygon_i.vertices,
        box_i,
        polygon_j.vertices,
        scale,
        tolerances,
    );
    if overlap.len < 3 {
        return None;
    }
    let (area, overlap_centroid) = area_centroid(overlap.vertices());
    if area <= tolerances.min_area * scale * scale {
        return None;
    }
    let min_edge = tolerances.min_edge * scale;
    let mut crossings = ArrayVec::new();
    let tags = overlap.tags();
    outline_crossings_in(
        overlap.vertices(),
        |k| outline_of(tags[k]),
        min_edge,
        &mut crossings,
    );
    match crossings.len() {
        0 | 1 => {
            let length = centre_line.length();
            let normal = if length > min_edge {
                centre_line / length
            } else {
                DVec2::ZERO
            };
            Some(ContactGeometry {
                area,
                overlap_centroid,
                p1: overlap_centroid,
                p2: overlap_centroid,
                point: overlap_centroid,
                normal,
                kind: ContactLineKind::Inclusion,
            })
        }
        2 => {
            *edges = CrossingEdges::of(tags);
            Some(line_geometry(
                area,
                overlap_centroid,
                crossings[0],
                crossings[1],
                centre_line,
            ))
        }
        _ => {
            let (a, b) = farthest_pair(&crossings);
            let mut geometry = line_geometry(area, overlap_centroid, a, b, centre_line);
            geometry.kind = ContactLineKind::Widest;
            Some(geometry)
        }
    }
}

/// The geometry of an overlap with the contact line P₁P₂ (kind
/// [`ContactLineKind::Crossing`]): the force acts at the midpoint, along the
/// perpendicular that points from j toward i (`centre_line` = c_i − c_j).
/// Symmetric in P₁, P₂ to the last bit.
#[inline]
fn line_geometry(
    area: f64,
    overlap_centroid: DVec2,
    p1: DVec2,
    p2: DVec2,
    centre_line: DVec2,
) -> ContactGeometry {
    let (point, normal) = line_point_normal(p1, p2, centre_line);
    ContactGeometry {
        area,
        overlap_centroid,
        p1,
        p2,
        point,
        normal,
        kind: ContactLineKind::Crossing,
    }
}

/// The midpoint of the contact line P₁P₂ and its unit perpendicular that
/// points along `centre_line` (c_i − c_j).
#[inline]
fn line_point_normal(p1: DVec2, p2: DVec2, centre_line: DVec2) -> (DVec2, DVec2) {
    let along = (p2 - p1).normalize();
    // Any perpendicular will do: the centroids fix the sign.
    let normal = DVec2::new(along.y, -along.x);
    let normal = if normal.dot(centre_line) < 0.0 {
        -normal
    } else {
        normal
    };
    (0.5 * (p1 + p2), normal)
}

/// The edges on which the outlines of two overlapping convex polygons i and
/// j cross, when they cross in exactly two points: ∂i enters j at X₁, on
/// edge `a1` of i and edge `b1` of j, and leaves it at X₂, on edge `a2` of i
/// and `b2` of j (edge k runs from vertex k to k + 1, CCW).
///
/// # Model
/// Given these edges the overlap is X₁, the vertices a1 + 1 … a2 of i, X₂,
/// the vertices b2 + 1 … b1 of j. That polygon **is** i ∩ j whenever
/// (checked in O(n + m), [`overlap_from_crossings`]):
/// 1. X₁ (X₂) lies inside both its edges (not within 1e-7 of their ends);
/// 2. the vertices a1 + 1 … a2 of i lie strictly inside j (beyond the clip's
///    on-line band of every edge line of j), and b2 + 1 … b1 of j strictly
///    inside i; with no vertex between, X₂ follows X₁ along edge a1 (X₁
///    follows X₂ along edge b1);
/// 3. consecutive vertices are farther apart than the clip's merging length.
///
/// Proof: by 1–2 the arc of ∂i from X₁ to X₂ lies in j, with its interior in
/// the interior of j, so it lies on ∂(i ∩ j); the arc of ∂j from X₂ to X₁
/// lies in i, so on ∂(i ∩ j) as well, and it meets the first only at X₁, X₂.
/// Two arcs of the Jordan curve ∂(i ∩ j) that share only their end points
/// make all of it. Round-off moves the vertices by ulps, as the clip does; 3
/// keeps the cases where the clip would merge vertices for the clip.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CrossingEdges {
    pub a1: u8,
    pub b1: u8,
    pub a2: u8,
    pub b2: u8,
}

impl Default for CrossingEdges {
    fn default() -> Self {
        CrossingEdges::UNKNOWN
    }
}

impl CrossingEdges {
    /// Nothing known: the clip decides.
    pub const UNKNOWN: CrossingEdges = CrossingEdges {
        a1: u8::MAX,
        b1: u8::MAX,
        a2: u8::MAX,
        b2: u8::MAX,
    };

    /// The crossing edges read off the edge codes of a clipped overlap whose
    /// outlines cross exactly twice (UNKNOWN when the codes say otherwise).
    fn of(tags: &[u8]) -> CrossingEdges {
        let mut edges = CrossingEdges::UNKNOWN;
        let mut found = 0;
        let n = tags.len();
        for k in 0..n {
            let (incoming, outgoing) = (tags[if k == 0 { n - 1 } else { k - 1 }], tags[k]);
            match (outline_of(incoming), outline_of(outgoing)) {
                (Outline::J, Outline::I) => {
                    (edges.a1, edges.b1) = (outgoing, incoming - J_EDGE);
                    found += 1;
                }
                (Outline::I, Outline::J) => {
                    (edges.a2, edges.b2) = (incoming, outgoing - J_EDGE);
                    found += 1;
                }
                _ => {}
            }
        }
        if found == 2 && edges.a1 != u8::MAX && edges.a2 != u8::MAX {
            edges
        } else {
            CrossingEdges::UNKNOWN
        }
    }
}

/// The overlap of i and j built from their [`CrossingEdges`] (its vertices,
/// X₁ and X₂), or `None` when the edges fail the checks that make it the
/// intersection — then [`contact_geometry`] must clip.
pub fn overlap_from_crossings(
    polygon_i: &[DVec2],
    polygon_j: &[DVec2],
    edges: CrossingEdges,
    tolerances: &Tolerances,
) -> Option<(Vec<DVec2>, DVec2, DVec2)> {
    let mut scratch = OverlapScratch::new();
    let scale = pair_scale(bounding_box(polygon_i), bounding_box(polygon_j));
    let (x1, x2) =
        scratch.overlap_from_crossings(polygon_i, polygon_j, edges, scale, tolerances)?;
    Some((scratch.buffers[0].vertices().to_vec(), x1, x2))
}

/// The [`CrossingEdges`] of the overlap of i and j found by the clip, or
/// [`CrossingEdges::UNKNOWN`] when the outlines do not cross in exactly two
/// points (or do not overlap).
pub fn crossing_edges(
    polygon_i: &[DVec2],
    polygon_j: &[DVec2],
    tolerances: &Tolerances,
) -> CrossingEdges {
    let mut edges = CrossingEdges::UNKNOWN;
    let centre = |p: &[DVec2]| p.iter().copied().sum::<DVec2>() / p.len() as f64;
    contact_geometry_cached(
        &mut OverlapScratch::new(),
        Bounded::new(polygon_i),
        Bounded::new(polygon_j),
        centre(polygon_i),
        centre(polygon_j),
        tolerances,
        &mut edges,
    );
    edges
}

/// How far (as a fraction of the edge) a crossing of [`CrossingEdges`] must
/// stay from the ends of its edges: far above the round-off of the crossing
/// parameters, even of nearly parallel edges.
pub(crate) const CROSSING_END: f64 = 1e-7;

/// How many times the clip's merging length consecutive vertices of an
/// overlap from [`CrossingEdges`] must be apart.
pub(crate) const SPACING: f64 = 16.0;

/// The crossing X = p + t (q − p) = r + u (s − r) of the segments p→q and
/// r→s, with t and u, when both lie in (CROSSING_END, 1 − CROSSING_END).
#[inline]
fn edge_crossing(p: DVec2, q: DVec2, r: DVec2, s: DVec2) -> Option<(DVec2, f64, f64)> {
    let (e, f, w) = (q - p, s - r, r - p);
    let inverse = 1.0 / cross(e, f);
    let t = cross(w, f) * inverse;
    let u = cross(w, e) * inverse;
    let inside = |x: f64| x > CROSSING_END && x < 1.0 - CROSSING_END;
    // NaN (parallel edges) fails both.
    (inside(t) && inside(u)).then(|| (p + t * e, t, u))
}

/// Whether `v` lies strictly inside the convex CCW polygon `polygon`: beyond
/// the band `on_line` (m) inside the line of every edge, as the clip sees a
/// vertex it keeps without a cut (a little farther: the band is scaled by
/// |e_x| + |e_y| ≥ |e|, which needs no square root).
#[inline]
fn strictly_inside(v: DVec2, polygon: &[DVec2], on_line: f64) -> bool {
    let mut inside = true;
    let mut p = polygon[polygon.len() - 1];
    for &q in polygon {
        let edge = q - p;
        // Distance times |edge| along the outward normal (edge.y, −edge.x).
        let d = edge.y * (v.x - p.x) - edge.x * (v.y - p.y);
        inside &= d < -on_line * (edge.x.abs() + edge.y.abs());
        p = q;
    }
    inside
}

/// Appends to `out` the crossing `start`, then the `count` vertices of
/// `polygon` that follow vertex `from`: one arc of the overlap's outline.
/// False (and `out` unfinished) as soon as one of those vertices is not
/// [`strictly_inside`] `other`.
#[inline]
fn push_arc(
    out: &mut ClipBuffer,
    start: DVec2,
    polygon: &[DVec2],
    from: usize,
    count: usize,
    other: &[DVec2],
    on_line: f64,
) -> bool {
    out.vertices[out.len] = start;
    out.len += 1;
    let mut k = from;
    for _ in 0..count {
        k = if k + 1 == polygon.len() { 0 } else { k + 1 };
        let v = polygon[k];
        if !strictly_inside(v, other, on_line) {
            return false;
        }
        out.vertices[out.len] = v;
        out.len += 1;
    }
    true
}

impl OverlapScratch {
    /// The overlap of i and j built from their [`CrossingEdges`] into the
    /// first buffer, with X₁ and X₂; `None` when the edges do not pass the
    /// checks of [`CrossingEdges`] (the clip must decide).
    fn overlap_from_crossings(
        &mut self,
        polygon_i: &[DVec2],
        polygon_j: &[DVec2],
        edges: CrossingEdges,
        scale: f64,
        tolerances: &Tolerances,
    ) -> Option<(DVec2, DVec2)> {
        let (n, m) = (polygon_i.len(), polygon_j.len());
        let (a1, b1, a2, b2) = (
            usize::from(edges.a1),
            usize::from(edges.b1),
            usize::from(edges.a2),
            usize::from(edges.b2),
        );
        if a1 >= n || a2 >= n || b1 >= m || b2 >= m {
            return None;
        }
        let next = |k: usize, len: usize| if k + 1 == len { 0 } else { k + 1 };
        let (x1, t1, u1) = edge_crossing(
            polygon_i[a1],
            polygon_i[next(a1, n)],
            polygon_j[b1],
            polygon_j[next(b1, m)],
        )?;
        let (x2, t2, u2) = edge_crossing(
            polygon_i[a2],
            polygon_i[next(a2, n)],
            polygon_j[b2],
            polygon_j[next(b2, m)],
        )?;
        // Vertices a1 + 1 … a2 of i and b2 + 1 … b1 of j.
        let count_i = if a2 >= a1 { a2 - a1 } else { a2 + n - a1 };
        let count_j = if b1 >= b2 { b1 - b2 } else { b1 + m - b2 };
        if (count_i == 0 && t2 <= t1) || (count_j == 0 && u1 <= u2) {
            return None;
        }
        let on_line = tolerances.on_line * scale;
        let out = &mut self.buffers[0];
        out.len = 0;
        if !push_arc(out, x1, polygon_i, a1, count_i, polygon_j, on_line)
            || !push_arc(out, x2, polygon_j, b2, count_j, polygon_i, on_line)
        {
            return None;
        }
        let len = out.len;
        let spacing = SPACING * tolerances.min_edge * scale;
        let spacing2 = spacing * spacing;
        let vertices = &out.vertices[..len];
        let mut apart = vertices[len - 1].distance_squared(vertices[0]) > spacing2;
        for pair in vertices.windows(2) {
            apart &= pair[0].distance_squared(pair[1]) > spacing2;
        }
        if !apart {
            return None;
        }
        Some((x1, x2))
    }
}

/// The first pair (in outline order) of points at the largest distance.
fn farthest_pair(points: &[DVec2]) -> (DVec2, DVec2) {
    let mut best = (points[0], points[1], -1.0);
    for (k, &a) in points.iter().enumerate() {
        for &b in &points[k + 1..] {
            let d = a.distance_squared(b);
            if d > best.2 {
                best = (a, b, d);
            }
        }
    }
    (best.0, best.1)
}

/// The characteristic length L_c of a pair (m).
///
/// # Model
/// **\[resolved\]** harmonic mean of the two equivalent diameters,
/// 1/L_c = ½ (1/d_i + 1/d_j), i.e. L_c = 2 d_i d_j/(d_i + d_j) (docs/model.md §2.2).
#[inline]
pub fn characteristic_length(d_i: f64, d_j: f64) -> f64 {
    2.0 * d_i * d_j / (d_i + d_j)
}

/// Magnitude of the elastic overlap force (N).
///
/// # Model
/// F = Y A t / L_c (docs/model.md §2.2; §2.6: the 2D model has thickness t):
/// Y the grains' Young's modulus (Pa), A the overlap area (m²), t the thickness
/// (m), L_c = [`characteristic_length`] (m).
#[inline]
pub fn overlap_force(area: f64, youngs_modulus: f64, thickness: f64, d_i: f64, d_j: f64) -> f64 {
    overlap_force_of(
        area,
        youngs_modulus,
        thickness,
        characteristic_length(d_i, d_j),
    )
}

/// [`overlap_force`] with the pair's L_c already known (m): F = Y A t / L_c.
#[inline]
pub fn overlap_force_of(area: f64, youngs_modulus: f64, thickness: f64, length: f64) -> f64 {
    youngs_modulus * area * thickness / length
}

/// What the contact law needs of a pair that does not change while both
/// polygons keep their shapes: L_c ([`characteristic_length`]) and m*
/// ([`reduced_mass`]). An engine computes them once per candidate pair; the
/// loads are the same to the last bit as with them computed at each step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairConstants {
    /// L_c (m).
    pub characteristic_length: f64,
    /// m* (kg).
    pub reduced_mass: f64,
}

impl PairConstants {
    /// The constants of bodies i and j.
    #[inline]
    pub fn of(body_i: &BodyState2, body_j: &BodyState2) -> PairConstants {
        PairConstants {
            characteristic_length: characteristic_length(
                body_i.equivalent_diameter,
                body_j.equivalent_diameter,
            ),
            reduced_mass: reduced_mass(body_i.mass, body_j.mass),
        }
    }
}

/// The reduced mass m* = m_i m_j/(m_i + m_j) (kg); m_i for an immovable j
/// (m_j = ∞, a fixed plate), and likewise.
#[inline]
pub fn reduced_mass(m_i: f64, m_j: f64) -> f64 {
    match (m_i.is_infinite(), m_j.is_infinite()) {
        (true, true) => f64::INFINITY,
        (true, false) => m_j,
        (false, true) => m_i,
        (false, false) => m_i * m_j / (m_i + m_j),
    }
}

/// The normal force of a contact from its elastic part F_e ≥ 0 and its
/// damping part F_d: max(F_e + F_d, 0). A contact only pushes (docs/model.md
/// §2.2: overlapping polygons "exert repulsive forces"); a separating contact
/// whose damping exceeds the elastic part carries no normal force.
#[inline]
pub fn repulsive_normal(elastic: f64, damping: f64) -> f64 {
    (elastic + damping).max(0.0)
}

/// Parameters of the 2D contact law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw2 {
    /// Young's modulus Y of the grains (Pa).
    pub youngs_modulus: f64,
    /// Out-of-plane thickness t (m).
    pub thickness: f64,
    /// Normal damping rate γ_n (1/s).
    pub normal_damping: f64,
    /// Tangential damping rate γ_t (1/s).
    pub tangential_damping: f64,
    /// Coulomb coefficient μ (1).
    pub friction_coefficient: f64,
    /// Whether tangential friction acts at all.
    pub friction: bool,
}

/// Rigid-body state of one polygon at a contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyState2 {
    /// Centroid (m).
    pub centroid: DVec2,
    /// Velocity of the centroid (m/s).
    pub velocity: DVec2,
    /// Angular velocity ω, counter-clockwise positive (rad/s).
    pub angular_velocity: f64,
    /// Mass (kg); `f64::INFINITY` for an immovable body.
    pub mass: f64,
    /// Equivalent diameter d = √(4A/π) (m).
    pub equivalent_diameter: f64,
}

impl BodyState2 {
    /// Velocity of the body's material point at `point` (m/s): v + ω ẑ × r.
    #[inline]
    pub fn velocity_at(&self, point: DVec2) -> DVec2 {
        self.motion().velocity_at(point)
    }

    /// The body's rigid motion.
    #[inline]
    pub fn motion(&self) -> BodyMotion2 {
        BodyMotion2 {
            centroid: self.centroid,
            velocity: self.velocity,
            angular_velocity: self.angular_velocity,
        }
    }
}

/// The rigid motion of one polygon: what the contact law reads of a body at
/// each step (its mass and size enter through [`PairConstants`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMotion2 {
    /// Centroid (m).
    pub centroid: DVec2,
    /// Velocity of the centroid (m/s).
    pub velocity: DVec2,
    /// Angular velocity ω, counter-clockwise positive (rad/s).
    pub angular_velocity: f64,
}

impl BodyMotion2 {
    /// Velocity of the body's material point at `point` (m/s): v + ω ẑ × r.
    #[inline]
    pub fn velocity_at(&self, point: DVec2) -> DVec2 {
        self.velocity + self.angular_velocity * (point - self.centroid).perp()
    }
}

/// Loads of one contact on polygon i, and its power dissipation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactLoads2 {
    /// Force on i (N); j receives −force at the same point.
    pub force: DVec2,
    /// Torque on i about its centroid (N m, counter-clockwise positive).
    pub torque_i: f64,
    /// Torque on j about its centroid (N m).
    pub torque_j: f64,
    /// Magnitude of the elastic part Y A t / L_c (N).
    pub elastic: f64,
    /// Power drained by damping and friction (W, ≥ 0 up to round-off).
    pub dissipation: f64,
}

/// The loads of an overlap on polygon i.
///
/// # Model
/// At the contact point P with normal n (from j toward i, [`contact_geometry`]),
/// v_ij = v_i(P) − v_j(P) the relative velocity of the two material points at P
/// (including the spins) and m* = [`reduced_mass`]:
/// - elastic: F_e = Y A t / L_c ([`overlap_force`]) along n;
/// - normal damping: F_d = −γ_n m* (v_ij·n) n;
/// - the normal force F_N = max(F_e + F_d·n, 0) ([`repulsive_normal`]): never
///   attractive;
/// - friction: F_s = −min(γ_t m* |v_s|, μ F_N) v̂_s, v_s = v_ij − (v_ij·n) n
///   (the Coulomb cap is μ times the normal force, as in the 3D law of
///   docs/model.md §3.2);
/// - torques about the centroids: τ_i = (P − c_i) × F, τ_j = (P − c_j) × (−F).
///
/// Both forces act at P, so the total force is zero exactly and the total torque
/// about any point is zero up to round-off. A contact without a normal (an
/// inclusion with coinciding centroids) returns zero loads.
#[inline]
pub fn contact_loads(
    geometry: &ContactGeometry,
    body_i: &BodyState2,
    body_j: &BodyState2,
    law: &ContactLaw2,
) -> ContactLoads2 {
    contact_loads_of(
        &ContactLine::from(*geometry),
        &body_i.motion(),
        &body_j.motion(),
        law,
        &PairConstants::of(body_i, body_j),
    )
}

/// [`contact_loads`] from the [`ContactLine`], the motions of the two bodies
/// and the pair's [`PairConstants`]: the same loads to the last bit.
#[inline]
pub fn contact_loads_of(
    line: &ContactLine,
    body_i: &BodyMotion2,
    body_j: &BodyMotion2,
    law: &ContactLaw2,
    constants: &PairConstants,
) -> ContactLoads2 {
    let n = line.normal;
    if n == DVec2::ZERO {
        return ContactLoads2::default();
    }
    let elastic = overlap_force_of(
        line.area,
        law.youngs_modulus,
        law.thickness,
        constants.characteristic_length,
    );
    let m_star = constants.reduced_mass;
    let point = line.point;
    let v = body_i.velocity_at(point) - body_j.velocity_at(point);
    let vn = v.dot(n);
    // Overlapping polygons only push: the damping may cancel the elastic
    // part of a separating contact, never turn it into a pull.
    let normal = repulsive_normal(elastic, -law.normal_damping * m_star * vn);
    let mut force = normal * n;
    let mut dissipation = -(normal - elastic) * vn;
    if law.friction {
        let slip = v - vn * n;
        let slip_speed = slip.length();
        if slip_speed > 0.0 {
            let magnitude = (law.tangential_damping * m_star * slip_speed)
                .min(law.friction_coefficient * normal);
            force -= magnitude * (slip / slip_speed);
            dissipation += magnitude * slip_speed;
        }
    }
    ContactLoads2 {
        force,
        torque_i: cross(point - body_i.centroid, force),
        torque_j: cross(point - body_j.centroid, -force),
        elastic,
        dissipation,
    }
}

/// Geometry and loads of the contact between polygons i and j (lab-frame
/// vertices), or `None` when they do not overlap: [`contact_geometry`] with the
/// bodies' centroids, then [`contact_loads`].
pub fn polygon_contact(
    polygon_i: &[DVec2],
    polygon_j: &[DVec2],
    body_i: &BodyState2,
    body_j: &BodyState2,
    law: &ContactLaw2,
    tolerances: &Tolerances,
) -> Option<(ContactGeometry, ContactLoads2)> {
    polygon_contact_in(
        &mut OverlapScratch::new(),
        Bounded::new(polygon_i),
        Bounded::new(polygon_j),
        body_i,
        body_j,
        law,
        tolerances,
    )
}

/// [`polygon_contact_in`] by [`contact_geometry_cached`].
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn polygon_contact_cached(
    scratch: &mut OverlapScratch,
    polygon_i: Bounded<'_>,
    polygon_j: Bounded<'_>,
    body_i: &BodyState2,
    body_j: &BodyState2,
    law: &ContactLaw2,
    tolerances: &Tolerances,
    edges: &mut CrossingEdges,
) -> Option<(ContactGeometry, ContactLoads2)> {
    let geometry = contact_geometry_cached(
        scratch,
        polygon_i,
        polygon_j,
        body_i.centroid,
        body_j.centroid,
        tolerances,
        edges,
    )?;
    Some((geometry, contact_loads(&geometry, body_i, body_j, law)))
}

/// [`polygon_contact`] with reused working memory and known bounding boxes.
#[inline]
pub fn polygon_contact_in(
    scratch: &mut OverlapScratch,
    polygon_i: Bounded<'_>,
    polygon_j: Bounded<'_>,
    body_i: &BodyState2,
    body_j: &BodyState2,
    law: &ContactLaw2,
    tolerances: &Tolerances,
) -> Option<(ContactGeometry, ContactLoads2)> {
    // No edges known: the clip decides.
    let mut edges = CrossingEdges::UNKNOWN;
    polygon_contact_cached(
        scratch, polygon_i, polygon_j, body_i, body_j, law, tolerances, &mut edges,
    )
}
