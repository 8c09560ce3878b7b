//! `wall_lift`: the prescribed motion of kinematic walls and grains.

use crate::components::{AngularVelocity, Grain, Motion, Orientation, Position, Velocity, Wall};
use crate::math::{ANG_ZERO, Vector, height, pose};
use crate::resources::Resources;
use crate::schedule::{Access, Data};
use hecs::{Entity, World};

/// What [`wall_lift`] reads and writes: the prescribed motions' velocities for the step: of the walls and of the grains that have one.
pub const WALL_LIFT: Access = Access {
    reads: &[Data::Clock, Data::Walls, Data::Grains],
    writes: &[Data::Walls, Data::Grains],
};

/// Sets the velocities of the walls and grains with a [`Motion`] for this step (none while the
/// deposit settles) and despawns those it removes. Their positions and orientations are
/// integrated with the other grains' by `nscd_solve`.
pub fn wall_lift(world: &mut World, res: &mut Resources) {
    let Resources {
        clock,
        commands,
        settling,
        ..
    } = res;
    let mut moved = world.query::<(
        Entity,
        &Motion,
        Option<&Wall>,
        &Position,
        &Orientation,
        &mut Velocity,
        &mut AngularVelocity,
    )>();
    let mut moved = moved.iter().peekable();
    if moved.peek().is_none() {
        return;
    }
    let top = world
        .query::<(&Grain, &Position)>()
        .iter()
        .map(|(g, p)| height(p.0) + g.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    let t = clock.time;
    for (entity, motion, wall, position, orientation, velocity, spin) in moved {
        (velocity.0, spin.0) = if *settling {
            (Vector::ZERO, ANG_ZERO)
        } else {
            motion.at(t)
        };
        let due = !*settling && motion.remove_at.is_some_and(|at| t >= at);
        let clear = motion.remove_when_clear
            && wall.is_some_and(|w| w.shape.bottom(&pose(position.0, orientation.0)) > top);
        if due || clear {
            commands.despawn(entity);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::MotionPiece;

    #[test]
    fn a_motion_is_its_piece_at_each_time_and_rest_between_them() {
        let piece = |start, end, vx: f64| MotionPiece {
            start,
            end,
            velocity: vx * Vector::X,
            angular_velocity: ANG_ZERO,
        };
        let motion = Motion {
            pieces: vec![piece(0.1, 0.2, 1.0), piece(0.3, f64::INFINITY, -2.0)],
            remove_at: None,
            remove_when_clear: false,
        };
        for (t, vx) in [
            (0.0, 0.0),
            (0.1, 1.0),
            (0.19, 1.0),
            (0.2, 0.0),
            (0.3, -2.0),
            (9.0, -2.0),
        ] {
            assert_eq!(motion.at(t).0, vx * Vector::X, "t = {t}");
        }
        let lift = Motion::lift(0.01 * Vector::Y, 0.5);
        assert_eq!(lift.at(0.4).0, Vector::ZERO);
        assert_eq!(lift.at(1e3).0, 0.01 * Vector::Y);
        assert!(lift.remove_when_clear && lift.remove_at.is_none());
    }
}
