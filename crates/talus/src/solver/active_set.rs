//! The active-set NLGS ([`super::Scheme::ActiveSet`]): only the contacts that may still
//! change are solved, strip by strip, several strips at once on the pool's threads.

use super::colour::{Disjoint, Strip, neighbours_after, neighbours_before, strips, sweep_order};
use super::local::{Ends, update};
use super::nlgs::{SolveReport, Stop, surface_moved};
use super::{BodyVelocity, Contact, SolverBodies};
use std::sync::atomic::Ordering::{Acquire, Relaxed, Release};
use std::sync::atomic::{AtomicU32, AtomicU64, AtomicUsize};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Sweeps the contacts strip by strip (`colour.rs`: slices along the first axis, several at
/// once on the pool's threads when there are at least [`PARALLEL_CONTACTS`]), each strip in
/// memory order, solving only the active contacts: all of them at first, then those of a
/// grain whose velocity has changed by more than `tol / dt` at its surface (`|dv| + r |dw|`)
/// since its contacts were last woken, or that took part in a single update whose correction
/// `|W_aa dr|` was that large (walls are not moved by impulses, so their contacts are not
/// woken). Work goes where the contacts still change, as with MigFlow's queue. A woken
/// contact is solved in the same sweep if it comes after the one that woke it, else in the
/// next. Ends when a sweep wakes no contact and no contact is left violating Signorini by
/// more than [`Stop::max_violation`]; those that do are woken and swept again.
///
/// MigFlow wakes the neighbours only of a single update above the tolerance. Under a deep
/// pile's weight the updates below it all push the same way, and what they add up to is
/// never corrected: the deepest contacts of `paper-2d-dry` sank into each other by 1.2 r_min
/// within 0.3 s of lift. Measuring each grain's net change since it last woke its contacts
/// catches that sum, since it is what moves their end-of-step gaps. Adding up the sizes of
/// the corrections instead catches it sooner, but corrections that alternate in sign, as in
/// a sliding cluster, then wake each other until `max_iter`.
pub(super) fn active_set(
    bodies: &mut SolverBodies,
    contacts: &mut [Contact],
    tol: f64,
    dt: f64,
    stop: Stop,
) -> SolveReport {
    let m = contacts.len();
    let strips = strips(bodies, contacts);
    let mut local = LocalBodies::new(bodies, contacts);
    let grains = local.grains;
    let awake = AwakeContacts::new(&strips);
    let neighbours = ContactsOfGrains::new(grains, contacts, &awake.bit);
    let mut woke_at = local.vel[..grains].to_vec();
    let order = sweep_order(&strips);
    let threads = if m >= PARALLEL_CONTACTS {
        rayon::current_num_threads()
    } else {
        1
    };
    let (mut updates, mut sweeps, mut woken) = (0, 0, true);
    while sweeps < stop.max_iter {
        let sweep = StripSweep {
            vel: Disjoint::new(&mut local.vel),
            woke_at: Disjoint::new(&mut woke_at),
            radius: &local.radius,
            grains,
            neighbours: &neighbours,
            awake: &awake,
            threads,
            tol_u: tol / dt,
            order: &order,
            done: (0..strips.len()).map(|_| AtomicU32::new(0)).collect(),
            woken: Default::default(),
            strips: split(contacts, &strips),
            ranks: &strips,
        };
        let (n, s, w) = sweep.run(stop.max_iter - sweeps);
        (updates, sweeps, woken) = (updates + n, sweeps + s, w);
        drop(sweep);
        if woken {
            break;
        }
        // the sweeps have converged: wake what still overlaps too much, and sweep again
        let mut violated = false;
        for (k, c) in contacts.iter().enumerate() {
            if stop.violated(c, &local.vel) {
                awake.wake(k, false);
                violated = true;
            }
        }
        // out of sweeps with some left awake: not converged
        woken = violated;
        if !violated {
            break;
        }
    }
    local.give_back(bodies, contacts);
    SolveReport {
        iterations: updates.div_ceil(m.max(1) as u64) as u32,
        updates,
        residual: 0.0,
        residual_max: 0.0,
        converged: !woken,
    }
}

/// The bodies of a solve's contacts, numbered in the order the contacts (sorted by strip)
/// first name them, walls last: the grains a strip touches lie together in memory, so that
/// the threads sweeping other strips do not share their cache lines.
struct LocalBodies {
    /// The body index of each local one.
    global: Vec<u32>,
    /// Grains among them (the first).
    grains: usize,
    vel: Vec<BodyVelocity>,
    radius: Vec<f64>,
}

impl LocalBodies {
    /// The bodies of `contacts`, whose ends it renumbers.
    fn new(bodies: &SolverBodies, contacts: &mut [Contact]) -> Self {
        let mut local_of = vec![u32::MAX; bodies.len()];
        let mut global = Vec::with_capacity(bodies.len());
        for c in contacts.iter() {
            for b in [c.i, c.j] {
                if (b as usize) < bodies.grains && local_of[b as usize] == u32::MAX {
                    local_of[b as usize] = global.len() as u32;
                    global.push(b);
                }
            }
        }
        let grains = global.len();
        for (wall, local) in local_of.iter_mut().enumerate().skip(bodies.grains) {
            *local = global.len() as u32;
            global.push(wall as u32);
        }
        for c in contacts.iter_mut() {
            (c.i, c.j) = (local_of[c.i as usize], local_of[c.j as usize]);
        }
        LocalBodies {
            vel: global.iter().map(|&b| bodies.vel[b as usize]).collect(),
            radius: global.iter().map(|&b| bodies.radius[b as usize]).collect(),
            global,
            grains,
        }
    }

    /// Writes the grains' velocities back to `bodies`, and the body indices back to
    /// `contacts`.
    fn give_back(self, bodies: &mut SolverBodies, contacts: &mut [Contact]) {
        for (&b, &v) in self.global[..self.grains].iter().zip(&self.vel) {
            bodies.vel[b as usize] = v;
        }
        for c in contacts.iter_mut() {
            (c.i, c.j) = (self.global[c.i as usize], self.global[c.j as usize]);
        }
    }
}

/// With fewer contacts than this the strips are swept on one thread: the threads would cost
/// more than they share.
pub const PARALLEL_CONTACTS: usize = 1024;

/// Slots of [`StripSweep::woken`].
const WOKEN_SLOTS: usize = 4;

/// The strips' contacts, each slice locked by the thread that sweeps it (never contended:
/// each is taken up once a sweep).
fn split<'a>(contacts: &'a mut [Contact], strips: &[Strip]) -> Vec<Mutex<&'a mut [Contact]>> {
    let mut slices = Vec::with_capacity(strips.len());
    let (mut rest, mut at) = (contacts, 0);
    for strip in strips {
        let (_, tail) = rest.split_at_mut(strip.contacts.start - at);
        let (slice, tail) = tail.split_at_mut(strip.contacts.len());
        slices.push(Mutex::new(slice));
        (rest, at) = (tail, strip.contacts.end);
    }
    slices
}

/// Which contacts are awake, a bit each. Each strip's bits begin a word of their own, so that
/// no word is written by two threads sweeping two strips at once, and a scan skips 64 sleeping
/// contacts at a time.
struct AwakeContacts {
    words: Vec<AtomicU64>,
    /// The bit of each contact.
    bit: Vec<u32>,
    /// The first word of each strip's bits, then one past the last strip's.
    first_word: Vec<usize>,
}

impl AwakeContacts {
    /// Every contact of `strips` awake.
    fn new(strips: &[Strip]) -> Self {
        let (mut words, mut bit, mut first_word) = (Vec::new(), Vec::new(), vec![0]);
        for strip in strips {
            let first = 64 * words.len();
            bit.extend((0..strip.contacts.len()).map(|k| (first + k) as u32));
            let (full, rest) = (strip.contacts.len() / 64, strip.contacts.len() % 64);
            words.extend((0..full).map(|_| AtomicU64::new(u64::MAX)));
            if rest > 0 {
                words.push(AtomicU64::new((1 << rest) - 1));
            }
            first_word.push(words.len());
        }
        AwakeContacts {
            words,
            bit,
            first_word,
        }
    }

    /// Wakes contact `k`, with a locked `or` if `shared`: the two even neighbours of an odd
    /// strip, swept at once on two threads, may wake its contacts at once. On one thread, a
    /// load and a store.
    #[inline(always)]
    fn wake(&self, k: usize, shared: bool) {
        self.wake_bit(self.bit[k], shared);
    }

    /// [`AwakeContacts::wake`] the contact of bit `bit`.
    #[inline(always)]
    fn wake_bit(&self, bit: u32, shared: bool) {
        let bit = bit as usize;
        let (word, mask) = (&self.words[bit / 64], 1 << (bit % 64));
        if shared {
            word.fetch_or(mask, Relaxed);
        } else {
            word.store(word.load(Relaxed) | mask, Relaxed);
        }
    }

    /// A scan of strip `p`'s awake contacts, in order.
    fn scan(&self, p: usize, strip: &Strip) -> Scan {
        Scan {
            word: self.first_word[p],
            end: self.first_word[p + 1],
            from: 0,
            first_contact: strip.contacts.start,
            first_bit: 64 * self.first_word[p],
        }
    }

    /// The next awake contact of `scan`, put to sleep: found only when the scan reaches it,
    /// so that an update earlier in the strip may wake it.
    #[inline(always)]
    fn next(&self, scan: &mut Scan) -> Option<usize> {
        while scan.word < scan.end {
            let word = &self.words[scan.word];
            let bits = word.load(Relaxed);
            let ahead = bits & (u64::MAX << scan.from);
            if ahead != 0 {
                let b = ahead.trailing_zeros();
                word.store(bits & !(1 << b), Relaxed);
                let bit = 64 * scan.word + b as usize;
                (scan.word, scan.from) = if b == 63 {
                    (scan.word + 1, 0)
                } else {
                    (scan.word, b + 1)
                };
                return Some(scan.first_contact + bit - scan.first_bit);
            }
            (scan.word, scan.from) = (scan.word + 1, 0);
        }
        None
    }
}

/// Where a scan of a strip's awake contacts stands.
struct Scan {
    /// The word it reads, and one past its strip's last.
    word: usize,
    end: usize,
    /// The first bit of `word` not yet scanned.
    from: u32,
    /// The strip's first contact, and its bit.
    first_contact: usize,
    first_bit: usize,
}

/// The state of the active set's sweeps, shared by the threads that sweep the strips.
struct StripSweep<'a> {
    vel: Disjoint<'a, BodyVelocity>,
    /// Each grain's velocity when it last woke its contacts.
    woke_at: Disjoint<'a, BodyVelocity>,
    radius: &'a [f64],
    grains: usize,
    neighbours: &'a ContactsOfGrains,
    awake: &'a AwakeContacts,
    /// The pool's threads that sweep the strips (1 below [`PARALLEL_CONTACTS`]).
    threads: usize,
    /// `tol / dt` (m/s).
    tol_u: f64,
    ranks: &'a [Strip],
    strips: Vec<Mutex<&'a mut [Contact]>>,
    /// The order in which the strips are taken up ([`sweep_order`]).
    order: &'a [usize],
    /// The last sweep each strip finished.
    done: Vec<AtomicU32>,
    /// The last sweep of each of [`WOKEN_SLOTS`] residues that woke a contact: sweep `s`
    /// woke one when slot `s % WOKEN_SLOTS` holds `s` (at most three sweeps are under way or
    /// asked about at once).
    woken: [AtomicU32; WOKEN_SLOTS],
}

impl<'a> StripSweep<'a> {
    /// Sweeps until one wakes no contact, or `max_iter` sweeps, on [`StripSweep::threads`];
    /// returns the updates and sweeps done and whether the last sweep woke any contact.
    ///
    /// The threads take the strips up in [`sweep_order`], sweep after sweep, with no barrier
    /// between sweeps: a strip waits only until the strips it shares grains with are done
    /// with what comes before it ([`StripSweep::waits_of`]), so that a sweep
    /// begins where the last one has finished. A strip of sweep `s + 2` waits until sweep
    /// `s` is done everywhere: if `s` woke no contact, the solve has ended, and sweep `s + 1`
    /// found nothing to do.
    fn run(&self, max_iter: u32) -> (u64, u32, bool) {
        let strips = self.order.len();
        if strips == 0 || max_iter == 0 {
            return (0, 0, max_iter == 0);
        }
        let next = AtomicUsize::new(0);
        let updates = AtomicU64::new(0);
        // the first sweep, if any, that woke no contact
        let ended = AtomicU32::new(u32::MAX);
        // the last sweep known done everywhere
        let complete = AtomicU32::new(0);
        let work = || {
            loop {
                let ticket = next.fetch_add(1, Relaxed);
                let sweep = (ticket / strips) as u32 + 1;
                if sweep > max_iter {
                    break;
                }
                if sweep > 2 {
                    let before = sweep - 2;
                    if complete.load(Acquire) < before {
                        for q in 0..strips {
                            self.wait(q, before);
                        }
                        complete.fetch_max(before, Release);
                    }
                    if !self.woke(before) {
                        ended.fetch_min(before, Relaxed);
                        break;
                    }
                }
                let p = self.order[ticket % strips];
                self.take_up(p, sweep);
                let (n, w) = self.sweep_strip(p);
                updates.fetch_add(n, Relaxed);
                // what the sweep woke is told before it is done: a thread that has seen every
                // strip done with it and reads no wake ends its part of the solve, and the
                // strips it took up then, waited on by the others, would never be swept
                if w {
                    self.woken[sweep as usize % WOKEN_SLOTS].fetch_max(sweep, Relaxed);
                }
                self.done[p].store(sweep, Release);
            }
        };
        // tasks, not a broadcast: a broadcast waits for every thread of the pool, one of which
        // may be busy with another solve (the tests run side by side), while the tasks are
        // taken up by whichever threads are free, and one thread alone finishes the sweeps.
        // On one thread, no hand-over to the pool at all
        if self.threads > 1 {
            rayon::scope(|s| {
                for _ in 1..self.threads {
                    s.spawn(|_| work());
                }
                work();
            });
        } else {
            work();
        }
        let last = ended.into_inner().min(max_iter);
        (updates.into_inner(), last, self.woke(last))
    }

    /// Waits until strip `q` has finished sweep `sweep`; its thread may have been put off the
    /// core, hence the yield.
    fn wait(&self, q: usize, sweep: u32) {
        for spins in 0u32.. {
            if self.done[q].load(Acquire) >= sweep {
                return;
            }
            if spins < 1 << 10 {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    }

    /// Whether sweep `sweep`, done everywhere, woke any contact.
    fn woke(&self, sweep: u32) -> bool {
        sweep > 0 && self.woken[sweep as usize % WOKEN_SLOTS].load(Relaxed) == sweep
    }

    /// What strip `p` waits on in sweep `sweep`, as `(strip, sweep it must have finished)`:
    /// itself with the last sweep, and the strips it shares grains with with what comes
    /// before it (its even neighbours with this sweep, if it is odd; its odd neighbours with
    /// the last one). Only this thread and those strips, done, wake its contacts meanwhile.
    fn waits_of(&self, p: usize, sweep: u32) -> impl Iterator<Item = (usize, u32)> + '_ {
        let before = neighbours_before(self.ranks, p).map(move |q| (q, sweep));
        let after = neighbours_after(self.ranks, p).map(move |q| (q, sweep - 1));
        std::iter::once((p, sweep - 1)).chain(before).chain(after)
    }

    /// Waits until strip `p` may be swept in sweep `sweep`.
    fn take_up(&self, p: usize, sweep: u32) {
        for (q, s) in self.waits_of(p, sweep) {
            self.wait(q, s);
        }
    }

    /// The contacts of strip `p`, locked for its sweep (never contended: each is taken up once
    /// a sweep).
    fn lock(&self, p: usize) -> MutexGuard<'_, &'a mut [Contact]> {
        self.strips[p]
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    /// Solves the awake contacts of strip `p` in order; returns the updates done and whether
    /// any woke others.
    fn sweep_strip(&self, p: usize) -> (u64, bool) {
        let (mut slice, mut scan) = (self.lock(p), self.awake.scan(p, &self.ranks[p]));
        let start = self.ranks[p].contacts.start;
        let (mut updates, mut woke) = (0, false);
        while let Some(k) = self.awake.next(&mut scan) {
            #[allow(unsafe_code)]
            // SAFETY: the strips swept at once share no grain (`run`)
            let w = unsafe { self.visit(k, &mut slice[k - start]) };
            (updates, woke) = (updates + 1, woke | w);
        }
        (updates, woke)
    }

    /// Solves contact `k`, then wakes the contacts of its grains whose velocity changed
    /// enough; returns whether it woke any.
    ///
    /// # Safety
    /// No other thread may touch the velocities of this contact's grains meanwhile, nor
    /// the bits of a contact of theirs.
    #[allow(unsafe_code)]
    #[inline(always)]
    unsafe fn visit(&self, k: usize, c: &mut Contact) -> bool {
        // SAFETY: walls are only read, and the grains are this thread's (the caller's promise)
        let mut ends = Ends::load(c, |b| unsafe { self.vel.get(b) });
        let (_, du2) = update(&mut ends, c);
        let mut woke = false;
        for (b, now) in [c.i, c.j].into_iter().zip(ends.vel) {
            let grain = b as usize;
            if grain >= self.grains {
                continue;
            }
            // SAFETY: as above
            unsafe { self.vel.set(grain, now) };
            let then = unsafe { self.woke_at.get(grain) };
            if du2 > self.tol_u * self.tol_u
                || surface_moved(now, then, self.radius[grain], self.tol_u)
            {
                unsafe { self.woke_at.set(grain, now) };
                woke = true;
                let own = self.awake.bit[k];
                for &other in self.neighbours.of(b) {
                    if other != own {
                        self.awake.wake_bit(other, self.threads > 1);
                    }
                }
            }
        }
        woke
    }
}

/// The contacts of every grain, in compressed rows.
struct ContactsOfGrains {
    start: Vec<u32>,
    /// Their bits in the [`AwakeContacts`], what waking them needs.
    bits: Vec<u32>,
}

impl ContactsOfGrains {
    /// The contacts of the grains among `contacts`' ends, by their `bit`s.
    fn new(grains: usize, contacts: &[Contact], bit: &[u32]) -> Self {
        let mut start = vec![0u32; grains + 1];
        let grain_ends = |c: &Contact| [c.i, c.j].into_iter().filter(|&b| (b as usize) < grains);
        for c in contacts {
            for b in grain_ends(c) {
                start[b as usize + 1] += 1;
            }
        }
        for b in 0..grains {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut list = vec![0u32; start[grains] as usize];
        for (k, c) in contacts.iter().enumerate() {
            for b in grain_ends(c) {
                list[fill[b as usize] as usize] = bit[k];
                fill[b as usize] += 1;
            }
        }
        ContactsOfGrains { start, bits: list }
    }

    /// The bits of the contacts of body `b`: none for a wall.
    fn of(&self, b: u32) -> &[u32] {
        let b = b as usize;
        if b + 1 >= self.start.len() {
            return &[];
        }
        &self.bits[self.start[b] as usize..self.start[b + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_strips_contacts_are_found_awake_in_order_and_put_to_sleep() {
        let strip = |rank, contacts| Strip { rank, contacts };
        let strips = [strip(0, 0..70), strip(2, 70..75), strip(3, 75..200)];
        let awake = AwakeContacts::new(&strips);
        let all = |p: usize| {
            let mut scan = awake.scan(p, &strips[p]);
            std::iter::from_fn(|| awake.next(&mut scan)).collect::<Vec<_>>()
        };
        assert_eq!(all(1), (70..75).collect::<Vec<_>>());
        assert!(all(1).is_empty());
        // a contact woken ahead of the scan is found in the same scan, one behind it in the next
        let mut scan = awake.scan(2, &strips[2]);
        assert_eq!(awake.next(&mut scan), Some(75));
        awake.wake(190, false);
        awake.wake(75, true);
        let rest: Vec<usize> = std::iter::from_fn(|| awake.next(&mut scan)).collect();
        assert_eq!(rest, (76..200).collect::<Vec<_>>());
        assert_eq!(all(2), [75]);
        assert_eq!(all(0).len(), 70);
        awake.wake(69, false);
        awake.wake(0, false);
        assert_eq!(all(0), [0, 69]);
    }
}
