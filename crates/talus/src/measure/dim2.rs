//! What differs in 2D: the matrix type, and no azimuthal sectors (a vertical cut has only its
//! two sides).

use crate::math::Vector;

/// A symmetric DIM x DIM tensor (dimensionless here): the fabric tensor's type.
pub type Matrix = glam::DMat2;

/// The outward directions of the azimuthal sectors: none in a vertical cut.
pub fn sector_directions(_sectors: usize) -> Vec<Vector> {
    Vec::new()
}
