//! The components of grain and wall entities.
//!
//! Grains and walls share [`BodyId`], [`Position`], [`Orientation`], [`Velocity`] and
//! [`AngularVelocity`]; a grain's velocity is integrated, a wall's is prescribed (walls are
//! kinematic: infinite mass).

use crate::geometry::WallShape;
use crate::materials::MaterialId;
use crate::math::{AngVector, Rotation, Vector};

/// A stable identifier of a grain or a wall: it orders the solver's sweeps and keys the warm
/// start, so that a run rebuilt from a snapshot proceeds exactly as the original.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct BodyId(pub u32);

/// Position of a grain's centre or of a wall's origin (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Position(pub Vector);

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

/// A kinematic wall: infinite mass, moved only by its prescribed velocity.
#[derive(Clone, Debug)]
pub struct Wall {
    /// Geometry, in the wall's frame.
    pub shape: WallShape,
    /// Material, for the friction table.
    pub material: MaterialId,
}
