//! The systems, one file each, in the order the standard schedule runs them:
//! `wall_lift -> lost_grains -> gather -> broad_phase -> capillary -> nscd_solve -> measure`.

mod broad_phase;
mod capillary;
mod gather;
mod lost_grains;
mod measure;
mod nscd_solve;
mod wall_lift;

pub use broad_phase::broad_phase;
pub use capillary::capillary;
pub use gather::gather;
pub use lost_grains::lost_grains;
pub use measure::{measure, observables};
pub use nscd_solve::nscd_solve;

pub use wall_lift::wall_lift;
