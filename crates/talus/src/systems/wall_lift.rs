//! `wall_lift`: the prescribed motion of kinematic walls and grains.

use crate::components::{AngularVelocity, Grain, Orientation, Position, Velocity, Wall};
use crate::math::{ANG_ZERO, AngVector, Vector, height, pose};
use crate::resources::Resources;
use hecs::{Entity, World};

/// A piece of a wall's prescribed motion: from `start` to `end` (s) the wall moves at
/// `velocity` and turns at `angular_velocity` about its origin.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MotionPiece {
    /// Time the piece starts (s).
    pub start: f64,
    /// Time it ends (s); infinite for a motion that goes on.
    pub end: f64,
    /// Velocity (m/s).
    pub velocity: Vector,
    /// Angular velocity about the wall's origin (rad/s).
    pub angular_velocity: AngVector,
}

/// A wall's or a kinematic grain's prescribed motion: its pieces, in time order and apart
/// (the body is at rest outside them), and when it is removed: at `remove_at`, and, for a
/// wall with `remove_when_clear`, once its bottom edge clears every grain (the lifted
/// enclosure of the conical-pile test). The body stands still while the deposit settles. A
/// grain with a motion is also [`crate::components::Fixed`]: contacts do not move it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Motion {
    /// The pieces.
    pub pieces: Vec<MotionPiece>,
    /// Time (s) the wall is removed at, if any.
    pub remove_at: Option<f64>,
    /// Whether the wall is removed once its bottom edge clears every grain.
    pub remove_when_clear: bool,
}

impl Motion {
    /// A constant lift at `velocity` from `start` on, removed once the wall clears the grains.
    pub fn lift(velocity: Vector, start: f64) -> Motion {
        Motion {
            pieces: vec![MotionPiece {
                start,
                end: f64::INFINITY,
                velocity,
                angular_velocity: ANG_ZERO,
            }],
            remove_at: None,
            remove_when_clear: true,
        }
    }

    /// The velocity and angular velocity at time `t` (s).
    pub fn at(&self, t: f64) -> (Vector, AngVector) {
        self.pieces
            .iter()
            .find(|p| p.start <= t && t < p.end)
            .map_or((Vector::ZERO, ANG_ZERO), |p| {
                (p.velocity, p.angular_velocity)
            })
    }
}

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
