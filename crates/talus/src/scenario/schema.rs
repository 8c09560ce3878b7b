//! The schema of a scenario file: the types it is read into, each key checked by the parser.

use crate::math::{AngVector, COMPONENTS, DIM, Vector, vector};
use crate::params::Params;
use serde::Deserialize;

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

pub(super) fn default_seed() -> u64 {
    1
}

pub(super) fn default_gravity() -> Vector {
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
pub(super) const INNER_AT: &str = "at `";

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
            pub(super) fn values(&self) -> impl Iterator<Item = (&'static str, Expected)> {
                [$((stringify!($name), self.$name)),*]
                    .into_iter()
                    .filter_map(|(name, e)| Some((name, e?)))
            }
        }
    };
}

/// Calls the macro `$then` with the names of the scalar `final.*` values of `summary.json`
/// (`output::FinalState`), those an `[expect]` table may check: the one list of them (a test
/// of `output::summary` checks it against the summary's fields).
macro_rules! with_final_values {
    ($then:ident) => {
        $then! {
            time_s,
            kinetic_energy_j,
            angle_left_fit_deg,
            angle_right_fit_deg,
            angle_left_extreme_deg,
            angle_right_extreme_deg,
            angle_left_flank_deg,
            angle_right_flank_deg,
            angle_sectors_flank_mean_deg,
            height_m,
            packing_fraction,
            coordination,
            bridges_per_grain,
            anisotropy,
            grains_lost,
        }
    };
}
#[cfg(test)]
pub(crate) use with_final_values;

with_final_values!(expectations);

/// The name of the rule [`Expectations::angles_agree_deg`] among [`Scenario::expectations`]:
/// its value is 0, the difference of the fitted angles.
pub const ANGLES_AGREE: &str = "angles_agree_deg";
