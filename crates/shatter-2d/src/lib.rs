//! The 2D polygon model (docs/model.md §2): convex polygons and their mass
//! properties, the jittered-lattice Voronoi tessellation, the overlap force
//! between polygons and the co-rotational Timoshenko beams that glue them.
//!
//! Every physics law is a pure function of explicit inputs; the time loop and
//! the three-point-bending experiment build on these.

pub mod beam;
pub mod bending;
pub mod clip;
pub mod config;
pub mod contact_lanes;
pub mod lanes;
pub mod overlap;
pub mod polygon;
pub mod solid;
pub mod voronoi;

pub use beam::{BeamEnd2, BeamLoads2, BeamMaterial2, BeamRest2, BeamStiffness2, beam_loads};
pub use overlap::{
    BodyState2, ContactGeometry, ContactLaw2, ContactLineKind, ContactLoads2, contact_geometry,
    contact_loads, polygon_contact,
};
pub use polygon::{ConvexPolygon, MAX_VERTICES, Tolerances};
pub use voronoi::{JitteredLattice, SharedEdge, Tessellation, tessellate};
