//! `measure`: the observables of the pile (`model.md` section 7).

use crate::components::{AngularVelocity, Bridge, Fixed, Grain, Position, Velocity};
use crate::math::{Vector, ang_norm2};
use crate::measure::{ContactSample, MeasureInput, MeasuredGrain, Observables, WALL};
use crate::resources::Resources;
use crate::schedule::{Access, Data};
use hecs::World;

/// What [`measure`] reads and writes: the observables of the step's end.
pub const MEASURE: Access = Access {
    reads: &[
        Data::Clock,
        Data::Grains,
        Data::Bodies,
        Data::Contacts,
        Data::Bridges,
    ],
    writes: &[Data::Observables],
};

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
    // The clock counts this step once it is done: measure the state it ends at, the state of
    // the output row and snapshot taken at that count.
    if (res.clock.step + 1).is_multiple_of(every) && !res.settling {
        res.observables = observables(world, res);
    }
}

/// The observables of the grains `gather` copied this step, the fixed ones left out
/// as part of the scene.
pub fn observables(world: &World, res: &Resources) -> Observables {
    let bodies = &res.bodies;
    let grains = bodies.grains;
    let measured = bodies.entity[..grains]
        .iter()
        .zip(&bodies.radius)
        .map(|(&e, &radius)| {
            MeasuredGrain {
                position: world.get::<&Position>(e).map_or(Vector::NAN, |x| x.0),
                radius,
                // the grains' own masses, as a snapshot stores them, so that its measurement is
                // the same (the solver's arrays hold a fixed grain's mass as infinite)
                mass: world.get::<&Grain>(e).map_or(f64::NAN, |g| g.mass),
                fixed: world.satisfies::<&Fixed>(e),
            }
        });
    let contacts = res.contacts.iter().map(|c| {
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
    });
    let index = |id: u32| {
        bodies.id[..grains]
            .binary_search(&id)
            .ok()
            .map(|k| k as u32)
    };
    let mut bridges: Vec<[u32; 2]> = world
        .query::<&Bridge>()
        .iter()
        .filter_map(|b| Some([index(b.ids[0].0)?, index(b.ids[1].0)?]))
        .collect();
    // in id order, as a snapshot lists them: sums over bridges must not depend on the order
    // in which the world happens to hold them (a resumed run holds them in another)
    bridges.sort_unstable();
    let gravity = res.params.gravity.length();
    MeasureInput::of(measured, contacts, bridges, gravity).observe(&res.params.measure)
}
