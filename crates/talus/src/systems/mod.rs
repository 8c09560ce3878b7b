//! The systems, one file each, each with what it reads and writes of the step's data
//! (`schedule.rs` checks the order against it), in the order the standard schedule runs them:
//! `wall_lift -> lost_grains -> gather -> broad_phase -> capillary -> nscd_solve -> measure`.

mod broad_phase;
mod capillary;
mod gather;
mod lost_grains;
mod measure;
mod nscd_solve;
mod wall_lift;

pub use broad_phase::{BROAD_PHASE, broad_phase};
pub use capillary::{CAPILLARY, capillary};
pub use gather::{GATHER, gather};
pub use lost_grains::{LOST_GRAINS, lost_grains};
pub use measure::{MEASURE, measure, observables};
pub use nscd_solve::{NSCD_SOLVE, nscd_solve};
pub use wall_lift::{WALL_LIFT, wall_lift};

use crate::resources::Resources;
use crate::schedule::Access;
use hecs::World;

/// A system of the standard schedule: its name, what it reads and writes, and its function.
pub type Standard = (&'static str, Access, fn(&mut World, &mut Resources));

/// The standard systems, in order.
pub const STANDARD: [Standard; 7] = [
    ("wall_lift", WALL_LIFT, wall_lift),
    ("lost_grains", LOST_GRAINS, lost_grains),
    ("gather", GATHER, gather),
    ("broad_phase", BROAD_PHASE, broad_phase),
    ("capillary", CAPILLARY, capillary),
    ("nscd_solve", NSCD_SOLVE, nscd_solve),
    ("measure", MEASURE, measure),
];
