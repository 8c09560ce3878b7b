//! Contact geometry: the broad-phase cell grid and the grain–wall distance.

mod grid;
mod wall;

pub use grid::CellGrid;
pub use wall::{WallContact, WallShape};
