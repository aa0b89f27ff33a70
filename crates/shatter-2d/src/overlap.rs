//! The overlap (repulsion) force between two convex polygons (MODEL.md §2.2):
//! their intersection polygon, its area, the contact line between the two points
//! where the outlines cross, and the loads with damping and Coulomb friction.
//!
//! Sign convention, as in the 3D contacts (`shatter_3d::contact`): every load is
//! the one **on polygon i** (the first argument); polygon j receives the opposite
//! force, applied at the same point, and its own torque.

use crate::clip::{CLIP_CAPACITY, TaggedPolygon};
use crate::polygon::{Bounded, Tolerances, area_centroid, bounding_box, cross};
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
    for (&v, &tag) in overlap.vertices().iter().zip(overlap.tags()) {
        out.push(v, tag);
    }
    out
}

/// Room for the intersection of two [`crate::polygon::MAX_VERTICES`]-gons
/// (at most n + m vertices), plus the one slot a clip writes ahead.
const OVERLAP_CAPACITY: usize = 2 * crate::polygon::MAX_VERTICES + 2;

/// A clip buffer: vertices and the outline of the edge leaving each.
#[derive(Clone, Debug)]
struct ClipBuffer {
    vertices: [DVec2; OVERLAP_CAPACITY],
    tags: [Outline; OVERLAP_CAPACITY],
    len: usize,
}

impl ClipBuffer {
    fn new() -> ClipBuffer {
        ClipBuffer {
            vertices: [DVec2::ZERO; OVERLAP_CAPACITY],
            tags: [Outline::I; OVERLAP_CAPACITY],
            len: 0,
        }
    }

    #[inline]
    fn vertices(&self) -> &[DVec2] {
        &self.vertices[..self.len]
    }

    #[inline]
    fn tags(&self) -> &[Outline] {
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
                        output,
                    );
                    std::mem::swap(&mut input, &mut output);
                } else {
                    clip_into(polygon_i, |_| Outline::I, distances, &line, band, input);
                    cut = true;
                }
            }
        }
        if !cut {
            // i lies in j (or they coincide): the overlap is i.
            let n = polygon_i.len();
            input.vertices[..n].copy_from_slice(polygon_i);
            input.tags[..n].fill(Outline::I);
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
/// order), the new edge tagged [`Outline::J`].
#[inline]
fn clip_into(
    vertices: &[DVec2],
    tag_of: impl Fn(usize) -> Outline,
    distances: &[f64; OVERLAP_CAPACITY],
    line: &Line,
    on_line: f64,
    output: &mut ClipBuffer,
) {
    #[derive(Clone, Copy, PartialEq, Eq)]
    enum Side {
        Inside,
        On,
        Outside,
    }
    let side = |d: f64| {
        if d > on_line {
            Side::Outside
        } else if d < -on_line {
            Side::Inside
        } else {
            Side::On
        }
    };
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
                output.tags[len + 1] = Outline::J;
                (p, tag, 2)
            }
            (Side::On, Side::Outside) => (p, Outline::J, 1),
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
    outline_crossings_in(&overlap.vertices, &overlap.tags, min_edge, &mut crossings);
    crossings
}

/// [`outline_crossings`] of the polygon (`vertices`, `tags`) into `crossings`
/// (cleared first), without moving a full-capacity list on return.
fn outline_crossings_in(
    vertices: &[DVec2],
    tags: &[Outline],
    min_edge: f64,
    crossings: &mut ArrayVec<DVec2, CLIP_CAPACITY>,
) {
    crossings.clear();
    let n = vertices.len();
    for k in 0..n {
        let incoming = tags[if k == 0 { n - 1 } else { k - 1 }];
        if incoming != tags[k] {
            let v = vertices[k];
            if crossings
                .last()
                .is_none_or(|last| last.distance(v) >= min_edge)
            {
                crossings.push(v);
            }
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
/// MODEL.md §2.2 (Tillemans & Herrmann, Physica A 217, 261 (1995); Kun &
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
    let (box_i, (lo_j, hi_j)) = (polygon_i.bounds, polygon_j.bounds);
    let scale = (box_i.1 - box_i.0)
        .max_element()
        .min((hi_j - lo_j).max_element());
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
    outline_crossings_in(overlap.vertices(), overlap.tags(), min_edge, &mut crossings);
    let centre_line = centroid_i - centroid_j;
    let (p1, p2, kind) = match crossings.len() {
        0 | 1 => (
            overlap_centroid,
            overlap_centroid,
            ContactLineKind::Inclusion,
        ),
        2 => (crossings[0], crossings[1], ContactLineKind::Crossing),
        _ => {
            let (a, b) = farthest_pair(&crossings);
            (a, b, ContactLineKind::Widest)
        }
    };
    let (point, normal) = if kind == ContactLineKind::Inclusion {
        let length = centre_line.length();
        let normal = if length > min_edge {
            centre_line / length
        } else {
            DVec2::ZERO
        };
        (overlap_centroid, normal)
    } else {
        let along = (p2 - p1).normalize();
        // Any perpendicular will do: the centroids fix the sign.
        let normal = DVec2::new(along.y, -along.x);
        let normal = if normal.dot(centre_line) < 0.0 {
            -normal
        } else {
            normal
        };
        (0.5 * (p1 + p2), normal)
    };
    Some(ContactGeometry {
        area,
        overlap_centroid,
        p1,
        p2,
        point,
        normal,
        kind,
    })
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
/// 1/L_c = ½ (1/d_i + 1/d_j), i.e. L_c = 2 d_i d_j/(d_i + d_j) (MODEL.md §2.2).
#[inline]
pub fn characteristic_length(d_i: f64, d_j: f64) -> f64 {
    2.0 * d_i * d_j / (d_i + d_j)
}

/// Magnitude of the elastic overlap force (N).
///
/// # Model
/// F = Y A t / L_c (MODEL.md §2.2; PARAMETERS.md: the 2D model has thickness t):
/// Y the grains' Young's modulus (Pa), A the overlap area (m²), t the thickness
/// (m), L_c = [`characteristic_length`] (m).
#[inline]
pub fn overlap_force(area: f64, youngs_modulus: f64, thickness: f64, d_i: f64, d_j: f64) -> f64 {
    youngs_modulus * area * thickness / characteristic_length(d_i, d_j)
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
/// - friction: F_s = −min(γ_t m* |v_s|, μ |F_N|) v̂_s, v_s = v_ij − (v_ij·n) n,
///   F_N = F_e + F_d·n (the Coulomb cap is μ times the normal force, as in the 3D
///   law of MODEL.md §3.2);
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
    let n = geometry.normal;
    if n == DVec2::ZERO {
        return ContactLoads2::default();
    }
    let elastic = overlap_force(
        geometry.area,
        law.youngs_modulus,
        law.thickness,
        body_i.equivalent_diameter,
        body_j.equivalent_diameter,
    );
    let m_star = reduced_mass(body_i.mass, body_j.mass);
    let v = body_i.velocity_at(geometry.point) - body_j.velocity_at(geometry.point);
    let vn = v.dot(n);
    let damping = -law.normal_damping * m_star * vn;
    let normal = elastic + damping;
    let mut force = normal * n;
    let mut dissipation = -damping * vn;
    if law.friction {
        let slip = v - vn * n;
        let slip_speed = slip.length();
        if slip_speed > 0.0 {
            let magnitude = (law.tangential_damping * m_star * slip_speed)
                .min(law.friction_coefficient * normal.abs());
            force -= magnitude * (slip / slip_speed);
            dissipation += magnitude * slip_speed;
        }
    }
    ContactLoads2 {
        force,
        torque_i: cross(geometry.point - body_i.centroid, force),
        torque_j: cross(geometry.point - body_j.centroid, -force),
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
    let geometry = contact_geometry_in(
        scratch,
        polygon_i,
        polygon_j,
        body_i.centroid,
        body_j.centroid,
        tolerances,
    )?;
    Some((geometry, contact_loads(&geometry, body_i, body_j, law)))
}
