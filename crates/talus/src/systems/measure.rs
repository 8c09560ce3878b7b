//! `measure`: the observables of the pile (`model.md` section 7).

use crate::components::{AngularVelocity, Bridge, Grain, Position, Velocity};
use crate::math::{Vector, ang_norm2};
use crate::measure::{ContactSample, Observables, WALL, observe};
use crate::resources::Resources;
use hecs::World;

/// A contact carries force above this fraction of the lightest grain's weight.
const FORCE_THRESHOLD: f64 = 1e-3;

/// Records the grains' kinetic energy (translation and rotation) every step, and every
/// `params.measure.interval` the whole set of [`Observables`] (angles, geometry, packing,
/// coordination, fabric, forces) from the positions at the end of the step and the contacts
/// of its solve (not while the deposit settles).
pub fn measure(world: &mut World, res: &mut Resources) {
    res.stats.kinetic_energy = world
        .query::<(&Grain, &Velocity, &AngularVelocity)>()
        .iter()
        .map(|(g, v, w)| 0.5 * (g.mass * v.0.length_squared() + g.inertia * ang_norm2(w.0)))
        .sum();
    let every = (res.params.measure.interval / res.params.dt)
        .round()
        .max(1.0) as u64;
    if res.clock.step.is_multiple_of(every) && !res.settling {
        res.observables = observables(world, res);
    }
}

/// The observables of the grains gathered by this step's broad phase.
pub fn observables(world: &World, res: &Resources) -> Observables {
    let bodies = &res.bodies;
    let grains = bodies.grains;
    let positions: Vec<Vector> = bodies.entity[..grains]
        .iter()
        .map(|&e| world.get::<&Position>(e).map_or(Vector::NAN, |x| x.0))
        .collect();
    let radii = &bodies.radius[..grains];
    let contacts: Vec<ContactSample> = res
        .contacts
        .iter()
        .map(|c| {
            let (i, j) = if (c.i as usize) < grains {
                (c.i, c.j)
            } else {
                (c.j, WALL)
            };
            ContactSample {
                i,
                j,
                normal: c.n,
                normal_force: c.impulse.r_n / res.params.dt,
            }
        })
        .collect();
    let index = |id: u32| {
        bodies.id[..grains]
            .binary_search(&id)
            .ok()
            .map(|k| k as u32)
    };
    let bridges: Vec<(u32, u32, Vector)> = world
        .query::<&Bridge>()
        .iter()
        .filter_map(|b| {
            let (i, j) = (index(b.ids[0].0)?, index(b.ids[1].0)?);
            let normal = (positions[j as usize] - positions[i as usize]).normalize_or_zero();
            Some((i, j, normal))
        })
        .collect();
    let lightest = bodies.inv_mass[..grains]
        .iter()
        .fold(f64::INFINITY, |m, &im| m.min(1.0 / im));
    let threshold = FORCE_THRESHOLD * lightest * res.params.gravity.length();
    observe(
        &positions,
        radii,
        &contacts,
        &bridges,
        threshold,
        2.0 * bodies.max_radius(),
        &res.params.measure,
    )
}
