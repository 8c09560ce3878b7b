// Helpers for one dimension, included by `in_both_dims!` with `talus` bound to talus2d or
// talus3d.
#[allow(unused_imports)]
use talus::math::{DIM, UP, parry};
#[allow(unused_imports)]
use talus::{App, GrainSpec, MaterialTable, Params, Vector, WallShape};

/// Quartz, as in the paper (kg/m^3).
#[allow(dead_code)]
const DENSITY: f64 = 2650.0;
/// Standard gravity (m/s^2).
#[allow(dead_code)]
const G: f64 = 9.81;

/// An app with one material `grain` whose friction with itself (and walls) is `mu`.
#[allow(dead_code)]
fn app_with(mu: f64, params: Params) -> App {
    let mut materials = MaterialTable::default();
    materials.add("grain", DENSITY, mu);
    App::new(params, materials)
}

/// A horizontal floor through the origin.
#[allow(dead_code)]
fn add_floor(app: &mut App) -> talus::hecs::Entity {
    let shape = WallShape::Shape(parry::shape::SharedShape::halfspace(UP));
    app.spawn_wall(shape, 0, Vector::ZERO, talus::math::IDENTITY)
}

/// A grain of `radius` at rest at `position`.
#[allow(dead_code)]
fn grain_at(position: Vector, radius: f64) -> GrainSpec {
    GrainSpec {
        position,
        radius,
        material: 0,
        velocity: Vector::ZERO,
    }
}

/// Gravity of magnitude `G` tilted by `alpha` (rad) towards +x: a floor seen as an incline.
#[allow(dead_code)]
fn incline_gravity(alpha: f64) -> Vector {
    G * (alpha.sin() * Vector::X - alpha.cos() * UP)
}

/// The bits of every grain's position and velocity, in id order.
#[allow(dead_code)]
fn state_bits(app: &App) -> Vec<u64> {
    let mut grains: Vec<_> = app
        .world
        .query::<(&talus::BodyId, &talus::Grain, &talus::Position, &talus::Velocity)>()
        .iter()
        .map(|(id, _, x, v)| (id.0, x.0, v.0))
        .collect();
    grains.sort_by_key(|g| g.0);
    grains
        .iter()
        .flat_map(|(_, x, v)| x.to_array().into_iter().chain(v.to_array()))
        .map(f64::to_bits)
        .collect()
}

/// The largest overlap between any two grains or a grain and a wall (m), by brute force
/// from the positions.
#[allow(dead_code)]
fn max_overlap(app: &App) -> f64 {
    let grains: Vec<(Vector, f64)> = app
        .world
        .query::<(&talus::Grain, &talus::Position)>()
        .iter()
        .map(|(g, x)| (x.0, g.radius))
        .collect();
    let mut worst = 0.0f64;
    for (a, &(xa, ra)) in grains.iter().enumerate() {
        for &(xb, rb) in &grains[a + 1..] {
            worst = worst.max(ra + rb - xa.distance(xb));
        }
    }
    for (wall, x, q) in app
        .world
        .query::<(&talus::Wall, &talus::Position, &talus::Orientation)>()
        .iter()
    {
        let pose = talus::math::pose(x.0, q.0);
        for &(xg, r) in &grains {
            if let Some(c) = wall.shape.contact(&pose, xg, r) {
                worst = worst.max(-c.gap);
            }
        }
    }
    worst
}

/// The first grain's position and velocity.
#[allow(dead_code)]
fn first_grain(app: &App) -> (Vector, Vector) {
    let mut q = app
        .world
        .query::<(&talus::BodyId, &talus::Grain, &talus::Position, &talus::Velocity)>();
    let (_, _, x, v) = q.iter().min_by_key(|g| g.0.0).expect("a grain");
    (x.0, v.0)
}

/// 500 grains with the paper's radii (0.15 to 0.3 mm) dropped at random into a closed
/// enclosure (2D: a box 10 mm wide; 3D: a cylinder 4 mm across) on a floor.
#[allow(dead_code)]
fn rained_box(seed: u64) -> App {
    use talus::scenes::{Region, random_fill};
    let (r_min, r_max) = (1.5e-4, 3e-4);
    let radius = if DIM == 2 { 5e-3 } else { 2e-3 };
    let mut app = app_with(0.4, Params::default());
    add_floor(&mut app);
    let shape = WallShape::Enclosure { radius, half_height: 0.05 };
    app.spawn_wall(shape, 0, 0.05 * UP, talus::math::IDENTITY);
    let half = if DIM == 2 { radius } else { radius / 2f64.sqrt() };
    let top = if DIM == 2 { 0.03 } else { 0.014 };
    let mut min = Vector::splat(-half);
    let mut max = Vector::splat(half);
    min += (0.0 - min.dot(UP)) * UP;
    max += (top - max.dot(UP)) * UP;
    for (x, r) in random_fill(Region { min, max }, 500, r_min, r_max, seed).unwrap() {
        app.spawn_grain(grain_at(x, r));
    }
    app
}
