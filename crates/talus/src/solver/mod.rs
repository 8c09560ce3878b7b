//! The hot kernels of the contact solver, on dense arrays indexed by `u32`. Nothing here
//! knows about hecs: the systems extract these arrays from the world once a step and write
//! the result back once.

mod active_set;
mod bodies;
mod colour;
mod contact;
mod local;
mod nlgs;
mod step;

pub use active_set::PARALLEL_CONTACTS;
pub use bodies::{BodyVelocity, SolverBodies};
pub use contact::{Contact, ContactKey, Impulse, WarmStart, pair_key};
pub use nlgs::{Scheme, Settled, SolveReport, solve};
pub use step::{StepInput, StepReport, step};
