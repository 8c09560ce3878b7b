//! What differs in 2D: the matrix type, and no azimuthal sectors (a vertical cut has only its
//! two sides).

use crate::math::Vector;

/// A symmetric DIM x DIM tensor (dimensionless here): the fabric tensor's type.
pub type Matrix = glam::DMat2;

/// The outward directions of the azimuthal sectors: none in a vertical cut.
pub fn sector_directions(_sectors: usize) -> Vec<Vector> {
    Vec::new()
}

/// The orientations a rose bins (rad): a normal's angle from +x, counterclockwise, modulo pi
/// (a normal and its opposite are one orientation).
pub const ORIENTATIONS: std::ops::Range<f64> = 0.0..std::f64::consts::PI;

/// The orientation of the unit normal `n` in [`ORIENTATIONS`].
pub fn orientation(n: Vector) -> f64 {
    n.y.atan2(n.x).rem_euclid(std::f64::consts::PI)
}

/// The rose's `bins` bins of orientation, `[from, to)` each, and the bin of the orientation
/// `o`: centred on multiples of the width, so that with an even number the horizontal and the
/// vertical are bin centres; the first bin, `[-w/2, w/2)`, wraps around pi.
pub fn rose_bins(bins: usize) -> Vec<[f64; 2]> {
    let w = std::f64::consts::PI / bins as f64;
    (0..bins)
        .map(|k| [(k as f64 - 0.5) * w, (k as f64 + 0.5) * w])
        .collect()
}

/// The bin of `rose_bins(bins)` the orientation `o` falls in.
pub fn rose_bin(o: f64, bins: usize) -> usize {
    let w = std::f64::consts::PI / bins as f64;
    // `as` saturates (NaN to 0), and the wrap takes pi - w/2 and above to the first bin
    ((o + 0.5 * w) / w) as usize % bins
}

/// The fraction of an isotropic set of normals (evenly spread over the circle) whose
/// orientation falls in `[from, to)`: the bin's share of pi.
pub fn isotropic_share([from, to]: [f64; 2]) -> f64 {
    (to - from) / std::f64::consts::PI
}

/// The angles (rad, counterclockwise from +x in the figure's plane, the simulation's) at which a
/// rose diagram draws the orientation `o`: `o` and its opposite.
pub fn drawn_at(o: f64) -> Vec<f64> {
    vec![o, o + std::f64::consts::PI]
}
