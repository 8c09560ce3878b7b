//! Nonlinear Gauss–Seidel on the Signorini–Coulomb contact problem (`model.md` section 4).
//!
//! For round bodies the diagonal Delassus block `W_aa = H_a^T M^-1 H_a` of a contact is
//! diagonal in (n, t), with `W_nn = 1/m_i + 1/m_j` and `W_tt = W_nn + r_i^2/J_i + r_j^2/J_j`.
//! With the other contacts frozen, the relative velocity at the end of the step is
//! `u^+ = u + W_aa (r^+ - r)`, and the local problem has the closed-form solution
//!
//! ```text
//! normal:     g + dt u_n^+ >= 0,  r_n^+ - r_c >= 0,  complementary
//!             => r_n^+ = max(r_c, r_n - (u_n + g / dt) / W_nn)   (g / dt: `Contact::bias`)
//! tangential: |r_t^+| <= mu (r_n^+ - r_c), sticking when u_t^+ = 0, else sliding against u_t^+
//!             => r_t^+ = proj_{|.| <= mu (r_n^+ - r_c)} (r_t - u_t / W_tt)
//! ```
//!
//! With rolling resistance (`mu_r > 0`, `model.md` section 3), the rolling impulse-moment
//! `m_r` follows, with the relative angular velocity `w = w_j - w_i` the normal and tangential
//! parts leave (in 3D its part perpendicular to `n`: twisting is free) and
//! `W_rr = 1/J_i + 1/J_j`:
//!
//! ```text
//! rolling:    m_r^+ = proj_{|.| <= mu_r r_eff (r_n^+ - r_c)} (m_r - w / W_rr)
//! ```
//!
//! Each update applies the impulse change to both bodies at once (walls have zero inverse
//! mass, so they need no branch).

use super::colour::{Disjoint, Strip, neighbours_after, neighbours_before, strips, sweep_order};
use super::{BodyVelocity, Contact, SolverBodies};
use crate::math::{AngVector, ang_norm2, cross, rolling_part};
use std::sync::atomic::Ordering::{Acquire, Relaxed, Release};
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize};
use std::sync::{Mutex, PoisonError};

/// When the sweeps stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// The relative change of the impulses over a sweep is below this, in both the
    /// quadratic-mean and the max norm (`model.md` section 4, LMGC90's criterion).
    Impulse(f64),
    /// Only the active contacts are solved (after the rule of MigFlow's queue-driven NLGS):
    /// a grain whose velocity has changed by more than `tol / dt` since its contacts were
    /// last woken, i.e. enough to move their end-of-step gaps by more than `tol` metres, wakes
    /// its other contacts; the solve ends when no contact is awake, so that work goes where
    /// the contacts still change.
    Displacement {
        /// Largest gap change (m).
        tol: f64,
        /// Time step (s).
        dt: f64,
    },
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Sweeps done; for the active set, contact updates over the number of contacts, rounded
    /// up.
    pub iterations: u32,
    /// Single-contact updates done (the sweeps times the contacts, for the full sweep).
    pub updates: u64,
    /// Relative quadratic change of the impulses over the last sweep.
    pub residual: f64,
    /// Relative max-norm change of the impulses over the last sweep.
    pub residual_max: f64,
    /// Whether the residuals fell below the tolerance.
    pub converged: bool,
}

/// Applies the current impulses of `contacts` to the bodies' velocities (the warm start).
pub fn apply_impulses(bodies: &mut SolverBodies, contacts: &[Contact]) {
    for c in contacts {
        let mut ends = Ends::load(c, |b| bodies.vel[b]);
        ends.push(c, c.impulse.r_n * c.n + c.impulse.r_t);
        if c.mu_r_eff > 0.0 {
            ends.push_moment(c.impulse.m_r);
        }
        ends.store(c, bodies.grains, |b, v| bodies.vel[b] = v);
    }
}

/// Solves `contacts` until the [`Tolerance`] is met and no contact's normal velocity is more
/// than `max_violation` (m/s) below what Signorini asks of it (`u_n + bias >= 0`), or until
/// `max_iter` sweeps (or as many updates) are done; `bodies.vel` ends as the end-of-step
/// velocities.
pub fn solve(
    bodies: &mut SolverBodies,
    contacts: &mut [Contact],
    tolerance: Tolerance,
    max_violation: f64,
    max_iter: u32,
) -> SolveReport {
    apply_impulses(bodies, contacts);
    let stop = Stop {
        max_violation,
        max_iter,
    };
    match tolerance {
        Tolerance::Impulse(tol) => sweep(bodies, contacts, tol, stop),
        Tolerance::Displacement { tol, dt } => active_set(bodies, contacts, tol, dt, stop),
    }
}

/// What a solve must meet besides its [`Tolerance`], and its budget.
#[derive(Clone, Copy)]
struct Stop {
    /// The largest violation of Signorini left, `-(u_n + bias)` (m/s).
    max_violation: f64,
    /// The sweeps allowed.
    max_iter: u32,
}

impl Stop {
    /// Whether contact `c` leaves Signorini violated by more than allowed, at velocities `vel`.
    #[inline]
    fn violated(&self, c: &Contact, vel: &[BodyVelocity]) -> bool {
        c.relative_velocity(vel).dot(c.n) + c.bias < -self.max_violation
    }
}

/// Sweeps every contact in order until the impulses change by less than `tol` (relative, in
/// both the quadratic-mean and the max norm).
fn sweep(bodies: &mut SolverBodies, contacts: &mut [Contact], tol: f64, stop: Stop) -> SolveReport {
    let mut report = SolveReport::default();
    while report.iterations < stop.max_iter {
        let (mut sum_dr2, mut sum_r2, mut max_dr2, mut max_r2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for c in contacts.iter_mut() {
            let (dr2, _) = update_in(bodies, c);
            let r2 = c.impulse_norm2();
            sum_dr2 += dr2;
            sum_r2 += r2;
            max_dr2 = max_dr2.max(dr2);
            max_r2 = max_r2.max(r2);
        }
        report.iterations += 1;
        report.updates += contacts.len() as u64;
        (report.residual, report.residual_max) = if sum_r2 > 0.0 {
            ((sum_dr2 / sum_r2).sqrt(), (max_dr2 / max_r2).sqrt())
        } else {
            (0.0, 0.0)
        };
        if report.residual < tol
            && report.residual_max < tol
            && !contacts.iter().any(|c| stop.violated(c, &bodies.vel))
        {
            report.converged = true;
            break;
        }
    }
    report
}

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
/// a sliding cluster, then wake each other until `max_iter`. Either way a pile at rest still
/// creeps at about `tol / dt` (README, deviations).
fn active_set(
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
    let neighbours = ContactsOfGrains::new(grains, contacts);
    let active: Vec<AtomicBool> = (0..m).map(|_| AtomicBool::new(true)).collect();
    let mut woke_at = local.vel[..grains].to_vec();
    let order = sweep_order(&strips);
    let strip_of: Vec<u32> = strips
        .iter()
        .enumerate()
        .flat_map(|(p, strip)| strip.contacts.clone().map(move |_| p as u32))
        .collect();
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
            active: &active,
            tol_u: tol / dt,
            order: &order,
            done: (0..strips.len()).map(|_| AtomicU32::new(0)).collect(),
            awake: (0..strips.len()).map(|_| AtomicBool::new(true)).collect(),
            woken: Default::default(),
            strip_of: &strip_of,
            strips: split(contacts, &strips),
            ranks: &strips,
        };
        let (n, s, w) = sweep.run(stop.max_iter - sweeps, threads);
        (updates, sweeps, woken) = (updates + n, sweeps + s, w);
        drop(sweep);
        if woken {
            break;
        }
        // the sweeps have converged: wake what still overlaps too much, and sweep again
        let mut violated = false;
        for (c, flag) in contacts.iter().zip(&active) {
            if stop.violated(c, &local.vel) {
                flag.store(true, Relaxed);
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

/// The state of the active set's sweeps, shared by the threads that sweep the strips.
struct StripSweep<'a> {
    vel: Disjoint<'a, BodyVelocity>,
    /// Each grain's velocity when it last woke its contacts.
    woke_at: Disjoint<'a, BodyVelocity>,
    radius: &'a [f64],
    grains: usize,
    neighbours: &'a ContactsOfGrains,
    active: &'a [AtomicBool],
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
    /// Whether a strip may hold an active contact: a strip that holds none is not scanned.
    awake: Vec<AtomicBool>,
    /// The strip of each contact (an index of `strips`).
    strip_of: &'a [u32],
}

impl StripSweep<'_> {
    /// Sweeps until one wakes no contact, or `max_iter` sweeps, on `threads` threads of the
    /// pool; returns the updates and sweeps done and whether the last sweep woke any contact.
    ///
    /// The threads take the strips up in [`sweep_order`], sweep after sweep, with no barrier
    /// between sweeps: a strip waits only until the strips it shares grains with are done
    /// with what comes before it (its even neighbours with this sweep, if it is odd; its odd
    /// neighbours and itself with the last one), so that a sweep begins where the last one
    /// has finished. A strip of sweep `s + 2` waits until sweep `s` is done everywhere: if `s`
    /// woke no contact, the solve has ended, and sweep `s + 1` found nothing to do.
    fn run(&self, max_iter: u32, threads: usize) -> (u64, u32, bool) {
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
                self.wait(p, sweep - 1);
                for q in neighbours_before(self.ranks, p) {
                    self.wait(q, sweep);
                }
                for q in neighbours_after(self.ranks, p) {
                    self.wait(q, sweep - 1);
                }
                // only this thread and the strips done before it (or this strip's own
                // contacts, later in its scan) wake this strip's contacts meanwhile
                if self.awake[p].load(Relaxed) {
                    self.awake[p].store(false, Relaxed);
                    let mut slice = self.strips[p]
                        .lock()
                        .unwrap_or_else(PoisonError::into_inner);
                    let (n, w) = self.sweep_strip(self.ranks[p].contacts.start, &mut slice);
                    updates.fetch_add(n, Relaxed);
                    if w {
                        self.woken[sweep as usize % WOKEN_SLOTS].fetch_max(sweep, Relaxed);
                    }
                }
                self.done[p].store(sweep, Release);
            }
        };
        // tasks, not a broadcast: a broadcast waits for every thread of the pool, one of which
        // may be busy with another solve (the tests run side by side), while the tasks are
        // taken up by whichever threads are free, and one thread alone finishes the sweeps.
        // On one thread, no hand-over to the pool at all
        if threads > 1 {
            rayon::scope(|s| {
                for _ in 1..threads {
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

    /// Solves the active contacts of one strip, `contacts` from index `start`, in order;
    /// returns the updates done and whether any woke others.
    fn sweep_strip(&self, start: usize, contacts: &mut [Contact]) -> (u64, bool) {
        let (mut updates, mut woke) = (0, false);
        for (k, c) in (start..).zip(contacts) {
            // a load and a store, not a swap: no other thread touches this flag meanwhile,
            // and a locked swap on every contact scanned costs a third of the sweep
            if self.active[k].load(Relaxed) {
                self.active[k].store(false, Relaxed);
                #[allow(unsafe_code)]
                // SAFETY: the strips swept at once share no grain (`sweep`)
                let w = unsafe { self.visit(k, c) };
                (updates, woke) = (updates + 1, woke | w);
            }
        }
        (updates, woke)
    }

    /// Solves contact `k`, then wakes the contacts of its grains whose velocity changed
    /// enough; returns whether it woke any.
    ///
    /// # Safety
    /// No other thread may touch the velocities of this contact's grains meanwhile, nor
    /// the flag of a contact of theirs.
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
            let change =
                (now.v - then.v).length() + self.radius[grain] * ang_norm2(now.w - then.w).sqrt();
            if du2 > self.tol_u * self.tol_u || change > self.tol_u {
                unsafe { self.woke_at.set(grain, now) };
                woke = true;
                for &other in self.neighbours.of(b) {
                    let other = other as usize;
                    self.active[other].store(other != k, Relaxed);
                    if other != k {
                        self.awake[self.strip_of[other] as usize].store(true, Relaxed);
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
    contacts: Vec<u32>,
}

impl ContactsOfGrains {
    fn new(grains: usize, contacts: &[Contact]) -> Self {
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
                list[fill[b as usize] as usize] = k as u32;
                fill[b as usize] += 1;
            }
        }
        ContactsOfGrains {
            start,
            contacts: list,
        }
    }

    /// The contacts of body `b`: none for a wall.
    fn of(&self, b: u32) -> &[u32] {
        let b = b as usize;
        if b + 1 >= self.start.len() {
            return &[];
        }
        &self.contacts[self.start[b] as usize..self.start[b + 1] as usize]
    }
}

/// The velocities of a contact's bodies `i` and `j`, with their inverse masses and inertias:
/// what one update reads and changes.
struct Ends {
    vel: [BodyVelocity; 2],
    inv_mass: [f64; 2],
    inv_inertia: [f64; 2],
}

impl Ends {
    /// The ends of `c`, their velocities read with `vel`.
    #[inline(always)]
    fn load(c: &Contact, vel: impl Fn(usize) -> BodyVelocity) -> Self {
        Ends {
            vel: [vel(c.i as usize), vel(c.j as usize)],
            inv_mass: c.inv_mass,
            inv_inertia: c.inv_inertia,
        }
    }

    /// Writes the velocities of the grain ends of `c` back with `set` (a wall's is unchanged).
    #[inline(always)]
    fn store(&self, c: &Contact, grains: usize, mut set: impl FnMut(usize, BodyVelocity)) {
        for (b, v) in [c.i, c.j].into_iter().zip(self.vel) {
            if (b as usize) < grains {
                set(b as usize, v);
            }
        }
    }

    /// Applies the impulse `p` to body `j` and its opposite to body `i`.
    #[inline(always)]
    fn push(&mut self, c: &Contact, p: crate::Vector) {
        let [bi, bj] = &mut self.vel;
        let ([mi, mj], [ji, jj]) = (self.inv_mass, self.inv_inertia);
        bj.v += mj * p;
        bj.w += jj * cross(c.a_j, p);
        bi.v -= mi * p;
        bi.w -= ji * cross(c.a_i, p);
    }

    /// Applies the impulse-moment `m` to body `j` and its opposite to body `i`.
    #[inline(always)]
    fn push_moment(&mut self, m: AngVector) {
        let [bi, bj] = &mut self.vel;
        bj.w += self.inv_inertia[1] * m;
        bi.w -= self.inv_inertia[0] * m;
    }
}

/// One [`update`] on the bodies' own arrays, for the sweeps on one thread.
fn update_in(bodies: &mut SolverBodies, c: &mut Contact) -> (f64, f64) {
    let mut ends = Ends::load(c, |b| bodies.vel[b]);
    let changes = update(&mut ends, c);
    ends.store(c, bodies.grains, |b, v| bodies.vel[b] = v);
    changes
}

/// The local Signorini–Coulomb update of one contact, then its rolling resistance if any;
/// returns the squared changes of the impulse (as [`Contact::impulse_norm2`] counts it) and
/// of the contact's own relative velocity `W_aa dr` (the rolling part as `r_eff W_rr dm_r`).
#[inline(always)]
fn update(ends: &mut Ends, c: &mut Contact) -> (f64, f64) {
    let u = c.relative_velocity_of(ends.vel);
    let u_n = u.dot(c.n);
    let u_t = u - u_n * c.n;
    let old = c.impulse;
    // r_n^+ = max(r_c, r_n - (u_n + g/dt) / W_nn)
    let r_n = (old.r_n - (u_n + c.bias) * c.inv_w_nn).max(c.r_c);
    // r_t^+ = proj_{|.| <= mu (r_n - r_c)} (r_t - u_t / W_tt)
    let trial = old.r_t - u_t * c.inv_w_tt;
    let r_t = project(trial, trial.length_squared(), c.mu * (r_n - c.r_c));
    c.impulse.r_n = r_n;
    c.impulse.r_t = r_t;
    let (dr_n, dr_t) = (r_n - old.r_n, r_t - old.r_t);
    let dp = dr_n * c.n + dr_t;
    ends.push(c, dp);
    let mut du2 = (dr_n / c.inv_w_nn).powi(2) + dr_t.length_squared() / (c.inv_w_tt * c.inv_w_tt);
    let mut dr2 = dp.length_squared();
    if c.mu_r_eff > 0.0 {
        // m_r^+ = proj_{|.| <= mu_r r_eff (r_n - r_c)} (m_r - w / W_rr), with the angular
        // velocities the push above left: a Gauss–Seidel step within the contact
        let [b_i, b_j] = ends.vel;
        let trial = old.m_r - rolling_part(b_j.w - b_i.w, c.n) * c.inv_w_rr;
        let m_r = project(trial, ang_norm2(trial), c.mu_r_eff * (r_n - c.r_c));
        let dm = m_r - old.m_r;
        c.impulse.m_r = m_r;
        ends.push_moment(dm);
        let dm2 = ang_norm2(dm);
        dr2 += dm2 / (c.r_eff * c.r_eff);
        du2 += dm2 * (c.r_eff / c.inv_w_rr).powi(2);
    }
    (dr2, du2)
}

/// `trial`, of squared length `length2`, projected on the ball of radius `bound` (>= 0); the
/// square root is taken only when it slides, which most contacts of a resting pile do not.
#[inline(always)]
fn project<T: std::ops::Mul<f64, Output = T>>(trial: T, length2: f64, bound: f64) -> T {
    if length2 > bound * bound {
        slide(trial, length2, bound)
    } else {
        trial
    }
}

/// [`project`]'s sliding case, out of line: a branch the processor predicts, where the
/// compiler would otherwise take the square root and the division on every update.
#[cold]
#[inline(never)]
fn slide<T: std::ops::Mul<f64, Output = T>>(trial: T, length2: f64, bound: f64) -> T {
    trial * (bound / length2.sqrt())
}
