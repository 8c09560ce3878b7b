//! Scene builders shared by the command line, the tests and the benchmarks.

mod fill;
mod lattice_box;

pub use fill::{FillError, Region, lattice_fill, random_fill};
pub use lattice_box::lattice_box;
