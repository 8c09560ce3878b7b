//! A snapshot: the state of a simulation as plain data, free of the dimension (vectors have
//! three coordinates, z = 0 in 2D), for rendering, measuring and files.

use crate::app::App;
use crate::components::{
    AngularVelocity, BodyId, Bridge, Grain, Orientation, Origin, Position, Velocity, Wall, Wet,
};
use crate::math::{DIM, Vector, pose, to_xyz};
use serde::{Deserialize, Serialize};

/// A grain's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GrainState {
    /// Stable id.
    pub id: u32,
    /// Centre (m).
    pub position: [f64; 3],
    /// Velocity (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s; about z in 2D).
    pub angular_velocity: [f64; 3],
    /// Radius (m).
    pub radius: f64,
    /// Where it was at the start of the experiment (m).
    pub origin: [f64; 3],
    /// Whether it is wet.
    pub wet: bool,
}

/// A wall, as lines to draw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallState {
    /// Stable id.
    pub id: u32,
    /// Velocity (m/s).
    pub velocity: [f64; 3],
    /// Line segments that draw it (m).
    pub outline: Vec<[[f64; 3]; 2]>,
}

/// A contact of the last step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactState {
    /// Id of the first body (the wall, for a grain–wall contact).
    pub i: u32,
    /// Id of the second body.
    pub j: u32,
    /// Whether `i` is a wall.
    pub wall: bool,
    /// Contact point (m).
    pub point: [f64; 3],
    /// Unit normal from `i` to `j`.
    pub normal: [f64; 3],
    /// Normal force over the step (N): the normal impulse over `dt`.
    pub normal_force: f64,
}

/// The state of a simulation at one time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Number of dimensions.
    pub dim: usize,
    /// Simulated time (s).
    pub time: f64,
    /// Steps done.
    pub step: u64,
    /// The grains, by id.
    pub grains: Vec<GrainState>,
    /// The walls, by id.
    pub walls: Vec<WallState>,
    /// The contacts of the last step that carry a force.
    pub contacts: Vec<ContactState>,
    /// The capillary bridges, as pairs of body ids.
    pub bridges: Vec<[u32; 2]>,
}

/// How far the outline of an unbounded wall (a plane) reaches from its origin (m).
const WALL_REACH: f64 = 0.5;

impl Snapshot {
    /// The state of `app` now.
    pub fn capture(app: &App) -> Snapshot {
        let world = &app.world;
        let res = &app.resources;
        let mut grains: Vec<GrainState> = world
            .query::<(
                &BodyId,
                &Grain,
                &Position,
                &Velocity,
                &AngularVelocity,
                Option<&Origin>,
                Option<&Wet>,
            )>()
            .iter()
            .map(|(id, g, x, v, w, origin, wet)| GrainState {
                id: id.0,
                position: to_xyz(x.0),
                velocity: to_xyz(v.0),
                angular_velocity: angular_xyz(w.0),
                radius: g.radius,
                origin: to_xyz(origin.map_or(x.0, |o| o.0)),
                wet: wet.is_some(),
            })
            .collect();
        grains.sort_by_key(|g| g.id);
        let mut walls: Vec<WallState> = world
            .query::<(&BodyId, &Wall, &Position, &Orientation, &Velocity)>()
            .iter()
            .map(|(id, wall, x, q, v)| WallState {
                id: id.0,
                velocity: to_xyz(v.0),
                outline: wall
                    .shape
                    .outline(&pose(x.0, q.0), WALL_REACH)
                    .into_iter()
                    .map(|[a, b]| [to_xyz(a), to_xyz(b)])
                    .collect(),
            })
            .collect();
        walls.sort_by_key(|w| w.id);
        let bodies = &res.bodies;
        let contacts = res
            .contacts
            .iter()
            .filter(|c| c.impulse.r_n > 0.0)
            .map(|c| {
                let j = c.j as usize;
                let point: Vector = bodies.x[j] + c.a_j;
                ContactState {
                    i: bodies.id[c.i as usize],
                    j: bodies.id[j],
                    wall: c.i as usize >= bodies.grains,
                    point: to_xyz(point),
                    normal: to_xyz(c.n),
                    normal_force: c.impulse.r_n / res.params.dt,
                }
            })
            .collect();
        let mut bridges: Vec<[u32; 2]> = world
            .query::<&Bridge>()
            .iter()
            .map(|b| [b.ids[0].0, b.ids[1].0])
            .collect();
        bridges.sort_unstable();
        Snapshot {
            dim: DIM,
            time: res.clock.time,
            step: res.clock.step,
            grains,
            walls,
            contacts,
            bridges,
        }
    }
}

#[cfg(feature = "dim2")]
fn angular_xyz(w: crate::AngVector) -> [f64; 3] {
    [0.0, 0.0, w]
}
#[cfg(feature = "dim3")]
fn angular_xyz(w: crate::AngVector) -> [f64; 3] {
    w.to_array()
}
