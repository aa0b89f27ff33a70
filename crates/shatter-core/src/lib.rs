//! Shared machinery of the shatter DEM models (docs/architecture.md, "Crates"):
//! vectors and quaternions, the time integrators, seeded random streams and the
//! Weibull distribution, the breaking rules, union–find, cell lists and the
//! break-event type. Nothing here knows about files, plots or the CLI.

pub mod breaking;
pub mod cell_list;
pub mod events;
pub mod integrator;
pub mod lanes;
pub mod math;
pub mod rng;
pub mod union_find;
pub mod validate;

/// Bytes a vector holds on the heap: its capacity times the size of an element.
pub fn heap_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}
