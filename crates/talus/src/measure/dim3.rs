//! What differs in 3D: the matrix type, and the azimuthal sectors around the axis.

use crate::math::Vector;
use std::f64::consts::TAU;

/// A symmetric DIM x DIM tensor (dimensionless here): the fabric tensor's type.
pub type Matrix = glam::DMat3;

/// The outward horizontal unit directions of `sectors` equal azimuthal sectors, the first
/// centred on +x, counter-clockwise seen from above.
pub fn sector_directions(sectors: usize) -> Vec<Vector> {
    (0..sectors)
        .map(|k| {
            let (sin, cos) = (TAU * k as f64 / sectors as f64).sin_cos();
            Vector::new(cos, sin, 0.0)
        })
        .collect()
}
