//! The inputs of the measurements, from the world or from a snapshot: the grains of the pile
//! (fixed grains left out as part of the scene), their contacts and bridges.

use super::{
    ContactSample, MeasureParams, Observables, WALL, bridge_sample, force_threshold, observe,
};
use crate::math::Vector;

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

/// The inputs of [`observe`]: the engine's measurement takes them from the world at the end
/// of a step, and a snapshot gives them again ([`MeasureInput::new`], in `snapshot`), so that
/// measuring it again gives the run's values. Grains are named by their index (sorted by id).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{UP, Vector};
    use crate::measure::{ContactSample, WALL, force_threshold};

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
