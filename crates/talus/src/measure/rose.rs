//! The rose of contact orientations: how the force-carrying grain–grain contacts' normals, and
//! their mean normal force, spread over orientation, binned for a rose diagram. The contacts
//! are those of [`fabrics`](super::fabrics)' `all`, the same threshold and the same selection.

use super::ContactSample;
pub use super::dim::{ORIENTATIONS, drawn_at, orientation};
use super::dim::{isotropic_share, rose_bin, rose_bins};
use super::force_stats;
use crate::math::DIM;

/// The number of bins of a rose unless told otherwise: 10 degrees each (over 180 degrees of
/// orientation in 2D, 90 degrees from the vertical in 3D).
pub const ROSE_BINS: usize = if DIM == 2 { 18 } else { 9 };

/// One bin of a [`Rose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoseBin {
    /// The orientations of the bin (rad), `[from, to)`, as [`ORIENTATIONS`] measures them: in
    /// 2D the normal's angle from +x modulo pi (the first bin, centred on 0, wraps around pi),
    /// in 3D its angle from the vertical.
    pub range: [f64; 2],
    /// The contacts in the bin.
    pub count: usize,
    /// The fraction of the contacts in the bin over the fraction that an isotropic set puts
    /// there (the bin's share of the circle in 2D, of the sphere's solid angle in 3D): 1 in
    /// every bin for an isotropic set (dimensionless).
    pub density: f64,
    /// The mean normal force of the bin's contacts (N); NaN for an empty bin.
    pub mean_force: f64,
}

impl RoseBin {
    /// The middle of [`RoseBin::range`] (rad).
    pub fn centre(&self) -> f64 {
        0.5 * (self.range[0] + self.range[1])
    }

    /// The angular sectors (rad, counterclockwise from the horizontal in the figure's vertical
    /// plane) that draw this bin in a rose diagram: the bin and its opposite in 2D, the bin
    /// on both sides of the vertical, up and down, in 3D ([`drawn_at`]).
    pub fn sectors(&self) -> Vec<[f64; 2]> {
        let [from, to] = self.range.map(drawn_at);
        from.into_iter().zip(to).map(|(a, b)| [a, b]).collect()
    }
}

/// The orientations of a set of contacts, binned.
#[derive(Clone, Debug, PartialEq)]
pub struct Rose {
    /// The bins, in order of orientation.
    pub bins: Vec<RoseBin>,
    /// The contacts binned.
    pub count: usize,
    /// Their mean normal force (N).
    pub mean_force: f64,
}

/// The rose of the grain–grain contacts whose normal force exceeds `threshold` (N), in `bins`
/// bins of orientation (at least 1); `None` when no contact carries force.
pub fn rose(contacts: &[ContactSample], threshold: f64, bins: usize) -> Option<Rose> {
    let stats = force_stats(contacts, threshold)?;
    let bins = bins.max(1);
    let mut counts = vec![0usize; bins];
    let mut forces = vec![0.0; bins];
    for c in contacts.iter().filter(|c| c.carries(threshold)) {
        let k = rose_bin(orientation(c.normal), bins);
        counts[k] += 1;
        forces[k] += c.normal_force;
    }
    let n = stats.count as f64;
    let bins = rose_bins(bins)
        .into_iter()
        .zip(counts.into_iter().zip(forces))
        .map(|(range, (count, force))| RoseBin {
            range,
            count,
            density: count as f64 / n / isotropic_share(range),
            mean_force: force / count as f64,
        })
        .collect();
    Some(Rose {
        bins,
        count: stats.count,
        mean_force: stats.mean,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{UP, Vector};
    use crate::measure::{WALL, fabrics};
    use std::f64::consts::{PI, TAU};

    fn sample(normal: Vector, normal_force: f64) -> ContactSample {
        ContactSample {
            i: 0,
            j: 1,
            normal,
            normal_force,
        }
    }

    /// The bin that holds the vertical: the middle one in 2D (90 degrees from +x), the first
    /// in 3D (0 degrees from the vertical).
    const VERTICAL: usize = if DIM == 2 { ROSE_BINS / 2 } else { 0 };
    /// The bin that holds the horizontal.
    const HORIZONTAL: usize = if DIM == 2 { 0 } else { ROSE_BINS - 1 };

    #[test]
    fn aligned_normals_fill_one_bin() {
        for (normal, bin) in [(UP, VERTICAL), (Vector::X, HORIZONTAL)] {
            // both signs, and forces of 1, 2 and 3 N
            let contacts: Vec<_> = (1..=3)
                .flat_map(|f| [sample(normal, f as f64), sample(-normal, f as f64)])
                .collect();
            let rose = rose(&contacts, 0.0, ROSE_BINS).unwrap();
            assert_eq!((rose.count, rose.mean_force), (6, 2.0));
            assert_eq!(rose.bins.len(), ROSE_BINS);
            for (k, b) in rose.bins.iter().enumerate() {
                if k == bin {
                    assert_eq!(b.count, 6, "{normal}");
                    assert_eq!(b.density, 1.0 / isotropic_share(b.range));
                    assert_eq!(b.mean_force, 2.0);
                } else {
                    assert_eq!(b.count, 0, "bin {k} of {normal}");
                    assert!(b.density == 0.0 && b.mean_force.is_nan());
                }
            }
            // the bin holds the orientation, and a sector of the drawing holds its direction
            let b = &rose.bins[bin];
            let o = orientation(normal);
            // (the last bin of 3D holds the horizontal, the end of the orientations)
            let inside = o < b.range[1] || (DIM == 3 && o == ORIENTATIONS.end);
            assert!(b.range[0] <= o && inside, "{o} in {:?}", b.range);
            let direction = crate::math::height(normal).atan2(normal.x);
            assert!(b.sectors().iter().any(|s| {
                let (lo, hi) = (s[0].min(s[1]), s[0].max(s[1]));
                lo <= direction && direction <= hi
            }));
        }
    }

    /// `n` normals evenly spread: over the circle in 2D at angles `2 pi (k + 1/2) / n`; over
    /// the sphere in 3D on a Fibonacci lattice, heights `1 - (2k + 1) / n` evenly `2 / n`
    /// apart, azimuths turning by the golden angle.
    fn evenly_spread(n: usize) -> Vec<Vector> {
        (0..n)
            .map(|k| {
                let t = (k as f64 + 0.5) / n as f64;
                if DIM == 2 {
                    let (sin, cos) = (TAU * t).sin_cos();
                    Vector::X * cos + UP * sin
                } else {
                    let z = 1.0 - 2.0 * t;
                    let golden = PI * (3.0 - 5f64.sqrt());
                    let (sin, cos) = (golden * k as f64).sin_cos();
                    let r = (1.0 - z * z).sqrt();
                    let mut v = UP * z;
                    v[0] = r * cos;
                    v[1] = r * sin;
                    v
                }
            })
            .collect()
    }

    #[test]
    fn an_evenly_spread_set_fills_every_bin_alike() {
        // Not a multiple of the bins, so that the bins' edges do not fall between points alike.
        let n = 20_001;
        let contacts: Vec<_> = evenly_spread(n)
            .into_iter()
            .map(|v| sample(v, 1.5))
            .collect();
        let rose = rose(&contacts, 1.0, ROSE_BINS).unwrap();
        assert_eq!(rose.count, n);
        for b in &rose.bins {
            // The points' angle (2D) or height (3D) is a lattice of spacing 2 pi / n or 2 / n,
            // over which the bin is two intervals (the orientation and its opposite) of total
            // measure n * share spacings: each interval holds its measure's number of points
            // within 1, the bin within 2, and its density 1 within 2 / (n share).
            let expected = n as f64 * isotropic_share(b.range);
            let tolerance = 2.0 / expected;
            assert!(
                (b.density - 1.0).abs() <= tolerance,
                "{:?}: {} contacts for {expected:.1}, density {}",
                b.range,
                b.count,
                b.density
            );
            assert_eq!(b.mean_force, 1.5);
        }
    }

    #[test]
    fn the_rose_bins_the_contacts_the_fabric_measures() {
        let mut contacts: Vec<_> = evenly_spread(50)
            .into_iter()
            .enumerate()
            .map(|(k, v)| sample(v, k as f64 / 10.0))
            .collect();
        contacts.push(ContactSample {
            j: WALL,
            ..sample(UP, 9.0)
        });
        let threshold = 1.0; // the forces 0 to 1.0 N fall out, and the wall
        let rose = rose(&contacts, threshold, 7).unwrap();
        let fabric = fabrics(&contacts, &[], threshold).all.unwrap();
        assert_eq!(rose.count, fabric.count);
        assert_eq!(rose.count, 39);
        assert_eq!(rose.bins.iter().map(|b| b.count).sum::<usize>(), 39);
        let total: f64 = rose
            .bins
            .iter()
            .map(|b| b.mean_force * b.count as f64)
            .sum::<f64>();
        let mean = total / rose.count as f64;
        assert!((mean - rose.mean_force).abs() < 1e-12 * mean);
        assert_eq!(super::rose(&contacts, 10.0, 7), None);
        // the bins tile the orientations
        let ranges: Vec<_> = rose.bins.iter().map(|b| b.range).collect();
        assert!(ranges.windows(2).all(|w| w[0][1] == w[1][0]));
        let span = ranges[6][1] - ranges[0][0];
        assert!((span - (ORIENTATIONS.end - ORIENTATIONS.start)).abs() < 1e-15);
        let shares: f64 = ranges.iter().map(|&r| isotropic_share(r)).sum();
        assert!((shares - 1.0).abs() < 1e-15);
    }
}
