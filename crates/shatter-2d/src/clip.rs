//! Sutherland–Hodgman clipping of a convex polygon by half-planes, with every
//! edge tagged by where it came from (which polygon, which Voronoi neighbour).
//! Shared by the Voronoi construction ([`crate::voronoi`]) and the overlap of two
//! polygons ([`crate::overlap`]); no allocation.

use arrayvec::ArrayVec;
use glam::DVec2;

/// Capacity of a clip buffer: the intersection of two convex polygons of at most
/// n and m vertices has at most n + m, so two [`crate::polygon::MAX_VERTICES`]
/// polygons (or a box and the 48 bisectors of a 7 × 7 block) fit.
pub const CLIP_CAPACITY: usize = 2 * crate::polygon::MAX_VERTICES;

/// A closed half-plane {p : n·(p − origin) ≤ 0} with unit outward normal n.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfPlane {
    pub origin: DVec2,
    pub outward_normal: DVec2,
}

impl HalfPlane {
    /// The half-plane to the left of the directed line a → b (the inside of a
    /// CCW polygon's edge a → b). `a` and `b` must differ.
    #[inline]
    pub fn left_of(a: DVec2, b: DVec2) -> HalfPlane {
        let d = (b - a).normalize();
        HalfPlane {
            origin: a,
            outward_normal: DVec2::new(d.y, -d.x),
        }
    }

    /// Signed distance of p to the boundary line, positive outside (m).
    #[inline]
    pub fn distance(&self, p: DVec2) -> f64 {
        self.outward_normal.dot(p - self.origin)
    }
}

/// A convex polygon whose edge k (from vertex k to vertex k + 1) carries the tag
/// `tags[k]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TaggedPolygon<T: Copy> {
    pub vertices: ArrayVec<DVec2, CLIP_CAPACITY>,
    pub tags: ArrayVec<T, CLIP_CAPACITY>,
}

impl<T: Copy> TaggedPolygon<T> {
    pub fn new() -> Self {
        TaggedPolygon {
            vertices: ArrayVec::new(),
            tags: ArrayVec::new(),
        }
    }

    /// The polygon with these vertices, every edge tagged by `tag(k)`.
    pub fn from_vertices(vertices: &[DVec2], tag: impl Fn(usize) -> T) -> Self {
        let mut polygon = TaggedPolygon::new();
        for (k, &v) in vertices.iter().enumerate() {
            polygon.push(v, tag(k));
        }
        polygon
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    #[inline]
    pub fn push(&mut self, vertex: DVec2, tag: T) {
        self.vertices.push(vertex);
        self.tags.push(tag);
    }

    pub fn clear(&mut self) {
        self.vertices.clear();
        self.tags.clear();
    }

    /// Removes each vertex closer than `min_edge` to the vertex before it (and
    /// the last if it is that close to the first); the edge that leaves the
    /// surviving vertex keeps the tag of the longer piece, the one of the removed
    /// vertex, because the zero-length edge carries no information. In place.
    pub fn merge_close_vertices(&mut self, min_edge: f64) {
        let n = self.len();
        // Compaction: the kept vertices are written at `kept <= k`, behind the
        // vertex read.
        let mut kept = 0;
        for k in 0..n {
            let (v, tag) = (self.vertices[k], self.tags[k]);
            if kept > 0 && self.vertices[kept - 1].distance(v) < min_edge {
                self.tags[kept - 1] = tag;
            } else {
                self.vertices[kept] = v;
                self.tags[kept] = tag;
                kept += 1;
            }
        }
        self.vertices.truncate(kept);
        self.tags.truncate(kept);
        while self.len() > 1 && self.vertices[self.len() - 1].distance(self.vertices[0]) < min_edge
        {
            // The last vertex duplicates the first: the first's outgoing edge stays.
            self.vertices.pop();
            self.tags.pop();
        }
    }
}

/// Where a vertex lies relative to a clipping line.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    Inside,
    On,
    Outside,
}

impl Side {
    /// The side of a vertex at signed distance `d` (outward positive) from
    /// the line, with the band `on_line` (same units) counted as on it.
    #[inline]
    pub(crate) fn of(d: f64, on_line: f64) -> Side {
        if d > on_line {
            Side::Outside
        } else if d < -on_line {
            Side::Inside
        } else {
            Side::On
        }
    }
}

/// Clips `input` by `plane` into `output` (cleared first); the new edge along the
/// clipping line gets `new_tag`.
///
/// # Model
/// Sutherland & Hodgman (1974), with a tolerance band: a vertex within `on_line`
/// (m) of the line is *on* it — kept, and never a source of a new vertex. A new
/// vertex x = p + (q − p) d_p/(d_p − d_q), projected back onto the line, is
/// made only where an edge passes from
/// strictly inside to strictly outside or back, so a polygon that merely touches
/// the line is returned unchanged and no zero-length edges are born there. Edge
/// tags follow the pieces of the old edges; the run between the exit and the
/// re-entry point lies on the line and gets `new_tag`.
pub fn clip_half_plane<T: Copy>(
    input: &TaggedPolygon<T>,
    plane: &HalfPlane,
    on_line: f64,
    new_tag: T,
    output: &mut TaggedPolygon<T>,
) {
    let distances: ArrayVec<f64, CLIP_CAPACITY> =
        input.vertices.iter().map(|&p| plane.distance(p)).collect();
    clip_by_distances(input, &distances, plane, on_line, new_tag, output);
}

/// [`clip_half_plane`] with the signed distances of the input's vertices to
/// the line already known (`distances[k]` = `plane.distance(vertex k)`), so
/// that a caller who looked at them first (to skip a line that cuts nothing)
/// does not compute them twice.
pub fn clip_by_distances<T: Copy>(
    input: &TaggedPolygon<T>,
    distances: &[f64],
    plane: &HalfPlane,
    on_line: f64,
    new_tag: T,
    output: &mut TaggedPolygon<T>,
) {
    output.clear();
    let n = input.len();
    let side = |d: f64| Side::of(d, on_line);
    for k in 0..n {
        let next = if k + 1 == n { 0 } else { k + 1 };
        let p = input.vertices[k];
        let q = input.vertices[next];
        let tag = input.tags[k];
        let (dp, dq) = (distances[k], distances[next]);
        let (sp, sq) = (side(dp), side(dq));
        let crossing = || {
            let x = p + (q - p) * (dp / (dp - dq));
            // Back onto the line: removes the rounding of the interpolation along
            // the normal (exact for axis-aligned lines, as in the a = 0 lattice).
            x - plane.distance(x) * plane.outward_normal
        };
        match (sp, sq) {
            (Side::Outside, Side::Inside) => output.push(crossing(), tag),
            (Side::Outside, _) => {}
            (Side::Inside, Side::Outside) => {
                output.push(p, tag);
                output.push(crossing(), new_tag);
            }
            (Side::On, Side::Outside) => output.push(p, new_tag),
            (_, _) => output.push(p, tag),
        }
    }
}
