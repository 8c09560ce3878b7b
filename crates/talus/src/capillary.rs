//! Richefeu's capillary law between wet grains (`model.md` section 5), as pure functions.
//!
//! ```text
//! f_c(g) = -F0                  for g <= 0
//! f_c(g) = -F0 exp(-g / lambda) for 0 <= g <= d_rupture
//! f_c(g) = 0                    for g >  d_rupture
//! F0        = 2 pi sqrt(R_i R_j) gamma cos(theta_c)
//! d_rupture = (1 + theta_c / 2) V^(1/3)
//! lambda    = 0.9 h(r) sqrt(V (R_i + R_j) / (2 R_i R_j)),  h(r) = r^e,  r = max(R_i/R_j, R_j/R_i)
//! ```
//!
//! The published law has `e = -1/2`; the paper prints `e = +1/2`. They agree for equal radii.

use crate::invalid::Invalid;
use serde::{Deserialize, Serialize};

/// Density of water (kg/m^3), to turn a water content (a mass ratio) into a volume.
pub const WATER_DENSITY: f64 = 1000.0;

/// How much liquid a new bridge holds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BridgeVolume {
    /// Every bridge holds this volume (m^3).
    Absolute(f64),
    /// The water content `w` (mass of water / mass of the wet grains, dimensionless), shared
    /// evenly over the bonds (Richefeu's choice): a bridge formed in a step holds
    /// `V = w M / (rho_water N_b)`, with `M` the mass of the wet grains and `N_b` the number
    /// of bridges that exist once the step's ruptures and formations are applied (it counts
    /// the new bridges). The volume is fixed when the bridge forms; the water of a broken
    /// bridge is not handed to the others. Wetting a formed packing (Richefeu's procedure)
    /// gives all its contacts the same share in the first step; grains wet while they settle
    /// give the first bridges a larger share.
    WaterContent(f64),
}

/// Parameters of the capillary bridges between wet grains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CapillaryParams {
    /// Surface tension of the liquid, `gamma` (N/m). Default 0.0728 N/m (water at 20 C).
    pub surface_tension: f64,
    /// Contact angle of the liquid on the grains, `theta_c` (rad). Default 0 (water on quartz).
    pub contact_angle: f64,
    /// Liquid volume of a new bridge. Default a water content of 0.01.
    pub volume: BridgeVolume,
    /// Exponent `e` of the radius ratio in `h(r) = r^e` of the decay length (dimensionless).
    /// Default -1/2, the published law; +1/2 reproduces the paper's printed formula.
    pub decay_exponent: f64,
    /// Whether a wet grain touching a wall forms a bridge with it. Default false (the paper
    /// has none). The law then takes the wall's radius equal to the grain's (its mirror
    /// image across the wall), since `sqrt(R_i R_j)` has no finite limit for a flat wall.
    pub wall_bridges: bool,
}

impl Default for CapillaryParams {
    fn default() -> Self {
        CapillaryParams {
            surface_tension: 0.0728,
            contact_angle: 0.0,
            volume: BridgeVolume::WaterContent(0.01),
            decay_exponent: -0.5,
            wall_bridges: false,
        }
    }
}

impl CapillaryParams {
    /// Checks the settings: a non-negative surface tension, a contact angle in [0, pi/2], a
    /// finite decay exponent, a positive volume.
    pub fn check(&self) -> Result<(), Invalid> {
        Invalid::non_negative("surface_tension", self.surface_tension)?;
        let angle = self.contact_angle;
        Invalid::unless(
            (0.0..=std::f64::consts::FRAC_PI_2).contains(&angle),
            "contact_angle",
            || format!("must be in [0, pi/2] rad, not {angle}"),
        )?;
        Invalid::unless(self.decay_exponent.is_finite(), "decay_exponent", || {
            "must be finite".into()
        })?;
        match self.volume {
            BridgeVolume::Absolute(v) => Invalid::positive("volume.absolute", v),
            BridgeVolume::WaterContent(w) => Invalid::positive("volume.water_content", w),
        }
    }

    /// `F0 = 2 pi sqrt(R_i R_j) gamma cos(theta_c)` (N): the attraction of grains of radii
    /// `r_i`, `r_j` (m) in contact.
    pub fn max_force(&self, r_i: f64, r_j: f64) -> f64 {
        std::f64::consts::TAU * (r_i * r_j).sqrt() * self.surface_tension * self.contact_angle.cos()
    }

    /// The decay length `lambda` (m) of a bridge of `volume` (m^3) between grains of radii
    /// `r_i`, `r_j` (m).
    pub fn decay_length(&self, r_i: f64, r_j: f64, volume: f64) -> f64 {
        let ratio = (r_i / r_j).max(r_j / r_i);
        0.9 * ratio.powf(self.decay_exponent) * (volume * (r_i + r_j) / (2.0 * r_i * r_j)).sqrt()
    }

    /// The gap (m) beyond which a bridge of `volume` (m^3) breaks:
    /// `d_rupture = (1 + theta_c / 2) V^(1/3)`.
    pub fn rupture_distance(&self, volume: f64) -> f64 {
        (1.0 + 0.5 * self.contact_angle) * volume.cbrt()
    }

    /// The capillary force `f_c(g)` (N, <= 0: attractive) of a bridge of `volume` (m^3)
    /// between grains of radii `r_i`, `r_j` (m) at `gap` (m).
    pub fn force(&self, r_i: f64, r_j: f64, volume: f64, gap: f64) -> f64 {
        if gap > self.rupture_distance(volume) {
            0.0
        } else {
            -self.max_force(r_i, r_j) * (-gap.max(0.0) / self.decay_length(r_i, r_j, volume)).exp()
        }
    }

    /// The volume (m^3) of a bridge formed when there are `bonds` bridges (counting it) over
    /// wet grains of total mass `wet_mass` (kg); see [`BridgeVolume`].
    pub fn bond_volume(&self, wet_mass: f64, bonds: usize) -> f64 {
        match self.volume {
            BridgeVolume::Absolute(v) => v,
            BridgeVolume::WaterContent(w) => w * wet_mass / (WATER_DENSITY * bonds.max(1) as f64),
        }
    }
}
