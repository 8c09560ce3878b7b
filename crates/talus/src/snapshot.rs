//! Capturing a [`Snapshot`]: the state of a simulation as plain data, free of the dimension;
//! and measuring one again ([`MeasureInput`]).

use std::collections::HashMap;

use crate::app::App;
use crate::components::{Bridge, GrainQuery, WallQuery};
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

/// A grain as [`MeasureInput::of`] takes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredGrain {
    /// Centre (m).
    pub position: Vector,
    /// Radius (m).
    pub radius: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Whether it is fixed (or kinematic).
    pub fixed: bool,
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

    /// The inputs of `grains` (in index order), of their contacts (the wall second) and bridges
    /// (pairs of indices) under a gravity of magnitude `gravity` (m/s^2). The fixed grains are
    /// left out, part of the scene as a wall is (a rough floor, a glued layer): a contact with
    /// one is a contact with a wall, and their bridges are dropped.
    pub fn of(
        grains: impl IntoIterator<Item = MeasuredGrain>,
        contacts: impl IntoIterator<Item = ContactSample>,
        bridges: impl IntoIterator<Item = [u32; 2]>,
        gravity: f64,
    ) -> MeasureInput {
        let (mut positions, mut radii, mut masses, mut index) = (vec![], vec![], vec![], vec![]);
        for g in grains {
            index.push(if g.fixed {
                WALL
            } else {
                positions.len() as u32
            });
            if !g.fixed {
                positions.push(g.position);
                radii.push(g.radius);
                masses.push(g.mass);
            }
        }
        let moved = |k: u32| if k == WALL { WALL } else { index[k as usize] };
        let contacts = contacts
            .into_iter()
            .filter_map(|c| match (moved(c.i), moved(c.j)) {
                (WALL, WALL) => None,
                (WALL, j) | (j, WALL) => Some(ContactSample { i: j, j: WALL, ..c }),
                (i, j) => Some(ContactSample { i, j, ..c }),
            })
            .collect();
        let bridges = bridges
            .into_iter()
            .filter_map(|[i, j]| match (moved(i), moved(j)) {
                (WALL, _) | (_, WALL) => None,
                (i, j) => Some(bridge_sample(&positions, i, j)),
            })
            .collect();
        MeasureInput {
            threshold: force_threshold(masses, gravity),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::UP;

    #[test]
    fn fixed_grains_are_measured_as_walls() {
        let grain = |x: f64, fixed: bool| MeasuredGrain {
            position: x * Vector::X + UP,
            radius: 0.5,
            mass: if fixed { 10.0 } else { 1.0 },
            fixed,
        };
        let contact = |i: u32, j: u32| ContactSample {
            i,
            j,
            normal: Vector::X,
            normal_force: 1.0,
        };
        // free 0, fixed 1, free 2, fixed 3: contacts 0-1, 1-2, 2-3 (both fixed: 1-3), 0-2, 2-wall
        let grains = [
            grain(0.0, false),
            grain(1.0, true),
            grain(2.0, false),
            grain(3.0, true),
        ];
        let contacts = [
            contact(0, 1),
            contact(1, 2),
            contact(1, 3),
            contact(0, 2),
            contact(2, WALL),
        ];
        let input = MeasureInput::of(grains, contacts, [[0, 1], [0, 2]], 10.0);
        assert_eq!(input.positions, [UP, 2.0 * Vector::X + UP]);
        let pairs: Vec<(u32, u32)> = input.contacts.iter().map(|c| (c.i, c.j)).collect();
        assert_eq!(pairs, [(0, WALL), (1, WALL), (0, 1), (1, WALL)]);
        assert_eq!(input.bridges.len(), 1);
        assert_eq!((input.bridges[0].0, input.bridges[0].1), (0, 1));
        // the threshold from the free grains' weights alone
        assert_eq!(input.threshold, force_threshold([1.0], 10.0));
    }
}
