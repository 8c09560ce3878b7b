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

/// The orientations a rose bins (rad): a normal's angle from the vertical, `acos |n_z|`, in
/// [0, pi/2] (a normal and its opposite are one orientation; the azimuth is left out).
pub const ORIENTATIONS: std::ops::Range<f64> = 0.0..std::f64::consts::FRAC_PI_2;

/// The orientation of the unit normal `n` in [`ORIENTATIONS`].
pub fn orientation(n: Vector) -> f64 {
    n.z.abs().min(1.0).acos()
}

/// The rose's `bins` bins of orientation, `[from, to)` each (the last includes the
/// horizontal), of equal angles from the vertical.
pub fn rose_bins(bins: usize) -> Vec<[f64; 2]> {
    let w = std::f64::consts::FRAC_PI_2 / bins as f64;
    (0..bins)
        .map(|k| [k as f64 * w, (k + 1) as f64 * w])
        .collect()
}

/// The bin of `rose_bins(bins)` the orientation `o` falls in.
pub fn rose_bin(o: f64, bins: usize) -> usize {
    let w = std::f64::consts::FRAC_PI_2 / bins as f64;
    // `as` saturates (NaN to 0); the horizontal, o = pi/2, is in the last bin
    ((o / w) as usize).min(bins - 1)
}

/// The fraction of an isotropic set of normals (evenly spread over the sphere) whose angle from
/// the vertical falls in `[from, to)`: the band's share of the solid angle of a hemisphere,
/// `cos from - cos to`. Equal angular bins hold very unequal shares (the one round the vertical
/// 1.5 % at 10 degrees, the one round the horizontal 17 %), which the rose divides out.
pub fn isotropic_share([from, to]: [f64; 2]) -> f64 {
    from.cos() - to.cos()
}

/// The angles (rad, counterclockwise from the horizontal in a vertical plane) at which a rose
/// diagram draws the angle from the vertical `o`: on both sides of the vertical, up and down.
pub fn drawn_at(o: f64) -> Vec<f64> {
    use std::f64::consts::FRAC_PI_2;
    vec![
        FRAC_PI_2 - o,
        FRAC_PI_2 + o,
        3.0 * FRAC_PI_2 - o,
        3.0 * FRAC_PI_2 + o,
    ]
}
