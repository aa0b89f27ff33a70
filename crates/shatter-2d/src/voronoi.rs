//! The jittered-lattice Voronoi tessellation of the bar (docs/model.md §2.1): seeds,
//! one convex cell per seed, and the shared edges that become beams (§2.3).
//!
//! Each cell is built on its own, Voro++-style: a box around the seed is clipped
//! by the perpendicular bisectors of the seeds in the surrounding block of lattice
//! cells, and the security-radius test proves that no farther seed could still cut
//! it. No global structure, O(N), parallel per cell and bit-identical for any
//! number of threads (docs/architecture.md, "Dependencies").

use crate::clip::{HalfPlane, TaggedPolygon, clip_half_plane};
use crate::polygon::{ConvexPolygon, MAX_VERTICES, Tolerances};
use glam::DVec2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use shatter_core::rng::{RngCore, Streams, uniform01};

/// The name of the random stream of the seed positions (docs/model.md §1.4).
pub const SEED_STREAM: &str = "voronoi-seeds";

/// Rings of lattice cells around a seed clipped before the first security test:
/// 2, the 5 × 5 block.
const FIRST_RINGS: usize = 2;

/// Rings that always suffice: a cell lies within √2 l_p of its seed (every point
/// of the sample is that close to the seed of its own lattice cell), so 2R ≤ 2√2
/// l_p < (3 + 1 − a) l_p, the distance to the seeds beyond ring 3.
const MAX_RINGS: usize = 3;

/// Half-side of the start box around a seed, in l_p: larger than √2, the bound
/// on a cell's radius.
const START_BOX_HALF_SIDE: f64 = 2.0;

/// Bad tessellation input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum VoronoiError {
    #[error("cell_size must be finite and > 0 (m), got {0}")]
    CellSize(f64),
    #[error("disorder a must be between 0 and 1, got {0}")]
    Disorder(f64),
    #[error("columns and rows must be at least 1, got {columns} × {rows}")]
    Empty { columns: usize, rows: usize },
    #[error("expected {expected} seeds (one per lattice cell), got {got}")]
    SeedCount { expected: usize, got: usize },
    #[error("seed {index} at {position:?} lies outside its lattice cell's jitter square")]
    SeedOutsideCell { index: usize, position: DVec2 },
    #[error("seeds {i} and {j} coincide")]
    CoincidentSeeds { i: usize, j: usize },
    #[error("cell {index} has more than {MAX_VERTICES} vertices")]
    TooManyVertices { index: usize },
    #[error("cell {index} failed the security-radius test after {MAX_RINGS} rings")]
    Incomplete { index: usize },
}

/// The square lattice of the seeds: `columns × rows` cells of side `cell_size`
/// (l_p, m) covering the sample [0, columns·l_p] × [0, rows·l_p]; each seed lies
/// in the centred sub-square of side a·l_p of its cell, a = `disorder`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JitteredLattice {
    pub columns: usize,
    pub rows: usize,
    pub cell_size: f64,
    pub disorder: f64,
}

impl JitteredLattice {
    /// A checked lattice: l_p > 0 finite, 0 ≤ a ≤ 1, at least one cell.
    pub fn new(
        columns: usize,
        rows: usize,
        cell_size: f64,
        disorder: f64,
    ) -> Result<JitteredLattice, VoronoiError> {
        let lattice = JitteredLattice {
            columns,
            rows,
            cell_size,
            disorder,
        };
        lattice.validate()?;
        Ok(lattice)
    }

    fn validate(&self) -> Result<(), VoronoiError> {
        if !(self.cell_size.is_finite() && self.cell_size > 0.0) {
            return Err(VoronoiError::CellSize(self.cell_size));
        }
        if !(0.0..=1.0).contains(&self.disorder) {
            return Err(VoronoiError::Disorder(self.disorder));
        }
        if self.columns == 0 || self.rows == 0 {
            return Err(VoronoiError::Empty {
                columns: self.columns,
                rows: self.rows,
            });
        }
        Ok(())
    }

    /// Sample length L = columns · l_p (m).
    pub fn width(&self) -> f64 {
        self.columns as f64 * self.cell_size
    }

    /// Sample depth L_c = rows · l_p (m).
    pub fn height(&self) -> f64 {
        self.rows as f64 * self.cell_size
    }

    /// Number of cells (and seeds).
    pub fn len(&self) -> usize {
        self.columns * self.rows
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index of lattice cell (column, row): row-major, `row · columns + column`.
    #[inline]
    pub fn index(&self, column: usize, row: usize) -> usize {
        row * self.columns + column
    }

    /// (column, row) of cell `index`.
    #[inline]
    pub fn cell(&self, index: usize) -> (usize, usize) {
        (index % self.columns, index / self.columns)
    }

    /// The seeds, one per lattice cell, in index order.
    ///
    /// # Model
    /// Seed of cell (i_x, i_y): x = l_p (i_x + ½ + a (u − ½)), y = l_p (i_y + ½ +
    /// a (v − ½)), u, v uniform in [0, 1), drawn u then v, cell by cell in index
    /// order (docs/model.md §2.1); m. a = 0 puts every seed at its cell centre.
    pub fn seeds<R: RngCore>(&self, rng: &mut R) -> Vec<DVec2> {
        let (l, a) = (self.cell_size, self.disorder);
        (0..self.len())
            .map(|index| {
                let (column, row) = self.cell(index);
                let u = uniform01(rng);
                let v = uniform01(rng);
                DVec2::new(
                    l * (column as f64 + 0.5 + a * (u - 0.5)),
                    l * (row as f64 + 0.5 + a * (v - 0.5)),
                )
            })
            .collect()
    }

    /// The seeds from the run's [`SEED_STREAM`].
    pub fn seeds_from(&self, streams: &Streams) -> Vec<DVec2> {
        self.seeds(&mut streams.stream(SEED_STREAM))
    }
}

/// What an edge of a cell under construction borders.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CellEdge {
    /// The sample outline (or the start box, which never survives).
    Boundary,
    /// The cell of this seed.
    Neighbour(usize),
}

/// An edge shared by cells `i < j`: the future beam's cross-section.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SharedEdge {
    pub i: usize,
    pub j: usize,
    /// Length of the shared edge (m).
    pub length: f64,
    /// The edge's end points, in the counter-clockwise order of cell i (m).
    pub endpoints: [DVec2; 2],
}

/// The tessellation of the sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tessellation {
    pub lattice: JitteredLattice,
    pub seeds: Vec<DVec2>,
    /// Cell k belongs to seed k; lab-frame vertices, counter-clockwise (m).
    pub cells: Vec<ConvexPolygon>,
    /// For each cell, what each of its edges borders (edge k from vertex k to
    /// vertex k + 1).
    pub cell_edges: Vec<Vec<CellEdge>>,
    /// Every shared edge longer than the tolerance, once, sorted by (i, j).
    pub edges: Vec<SharedEdge>,
    /// The most rings of lattice cells any cell needed (2 = the 5 × 5 block).
    pub max_rings: usize,
}

impl Tessellation {
    /// Tessellates `lattice` with seeds from the run's [`SEED_STREAM`].
    pub fn generate(
        lattice: &JitteredLattice,
        streams: &Streams,
        tolerances: &Tolerances,
    ) -> Result<Tessellation, VoronoiError> {
        lattice.validate()?;
        tessellate(lattice, lattice.seeds_from(streams), tolerances)
    }
}

/// The Voronoi cell of seed `index`, clipped to the sample, with its edge tags
/// and the number of lattice rings it needed.
///
/// # Model
/// Start from the box of half-side 2 l_p about the seed s, cut to the sample
/// rectangle, and clip it by the half-plane {p : (p − m)·(s' − s) ≤ 0},
/// m = (s + s')/2, of every seed s' of the rings 1 and 2 of lattice cells around
/// it, nearest rings first. Then the security-radius test: with R the largest
/// distance from s to a vertex, only seeds nearer than 2R can cut the cell, and
/// seeds beyond ring k are at least (k + 1 − a) l_p away; if 2R exceeds that,
/// ring k + 1 is clipped too. Seeds at 2R or more are skipped as they cannot cut.
pub fn voronoi_cell(
    lattice: &JitteredLattice,
    seeds: &[DVec2],
    index: usize,
    tolerances: &Tolerances,
) -> Result<(TaggedPolygon<CellEdge>, usize), VoronoiError> {
    let l = lattice.cell_size;
    let s = seeds[index];
    let half = START_BOX_HALF_SIDE * l;
    let lo = DVec2::new((s.x - half).max(0.0), (s.y - half).max(0.0));
    let hi = DVec2::new(
        (s.x + half).min(lattice.width()),
        (s.y + half).min(lattice.height()),
    );
    let corners = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    let mut cell = TaggedPolygon::from_vertices(&corners, |_| CellEdge::Boundary);
    let mut scratch = TaggedPolygon::new();
    let on_line = tolerances.on_line * l;
    let (column, row) = lattice.cell(index);
    let (column, row) = (column as isize, row as isize);
    let mut radius = cell_radius(&cell, s);
    for ring in 1..=MAX_RINGS {
        let r = ring as isize;
        for dy in -r..=r {
            for dx in -r..=r {
                if dx.abs().max(dy.abs()) != r {
                    continue;
                }
                let (c, w) = (column + dx, row + dy);
                if c < 0 || w < 0 || c >= lattice.columns as isize || w >= lattice.rows as isize {
                    continue;
                }
                let other = lattice.index(c as usize, w as usize);
                let s_other = seeds[other];
                let gap = s_other - s;
                let distance = gap.length();
                if distance <= tolerances.min_edge * l {
                    return Err(VoronoiError::CoincidentSeeds {
                        i: index.min(other),
                        j: index.max(other),
                    });
                }
                if distance >= 2.0 * radius {
                    continue;
                }
                let plane = HalfPlane {
                    origin: 0.5 * (s + s_other),
                    outward_normal: gap / distance,
                };
                clip_half_plane(
                    &cell,
                    &plane,
                    on_line,
                    CellEdge::Neighbour(other),
                    &mut scratch,
                );
                std::mem::swap(&mut cell, &mut scratch);
                radius = cell_radius(&cell, s);
            }
        }
        if ring < FIRST_RINGS {
            continue;
        }
        let unvisited = (ring as f64 + 1.0 - lattice.disorder) * l;
        let beyond_lattice = column - r <= 0
            && row - r <= 0
            && column + r >= lattice.columns as isize - 1
            && row + r >= lattice.rows as isize - 1;
        if 2.0 * radius <= unvisited || beyond_lattice {
            cell.merge_close_vertices(tolerances.min_edge * l);
            return Ok((cell, ring));
        }
    }
    Err(VoronoiError::Incomplete { index })
}

/// Largest distance from `seed` to a vertex of `cell` (m).
fn cell_radius<T: Copy>(cell: &TaggedPolygon<T>, seed: DVec2) -> f64 {
    cell.vertices
        .iter()
        .map(|v| v.distance_squared(seed))
        .fold(0.0, f64::max)
        .sqrt()
}

/// The Voronoi tessellation of `seeds` (one per cell of `lattice`, in index
/// order), clipped to the sample rectangle, and its shared edges.
///
/// # Model
/// docs/model.md §2.1 and §2.3: each cell by [`voronoi_cell`], in parallel; an edge
/// between cells i < j is listed when it is longer than `min_edge · l_p`, so
/// cells that meet only at a point (the four-fold vertices of a = 0) get no beam.
/// The result does not depend on the number of threads: each cell is computed
/// alone, and the edges are collected in cell order.
pub fn tessellate(
    lattice: &JitteredLattice,
    seeds: Vec<DVec2>,
    tolerances: &Tolerances,
) -> Result<Tessellation, VoronoiError> {
    lattice.validate()?;
    if seeds.len() != lattice.len() {
        return Err(VoronoiError::SeedCount {
            expected: lattice.len(),
            got: seeds.len(),
        });
    }
    check_seeds_in_cells(lattice, &seeds)?;
    let built: Vec<(TaggedPolygon<CellEdge>, usize)> = (0..seeds.len())
        .into_par_iter()
        .map(|index| voronoi_cell(lattice, &seeds, index, tolerances))
        .collect::<Result<_, _>>()?;
    let min_edge = tolerances.min_edge * lattice.cell_size;
    let mut cells = Vec::with_capacity(built.len());
    let mut cell_edges = Vec::with_capacity(built.len());
    let mut edges = Vec::new();
    let mut max_rings = 0;
    for (i, (cell, rings)) in built.into_iter().enumerate() {
        if cell.len() > MAX_VERTICES {
            return Err(VoronoiError::TooManyVertices { index: i });
        }
        max_rings = max_rings.max(rings);
        let n = cell.len();
        let mut from_i: Vec<SharedEdge> = Vec::new();
        for k in 0..n {
            if let CellEdge::Neighbour(j) = cell.tags[k] {
                let (a, b) = (cell.vertices[k], cell.vertices[(k + 1) % n]);
                let length = a.distance(b);
                if j > i && length > min_edge {
                    from_i.push(SharedEdge {
                        i,
                        j,
                        length,
                        endpoints: [a, b],
                    });
                }
            }
        }
        from_i.sort_by_key(|e| e.j);
        edges.extend(from_i);
        cells.push(ConvexPolygon::new_unchecked(&cell.vertices));
        cell_edges.push(cell.tags.to_vec());
    }
    Ok(Tessellation {
        lattice: *lattice,
        seeds,
        cells,
        cell_edges,
        edges,
        max_rings,
    })
}

/// The ring bound of [`voronoi_cell`] needs every seed inside its jitter square.
fn check_seeds_in_cells(lattice: &JitteredLattice, seeds: &[DVec2]) -> Result<(), VoronoiError> {
    let l = lattice.cell_size;
    // Round-off of the seed formula: a few ulps of the sample size.
    let slack = 1e-12 * l * (lattice.columns.max(lattice.rows) as f64 + 1.0);
    let half = 0.5 * lattice.disorder * l + slack;
    for (index, &s) in seeds.iter().enumerate() {
        let (column, row) = lattice.cell(index);
        let center = DVec2::new((column as f64 + 0.5) * l, (row as f64 + 0.5) * l);
        let offset = (s - center).abs();
        if !(offset.x <= half && offset.y <= half) {
            return Err(VoronoiError::SeedOutsideCell { index, position: s });
        }
    }
    Ok(())
}
