//! Packing (solid) fractions.

use super::horizontal;
use crate::math::{DIM, Vector, grain_measure, height};
use std::collections::BTreeMap;

/// The packing fraction in the box `centre ± half` (m; `half` holds the half-sizes per axis):
/// the solid measure of the grains whose centre lies inside, over the box's measure
/// (dimensionless).
///
/// Whole grains are counted by their centre rather than by their exact overlap with the box,
/// which for spheres in a box has no simple form: the error is of order grain size over box
/// size, and none for a lattice when the box is a whole number of unit cells.
pub fn probe_packing_fraction(
    positions: &[Vector],
    radii: &[f64],
    centre: Vector,
    half: Vector,
) -> f64 {
    let solid: f64 = positions
        .iter()
        .zip(radii)
        .filter(|(x, _)| (**x - centre).abs().cmplt(half).all())
        .map(|(_, &r)| grain_measure(r))
        .sum();
    solid / (2.0 * half).element_product()
}

/// The overall packing fraction of `grains` (dimensionless): their solid measure over the
/// region they occupy; `None` for no grain.
///
/// The region is the set of columns of a horizontal grid of spacing `d_max` (m) that hold a
/// grain centre, each from the lowest grain bottom up to its free surface, the highest grain
/// top in the column (MigFlow's surface profile, in both dimensions). Unlike a convex hull it
/// follows a concave flank and is exact for a lattice block.
pub fn bulk_packing_fraction(
    positions: &[Vector],
    radii: &[f64],
    grains: &[u32],
    d_max: f64,
) -> Option<f64> {
    let grain = |i: &u32| (positions[*i as usize], radii[*i as usize]);
    let floor = grains
        .iter()
        .map(grain)
        .map(|(x, r)| height(x) - r)
        .reduce(f64::min)?;
    let mut surface = BTreeMap::new();
    for (x, r) in grains.iter().map(grain) {
        let column = (horizontal(x) / d_max).floor().to_array().map(|k| k as i64);
        let top = surface.entry(column).or_insert(f64::NEG_INFINITY);
        *top = f64::max(*top, height(x) + r);
    }
    let occupied: f64 =
        surface.values().map(|top| top - floor).sum::<f64>() * d_max.powi(DIM as i32 - 1);
    let solid: f64 = grains
        .iter()
        .map(grain)
        .map(|(_, r)| grain_measure(r))
        .sum();
    Some(solid / occupied)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testkit::lattice;
    use std::f64::consts::PI;

    /// The packing fraction of a lattice in a box of 6 x 6 (x 6) cells, its corner a quarter
    /// cell off the lattice so that no centre lies on a face.
    fn probed(cell: Vector, basis: &[Vector], radius: f64) -> f64 {
        let positions = lattice(cell, basis, 8);
        let radii = vec![radius; positions.len()];
        let half = 3.0 * cell;
        probe_packing_fraction(&positions, &radii, half - 0.25 * cell, half)
    }

    const CUBIC: f64 = if DIM == 2 { PI / 4.0 } else { PI / 6.0 };

    #[test]
    fn square_or_simple_cubic_lattice_in_a_probe() {
        let phi = probed(Vector::ONE, &[Vector::ZERO], 0.5);
        assert!((phi - CUBIC).abs() < 1e-14, "{phi}");
    }

    #[cfg(feature = "dim2")]
    #[test]
    fn hexagonal_lattice_in_a_probe() {
        let phi = probed(
            Vector::new(1.0, 3f64.sqrt()),
            &[Vector::ZERO, Vector::splat(0.5)],
            0.5,
        );
        assert!((phi - PI / (2.0 * 3f64.sqrt())).abs() < 1e-14, "{phi}");
    }

    #[cfg(feature = "dim3")]
    #[test]
    fn face_centred_cubic_lattice_in_a_probe() {
        let basis = [
            Vector::ZERO,
            Vector::new(0.5, 0.5, 0.0),
            Vector::new(0.5, 0.0, 0.5),
            Vector::new(0.0, 0.5, 0.5),
        ];
        let phi = probed(Vector::ONE, &basis, 2f64.sqrt() / 4.0);
        assert!((phi - PI / (3.0 * 2f64.sqrt())).abs() < 1e-14, "{phi}");
    }

    #[test]
    fn a_lattice_block_fills_its_columns_exactly() {
        let positions = lattice(Vector::ONE, &[Vector::ZERO], 5);
        let radii = vec![0.5; positions.len()];
        let grains: Vec<u32> = (0..positions.len() as u32).collect();
        let phi = bulk_packing_fraction(&positions, &radii, &grains, 1.0).unwrap();
        assert!((phi - CUBIC).abs() < 1e-14, "{phi}");
        assert_eq!(bulk_packing_fraction(&positions, &radii, &[], 1.0), None);
    }
}
