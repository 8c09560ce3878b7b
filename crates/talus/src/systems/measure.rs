//! `measure`: the observables of every step.

use crate::components::{AngularVelocity, Grain, Velocity};
use crate::math::ang_norm2;
use crate::resources::Resources;
use hecs::World;

/// Records the grains' kinetic energy (translation and rotation) in the step statistics.
pub fn measure(world: &mut World, res: &mut Resources) {
    let Resources { stats, .. } = res;
    stats.kinetic_energy = world
        .query::<(&Grain, &Velocity, &AngularVelocity)>()
        .iter()
        .map(|(g, v, w)| 0.5 * (g.mass * v.0.length_squared() + g.inertia * ang_norm2(w.0)))
        .sum();
}
