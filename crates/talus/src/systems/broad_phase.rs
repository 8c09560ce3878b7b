//! `broad_phase`: lists the candidate contacts of the bodies `gather` copied.

use crate::components::Bridge;
use crate::resources::Resources;
use crate::schedule::{Access, Data};
use crate::solver::{SolverBodies, pair_key};
use hecs::World;
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// What [`broad_phase`] reads and writes: the candidates from the bodies, bridged pairs to their rupture distance.
pub const BROAD_PHASE: Access = Access {
    reads: &[Data::Bodies, Data::Bridges],
    writes: &[Data::Candidates],
};

/// Lists in `res.candidates` every grain–grain pair and grain–wall feature whose gap is within the
/// alert distance (the detection margin plus what the pair can close within the step) or, for
/// a bridged pair, within the bridge's rupture distance: the solve applies the bridge's
/// attraction through the pair's contact. A wall is tested only against the grains of the
/// grid's cells that its bounding box meets.
pub fn broad_phase(world: &mut World, res: &mut Resources) {
    let Resources {
        params,
        bodies,
        grid,
        candidates,
        ..
    } = res;
    let dt = params.dt;
    let reach = 2.0 * (bodies.max_speed() * dt + params.gravity.length() * dt * dt);
    let alert = params.solver.alert_distance + reach;
    let rupture: FxHashMap<u64, f64> = world
        .query::<&Bridge>()
        .iter()
        .map(|b| (b.key(), b.d_rupture))
        .collect();
    let search = rupture.values().copied().fold(alert, f64::max);
    let keep = |i: usize, j: usize, gap: f64| {
        gap <= alert
            || rupture
                .get(&pair_key(bodies.id[i], bodies.id[j]))
                .is_some_and(|&d| gap <= d)
    };
    let positions = &bodies.x[..bodies.grains];
    let r_max = bodies.max_radius();
    grid.build(positions, 2.0 * r_max + search);
    let pairs = grid.pairs(positions, |i, j| {
        let (iu, ju) = (i as usize, j as usize);
        gap(bodies, iu, ju).is_some_and(|g| keep(iu, ju, g))
    });
    *candidates = pairs.into_iter().map(|[i, j]| [i, j, 0]).collect();
    for wall in bodies.grains..bodies.len() {
        let (shape, pose) = &bodies.walls[wall - bodies.grains];
        let near = shape
            .bounds(pose)
            .and_then(|(lo, hi)| grid.near(lo - (r_max + search), hi + (r_max + search)));
        let near = near.unwrap_or_else(|| (0..bodies.grains as u32).collect());
        candidates.par_extend(near.into_par_iter().flat_map_iter(|j| {
            let ju = j as usize;
            let bridged = rupture.get(&pair_key(bodies.id[wall], bodies.id[ju]));
            let reach = bridged.map_or(alert, |&d| d.max(alert));
            let found = shape.contacts(pose, bodies.x[ju], bodies.radius[ju], reach);
            found
                .into_iter()
                .map(move |(feature, _)| [wall as u32, j, feature])
        }));
    }
}

/// The gap (m) between bodies `i` and `j` at the start of the step: between the surfaces of
/// two grains, or between a wall (either index) and a grain; `None` where the grain is
/// beyond the wall's extent.
pub(crate) fn gap(bodies: &SolverBodies, i: usize, j: usize) -> Option<f64> {
    let (wall, grain) = match (i < bodies.grains, j < bodies.grains) {
        (true, true) => {
            let d = bodies.x[i].distance(bodies.x[j]);
            return Some(d - bodies.radius[i] - bodies.radius[j]);
        }
        (false, _) => (i, j),
        (true, false) => (j, i),
    };
    let (shape, pose) = &bodies.walls[wall - bodies.grains];
    shape
        .contact(pose, bodies.x[grain], bodies.radius[grain])
        .map(|c| c.gap)
}
