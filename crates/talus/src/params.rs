//! Simulation parameters: every field documents its meaning, unit and default.

use crate::capillary::CapillaryParams;
use crate::invalid::Invalid;
use crate::math::{DIM, UP, Vector};
use crate::measure::MeasureParams;
use serde::{Deserialize, Serialize};

/// How a grain's mass and rotational inertia follow from its radius and density.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MassModel {
    /// `m = 4/3 pi rho r^3`, `J = 2/5 m r^2` (3D, and the 2D default: a planar monolayer of
    /// spheres, which keeps the capillary Bond number of the 2D cut equal to the 3D one).
    #[default]
    Sphere,
    /// 2D only: per metre of depth, `m = pi rho r^2`, `J = m r^2 / 2`.
    Disc,
}

impl MassModel {
    /// Mass (kg) and moment of inertia (kg m^2) of a grain of radius `r` (m) and density `rho`
    /// (kg/m^3).
    pub fn mass_inertia(self, r: f64, rho: f64) -> (f64, f64) {
        use std::f64::consts::PI;
        match self {
            MassModel::Sphere => {
                let m = 4.0 / 3.0 * PI * rho * r.powi(3);
                (m, 0.4 * m * r * r)
            }
            MassModel::Disc => {
                let m = PI * rho * r * r;
                (m, 0.5 * m * r * r)
            }
        }
    }
}

/// Settings of the non-smooth contact solver (`model.md` sections 2 and 4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverParams {
    /// Weight of the end-of-step velocity in the position update, in [0.5, 1]. Default 0.5.
    pub theta: f64,
    /// Convergence threshold of the NLGS on the relative change of the impulses over a sweep,
    /// in both the quadratic-mean and the max norm. Default 1e-4 (the usual LMGC90 setting).
    pub tol: f64,
    /// When set (m), the NLGS stops instead when no contact's velocity correction over a
    /// sweep moves its end-of-step gap by more than this (MigFlow's criterion, which the
    /// presets use with 1e-3 r_min); `tol` is then not used. Default: not set.
    pub displacement_tol: Option<f64>,
    /// An acceleration of the sweeps: `"none"` (the default) or `"nncg"`, the nonsmooth
    /// nonlinear conjugate gradient over full sweeps of every contact (in place of the active
    /// set where `displacement_tol` is set, which then stops the sweeps when no grain's surface
    /// velocity changes by more than `displacement_tol / dt` over one). NNCG needs fewer
    /// sweeps in deep piles and runs on one thread (docs/numerics.md).
    pub acceleration: Acceleration,
    /// The largest overlap a converged step may add (m): a solve that meets `tol` or
    /// `displacement_tol` goes on sweeping while a contact's end-of-step gap, on top of the
    /// overlap it started the step with (which the push-out removes down to half
    /// `overlap_tol`), is below `-overlap_tol`. Default: 1e-3 of the smallest grain radius.
    pub overlap_tol: Option<f64>,
    /// Largest number of NLGS sweeps in a step. Default 2000.
    pub max_iter: u32,
    /// Detection margin (m) added to the gap below which a pair enters the contact problem,
    /// on top of the distance the pair can close within the step. Default 1e-5 m.
    pub alert_distance: f64,
    /// Largest speed (m/s) at which a residual overlap is pushed out: overlap beyond a slop of
    /// half `overlap_tol` is removed at a bounded rate, by a position correction, so that no
    /// kinetic energy is injected into a pile at rest. Default 1e-4 m/s.
    pub max_push_speed: f64,
    /// Largest distance a body may travel in one step, in smallest grain radii: a faster step
    /// is done as sub-steps, each with its own contact geometry. Default 0.5.
    pub max_step_travel: f64,
}

/// An acceleration of the NLGS sweeps ([`SolverParams::acceleration`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Acceleration {
    /// Plain sweeps (the active set where `displacement_tol` is set).
    #[default]
    None,
    /// The nonsmooth nonlinear conjugate gradient over full sweeps.
    Nncg,
}

/// The default of [`SolverParams::overlap_tol`], in smallest grain radii.
pub const OVERLAP_TOL_REL: f64 = 1e-3;

impl SolverParams {
    /// Checks the settings: `theta` in [0.5, 1], tolerances, speeds and travel positive, at
    /// least one sweep.
    pub fn check(&self) -> Result<(), Invalid> {
        let theta = self.theta;
        Invalid::unless((0.5..=1.0).contains(&theta), "theta", || {
            format!("must be in [0.5, 1], not {theta}")
        })?;
        Invalid::positive("tol", self.tol)?;
        if let Some(tol) = self.displacement_tol {
            Invalid::positive("displacement_tol", tol)?;
        }
        if let Some(tol) = self.overlap_tol {
            Invalid::positive("overlap_tol", tol)?;
        }
        Invalid::non_negative("alert_distance", self.alert_distance)?;
        Invalid::positive("max_push_speed", self.max_push_speed)?;
        Invalid::positive("max_step_travel", self.max_step_travel)?;
        Invalid::unless(self.max_iter > 0, "max_iter", || {
            "must be at least 1".into()
        })
    }
}

impl Default for SolverParams {
    fn default() -> Self {
        SolverParams {
            theta: 0.5,
            tol: 1e-4,
            displacement_tol: None,
            acceleration: Acceleration::None,
            overlap_tol: None,
            max_iter: 2000,
            alert_distance: 1e-5,
            max_push_speed: 1e-4,
            max_step_travel: 0.5,
        }
    }
}

/// An axis-aligned box that grains must stay in (m): a grain whose centre leaves it (off the
/// edge of the floor) is removed and counted.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Lower corner (m).
    #[serde(deserialize_with = "crate::math::vector")]
    pub min: Vector,
    /// Upper corner (m).
    #[serde(deserialize_with = "crate::math::vector")]
    pub max: Vector,
}

impl Domain {
    /// Checks the corners: finite, `max` above `min` along every axis.
    pub fn check(&self) -> Result<(), Invalid> {
        Invalid::finite("min", self.min)?;
        Invalid::finite("max", self.max)?;
        let ordered = (0..DIM).all(|d| self.max[d] > self.min[d]);
        Invalid::unless(ordered, "max", || {
            "must be above `min` along every axis".into()
        })
    }

    /// Whether `x` is inside.
    pub fn contains(&self, x: Vector) -> bool {
        x.cmpge(self.min).all() && x.cmple(self.max).all()
    }
}

/// How the deposit settles before the experiment starts (`model.md` section 6).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SettleParams {
    /// The grains are at rest once their root-mean-square speed `sqrt(2 E_k / M)` (rotation
    /// included in `E_k`) is below this (m/s). Default 1e-3 m/s.
    pub speed: f64,
    /// Simulated time after which a deposit still moving is an error (s). Default 1 s.
    pub max_time: f64,
}

impl SettleParams {
    /// Checks the settings: positive.
    pub fn check(&self) -> Result<(), Invalid> {
        Invalid::positive("speed", self.speed)?;
        Invalid::positive("max_time", self.max_time)
    }
}

impl Default for SettleParams {
    fn default() -> Self {
        SettleParams {
            speed: 1e-3,
            max_time: 1.0,
        }
    }
}

/// Global parameters of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Gravitational acceleration (m/s^2). Default 9.81 m/s^2 downwards.
    pub gravity: Vector,
    /// Time step (s). Default 1e-4 s.
    pub dt: f64,
    /// Solver settings.
    pub solver: SolverParams,
    /// Mass model of the grains. Default [`MassModel::Sphere`].
    pub mass_model: MassModel,
    /// Capillary bridges between wet grains. Default [`CapillaryParams::default`].
    pub capillary: CapillaryParams,
    /// How and how often the pile is measured.
    pub measure: MeasureParams,
    /// Where grains must stay. Default: everywhere.
    pub domain: Option<Domain>,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            gravity: -9.81 * UP,
            dt: 1e-4,
            solver: SolverParams::default(),
            mass_model: MassModel::Sphere,
            capillary: CapillaryParams::default(),
            measure: MeasureParams::default(),
            domain: None,
        }
    }
}
