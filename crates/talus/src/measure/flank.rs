//! The flanks of a pile read from its free surface, for any shape: cones, truncated cones,
//! standing blocks and heaps (`model.md` section 7, issue 21).
//!
//! A side's free-surface profile is the highest grain top in bins of the distance from the
//! axis, the bins as wide as the largest grain; the innermost bin is shared by every side, the
//! others hold the grains of the side. The profile runs outward from the axis until its first
//! empty bin: grains beyond a gap (shed, rolled away) are not part of the flank, and the foot
//! is the outer edge of the farthest grain before it. No contact force enters, so the foot
//! does not move while no grain does.
//!
//! Heights are counted from the base, the median of the bins' lowest grain bottoms. The profile is made
//! non-increasing outward (each bin takes the highest top at or beyond it), which a flank
//! seen from outside is; it then crosses each height once. With `H` the side's height:
//! - **flank fit**: the crossings of the heights from `0.2 H` to `0.8 H`, every half bin,
//!   between the bins' highest grains (the last one joined to the foot on the base), and a
//!   least-squares line `s = a + b h` through them: `atan(-1 / b)`, 90 degrees for a vertical
//!   face, where a surface fit `h(s)` would see only the flat top;
//! - **steepest local slope**: the steepest of the same lines through the crossings of any
//!   two bins of height (five consecutive crossings), at least the whole flank's.
//!
//! A side lower than [`MIN_FLANK_BINS`] bins is a layer, not a slope: both its angles are the
//! mean slope `atan(H / foot)`, near 0 for a spread layer. A profile shorter than that (a
//! sparse layer of spheres with nothing next to the axis) has no flank.

use super::horizontal;
use super::pile::{LEFT, RIGHT, Side, Spread, least_squares};
use crate::math::{UP, Vector, height};
use std::f64::consts::PI;

/// A side lower than this many bins (largest grain diameters) above the base is a layer, and
/// one whose profile is shorter than this (a grain or two, nothing on that side) has no flank.
const MIN_FLANK_BINS: f64 = 3.0;

/// The heights of the fit are this fraction of a bin apart.
const LEVEL_STEP_BINS: f64 = 0.5;

/// The crossings of a local slope: two bins of height.
const LOCAL_CROSSINGS: usize = 5;

/// The flank of one side of the pile (a half-space, or a sector in 3D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flank {
    /// The azimuth of the side's outward direction (degrees, as [`super::SectorAngle`]'s).
    pub azimuth_deg: f64,
    /// The height of the side's base (m): the median of its bins' lowest bottoms.
    pub base: f64,
    /// The side's height above the base (m).
    pub height: f64,
    /// The distance of the foot from the axis (m).
    pub foot: f64,
    /// The flank's fitted angle (degrees).
    pub fit_deg: f64,
    /// The standard error of the fitted angle (degrees): that of the line's slope from the
    /// scatter of the crossings about it; NaN for a side too low for a fit.
    pub fit_se_deg: f64,
    /// The steepest local slope of the flank (degrees).
    pub steepest_deg: f64,
    /// The fitted line from 20 % to 80 % of the height (two points, m), in the vertical
    /// half-plane of the side's outward direction, for drawing.
    pub line: [Vector; 2],
}

/// The flanks of the pile: left and right, and per azimuthal sector in 3D.
#[derive(Clone, Debug, PartialEq)]
pub struct Flanks {
    /// The side x < 0; `None` when its profile is shorter than three bins.
    pub left: Option<Flank>,
    /// The side x > 0.
    pub right: Option<Flank>,
    /// The sectors (3D; empty in 2D), `None` as for `left`.
    pub sectors: Vec<Option<Flank>>,
    /// The spread of the sectors' fitted angles; `None` when no sector has one.
    pub sector_fit_deg: Option<Spread>,
}

/// The flanks of the grains at `positions` with `radii`, in profile bins `d_max` wide (m), with
/// `sectors` azimuthal sectors in 3D.
pub fn flanks(positions: &[Vector], radii: &[f64], d_max: f64, sectors: usize) -> Flanks {
    let flank = |side: Side| flank(side, positions, radii, d_max);
    let sectors: Vec<Option<Flank>> = Side::sectors(sectors).map(flank).collect();
    Flanks {
        left: flank(LEFT),
        right: flank(RIGHT),
        sector_fit_deg: Spread::of(sectors.iter().flatten().map(|f| f.fit_deg)),
        sectors,
    }
}

/// The flank of `side`.
fn flank(side: Side, positions: &[Vector], radii: &[f64], d_max: f64) -> Option<Flank> {
    let bins = |floor: f64| profile_bins(side, positions, radii, d_max, floor);
    // the base is the bins' median bottom: a grain falling past the floor's edge does not move
    // it, and is then left out with every grain wholly below the base
    let mut bottoms: Vec<f64> = bins(f64::NEG_INFINITY).iter().map(|b| b.bottom).collect();
    bottoms.sort_by(f64::total_cmp);
    let base = *bottoms.get(bottoms.len() / 2)?;
    let bins = bins(base);
    if (bins.len() as f64) < MIN_FLANK_BINS {
        return None;
    }
    let foot = bins
        .iter()
        .map(|b| b.reach)
        .fold(f64::NEG_INFINITY, f64::max);
    // the envelope seen from outside, `(s, h)` points closed by the foot on the base
    let mut profile: Vec<(f64, f64)> = Vec::with_capacity(bins.len() + 1);
    let mut highest = (0.0, 0.0);
    for b in bins.iter().rev() {
        if b.top.0 - base > highest.0 {
            highest = (b.top.0 - base, b.top.1);
        }
        profile.push((highest.1, highest.0));
    }
    profile.reverse();
    profile.push((foot, 0.0));
    let height = profile.first()?.1;
    let point = |s: f64, h: f64| side.dir * s + UP * (base + h);
    if height < MIN_FLANK_BINS * d_max {
        let mean_deg = height.atan2(foot).to_degrees();
        return Some(Flank {
            azimuth_deg: side.azimuth_deg(),
            base,
            height,
            foot,
            fit_deg: mean_deg,
            fit_se_deg: f64::NAN,
            steepest_deg: mean_deg,
            line: [point(0.0, height), point(foot, 0.0)],
        });
    }
    let step = LEVEL_STEP_BINS * d_max;
    let levels = ((0.6 * height / step) as usize).max(2);
    let crossings: Vec<(f64, f64)> = (0..=levels)
        .map(|l| {
            let h = height * (0.2 + 0.6 * l as f64 / levels as f64);
            (h, crossing(&profile, h))
        })
        .collect();
    // lines s = a + b h; their angle from the horizontal, atan(-1 / b)
    let angle_of = |b: f64| 1.0f64.atan2((-b).max(0.0)).to_degrees();
    let (a, b) = least_squares(&crossings)?;
    // the whole fit when the flank is too low for a local one
    let steepest_deg = crossings
        .windows(LOCAL_CROSSINGS)
        .filter_map(|w| least_squares(w).map(|(_, b)| angle_of(b)))
        .fold(angle_of(b), f64::max);
    let ends = [0.2, 0.8].map(|f| f * height);
    Some(Flank {
        azimuth_deg: side.azimuth_deg(),
        base,
        height,
        foot,
        fit_deg: angle_of(b),
        fit_se_deg: slope_error(&crossings, a, b) / (1.0 + b * b) * 180.0 / PI,
        steepest_deg,
        line: ends.map(|h| point(a + b * h, h)),
    })
}

/// The standard error of the slope `b` of the line `a + b x` fitted to `points` (x, y): the
/// residuals' variance over n - 2, over the spread of x.
fn slope_error(points: &[(f64, f64)], a: f64, b: f64) -> f64 {
    let n = points.len() as f64;
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let residuals: f64 = points.iter().map(|&(x, y)| (y - a - b * x).powi(2)).sum();
    let spread: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    (residuals / (n - 2.0) / spread).sqrt()
}

/// The profile bins of `side`'s grains whose top is above `floor` (m), from the axis to the
/// first empty one.
fn profile_bins(
    side: Side,
    positions: &[Vector],
    radii: &[f64],
    d_max: f64,
    floor: f64,
) -> Vec<Bin> {
    let mut bins: Vec<Bin> = Vec::new();
    for (&x, &r) in positions.iter().zip(radii) {
        let s = horizontal(x).length();
        let bin = (s / d_max) as usize;
        if (bin > 0 && !side.contains(x)) || height(x) + r <= floor {
            continue;
        }
        if bins.len() <= bin {
            bins.resize(bin + 1, Bin::EMPTY);
        }
        let b = &mut bins[bin];
        if (height(x) + r, s) > b.top {
            b.top = (height(x) + r, s);
        }
        b.bottom = b.bottom.min(height(x) - r);
        b.reach = b.reach.max(s + r);
    }
    let contiguous = bins.iter().position(|b| *b == Bin::EMPTY);
    bins.truncate(contiguous.unwrap_or(bins.len()));
    bins
}

/// A profile bin (m): its highest top and the distance of that grain from the axis, its
/// lowest bottom, and the outer edge of its farthest grain.
#[derive(Clone, Copy, PartialEq)]
struct Bin {
    top: (f64, f64),
    bottom: f64,
    reach: f64,
}

impl Bin {
    const EMPTY: Bin = Bin {
        top: (f64::NEG_INFINITY, 0.0),
        bottom: f64::INFINITY,
        reach: 0.0,
    };
}

/// Where the non-increasing `profile` (`(s, h)` points, the last on the base) crosses the
/// height `h`, below its first point: between its last point at or above `h` and the next.
fn crossing(profile: &[(f64, f64)], h: f64) -> f64 {
    let k = profile.iter().rposition(|p| p.1 >= h).unwrap_or(0);
    let ((s0, h0), (s1, h1)) = (profile[k], profile[(k + 1).min(profile.len() - 1)]);
    if h0 > h1 {
        s0 + (s1 - s0) * (h0 - h) / (h0 - h1)
    } else {
        s0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DIM;
    use crate::measure::testkit::{D_MAX, R, heap};

    const RUN: f64 = 8.0;

    fn measured(positions: &[Vector]) -> Flanks {
        flanks(positions, &vec![R; positions.len()], D_MAX, 8)
    }

    /// Every side's flank of `f`, left, right and the sectors.
    fn sides(f: &Flanks) -> Vec<Flank> {
        let sides: Vec<Flank> = [f.left, f.right]
            .into_iter()
            .chain(f.sectors.iter().copied())
            .map(|s| s.expect("a flank on every side"))
            .collect();
        assert_eq!(sides.len(), if DIM == 3 { 10 } else { 2 });
        sides
    }

    /// A block of touching grains, `half` (m) from the axis to its faces, `layers` high on the
    /// floor (a square column in 3D).
    fn block(half: f64, layers: usize) -> Vec<Vector> {
        let across = |k: usize| -half + R + 2.0 * R * k as f64;
        let n = (half / R) as usize;
        let depth = if DIM == 3 { n } else { 1 };
        let mut grains = Vec::new();
        for layer in 0..layers {
            for (a, b) in (0..n).flat_map(|a| (0..depth).map(move |b| (a, b))) {
                let offset = Vector::X * across(a) + horizontal(Vector::Y) * across(b);
                grains.push(offset + UP * (R + 2.0 * R * layer as f64));
            }
        }
        grains
    }

    #[test]
    fn a_cone_measures_its_slope_on_every_side() {
        for slope in [20.0, 35.0] {
            for f in sides(&measured(&heap(slope, RUN))) {
                assert!(
                    (f.fit_deg - slope).abs() < 1e-9,
                    "{f:?}, built at {slope} deg"
                );
                assert!((f.steepest_deg - slope).abs() < 1e-9, "{f:?}");
                assert!((f.foot - (RUN + R)).abs() < 1e-12, "{f:?}");
                assert!(f.fit_se_deg < 1e-6, "an exact cone has no scatter: {f:?}");
            }
        }
    }

    #[test]
    fn the_slope_error_is_the_textbook_one() {
        // three points about the flat line 1/3: residuals 2/3 over one degree of freedom,
        // over a spread of 2
        let points = [(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)];
        let (a, b) = least_squares(&points).unwrap();
        assert!((a - 1.0 / 3.0).abs() < 1e-15 && b.abs() < 1e-15);
        assert!((slope_error(&points, a, b) - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn a_truncated_cone_measures_the_slope_of_its_flanks() {
        let slope = 30.0_f64;
        let run = 2.0 * RUN;
        let cut = 0.5 * run * slope.to_radians().tan();
        let truncated: Vec<Vector> = heap(slope, run)
            .into_iter()
            .filter(|&x| height(x) <= cut)
            .collect();
        for f in sides(&measured(&truncated)) {
            assert!((f.fit_deg - slope).abs() < 1e-9, "{f:?}");
            assert!(f.height < cut + 2.0 * R, "{f:?}");
        }
    }

    #[test]
    fn a_standing_block_measures_near_90_degrees() {
        for f in sides(&measured(&block(4.0, 20))) {
            assert!(f.fit_deg > 85.0 && f.steepest_deg > 85.0, "{f:?}");
            assert!((f.height - 10.0).abs() < 1e-12, "{f:?}");
        }
    }

    #[test]
    fn a_flat_layer_measures_near_0_degrees() {
        for f in sides(&measured(&block(40.0, 2))) {
            assert!(f.fit_deg < 2.0 && f.steepest_deg < 2.0, "{f:?}");
        }
    }

    #[test]
    fn grains_beyond_a_gap_are_not_part_of_the_flank() {
        let mut positions = heap(20.0, RUN);
        // one on the floor, one in the air, one falling past the floor's edge
        let alone = [
            Vector::X * (RUN + 2.5 * D_MAX) + UP * R,
            UP * 50.0 - Vector::X * 20.0,
            UP * -3.0 - Vector::X * (RUN + 0.5 * D_MAX),
        ];
        positions.extend(alone);
        let f = measured(&positions);
        for side in [f.left, f.right] {
            let side = side.unwrap();
            assert!((side.foot - (RUN + R)).abs() < 1e-12, "{side:?}");
            assert!((side.fit_deg - 20.0).abs() < 1e-9, "{side:?}");
        }
    }
}
