//! Capturing a [`Snapshot`]: the state of a simulation as plain data, free of the dimension.

use crate::app::App;
use crate::components::{
    AngularVelocity, BodyId, Bridge, Grain, Orientation, Origin, Position, Velocity, Wall, Wet,
};
use crate::math::{DIM, Vector, pose, to_xyz};
pub use talus_snapshot::{ContactState, GrainState, Snapshot, WallState};

/// How far the outline of an unbounded wall (a plane) reaches from its origin (m).
const WALL_REACH: f64 = 0.5;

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

#[cfg(feature = "dim2")]
fn angular_xyz(w: crate::AngVector) -> [f64; 3] {
    [0.0, 0.0, w]
}
#[cfg(feature = "dim3")]
fn angular_xyz(w: crate::AngVector) -> [f64; 3] {
    w.to_array()
}
