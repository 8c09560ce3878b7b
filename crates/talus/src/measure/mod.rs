//! Measurements of a granular pile (model.md §7): pure functions on plain data.
//!
//! Inputs are grain centres `positions` (m), `radii` (m), contacts as [`ContactSample`]s and
//! capillary bridges as `(i, j, normal)`. Grains are named by their index in `positions`.
//! The pile axis is the vertical line through the origin (x = 0 in 2D, x = y = 0 in 3D).
//!
//! A contact is *force-carrying* when its normal force exceeds the caller's `threshold` (N).
//! The network measures (coordination, fabric, its rose, force statistics) use the force-carrying
//! grain–grain contacts; a wall contact counts only as a support in the rattler test, and the
//! pile itself (as in MigFlow) is made of grains with a force-carrying grain–grain contact.

#[cfg(feature = "dim2")]
#[path = "dim2.rs"]
mod dim;
#[cfg(feature = "dim3")]
#[path = "dim3.rs"]
mod dim;
mod fabric;
mod flank;
mod input;
mod network;
mod observables;
mod packing;
mod pile;
mod rose;
#[cfg(test)]
mod testkit;

pub use dim::Matrix;
pub use fabric::{Fabric, Fabrics, anisotropy_or_nan, fabric, fabrics};
pub use flank::{Flank, Flanks, flanks};
pub use input::{MeasureInput, MeasuredGrain};
pub use network::{Coordination, ForceStats, coordination, force_stats};
pub use observables::{MeasureParams, Observables, observe};
pub use packing::{bulk_packing_fraction, probe_packing_fraction};
pub use pile::{
    Angles, DEFAULT_SECTORS, PileGeometry, SectorAngle, Spread, pile_geometry, pile_grains,
    repose_angles,
};
pub use rose::{ORIENTATIONS, ROSE_BINS, Rose, RoseBin, drawn_at, orientation, rose};

use crate::math::{UP, Vector, height};

/// A contact carries force above this fraction of the lightest grain's weight.
const FORCE_FRACTION: f64 = 1e-3;

/// The normal force (N) above which a contact is force-carrying: a thousandth of the weight of
/// the lightest of the grains of `masses` (kg) under a gravity of magnitude `gravity` (m/s^2).
pub fn force_threshold(masses: impl IntoIterator<Item = f64>, gravity: f64) -> f64 {
    let lightest = masses.into_iter().fold(f64::INFINITY, f64::min);
    FORCE_FRACTION * lightest * gravity
}

/// The bridge between grains `i` and `j` as [`observe`] takes it, with the unit normal between
/// their centres in `positions`.
pub fn bridge_sample(positions: &[Vector], i: u32, j: u32) -> (u32, u32, Vector) {
    let normal = (positions[j as usize] - positions[i as usize]).normalize_or_zero();
    (i, j, normal)
}

/// The index that stands for a wall in [`ContactSample::j`] (and in a bridge's second grain).
pub const WALL: u32 = u32::MAX;

/// One contact as the measurements see it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSample {
    /// The first grain.
    pub i: u32,
    /// The second grain, or [`WALL`].
    pub j: u32,
    /// The unit contact normal (its sign does not matter here).
    pub normal: Vector,
    /// The normal force (N; an impulse divided by the time step).
    pub normal_force: f64,
}

impl ContactSample {
    /// Whether the contact is with a wall rather than a grain.
    pub fn is_wall(&self) -> bool {
        self.j == WALL
    }

    /// Whether it is a grain–grain contact whose normal force exceeds `threshold` (N).
    fn carries(&self, threshold: f64) -> bool {
        !self.is_wall() && self.normal_force > threshold
    }
}

/// The horizontal part of `x`: its offset from the pile axis (m).
fn horizontal(x: Vector) -> Vector {
    x - UP * height(x)
}
