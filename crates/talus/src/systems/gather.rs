//! `gather`: copies the grains and walls into the solver's dense arrays ([`Data::Bodies`]),
//! which the broad phase, the bridges, the solve and the measurement read; the schedule
//! refuses a system that changes the grains or walls between it and them.

use crate::components::{GrainQuery, WallQuery};
use crate::math::pose;
use crate::resources::Resources;
use crate::schedule::{Access, Data};
use crate::solver::BodyVelocity;
use hecs::World;

/// What [`gather`] reads and writes: the world copied into the solver's bodies.
pub const GATHER: Access = Access {
    reads: &[Data::Grains, Data::Walls],
    writes: &[Data::Bodies],
};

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

    let mut query = world.query::<WallQuery>();
    let mut walls: Vec<WallQuery> = query.iter().collect();
    walls.sort_unstable_by_key(|w| *w.id);
    for w in walls {
        let (x, q) = (w.position.0, w.orientation.0);
        bodies.entity.push(w.entity);
        bodies.id.push(w.id.0);
        bodies.x.push(x);
        bodies.q.push(q);
        bodies.vel.push(BodyVelocity {
            v: w.velocity.0,
            w: w.angular_velocity.0,
        });
        bodies.radius.push(0.0);
        bodies.inv_mass.push(0.0);
        bodies.inv_inertia.push(0.0);
        bodies.material.push(w.wall.material);
        bodies.walls.push((w.wall.shape.clone(), pose(x, q)));
    }
}
