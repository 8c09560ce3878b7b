//! The contact network: coordination numbers and contact-force statistics.

use super::ContactSample;
use crate::math::Vector;

/// Grains with fewer force-carrying contacts than this are rattlers: a frictional grain needs
/// two contacts to be held, and the mechanical coordination number leaves out the grains with
/// 0 or 1 contact (C. Thornton, Géotechnique 50 (2000) 43–53). The removal is repeated, since
/// taking a rattler out can leave a neighbour with a single contact.
const MIN_HELD_CONTACTS: usize = 2;

/// Contacts and bridges per grain over a set of grains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coordination {
    /// The number of grains in the set.
    pub grains: usize,
    /// `z = 2 N_c / N`: the force-carrying grain–grain contacts between grains of the set,
    /// each counted at both ends, per grain (dimensionless; wall contacts are not counted).
    pub z: f64,
    /// The number of rattlers in the set.
    pub rattlers: usize,
    /// `z` over the set without its rattlers and their contacts (dimensionless; `NaN` when
    /// every grain is a rattler).
    pub z_no_rattlers: f64,
    /// `2 N_b / N`: the grain–grain bridges between grains of the set per grain
    /// (dimensionless).
    pub bridges_per_grain: f64,
}

/// The coordination of the network restricted to `grains`.
///
/// A contact counts when its normal force exceeds `threshold` (N). Rattlers are removed one
/// by one while some grain has fewer than 2 force-carrying contacts; a wall contact holds a
/// grain there (a grain on the floor is not a rattler) but never counts in `z`. Bridges to a
/// wall are not counted either. `NaN` values for an empty set.
pub fn coordination(
    grains: &[u32],
    contacts: &[ContactSample],
    bridges: &[(u32, u32, Vector)],
    threshold: f64,
) -> Coordination {
    let size = grains.iter().map(|&i| i as usize + 1).max().unwrap_or(0);
    let mut member = vec![false; size];
    for &i in grains {
        member[i as usize] = true;
    }
    let inside = |i: u32| member.get(i as usize).copied().unwrap_or(false);

    let mut neighbours = vec![Vec::new(); size];
    let mut held = vec![0; size];
    for c in contacts
        .iter()
        .filter(|c| c.normal_force > threshold && inside(c.i))
    {
        if c.is_wall() {
            held[c.i as usize] += 1;
        } else if inside(c.j) {
            neighbours[c.i as usize].push(c.j);
            neighbours[c.j as usize].push(c.i);
            held[c.i as usize] += 1;
            held[c.j as usize] += 1;
        }
    }
    let ends: usize = grains.iter().map(|&i| neighbours[i as usize].len()).sum();

    let mut rattler = vec![false; size];
    let mut loose: Vec<u32> = grains
        .iter()
        .copied()
        .filter(|&i| held[i as usize] < MIN_HELD_CONTACTS)
        .collect();
    let mut removed_ends = 0;
    while let Some(i) = loose.pop() {
        if std::mem::replace(&mut rattler[i as usize], true) {
            continue;
        }
        for &j in &neighbours[i as usize] {
            if !rattler[j as usize] {
                removed_ends += 2;
                held[j as usize] -= 1;
                if held[j as usize] < MIN_HELD_CONTACTS {
                    loose.push(j);
                }
            }
        }
    }
    let rattlers = grains.iter().filter(|&&i| rattler[i as usize]).count();
    let n = grains.len() as f64;
    let bridge_ends = 2 * bridges
        .iter()
        .filter(|&&(i, j, _)| inside(i) && inside(j))
        .count();
    Coordination {
        grains: grains.len(),
        z: ends as f64 / n,
        rattlers,
        z_no_rattlers: (ends - removed_ends) as f64 / (grains.len() - rattlers) as f64,
        bridges_per_grain: bridge_ends as f64 / n,
    }
}

/// Statistics of the normal forces of the force-carrying grain–grain contacts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceStats {
    /// The number of contacts.
    pub count: usize,
    /// The mean normal force (N).
    pub mean: f64,
    /// The largest normal force (N).
    pub max: f64,
    /// The standard deviation of the normal forces over the contacts (N).
    pub std: f64,
    /// The fraction of strong contacts, those whose force exceeds the mean (dimensionless).
    pub strong_fraction: f64,
}

/// The statistics of the grain–grain contacts whose normal force exceeds `threshold` (N);
/// `None` when there is none.
pub fn force_stats(contacts: &[ContactSample], threshold: f64) -> Option<ForceStats> {
    let forces = || {
        contacts
            .iter()
            .filter(|c| c.carries(threshold))
            .map(|c| c.normal_force)
    };
    let count = forces().count();
    if count == 0 {
        return None;
    }
    let n = count as f64;
    let mean = forces().sum::<f64>() / n;
    Some(ForceStats {
        count,
        mean,
        max: forces().fold(f64::NEG_INFINITY, f64::max),
        std: (forces().map(|f| (f - mean).powi(2)).sum::<f64>() / n).sqrt(),
        strong_fraction: forces().filter(|&f| f > mean).count() as f64 / n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DIM;
    use crate::measure::WALL;
    use crate::measure::testkit::{contact, lattice, touching};

    const CELLS: usize = 4;

    fn block() -> (Vec<Vector>, Vec<ContactSample>) {
        let positions = lattice(Vector::ONE, &[Vector::ZERO], CELLS);
        let contacts = touching(&positions, 1.0);
        (positions, contacts)
    }

    /// z of a block of n^d grains: d (n - 1) n^(d-1) contacts, each counted twice.
    const BLOCK_Z: f64 = 2.0 * DIM as f64 * (CELLS - 1) as f64 / CELLS as f64;

    #[test]
    fn coordination_of_a_lattice_block() {
        let (positions, contacts) = block();
        assert_eq!(
            contacts.len(),
            DIM * (CELLS - 1) * CELLS.pow(DIM as u32 - 1)
        );
        let bridges: Vec<_> = contacts.iter().map(|c| (c.i, c.j, c.normal)).collect();
        let grains: Vec<u32> = (0..positions.len() as u32).collect();
        let z = coordination(&grains, &contacts, &bridges, 0.0);
        assert_eq!(z.grains, positions.len());
        assert_eq!((z.z, z.rattlers, z.z_no_rattlers), (BLOCK_Z, 0, BLOCK_Z));
        assert_eq!(z.bridges_per_grain, BLOCK_Z);
    }

    #[test]
    fn rattlers_are_peeled_off_one_by_one_and_walls_hold_grains() {
        let (mut positions, mut contacts) = block();
        let n = positions.len();
        // A chain of 3 grains hanging from grain 0, a grain held by grain 1 and a wall, and an
        // unloaded contact from the chain's end.
        positions.extend((1..=4).map(|k| -Vector::ONE * k as f64));
        let (a, b, c, held) = (n, n + 1, n + 2, n + 3);
        contacts.extend([
            contact(&positions, 0, a, 1.0),
            contact(&positions, a, b, 1.0),
            contact(&positions, b, c, 1.0),
            contact(&positions, held, 1, 1.0),
            contact(&positions, c, 2, 0.5),
        ]);
        contacts.push(ContactSample {
            j: WALL,
            ..contact(&positions, held, 0, 1.0)
        });
        let grains: Vec<u32> = (0..positions.len() as u32).collect();
        let z = coordination(&grains, &contacts, &[], 0.5);
        let block_ends = BLOCK_Z * n as f64;
        assert_eq!(z.z, (block_ends + 8.0) / (n + 4) as f64);
        assert_eq!(z.rattlers, 3);
        assert_eq!(z.z_no_rattlers, (block_ends + 2.0) / (n + 1) as f64);
        // Restricted to the block, the contacts leaving it do not count.
        let block: Vec<u32> = (0..n as u32).collect();
        assert_eq!(coordination(&block, &contacts, &[], 0.5).z, BLOCK_Z);
    }

    #[test]
    fn force_statistics() {
        let positions = lattice(Vector::ONE, &[Vector::ZERO], 3);
        let mut contacts: Vec<_> = [1.0, 2.0, 3.0, 6.0, 0.5]
            .iter()
            .enumerate()
            .map(|(k, &f)| contact(&positions, k, k + 1, f))
            .collect();
        contacts.push(ContactSample {
            j: WALL,
            ..contact(&positions, 0, 1, 100.0)
        });
        let s = force_stats(&contacts, 0.5).unwrap();
        assert_eq!(
            (s.count, s.mean, s.max, s.strong_fraction),
            (4, 3.0, 6.0, 0.25)
        );
        assert!((s.std - 3.5f64.sqrt()).abs() < 1e-15);
        assert_eq!(force_stats(&contacts, 10.0), None);
    }
}
