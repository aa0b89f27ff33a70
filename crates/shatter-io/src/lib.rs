//! Input and output of shatter: config loading and validation with errors that
//! name key, file and line; the run-directory format; VTK XML writers; LAMMPS
//! data files for cross-code benchmarks.

pub mod checkpoint;
pub mod config;
pub mod lammps;
pub mod rundir;
pub mod schema;
pub mod vtk;
