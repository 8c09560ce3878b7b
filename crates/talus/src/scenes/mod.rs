//! Scene builders shared by the command line, the tests and the benchmarks.

mod fill;

pub use fill::{FillError, Region, lattice_fill, random_fill};
