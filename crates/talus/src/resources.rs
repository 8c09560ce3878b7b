//! The one resources struct: everything the systems share that is not a component.

use crate::geometry::CellGrid;
use crate::materials::MaterialTable;
use crate::measure::Observables;
use crate::params::Params;
use crate::solver::{Contact, SolverBodies, StepReport, WarmStart};
use hecs::CommandBuffer;
use rustc_hash::FxHashMap;
use std::time::Duration;

/// Simulated time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Clock {
    /// Time at the start of the current step (s).
    pub time: f64,
    /// Steps done.
    pub step: u64,
}

impl Clock {
    /// The time rounded to the nanosecond, for messages and the rows of `series.csv`: the
    /// clock sums its steps, and `0.0248 s` reads better than `0.024800000000000003 s`.
    pub fn time_to_print(&self) -> f64 {
        (self.time * 1e9).round() / 1e9
    }
}

/// What the last step measured of itself.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// The solver's own counts (`nscd_solve`).
    pub solve: StepReport,
    /// Kinetic energy of the grains at the end of the step (J).
    pub kinetic_energy: f64,
    /// Capillary bridges in the step (grain–grain and grain–wall).
    pub bridges: usize,
    /// `2 N_b / N`: the grain–grain bridges, each counted at both ends, per grain
    /// (dimensionless; 0 without grains), as in [`crate::measure::Coordination`].
    pub bridges_per_grain: f64,
}

/// Wall-clock time spent in each system, in schedule order.
#[derive(Clone, Debug, Default)]
pub struct Profile {
    /// `(system name, total time, calls)`.
    pub systems: Vec<(String, Duration, u64)>,
}

impl Profile {
    /// Adds one call of `name` that took `elapsed`.
    pub fn record(&mut self, name: &str, elapsed: Duration) {
        match self.systems.iter_mut().find(|(n, _, _)| n == name) {
            Some((_, total, calls)) => {
                *total += elapsed;
                *calls += 1;
            }
            None => self.systems.push((name.to_owned(), elapsed, 1)),
        }
    }
}

/// The shared state of the systems. A system destructures the fields it uses on its first
/// line, and declares what it reads and writes of them as [`crate::Access`], which the
/// schedule checks.
#[derive(Default)]
pub struct Resources {
    /// Global parameters.
    pub params: Params,
    /// Densities and friction coefficients.
    pub materials: MaterialTable,
    /// Simulated time.
    pub clock: Clock,
    /// The bodies of this step as dense arrays ([`crate::Data::Bodies`], copied by `gather`).
    pub bodies: SolverBodies,
    /// The broad-phase grid.
    pub grid: CellGrid,
    /// Candidate contacts `[i, j, feature]` of body indices within the alert distance, or
    /// bridged and within their rupture distance (for a grain–wall pair, `i` is the wall,
    /// and `feature` its part: a grain near several parts of a wall has one candidate for
    /// each, those of a pair side by side, the nearest first; 0 for two grains).
    pub candidates: Vec<[u32; 3]>,
    /// The cohesive impulse `r_c = f_c(g^n) dt` (N s, <= 0) of every bridge of the step, by
    /// the [`crate::solver::pair_key`] of its bodies' ids (filled by the capillary system).
    pub cohesion: FxHashMap<u64, f64>,
    /// The contacts of the last solve, with their impulses.
    pub contacts: Vec<Contact>,
    /// Impulses of the last solve by pair, for the warm start.
    pub warm_start: WarmStart,
    /// What the last step measured of itself.
    pub stats: StepStats,
    /// The latest full measurement of the pile (taken at the first step, then every
    /// `params.measure.interval`).
    pub observables: Observables,
    /// Whether the deposit is settling before the experiment ([`crate::App::settle`]): the
    /// walls stay fixed and the pile is not measured.
    pub settling: bool,
    /// Grains removed because they left `params.domain`.
    pub grains_lost: u64,
    /// Steps whose solve did not converge.
    pub unconverged_steps: u64,
    /// Time per system.
    pub profile: Profile,
    /// Structural changes requested by systems, applied between systems.
    pub commands: CommandBuffer,
    /// The next free [`crate::BodyId`].
    pub next_id: u32,
}
