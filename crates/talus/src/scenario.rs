//! Scenario files in TOML: what to simulate, read with every key checked.
//!
//! Unknown keys, missing keys and wrong types are refused by the parser; values out of range
//! (a zero radius, `dt <= 0`, negative friction or rolling resistance, NaN, grains overlapping
//! a wall) by [`Scenario::build`]. Every error names the file and the key.

use crate::app::{App, GrainSpec};
use crate::capillary::{BridgeVolume, CapillaryParams};
use crate::components::{AngularVelocity, BodyId, Bridge, Fixed, Grain, RotationLocked};
use crate::geometry::CellGrid;
use crate::geometry::WallShape;
use crate::materials::{MaterialId, MaterialTable};
use crate::math::{ANG_ZERO, AngVector, DIM, IDENTITY, UP, Vector, ang_norm2, height, parry, pose};
use crate::measure::MeasureParams;
use crate::params::{Domain, MassModel, Params, SettleParams, SolverParams};
use crate::scenes::{Enclosure, Region, deposit, lattice_fill, random_fill, rough_layer};
use crate::systems::{Motion, MotionPiece};
use hecs::Entity;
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

/// "N components", N the build's dimension.
const COMPONENTS: &str = if DIM == 2 {
    "2 components"
} else {
    "3 components"
};

/// A vector of exactly [`DIM`] components (glam's own reader ignores any beyond them).
pub(crate) fn vector<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vector, D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    if v.len() != DIM {
        return Err(serde::de::Error::invalid_length(v.len(), &COMPONENTS));
    }
    Ok(Vector::from_slice(&v))
}

/// An angular velocity: a number in 2D (rad/s, counter-clockwise), a vector of 3 components
/// in 3D (rad/s).
fn angular<'de, D: serde::Deserializer<'de>>(d: D) -> Result<AngVector, D::Error> {
    #[cfg(feature = "dim2")]
    return f64::deserialize(d);
    #[cfg(feature = "dim3")]
    return vector(d);
}

/// A [`vector`] of a key that may be left out.
fn some_vector<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Vector>, D::Error> {
    vector(d).map(Some)
}

/// A list of [`vector`]s.
fn vectors<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Vector>, D::Error> {
    Vec::<Vec<f64>>::deserialize(d)?
        .into_iter()
        .map(|v| match v.len() {
            DIM => Ok(Vector::from_slice(&v)),
            n => Err(serde::de::Error::invalid_length(n, &COMPONENTS)),
        })
        .collect()
}

fn default_seed() -> u64 {
    1
}

fn default_gravity() -> Vector {
    Params::default().gravity
}

/// A material.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Its name, used by walls and grain sets.
    pub name: String,
    /// Density (kg/m^3). Unused for walls.
    pub density: f64,
}

/// The friction coefficients of a pair of materials.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// The two materials.
    pub between: [String; 2],
    /// The (dimensionless) Coulomb coefficient.
    pub mu: f64,
    /// The (dimensionless) rolling-resistance coefficient: the rolling moment is bounded by
    /// `mu_r r_eff` times the normal impulse. Default `default_rolling_resistance`.
    #[serde(default)]
    pub mu_r: Option<f64>,
}

/// A kinematic wall.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Its name, for a fill to take its region from (`within`). Default: none.
    #[serde(default)]
    pub name: Option<String>,
    /// Its geometry.
    pub shape: ShapeSpec,
    /// Its material.
    pub material: String,
    /// A constant lift: the wall moves at `lift.velocity` from `lift.start` on and is removed
    /// once it clears every grain. The shorthand of a `motion` of one piece.
    #[serde(default)]
    pub lift: Option<LiftSpec>,
    /// A prescribed motion: pieces in time order, apart; the wall is at rest outside them.
    /// Absent (and no `lift`): the wall is fixed.
    #[serde(default)]
    pub motion: Option<Vec<MotionSpec>>,
    /// The time (s) the wall is removed at (0: released at once, after the settling).
    #[serde(default)]
    pub remove_at: Option<f64>,
    /// A layer of fixed grains on the top face of a `box` wall, of the wall's material: a
    /// rough floor. Default: none.
    #[serde(default)]
    pub rough_floor: Option<RoughFloorSpec>,
}

/// A rough floor: one layer of fixed grains resting on a `box` wall's top face, their centres
/// on a square lattice of spacing `2 radius[1]` across the whole face.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughFloorSpec {
    /// Radii are uniform in `[radius[0], radius[1]]` (m); of one radius, the grains touch.
    pub radius: [f64; 2],
    /// Seed of the radii. Default: the scenario's seed.
    #[serde(default)]
    pub seed: Option<u64>,
}

/// A piece of a wall's motion.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Start time (s). Default 0.
    #[serde(default)]
    pub start: f64,
    /// End time (s). Default: none (the piece goes on; only the last piece may).
    #[serde(default)]
    pub end: Option<f64>,
    /// Velocity (m/s). Default 0.
    #[serde(default)]
    #[serde(deserialize_with = "vector")]
    pub velocity: Vector,
    /// Angular velocity about the wall's origin (rad/s): a number in 2D (counter-clockwise),
    /// a vector in 3D. Default 0.
    #[serde(default)]
    #[serde(deserialize_with = "angular")]
    pub angular_velocity: AngVector,
}

/// A wall's lift.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiftSpec {
    /// Velocity (m/s).
    #[serde(deserialize_with = "vector")]
    pub velocity: Vector,
    /// Start time (s). Default 0.
    #[serde(default)]
    pub start: f64,
}

/// The geometry of a wall: a table with its `kind` and that kind's keys.
#[derive(Clone, Debug)]
pub enum ShapeSpec {
    /// A plane (`kind = "plane"`).
    Plane(PlaneShape),
    /// A segment, 2D (`kind = "segment"`).
    Segment(SegmentShape),
    /// A solid box with the grains outside (`kind = "box"`).
    Box(BoxShape),
    /// The inner surface of a vertical cylinder (3D) or of a vertical channel (2D: two walls),
    /// with the grains inside (`kind = "cylinder"`).
    Cylinder(CylinderShape),
    /// A triangle mesh (3D) or a polyline (2D) (`kind = "mesh"`).
    Mesh(MeshShape),
}

/// A plane through `point` with the grains on the side of `normal`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneShape {
    /// A point of the plane (m).
    #[serde(deserialize_with = "vector")]
    pub point: Vector,
    /// The normal pointing towards the grains.
    #[serde(deserialize_with = "vector")]
    pub normal: Vector,
}

/// A segment (2D) from `a` to `b` (m).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentShape {
    /// First end (m).
    #[serde(deserialize_with = "vector")]
    pub a: Vector,
    /// Second end (m).
    #[serde(deserialize_with = "vector")]
    pub b: Vector,
}

/// A solid box.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxShape {
    /// Centre (m).
    #[serde(deserialize_with = "vector")]
    pub center: Vector,
    /// Half-sizes (m).
    #[serde(deserialize_with = "vector")]
    pub half_extents: Vector,
}

/// A vertical cylinder (3D) or channel (2D).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderShape {
    /// Centre of the axis at mid-height (m).
    #[serde(deserialize_with = "vector")]
    pub center: Vector,
    /// Inner radius (m).
    pub radius: f64,
    /// Height (m).
    pub height: f64,
}

/// A triangle mesh (3D) or a polyline (2D).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshShape {
    /// Vertices (m).
    #[serde(deserialize_with = "vectors")]
    pub vertices: Vec<Vector>,
    /// Triangles (3D, three vertex indices each) or segments (2D, two each).
    pub indices: Vec<Vec<u32>>,
}

impl<'de> Deserialize<'de> for ShapeSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        tagged(
            d,
            &["plane", "segment", "box", "cylinder", "mesh"],
            |kind, keys| {
                Ok(match kind {
                    "plane" => ShapeSpec::Plane(serde_path_to_error::deserialize(keys)?),
                    "segment" => ShapeSpec::Segment(serde_path_to_error::deserialize(keys)?),
                    "box" => ShapeSpec::Box(serde_path_to_error::deserialize(keys)?),
                    "cylinder" => ShapeSpec::Cylinder(serde_path_to_error::deserialize(keys)?),
                    _ => ShapeSpec::Mesh(serde_path_to_error::deserialize(keys)?),
                })
            },
        )
    }
}

/// A capillary bridge at the start between two wet grains.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BridgeSpec {
    /// The two grains, each as `[set, index]`: the index of its `[[grains]]` set in the file
    /// and its index in that set's fill (a list's order).
    pub between: [[usize; 2]; 2],
}

/// A set of grains.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainSet {
    /// Material of the grains.
    pub material: String,
    /// Whether the grains are wet (they form capillary bridges where they touch). Default
    /// false.
    #[serde(default)]
    pub wet: bool,
    /// Whether the grains' rotation is locked: they slide but never turn. Default false.
    #[serde(default)]
    pub lock_rotation: bool,
    /// Whether the grains are fixed: never moved, not weighed, holding the grains that touch
    /// them as a wall does. Default false.
    #[serde(default)]
    pub fixed: bool,
    /// A height (m): the set's grains whose centre is below it are fixed, the others free (the
    /// bottom layer of a deposit glued to the floor, as the collapse literature's rough base).
    /// Default: none.
    #[serde(default)]
    pub glue_below: Option<f64>,
    /// A prescribed motion, pieces `{ start, end, velocity, angular_velocity }` as a wall's,
    /// each grain turning about its centre: the grains are kinematic, moved by it from t = 0
    /// (at rest while the deposit settles) and by nothing else, holding the grains that touch
    /// them as a moving wall does. Default: none.
    #[serde(default)]
    pub motion: Option<Vec<MotionSpec>>,
    /// A gap (m): wet grains of this set start with a capillary bridge to every wet grain
    /// whose gap to them is at most this, so that a bead can start hanging at a gap. Default:
    /// none (bridges form where grains touch).
    #[serde(default)]
    pub form_within: Option<f64>,
    /// Where they are.
    pub fill: FillSpec,
}

/// How a grain set is laid out: a table with its `kind` and that kind's keys.
#[derive(Clone, Debug)]
pub enum FillSpec {
    /// Grains listed one by one (`kind = "list"`).
    List(ListFill),
    /// Grains at random in a box (`kind = "random"`).
    Random(RandomFill),
    /// The compact deposit of the conical-pile test (`kind = "deposit"`).
    Deposit(DepositFill),
    /// Grains on a lattice (`kind = "lattice"`).
    Lattice(LatticeFill),
}

/// Grains listed one by one.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListFill {
    /// The grains.
    pub grains: Vec<GrainEntry>,
}

/// `count` grains at random, non-overlapping, in a box.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomFill {
    /// Lower corner of the box (m).
    #[serde(deserialize_with = "vector")]
    pub min: Vector,
    /// Upper corner of the box (m).
    #[serde(deserialize_with = "vector")]
    pub max: Vector,
    /// Number of grains.
    pub count: usize,
    /// Radii are uniform in `[radius[0], radius[1]]` (m).
    pub radius: [f64; 2],
    /// Seed of this fill. Default: the scenario's seed.
    #[serde(default)]
    pub seed: Option<u64>,
}

/// `count` grains dropped one by one into the enclosure of the conical-pile test, a compact
/// random deposit (see [`crate::scenes::deposit`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositFill {
    /// The centre of the enclosure's floor, on its axis (m). With `width`, or `within`.
    #[serde(default, deserialize_with = "some_vector")]
    pub base: Option<Vector>,
    /// Width of the 2D box, or diameter of the 3D cylinder (m).
    #[serde(default)]
    pub width: Option<f64>,
    /// The name of the `cylinder` wall whose inside the deposit fills, in place of `base`
    /// and `width` (its bottom's centre and its diameter), so that no width is written
    /// twice.
    #[serde(default)]
    pub within: Option<String>,
    /// Number of grains.
    pub count: usize,
    /// Radii are uniform in `[radius[0], radius[1]]` (m).
    pub radius: [f64; 2],
    /// Seed of this fill. Default: the scenario's seed.
    #[serde(default)]
    pub seed: Option<u64>,
}

/// Grains of one radius on a square (2D) or cubic (3D) lattice filling a box.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeFill {
    /// Lower corner of the box (m).
    #[serde(deserialize_with = "vector")]
    pub min: Vector,
    /// Upper corner of the box (m).
    #[serde(deserialize_with = "vector")]
    pub max: Vector,
    /// Radius (m).
    pub radius: f64,
    /// Distance between neighbouring centres (m).
    pub spacing: f64,
}

impl<'de> Deserialize<'de> for FillSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        tagged(
            d,
            &["list", "random", "deposit", "lattice"],
            |kind, keys| {
                Ok(match kind {
                    "list" => FillSpec::List(serde_path_to_error::deserialize(keys)?),
                    "random" => FillSpec::Random(serde_path_to_error::deserialize(keys)?),
                    "deposit" => FillSpec::Deposit(serde_path_to_error::deserialize(keys)?),
                    _ => FillSpec::Lattice(serde_path_to_error::deserialize(keys)?),
                })
            },
        )
    }
}

/// An error within a tagged table: the key path inside it, and what is wrong.
type InnerError = serde_path_to_error::Error<toml::de::Error>;

/// What a tagged table's error message starts with: the key path inside the table (`at
/// `count`: ...`), which [`parse_error`] adds to the table's own path.
const INNER_AT: &str = "at `";

/// Reads a table `{ kind = "...", ... }` of one of `kinds`, its other keys read by `read`.
/// Serde's own tagged enums buffer the table to find `kind`, and an error inside it loses
/// its key; here the key path inside the table goes into the message.
fn tagged<'de, D: serde::Deserializer<'de>, T>(
    d: D,
    kinds: &'static [&'static str],
    read: impl FnOnce(&str, toml::Value) -> Result<T, InnerError>,
) -> Result<T, D::Error> {
    use serde::de::Error;
    let mut keys = toml::Table::deserialize(d)?;
    let kind = match keys.remove("kind") {
        Some(toml::Value::String(kind)) => kind,
        Some(other) => {
            return Err(D::Error::custom(format!(
                "{INNER_AT}kind`: invalid type: {}, expected a string",
                other.type_str()
            )));
        }
        None => return Err(D::Error::missing_field("kind")),
    };
    if !kinds.contains(&kind.as_str()) {
        let known: Vec<String> = kinds.iter().map(|k| format!("`{k}`")).collect();
        return Err(D::Error::custom(format!(
            "{INNER_AT}kind`: unknown variant `{kind}`, expected one of {}",
            known.join(", ")
        )));
    }
    read(&kind, toml::Value::Table(keys))
        .map_err(|e| D::Error::custom(format!("{INNER_AT}{}`: {}", e.path(), e.inner().message())))
}

/// One grain of a list.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainEntry {
    /// Centre (m).
    #[serde(deserialize_with = "vector")]
    pub position: Vector,
    /// Radius (m).
    pub radius: f64,
    /// Initial velocity (m/s). Default 0.
    #[serde(default)]
    #[serde(deserialize_with = "vector")]
    pub velocity: Vector,
    /// Initial angular velocity (rad/s): a number in 2D (counter-clockwise), a vector in 3D.
    /// Default 0.
    #[serde(default)]
    #[serde(deserialize_with = "angular")]
    pub angular_velocity: AngVector,
}

/// An expected final value.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expected {
    /// The value.
    pub value: f64,
    /// The largest difference that passes.
    pub tol: f64,
}

/// Declares [`Expectations`] with a field per `final.*` number of `summary.json` (same name,
/// same order), so that the keys accepted and the values checked cannot drift apart.
macro_rules! expectations {
    ($($name:ident),* $(,)?) => {
        /// The `[expect]` table: expected final values of a run, by their `final.*` names in
        /// `summary.json`, and the rule that the fitted angles agree.
        #[derive(Clone, Debug, Default, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct Expectations {
            $(
                #[doc = concat!("Expected `final.", stringify!($name), "`.")]
                pub $name: Option<Expected>,
            )*
            /// The left and right fitted angles of repose differ by at most this (deg).
            pub angles_agree_deg: Option<f64>,
        }

        impl Expectations {
            fn values(&self) -> impl Iterator<Item = (&'static str, Expected)> {
                [$((stringify!($name), self.$name)),*]
                    .into_iter()
                    .filter_map(|(name, e)| Some((name, e?)))
            }
        }
    };
}

expectations!(
    time_s,
    kinetic_energy_j,
    angle_left_fit_deg,
    angle_right_fit_deg,
    angle_left_extreme_deg,
    angle_right_extreme_deg,
    angle_left_flank_deg,
    angle_right_flank_deg,
    height_m,
    packing_fraction,
    coordination,
    bridges_per_grain,
    anisotropy,
    grains_lost,
);

/// The name of the rule [`Expectations::angles_agree_deg`] among [`Scenario::expectations`]:
/// its value is 0, the difference of the fitted angles.
pub const ANGLES_AGREE: &str = "angles_agree_deg";

/// Overlap with a wall or a grain tolerated at start, relative to the grain's radius.
const START_OVERLAP_TOLERANCE: f64 = 1e-6;

/// The most grains a scenario may hold: each takes about 1 kB across the world, the solver's
/// arrays and the outputs, so that ten million fill 10 GB.
pub const MAX_GRAINS: usize = 10_000_000;
const MAX_GRAINS_WHY: &str = "each grain takes about 1 kB, so that ten million fill 10 GB";

/// The fastest a grain or a wall may start (m/s): the speed of sound in quartz is 6 km/s.
const MAX_SPEED: f64 = 1e3;

/// The densities a material may have (kg/m^3): from foams to beyond osmium.
const DENSITIES: std::ops::RangeInclusive<f64> = 1.0..=1e5;

/// Friction coefficients above this are legal, but unusual enough for a warning.
const UNUSUAL_FRICTION: f64 = 2.0;

impl Scenario {
    /// Reads and parses `file`.
    pub fn load(file: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(file).map_err(|e| ScenarioError {
            file: file.to_owned(),
            key: "(file)".into(),
            message: e.to_string(),
        })?;
        Scenario::parse(&text, file)
    }

    /// Parses the text of a scenario, `file` naming it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        let document =
            toml::Deserializer::parse(text).map_err(|e| parse_error(text, file, "", &e))?;
        let mut s: Scenario = serde_path_to_error::deserialize(document).map_err(|e| {
            let path = e.path().to_string();
            parse_error(text, file, &path, e.inner())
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

    fn positive(&self, key: &str, value: f64) -> Result<(), ScenarioError> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("must be a positive number, not {value}")))
        }
    }

    fn non_negative(&self, key: &str, value: f64) -> Result<(), ScenarioError> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("must be a non-negative number, not {value}")))
        }
    }

    fn finite(&self, key: &str, v: Vector) -> Result<Vector, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.error(key, format!("must be finite, not {v}")))
        }
    }

    /// The initial angular velocity of grain `g` (of `radius`) of the grain set `set` at
    /// `key`: its list entry's (0 for the other fills), its rim no faster than [`MAX_SPEED`],
    /// and none for a grain whose rotation is locked.
    fn spin(
        &self,
        key: &str,
        set: &GrainSet,
        g: usize,
        radius: f64,
    ) -> Result<AngVector, ScenarioError> {
        let FillSpec::List(list) = &set.fill else {
            return Ok(ANG_ZERO);
        };
        let w = list.grains[g].angular_velocity;
        let at = format!("{key}.fill.grains[{g}].angular_velocity");
        let rim = ang_norm2(w).sqrt() * radius;
        if !rim.is_finite() {
            return Err(self.error(at, "must be finite"));
        }
        if rim > MAX_SPEED {
            return Err(self.error(
                at,
                format!("its rim turns at {rim} m/s, faster than {MAX_SPEED} m/s"),
            ));
        }
        if set.lock_rotation && w != ANG_ZERO {
            return Err(self.error(
                at,
                format!("{key}.lock_rotation is true: a locked grain cannot turn"),
            ));
        }
        Ok(w)
    }

    /// The bottom's centre and the diameter of the `cylinder` wall named `name`, for the fill
    /// at `key`.
    fn enclosure_named(&self, key: &str, name: &str) -> Result<(Vector, f64), ScenarioError> {
        let Some(wall) = self.walls.iter().find(|w| w.name.as_deref() == Some(name)) else {
            let names: Vec<&str> = self
                .walls
                .iter()
                .filter_map(|w| w.name.as_deref())
                .collect();
            return Err(self.error(
                format!("{key}.within"),
                format!("no wall is named {name:?} (named: {names:?})"),
            ));
        };
        match &wall.shape {
            ShapeSpec::Cylinder(c) => Ok((c.center - 0.5 * c.height * UP, 2.0 * c.radius)),
            _ => Err(self.error(
                format!("{key}.within"),
                format!("the wall named {name:?} is not a `cylinder`"),
            )),
        }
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

    fn material(
        &self,
        key: &str,
        table: &MaterialTable,
        name: &str,
    ) -> Result<MaterialId, ScenarioError> {
        table.id(name).ok_or_else(|| {
            self.error(
                key,
                format!(
                    "unknown material `{name}` (known: {})",
                    table.names().join(", ")
                ),
            )
        })
    }

    /// The simulation parameters.
    pub fn params(&self) -> Result<Params, ScenarioError> {
        if self.dim != DIM {
            return Err(self.error(
                "dim",
                format!("this is the {DIM}D build; the scenario is {}D", self.dim),
            ));
        }
        self.positive("dt", self.dt)?;
        self.positive("duration", self.duration)?;
        if self.duration < self.dt {
            return Err(self.error(
                "duration",
                format!(
                    "{} s is shorter than one step (dt = {} s)",
                    self.duration, self.dt
                ),
            ));
        }
        self.positive("output_interval", self.output_interval)?;
        self.finite("gravity", self.gravity)?;
        let s = &self.solver;
        if !(0.5..=1.0).contains(&s.theta) {
            return Err(self.error(
                "solver.theta",
                format!("must be in [0.5, 1], not {}", s.theta),
            ));
        }
        self.positive("solver.tol", s.tol)?;
        if let Some(tol) = s.displacement_tol {
            self.positive("solver.displacement_tol", tol)?;
        }
        if let Some(tol) = s.overlap_tol {
            self.positive("solver.overlap_tol", tol)?;
        }
        self.non_negative("solver.alert_distance", s.alert_distance)?;
        self.positive("solver.max_push_speed", s.max_push_speed)?;
        self.positive("solver.max_step_travel", s.max_step_travel)?;
        if s.max_iter == 0 {
            return Err(self.error("solver.max_iter", "must be at least 1"));
        }
        if let Some(settle) = &self.settle {
            self.positive("settle.speed", settle.speed)?;
            self.positive("settle.max_time", settle.max_time)?;
        }
        if let Some(domain) = &self.domain {
            self.finite("domain.min", domain.min)?;
            self.finite("domain.max", domain.max)?;
            if (0..DIM).any(|d| domain.max[d] <= domain.min[d]) {
                return Err(self.error("domain.max", "must be above `min` along every axis"));
            }
        }
        if self.mass_model == MassModel::Disc && DIM == 3 {
            return Err(self.error("mass_model", "`disc` is a 2D mass model"));
        }
        Ok(Params {
            gravity: self.gravity,
            dt: self.dt,
            solver: s.clone(),
            mass_model: self.mass_model,
            capillary: self.capillary()?,
            measure: self.measure()?,
            domain: self.domain,
        })
    }

    fn capillary(&self) -> Result<CapillaryParams, ScenarioError> {
        let c = &self.capillary;
        self.non_negative("capillary.surface_tension", c.surface_tension)?;
        if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&c.contact_angle) {
            return Err(self.error(
                "capillary.contact_angle",
                format!("must be in [0, pi/2] rad, not {}", c.contact_angle),
            ));
        }
        if !c.decay_exponent.is_finite() {
            return Err(self.error("capillary.decay_exponent", "must be finite"));
        }
        match c.volume {
            BridgeVolume::Absolute(v) => self.positive("capillary.volume.absolute", v)?,
            BridgeVolume::WaterContent(w) => self.positive("capillary.volume.water_content", w)?,
        }
        Ok(c.clone())
    }

    fn measure(&self) -> Result<MeasureParams, ScenarioError> {
        let m = &self.measure;
        self.positive("measure.interval", m.interval)?;
        self.positive("measure.axis_half_width", m.axis_half_width)?;
        self.positive("measure.probe_half_size", m.probe_half_size)?;
        if m.sectors == 0 {
            return Err(self.error("measure.sectors", "must be at least 1"));
        }
        Ok(m.clone())
    }

    /// The material table.
    pub fn materials(&self) -> Result<MaterialTable, ScenarioError> {
        self.non_negative("default_friction", self.default_friction)?;
        self.non_negative(
            "default_rolling_resistance",
            self.default_rolling_resistance,
        )?;
        let mut table = MaterialTable::default();
        for (k, m) in self.materials.iter().enumerate() {
            if table.id(&m.name).is_some() {
                return Err(self.error(
                    format!("material[{k}].name"),
                    format!("`{}` is defined twice", m.name),
                ));
            }
            let key = format!("material[{k}].density");
            self.positive(&key, m.density)?;
            if !DENSITIES.contains(&m.density) {
                return Err(self.error(
                    key,
                    format!(
                        "{:e} kg/m^3 is not a material's density (from {:e} to {:e})",
                        m.density,
                        DENSITIES.start(),
                        DENSITIES.end()
                    ),
                ));
            }
            table.add(&m.name, m.density, self.default_friction);
        }
        let n = table.names().len() as MaterialId;
        for a in 0..n {
            for b in a..n {
                table.set_rolling_resistance(a, b, self.default_rolling_resistance);
            }
        }
        for (k, f) in self.friction.iter().enumerate() {
            let key = format!("friction[{k}]");
            let a = self.material(&format!("{key}.between"), &table, &f.between[0])?;
            let b = self.material(&format!("{key}.between"), &table, &f.between[1])?;
            self.non_negative(&format!("{key}.mu"), f.mu)?;
            table.set_friction(a, b, f.mu);
            if let Some(mu_r) = f.mu_r {
                self.non_negative(&format!("{key}.mu_r"), mu_r)?;
                table.set_rolling_resistance(a, b, mu_r);
            }
        }
        Ok(table)
    }

    /// The `[expect]` table checked, as `(name, value, tolerance)`: the `final.*` values in
    /// `summary.json` order, then [`ANGLES_AGREE`] (value 0) when set.
    pub fn expectations(&self) -> Result<Vec<(&'static str, f64, f64)>, ScenarioError> {
        let mut checks = Vec::new();
        for (name, e) in self.expect.values() {
            if !e.value.is_finite() {
                return Err(self.error(
                    format!("expect.{name}.value"),
                    format!("must be finite, not {}", e.value),
                ));
            }
            self.non_negative(&format!("expect.{name}.tol"), e.tol)?;
            checks.push((name, e.value, e.tol));
        }
        if let Some(tol) = self.expect.angles_agree_deg {
            self.non_negative(&format!("expect.{ANGLES_AGREE}"), tol)?;
            checks.push((ANGLES_AGREE, 0.0, tol));
        }
        Ok(checks)
    }

    /// Builds the simulation: parameters, materials, walls and grains, every value checked.
    pub fn build(&self) -> Result<App, ScenarioError> {
        self.expectations()?;
        let mut app = App::new(self.params()?, self.materials()?);
        for (k, wall) in self.walls.iter().enumerate() {
            self.spawn_wall(&mut app, k, wall)?;
        }
        if self.grains.is_empty() {
            return Err(self.error("grains", "no grains: add a `[[grains]]` set"));
        }
        let mut placed = Placed::default();
        for (k, wall) in self.walls.iter().enumerate() {
            self.spawn_rough_floor(&mut app, &mut placed, k, wall)?;
        }
        let mut wet: Vec<WetGrain> = Vec::new();
        let mut set_sizes = Vec::with_capacity(self.grains.len());
        for (k, set) in self.grains.iter().enumerate() {
            if let Some(gap) = set.form_within {
                self.non_negative(&format!("grains[{k}].form_within"), gap)?;
                if !set.wet {
                    return Err(self.error(
                        format!("grains[{k}].form_within"),
                        format!("grains[{k}].wet is false: only wet grains form bridges"),
                    ));
                }
            }
            let key = format!("grains[{k}]");
            let material = self.material(
                &format!("{key}.material"),
                &app.resources.materials,
                &set.material,
            )?;
            let grains = self.fill(&key, &set.fill)?;
            if let Some(h) = set.glue_below {
                let at = format!("{key}.glue_below");
                if !h.is_finite() {
                    return Err(self.error(at, format!("must be finite, not {h}")));
                }
                if set.fixed || set.motion.is_some() {
                    return Err(self.error(
                        at,
                        "the set is fixed or kinematic as a whole: give `glue_below` alone",
                    ));
                }
            }
            let motion = match &set.motion {
                Some(_) if set.fixed => {
                    return Err(self.error(
                        format!("{key}.motion"),
                        format!(
                            "{key}.fixed is true: give `fixed` (at rest) or `motion`, not both"
                        ),
                    ));
                }
                Some(pieces) => Some(self.programme(&key, pieces)?),
                None => None,
            };
            if set.lock_rotation
                && let Some(turning) = motion
                    .iter()
                    .flatten()
                    .position(|p| p.angular_velocity != ANG_ZERO)
            {
                return Err(self.error(
                    format!("{key}.motion[{turning}].angular_velocity"),
                    format!("{key}.lock_rotation is true: a locked grain cannot turn"),
                ));
            }
            if placed.grains.len() + grains.len() > MAX_GRAINS {
                return Err(self.error(
                    key,
                    format!("more than {MAX_GRAINS} grains in all ({MAX_GRAINS_WHY})"),
                ));
            }
            for (g, &(position, radius, velocity)) in grains.iter().enumerate() {
                self.check_walls(&app, &key, position, radius)?;
                if let Some(other) = placed.overlapping(position, radius) {
                    let at = match set.fill {
                        FillSpec::List(_) => format!("{key}.fill.grains[{g}]"),
                        _ => format!("{key}.fill"),
                    };
                    return Err(self.error(
                        at,
                        format!("the grain at {position} (radius {radius}) overlaps {other}"),
                    ));
                }
                placed.add(position, radius, format!("{key}'s grain {g}"));
                let spin = self.spin(&key, set, g, radius)?;
                let spec = GrainSpec {
                    position,
                    radius,
                    material,
                    velocity,
                };
                let grain = app.spawn_grain(spec);
                if set.wet {
                    app.make_wet(grain);
                }
                let components = &mut app.world;
                if set.lock_rotation {
                    components
                        .insert_one(grain, RotationLocked)
                        .expect("a live grain");
                }
                let glued = set.glue_below.is_some_and(|h| height(position) < h);
                if set.fixed || glued || motion.is_some() {
                    if velocity != Vector::ZERO || spin != ANG_ZERO {
                        let why = if set.fixed {
                            format!("{key}.fixed is true: a fixed grain has no velocity")
                        } else if glued {
                            format!("{key}.glue_below fixes it: a fixed grain has no velocity")
                        } else {
                            format!("{key}.motion gives the grains' velocities")
                        };
                        return Err(self.error(format!("{key}.fill.grains[{g}]"), why));
                    }
                    components.insert_one(grain, Fixed).expect("a live grain");
                }
                if let Some(pieces) = &motion {
                    let motion = Motion {
                        pieces: pieces.clone(),
                        remove_at: None,
                        remove_when_clear: false,
                    };
                    components.insert_one(grain, motion).expect("a live grain");
                }
                components
                    .insert_one(grain, AngularVelocity(spin))
                    .expect("a live grain");
                if set.wet {
                    wet.push(WetGrain {
                        entity: grain,
                        position,
                        radius,
                        form_within: set.form_within.unwrap_or(0.0),
                        at: [k, g],
                    });
                }
            }
            set_sizes.push(grains.len());
        }
        self.initial_bridges(&mut app, &wet, &set_sizes)?;
        Ok(app)
    }

    /// The index in `wet` of the grain `at = [set, index]` of `[[bridges]]` entry `b`.
    fn bridge_end(
        &self,
        b: usize,
        at: [usize; 2],
        wet: &[WetGrain],
        set_sizes: &[usize],
    ) -> Result<u32, ScenarioError> {
        let key = format!("bridges[{b}].between");
        let [k, g] = at;
        let Some(&size) = set_sizes.get(k) else {
            let sets = set_sizes.len();
            return Err(self.error(key, format!("no grain set {k}: the file has {sets}")));
        };
        if g >= size {
            return Err(self.error(key, format!("grains[{k}] has {size} grains, no grain {g}")));
        }
        // the wet grains are in file order
        let found = wet.binary_search_by_key(&at, |w| w.at).map_err(|_| {
            self.error(
                key,
                format!("grains[{k}].wet is false: only wet grains form bridges"),
            )
        })?;
        Ok(found as u32)
    }

    /// Bridges the pairs of `wet` grains whose gap is at most the larger of their sets'
    /// `form_within`, above 0, and the pairs of `[[bridges]]`, sharing the liquid as bridges
    /// formed at the start of the run would.
    fn initial_bridges(
        &self,
        app: &mut App,
        wet: &[WetGrain],
        set_sizes: &[usize],
    ) -> Result<(), ScenarioError> {
        let reach = wet.iter().map(|w| w.form_within).fold(0.0, f64::max);
        let mut pairs = Vec::new();
        if reach > 0.0 {
            let positions: Vec<Vector> = wet.iter().map(|w| w.position).collect();
            let r_max = wet.iter().map(|w| w.radius).fold(0.0, f64::max);
            let mut grid = CellGrid::default();
            grid.build(&positions, 2.0 * r_max + reach);
            pairs = grid.pairs(&positions, |a, b| {
                let (a, b) = (&wet[a as usize], &wet[b as usize]);
                a.gap(b) <= a.form_within.max(b.form_within)
            });
        }
        // each pair of `[[bridges]]`, with its entry
        let mut listed = rustc_hash::FxHashMap::default();
        for (b, bridge) in self.bridges.iter().enumerate() {
            let [i, j] = bridge
                .between
                .map(|at| self.bridge_end(b, at, wet, set_sizes));
            let (i, j) = (i?, j?);
            if i == j {
                return Err(self.error(
                    format!("bridges[{b}].between"),
                    "a bridge joins two grains, not a grain to itself",
                ));
            }
            let pair = [i.min(j), i.max(j)];
            listed.entry(pair).or_insert(b);
            pairs.push(pair);
        }
        pairs.sort_unstable();
        pairs.dedup();
        if pairs.is_empty() {
            return Ok(());
        }
        let law = &app.resources.params.capillary;
        let wet_mass: f64 = wet
            .iter()
            .map(|w| {
                app.world
                    .get::<&Grain>(w.entity)
                    .expect("a live grain")
                    .mass
            })
            .sum();
        let volume = law.bond_volume(wet_mass, pairs.len());
        let d_rupture = law.rupture_distance(volume);
        let id = |e: Entity| *app.world.get::<&BodyId>(e).expect("a live grain");
        let mut bridges = Vec::with_capacity(pairs.len());
        for pair in pairs {
            let (a, b) = (&wet[pair[0] as usize], &wet[pair[1] as usize]);
            let gap = a.gap(b);
            if gap > d_rupture {
                let key = match listed.get(&pair) {
                    Some(b) => format!("bridges[{b}].between"),
                    None => {
                        let k = if a.form_within >= b.form_within {
                            a.at[0]
                        } else {
                            b.at[0]
                        };
                        format!("grains[{k}].form_within")
                    }
                };
                return Err(self.error(
                    key,
                    format!(
                        "a pair {gap:e} m apart is beyond the rupture distance of its bridge, \
                         {d_rupture:e} m: it would break at once"
                    ),
                ));
            }
            let (ends, ids) = match (id(a.entity), id(b.entity)) {
                (i, j) if i.0 < j.0 => ([a.entity, b.entity], [i, j]),
                (i, j) => ([b.entity, a.entity], [j, i]),
            };
            bridges.push(Bridge {
                a: ends[0],
                b: ends[1],
                ids,
                volume,
                d_rupture,
                formed_at: 0.0,
            });
        }
        bridges.sort_by_key(Bridge::key);
        for bridge in bridges {
            app.world.spawn((bridge,));
        }
        Ok(())
    }

    fn spawn_wall(&self, app: &mut App, k: usize, wall: &WallSpec) -> Result<(), ScenarioError> {
        use parry::shape::SharedShape;
        let key = format!("wall[{k}].shape");
        let (shape, position) = match &wall.shape {
            ShapeSpec::Plane(PlaneShape { point, normal }) => {
                let n = self.finite(&format!("{key}.normal"), *normal)?;
                if n.length() == 0.0 {
                    return Err(self.error(format!("{key}.normal"), "must not be zero"));
                }
                (
                    SharedShape::halfspace(n.normalize()).into(),
                    self.finite(&format!("{key}.point"), *point)?,
                )
            }
            ShapeSpec::Segment(SegmentShape { a, b }) => {
                let (a, b) = (
                    self.finite(&format!("{key}.a"), *a)?,
                    self.finite(&format!("{key}.b"), *b)?,
                );
                if a == b {
                    return Err(self.error(format!("{key}.b"), "the segment's two ends coincide"));
                }
                (SharedShape::segment(a, b).into(), Vector::ZERO)
            }
            ShapeSpec::Box(BoxShape {
                center,
                half_extents,
            }) => {
                let h = *half_extents;
                for d in 0..DIM {
                    self.positive(&format!("{key}.half_extents"), h[d])?;
                }
                (cuboid(h), self.finite(&format!("{key}.center"), *center)?)
            }
            ShapeSpec::Cylinder(CylinderShape {
                center,
                radius,
                height,
            }) => {
                self.positive(&format!("{key}.radius"), *radius)?;
                self.positive(&format!("{key}.height"), *height)?;
                (
                    WallShape::Enclosure {
                        radius: *radius,
                        half_height: 0.5 * height,
                    },
                    self.finite(&format!("{key}.center"), *center)?,
                )
            }
            ShapeSpec::Mesh(MeshShape { vertices, indices }) => {
                for (v, x) in vertices.iter().enumerate() {
                    self.finite(&format!("{key}.vertices[{v}]"), *x)?;
                }
                (self.mesh(&key, vertices, indices)?, Vector::ZERO)
            }
        };
        let material = self.material(
            &format!("wall[{k}].material"),
            &app.resources.materials,
            &wall.material,
        )?;
        let entity = app.spawn_wall(shape, material, position, IDENTITY);
        if let Some(motion) = self.motion(k, wall)? {
            app.world
                .insert_one(entity, motion)
                .expect("the wall was just spawned");
        }
        Ok(())
    }

    /// The fixed grains of wall `k`'s `rough_floor`, if it has one, checked against the walls
    /// and added to `placed`.
    fn spawn_rough_floor(
        &self,
        app: &mut App,
        placed: &mut Placed,
        k: usize,
        wall: &WallSpec,
    ) -> Result<(), ScenarioError> {
        let Some(rough) = &wall.rough_floor else {
            return Ok(());
        };
        let key = format!("wall[{k}].rough_floor");
        let ShapeSpec::Box(BoxShape {
            center,
            half_extents,
        }) = &wall.shape
        else {
            return Err(self.error(key, "a rough floor lines the top face of a `box` wall"));
        };
        self.radius_range(&key, &rough.radius)?;
        let [r_min, r_max] = rough.radius;
        let (mut min, max) = (*center - *half_extents, *center + *half_extents);
        min[DIM - 1] = max[DIM - 1];
        // counted before they are laid out, as a lattice fill's
        let count = (0..DIM - 1).fold(1.0, |n, d| n * ((max[d] - min[d]) / (2.0 * r_max)).floor());
        if count > MAX_GRAINS as f64 {
            return Err(self.error(
                format!("{key}.radius"),
                format!("more than {MAX_GRAINS} grains ({MAX_GRAINS_WHY})"),
            ));
        }
        let seed = rough.seed.unwrap_or(self.seed);
        let material = self.material(
            &format!("wall[{k}].material"),
            &app.resources.materials,
            &wall.material,
        )?;
        let layer = rough_layer(min, max, r_min, r_max, seed);
        if layer.is_empty() {
            return Err(self.error(format!("{key}.radius"), "the face is narrower than a grain"));
        }
        for (g, (position, radius)) in layer.into_iter().enumerate() {
            self.check_walls(app, &key, position, radius)?;
            placed.add(position, radius, format!("{key}'s grain {g}"));
            let grain = app.spawn_grain(GrainSpec {
                position,
                radius,
                material,
                velocity: Vector::ZERO,
            });
            app.world.insert_one(grain, Fixed).expect("a live grain");
        }
        Ok(())
    }

    /// The motion of wall `k`, checked: its `lift` or its `motion` (not both), and its
    /// `remove_at`; `None` for a fixed wall.
    fn motion(&self, k: usize, wall: &WallSpec) -> Result<Option<Motion>, ScenarioError> {
        let key = format!("wall[{k}]");
        let mut motion = match (&wall.lift, &wall.motion) {
            (Some(_), Some(_)) => {
                return Err(self.error(
                    format!("{key}.motion"),
                    "give `lift` (a constant lift) or `motion`, not both",
                ));
            }
            (Some(lift), None) => {
                let velocity = self.speed(&format!("{key}.lift.velocity"), lift.velocity)?;
                self.non_negative(&format!("{key}.lift.start"), lift.start)?;
                Motion::lift(velocity, lift.start)
            }
            (None, Some(pieces)) => Motion {
                pieces: self.programme(&key, pieces)?,
                remove_at: None,
                remove_when_clear: false,
            },
            (None, None) if wall.remove_at.is_some() => Motion {
                pieces: Vec::new(),
                remove_at: None,
                remove_when_clear: false,
            },
            (None, None) => return Ok(None),
        };
        if let Some(at) = wall.remove_at {
            self.non_negative(&format!("{key}.remove_at"), at)?;
            motion.remove_at = Some(at);
        }
        Ok(Some(motion))
    }

    /// The pieces of the `motion` of the wall or grain set at `key`, checked: in time order,
    /// apart, each ending after it starts, only the last without an end.
    fn programme(
        &self,
        key: &str,
        pieces: &[MotionSpec],
    ) -> Result<Vec<MotionPiece>, ScenarioError> {
        let mut checked: Vec<MotionPiece> = Vec::with_capacity(pieces.len());
        for (p, piece) in pieces.iter().enumerate() {
            let at = format!("{key}.motion[{p}]");
            self.non_negative(&format!("{at}.start"), piece.start)?;
            if let Some(before) = checked.last()
                && piece.start < before.end
            {
                let end = before.end;
                return Err(self.error(
                    format!("{at}.start"),
                    format!(
                        "{} s is before the end of the piece before it ({end} s): \
                         pieces come in time order, apart",
                        piece.start
                    ),
                ));
            }
            let end = piece.end.unwrap_or(f64::INFINITY);
            if end.is_nan() || end <= piece.start {
                return Err(self.error(
                    format!("{at}.end"),
                    format!("must be after its start ({} s), not {end}", piece.start),
                ));
            }
            let spin = piece.angular_velocity;
            if !ang_norm2(spin).is_finite() {
                return Err(self.error(format!("{at}.angular_velocity"), "must be finite"));
            }
            checked.push(MotionPiece {
                start: piece.start,
                end,
                velocity: self.speed(&format!("{at}.velocity"), piece.velocity)?,
                angular_velocity: spin,
            });
        }
        Ok(checked)
    }

    fn mesh(
        &self,
        key: &str,
        vertices: &[Vector],
        indices: &[Vec<u32>],
    ) -> Result<WallShape, ScenarioError> {
        if indices.is_empty() {
            let simplex = if DIM == 2 { "segment" } else { "triangle" };
            return Err(self.error(
                format!("{key}.indices"),
                format!("a mesh needs at least one {simplex}"),
            ));
        }
        let mut simplices = Vec::with_capacity(indices.len());
        for (k, s) in indices.iter().enumerate() {
            let simplex: [u32; DIM] = s.as_slice().try_into().map_err(|_| {
                self.error(
                    format!("{key}.indices[{k}]"),
                    format!("needs {DIM} vertex indices, not {}", s.len()),
                )
            })?;
            if let Some(&bad) = simplex.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(self.error(
                    format!("{key}.indices[{k}]"),
                    format!("vertex {bad} does not exist"),
                ));
            }
            simplices.push(simplex);
        }
        mesh_shape(vertices.to_vec(), simplices).map_err(|m| self.error(key, m))
    }

    /// `(position, radius, velocity)` of each grain of a set.
    fn fill(
        &self,
        key: &str,
        fill: &FillSpec,
    ) -> Result<Vec<(Vector, f64, Vector)>, ScenarioError> {
        let key = format!("{key}.fill");
        let region = |min: Vector, max: Vector| -> Result<Region, ScenarioError> {
            let (min, max) = (
                self.finite(&format!("{key}.min"), min)?,
                self.finite(&format!("{key}.max"), max)?,
            );
            if (0..DIM).any(|d| max[d] <= min[d]) {
                return Err(
                    self.error(format!("{key}.max"), "must be above `min` along every axis")
                );
            }
            Ok(Region { min, max })
        };
        match fill {
            FillSpec::List(ListFill { grains }) if grains.is_empty() => {
                Err(self.error(format!("{key}.grains"), "lists no grain"))
            }
            FillSpec::List(ListFill { grains }) => grains
                .iter()
                .enumerate()
                .map(|(k, g)| {
                    let at = format!("{key}.grains[{k}]");
                    self.positive(&format!("{at}.radius"), g.radius)?;
                    let x = self.finite(&format!("{at}.position"), g.position)?;
                    let v = self.speed(&format!("{at}.velocity"), g.velocity)?;
                    Ok((x, g.radius, v))
                })
                .collect(),
            FillSpec::Random(RandomFill {
                min,
                max,
                count,
                radius,
                seed,
            }) => {
                let region = region(*min, *max)?;
                self.radius_range(&key, radius)?;
                self.count(&key, *count)?;
                let grains = random_fill(
                    region,
                    *count,
                    radius[0],
                    radius[1],
                    seed.unwrap_or(self.seed),
                )
                .map_err(|e| self.error(&key, e.to_string()))?;
                Ok(grains
                    .into_iter()
                    .map(|(x, r)| (x, r, Vector::ZERO))
                    .collect())
            }
            FillSpec::Deposit(DepositFill {
                base,
                width,
                within,
                count,
                radius,
                seed,
            }) => {
                let (base, width) = match (within, base, width) {
                    (Some(name), None, None) => self.enclosure_named(&key, name)?,
                    (None, Some(base), Some(width)) => (*base, *width),
                    (Some(_), _, _) => {
                        return Err(self.error(
                            format!("{key}.within"),
                            "give `within` or `base` and `width`, not both",
                        ));
                    }
                    (None, _, _) => {
                        return Err(self.error(
                            format!("{key}.base"),
                            "a deposit needs `base` and `width`, or `within` (a cylinder wall's name)",
                        ));
                    }
                };
                let base = self.finite(&format!("{key}.base"), base)?;
                self.positive(&format!("{key}.width"), width)?;
                self.radius_range(&key, radius)?;
                self.count(&key, *count)?;
                let enclosure = Enclosure { base, width };
                let grains = deposit(
                    enclosure,
                    *count,
                    radius[0],
                    radius[1],
                    seed.unwrap_or(self.seed),
                )
                .ok_or_else(|| {
                    self.error(
                        format!("{key}.width"),
                        format!(
                            "{width} m is not wider than a grain of {} m",
                            2.0 * radius[1]
                        ),
                    )
                })?;
                Ok(grains
                    .into_iter()
                    .map(|(x, r)| (x, r, Vector::ZERO))
                    .collect())
            }
            FillSpec::Lattice(LatticeFill {
                min,
                max,
                radius,
                spacing,
            }) => {
                let region = region(*min, *max)?;
                self.positive(&format!("{key}.radius"), *radius)?;
                if !(spacing.is_finite() && *spacing >= 2.0 * radius) {
                    return Err(
                        self.error(format!("{key}.spacing"), "must be at least the diameter")
                    );
                }
                // counted before the lattice is laid out: a box of a million spacings a side
                // would not fit in memory
                let sites: f64 = (0..DIM)
                    .map(|d| ((region.max[d] - region.min[d]) / spacing).floor() + 1.0)
                    .product();
                if sites > MAX_GRAINS as f64 {
                    return Err(self.error(
                        format!("{key}.spacing"),
                        format!("the box holds about {sites:e} sites, more than {MAX_GRAINS} grains ({MAX_GRAINS_WHY})"),
                    ));
                }
                let grains = lattice_fill(region, *radius, *spacing);
                if grains.is_empty() {
                    return Err(self.error(
                        format!("{key}.max"),
                        format!("the box holds no grain of radius {radius} m"),
                    ));
                }
                Ok(grains
                    .into_iter()
                    .map(|(x, r)| (x, r, Vector::ZERO))
                    .collect())
            }
        }
    }

    /// Checks a fill's grain count.
    fn count(&self, key: &str, count: usize) -> Result<(), ScenarioError> {
        let key = format!("{key}.count");
        match count {
            0 => Err(self.error(key, "must be at least 1")),
            n if n > MAX_GRAINS => Err(self.error(
                key,
                format!("{n} is more than {MAX_GRAINS} grains ({MAX_GRAINS_WHY})"),
            )),
            _ => Ok(()),
        }
    }

    /// What is legal but unusual in the scenario, each as `key: why`: the run goes on.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.walls.is_empty() {
            warnings.push("wall: no walls: the grains fall freely".to_owned());
        }
        let frictions = std::iter::once(("default_friction".to_owned(), self.default_friction))
            .chain(
                (self.friction.iter().enumerate())
                    .map(|(k, f)| (format!("friction[{k}].mu"), f.mu)),
            );
        for (key, mu) in frictions {
            if mu > UNUSUAL_FRICTION {
                warnings.push(format!(
                    "{key}: {mu} is an unusual Coulomb coefficient (sand's is 0.3 to 0.8)"
                ));
            }
        }
        warnings
    }

    /// Checks a `[smallest, largest]` radius range.
    fn radius_range(&self, key: &str, radius: &[f64; 2]) -> Result<(), ScenarioError> {
        self.positive(&format!("{key}.radius"), radius[0])?;
        self.positive(&format!("{key}.radius"), radius[1])?;
        if radius[1] < radius[0] {
            return Err(self.error(format!("{key}.radius"), "must be [smallest, largest]"));
        }
        Ok(())
    }

    /// Refuses a grain that overlaps a wall at start.
    fn check_walls(&self, app: &App, key: &str, x: Vector, r: f64) -> Result<(), ScenarioError> {
        let mut walls = app
            .world
            .query::<(&crate::Wall, &crate::Position, &crate::Orientation)>();
        for (wall, p, q) in walls.iter() {
            if let Some(c) = wall.shape.contact(&pose(p.0, q.0), x, r)
                && c.gap < -START_OVERLAP_TOLERANCE * r
            {
                return Err(self.error(
                    key,
                    format!(
                        "the grain at {x} (radius {r}) overlaps a wall by {:e} m",
                        -c.gap
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl From<parry::shape::SharedShape> for WallShape {
    fn from(shape: parry::shape::SharedShape) -> Self {
        WallShape::Shape(shape)
    }
}

#[cfg(feature = "dim2")]
fn cuboid(h: Vector) -> WallShape {
    parry::shape::SharedShape::cuboid(h.x, h.y).into()
}
#[cfg(feature = "dim3")]
fn cuboid(h: Vector) -> WallShape {
    parry::shape::SharedShape::cuboid(h.x, h.y, h.z).into()
}

#[cfg(feature = "dim2")]
fn mesh_shape(vertices: Vec<Vector>, segments: Vec<[u32; 2]>) -> Result<WallShape, String> {
    Ok(parry::shape::SharedShape::polyline(vertices, Some(segments)).into())
}
#[cfg(feature = "dim3")]
fn mesh_shape(vertices: Vec<Vector>, triangles: Vec<[u32; 3]>) -> Result<WallShape, String> {
    parry::shape::SharedShape::trimesh(vertices, triangles)
        .map(WallShape::from)
        .map_err(|e| format!("not a valid triangle mesh: {e:?}"))
}

/// The error of a file that is not TOML or does not fit the schema: the key's full path
/// (`grains[0].fill.count`, `gravity[1]`) and line, and for an unknown key or kind the known
/// one it is a typo of, if any.
fn parse_error(text: &str, file: &Path, path: &str, error: &toml::de::Error) -> ScenarioError {
    let line_of = |at: usize| text[..at.min(text.len())].matches('\n').count() + 1;
    let span = error.span();
    let spelt = span.clone().and_then(|s| text.get(s)).unwrap_or("").trim();
    let mut message = error.message().trim_end().to_owned();
    let mut key = if path.is_empty() || path == "." {
        // a syntax error: before the schema, so no path; the span is the key at fault
        spelt.trim_matches(['[', ']', '"']).to_owned()
    } else {
        path.to_owned()
    };
    // within a tagged table ([`tagged`]): its own path comes first in the message
    if let Some((inner, rest)) = message
        .strip_prefix(INNER_AT)
        .and_then(|m| m.split_once("`: "))
    {
        if inner != "." {
            key = format!("{key}.{inner}");
        }
        message = rest.to_owned();
    }
    let key = if key.is_empty() {
        "(document)".to_owned()
    } else {
        key
    };
    if message == "duplicate key" {
        let first = span
            .as_ref()
            .and_then(|s| first_line_of(text, spelt, s.start));
        message = match first {
            Some(first) => format!("duplicate key `{key}`, first set at line {first}"),
            None => format!("duplicate key `{key}`"),
        };
    }
    if let Some(guess) = did_you_mean(&message) {
        message = format!("{message}; did you mean `{guess}`?");
    }
    ScenarioError {
        file: file.to_owned(),
        key: match span {
            Some(span) => format!("{key} (line {})", line_of(span.start)),
            None => key,
        },
        message,
    }
}

/// The line of the first line before byte `before` that sets `key` (`key = ...`) or opens
/// it as a table (`[key]`).
fn first_line_of(text: &str, key: &str, before: usize) -> Option<usize> {
    let name = key.trim_matches(['[', ']', '"']);
    text[..before.min(text.len())]
        .lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(name)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
                || l.trim_end().trim_matches(['[', ']']) == name
        })
        .map(|k| k + 1)
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" (or "unknown variant"), the
/// expected name within two edits of `x`.
fn did_you_mean(message: &str) -> Option<&str> {
    if !message.starts_with("unknown") {
        return None;
    }
    let mut quoted = message.split('`').skip(1).step_by(2);
    let given = quoted.next()?;
    quoted
        .map(|known| (strsim::levenshtein(given, known), known))
        .filter(|&(d, _)| d <= 2)
        .min()
        .map(|(_, known)| known)
}

/// A wet grain of the file, for the bridges at the start.
struct WetGrain {
    entity: Entity,
    position: Vector,
    radius: f64,
    /// Its set's `form_within` (0 without).
    form_within: f64,
    /// `[set, index]`: its place in the file.
    at: [usize; 2],
}

impl WetGrain {
    /// The gap between the two grains (m).
    fn gap(&self, other: &WetGrain) -> f64 {
        self.position.distance(other.position) - self.radius - other.radius
    }
}

/// The grains placed so far, in a hash grid of cells as wide as the largest grain's diameter,
/// to refuse a listed grain that overlaps one of them.
#[derive(Default)]
struct Placed {
    grains: Vec<(Vector, f64, String)>,
    /// Only grains added with the cell size that the largest radius so far gave.
    cells: rustc_hash::FxHashMap<[i64; DIM], Vec<u32>>,
    cell: f64,
}

impl Placed {
    /// The cell of `x`.
    fn cell_of(&self, x: Vector) -> [i64; DIM] {
        std::array::from_fn(|d| (x[d] / self.cell).floor() as i64)
    }

    fn add(&mut self, x: Vector, r: f64, name: String) {
        if 2.0 * r > self.cell {
            // a larger grain: cells twice as wide, every grain again
            self.cell = 4.0 * r;
            self.cells.clear();
            for k in 0..self.grains.len() {
                let c = self.cell_of(self.grains[k].0);
                self.cells.entry(c).or_default().push(k as u32);
            }
        }
        let c = self.cell_of(x);
        self.cells
            .entry(c)
            .or_default()
            .push(self.grains.len() as u32);
        self.grains.push((x, r, name));
    }

    /// The name of a placed grain that `x`, of radius `r`, overlaps, if any.
    fn overlapping(&self, x: Vector, r: f64) -> Option<&str> {
        if self.grains.is_empty() {
            return None;
        }
        // a grain wider than the cells reaches further
        let reach = ((2.0 * r / self.cell).ceil() as i64).max(1);
        let centre = self.cell_of(x);
        let offsets = (0..DIM).fold(vec![[0i64; DIM]], |acc, d| {
            acc.into_iter()
                .flat_map(|o| {
                    (-reach..=reach).map(move |k| {
                        let mut o = o;
                        o[d] = k;
                        o
                    })
                })
                .collect()
        });
        offsets.into_iter().find_map(|o| {
            // saturating: a grain placed absurdly far (a mutated file) lands in the last cell
            let c = std::array::from_fn(|d| centre[d].saturating_add(o[d]));
            self.cells.get(&c)?.iter().find_map(|&k| {
                let (y, s, name) = &self.grains[k as usize];
                (x.distance(*y) < (r + s) * (1.0 - START_OVERLAP_TOLERANCE))
                    .then_some(name.as_str())
            })
        })
    }
}
