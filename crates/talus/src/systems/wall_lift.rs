//! `wall_lift`: the prescribed motion of kinematic walls.

use crate::components::{Grain, Orientation, Position, Velocity, Wall};
use crate::math::{Vector, height, pose};
use crate::resources::Resources;
use hecs::{Entity, World};

/// A wall lifted at a constant velocity from a start time, and removed once its bottom edge
/// clears every grain (the enclosure of the conical-pile test).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lift {
    /// Velocity from `start` on (m/s); 0 before.
    pub velocity: Vector,
    /// Time the lift starts (s).
    pub start: f64,
}

/// Sets the velocity of lifted walls for this step (none while the deposit settles) and despawns those that have cleared the
/// grains. The walls' positions are integrated with the grains' by `nscd_solve`.
pub fn wall_lift(world: &mut World, res: &mut Resources) {
    let Resources {
        clock,
        commands,
        settling,
        ..
    } = res;
    let mut lifted =
        world.query::<(Entity, &Lift, &Wall, &Position, &Orientation, &mut Velocity)>();
    let mut lifted = lifted.iter().peekable();
    if lifted.peek().is_none() {
        return;
    }
    let top = world
        .query::<(&Grain, &Position)>()
        .iter()
        .map(|(g, p)| height(p.0) + g.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    for (entity, lift, wall, position, orientation, velocity) in lifted {
        velocity.0 = if clock.time >= lift.start && !*settling {
            lift.velocity
        } else {
            Vector::ZERO
        };
        if wall.shape.bottom(&pose(position.0, orientation.0)) > top {
            commands.despawn(entity);
        }
    }
}
