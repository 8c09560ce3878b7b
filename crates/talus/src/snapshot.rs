//! Capturing a [`Snapshot`]: the state of a simulation as plain data, free of the dimension;
//! and measuring one again ([`MeasureInput`]).

use std::collections::HashMap;

use crate::app::App;
use crate::components::{Bridge, GrainQuery, WallQuery};
use crate::math::{DIM, Vector, pose, to_xyz};
use crate::measure::{ContactSample, WALL};
use crate::measure::{MeasureInput, MeasuredGrain};
pub use talus_snapshot::{ContactState, GrainState, Snapshot, WallState};

/// How far the outline of an unbounded wall (a plane) reaches from its origin (m).
const WALL_REACH: f64 = 0.5;

/// The state of `app` now.
pub fn capture(app: &App) -> Snapshot {
    let world = &app.world;
    let res = &app.resources;
    let mut grains: Vec<GrainState> = world
        .query::<GrainQuery>()
        .iter()
        .map(|g| GrainState {
            id: g.id.0,
            position: to_xyz(g.position.0),
            velocity: to_xyz(g.velocity.0),
            angular_velocity: angular_xyz(g.angular_velocity.0),
            radius: g.grain.radius,
            mass: g.grain.mass,
            origin: to_xyz(g.origin.0),
            wet: g.wet.is_some(),
            fixed: g.fixed.is_some(),
        })
        .collect();
    grains.sort_by_key(|g| g.id);
    let mut walls: Vec<WallState> = world
        .query::<WallQuery>()
        .iter()
        .map(|w| WallState {
            id: w.id.0,
            velocity: to_xyz(w.velocity.0),
            outline: (w.wall.shape)
                .outline(&pose(w.position.0, w.orientation.0), WALL_REACH)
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

impl MeasureInput {
    /// The inputs of `snapshot` (of this build's dimension) under a gravity of magnitude
    /// `gravity` (m/s^2).
    pub fn new(snapshot: &Snapshot, gravity: f64) -> MeasureInput {
        let vector = |p: &[f64; 3]| Vector::from_slice(&p[..DIM]);
        let grains = &snapshot.grains;
        let index: HashMap<u32, u32> = (0..).zip(grains).map(|(k, g)| (g.id, k)).collect();
        let contacts = snapshot.contacts.iter().filter_map(|c| {
            // A grain–wall contact has the wall first; the measurements want it second.
            let (i, j) = if c.wall {
                (*index.get(&c.j)?, WALL)
            } else {
                (*index.get(&c.i)?, *index.get(&c.j)?)
            };
            Some(ContactSample {
                i,
                j,
                normal: vector(&c.normal),
                normal_force: c.normal_force,
            })
        });
        let bridges = snapshot
            .bridges
            .iter()
            .filter_map(|[i, j]| Some([*index.get(i)?, *index.get(j)?]));
        let grains = grains.iter().map(|g| MeasuredGrain {
            position: vector(&g.position),
            radius: g.radius,
            mass: g.mass,
            fixed: g.fixed,
        });
        MeasureInput::of(grains, contacts, bridges, gravity)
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
