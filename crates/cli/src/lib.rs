//! The `talus` command line: runs scenarios and draws their frames, figures, plots and movie.
//!
//! `talus run` stores a snapshot of the state at every output interval and renders it as a
//! frame; `talus render` draws the frames again from the stored snapshots, in another colour
//! mode, size or view, without simulating again. Both end with the figures, the plots and the
//! movie ([`run_scenario`], [`render_run`]). `talus run` also writes VTK files for ParaView
//! ([`vtk`]) and keeps the scenario, from which `talus measure` measures the snapshots again
//! ([`measure::measure_run`]). `talus run --no-render` writes only the data
//! ([`run_data`]); `talus check` compares runs with their scenarios' `[expect]` tables
//! ([`check`]) and `talus sweep` runs a scenario over a grid of parameter values ([`sweep`]).
#![warn(missing_docs)]

mod args;
pub mod bench;
pub mod check;
mod commands;
pub mod converge;
pub mod engine;
pub mod figures;
pub mod frames;
pub mod measure;
mod movie;
mod run;
mod shared;
pub mod store;
pub mod sweep;
pub mod vtk;

pub use args::{RenderOptions, RunOptions};
pub use commands::{exit_code, main};
pub use run::{Outputs, Start, render_run, run_data, run_scenario, run_scenario_with};
