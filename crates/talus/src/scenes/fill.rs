//! Filling a region with grains: a random loose fill or a regular lattice.

use crate::math::{DIM, Vector};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rustc_hash::FxHashMap;

/// An axis-aligned box (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// Lower corner.
    pub min: Vector,
    /// Upper corner.
    pub max: Vector,
}

/// Why a region could not be filled.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum FillError {
    /// The grains do not fit.
    #[error("only {placed} of {count} grains fit in the region after {attempts} random tries")]
    TooDense {
        /// Grains placed.
        placed: usize,
        /// Grains asked for.
        count: usize,
        /// Tries made.
        attempts: usize,
    },
}

/// Tries per grain before giving up.
const ATTEMPTS_PER_GRAIN: usize = 2000;

/// `count` non-overlapping grains with radii uniform in `[r_min, r_max]`, placed at random
/// inside `region` (random sequential addition, largest grains first), reproducibly from
/// `seed`. Returns `(centre, radius)` pairs.
pub fn random_fill(
    region: Region,
    count: usize,
    r_min: f64,
    r_max: f64,
    seed: u64,
) -> Result<Vec<(Vector, f64)>, FillError> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut radii: Vec<f64> = (0..count)
        .map(|_| {
            if r_max > r_min {
                rng.random_range(r_min..=r_max)
            } else {
                r_min
            }
        })
        .collect();
    radii.sort_by(|a, b| b.total_cmp(a));
    let cell = 2.0 * r_max;
    let mut cells: FxHashMap<[i64; DIM], Vec<usize>> = FxHashMap::default();
    let mut placed: Vec<(Vector, f64)> = Vec::with_capacity(count);
    let mut attempts = 0;
    for r in radii {
        let lo = region.min + Vector::splat(r);
        let hi = region.max - Vector::splat(r);
        loop {
            if attempts >= ATTEMPTS_PER_GRAIN * count.max(1) {
                return Err(FillError::TooDense {
                    placed: placed.len(),
                    count,
                    attempts,
                });
            }
            attempts += 1;
            let x = Vector::from_array(std::array::from_fn(|d| {
                if hi[d] > lo[d] {
                    rng.random_range(lo[d]..hi[d])
                } else {
                    0.5 * (lo[d] + hi[d])
                }
            }));
            let home = cell_of(x, cell);
            let free = neighbours(home).all(|c| {
                cells.get(&c).is_none_or(|list| {
                    list.iter()
                        .all(|&k| placed[k].0.distance(x) >= placed[k].1 + r)
                })
            });
            if free {
                cells.entry(home).or_default().push(placed.len());
                placed.push((x, r));
                break;
            }
        }
    }
    Ok(placed)
}

/// The sites of a lattice of `spacing` in `region`: at least as many as [`lattice_fill`] lays
/// out there, counted before anything is laid out (a box of a million spacings a side would
/// not fit in memory).
pub fn lattice_sites(region: Region, spacing: f64) -> f64 {
    (0..DIM)
        .map(|d| ((region.max[d] - region.min[d]) / spacing).floor() + 1.0)
        .product()
}

/// Grains of `radius` on a square (2D) or simple cubic (3D) lattice of `spacing` filling
/// `region`, the first grain touching the lower corner.
pub fn lattice_fill(region: Region, radius: f64, spacing: f64) -> Vec<(Vector, f64)> {
    let counts: [usize; DIM] = std::array::from_fn(|d| {
        let span = region.max[d] - region.min[d] - 2.0 * radius;
        if span < 0.0 {
            0
        } else {
            (span / spacing + 1e-9).floor() as usize + 1
        }
    });
    let total: usize = counts.iter().product();
    (0..total)
        .map(|mut k| {
            let x = Vector::from_array(std::array::from_fn(|d| {
                let index = k % counts[d];
                k /= counts[d];
                region.min[d] + radius + index as f64 * spacing
            }));
            (x, radius)
        })
        .collect()
}

/// A rough floor on the face of height `min`'s last coordinate between `min` and `max` (in the
/// other coordinates): one layer of grains resting on it, their radii uniform in
/// `[r_min, r_max]` (reproducibly from `seed`), their centres on a square lattice of spacing
/// `2 r_max` (grains of one radius touch).
pub fn rough_layer(
    min: Vector,
    max: Vector,
    r_min: f64,
    r_max: f64,
    seed: u64,
) -> Vec<(Vector, f64)> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let top = min[DIM - 1];
    let mut layer_top = max;
    layer_top[DIM - 1] = top + 2.0 * r_max;
    let region = Region {
        min,
        max: layer_top,
    };
    lattice_fill(region, r_max, 2.0 * r_max)
        .into_iter()
        .map(|(mut x, _)| {
            let r = rng.random_range(r_min..=r_max);
            x[DIM - 1] = top + r;
            (x, r)
        })
        .collect()
}

fn cell_of(x: Vector, cell: f64) -> [i64; DIM] {
    std::array::from_fn(|d| (x[d] / cell).floor() as i64)
}

/// The home cell and its neighbours.
fn neighbours(home: [i64; DIM]) -> impl Iterator<Item = [i64; DIM]> {
    (0..3usize.pow(DIM as u32)).map(move |mut k| {
        std::array::from_fn(|d| {
            let offset = (k % 3) as i64 - 1;
            k /= 3;
            home[d] + offset
        })
    })
}
