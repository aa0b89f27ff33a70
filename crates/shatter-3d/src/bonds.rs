//! The beam network of the 3D model: edges of the Delaunay tetrahedralisation
//! of the particle centres, filtered by length (docs/model.md §3.3).
//!
//! # Model
//! The tetrahedralisation comes from `simple_delaunay_lib` 0.2 (Hilbert-ordered
//! Bowyer–Watson insertion with the adaptive exact predicates of the `robust`
//! crate; docs/architecture.md, "Dependencies"). Tetrahedra with a vertex at
//! infinity (the outside of the convex hull) are dropped; every hull edge also
//! belongs to a finite tetrahedron, so no edge is lost. A Delaunay edge i–j
//! becomes a beam when |x_i − x_j| ≤ ratio · (r_i + r_j): the full
//! tetrahedralisation also joins spheres across gaps, and along the long sliver
//! edges of the sample's surface; the filter drops those (docs/model.md §3.3 and §6, item 4;
//! "bonds").
//!
//! Measured on the φ = 0.6 packing of R = 8.12 mm (22114 particles, seed 1,
//! `tests/bonds.rs`; Delaunay in 0.26–0.40 s on a loaded 2-core machine):
//!
//! | ratio | 1.2 | 1.3 | 1.4 | 1.43 | 1.45 | 1.5 | ∞ (all edges) |
//! |---|---|---|---|---|---|---|---|
//! | mean coordination | 9.06 | 10.42 | 11.89 | 12.35 | 12.63 | 13.19 | 14.37 |
//!
//! The source's 135948 beams on 22013 particles are 12.35: ratio 1.43
//! ([`SOURCE_BOND_LENGTH_RATIO`]; seeds 2–5 give 12.33–12.38 there).

use crate::packing::Packing;
use glam::DVec3;
use simple_delaunay_lib::delaunay_3d::delaunay_struct_3d::DelaunayStructure3D;
use simple_delaunay_lib::delaunay_3d::simplicial_struct_3d::Node;

/// The bond length ratio whose mean coordination on the standard 22k sample is
/// closest to the source's 12.35 (measured in `tests/bonds.rs`: 12.353).
pub const SOURCE_BOND_LENGTH_RATIO: f64 = 1.43;

/// The finite tetrahedra of the Delaunay tetrahedralisation of `positions`, as
/// vertex indices (orientation as the library gives it).
///
/// # Panics
/// If the library fails, e.g. on fewer than 4 points or all points coplanar.
pub fn delaunay_tetrahedra(positions: &[DVec3]) -> Vec<[u32; 4]> {
    let points: Vec<[f64; 3]> = positions.iter().map(|x| x.to_array()).collect();
    let mut delaunay = DelaunayStructure3D::new();
    delaunay.insert_vertices(&points, true).unwrap_or_else(|e| {
        panic!(
            "Delaunay tetrahedralisation of {} points failed: {e}",
            points.len()
        )
    });
    let simplicial = delaunay.get_simplicial();
    (0..simplicial.get_nb_tetrahedra())
        .filter_map(|t| {
            let nodes = simplicial.get_tetrahedron(t).ok()?.nodes();
            let mut out = [0u32; 4];
            for (o, node) in out.iter_mut().zip(nodes) {
                match node {
                    Node::Value(v) => *o = v as u32,
                    Node::Infinity => return None,
                }
            }
            Some(out)
        })
        .collect()
}

/// The edges of the Delaunay tetrahedralisation of `positions`: unique pairs
/// (i, j) with i < j, sorted. Fewer than 4 points: every pair (the hull is a
/// point, segment or triangle).
///
/// # Panics
/// As [`delaunay_tetrahedra`], e.g. when 4 or more points are all coplanar.
pub fn delaunay_edges(positions: &[DVec3]) -> Vec<(u32, u32)> {
    let n = positions.len() as u32;
    if n < 4 {
        return (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .collect();
    }
    tetrahedra_edges(&delaunay_tetrahedra(positions))
}

/// The unique edges (i < j, sorted) of a set of tetrahedra.
pub fn tetrahedra_edges(tetrahedra: &[[u32; 4]]) -> Vec<(u32, u32)> {
    // Packed into u64 so that sort + dedup is one cheap pass.
    let mut keys: Vec<u64> = Vec::with_capacity(tetrahedra.len() * 6);
    for t in tetrahedra {
        for a in 0..4 {
            for b in a + 1..4 {
                let (i, j) = (t[a].min(t[b]), t[a].max(t[b]));
                keys.push((u64::from(i) << 32) | u64::from(j));
            }
        }
    }
    keys.sort_unstable();
    keys.dedup();
    keys.into_iter()
        .map(|k| ((k >> 32) as u32, k as u32))
        .collect()
}

/// The beams of docs/model.md §3.3: the Delaunay edges i–j of the centres with
/// |x_i − x_j| ≤ `bond_length_ratio` · (r_i + r_j); unique, i < j, sorted.
pub fn bond_pairs(packing: &Packing, bond_length_ratio: f64) -> Vec<(u32, u32)> {
    let (x, r) = (&packing.positions, &packing.radii);
    delaunay_edges(x)
        .into_iter()
        .filter(|&(i, j)| {
            let (i, j) = (i as usize, j as usize);
            x[i].distance(x[j]) <= bond_length_ratio * (r[i] + r[j])
        })
        .collect()
}

/// Mean coordination number 2 · bonds / n (0 for no particles).
pub fn mean_coordination(n: usize, bonds: &[(u32, u32)]) -> f64 {
    if n == 0 {
        0.0
    } else {
        2.0 * bonds.len() as f64 / n as f64
    }
}
