//! Scenario files in TOML: what to simulate, read with every key checked.
//!
//! Unknown keys, missing keys and wrong types are refused by the parser; values out of range
//! (a zero radius or one below a nanometre, `dt <= 0`, negative friction or rolling
//! resistance, NaN, grains overlapping a wall or starting outside the domain) by
//! [`Scenario::build`]. Every error names the file and the key; a file that is not UTF-8, its
//! line.
//!
//! The schema is in `schema` (the types a file is read into, re-exported here), the checks
//! of the settings in `settings`, the builders of the walls in `walls` and of the grains and
//! bridges in `grains`, the mapping of the parser's errors to keys and lines in `errors`.

mod errors;
mod grains;
mod schema;
mod settings;
mod walls;

pub use errors::decode;
#[cfg(test)]
pub(crate) use schema::with_final_values;
pub use schema::*;
use schema::{default_gravity, default_seed};

use crate::capillary::CapillaryParams;
use crate::invalid::Invalid;
use crate::math::{Vector, vector};
use crate::measure::MeasureParams;
use crate::params::{Domain, MassModel, SettleParams, SolverParams};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A scenario error: the file, the key and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{}: {key}: {message}", file.display())]
pub struct ScenarioError {
    /// The scenario file.
    pub file: PathBuf,
    /// The key at fault, as a dotted path (`grains[0].fill.radius`).
    pub key: String,
    /// What is wrong with it.
    pub message: String,
}

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Number of dimensions the scenario is written for: 2 or 3.
    pub dim: usize,
    /// Seed of every random choice (the fills default to it). Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Simulated time (s).
    pub duration: f64,
    /// Time step (s).
    pub dt: f64,
    /// Gravitational acceleration (m/s^2). Default 9.81 m/s^2 down.
    #[serde(default = "default_gravity")]
    #[serde(deserialize_with = "vector")]
    pub gravity: Vector,
    /// Interval between two output rows and snapshots (s).
    pub output_interval: f64,
    /// Mass model of the grains. Default `sphere`.
    #[serde(default)]
    pub mass_model: MassModel,
    /// Solver settings (each has a default).
    #[serde(default)]
    pub solver: SolverParams,
    /// Capillary bridges between wet grains (each has a default).
    #[serde(default)]
    pub capillary: CapillaryParams,
    /// How and how often the pile is measured (each has a default).
    #[serde(default)]
    pub measure: MeasureParams,
    /// Settling of the deposit before t = 0, with the walls fixed. Default: none, the
    /// experiment starts from the grains as placed.
    #[serde(default)]
    pub settle: Option<SettleParams>,
    /// The box grains must stay in; those that leave it are removed and counted. Default:
    /// no bound.
    #[serde(default)]
    pub domain: Option<Domain>,
    /// The materials.
    #[serde(rename = "material")]
    pub materials: Vec<MaterialSpec>,
    /// Friction coefficients of material pairs; a pair not listed gets `default_friction`.
    #[serde(default)]
    pub friction: Vec<FrictionSpec>,
    /// The Coulomb coefficient of pairs not listed in `friction`.
    pub default_friction: f64,
    /// The rolling-resistance coefficient of pairs not listed in `friction` or listed without
    /// `mu_r`. Default 0: no rolling resistance, the paper's model.
    #[serde(default)]
    pub default_rolling_resistance: f64,
    /// The walls.
    #[serde(default, rename = "wall")]
    pub walls: Vec<WallSpec>,
    /// The grain sets.
    #[serde(default)]
    pub grains: Vec<GrainSet>,
    /// Capillary bridges at the start between given wet grains. Default: none.
    #[serde(default)]
    pub bridges: Vec<BridgeSpec>,
    /// Expected final values, checked by `talus check`; a run ignores them.
    #[serde(default)]
    pub expect: Expectations,
    /// Where the scenario was read from (set by [`Scenario::load`]).
    #[serde(skip)]
    pub file: PathBuf,
}

/// Overlap with a wall or a grain tolerated at start, relative to the grain's radius.
const START_OVERLAP_TOLERANCE: f64 = 1e-6;

/// The most grains a scenario may hold: each takes about 1 kB across the world, the solver's
/// arrays and the outputs, so that ten million fill 10 GB.
pub const MAX_GRAINS: usize = 10_000_000;
const MAX_GRAINS_WHY: &str = "each grain takes about 1 kB, so that ten million fill 10 GB";

/// The smallest radius a grain may have (m): a nanometre, a few atoms across; below it a
/// grain is no grain of a granular flow, and the drop sites, the sub-steps and the profile
/// bins of a few centimetres of them would not fit in memory.
pub const MIN_RADIUS: f64 = 1e-9;

/// The fastest a grain or a wall may start (m/s): the speed of sound in quartz is 6 km/s.
const MAX_SPEED: f64 = 1e3;

/// The densities a material may have (kg/m^3): from foams to beyond osmium.
const DENSITIES: std::ops::RangeInclusive<f64> = 1.0..=1e5;

/// Friction coefficients above this are legal, but unusual enough for a warning.
const UNUSUAL_FRICTION: f64 = 2.0;

impl Scenario {
    /// Reads and parses `file`.
    pub fn load(file: &Path) -> Result<Scenario, ScenarioError> {
        let bytes = std::fs::read(file).map_err(|e| ScenarioError {
            file: file.to_owned(),
            key: "(file)".into(),
            message: e.to_string(),
        })?;
        Scenario::parse(&decode(bytes, file)?, file)
    }

    /// Parses the text of a scenario, `file` naming it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        let document =
            toml::Deserializer::parse(text).map_err(|e| errors::parse_error(text, file, "", &e))?;
        let mut s: Scenario = serde_path_to_error::deserialize(document).map_err(|e| {
            let path = e.path().to_string();
            errors::parse_error(text, file, &path, e.inner())
        })?;
        s.file = file.to_owned();
        Ok(s)
    }

    fn error(&self, key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.clone(),
            key: key.into(),
            message: message.into(),
        }
    }

    /// The error of the setting `e` of the table `table`.
    fn invalid(&self, table: &str, e: Invalid) -> ScenarioError {
        self.error(format!("{table}.{}", e.key), e.message)
    }

    /// The error of `e`, its key the scenario's.
    fn at(&self, e: Invalid) -> ScenarioError {
        self.error(e.key, e.message)
    }

    fn positive(&self, key: &str, value: f64) -> Result<(), ScenarioError> {
        Invalid::positive(key, value).map_err(|e| self.at(e))
    }

    fn non_negative(&self, key: &str, value: f64) -> Result<(), ScenarioError> {
        Invalid::non_negative(key, value).map_err(|e| self.at(e))
    }

    fn finite(&self, key: &str, v: Vector) -> Result<Vector, ScenarioError> {
        Invalid::finite(key, v).map_err(|e| self.at(e))?;
        Ok(v)
    }

    /// A velocity below [`MAX_SPEED`].
    fn speed(&self, key: &str, v: Vector) -> Result<Vector, ScenarioError> {
        let v = self.finite(key, v)?;
        if v.length() > MAX_SPEED {
            return Err(self.error(
                key,
                format!("{v} m/s is faster than {MAX_SPEED} m/s: beyond granular flow"),
            ));
        }
        Ok(v)
    }
}
