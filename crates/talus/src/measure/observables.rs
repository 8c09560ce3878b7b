//! Everything the measurement system records of a pile at one time, from plain data.

use super::{
    ContactSample, DEFAULT_SECTORS, Flank, bulk_packing_fraction, coordination, fabrics, flanks,
    force_stats, pile_geometry, pile_grains, probe_packing_fraction, repose_angles,
};
use crate::invalid::Invalid;
use crate::math::{UP, Vector, radial};
use serde::{Deserialize, Serialize};

/// How the pile is measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeasureParams {
    /// Interval between two full measurements (s); the kinetic energy is measured every step.
    /// Default 0.05 s.
    pub interval: f64,
    /// Half-width (m) of the band around the axis where the pile's top grain is looked for
    /// (MigFlow uses half the enclosure's width). Default 5 mm.
    pub axis_half_width: f64,
    /// Azimuthal sectors of the 3D angle measurement. Default 8.
    pub sectors: usize,
    /// Half-size (m) of the probe box of the packing fraction, centred on the axis at a third
    /// of the pile's height. Default 2 mm.
    pub probe_half_size: f64,
}

impl MeasureParams {
    /// Checks the settings: positive lengths and interval, at least one sector.
    pub fn check(&self) -> Result<(), Invalid> {
        Invalid::positive("interval", self.interval)?;
        Invalid::positive("axis_half_width", self.axis_half_width)?;
        Invalid::positive("probe_half_size", self.probe_half_size)?;
        Invalid::unless(self.sectors > 0, "sectors", || "must be at least 1".into())
    }
}

impl Default for MeasureParams {
    fn default() -> Self {
        MeasureParams {
            interval: 0.05,
            axis_half_width: 5e-3,
            sectors: DEFAULT_SECTORS,
            probe_half_size: 2e-3,
        }
    }
}

/// The measurements of `model.md` section 7 at one time. Angles are in degrees, lengths in
/// metres; a quantity that the pile does not define yet (no slope on a side, no contact) is
/// NaN.
///
/// The angles come by three methods: `fit`, the least-squares line through the pile's
/// surface profile `h(s)` from 20 % to 80 % of the top-to-foot distance, and `extreme`, from
/// the top grain to the foot grain (MigFlow's two, on the force-carrying pile); `flank`, the
/// line through the free surface's crossings of 20 % to 80 % of its height, and `steepest`,
/// its steepest local slope (`flank.rs`: any grain, no force threshold; a standing block
/// reads near 90 degrees where the fit sees its flat top).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observables {
    /// Angle of repose left of the axis, by the surface fit.
    pub angle_left_fit_deg: f64,
    /// Angle of repose right of the axis, by the surface fit.
    pub angle_right_fit_deg: f64,
    /// Angle of repose left of the axis, by the extreme grains.
    pub angle_left_extreme_deg: f64,
    /// Angle of repose right of the axis, by the extreme grains.
    pub angle_right_extreme_deg: f64,
    /// Flank angle left of the axis.
    pub angle_left_flank_deg: f64,
    /// Flank angle right of the axis.
    pub angle_right_flank_deg: f64,
    /// Steepest local slope of the left flank.
    pub angle_left_steepest_deg: f64,
    /// Steepest local slope of the right flank.
    pub angle_right_steepest_deg: f64,
    /// 3D: mean of the sectors' fitted angles (NaN in 2D).
    pub angle_sectors_mean_deg: f64,
    /// 3D: standard deviation of the sectors' fitted angles (NaN in 2D).
    pub angle_sectors_std_deg: f64,
    /// 3D: mean of the sectors' flank angles (NaN in 2D).
    pub angle_sectors_flank_mean_deg: f64,
    /// 3D: standard deviation of the sectors' flank angles (NaN in 2D).
    pub angle_sectors_flank_std_deg: f64,
    /// Height of the free surface on the axis.
    pub height_m: f64,
    /// Signed horizontal position of the left foot (x in 2D), the outer edge of the left
    /// flank's farthest grain.
    pub foot_left_m: f64,
    /// Signed horizontal position of the right foot.
    pub foot_right_m: f64,
    /// The farther foot's distance from the axis.
    pub runout_m: f64,
    /// Packing fraction in the probe box.
    pub packing_probe: f64,
    /// Packing fraction of the whole pile.
    pub packing_fraction: f64,
    /// Force-carrying grain–grain contacts per grain of the pile.
    pub coordination: f64,
    /// The same without rattlers.
    pub coordination_no_rattlers: f64,
    /// Capillary bridges per grain of the pile.
    pub bridges_per_grain: f64,
    /// Anisotropy of the fabric of all force-carrying contacts.
    pub anisotropy: f64,
    /// Anisotropy of the strong contacts (force above the mean).
    pub anisotropy_strong: f64,
    /// Anisotropy of the weak contacts.
    pub anisotropy_weak: f64,
    /// Anisotropy of the bridges.
    pub anisotropy_bridges: f64,
    /// Mean normal force of the force-carrying contacts (N).
    pub force_mean_n: f64,
    /// Largest normal force (N).
    pub force_max_n: f64,
    /// Standard deviation of the normal forces (N).
    pub force_std_n: f64,
    /// Grains in the pile.
    pub pile_grains: usize,
}

impl Observables {
    /// The number of [`Observables::columns`].
    pub const COLUMNS: usize = 29;

    /// The names and values of the scalar measurements, in a fixed order (the columns of a
    /// time series).
    pub fn columns(&self) -> [(&'static str, f64); Self::COLUMNS] {
        [
            ("angle_left_fit_deg", self.angle_left_fit_deg),
            ("angle_right_fit_deg", self.angle_right_fit_deg),
            ("angle_left_extreme_deg", self.angle_left_extreme_deg),
            ("angle_right_extreme_deg", self.angle_right_extreme_deg),
            ("angle_left_flank_deg", self.angle_left_flank_deg),
            ("angle_right_flank_deg", self.angle_right_flank_deg),
            ("angle_left_steepest_deg", self.angle_left_steepest_deg),
            ("angle_right_steepest_deg", self.angle_right_steepest_deg),
            ("angle_sectors_mean_deg", self.angle_sectors_mean_deg),
            ("angle_sectors_std_deg", self.angle_sectors_std_deg),
            (
                "angle_sectors_flank_mean_deg",
                self.angle_sectors_flank_mean_deg,
            ),
            (
                "angle_sectors_flank_std_deg",
                self.angle_sectors_flank_std_deg,
            ),
            ("height_m", self.height_m),
            ("foot_left_m", self.foot_left_m),
            ("foot_right_m", self.foot_right_m),
            ("runout_m", self.runout_m),
            ("packing_probe", self.packing_probe),
            ("packing_fraction", self.packing_fraction),
            ("coordination", self.coordination),
            ("coordination_no_rattlers", self.coordination_no_rattlers),
            ("bridges_per_grain", self.bridges_per_grain),
            ("anisotropy", self.anisotropy),
            ("anisotropy_strong", self.anisotropy_strong),
            ("anisotropy_weak", self.anisotropy_weak),
            ("anisotropy_bridges", self.anisotropy_bridges),
            ("force_mean_n", self.force_mean_n),
            ("force_max_n", self.force_max_n),
            ("force_std_n", self.force_std_n),
            ("pile_grains", self.pile_grains as f64),
        ]
    }
}

/// Measures the pile of the grains at `positions` with `radii`, their `contacts` and
/// `bridges`. A contact carries force above `threshold` (N); `d_max` (m) is the largest grain
/// diameter.
pub fn observe(
    positions: &[Vector],
    radii: &[f64],
    contacts: &[ContactSample],
    bridges: &[(u32, u32, Vector)],
    threshold: f64,
    d_max: f64,
    params: &MeasureParams,
) -> Observables {
    let nan = f64::NAN;
    let pile = pile_grains(positions, contacts, threshold, d_max);
    let geometry = pile_geometry(positions, radii, &pile, params.axis_half_width);
    let angles = repose_angles(
        positions,
        radii,
        &pile,
        d_max,
        params.axis_half_width,
        params.sectors,
    );
    let flanks = flanks(positions, radii, d_max, params.sectors);
    let network = coordination(&pile, contacts, bridges, threshold);
    let forces = force_stats(contacts, threshold);
    let fabric = fabrics(contacts, bridges, threshold);
    let anisotropy = super::anisotropy_or_nan;
    let angle = |a: Option<f64>| a.unwrap_or(nan);
    let probe = geometry.as_ref().map_or(nan, |g| {
        let centre = g.height / 3.0 * UP;
        probe_packing_fraction(
            positions,
            radii,
            centre,
            Vector::splat(params.probe_half_size),
        )
    });
    let flank = |f: Option<Flank>, of: fn(&Flank) -> f64| f.as_ref().map_or(nan, of);
    let foot = |f: Option<Flank>, out: Vector| flank(f, |f| f.foot) * radial(out);
    let sector_flanks = flanks.sector_fit_deg.as_ref();
    Observables {
        angle_left_fit_deg: angles.as_ref().map_or(nan, |a| angle(a.left_fit_deg)),
        angle_right_fit_deg: angles.as_ref().map_or(nan, |a| angle(a.right_fit_deg)),
        angle_left_extreme_deg: angles.as_ref().map_or(nan, |a| angle(a.left_extreme_deg)),
        angle_right_extreme_deg: angles.as_ref().map_or(nan, |a| angle(a.right_extreme_deg)),
        angle_left_flank_deg: flank(flanks.left, |f| f.fit_deg),
        angle_right_flank_deg: flank(flanks.right, |f| f.fit_deg),
        angle_left_steepest_deg: flank(flanks.left, |f| f.steepest_deg),
        angle_right_steepest_deg: flank(flanks.right, |f| f.steepest_deg),
        angle_sectors_flank_mean_deg: sector_flanks.map_or(nan, |s| s.mean),
        angle_sectors_flank_std_deg: sector_flanks.map_or(nan, |s| s.std),
        angle_sectors_mean_deg: angles
            .as_ref()
            .and_then(|a| a.sector_fit_deg.as_ref())
            .map_or(nan, |s| s.mean),
        angle_sectors_std_deg: angles
            .as_ref()
            .and_then(|a| a.sector_fit_deg.as_ref())
            .map_or(nan, |s| s.std),
        height_m: geometry.as_ref().map_or(nan, |g| g.height),
        foot_left_m: foot(flanks.left, Vector::NEG_X),
        foot_right_m: foot(flanks.right, Vector::X),
        runout_m: flank(flanks.left, |f| f.foot).max(flank(flanks.right, |f| f.foot)),
        packing_probe: probe,
        packing_fraction: bulk_packing_fraction(positions, radii, &pile, d_max).unwrap_or(nan),
        coordination: network.z,
        coordination_no_rattlers: network.z_no_rattlers,
        bridges_per_grain: network.bridges_per_grain,
        anisotropy: anisotropy(&fabric.all),
        anisotropy_strong: anisotropy(&fabric.strong),
        anisotropy_weak: anisotropy(&fabric.weak),
        anisotropy_bridges: anisotropy(&fabric.bridges),
        force_mean_n: forces.as_ref().map_or(nan, |f| f.mean),
        force_max_n: forces.as_ref().map_or(nan, |f| f.max),
        force_std_n: forces.as_ref().map_or(nan, |f| f.std),
        pile_grains: pile.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testkit::{D_MAX, R, heap, nearest};

    #[test]
    fn the_feet_do_not_move_when_the_contact_forces_change() {
        let positions = heap(25.0, 8.0);
        let radii = vec![R; positions.len()];
        let loaded = nearest(&positions);
        // the same grains, the outermost contacts fallen under the force threshold
        let unloaded: Vec<ContactSample> = loaded
            .iter()
            .map(|&c| {
                let s = |i: u32| crate::math::radial(positions[i as usize]).abs();
                let outer = s(c.i).max(s(c.j)) > 6.0;
                ContactSample {
                    normal_force: if outer { 0.0 } else { 1.0 },
                    ..c
                }
            })
            .collect();
        let observe = |contacts: &[ContactSample]| {
            let params = MeasureParams::default();
            observe(&positions, &radii, contacts, &[], 0.5, D_MAX, &params)
        };
        let (before, after) = (observe(&loaded), observe(&unloaded));
        assert!(
            after.pile_grains < before.pile_grains,
            "the pile lost its outer grains"
        );
        for (a, b) in [
            (before.foot_left_m, after.foot_left_m),
            (before.foot_right_m, after.foot_right_m),
            (before.runout_m, after.runout_m),
            (before.angle_left_flank_deg, after.angle_left_flank_deg),
        ] {
            assert!(a.is_finite() && a == b, "{a} then {b}");
        }
        assert!((before.runout_m - (8.0 + R)).abs() < 1e-12);
    }
}
