//! `capillary`: the life cycle of the capillary bridges and their cohesive impulses
//! (`model.md` section 5).

use super::broad_phase::gap;
use crate::components::{BodyId, Bridge, Grain, Wet};
use crate::resources::Resources;
use crate::schedule::{Access, Data};
use crate::solver::{ContactKey, SolverBodies, pair_key};
use hecs::{Entity, World};

/// What [`capillary`] reads and writes: the bridges of the step and their cohesion, from the bodies' gaps and the last solve's impulses.
pub const CAPILLARY: Access = Access {
    reads: &[Data::Clock, Data::Bodies, Data::Candidates, Data::Contacts],
    writes: &[Data::Bridges],
};

/// Breaks the bridges whose gap exceeds their rupture distance, forms a bridge between every
/// pair of wet bodies that touch, and fills `res.cohesion` with `r_c = f_c(g^n) dt` for each
/// bridge of the step, `g^n` being the gap at the start of the step.
///
/// A pair touches when `g^n <= 0` or when its contact carried a compressive impulse in the
/// previous step: a Moreau–Jean contact that closes ends its step at a gap of the order of
/// round-off, which may be positive. Bridges are spawned and despawned through
/// `res.commands`, new ones in the order of their pair keys.
pub fn capillary(world: &mut World, res: &mut Resources) {
    let Resources {
        params,
        clock,
        bodies,
        candidates,
        warm_start,
        cohesion,
        stats,
        commands,
        ..
    } = res;
    let (law, dt) = (&params.capillary, params.dt);
    let radii = |i: usize, j: usize| mirrored_radii(bodies, i, j);
    cohesion.clear();

    let mut grain_pairs = 0;
    for (entity, bridge) in world.query::<(Entity, &Bridge)>().iter() {
        let ends = bridge.ids.map(|id| index_of(bodies, id));
        let (Some(i), Some(j)) = (ends[0], ends[1]) else {
            commands.despawn(entity);
            continue;
        };
        match gap(bodies, i, j) {
            Some(g) if g <= bridge.d_rupture => {
                let (r_i, r_j) = radii(i, j);
                cohesion.insert(bridge.key(), law.force(r_i, r_j, bridge.volume, g) * dt);
                grain_pairs += usize::from(i.max(j) < bodies.grains);
            }
            _ => commands.despawn(entity),
        }
    }
    let kept = cohesion.len();

    let wet = wet_bodies(world, bodies, law.wall_bridges);
    let mut touching: Vec<(u64, usize, usize)> = candidates
        .iter()
        .map(|&[i, j, feature]| (i as usize, j as usize, feature))
        .filter(|&(i, j, _)| wet[i].is_some() && wet[j].is_some())
        .map(|(i, j, feature)| (pair_key(bodies.id[i], bodies.id[j]), i, j, feature))
        .filter(|&(pair, i, j, feature)| {
            !cohesion.contains_key(&pair)
                && (gap(bodies, i, j).is_some_and(|g| g <= 0.0)
                    || (warm_start.get(&ContactKey { pair, feature })).is_some_and(|r| r.r_n > 0.0))
        })
        .map(|(pair, i, j, _)| (pair, i, j))
        .collect();
    // one bridge a pair, however many parts of a wall the grain touches
    touching.sort_unstable_by_key(|t| t.0);
    touching.dedup_by_key(|t| t.0);
    let bonds = kept + touching.len();
    let wet_mass = if touching.is_empty() {
        0.0
    } else {
        wet[..bodies.grains].iter().flatten().sum()
    };
    let volume = law.bond_volume(wet_mass, bonds);
    for (key, i, j) in touching {
        let (a, b) = if bodies.id[i] < bodies.id[j] {
            (i, j)
        } else {
            (j, i)
        };
        commands.spawn((Bridge {
            a: bodies.entity[a],
            b: bodies.entity[b],
            ids: [BodyId(bodies.id[a]), BodyId(bodies.id[b])],
            volume,
            d_rupture: law.rupture_distance(volume),
            formed_at: clock.time,
        },));
        let (r_i, r_j) = radii(i, j);
        cohesion.insert(key, -law.max_force(r_i, r_j) * dt);
        grain_pairs += usize::from(i.max(j) < bodies.grains);
    }

    stats.bridges = bonds;
    stats.bridges_per_grain = if bodies.grains == 0 {
        0.0
    } else {
        2.0 * grain_pairs as f64 / bodies.grains as f64
    };
}

/// The index of the body with `id` in the dense arrays (grains and walls are each sorted by
/// id), or `None` if it is gone.
fn index_of(bodies: &SolverBodies, id: BodyId) -> Option<usize> {
    let (grains, walls) = bodies.id.split_at(bodies.grains);
    grains
        .binary_search(&id.0)
        .ok()
        .or_else(|| walls.binary_search(&id.0).ok().map(|k| bodies.grains + k))
}

/// The radii the law uses for bodies `i` and `j`: a wall takes the grain's radius (its
/// mirror image across the wall).
fn mirrored_radii(bodies: &SolverBodies, i: usize, j: usize) -> (f64, f64) {
    let r = |k: usize| bodies.radius[k];
    match (i < bodies.grains, j < bodies.grains) {
        (true, true) => (r(i), r(j)),
        (false, _) => (r(j), r(j)),
        (true, false) => (r(i), r(i)),
    }
}

/// For every body, its mass (kg) if it can hold a bridge: the wet grains, and the walls (with
/// a mass of 0) when grain–wall bridges are on.
fn wet_bodies(world: &World, bodies: &SolverBodies, wall_bridges: bool) -> Vec<Option<f64>> {
    let mut wet = vec![None; bodies.grains];
    wet.resize(bodies.len(), wall_bridges.then_some(0.0));
    for (id, grain) in world.query::<(&BodyId, &Grain)>().with::<&Wet>().iter() {
        if let Some(k) = index_of(bodies, *id) {
            wet[k] = Some(grain.mass);
        }
    }
    wet
}
