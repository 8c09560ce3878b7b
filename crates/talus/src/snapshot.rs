//! Capturing a [`Snapshot`]: the state of a simulation as plain data, free of the dimension;
//! and measuring one again ([`MeasureInput`]).

use std::collections::HashMap;

use crate::app::App;
use crate::components::{
    AngularVelocity, BodyId, Bridge, Grain, Orientation, Origin, Position, Velocity, Wall, Wet,
};
use crate::math::{DIM, Vector, pose, to_xyz};
use crate::measure::{
    ContactSample, MeasureParams, Observables, WALL, bridge_sample, force_threshold, observe,
};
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
            mass: g.mass,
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

/// The inputs of [`observe`] rebuilt from a snapshot: the same as the engine's measurement
/// took at the step the snapshot was captured, so that measuring them again gives its values.
/// Grains are named by their index in the snapshot (its grains are sorted by id, as the
/// engine's are).
#[derive(Clone, Debug, PartialEq)]
pub struct MeasureInput {
    /// Grain centres (m).
    pub positions: Vec<Vector>,
    /// Grain radii (m).
    pub radii: Vec<f64>,
    /// The force-carrying contacts, grain–wall ones with the wall second.
    pub contacts: Vec<ContactSample>,
    /// The grain–grain bridges.
    pub bridges: Vec<(u32, u32, Vector)>,
    /// The force (N) above which a contact carries force.
    pub threshold: f64,
    /// The largest grain diameter (m).
    pub d_max: f64,
}

impl MeasureInput {
    /// The inputs of `snapshot` (of this build's dimension) under a gravity of magnitude
    /// `gravity` (m/s^2).
    pub fn new(snapshot: &Snapshot, gravity: f64) -> MeasureInput {
        let vector = |p: &[f64; 3]| Vector::from_slice(&p[..DIM]);
        let grains = &snapshot.grains;
        let positions: Vec<Vector> = grains.iter().map(|g| vector(&g.position)).collect();
        let radii: Vec<f64> = grains.iter().map(|g| g.radius).collect();
        let index: HashMap<u32, u32> = (0..).zip(grains).map(|(k, g)| (g.id, k)).collect();
        let contacts = snapshot
            .contacts
            .iter()
            .filter_map(|c| {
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
            })
            .collect();
        let bridges = snapshot
            .bridges
            .iter()
            .filter_map(|[i, j]| Some(bridge_sample(&positions, *index.get(i)?, *index.get(j)?)))
            .collect();
        MeasureInput {
            threshold: force_threshold(grains.iter().map(|g| g.mass), gravity),
            d_max: 2.0 * radii.iter().copied().fold(0.0, f64::max),
            positions,
            radii,
            contacts,
            bridges,
        }
    }

    /// Every measurement of these inputs.
    pub fn observe(&self, params: &MeasureParams) -> Observables {
        observe(
            &self.positions,
            &self.radii,
            &self.contacts,
            &self.bridges,
            self.threshold,
            self.d_max,
            params,
        )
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
