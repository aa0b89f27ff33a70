//! Several overlapping pairs at once: the overlap of two polygons from the
//! crossing edges of the last step ([`CrossingEdges`], the fast path of
//! [`contact_line_cached`](crate::overlap::contact_line_cached)) and its loads
//! ([`contact_loads_of`](crate::overlap::contact_loads_of)), written over a
//! lane type ([`Real`]: `f64`, or four pairs per AVX register), bit for bit
//! the scalar path.
//!
//! Why it is exact: every lane performs the IEEE-754 operations of the
//! scalar path in the same order, as in [`crate::lanes`]. The scalar path's
//! branches become lane masks:
//! - the arcs of the overlap's outline have 0, 1 or 2 vertices of each
//!   polygon ([`LanePair::fits`]; more than 99.99 % of the pressed pairs of
//!   a bar). The outline X₁, I₁, I₂, X₂, J₁, J₂ has a fixed length, a vertex
//!   that is not there repeating the one before it: its fan terms of the
//!   shoelace sum are exact zeros, which leave the sum's bits as they are,
//!   and its spacing test is skipped;
//! - the "strictly inside" tests run over the edges of the longest polygon
//!   of the lanes, an edge beyond a lane's own count masked out;
//! - the friction's `slip_speed > 0` and the normal force's clamp at zero
//!   are selections;
//! - a lane whose checks fail (the crossing structure changed, vertices came
//!   near each other or near the other outline, or the area is at the
//!   round-off threshold) is left to the scalar path, which decides it by
//!   the same checks, then by the clip. So the result never depends on which
//!   kernel ran; `crates/shatter-2d/tests/lanes.rs` checks lane against
//!   scalar bits.

use glam::DVec2;

use crate::lanes::{Real, V2};
use crate::overlap::{
    BodyMotion2, CROSSING_END, ContactLaw2, CrossingEdges, PairConstants, SPACING,
};
use crate::polygon::Tolerances;

/// Most vertices a polygon of a pair the lanes take may have (a jittered
/// Voronoi cell has 4–9).
pub const LANE_MAX_VERTICES: usize = 12;

/// What the lanes read of one overlapping pair.
#[derive(Clone, Copy, Debug)]
pub struct LanePair<'a> {
    /// World vertices of i and j (CCW).
    pub polygon_i: &'a [DVec2],
    pub polygon_j: &'a [DVec2],
    /// The crossing edges of the last evaluation.
    pub edges: CrossingEdges,
    /// The pair's scale: the smaller bounding-box size (m).
    pub scale: f64,
    pub motion_i: BodyMotion2,
    pub motion_j: BodyMotion2,
    pub constants: PairConstants,
}

/// Vertices of i on the overlap's outline (a1 + 1 … a2), and of j (b2 + 1 … b1).
#[inline(always)]
fn arc_counts(edges: CrossingEdges, n: usize, m: usize) -> (usize, usize) {
    let (a1, b1, a2, b2) = (
        usize::from(edges.a1),
        usize::from(edges.b1),
        usize::from(edges.a2),
        usize::from(edges.b2),
    );
    let count_i = if a2 >= a1 { a2 - a1 } else { a2 + n - a1 };
    let count_j = if b1 >= b2 { b1 - b2 } else { b1 + m - b2 };
    (count_i, count_j)
}

impl LanePair<'_> {
    /// Whether the lanes take the pair: known edges within both polygons, 3
    /// to [`LANE_MAX_VERTICES`] vertices each, and arcs of at most two
    /// vertices of each polygon.
    #[inline(always)]
    pub fn fits(&self) -> bool {
        let (n, m) = (self.polygon_i.len(), self.polygon_j.len());
        let e = self.edges;
        let sizes = (3..=LANE_MAX_VERTICES).contains(&n) && (3..=LANE_MAX_VERTICES).contains(&m);
        let known = usize::from(e.a1) < n
            && usize::from(e.a2) < n
            && usize::from(e.b1) < m
            && usize::from(e.b2) < m;
        if !(sizes && known) {
            return false;
        }
        let (count_i, count_j) = arc_counts(e, n, m);
        count_i <= 2 && count_j <= 2
    }
}

/// x·y' − y·x', as [`crate::polygon::cross`].
#[inline(always)]
fn cross<T: Real>(a: V2<T>, b: V2<T>) -> T {
    a.x * b.y - a.y * b.x
}

#[inline(always)]
fn sub<T: Real>(a: V2<T>, b: V2<T>) -> V2<T> {
    V2 {
        x: a.x - b.x,
        y: a.y - b.y,
    }
}

/// (a − b)·(a − b), as glam's `distance_squared`.
#[inline(always)]
fn distance_squared<T: Real>(a: V2<T>, b: V2<T>) -> T {
    let d = sub(a, b);
    d.x * d.x + d.y * d.y
}

/// Lane-wise `if flag { yes } else { no }` for a flag of 1.0 or 0.0.
#[inline(always)]
fn pick<T: Real>(flag: T, yes: V2<T>, no: V2<T>) -> V2<T> {
    let half = T::splat(0.5);
    V2 {
        x: T::select_lt(flag, half, no.x, yes.x),
        y: T::select_lt(flag, half, no.y, yes.y),
    }
}

/// The crossing of the segments p→q and r→s, as the scalar `edge_crossing`:
/// X, t, u and the lanes where t and u lie in (CROSSING_END, 1 − CROSSING_END).
#[inline(always)]
fn edge_crossing<T: Real>(p: V2<T>, q: V2<T>, r: V2<T>, s: V2<T>) -> (V2<T>, T, T, u32) {
    let (e, f, w) = (sub(q, p), sub(s, r), sub(r, p));
    let inverse = T::splat(1.0) / cross(e, f);
    let t = cross(w, f) * inverse;
    let u = cross(w, e) * inverse;
    let (lo, hi) = (T::splat(CROSSING_END), T::splat(1.0 - CROSSING_END));
    let ok = t.gt(lo) & hi.gt(t) & u.gt(lo) & hi.gt(u);
    let x = V2 {
        x: p.x + t * e.x,
        y: p.y + t * e.y,
    };
    (x, t, u, ok)
}

/// Lanes where each of `vertices` lies strictly inside the polygon of its
/// lane, as the scalar `strictly_inside` tests it: d < −on_line (|e_x| +
/// |e_y|) for every edge e, edge k running from vertex k − 1 to vertex k
/// (edge 0 from the last vertex). Lanes with fewer edges than `count` (the
/// most of the lanes) skip the rest; `len` holds each lane's count.
#[inline(always)]
fn inside<'a, T: Real, const V: usize>(
    polygon: impl Fn(usize) -> &'a [DVec2],
    len: T,
    count: usize,
    minus_on_line: T,
    vertices: [V2<T>; V],
) -> [u32; V] {
    let mut fail = [0u32; V];
    let mut p = V2::<T>::load(|l| {
        let p = polygon(l);
        &p[p.len() - 1]
    });
    for k in 0..count {
        let q = V2::<T>::load(|l| {
            let p = polygon(l);
            &p[k.min(p.len() - 1)]
        });
        let edge = sub(q, p);
        let band = minus_on_line * (edge.x.abs() + edge.y.abs());
        let active = len.gt(T::splat(k as f64));
        for (v, fail) in vertices.iter().zip(&mut fail) {
            let d = edge.y * (v.x - p.x) - edge.x * (v.y - p.y);
            *fail |= active & !band.gt(d);
        }
        p = q;
    }
    fail.map(|f| !f)
}

/// The loads of up to `T::LANES` overlapping pairs (lane l: `pairs[l]`; the
/// lanes beyond the pairs repeat the last) from their crossing edges: per
/// lane the force on i (x, y), the torque on i and the torque on j, and the
/// mask of the lanes whose overlap the crossing edges gave with an area
/// above the threshold. Those lanes carry the scalar path's loads to the
/// last bit; the others must be computed by the scalar path.
///
/// Every pair must [`LanePair::fits`].
#[inline(always)]
pub fn contact_loads_lanes<'a, T: Real>(
    pairs: &[LanePair<'a>],
    law: &ContactLaw2,
    tolerances: &Tolerances,
) -> (u32, [[f64; 4]; 4]) {
    assert!(!pairs.is_empty(), "no pair for the lanes");
    let lanes = pairs.len().min(T::LANES);
    let all = (1u32 << lanes) - 1;
    let pair = |l: usize| &pairs[l.min(lanes - 1)];
    let number = |f: &dyn Fn(&LanePair) -> f64| T::from_fn(|l| f(pair(l)));
    let point = |f: &dyn Fn(&LanePair<'a>) -> &'a DVec2| V2::<T>::load(|l| f(pair(l)));
    let next = |k: usize, len: usize| if k + 1 == len { 0 } else { k + 1 };
    // k + step modulo len, for step ≤ 2 < len.
    let after = |k: usize, step: usize, len: usize| {
        let k = k + step;
        if k >= len { k - len } else { k }
    };

    // The crossings X₁ (edge a1 of i, b1 of j) and X₂ (a2, b2).
    let (x1, t1, u1, ok1) = edge_crossing(
        point(&|p| &p.polygon_i[usize::from(p.edges.a1)]),
        point(&|p| &p.polygon_i[next(usize::from(p.edges.a1), p.polygon_i.len())]),
        point(&|p| &p.polygon_j[usize::from(p.edges.b1)]),
        point(&|p| &p.polygon_j[next(usize::from(p.edges.b1), p.polygon_j.len())]),
    );
    let (x2, t2, u2, ok2) = edge_crossing(
        point(&|p| &p.polygon_i[usize::from(p.edges.a2)]),
        point(&|p| &p.polygon_i[next(usize::from(p.edges.a2), p.polygon_i.len())]),
        point(&|p| &p.polygon_j[usize::from(p.edges.b2)]),
        point(&|p| &p.polygon_j[next(usize::from(p.edges.b2), p.polygon_j.len())]),
    );
    let mut ok = all & ok1 & ok2;
    // The arcs: how many vertices of i and of j, and so which of I₁, I₂,
    // J₁, J₂ are there.
    let counts: [(usize, usize); 4] = std::array::from_fn(|l| {
        let p = pair(l);
        arc_counts(p.edges, p.polygon_i.len(), p.polygon_j.len())
    });
    let count_i = T::from_fn(|l| counts[l].0 as f64);
    let count_j = T::from_fn(|l| counts[l].1 as f64);
    let (one, two) = (T::splat(1.0), T::splat(2.0));
    let has = [
        all & !one.gt(count_i),
        all & !two.gt(count_i),
        all & !one.gt(count_j),
        all & !two.gt(count_j),
    ];
    ok &= !(((all & !has[0]) & t2.le(t1)) | ((all & !has[2]) & u1.le(u2)));
    let vertex_i = |step: usize| {
        point(&move |p| &p.polygon_i[after(usize::from(p.edges.a1), step, p.polygon_i.len())])
    };
    let vertex_j = |step: usize| {
        point(&move |p| &p.polygon_j[after(usize::from(p.edges.b2), step, p.polygon_j.len())])
    };
    let (i1, i2, j1, j2) = (vertex_i(1), vertex_i(2), vertex_j(1), vertex_j(2));
    let scale = number(&|p| p.scale);
    let minus_on_line = -(T::splat(tolerances.on_line) * scale);
    let len_i = T::from_fn(|l| pair(l).polygon_i.len() as f64);
    let len_j = T::from_fn(|l| pair(l).polygon_j.len() as f64);
    let most = |f: &dyn Fn(&LanePair) -> usize| (0..lanes).map(|l| f(pair(l))).max().unwrap_or(0);
    // Vertices of i on the outline strictly inside j, and of j inside i.
    let [in_i1, in_i2] = inside(
        |l| pair(l).polygon_j,
        len_j,
        most(&|p| p.polygon_j.len()),
        minus_on_line,
        [i1, i2],
    );
    let [in_j1, in_j2] = inside(
        |l| pair(l).polygon_i,
        len_i,
        most(&|p| p.polygon_i.len()),
        minus_on_line,
        [j1, j2],
    );
    ok &= !(has[0] & !in_i1) & !(has[1] & !in_i2) & !(has[2] & !in_j1) & !(has[3] & !in_j2);
    let flag = |count: T, at_least: T| T::select_lt(count, at_least, T::splat(0.0), one);
    // The outline X₁, I₁, I₂, X₂, J₁, J₂, a missing vertex repeating the one before.
    let s1 = pick(flag(count_i, one), i1, x1);
    let s2 = pick(flag(count_i, two), i2, s1);
    let s4 = pick(flag(count_j, one), j1, x2);
    let s5 = pick(flag(count_j, two), j2, s4);
    let outline = [x1, s1, s2, x2, s4, s5];
    let spacing = T::splat(SPACING * tolerances.min_edge) * scale;
    let spacing2 = spacing * spacing;
    let present = [all, has[0], has[1], all, has[2], has[3]];
    for k in 0..6 {
        let next = (k + 1) % 6;
        let apart = distance_squared(outline[k], outline[next]).gt(spacing2);
        ok &= !(present[next] & !apart);
    }
    // Area: the fan of the scalar shoelace sum from X₁.
    let mut twice_area = T::splat(0.0);
    for k in 1..5 {
        twice_area = twice_area + cross(sub(outline[k], x1), sub(outline[k + 1], x1));
    }
    let area = T::splat(0.5) * twice_area;
    ok &= area.gt(T::splat(tolerances.min_area) * scale * scale);
    if ok == 0 {
        return (0, [[0.0; 4]; 4]);
    }
    // The contact line: its midpoint and the unit normal toward i.
    let centroid_i = V2 {
        x: number(&|p| p.motion_i.centroid.x),
        y: number(&|p| p.motion_i.centroid.y),
    };
    let centroid_j = V2 {
        x: number(&|p| p.motion_j.centroid.x),
        y: number(&|p| p.motion_j.centroid.y),
    };
    let d = sub(x2, x1);
    let inverse_length = T::splat(1.0) / (d.x * d.x + d.y * d.y).sqrt();
    let along = V2 {
        x: d.x * inverse_length,
        y: d.y * inverse_length,
    };
    let centre_line = sub(centroid_i, centroid_j);
    let (nx, ny) = (along.y, -along.x);
    let side = nx * centre_line.x + ny * centre_line.y;
    let zero = T::splat(0.0);
    let n = V2 {
        x: T::select_lt(side, zero, -nx, nx),
        y: T::select_lt(side, zero, -ny, ny),
    };
    let half = T::splat(0.5);
    let at = V2 {
        x: half * (x1.x + x2.x),
        y: half * (x1.y + x2.y),
    };
    // The loads, as `contact_loads_of`.
    let elastic = T::splat(law.youngs_modulus) * area * T::splat(law.thickness)
        / number(&|p| p.constants.characteristic_length);
    let m_star = number(&|p| p.constants.reduced_mass);
    let velocity_at = |c: V2<T>, v: V2<T>, w: T| {
        let r = sub(at, c);
        V2 {
            x: v.x + w * -r.y,
            y: v.y + w * r.x,
        }
    };
    let v_i = velocity_at(
        centroid_i,
        V2 {
            x: number(&|p| p.motion_i.velocity.x),
            y: number(&|p| p.motion_i.velocity.y),
        },
        number(&|p| p.motion_i.angular_velocity),
    );
    let v_j = velocity_at(
        centroid_j,
        V2 {
            x: number(&|p| p.motion_j.velocity.x),
            y: number(&|p| p.motion_j.velocity.y),
        },
        number(&|p| p.motion_j.angular_velocity),
    );
    let v = sub(v_i, v_j);
    let vn = v.x * n.x + v.y * n.y;
    let sum = elastic + T::splat(-law.normal_damping) * m_star * vn;
    // max(sum, 0): 0 for a NaN, as f64::max.
    let normal = T::select_lt(zero, sum, sum, zero);
    let mut force = V2 {
        x: normal * n.x,
        y: normal * n.y,
    };
    if law.friction {
        let slip = V2 {
            x: v.x - vn * n.x,
            y: v.y - vn * n.y,
        };
        let slip_speed = (slip.x * slip.x + slip.y * slip.y).sqrt();
        let viscous = T::splat(law.tangential_damping) * m_star * slip_speed;
        let cap = T::splat(law.friction_coefficient) * normal;
        let magnitude = T::select_lt(viscous, cap, viscous, cap);
        let friction = V2 {
            x: magnitude * (slip.x / slip_speed),
            y: magnitude * (slip.y / slip_speed),
        };
        force = V2 {
            x: T::select_lt(zero, slip_speed, force.x - friction.x, force.x),
            y: T::select_lt(zero, slip_speed, force.y - friction.y, force.y),
        };
    }
    let torque_i = cross(sub(at, centroid_i), force);
    let minus = V2 {
        x: -force.x,
        y: -force.y,
    };
    let torque_j = cross(sub(at, centroid_j), minus);
    let mut rows = [[0.0; 4]; 4];
    T::store_rows(
        &[force.x, force.y, torque_i, torque_j],
        all,
        &mut rows,
        |r| r,
    );
    (ok, rows)
}
