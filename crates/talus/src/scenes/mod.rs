//! Scene builders shared by the command line, the tests and the benchmarks.

mod deposit;
mod fill;
mod lattice_box;

pub use deposit::{Enclosure, deposit};
pub use fill::{FillError, Region, lattice_fill, lattice_sites, random_fill, rough_layer};
pub use lattice_box::lattice_box;
