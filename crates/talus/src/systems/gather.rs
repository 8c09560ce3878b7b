//! `gather`: copies the bodies into the solver's dense arrays, first of the step's solve, so
//! that every later system (the broad phase, the bridges, the solve, the measurement) reads
//! the world as it is after the systems that move or remove bodies.

use crate::components::{
    AngularVelocity, BodyId, GrainQuery, Orientation, Position, Velocity, Wall,
};
use crate::math::pose;
use crate::resources::Resources;
use crate::solver::BodyVelocity;
use hecs::{Entity, World};

/// Fills `res.bodies` from the world: the grains sorted by [`BodyId`], then the walls.
pub fn gather(world: &mut World, res: &mut Resources) {
    let bodies = &mut res.bodies;
    bodies.clear();
    let mut query = world.query::<GrainQuery>();
    let mut grains: Vec<GrainQuery> = query.iter().collect();
    grains.sort_unstable_by_key(|g| *g.id);
    for g in grains {
        let held = g.fixed.is_some();
        bodies.entity.push(g.entity);
        bodies.id.push(g.id.0);
        bodies.x.push(g.position.0);
        bodies.q.push(g.orientation.0);
        bodies.vel.push(BodyVelocity {
            v: g.velocity.0,
            w: g.angular_velocity.0,
        });
        bodies.radius.push(g.grain.radius);
        bodies
            .inv_mass
            .push(if held { 0.0 } else { 1.0 / g.grain.mass });
        bodies.inv_inertia.push(if held || g.locked.is_some() {
            0.0
        } else {
            1.0 / g.grain.inertia
        });
        bodies.material.push(g.grain.material);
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
