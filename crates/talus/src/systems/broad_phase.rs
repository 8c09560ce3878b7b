//! `broad_phase`: extracts the dense body arrays and lists the candidate contacts.

use crate::components::{
    AngularVelocity, BodyId, Grain, Orientation, Position, RotationLocked, Velocity, Wall,
};
use crate::math::pose;
use crate::resources::Resources;
use crate::solver::{BodyVelocity, SolverBodies};
use hecs::{Entity, World};

/// Fills `res.bodies` from the world (grains sorted by id, then walls) and lists in
/// `res.candidates` every grain–grain and grain–wall pair whose gap is within the alert
/// distance: the detection margin plus what the pair can close within the step.
pub fn broad_phase(world: &mut World, res: &mut Resources) {
    let Resources {
        params,
        bodies,
        grid,
        candidates,
        ..
    } = res;
    gather(world, bodies);
    let dt = params.dt;
    let reach = 2.0 * (bodies.max_speed() * dt + params.gravity.length() * dt * dt);
    let alert = params.solver.alert_distance + reach;
    candidates.clear();

    let positions = &bodies.x[..bodies.grains];
    grid.build(positions, 2.0 * bodies.max_radius() + alert);
    grid.for_each_pair(positions, |i, j| {
        let (i, j) = (i as usize, j as usize);
        let gap = positions[i].distance(positions[j]) - bodies.radius[i] - bodies.radius[j];
        if gap <= alert {
            candidates.push([i as u32, j as u32]);
        }
    });
    for (k, (shape, pose)) in bodies.walls.iter().enumerate() {
        let wall = (bodies.grains + k) as u32;
        for (j, (&x, &r)) in positions.iter().zip(&bodies.radius).enumerate() {
            if shape.contact(pose, x, r).is_some_and(|c| c.gap <= alert) {
                candidates.push([wall, j as u32]);
            }
        }
    }
}

/// Copies the grains (sorted by [`BodyId`]) and then the walls into the dense arrays.
fn gather(world: &World, bodies: &mut SolverBodies) {
    bodies.clear();
    let mut grains: Vec<_> = world
        .query::<(
            Entity,
            &BodyId,
            &Grain,
            &Position,
            &Orientation,
            &Velocity,
            &AngularVelocity,
            Option<&RotationLocked>,
        )>()
        .iter()
        .map(|(e, id, g, x, q, v, w, locked)| (*id, e, *g, x.0, q.0, v.0, w.0, locked.is_some()))
        .collect();
    grains.sort_unstable_by_key(|g| g.0);
    for (id, entity, grain, x, q, v, w, locked) in grains {
        bodies.entity.push(entity);
        bodies.id.push(id.0);
        bodies.x.push(x);
        bodies.q.push(q);
        bodies.vel.push(BodyVelocity { v, w });
        bodies.radius.push(grain.radius);
        bodies.inv_mass.push(1.0 / grain.mass);
        bodies.inv_inertia.push(if locked { 0.0 } else { 1.0 / grain.inertia });
        bodies.material.push(grain.material);
    }
    bodies.grains = bodies.x.len();

    let mut walls: Vec<_> = world
        .query::<(
            Entity,
            &BodyId,
            &Wall,
            &Position,
            &Orientation,
            &Velocity,
            &AngularVelocity,
        )>()
        .iter()
        .map(|(e, id, wall, x, q, v, w)| (*id, e, wall.clone(), x.0, q.0, v.0, w.0))
        .collect();
    walls.sort_unstable_by_key(|w| w.0);
    for (id, entity, wall, x, q, v, w) in walls {
        bodies.entity.push(entity);
        bodies.id.push(id.0);
        bodies.x.push(x);
        bodies.q.push(q);
        bodies.vel.push(BodyVelocity { v, w });
        bodies.radius.push(0.0);
        bodies.inv_mass.push(0.0);
        bodies.inv_inertia.push(0.0);
        bodies.material.push(wall.material);
        bodies.walls.push((wall.shape, pose(x, q)));
    }
}
