//! The state of a talus simulation as plain data, free of the dimension (vectors have three
//! coordinates, z = 0 in 2D): what the 2D and 3D engines hand to renderers, measurements and
//! files alike.
#![warn(missing_docs)]

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

/// The names of a run folder's files and folders, for every writer and reader of one (the
/// engine's run loop, the command line, the Python package).
pub mod run_folder {
    /// The scenario the run ran, as given.
    pub const SCENARIO: &str = "scenario.toml";
    /// The observables at every output interval.
    pub const SERIES: &str = "series.csv";
    /// The run's summary: its settings, its end and its final values.
    pub const SUMMARY: &str = "summary.json";
    /// The checkpoint, rewritten at every output interval (`talus run --resume`).
    pub const CHECKPOINT: &str = "checkpoint.bin";
    /// The folder of the snapshots.
    pub const SNAPSHOTS: &str = "snapshots";
    /// The folder of the VTK files.
    pub const VTK: &str = "vtk";
    /// The folder of the frames.
    pub const FRAMES: &str = "frames";
    /// The folder of the plots.
    pub const PLOTS: &str = "plots";
    /// The time-evolution figure.
    pub const EVOLUTION: &str = "figure-evolution.png";
    /// The final pile's figure.
    pub const FINAL: &str = "figure-final.png";
    /// The fabric figure: the rose of the contacts' orientations and of their mean force.
    pub const FABRIC: &str = "figure-fabric.png";
    /// The movie of the frames.
    pub const MOVIE: &str = "movie.mp4";
    /// `talus measure`'s table, a row per snapshot.
    pub const MEASURE_CSV: &str = "measure.csv";
    /// `talus measure`'s last row, as JSON.
    pub const MEASURE_JSON: &str = "measure.json";
}

/// Where a run stands, for a progress display.
#[derive(Clone, Copy, Debug)]
pub struct RunStatus {
    /// Simulated time (s).
    pub time: f64,
    /// Simulated time at the end (s).
    pub duration: f64,
    /// Steps done.
    pub steps: u64,
    /// Whether the deposit is settling before t = 0 (`time` is then the settling time).
    pub settling: bool,
    /// The number of the output interval this output ends (0 at the start, the last one at
    /// the end even where the duration is not a whole number of intervals), or `None` at one
    /// of the extra times asked of the run (and during the settling).
    pub interval: Option<u64>,
    /// Whether this output is at one of the extra times asked of the run.
    pub extra: bool,
    /// Whether this is the run's last output, at its end.
    pub last: bool,
}

/// A grain's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GrainState {
    /// Stable id.
    pub id: u32,
    /// Centre (m).
    pub position: [f64; 3],
    /// Velocity (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s; about z in 2D).
    pub angular_velocity: [f64; 3],
    /// Radius (m).
    pub radius: f64,
    /// Mass (kg): the measurements' force threshold is a fraction of the lightest weight.
    pub mass: f64,
    /// Where it was at the start of the experiment (m).
    pub origin: [f64; 3],
    /// Whether it is wet.
    pub wet: bool,
    /// Whether it is fixed or kinematic: part of the scene (a rough floor, a glued layer), not
    /// of the pile, for the measurements.
    #[serde(default)]
    pub fixed: bool,
}

/// A wall, as lines to draw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallState {
    /// Stable id.
    pub id: u32,
    /// Velocity (m/s).
    pub velocity: [f64; 3],
    /// Line segments that draw it (m).
    pub outline: Vec<[[f64; 3]; 2]>,
}

/// A contact of the last step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactState {
    /// Id of the first body (the wall, for a grain–wall contact).
    pub i: u32,
    /// Id of the second body.
    pub j: u32,
    /// Whether `i` is a wall.
    pub wall: bool,
    /// Contact point (m).
    pub point: [f64; 3],
    /// Unit normal from `i` to `j`.
    pub normal: [f64; 3],
    /// Normal force over the step (N): the normal impulse over `dt`.
    pub normal_force: f64,
}

/// The state of a simulation at one time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Number of dimensions.
    pub dim: usize,
    /// Simulated time (s).
    pub time: f64,
    /// Steps done.
    pub step: u64,
    /// The grains, by id.
    pub grains: Vec<GrainState>,
    /// The walls, by id.
    pub walls: Vec<WallState>,
    /// The contacts of the last step that carry a force.
    pub contacts: Vec<ContactState>,
    /// The capillary bridges, as pairs of body ids.
    pub bridges: Vec<[u32; 2]>,
}

impl Snapshot {
    /// The number of contacts between grains (walls left out) that each grain, in the order of
    /// [`Snapshot::grains`], has in [`Snapshot::contacts`]: its force-carrying contacts.
    pub fn coordination(&self) -> Vec<u32> {
        let index: HashMap<u32, usize> = (0..).zip(&self.grains).map(|(k, g)| (g.id, k)).collect();
        let mut z = vec![0; self.grains.len()];
        for c in self.contacts.iter().filter(|c| !c.wall) {
            for id in [c.i, c.j] {
                if let Some(&k) = index.get(&id) {
                    z[k] += 1;
                }
            }
        }
        z
    }
}
