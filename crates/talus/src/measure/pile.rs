//! The pile, its geometry and its angles of repose, as MigFlow measures them
//! (shared/peers/migflow/README.md, "How the angles are measured").

use super::dim::sector_directions;
use super::{ContactSample, horizontal};
use crate::math::{UP, Vector, height, radial};
use std::f64::consts::PI;

/// The number of azimuthal sectors of the 3D measurements unless told otherwise.
pub const DEFAULT_SECTORS: usize = 8;

/// The grains forming the pile, by ascending index.
///
/// They are the grains with at least one force-carrying grain–grain contact (normal force
/// above `threshold`, N) that lie in the run of such grains containing the one nearest the
/// axis, a run along x in 2D and along the distance from the axis in 3D, whose consecutive
/// centres are at most `d_max` (m) apart. Empty when no contact carries force. (MigFlow's
/// script also reports no angles while fewer than 10 grains carry force; that is left to the
/// caller.)
pub fn pile_grains(
    positions: &[Vector],
    contacts: &[ContactSample],
    threshold: f64,
    d_max: f64,
) -> Vec<u32> {
    let mut loaded = vec![false; positions.len()];
    for c in contacts.iter().filter(|c| c.carries(threshold)) {
        loaded[c.i as usize] = true;
        loaded[c.j as usize] = true;
    }
    let x = |i: u32| radial(positions[i as usize]);
    let mut order: Vec<u32> = (0..positions.len() as u32)
        .filter(|&i| loaded[i as usize])
        .collect();
    order.sort_by(|&a, &b| x(a).total_cmp(&x(b)));
    let Some(nearest) = argmin(0..order.len(), |k| x(order[k]).abs()) else {
        return Vec::new();
    };
    let gap_after = |&k: &usize| x(order[k + 1]) - x(order[k]) > d_max;
    let start = (0..nearest).rev().find(gap_after).map_or(0, |k| k + 1);
    let end = (nearest..order.len() - 1)
        .find(gap_after)
        .map_or(order.len(), |k| k + 1);
    let mut pile = order[start..end].to_vec();
    pile.sort_unstable();
    pile
}

/// The pile's extent at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PileGeometry {
    /// The centre of the top grain (m): the highest pile grain near the axis.
    pub top: Vector,
    /// The height on the axis (m): the top of the top grain, its centre height plus its radius.
    pub height: f64,
}

/// The geometry of the pile made of `pile` (from [`pile_grains`]).
///
/// The top grain is the highest (centre height plus radius) pile grain whose centre lies within
/// `axis_half_width` (m) of the axis, or of the whole pile when none is that close (MigFlow
/// uses half the enclosure's width). `None` for an empty pile.
pub fn pile_geometry(
    positions: &[Vector],
    radii: &[f64],
    pile: &[u32],
    axis_half_width: f64,
) -> Option<PileGeometry> {
    let top = top_grain(positions, radii, pile, axis_half_width)?;
    Some(PileGeometry {
        top: positions[top as usize],
        height: height(positions[top as usize]) + radii[top as usize],
    })
}

/// The angle of repose of one side of the pile (a half-space, or a sector in 3D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectorAngle {
    /// The azimuth of the side's outward direction (degrees from +x, counter-clockwise seen
    /// from above; the 2D left side is 180, the right side 0).
    pub azimuth_deg: f64,
    /// The angle from the extreme grains (degrees): `atan(dh / dr)` between the centres of
    /// the top and the foot grains. `None` when the side has no pile grain farther out than
    /// the top.
    pub extreme_deg: Option<f64>,
    /// The angle of the least-squares line through the free-surface profile (degrees).
    /// `None` when fewer than 3 profile bins lie in the fitted range.
    pub fit_deg: Option<f64>,
    /// The fitted line from 20 % to 80 % of the top-to-foot distance (two points, m), in the
    /// vertical half-plane of the side's outward direction, for drawing.
    pub fit_line: Option<[Vector; 2]>,
}

/// The mean and the standard deviation of a set of angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// The mean (degrees).
    pub mean: f64,
    /// The standard deviation of the set itself, not an estimate of a larger one (degrees).
    pub std: f64,
    /// How many values.
    pub count: usize,
}

/// The angles of repose of the pile, left and right separately, by both methods.
///
/// `None` (for an angle, `Option`) means the side had too few grains for that method.
#[derive(Clone, Debug, PartialEq)]
pub struct Angles {
    /// The extreme-grain angle of the side x < 0 (degrees).
    pub left_extreme_deg: Option<f64>,
    /// The extreme-grain angle of the side x > 0 (degrees).
    pub right_extreme_deg: Option<f64>,
    /// The surface-fit angle of the side x < 0 (degrees).
    pub left_fit_deg: Option<f64>,
    /// The surface-fit angle of the side x > 0 (degrees).
    pub right_fit_deg: Option<f64>,
    /// The fitted segment of the side x < 0 (two points, m).
    pub left_line: Option<[Vector; 2]>,
    /// The fitted segment of the side x > 0 (two points, m).
    pub right_line: Option<[Vector; 2]>,
    /// The angles per azimuthal sector (3D; empty in 2D).
    pub sectors: Vec<SectorAngle>,
    /// The spread of the sectors' extreme-grain angles; `None` when no sector has one.
    pub sector_extreme_deg: Option<Spread>,
    /// The spread of the sectors' surface-fit angles; `None` when no sector has one.
    pub sector_fit_deg: Option<Spread>,
}

/// The angles of repose of the pile made of `pile` (from [`pile_grains`]).
///
/// The top grain is that of [`pile_geometry`] (within `axis_half_width`, m). A side holds the
/// pile grains whose horizontal offset from the axis points within its half-angle of the side's
/// outward direction `e`: 90 degrees for x < 0 and x > 0, 180/`sectors` for each of the
/// `sectors` azimuthal sectors in 3D. Along a side a grain sits at `s` = its distance from the
/// axis, the top at `s_top` = its offset along `e` (so in 2D `s` is `|x|`, as in MigFlow).
/// The foot is the side's grain of largest `s`, and with `L = s_foot - s_top`:
/// - extreme grains: `atan((h_top - h_foot) / L)` with the centres' heights;
/// - surface fit: the profile `h = max(height + radius)` in bins of width `d_max` (m) counted
///   inward from the foot, a least-squares line through the bin centres lying between
///   `s_top + 0.2 L` and `s_top + 0.8 L`, and `atan(|slope|)`.
///
/// MigFlow splits its fit bins at the top grain rather than at the axis, and anchors the
/// right side's bins at the left foot; both agree with this where the top is on the axis,
/// up to the bins' phase on the right. `None` for an empty pile.
pub fn repose_angles(
    positions: &[Vector],
    radii: &[f64],
    pile: &[u32],
    d_max: f64,
    axis_half_width: f64,
    sectors: usize,
) -> Option<Angles> {
    let top = top_grain(positions, radii, pile, axis_half_width)?;
    let angle = |side: Side| side.angle(positions, radii, pile, top, d_max);
    let (left, right) = (angle(LEFT), angle(RIGHT));
    let sectors: Vec<SectorAngle> = Side::sectors(sectors).map(angle).collect();
    Some(Angles {
        left_extreme_deg: left.extreme_deg,
        right_extreme_deg: right.extreme_deg,
        left_fit_deg: left.fit_deg,
        right_fit_deg: right.fit_deg,
        left_line: left.fit_line,
        right_line: right.fit_line,
        sector_extreme_deg: Spread::of(sectors.iter().filter_map(|s| s.extreme_deg)),
        sector_fit_deg: Spread::of(sectors.iter().filter_map(|s| s.fit_deg)),
        sectors,
    })
}

/// The part of the pile whose horizontal offset lies within a half-angle of `dir`.
#[derive(Clone, Copy)]
pub(super) struct Side {
    /// The outward horizontal unit direction.
    pub dir: Vector,
    /// The cosine of the half-angle.
    pub cos_half: f64,
}

pub(super) const LEFT: Side = Side {
    dir: Vector::NEG_X,
    cos_half: 0.0,
};
pub(super) const RIGHT: Side = Side {
    dir: Vector::X,
    cos_half: 0.0,
};

impl Side {
    /// The sides of `sectors` equal azimuthal sectors (none in 2D).
    pub fn sectors(sectors: usize) -> impl Iterator<Item = Side> {
        let cos_half = (PI / sectors as f64).cos();
        sector_directions(sectors)
            .into_iter()
            .map(move |dir| Side { dir, cos_half })
    }

    /// The azimuth of the outward direction (degrees from +x, counter-clockwise from above).
    pub fn azimuth_deg(&self) -> f64 {
        self.dir.y.atan2(self.dir.x).to_degrees()
    }

    pub fn contains(&self, x: Vector) -> bool {
        let offset = horizontal(x);
        offset.dot(self.dir) > offset.length() * self.cos_half
    }

    fn members<'a>(
        &'a self,
        positions: &'a [Vector],
        pile: &'a [u32],
    ) -> impl Iterator<Item = u32> + 'a {
        pile.iter()
            .copied()
            .filter(|&i| self.contains(positions[i as usize]))
    }

    /// The member farthest from the axis.
    fn foot(&self, positions: &[Vector], pile: &[u32]) -> Option<u32> {
        argmin(self.members(positions, pile), |i| {
            -horizontal(positions[i as usize]).length()
        })
    }

    fn angle(
        &self,
        positions: &[Vector],
        radii: &[f64],
        pile: &[u32],
        top: u32,
        d_max: f64,
    ) -> SectorAngle {
        let mut angle = SectorAngle {
            azimuth_deg: self.azimuth_deg(),
            extreme_deg: None,
            fit_deg: None,
            fit_line: None,
        };
        let Some(foot) = self.foot(positions, pile) else {
            return angle;
        };
        let s = |i: u32| horizontal(positions[i as usize]).length();
        let (top_x, foot_x) = (positions[top as usize], positions[foot as usize]);
        let s_top = horizontal(top_x).dot(self.dir);
        let run = s(foot) - s_top;
        if run <= 0.0 {
            return angle;
        }
        angle.extreme_deg = Some((height(top_x) - height(foot_x)).atan2(run).to_degrees());

        let bin = |i: u32| ((s(foot) - s(i)) / d_max) as usize;
        // as many bins as the members span, at most their number for a pile of
        // [`pile_grains`] (not as many as the foot is far from the axis: billions for fine
        // grains far off it)
        let bins = self.members(positions, pile).map(bin).max().unwrap_or(0) + 1;
        let mut profile = vec![f64::NEG_INFINITY; bins];
        for i in self.members(positions, pile) {
            profile[bin(i)] =
                profile[bin(i)].max(height(positions[i as usize]) + radii[i as usize]);
        }
        let range = s_top + 0.2 * run..=s_top + 0.8 * run;
        let points: Vec<(f64, f64)> = profile
            .iter()
            .enumerate()
            .map(|(bin, &h)| (s(foot) - (bin as f64 + 0.5) * d_max, h))
            .filter(|(s, h)| h.is_finite() && range.contains(s))
            .collect();
        if let Some((intercept, slope)) = least_squares(&points) {
            angle.fit_deg = Some(slope.abs().atan().to_degrees());
            angle.fit_line = Some(
                [*range.start(), *range.end()].map(|s| self.dir * s + UP * (intercept + slope * s)),
            );
        }
        angle
    }
}

/// The highest pile grain near the axis, see [`pile_geometry`].
fn top_grain(
    positions: &[Vector],
    radii: &[f64],
    pile: &[u32],
    axis_half_width: f64,
) -> Option<u32> {
    let depth = |i: u32| -(height(positions[i as usize]) + radii[i as usize]);
    let near = pile
        .iter()
        .copied()
        .filter(|&i| horizontal(positions[i as usize]).length() <= axis_half_width);
    argmin(near, depth).or_else(|| argmin(pile.iter().copied(), depth))
}

/// The first item with the smallest key, as numpy's `argmin` (ties go to the first).
fn argmin<T: Copy>(items: impl Iterator<Item = T>, key: impl Fn(T) -> f64) -> Option<T> {
    items
        .map(|item| (key(item), item))
        .reduce(|best, next| if next.0 < best.0 { next } else { best })
        .map(|(_, item)| item)
}

/// The least-squares line `h = intercept + slope s` through `(s, h)` points; `None` for fewer
/// than 3 points.
pub(super) fn least_squares(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let (s_mean, h_mean) = points
        .iter()
        .fold((0.0, 0.0), |(s, h), p| (s + p.0 / n, h + p.1 / n));
    let (shh, sss) = points.iter().fold((0.0, 0.0), |(sh, ss), &(s, h)| {
        (sh + (s - s_mean) * (h - h_mean), ss + (s - s_mean).powi(2))
    });
    let slope = shh / sss;
    Some((h_mean - slope * s_mean, slope))
}

impl Spread {
    pub(super) fn of(values: impl Iterator<Item = f64> + Clone) -> Option<Spread> {
        let count = values.clone().count();
        let n = count as f64;
        let mean = values.clone().sum::<f64>() / n;
        let var = values.map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        (count > 0).then(|| Spread {
            mean,
            std: var.sqrt(),
            count,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::DIM;
    use crate::measure::testkit::{D_MAX, R, contact, heap, nearest};

    const RUN: f64 = 8.0;

    fn measured(slope_deg: f64, keep: impl Fn(&Vector) -> bool) -> (Vec<Vector>, Vec<u32>, Angles) {
        let positions: Vec<Vector> = heap(slope_deg, RUN).into_iter().filter(keep).collect();
        let radii = vec![R; positions.len()];
        let pile = pile_grains(&positions, &nearest(&positions), 0.0, D_MAX);
        let angles = repose_angles(&positions, &radii, &pile, D_MAX, 1.0, DEFAULT_SECTORS).unwrap();
        (positions, pile, angles)
    }

    fn assert_angle(angle: Option<f64>, slope_deg: f64) {
        let angle = angle.expect("an angle");
        assert!(
            (angle - slope_deg).abs() < 1e-9,
            "{angle} deg, built at {slope_deg} deg"
        );
    }

    #[test]
    fn both_methods_give_the_slope_of_a_heap_on_both_sides_and_in_every_sector() {
        for slope in [20.0, 35.0] {
            let (positions, pile, a) = measured(slope, |_| true);
            assert_eq!(pile.len(), positions.len());
            for angle in [
                a.left_extreme_deg,
                a.right_extreme_deg,
                a.left_fit_deg,
                a.right_fit_deg,
            ] {
                assert_angle(angle, slope);
            }
            assert_eq!(a.sectors.len(), if DIM == 3 { DEFAULT_SECTORS } else { 0 });
            for sector in &a.sectors {
                assert_angle(sector.extreme_deg, slope);
                assert_angle(sector.fit_deg, slope);
            }
            for spread in [a.sector_extreme_deg, a.sector_fit_deg] {
                match spread {
                    Some(s) => assert!((s.mean - slope).abs() < 1e-9 && s.std < 1e-9),
                    None => assert_eq!(DIM, 2),
                }
            }
        }
    }

    #[test]
    fn the_fitted_segment_lies_on_the_surface_profile_from_20_to_80_percent() {
        let slope = 35.0_f64;
        let (_, _, a) = measured(slope, |_| true);
        // Each bin's highest point is 0.45 bin widths inside its centre, one radius above the
        // surface grains' centres.
        let profile = |s: f64| 2.0 * R + (RUN - s + 0.45 * D_MAX) * slope.to_radians().tan();
        for (line, dir) in [(a.left_line, Vector::NEG_X), (a.right_line, Vector::X)] {
            let [p, q] = line.unwrap();
            for (point, s) in [(p, 0.2 * RUN), (q, 0.8 * RUN)] {
                assert!(point.distance(dir * s + UP * profile(s)) < 1e-9, "{point}");
            }
        }
    }

    #[test]
    fn a_side_without_grains_has_no_angle() {
        let (_, _, a) = measured(20.0, |x| x.x > 0.0);
        assert_eq!(
            (a.left_extreme_deg, a.left_fit_deg, a.left_line),
            (None, None, None)
        );
        assert_angle(a.right_extreme_deg, 20.0);
        assert_angle(a.right_fit_deg, 20.0);
        // The sectors facing -x (3 of 8) are empty.
        assert_eq!(a.sector_fit_deg.map(|s| s.count), (DIM == 3).then_some(5));
    }

    #[test]
    fn the_pile_leaves_out_unloaded_grains_and_grains_beyond_a_gap() {
        let mut positions = heap(20.0, RUN);
        let heap_grains = positions.len() as u32;
        let mut contacts = nearest(&positions);
        // A touching pair just over d_max beyond the right foot, and a grain on the left
        // whose only contact carries no force.
        let beyond = Vector::X * (RUN + 1.01 * D_MAX) + UP * R;
        positions.extend([
            beyond,
            beyond + Vector::X * 2.0 * R,
            -Vector::X * RUN * 0.5 + UP * 20.0,
        ]);
        let n = positions.len();
        contacts.push(contact(&positions, n - 3, n - 2, 1.0));
        contacts.push(contact(&positions, n - 1, 0, 0.0));
        let pile = pile_grains(&positions, &contacts, 0.0, D_MAX);
        assert_eq!(pile, (0..heap_grains).collect::<Vec<_>>());
    }

    #[test]
    fn the_geometry_of_a_heap() {
        let slope = 20.0_f64;
        let positions = heap(slope, RUN);
        let radii = vec![R; positions.len()];
        let pile = pile_grains(&positions, &nearest(&positions), 0.0, D_MAX);
        let g = pile_geometry(&positions, &radii, &pile, 1.0).unwrap();
        let apex = R + RUN * slope.to_radians().tan();
        assert_eq!(g.top, UP * apex);
        assert!((g.height - (apex + R)).abs() < 1e-12);
        assert_eq!(pile_geometry(&positions, &radii, &[], 1.0), None);
    }
}
