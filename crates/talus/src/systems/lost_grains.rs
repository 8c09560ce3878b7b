//! `lost_grains`: grains that leave the domain (off the edge of the floor) are removed and
//! counted, never lost silently.

use crate::components::{Grain, Position};
use crate::resources::Resources;
use crate::schedule::{Access, Data};
use hecs::{Entity, World};

/// What [`lost_grains`] reads and writes: the grains outside the domain, despawned.
pub const LOST_GRAINS: Access = Access {
    reads: &[Data::Grains],
    writes: &[Data::Grains],
};

/// Despawns the grains whose centre is outside `params.domain`, counting them in
/// `res.grains_lost`. Does nothing without a domain.
pub fn lost_grains(world: &mut World, res: &mut Resources) {
    let Resources {
        params,
        commands,
        grains_lost,
        ..
    } = res;
    let Some(domain) = params.domain else {
        return;
    };
    for (entity, _, x) in world.query::<(Entity, &Grain, &Position)>().iter() {
        if !domain.contains(x.0) {
            commands.despawn(entity);
            *grains_lost += 1;
        }
    }
}
