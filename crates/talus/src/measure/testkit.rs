//! Synthetic packings for the tests: lattices and a heap of known slope.

use super::dim::sector_directions;
use super::{ContactSample, DEFAULT_SECTORS, horizontal};
use crate::math::{DIM, UP, Vector};

/// The centres of `cells` unit cells per axis of a lattice of cell edges `cell` (m) whose
/// basis points are given in fractions of the cell.
pub fn lattice(cell: Vector, basis: &[Vector], cells: usize) -> Vec<Vector> {
    (0..cells.pow(DIM as u32))
        .flat_map(|k| {
            let index = Vector::from_array(std::array::from_fn(|axis| {
                (k / cells.pow(axis as u32) % cells) as f64
            }));
            basis.iter().map(move |&b| (index + b) * cell)
        })
        .collect()
}

/// A contact of normal force `force` between grains `i` and `j`.
pub fn contact(positions: &[Vector], i: usize, j: usize, force: f64) -> ContactSample {
    ContactSample {
        i: i as u32,
        j: j as u32,
        normal: (positions[j] - positions[i]).normalize(),
        normal_force: force,
    }
}

/// A unit-force contact between every two grains whose centres are `spacing` apart (m).
pub fn touching(positions: &[Vector], spacing: f64) -> Vec<ContactSample> {
    (0..positions.len())
        .flat_map(|i| (i + 1..positions.len()).map(move |j| (i, j)))
        .filter(|&(i, j)| (positions[i].distance(positions[j]) - spacing).abs() < 1e-9)
        .map(|(i, j)| contact(positions, i, j, 1.0))
        .collect()
}

/// A unit-force contact between each grain and its nearest neighbour.
pub fn nearest(positions: &[Vector]) -> Vec<ContactSample> {
    (0..positions.len())
        .map(|i| {
            let j = (0..positions.len())
                .filter(|&j| j != i)
                .min_by(|&a, &b| {
                    let d = |j: usize| positions[i].distance_squared(positions[j]);
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            contact(positions, i, j, 1.0)
        })
        .collect()
}

/// The grains' radius in [`heap`] (m).
pub const R: f64 = 0.25;
/// The profile bin width to measure [`heap`] with (m).
pub const D_MAX: f64 = 1.0;

/// A heap on a floor at height 0, of grains of radius [`R`], whose top grain is on the axis
/// and whose surface grains' centres lie on a cone of slope `slope_deg` down to the feet at
/// `run` (m) from the axis, along ±x and every sector direction.
///
/// The surface grains sit 0.45 and 0.95 bin widths inward from each bin's outer edge, so
/// every profile bin's highest point lies on one line of that slope; the interior is a square
/// (cubic) lattice of touching grains at least a diameter under the surface. Grains that would
/// overlap one already placed are left out.
pub fn heap(slope_deg: f64, run: f64) -> Vec<Vector> {
    let tan = slope_deg.to_radians().tan();
    let surface = |s: f64| R + (run - s) * tan;
    let mut grains = vec![UP * surface(0.0)];
    let mut place = |x: Vector| {
        if grains.iter().all(|g| g.distance(x) >= 2.0 * R - 1e-12) {
            grains.push(x);
        }
    };
    let directions = [Vector::X, Vector::NEG_X]
        .into_iter()
        .chain(sector_directions(DEFAULT_SECTORS));
    for dir in directions {
        let offsets = (0..).map(|j| if j == 0 { 0.0 } else { j as f64 / 2.0 - 0.05 });
        for s in offsets.map(|o| run - o).take_while(|&s| s > 0.0) {
            place(dir * s + UP * surface(s));
        }
    }
    let cells = (2.0 * run / (2.0 * R)) as usize + 1;
    let shift = UP * R - horizontal(Vector::splat(run));
    for x in lattice(Vector::splat(2.0 * R), &[Vector::ZERO], cells) {
        let (x, s) = (x + shift, horizontal(x + shift).length());
        if s < run && x.dot(UP) <= surface(s) - 2.0 * R {
            place(x);
        }
    }
    grains
}
