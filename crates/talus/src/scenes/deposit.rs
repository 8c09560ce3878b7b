//! A compact random deposit inside the enclosure of the conical-pile test (`model.md`
//! section 6): grains dropped one by one, each straight down until it touches the floor or a
//! grain already there.

use crate::math::{DIM, UP, Vector, height, radial};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rustc_hash::FxHashMap;

/// Where the deposit goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enclosure {
    /// The centre of its floor, on the axis (m).
    pub base: Vector,
    /// The width of the 2D box or the diameter of the 3D cylinder (m).
    pub width: f64,
}

/// `count` grains with radii uniform in `[r_min, r_max]`, reproducibly from `seed`, laid
/// layer by layer in `enclosure`. A layer is a lattice of drop sites at a pitch of one mean
/// diameter (a row in 2D, a triangular lattice in 3D), offset by half a pitch from the layer
/// below so that grains fall into its hollows; the sites of a layer are taken in random order,
/// each jittered by up to a quarter pitch, and each grain falls along the vertical through its
/// site until it touches the floor or a grain. The result touches nowhere by overlap and has
/// no grain hanging free, so it settles in a few milliseconds. Returns `(centre, radius)`
/// pairs, or `None` if `width` is not wider than a grain.
pub fn deposit(
    enclosure: Enclosure,
    count: usize,
    r_min: f64,
    r_max: f64,
    seed: u64,
) -> Option<Vec<(Vector, f64)>> {
    let half = 0.5 * enclosure.width;
    if half <= r_max {
        return None;
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let pitch = r_min + r_max;
    let cell = 2.0 * r_max;
    let floor = height(enclosure.base);
    let mut columns: FxHashMap<[i64; 2], Vec<usize>> = FxHashMap::default();
    let mut placed: Vec<(Vector, f64)> = Vec::with_capacity(count);
    for layer in 0.. {
        let mut sites = layer_sites(half - 0.5 * pitch, pitch, layer % 2 == 1);
        sites.shuffle(&mut rng);
        for site in sites {
            if placed.len() == count {
                return Some(placed);
            }
            let r = if r_max > r_min {
                rng.random_range(r_min..=r_max)
            } else {
                r_min
            };
            let jitter = Vector::from_array(std::array::from_fn(|d| {
                if d == DIM - 1 {
                    0.0
                } else {
                    rng.random_range(-0.25..=0.25) * pitch
                }
            }));
            let mut at = site + jitter;
            let reach = radial(at).abs();
            if reach > half - r {
                at *= (half - r) / reach;
            }
            let x = drop_height(at, r, floor, &columns, &placed, cell) * UP + at;
            columns
                .entry(column_of(x, cell))
                .or_default()
                .push(placed.len());
            placed.push((x + enclosure.base - floor * UP, r));
        }
    }
    unreachable!("the layers go on until every grain is placed")
}

/// The height at which a grain of radius `r` falling along the vertical through `at` (a
/// horizontal position) first touches the floor or a placed grain, a hair above the touch.
fn drop_height(
    at: Vector,
    r: f64,
    floor: f64,
    columns: &FxHashMap<[i64; 2], Vec<usize>>,
    placed: &[(Vector, f64)],
    cell: f64,
) -> f64 {
    let home = column_of(at, cell);
    let mut y = floor + r;
    for di in -1..=1 {
        for dj in if DIM == 3 { -1..=1 } else { 0..=0 } {
            let Some(list) = columns.get(&[home[0] + di, home[1] + dj]) else {
                continue;
            };
            for &k in list {
                let (x, rk) = placed[k];
                let reach = r + rk;
                let across = radial(x - height(x) * UP - at).abs();
                if across < reach {
                    y = y.max(height(x) + (reach * reach - across * across).sqrt());
                }
            }
        }
    }
    y + 1e-9 * r
}

/// The column of the broad grid that a horizontal position falls in.
fn column_of(x: Vector, cell: f64) -> [i64; 2] {
    let key = |d: usize| {
        if d < DIM - 1 {
            (x[d] / cell).floor() as i64
        } else {
            0
        }
    };
    [key(0), key(1)]
}

/// The drop sites of a layer within `reach` of the axis, at `pitch`, shifted by half a pitch
/// when `offset`.
#[cfg(feature = "dim2")]
fn layer_sites(reach: f64, pitch: f64, offset: bool) -> Vec<Vector> {
    let shift = if offset { 0.5 * pitch } else { 0.0 };
    let n = ((2.0 * reach) / pitch).floor() as i64;
    (0..=n)
        .map(|k| Vector::new(-reach + shift + k as f64 * pitch, 0.0))
        .filter(|x| x.x <= reach)
        .collect()
}

/// The drop sites of a layer within `reach` of the axis, on a triangular lattice of `pitch`,
/// shifted to the lattice's other hollows when `offset`.
#[cfg(feature = "dim3")]
fn layer_sites(reach: f64, pitch: f64, offset: bool) -> Vec<Vector> {
    let row = 0.5 * 3f64.sqrt() * pitch;
    let shift = if offset {
        Vector::new(0.5 * pitch, 0.5 * row / 1.5, 0.0)
    } else {
        Vector::ZERO
    };
    let n = (reach / row).ceil() as i64 + 1;
    let mut sites = Vec::new();
    for j in -n..=n {
        for i in -n..=n {
            let x = Vector::new((i as f64 + 0.5 * j as f64) * pitch, j as f64 * row, 0.0) + shift;
            if radial(x) <= reach {
                sites.push(x);
            }
        }
    }
    sites
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: [f64; 2] = [0.15e-3, 0.3e-3];

    fn enclosure() -> Enclosure {
        Enclosure {
            base: Vector::ZERO,
            width: 0.01,
        }
    }

    #[test]
    fn grains_are_inside_above_the_floor_and_apart() {
        let grains = deposit(enclosure(), 600, R[0], R[1], 3).expect("wide enough");
        assert_eq!(grains.len(), 600);
        for (k, &(x, r)) in grains.iter().enumerate() {
            assert!((R[0]..=R[1]).contains(&r));
            assert!(height(x) >= r, "grain {k} below the floor");
            assert!(
                radial(x).abs() <= 0.005 - r + 1e-15,
                "grain {k} outside the enclosure"
            );
            for &(y, s) in &grains[..k] {
                assert!(x.distance(y) >= r + s, "grains overlap");
            }
        }
    }

    #[test]
    fn every_grain_rests_on_the_floor_or_a_grain() {
        let grains = deposit(enclosure(), 400, R[0], R[1], 5).expect("wide enough");
        for (k, &(x, r)) in grains.iter().enumerate() {
            let on_floor = height(x) - r < 1e-8 * r;
            let on_grain = grains[..k]
                .iter()
                .any(|&(y, s)| x.distance(y) - r - s < 1e-8 * r && height(y) < height(x));
            assert!(on_floor || on_grain, "grain {k} hangs free");
        }
    }

    #[test]
    fn it_is_reproducible_and_refuses_a_narrow_enclosure() {
        let a = deposit(enclosure(), 100, R[0], R[1], 9);
        assert_eq!(a, deposit(enclosure(), 100, R[0], R[1], 9));
        assert_ne!(a, deposit(enclosure(), 100, R[0], R[1], 10));
        let narrow = Enclosure {
            width: 2.0 * R[1],
            ..enclosure()
        };
        assert_eq!(deposit(narrow, 10, R[0], R[1], 1), None);
    }
}
