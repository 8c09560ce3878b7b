//! The bodies of one step as dense arrays: grains first, then the kinematic walls.

use crate::geometry::WallShape;
use crate::math::{AngVector, Pose, Rotation, Vector};
use hecs::Entity;

/// The state the NLGS sweeps touch: small and contiguous.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyVelocity {
    /// Linear velocity (m/s).
    pub v: Vector,
    /// Angular velocity (rad/s).
    pub w: AngVector,
}

/// Dense per-body arrays. Indices `0..grains` are grains, sorted by [`crate::BodyId`]; the
/// indices after them are walls, whose inverse mass and inertia are zero so that the kernels
/// need no branch for them.
#[derive(Clone, Debug, Default)]
pub struct SolverBodies {
    /// Number of grains (the first bodies).
    pub grains: usize,
    /// The entity of each body.
    pub entity: Vec<Entity>,
    /// The stable id of each body.
    pub id: Vec<u32>,
    /// Position at the start of the step (m).
    pub x: Vec<Vector>,
    /// Orientation at the start of the step.
    pub q: Vec<Rotation>,
    /// Velocities: at the start of the step, then the solver's iterate.
    pub vel: Vec<BodyVelocity>,
    /// Radius (m); zero for walls.
    pub radius: Vec<f64>,
    /// Inverse mass (1/kg); zero for walls.
    pub inv_mass: Vec<f64>,
    /// Inverse moment of inertia (1/(kg m^2)); zero for walls and locked grains.
    pub inv_inertia: Vec<f64>,
    /// Material of each body.
    pub material: Vec<crate::MaterialId>,
    /// Geometry and pose of each wall (index `k` is body `grains + k`).
    pub walls: Vec<(WallShape, Pose)>,
}

impl SolverBodies {
    /// Empties every array, keeping their allocations.
    pub fn clear(&mut self) {
        self.grains = 0;
        self.entity.clear();
        self.id.clear();
        self.x.clear();
        self.q.clear();
        self.vel.clear();
        self.radius.clear();
        self.inv_mass.clear();
        self.inv_inertia.clear();
        self.material.clear();
        self.walls.clear();
    }

    /// Number of bodies, grains and walls.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there is no body at all.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The largest grain radius (m), or zero without grains.
    pub fn max_radius(&self) -> f64 {
        self.radius[..self.grains]
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }

    /// The largest speed of any body, walls included (m/s).
    pub fn max_speed(&self) -> f64 {
        self.vel.iter().map(|b| b.v.length()).fold(0.0, f64::max)
    }
}
