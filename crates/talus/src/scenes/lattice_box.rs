//! A pile at rest from its first step: touching grains on a lattice in a closed box.

use super::{Region, lattice_fill};
use crate::app::{App, GrainSpec};
use crate::geometry::WallShape;
use crate::materials::MaterialTable;
use crate::math::{DIM, IDENTITY, UP, Vector, parry};
use crate::params::Params;

/// About `count` grains of `radius` (m) stacked on a square (2D) or simple cubic (3D) lattice
/// of touching grains, as wide as tall, on a floor inside a vertical enclosure, with friction
/// `mu` everywhere and the paper's density: a settled pile for benchmarks.
pub fn lattice_box(count: usize, radius: f64, mu: f64) -> App {
    let mut materials = MaterialTable::default();
    let sand = materials.add("sand", 2650.0, mu);
    let mut app = App::new(Params::default(), materials);
    let side = (count as f64).powf(1.0 / DIM as f64).ceil();
    let width = side * 2.0 * radius;
    // the enclosure's inner radius: half the width in 2D, the lattice's half-diagonal in 3D
    let enclosure = 0.5 * width * (DIM as f64 - 1.0).sqrt() + 1e-3 * radius;
    let floor = WallShape::Shape(parry::shape::SharedShape::halfspace(UP));
    app.spawn_wall(floor, sand, Vector::ZERO, IDENTITY);
    let walls = WallShape::Enclosure {
        radius: enclosure,
        half_height: width,
    };
    app.spawn_wall(walls, sand, width * UP, IDENTITY);
    let mut min = Vector::splat(-0.5 * width);
    let mut max = Vector::splat(0.5 * width);
    min -= min.dot(UP) * UP;
    max += (width - max.dot(UP)) * UP;
    for (position, radius) in lattice_fill(Region { min, max }, radius, 2.0 * radius)
        .into_iter()
        .take(count)
    {
        app.spawn_grain(GrainSpec {
            position,
            radius,
            material: sand,
            velocity: Vector::ZERO,
        });
    }
    app
}
