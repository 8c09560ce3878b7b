//! `summary.json`: the run's final state, measurements and performance, written when it
//! stops (completed or interrupted).

use super::{Moment, Output, RunError};
use crate::app::App;
use crate::checkpoint::{RunTotals, SettleSummary};
use crate::components::{Grain, Position};
use crate::files::write_atomic;
use crate::measure::Observables;
use crate::scenario::Scenario;
use serde::Serialize;
use std::hash::Hasher;
use std::path::{Path, PathBuf};

/// The final state of a run.
#[derive(Clone, Debug, Serialize)]
pub struct FinalState {
    /// Simulated time (s).
    pub time_s: f64,
    /// Kinetic energy of the grains (J).
    pub kinetic_energy_j: f64,
    /// Angle of repose left of the axis by the surface fit (deg).
    pub angle_left_fit_deg: f64,
    /// Angle of repose right of the axis by the surface fit (deg).
    pub angle_right_fit_deg: f64,
    /// Angle of repose left of the axis by the extreme grains (deg).
    pub angle_left_extreme_deg: f64,
    /// Angle of repose right of the axis by the extreme grains (deg).
    pub angle_right_extreme_deg: f64,
    /// Flank angle left of the axis, from the free surface's crossings (deg).
    pub angle_left_flank_deg: f64,
    /// Flank angle right of the axis (deg).
    pub angle_right_flank_deg: f64,
    /// Mean of the azimuthal sectors' flank angles, in 3D (deg; NaN in 2D): steadier than
    /// one half-space's.
    pub angle_sectors_flank_mean_deg: f64,
    /// Height of the pile on the axis (m).
    pub height_m: f64,
    /// Packing fraction of the pile.
    pub packing_fraction: f64,
    /// Coordination without rattlers.
    pub coordination: f64,
    /// Capillary bridges per grain.
    pub bridges_per_grain: f64,
    /// Fabric anisotropy of the force-carrying contacts.
    pub anisotropy: f64,
    /// Grains removed because they left the domain.
    pub grains_lost: u64,
    /// Every measurement of the last step.
    pub observables: Observables,
    /// A hash of the bits of the final positions: equal hashes, identical runs.
    pub state_hash: String,
}

/// How the run went.
#[derive(Clone, Debug, Serialize)]
pub struct Perf {
    /// Time steps.
    pub steps: u64,
    /// Wall-clock time (s).
    pub wall_s: f64,
    /// Mean NLGS sweeps per step.
    pub mean_iterations: f64,
    /// Steps whose solve did not converge.
    pub unconverged_steps: u64,
    /// Largest overlap seen at the end of a step, over the smallest radius.
    pub max_overlap_rel: f64,
    /// Wall-clock time per system (s), in schedule order.
    pub systems_s: Vec<(String, f64)>,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The scenario file.
    pub scenario: String,
    /// Whether the run reached its end.
    pub status: RunEnd,
    /// Number of dimensions.
    pub dim: usize,
    /// Number of grains at the start.
    pub grains: usize,
    /// The scenario's seed.
    pub seed: u64,
    /// How the deposit settled before t = 0 (absent without a `[settle]` section).
    pub settle: Option<SettleSummary>,
    /// The final state.
    #[serde(rename = "final")]
    pub end: FinalState,
    /// Performance.
    pub perf: Perf,
}

/// How a run ended, as `summary.json` says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunEnd {
    /// It reached its duration.
    Completed,
    /// A signal stopped it; its checkpoint is where it stopped.
    Interrupted,
}

impl Summary {
    /// The summary of the run of `scenario` in `app` so far, with its `totals`.
    pub fn of(scenario: &Scenario, app: &App, totals: &RunTotals, status: RunEnd) -> Summary {
        let steps = app.resources.clock.step;
        let last = crate::systems::observables(&app.world, &app.resources);
        Summary {
            scenario: scenario.file.display().to_string(),
            status,
            dim: crate::DIM,
            grains: totals.grains,
            seed: scenario.seed,
            settle: totals.settle,
            end: FinalState {
                time_s: app.resources.clock.time,
                kinetic_energy_j: app.resources.stats.kinetic_energy,
                angle_left_fit_deg: last.angle_left_fit_deg,
                angle_right_fit_deg: last.angle_right_fit_deg,
                angle_left_extreme_deg: last.angle_left_extreme_deg,
                angle_right_extreme_deg: last.angle_right_extreme_deg,
                angle_left_flank_deg: last.angle_left_flank_deg,
                angle_right_flank_deg: last.angle_right_flank_deg,
                angle_sectors_flank_mean_deg: last.angle_sectors_flank_mean_deg,
                height_m: last.height_m,
                packing_fraction: last.packing_fraction,
                coordination: last.coordination_no_rattlers,
                bridges_per_grain: last.bridges_per_grain,
                anisotropy: last.anisotropy,
                grains_lost: app.resources.grains_lost,
                observables: last,
                state_hash: state_hash(app),
            },
            perf: Perf {
                steps,
                wall_s: totals.wall_s,
                mean_iterations: totals.iterations as f64 / steps.max(1) as f64,
                unconverged_steps: app.resources.unconverged_steps,
                max_overlap_rel: totals.worst_overlap.max(totals.interval_overlap) / totals.r_min,
                systems_s: app
                    .resources
                    .profile
                    .systems
                    .iter()
                    .map(|(name, total, _)| (name.clone(), total.as_secs_f64()))
                    .collect(),
            },
        }
    }
}

/// The writer of `summary.json`, at the run's end.
pub struct SummaryJson {
    path: PathBuf,
}

impl SummaryJson {
    /// `summary.json` in the run folder `out`.
    pub fn new(out: &Path) -> SummaryJson {
        SummaryJson {
            path: out.join(talus_snapshot::run_folder::SUMMARY),
        }
    }
}

impl Output for SummaryJson {
    fn on_output(&mut self, _: &Moment) -> Result<(), RunError> {
        Ok(())
    }

    fn on_end(&mut self, _: &Moment, summary: &Summary) -> Result<(), RunError> {
        let json = serde_json::to_string_pretty(summary).expect("the summary is plain data");
        write_atomic(&self.path, json.as_bytes()).map_err(|cause| RunError::Io {
            path: self.path.clone(),
            cause,
        })
    }
}

/// A hash of the bits of every grain's position, in id order.
pub fn state_hash(app: &App) -> String {
    let mut grains: Vec<_> = app
        .world
        .query::<(&crate::BodyId, &Grain, &Position)>()
        .iter()
        .map(|(id, _, x)| (id.0, x.0))
        .collect();
    grains.sort_by_key(|g| g.0);
    let mut hasher = rustc_hash::FxHasher::default();
    for (id, x) in grains {
        hasher.write_u32(id);
        for c in x.to_array() {
            hasher.write_u64(c.to_bits());
        }
    }
    format!("{:016x}", hasher.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_final_values_are_the_summary_s_scalars() {
        macro_rules! names {
            ($($name:ident),* $(,)?) => {
                [$(stringify!($name)),*]
            };
        }
        let names = crate::scenario::with_final_values!(names);
        let state = FinalState {
            time_s: 0.0,
            kinetic_energy_j: 0.0,
            angle_left_fit_deg: 0.0,
            angle_right_fit_deg: 0.0,
            angle_left_extreme_deg: 0.0,
            angle_right_extreme_deg: 0.0,
            angle_left_flank_deg: 0.0,
            angle_right_flank_deg: 0.0,
            angle_sectors_flank_mean_deg: 0.0,
            height_m: 0.0,
            packing_fraction: 0.0,
            coordination: 0.0,
            bridges_per_grain: 0.0,
            anisotropy: 0.0,
            grains_lost: 0,
            observables: Observables::default(),
            state_hash: String::new(),
        };
        let json = serde_json::to_value(&state).unwrap();
        let scalars: Vec<&str> = json
            .as_object()
            .unwrap()
            .iter()
            .filter(|(_, v)| v.is_number())
            .map(|(k, _)| k.as_str())
            .collect();
        let mut expected = names.to_vec();
        expected.sort_unstable();
        let mut scalars = scalars;
        scalars.sort_unstable();
        assert_eq!(scalars, expected);
    }
}
