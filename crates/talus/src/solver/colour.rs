//! The contacts in strips, so that the NLGS can sweep several strips at once: the strips are
//! slices of the scene along the first axis, at least as wide as the widest contact, so that
//! a grain's contacts lie in two neighbouring strips at most. Strips of even and odd rank are
//! then the two colours of the strips' graph (a path): no two strips of one colour share a
//! grain (walls, which impulses do not move, may be shared), so their sweeps neither read nor
//! write each other's velocities. A sweep does every even strip before its odd neighbours, so
//! its result is the same whatever the threads and their timing. No contact is left over for
//! a serial overflow colour.

use super::{Contact, SolverBodies};
use std::marker::PhantomData;
use std::ops::Range;

/// Strip width over the widest contact. Narrow strips share the work out evenly among the
/// threads; the odd strips are swept right after their even neighbours, so the grains on a
/// strip's edge are still in cache.
const STRIP_WIDTHS: f64 = 2.0;

/// A strip: its rank along the first axis (even or odd is its colour) and its contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct Strip {
    /// Rank along the first axis, from 0 at the contacts' lowest coordinate.
    pub rank: u64,
    /// Its contacts, a range of the slice sorted by [`strips`].
    pub contacts: Range<usize>,
}

/// Sorts `contacts` by strip, keeping their order within a strip, and returns the strips that
/// hold any, in rank order. A contact's strip is the one of its grain end nearer the origin of
/// the first axis, at the bodies' positions.
pub fn strips(bodies: &SolverBodies, contacts: &mut [Contact]) -> Vec<Strip> {
    let grains = bodies.grains;
    let along = |b: u32| bodies.x[b as usize][0];
    let first_end = |c: &Contact| {
        [c.i, c.j]
            .into_iter()
            .filter(|&b| (b as usize) < grains)
            .map(along)
            .fold(f64::INFINITY, f64::min)
    };
    let widest = contacts
        .iter()
        .filter(|c| (c.i as usize) < grains)
        .map(|c| (along(c.i) - along(c.j)).abs())
        .fold(0.0, f64::max);
    let start = contacts.iter().map(first_end).fold(f64::INFINITY, f64::min);
    let width = STRIP_WIDTHS * widest.max(f64::MIN_POSITIVE);
    // (rank, index): unique keys, so the unstable sort is deterministic
    let mut keys: Vec<(u64, usize)> = contacts
        .iter()
        .enumerate()
        .map(|(k, c)| (((first_end(c) - start) / width) as u64, k))
        .collect();
    keys.sort_unstable();
    let sorted: Vec<Contact> = keys.iter().map(|&(_, k)| contacts[k]).collect();
    contacts.copy_from_slice(&sorted);
    let mut strips = Vec::new();
    let mut first = 0;
    for k in 1..=keys.len() {
        if k == keys.len() || keys[k].0 != keys[first].0 {
            strips.push(Strip {
                rank: keys[first].0,
                contacts: first..k,
            });
            first = k;
        }
    }
    strips
}

/// The order in which the strips are taken up, as indices of `strips`: each odd strip after
/// the even strip two to its right (ranks `0, 2, 4, 1, 6, 3, 8, 5...`), so that both its
/// neighbours come before it, the thread sweeping its right neighbour has most likely
/// finished (8 % less time than right after it, on two threads), and the grains they share
/// are still in cache.
pub fn sweep_order(strips: &[Strip]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..strips.len()).collect();
    order.sort_unstable_by_key(|&p| {
        let rank = strips[p].rank;
        let twice = rank.saturating_mul(2);
        if rank & 1 == 0 {
            twice
        } else {
            twice.saturating_add(7)
        }
    });
    order
}

/// The strips that must be swept before strip `p` within a sweep: for an odd strip, its
/// neighbours of even rank; none for an even strip.
pub fn neighbours_before(strips: &[Strip], p: usize) -> impl Iterator<Item = usize> + '_ {
    neighbours(strips, p, strips[p].rank & 1 == 1)
}

/// The strips that share grains with strip `p` and are swept after it within a sweep: for an
/// even strip, its neighbours of odd rank; none for an odd strip.
pub fn neighbours_after(strips: &[Strip], p: usize) -> impl Iterator<Item = usize> + '_ {
    neighbours(strips, p, strips[p].rank & 1 == 0)
}

/// The strips of the ranks next to strip `p`'s, if `any`; none otherwise.
fn neighbours(strips: &[Strip], p: usize, any: bool) -> impl Iterator<Item = usize> + '_ {
    let rank = strips[p].rank;
    [p.wrapping_sub(1), p + 1]
        .into_iter()
        .filter(move |&q| any && strips.get(q).is_some_and(|n| n.rank.abs_diff(rank) == 1))
}

/// A slice whose elements the contacts of one colour read and write from several threads at
/// once, each element by at most one of them: what the colouring guarantees for the grains'
/// velocities. Safe Rust cannot split a slice at indices known only at run time, hence the
/// raw pointer.
pub struct Disjoint<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: PhantomData<&'a mut [T]>,
}

// SAFETY: the elements are `Send`, and the accessors below are `unsafe`: their callers
// promise that no two threads touch one element while either writes it.
#[allow(unsafe_code)]
unsafe impl<T: Send> Sync for Disjoint<'_, T> {}

#[allow(unsafe_code)]
impl<'a, T: Copy> Disjoint<'a, T> {
    /// Borrows `slice` for the lifetime of the view.
    pub fn new(slice: &'a mut [T]) -> Self {
        Disjoint {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            _slice: PhantomData,
        }
    }

    /// Element `k`.
    ///
    /// # Safety
    /// No other thread may write element `k` meanwhile.
    #[inline(always)]
    pub unsafe fn get(&self, k: usize) -> T {
        assert!(k < self.len);
        // SAFETY: in bounds (asserted), and not written meanwhile (the caller's promise)
        unsafe { *self.ptr.add(k) }
    }

    /// Sets element `k`.
    ///
    /// # Safety
    /// No other thread may read or write element `k` meanwhile.
    #[inline(always)]
    pub unsafe fn set(&self, k: usize, value: T) {
        assert!(k < self.len);
        // SAFETY: in bounds (asserted), and touched by this thread alone (the caller's promise)
        unsafe { *self.ptr.add(k) = value }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;
    use crate::solver::{ContactKey, Impulse};

    /// A contact between bodies `i` and `j`, with nothing but its ends set.
    fn contact(i: u32, j: u32) -> Contact {
        Contact {
            i,
            j,
            n: Vector::ZERO,
            a_i: Vector::ZERO,
            a_j: Vector::ZERO,
            gap: 0.0,
            bias: 0.0,
            inv_mass: [0.0; 2],
            inv_inertia: [0.0; 2],
            inv_w_nn: 0.0,
            inv_w_tt: 0.0,
            mu: 0.0,
            r_c: 0.0,
            mu_r_eff: 0.0,
            r_eff: 0.0,
            inv_w_rr: 0.0,
            impulse: Impulse::default(),
            key: ContactKey {
                pair: ((i as u64) << 32) | j as u64,
                feature: 0,
            },
        }
    }

    /// Grains at random in a long box, touching their neighbours within `reach`, and a wall
    /// (body `grains`) touching every fifth grain.
    fn scene() -> (SolverBodies, Vec<Contact>) {
        let mut next = crate::math::uniform_sequence(7);
        let mut bodies = SolverBodies::default();
        bodies.x = (0..600)
            .map(|_| Vector::from_array(std::array::from_fn(|d| next() * [0.1, 0.01, 0.01][d])))
            .collect();
        bodies.grains = bodies.x.len();
        bodies.x.push(Vector::ZERO);
        let reach = 0.004;
        let mut contacts = Vec::new();
        for i in 0..bodies.grains {
            for j in i + 1..bodies.grains {
                if bodies.x[i].distance(bodies.x[j]) <= reach {
                    contacts.push(contact(i as u32, j as u32));
                }
            }
            if i % 5 == 0 {
                contacts.push(contact(bodies.grains as u32, i as u32));
            }
        }
        (bodies, contacts)
    }

    #[test]
    fn a_grains_contacts_lie_in_two_neighbouring_strips_at_most() {
        let (bodies, mut contacts) = scene();
        let before = contacts.clone();
        let strips = strips(&bodies, &mut contacts);
        assert!(strips.len() > 4, "{} strips", strips.len());
        let mut ranks = vec![Vec::new(); bodies.grains];
        for strip in &strips {
            // each strip keeps the contacts' order, and they are all there once
            let keys: Vec<ContactKey> = contacts[strip.contacts.clone()]
                .iter()
                .map(|c| c.key)
                .collect();
            let mut in_order = keys.clone();
            in_order.sort_by_key(|k| before.iter().position(|c| c.key == *k));
            assert_eq!(keys, in_order);
            for c in &contacts[strip.contacts.clone()] {
                for b in [c.i, c.j]
                    .into_iter()
                    .filter(|&b| (b as usize) < bodies.grains)
                {
                    ranks[b as usize].push(strip.rank);
                }
            }
        }
        assert_eq!(strips.last().unwrap().contacts.end, before.len());
        let mut sorted = contacts.iter().map(|c| c.key).collect::<Vec<_>>();
        sorted.sort_unstable();
        let mut expected = before.iter().map(|c| c.key).collect::<Vec<_>>();
        expected.sort_unstable();
        assert_eq!(sorted, expected);
        for r in ranks.iter().filter(|r| !r.is_empty()) {
            let (lo, hi) = (r.iter().min().unwrap(), r.iter().max().unwrap());
            assert!(hi - lo <= 1, "a grain in strips {lo} and {hi}");
        }
    }

    #[test]
    fn odd_strips_come_after_both_their_neighbours() {
        let strip = |rank| Strip {
            rank,
            contacts: 0..0,
        };
        let strips: Vec<Strip> = [0, 1, 3, 4, 7].map(strip).into();
        assert_eq!(sweep_order(&strips), [0, 3, 1, 2, 4]);
        let before = |p| neighbours_before(&strips, p).collect::<Vec<_>>();
        assert_eq!(before(0), [0usize; 0]);
        assert_eq!(before(1), [0]);
        assert_eq!(before(2), [3]);
        assert_eq!(before(3), [0usize; 0]);
        assert_eq!(before(4), [0usize; 0]);
        let full: Vec<Strip> = (0..6).map(strip).collect();
        assert_eq!(sweep_order(&full), [0, 2, 4, 1, 3, 5]);
        assert_eq!(neighbours_before(&full, 3).collect::<Vec<_>>(), [2, 4]);
    }
}
