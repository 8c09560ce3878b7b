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
            for (_, c) in wall.shape.contacts(&pose, xg, r, 0.0) {
                worst = worst.max(-c.gap);
            }
        }
    }
    worst
}

/// Every grain's id and position, in id order.
#[allow(dead_code)]
fn grain_positions(app: &App) -> Vec<(u32, Vector)> {
    let mut grains: Vec<_> = app
        .world
        .query::<(&talus::BodyId, &talus::Grain, &talus::Position)>()
        .iter()
        .map(|(id, _, x)| (id.0, x.0))
        .collect();
    grains.sort_by_key(|g| g.0);
    grains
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
    rained_box_of(seed, 500, 1.0)
}

/// `grains` grains with the paper's radii dropped at random into [`rained_box`]'s enclosure
/// made `widen` times as wide (3D: across).
#[allow(dead_code)]
fn rained_box_of(seed: u64, grains: usize, widen: f64) -> App {
    use talus::scenes::{Region, random_fill};
    let (r_min, r_max) = (1.5e-4, 3e-4);
    let radius = widen * if DIM == 2 { 5e-3 } else { 2e-3 };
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
    for (x, r) in random_fill(Region { min, max }, grains, r_min, r_max, seed).unwrap() {
        app.spawn_grain(grain_at(x, r));
    }
    app
}

/// Parameters with capillary bridges of a fixed `volume` (m^3) under `gravity`; the rest of
/// the law as the defaults (water on quartz, the published decay exponent).
#[allow(dead_code)]
fn capillary_params(volume: f64, gravity: Vector) -> Params {
    let mut params = Params { gravity, ..Params::default() };
    params.capillary.volume = talus::BridgeVolume::Absolute(volume);
    params
}

/// Richefeu's law written out from model.md section 5, apart from the engine's code:
/// `(F0, lambda, d_rupture)` of a bridge of volume `v` (m^3) between radii `r_i`, `r_j` (m).
#[allow(dead_code)]
fn richefeu(c: &talus::CapillaryParams, r_i: f64, r_j: f64, v: f64) -> (f64, f64, f64) {
    let f0 = 2.0 * std::f64::consts::PI * (r_i * r_j).sqrt() * c.surface_tension * c.contact_angle.cos();
    let r = if r_i > r_j { r_i / r_j } else { r_j / r_i };
    let lambda = 0.9 * r.powf(c.decay_exponent) * (v * (r_i + r_j) / (2.0 * r_i * r_j)).sqrt();
    let d_rupture = (1.0 + c.contact_angle / 2.0) * v.powf(1.0 / 3.0);
    (f0, lambda, d_rupture)
}

/// The bridges of the world, by pair key.
#[allow(dead_code)]
fn bridges(app: &App) -> Vec<talus::Bridge> {
    let mut all: Vec<talus::Bridge> = app.world.query::<&talus::Bridge>().iter().copied().collect();
    all.sort_by_key(|b| b.key());
    all
}

/// The gap between the surfaces of grains `a` and `b` (m).
#[allow(dead_code)]
fn gap_between(app: &App, a: talus::hecs::Entity, b: talus::hecs::Entity) -> f64 {
    let grain = |e| {
        let x = app.world.get::<&talus::Position>(e).unwrap().0;
        (x, app.world.get::<&talus::Grain>(e).unwrap().radius)
    };
    let ((xa, ra), (xb, rb)) = (grain(a), grain(b));
    xa.distance(xb) - ra - rb
}

/// The contact of the last solve between grains `a` and `b`, if they had one.
#[allow(dead_code)]
fn contact_between(app: &App, a: talus::hecs::Entity, b: talus::hecs::Entity) -> Option<talus::solver::Contact> {
    let id = |e| app.world.get::<&talus::BodyId>(e).unwrap().0;
    let key = talus::solver::pair_key(id(a), id(b));
    app.resources.contacts.iter().find(|c| c.key.pair == key).copied()
}

/// Sets the velocity of grain `e` (m/s).
#[allow(dead_code)]
fn set_velocity(app: &mut App, e: talus::hecs::Entity, v: Vector) {
    app.world.get::<&mut talus::Velocity>(e).unwrap().0 = v;
}

/// A wet grain of `radius` held fixed at `position`: a grain of practically infinite mass
/// whose position is restored, and whose velocity is set to `-g dt` (which gravity cancels
/// within the step), before every step. It stays exactly still only with `theta = 1`, where
/// the solve sees its position and velocity as those of the step's start.
#[allow(dead_code)]
fn spawn_anchor(app: &mut App, position: Vector, radius: f64) -> talus::hecs::Entity {
    assert_eq!(app.resources.params.solver.theta, 1.0, "an anchor needs theta = 1");
    let heavy = app.resources.materials.add("anchor", 1e15, 0.4);
    let anchor = app.spawn_wet_grain(GrainSpec { material: heavy, ..grain_at(position, radius) });
    app.schedule
        .insert_before("gather", "pin_anchor", talus::Access { reads: &[], writes: &[talus::Data::Grains] }, move |world, res| {
            let (x, v) = world
                .query_one_mut::<(&mut talus::Position, &mut talus::Velocity)>(anchor)
                .unwrap();
            x.0 = position;
            v.0 = -res.params.dt * res.params.gravity;
        })
        .unwrap();
    anchor
}

/// Steps the app, whose only grain `grain` of `radius` rests on the floor of
/// [`add_floor`] under [`incline_gravity`], `steps` times; returns the grain's mean
/// acceleration along the incline and its angular speed times its radius at the end. Fails
/// when the grain leaves the incline.
#[allow(dead_code)]
fn down_the_incline(app: &mut App, grain: talus::hecs::Entity, radius: f64, steps: usize) -> (f64, f64) {
    for _ in 0..steps {
        app.step();
    }
    let (x, v) = first_grain(app);
    assert!((x.dot(UP) - radius).abs() < 1e-12 * radius, "left the incline: {x}");
    let w = app.world.get::<&talus::AngularVelocity>(grain).unwrap().0;
    let spin = talus::math::ang_norm2(w).sqrt() * radius;
    (v.dot(Vector::X) / (steps as f64 * app.resources.params.dt), spin)
}

/// `|a - b| / |b|`.
#[allow(dead_code)]
fn relative(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// A vector as a scenario file writes it.
#[allow(dead_code)]
fn toml_vector(v: Vector) -> String {
    format!("{:?}", v.to_array())
}

/// The top of a scenario file of this dimension: `duration` s at steps of 0.1 ms, an output
/// every `interval` s, `gravity`, friction `mu` between every pair, a solve to 1e-12, and
/// the material `sand` (quartz). The tables of the scene follow it.
#[allow(dead_code)]
fn scenario_head(duration: f64, interval: f64, gravity: Vector, mu: f64) -> String {
    format!(
        "dim = {DIM}\nduration = {duration}\ndt = 1e-4\noutput_interval = {interval}\n\
         gravity = {}\ndefault_friction = {mu}\n\n[solver]\ntol = 1e-12\n\n\
         [[material]]\nname = \"sand\"\ndensity = 2650.0\n",
        toml_vector(gravity)
    )
}
