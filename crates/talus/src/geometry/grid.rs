//! A uniform cell grid for the broad phase: grains are binned by the cell of their centre and
//! each grain is compared only with the grains of its own and the neighbouring cells, so the
//! cost is linear in the number of grains.
//!
//! The grid is stored sorted (cell key, grain index), which needs no bound on the extent of the
//! scene: a grain flung far away costs one more cell, not a larger array.

use crate::math::{DIM, Vector};
use rayon::prelude::*;

/// Bits of a cell coordinate in a packed key.
const BITS: u32 = 64 / DIM as u32;
/// Offset that maps signed cell coordinates to unsigned ones.
const BIAS: i64 = 1 << (BITS - 1);

/// The grid: grain indices sorted by the key of their cell.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    cell_size: f64,
    /// `(cell key, grain index)`, sorted.
    entries: Vec<(u64, u32)>,
}

impl CellGrid {
    /// Bins the grains at `positions` in cells of side `cell_size` (m), which must be at least
    /// the largest distance between the centres of two grains that can interact.
    pub fn build(&mut self, positions: &[Vector], cell_size: f64) {
        self.cell_size = cell_size;
        self.entries.clear();
        self.entries.extend(
            positions
                .iter()
                .enumerate()
                .map(|(i, &x)| (key(cell_of(x, cell_size)), i as u32)),
        );
        // unique entries, so the order is the same whatever the threads
        self.entries.par_sort_unstable();
    }

    /// Every pair of grains `[i, j]`, `i < j`, in the same or neighbouring cells for which
    /// `keep(i, j)`, once each; the cells are searched on the pool's threads, and the order is
    /// the cells' whatever the threads.
    pub fn pairs(
        &self,
        positions: &[Vector],
        keep: impl Fn(u32, u32) -> bool + Sync,
    ) -> Vec<[u32; 2]> {
        let runs = self.runs();
        // the runs' cell keys side by side, for the searches below
        let keys: Vec<u64> = runs
            .iter()
            .map(|&(start, _)| self.entries[start].0)
            .collect();
        let pair = |i: u32, j: u32| keep(i.min(j), i.max(j)).then_some([i.min(j), i.max(j)]);
        runs.par_iter()
            .enumerate()
            .fold(Vec::new, |mut found, (r, &(start, end))| {
                let home = &self.entries[start..end];
                for (a, &(_, i)) in home.iter().enumerate() {
                    found.extend(home[a + 1..].iter().filter_map(|&(_, j)| pair(i, j)));
                }
                let cell = cell_of(positions[home[0].1 as usize], self.cell_size);
                // the offsets that differ in the last coordinate only are cells of consecutive
                // keys: one search finds the first, and the others follow it
                for row in HALF_SHELL.chunk_by(|a, b| a[..DIM - 1] == b[..DIM - 1]) {
                    let first = key(add(cell, row[0]));
                    let last = key(add(cell, row[row.len() - 1]));
                    let from = r + 1 + keys[r + 1..].partition_point(|&k| k < first);
                    let cells = keys[from..].iter().take_while(|&&k| k <= last).count();
                    for &(ns, ne) in &runs[from..from + cells] {
                        for &(_, i) in home {
                            found.extend(
                                self.entries[ns..ne].iter().filter_map(|&(_, j)| pair(i, j)),
                            );
                        }
                    }
                }
                found
            })
            // in the cells' order: the halves are joined left to right
            .reduce(Vec::new, |mut left, right| {
                left.extend(right);
                left
            })
    }

    /// The grains of the cells that the box `[lo, hi]` meets, in index order (every grain whose
    /// centre is in the box is one of them); `None` where the box meets more cells than there
    /// are grains, so that testing every grain is cheaper.
    pub fn near(&self, lo: Vector, hi: Vector) -> Option<Vec<u32>> {
        let (from, to) = (cell_of(lo, self.cell_size), cell_of(hi, self.cell_size));
        let cells = (0..DIM).try_fold(1u64, |n, d| {
            let across = u64::try_from(to[d].checked_sub(from[d])?.checked_add(1)?).ok()?;
            n.checked_mul(across)
        })?;
        if cells > self.entries.len() as u64 {
            return None;
        }
        let mut found = Vec::new();
        // each row of cells along the last coordinate is one range of keys
        let mut row = from;
        loop {
            let (mut first, mut last) = (row, row);
            (first[DIM - 1], last[DIM - 1]) = (from[DIM - 1], to[DIM - 1]);
            let (first, last) = (key(first), key(last));
            let start = self.entries.partition_point(|e| e.0 < first);
            let end = self.entries.partition_point(|e| e.0 <= last);
            found.extend(self.entries[start..end].iter().map(|e| e.1));
            // the next row, the first coordinates counted like digits
            let Some(d) = (0..DIM - 1).rev().find(|&d| row[d] < to[d]) else {
                break;
            };
            row[d] += 1;
            row[d + 1..DIM - 1].copy_from_slice(&from[d + 1..DIM - 1]);
        }
        found.sort_unstable();
        Some(found)
    }

    /// The `[start, end)` ranges of `entries` that share one cell, in key order.
    fn runs(&self) -> Vec<(usize, usize)> {
        let mut runs = Vec::new();
        let mut start = 0;
        for k in 1..=self.entries.len() {
            if k == self.entries.len() || self.entries[k].0 != self.entries[start].0 {
                runs.push((start, k));
                start = k;
            }
        }
        runs
    }
}

type Cell = [i64; DIM];

fn cell_of(x: Vector, cell_size: f64) -> Cell {
    let mut c = [0; DIM];
    for (d, c) in c.iter_mut().enumerate() {
        *c = (x[d] / cell_size).floor() as i64;
    }
    c
}

fn add(a: Cell, b: Cell) -> Cell {
    let mut c = a;
    for d in 0..DIM {
        // saturating: the cell of a grain flung absurdly far is the last one
        c[d] = c[d].saturating_add(b[d]);
    }
    c
}

/// Packs cell coordinates into one key whose order is lexicographic in the coordinates, with
/// the first coordinate most significant.
fn key(c: Cell) -> u64 {
    c.iter().fold(0u64, |k, &ci| {
        (k << BITS) | (ci.wrapping_add(BIAS) as u64 & ((1u64 << BITS) - 1))
    })
}

/// The neighbour cells whose key is larger than the home cell's: visiting only these finds
/// each pair of neighbouring cells once.
#[cfg(feature = "dim2")]
const HALF_SHELL: [Cell; 4] = [[0, 1], [1, -1], [1, 0], [1, 1]];
#[cfg(feature = "dim3")]
const HALF_SHELL: [Cell; 13] = [
    [0, 0, 1],
    [0, 1, -1],
    [0, 1, 0],
    [0, 1, 1],
    [1, -1, -1],
    [1, -1, 0],
    [1, -1, 1],
    [1, 0, -1],
    [1, 0, 0],
    [1, 0, 1],
    [1, 1, -1],
    [1, 1, 0],
    [1, 1, 1],
];

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` points at random in the cube [-1, 1]^DIM.
    fn random_points(seed: u64, count: usize) -> Vec<Vector> {
        let mut next = crate::math::uniform_sequence(seed);
        (0..count)
            .map(|_| Vector::from_array(std::array::from_fn(|_| next() * 2.0 - 1.0)))
            .collect()
    }

    /// The grid finds exactly the pairs a brute-force search finds.
    #[test]
    fn grid_pairs_match_brute_force() {
        let positions = random_points(12345, 400);
        let reach = 0.17;
        let mut grid = CellGrid::default();
        grid.build(&positions, reach);
        let mut found = grid.pairs(&positions, |i, j| {
            positions[i as usize].distance(positions[j as usize]) <= reach
        });
        found.sort_unstable();
        let mut expected = Vec::new();
        for i in 0..positions.len() {
            for j in i + 1..positions.len() {
                if positions[i].distance(positions[j]) <= reach {
                    expected.push([i as u32, j as u32]);
                }
            }
        }
        assert!(!expected.is_empty());
        assert_eq!(found, expected);
    }

    /// The grains near a box are those of the cells it meets: every grain inside it, and
    /// none farther than a cell from it.
    #[test]
    fn the_grains_near_a_box_hold_those_inside_it() {
        let positions = random_points(777, 2000);
        let cell = 0.1;
        let mut grid = CellGrid::default();
        grid.build(&positions, cell);
        let (lo, hi) = (Vector::splat(-0.23), Vector::splat(0.31));
        let near = grid.near(lo, hi).expect("a small box");
        assert!(near.is_sorted());
        for (k, x) in positions.iter().enumerate() {
            let inside = x.cmpge(lo).all() && x.cmple(hi).all();
            let close = x.cmpge(lo - cell).all() && x.cmple(hi + cell).all();
            let listed = near.contains(&(k as u32));
            assert!(!inside || listed, "{x} is inside and not listed");
            assert!(close || !listed, "{x} is listed and a cell away");
        }
        assert!(near.len() < positions.len() / 2);
        // a box larger than the grains' cells are many: every grain is cheaper
        assert_eq!(grid.near(Vector::splat(-1e3), Vector::splat(1e3)), None);
    }
}
