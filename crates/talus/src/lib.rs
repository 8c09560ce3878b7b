#![cfg_attr(feature = "dim2", doc = include_str!("../../../README.md"))]
//! # talus
//!
//! A simulator of dry and wet granular materials by Non-Smooth Contact Dynamics
//! (Moreau–Jean time stepping, nonlinear Gauss–Seidel on hard Signorini–Coulomb contacts),
//! for 2D discs (`talus2d`) and 3D spheres (`talus3d`) from one source tree.
//!
//! Priorities, in order: correct physics, measured against exact and published values;
//! reproducible runs (the same scenario and seed give bit-identical results); readable code;
//! speed.
//!
//! The simulation is an ECS application on `hecs`: grains and walls are entities, and each
//! step runs an ordered, editable list of named systems
//! (`wall_lift -> lost_grains -> gather -> broad_phase -> capillary -> nscd_solve -> measure`), see [`Schedule`].
#![warn(missing_docs)]

#[cfg(all(feature = "dim2", feature = "dim3"))]
compile_error!("talus is built for one dimension at a time: use talus2d or talus3d");
#[cfg(not(any(feature = "dim2", feature = "dim3")))]
compile_error!("build talus through talus2d (feature dim2) or talus3d (feature dim3)");

mod app;
pub mod capillary;
pub mod checkpoint;
pub mod components;
pub mod files;
pub mod geometry;
pub mod invalid;
mod materials;
pub mod math;
pub mod measure;
pub mod output;
mod params;
mod resources;
pub mod scenario;
pub mod scenes;
mod schedule;
pub mod snapshot;
pub mod solver;
pub mod systems;

pub use app::{App, GrainSpec, SettleError, Settled};
pub use capillary::{BridgeVolume, CapillaryParams};
pub use components::*;
pub use geometry::WallShape;
pub use hecs;
pub use invalid::Invalid;
pub use materials::{MaterialId, MaterialTable};
pub use math::{AngVector, DIM, Rotation, Vector};
pub use params::{Acceleration, Domain, MassModel, Params, SettleParams, SolverParams};
pub use resources::{Clock, Profile, Resources, StepStats};
pub use schedule::{Access, Data, Schedule, ScheduleError, SystemFn};
