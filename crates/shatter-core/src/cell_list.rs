//! A neighbour (Verlet) list of spheres built with cell lists
//! (docs/architecture.md, "Dependencies").
//!
//! The points are binned into a grid of cubic-ish cells of edge at least
//! 2 r_max + skin over their current bounding box (counting sort, CSR offsets);
//! every pair closer than r_i + r_j + skin is then found among the 27 cells around
//! each point, in O(N). While no point has moved more than skin/2 since the build,
//! every pair that can touch (|x_i − x_j| < r_i + r_j) is still in the list, so
//! the list is rebuilt only when [`NeighbourList::needs_rebuild`] says so.
//!
//! The pairs come out sorted, whatever the number of threads.

use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Points per parallel work item of the pair search. Fixed, so that the work
/// split (and hence the output) does not depend on the thread count.
const CHUNK: usize = 1024;

/// At most this many cells per point: a cloud of flying fragments spreads over a
/// large box, and the grid must not grow with its volume.
const MAX_CELLS_PER_POINT: usize = 8;

/// Pairs of spheres within interaction range plus a skin.
///
/// Serialisable for checkpoints: the pairs and the reference positions (which
/// decide the next rebuild) are kept; the binning buffers, rebuilt from
/// scratch by every [`NeighbourList::build`], are not.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NeighbourList {
    skin: f64,
    /// Lower corner of the grid (the bounding box of the points at the build).
    origin: DVec3,
    /// Cells per unit length along each axis (0 on a flat axis).
    inv_edge: DVec3,
    dims: [usize; 3],
    /// CSR offsets: the points of cell c are `cell_points[cell_start[c]..cell_start[c + 1]]`.
    // skip: cleared and refilled by `bin` before `find_pairs` reads it, in every build.
    #[serde(skip)]
    cell_start: Vec<u32>,
    /// Fill cursors of the counting sort.
    // skip: cleared and refilled by `bin` before it is read, in every build.
    #[serde(skip)]
    cell_fill: Vec<u32>,
    /// Point indices ordered by cell, ascending within a cell.
    // skip: resized and every slot written by `bin` before `find_pairs` reads it.
    #[serde(skip)]
    cell_points: Vec<u32>,
    // skip: cleared and refilled by `bin` before it is read, in every build.
    #[serde(skip)]
    point_cell: Vec<u32>,
    /// Positions at the last build, for [`NeighbourList::needs_rebuild`].
    reference: Vec<DVec3>,
    /// Pairs found by each work item, concatenated in order into `pairs`.
    // skip: `find_pairs` grows it as needed and clears each item before filling it.
    #[serde(skip)]
    chunk_pairs: Vec<Vec<(u32, u32)>>,
    /// Every pair (i, j), i < j, with |x_i − x_j| < r_i + r_j + skin, sorted
    /// lexicographically.
    pub pairs: Vec<(u32, u32)>,
}

impl NeighbourList {
    /// Bytes held on the heap (the capacity of its arrays, the binning
    /// buffers of the last build included).
    pub fn heap_bytes(&self) -> usize {
        use crate::heap_bytes as b;
        b(&self.cell_start)
            + b(&self.cell_fill)
            + b(&self.cell_points)
            + b(&self.point_cell)
            + b(&self.reference)
            + self.chunk_pairs.iter().map(b).sum::<usize>()
            + b(&self.chunk_pairs)
            + b(&self.pairs)
    }

    /// An empty list with the given skin (m): the margin added to the contact
    /// distance so that the list stays valid while points move up to skin/2.
    ///
    /// # Panics
    /// If `skin` is negative or not finite.
    pub fn new(skin: f64) -> Self {
        assert!(
            skin.is_finite() && skin >= 0.0,
            "NeighbourList: skin must be finite and >= 0, got {skin}"
        );
        NeighbourList {
            skin,
            ..Default::default()
        }
    }

    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// The grid of the last build: cells along x, y, z.
    pub fn grid_dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Finds every pair i < j with |x_i − x_j| < r_i + r_j + skin, into
    /// [`pairs`](Self::pairs), and remembers the positions. Reuses its buffers.
    ///
    /// # Panics
    /// If `positions` and `radii` differ in length or there are more than
    /// u32::MAX points.
    pub fn build(&mut self, positions: &[DVec3], radii: &[f64]) {
        assert_eq!(
            positions.len(),
            radii.len(),
            "NeighbourList::build: lengths differ"
        );
        let n = positions.len();
        assert!(u32::try_from(n).is_ok(), "NeighbourList: too many points");
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.pairs.clear();
        if n == 0 {
            self.dims = [0; 3];
            return;
        }
        self.make_grid(positions, radii);
        self.bin(positions);
        self.find_pairs(positions, radii);
    }

    /// Whether the list may miss a contact: some point moved more than skin/2
    /// since the last build, or the number of points changed. (Changed radii are
    /// not detected: rebuild after changing them.)
    pub fn needs_rebuild(&self, positions: &[DVec3]) -> bool {
        if positions.len() != self.reference.len() {
            return true;
        }
        if positions.is_empty() {
            return false;
        }
        // A common shift c of all points changes no distance: with
        // d_k = Δx_k − c, a pair distance changes by at most |d_i − d_j| ≤
        // 2 max|d_k|, so the list stays complete while max|d_k| ≤ skin/2. Taking
        // c = the mean displacement lets a sample fly at 150 m/s without
        // rebuilding every few steps.
        let shift = positions
            .iter()
            .zip(&self.reference)
            .fold(DVec3::ZERO, |acc, (x, x0)| acc + (*x - *x0))
            / positions.len() as f64;
        let limit2 = 0.25 * self.skin * self.skin;
        let moved = |(x, x0): (&DVec3, &DVec3)| (*x - *x0 - shift).length_squared() > limit2;
        if positions.len() < 4 * CHUNK {
            positions.iter().zip(&self.reference).any(moved)
        } else {
            positions.par_iter().zip(&self.reference).any(moved)
        }
    }

    /// Sizes the grid from the bounding box of the points.
    fn make_grid(&mut self, positions: &[DVec3], radii: &[f64]) {
        let (lo, hi) = positions.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &x| (lo.min(x), hi.max(x)),
        );
        let extent = (hi - lo).max(DVec3::ZERO);
        let r_max = radii.iter().fold(0.0f64, |m, &r| m.max(r));
        let cap = (MAX_CELLS_PER_POINT * positions.len()).max(1) as f64;
        // Any edge ≥ the largest interaction range 2 r_max + skin keeps all
        // neighbours of a point in the 27 cells around it; the lower bound keeps
        // each axis at ≤ cap cells even when that range is 0.
        let mut edge = (2.0 * r_max + self.skin).max(extent.max_element() / cap);
        let dims = loop {
            let d = if edge > 0.0 {
                (extent / edge)
                    .floor()
                    .max(DVec3::ONE)
                    .min(DVec3::splat(cap))
            } else {
                DVec3::ONE
            };
            let cells = d.x * d.y * d.z;
            if cells <= cap {
                break d;
            }
            edge *= (cells / cap).cbrt().max(1.01);
        };
        self.dims = [dims.x as usize, dims.y as usize, dims.z as usize];
        self.origin = lo;
        // floor() above makes the actual edge extent/dims ≥ edge.
        self.inv_edge = DVec3::select(extent.cmpgt(DVec3::ZERO), dims / extent, DVec3::ZERO);
    }

    /// Counting sort of the points into cells; within a cell, by index.
    fn bin(&mut self, positions: &[DVec3]) {
        let [nx, ny, nz] = self.dims;
        let n_cells = nx * ny * nz;
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        self.point_cell.clear();
        for &x in positions {
            let c = (x - self.origin) * self.inv_edge;
            // `as usize` saturates: negative round-off and NaN land in cell 0.
            let cx = (c.x as usize).min(nx - 1);
            let cy = (c.y as usize).min(ny - 1);
            let cz = (c.z as usize).min(nz - 1);
            let cell = (cz * ny + cy) * nx + cx;
            self.point_cell.push(cell as u32);
            self.cell_start[cell + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_fill.clear();
        self.cell_fill
            .extend_from_slice(&self.cell_start[..n_cells]);
        self.cell_points.clear();
        self.cell_points.resize(positions.len(), 0);
        for (i, &cell) in self.point_cell.iter().enumerate() {
            let slot = &mut self.cell_fill[cell as usize];
            self.cell_points[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    fn find_pairs(&mut self, positions: &[DVec3], radii: &[f64]) {
        let n = positions.len();
        let n_chunks = n.div_ceil(CHUNK);
        if self.chunk_pairs.len() < n_chunks {
            self.chunk_pairs.resize_with(n_chunks, Vec::new);
        }
        let [nx, ny, nz] = self.dims;
        let skin = self.skin;
        let (cell_start, cell_points, point_cell) =
            (&self.cell_start, &self.cell_points, &self.point_cell);
        let search = |(chunk, out): (usize, &mut Vec<(u32, u32)>)| {
            out.clear();
            for i in chunk * CHUNK..((chunk + 1) * CHUNK).min(n) {
                let (xi, ri) = (positions[i], radii[i]);
                let cell = point_cell[i] as usize;
                let (cx, cy, cz) = (cell % nx, (cell / nx) % ny, cell / (nx * ny));
                let first = out.len();
                for z in cz.saturating_sub(1)..=(cz + 1).min(nz - 1) {
                    for y in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                        for x in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                            let c = (z * ny + y) * nx + x;
                            let members =
                                &cell_points[cell_start[c] as usize..cell_start[c + 1] as usize];
                            // Members are ascending: skip those ≤ i, each pair once.
                            let after = members.partition_point(|&j| j as usize <= i);
                            for &j in &members[after..] {
                                let range = ri + radii[j as usize] + skin;
                                if (positions[j as usize] - xi).length_squared() < range * range {
                                    out.push((i as u32, j));
                                }
                            }
                        }
                    }
                }
                out[first..].sort_unstable();
            }
        };
        if n_chunks == 1 {
            search((0, &mut self.chunk_pairs[0]));
        } else {
            self.chunk_pairs[..n_chunks]
                .par_iter_mut()
                .enumerate()
                .for_each(search);
        }
        for part in &self.chunk_pairs[..n_chunks] {
            self.pairs.extend_from_slice(part);
        }
    }
}
