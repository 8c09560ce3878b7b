//! The components of grain and wall entities.
//!
//! Grains and walls share [`BodyId`], [`Position`], [`Orientation`], [`Velocity`] and
//! [`AngularVelocity`]; a grain's velocity is integrated, a wall's is prescribed (walls are
//! kinematic: infinite mass). A grain's set is [`GrainBundle`], a wall's [`WallBundle`], and
//! [`GrainQuery`] and [`WallQuery`] read them whole: each set is spelt here once.

use crate::geometry::WallShape;
use crate::materials::MaterialId;
use crate::math::{ANG_ZERO, AngVector, Rotation, Vector};

/// A stable identifier of a grain or a wall: it orders the solver's sweeps and keys the warm
/// start, so that a run rebuilt from a snapshot proceeds exactly as the original.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct BodyId(pub u32);

/// Position of a grain's centre or of a wall's origin (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Position(pub Vector);

/// Where a grain was at the start of the experiment (m): what the initial-layer colours of a
/// render show, like strata of coloured sand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin(pub Vector);

/// Orientation of a grain or a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation(pub Rotation);

/// Linear velocity (m/s): integrated for grains, prescribed for walls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Velocity(pub Vector);

/// Angular velocity (rad/s): integrated for grains, prescribed for walls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngularVelocity(pub AngVector);

/// A rigid disc (2D) or sphere (3D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grain {
    /// Radius (m).
    pub radius: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about the centre (kg m^2).
    pub inertia: f64,
    /// Material, for the friction table.
    pub material: MaterialId,
}

/// Marks a grain whose rotation is locked (infinite rotational inertia): it can only slide.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RotationLocked;

/// Marks a fixed grain: infinite mass and inertia, no gravity, moved by nothing but its
/// prescribed [`Motion`] if it has one (a kinematic grain); it holds the grains
/// that touch it as a wall does (a glued floor, a bead to hang others from).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fixed;

/// A kinematic wall: infinite mass, moved only by its prescribed velocity.
#[derive(Clone, Debug)]
pub struct Wall {
    /// Geometry, in the wall's frame.
    pub shape: WallShape,
    /// Material, for the friction table.
    pub material: MaterialId,
}

/// Marks a wet grain: two wet grains that touch form a capillary [`Bridge`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Wet;

/// A capillary bridge between two bodies (two wet grains, or a wet grain and a wall when
/// grain–wall bridges are on), an entity of its own. It forms when they touch and breaks for
/// good once their gap exceeds `d_rupture`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bridge {
    /// The body of the smaller id.
    pub a: hecs::Entity,
    /// The body of the larger id.
    pub b: hecs::Entity,
    /// The ids of `a` and `b`, in increasing order.
    pub ids: [BodyId; 2],
    /// Liquid volume (m^3).
    pub volume: f64,
    /// Gap beyond which the bridge breaks (m).
    pub d_rupture: f64,
    /// Simulated time at the start of the step in which it formed (s).
    pub formed_at: f64,
}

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
/// grain with a motion is also [`Fixed`]: contacts do not move it.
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

/// The components every grain has: what [`crate::App::spawn_grain`] and a checkpoint's
/// restore spawn (markers such as [`Wet`] or [`Fixed`] are added to it).
#[derive(Clone, Debug, hecs::Bundle)]
pub struct GrainBundle {
    /// Stable id.
    pub id: BodyId,
    /// Radius, mass, inertia, material.
    pub grain: Grain,
    /// Centre.
    pub position: Position,
    /// Where it was at the start of the experiment.
    pub origin: Origin,
    /// Orientation.
    pub orientation: Orientation,
    /// Velocity.
    pub velocity: Velocity,
    /// Angular velocity.
    pub angular_velocity: AngularVelocity,
}

/// The components every wall has: what [`crate::App::spawn_wall`] spawns (a
/// [`Motion`] is added to a moving one).
#[derive(Clone, Debug, hecs::Bundle)]
pub struct WallBundle {
    /// Stable id.
    pub id: BodyId,
    /// Shape and material.
    pub wall: Wall,
    /// Origin of its frame.
    pub position: Position,
    /// Orientation of its frame.
    pub orientation: Orientation,
    /// Velocity (prescribed).
    pub velocity: Velocity,
    /// Angular velocity (prescribed).
    pub angular_velocity: AngularVelocity,
}

/// A grain read whole: its [`GrainBundle`] and its markers, for the solver's arrays, the
/// snapshots and the checkpoints.
#[derive(hecs::Query)]
pub struct GrainQuery<'a> {
    /// The entity.
    pub entity: hecs::Entity,
    /// Stable id.
    pub id: &'a BodyId,
    /// Radius, mass, inertia, material.
    pub grain: &'a Grain,
    /// Centre.
    pub position: &'a Position,
    /// Where it was at the start of the experiment.
    pub origin: &'a Origin,
    /// Orientation.
    pub orientation: &'a Orientation,
    /// Velocity.
    pub velocity: &'a Velocity,
    /// Angular velocity.
    pub angular_velocity: &'a AngularVelocity,
    /// Whether it is wet.
    pub wet: Option<&'a Wet>,
    /// Whether its rotation is locked.
    pub locked: Option<&'a RotationLocked>,
    /// Whether it is fixed.
    pub fixed: Option<&'a Fixed>,
    /// A kinematic grain's motion.
    pub motion: Option<&'a Motion>,
}

/// A wall read whole: its [`WallBundle`], for the solver's arrays, the snapshots and the
/// checkpoints.
#[derive(hecs::Query)]
pub struct WallQuery<'a> {
    /// The entity.
    pub entity: hecs::Entity,
    /// Stable id.
    pub id: &'a BodyId,
    /// Shape and material.
    pub wall: &'a Wall,
    /// Origin of its frame.
    pub position: &'a Position,
    /// Orientation of its frame.
    pub orientation: &'a Orientation,
    /// Velocity (prescribed).
    pub velocity: &'a Velocity,
    /// Angular velocity (prescribed).
    pub angular_velocity: &'a AngularVelocity,
}

impl Bridge {
    /// The pair key of its bodies ([`crate::solver::pair_key`]).
    pub fn key(&self) -> u64 {
        crate::solver::pair_key(self.ids[0].0, self.ids[1].0)
    }
}
