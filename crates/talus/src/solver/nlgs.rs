//! Nonlinear Gauss–Seidel on the Signorini–Coulomb contact problem (`model.md` section 4):
//! sweeps of the local update (`local.rs`) over the contacts, by one of two schemes
//! ([`Scheme`]): every contact in every sweep until the impulses settle, or only the contacts
//! that may still change (`active_set.rs`).

use super::active_set::active_set;
use super::local::{Ends, update_in};
use super::{BodyVelocity, Contact, Impulse, SolverBodies};
use crate::math::ang_norm2;

/// Which contacts each sweep solves, and when the sweeps stop: the scheme of the NLGS.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scheme {
    /// Every contact in every sweep, until the sweeps have [`Settled`]; with `conjugate`, the
    /// sequence of sweeps is accelerated by the nonsmooth nonlinear conjugate gradient
    /// ([`Conjugate`]).
    FullSweeps {
        /// When the sweeps stop.
        until: Settled,
        /// Whether NNCG extrapolates each sweep's result.
        conjugate: bool,
    },
    /// Only the active contacts are solved (after the rule of MigFlow's queue-driven NLGS):
    /// a grain whose velocity has changed by more than `displacement_tol / dt` since its
    /// contacts were last woken, i.e. enough to move their end-of-step gaps by more than
    /// `displacement_tol` metres, wakes its other contacts; the solve ends when no contact
    /// is awake, so that work goes where the contacts still change.
    ActiveSet {
        /// Largest gap change (m).
        displacement_tol: f64,
        /// Time step (s).
        dt: f64,
    },
}

/// When full sweeps have settled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Settled {
    /// The relative change of the impulses over a sweep is below this, in both the
    /// quadratic-mean and the max norm (`model.md` section 4, LMGC90's criterion).
    Impulses(f64),
    /// No grain's surface moved faster or slower by more than this (m/s) over a sweep
    /// ([`surface_moved`]): the active set's rule at `displacement_tol / dt`, for every grain
    /// at once.
    Surfaces(f64),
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
        apply(bodies, c, c.impulse);
    }
}

/// Applies the impulse `p` at contact `c` to its bodies' velocities.
fn apply(bodies: &mut SolverBodies, c: &Contact, p: Impulse) {
    let mut ends = Ends::load(c, |b| bodies.vel[b]);
    ends.push(c, p.r_n * c.n + p.r_t);
    if c.mu_r_eff > 0.0 {
        ends.push_moment(p.m_r);
    }
    ends.store(c, bodies.grains, |b, v| bodies.vel[b] = v);
}

/// Solves `contacts` until the [`Scheme`]'s tolerance is met and no contact's normal velocity is more
/// than `max_violation` (m/s) below what Signorini asks of it (`u_n + bias >= 0`), or until
/// `max_iter` sweeps (or as many updates) are done; `bodies.vel` ends as the end-of-step
/// velocities.
pub fn solve(
    bodies: &mut SolverBodies,
    contacts: &mut [Contact],
    scheme: Scheme,
    max_violation: f64,
    max_iter: u32,
) -> SolveReport {
    apply_impulses(bodies, contacts);
    let stop = Stop {
        max_violation,
        max_iter,
    };
    match scheme {
        Scheme::FullSweeps { until, conjugate } => sweep(bodies, contacts, until, conjugate, stop),
        Scheme::ActiveSet {
            displacement_tol,
            dt,
        } => active_set(bodies, contacts, displacement_tol, dt, stop),
    }
}

/// What a solve must meet besides its [`Scheme`]'s tolerance, and its budget.
#[derive(Clone, Copy)]
pub(super) struct Stop {
    /// The largest violation of Signorini left, `-(u_n + bias)` (m/s).
    pub(super) max_violation: f64,
    /// The sweeps allowed.
    pub(super) max_iter: u32,
}

impl Stop {
    /// Whether contact `c` leaves Signorini violated by more than allowed, at velocities `vel`.
    #[inline]
    pub(super) fn violated(&self, c: &Contact, vel: &[BodyVelocity]) -> bool {
        c.relative_velocity(vel).dot(c.n) + c.bias < -self.max_violation
    }
}

/// Sweeps every contact in order until the sweeps have [`Settled`] (and no contact violates
/// Signorini by more than allowed), with NNCG's extrapolation after each sweep if
/// `conjugate`: the solve ends on a plain sweep, so that what it returns is what an NLGS
/// sweep leaves.
fn sweep(
    bodies: &mut SolverBodies,
    contacts: &mut [Contact],
    until: Settled,
    conjugate: bool,
    stop: Stop,
) -> SolveReport {
    let mut report = SolveReport::default();
    let mut conjugate = conjugate.then(|| Conjugate::new(contacts.len()));
    // each grain's velocity before the sweep, for `Settled::Surfaces`
    let mut before = match until {
        Settled::Surfaces(_) => bodies.vel[..bodies.grains].to_vec(),
        Settled::Impulses(_) => Vec::new(),
    };
    while report.iterations < stop.max_iter {
        if let Some(cg) = &mut conjugate {
            cg.remember(contacts);
        }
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
        let settled = match until {
            Settled::Impulses(tol) => report.residual < tol && report.residual_max < tol,
            Settled::Surfaces(speed) => !before
                .iter()
                .enumerate()
                .any(|(b, &then)| surface_moved(bodies.vel[b], then, bodies.radius[b], speed)),
        };
        if settled && !contacts.iter().any(|c| stop.violated(c, &bodies.vel)) {
            report.converged = true;
            break;
        }
        if let Some(cg) = &mut conjugate {
            cg.extrapolate(bodies, contacts, sum_dr2);
        }
        if let Settled::Surfaces(_) = until {
            before.copy_from_slice(&bodies.vel[..bodies.grains]);
        }
    }
    report
}

/// The nonsmooth nonlinear conjugate gradient (NNCG) over NLGS sweeps, after Silcowitz,
/// Niebe & Erleben (2010) and Bullet's `btNNCGConstraintSolver`: with `dr_k` the change of
/// the impulses over sweep `k`, each sweep's result is moved on by `beta p`, with
/// `beta = |dr_k|^2 / |dr_(k-1)|^2` and the direction `p <- beta p + dr_k`, and starts again
/// from `p = dr_k` when `beta > 1` (the sweeps diverging from the direction). The
/// extrapolated impulses may leave the Coulomb cone or pull: the next sweep projects them
/// back, and the solve stops only after a sweep.
struct Conjugate {
    /// The impulses before the sweep, then their change over it.
    change: Vec<Impulse>,
    /// The direction `p`.
    direction: Vec<Impulse>,
    /// `|dr|^2` of the last sweep (0 before the first).
    last_norm2: f64,
}

impl Conjugate {
    fn new(contacts: usize) -> Self {
        Conjugate {
            change: vec![Impulse::default(); contacts],
            direction: vec![Impulse::default(); contacts],
            last_norm2: 0.0,
        }
    }

    /// Keeps the impulses before a sweep.
    fn remember(&mut self, contacts: &[Contact]) {
        for (before, c) in self.change.iter_mut().zip(contacts) {
            *before = c.impulse;
        }
    }

    /// Moves the impulses of `contacts` on along the direction after a sweep whose changes
    /// have the squared norm `norm2`, and the bodies' velocities with them.
    fn extrapolate(&mut self, bodies: &mut SolverBodies, contacts: &mut [Contact], norm2: f64) {
        let restart = self.last_norm2 == 0.0 || norm2 > self.last_norm2;
        let beta = if restart {
            0.0
        } else {
            norm2 / self.last_norm2
        };
        self.last_norm2 = norm2;
        let moves = self.change.iter_mut().zip(&mut self.direction);
        for ((change, p), c) in moves.zip(contacts.iter_mut()) {
            *change = c.impulse - *change;
            if restart {
                *p = *change;
                continue;
            }
            let step = beta * *p;
            c.impulse = c.impulse + step;
            apply(bodies, c, step);
            *p = step + *change;
        }
    }
}

/// Whether a grain of radius `r` whose velocity went from `then` to `now` has moved its surface
/// by more than `speed`: `|dv| + r |dw| > speed`. The squares decide without the two square
/// roots but within a hair of the bound (`a + b` lies between `sqrt(a^2 + b^2)` and
/// `sqrt(2 (a^2 + b^2))`), where the sum itself decides, so that the answer is the sum's to
/// the last bit.
#[inline(always)]
pub(super) fn surface_moved(now: BodyVelocity, then: BodyVelocity, r: f64, speed: f64) -> bool {
    let (dv2, dw2) = ((now.v - then.v).length_squared(), ang_norm2(now.w - then.w));
    let square = dv2 + r * r * dw2;
    let bound2 = speed * speed;
    if 2.0 * square < bound2 * (1.0 - MARGIN) {
        false
    } else if square > bound2 * (1.0 + MARGIN) {
        true
    } else {
        dv2.sqrt() + r * dw2.sqrt() > speed
    }
}

/// The relative margin of [`surface_moved`]'s tests on squares, far above their rounding
/// errors (a few units of `f64::EPSILON`).
const MARGIN: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{AngVector, Vector, uniform_sequence};
    use crate::solver::ContactKey;

    /// A column of `n` grains of mass `M` and radius `R` standing on the first (fixed) one,
    /// each just given the step's weight `v = -g dt`, with their contacts cold (no impulse):
    /// at rest, the contact under the `k` grains above carries `k M g dt`.
    fn cold_column(n: usize) -> (SolverBodies, Vec<Contact>) {
        const M: f64 = 1e-6;
        const R: f64 = 1e-4;
        const V: f64 = 9.81e-4;
        let up = Vector::Y;
        let j = 0.4 * M * R * R;
        let fixed = |k: usize, free: f64| if k == 0 { 0.0 } else { free };
        let bodies = SolverBodies {
            grains: n,
            vel: (0..n)
                .map(|k| BodyVelocity {
                    v: fixed(k, -V) * up,
                    ..Default::default()
                })
                .collect(),
            radius: vec![R; n],
            inv_mass: (0..n).map(|k| fixed(k, 1.0 / M)).collect(),
            inv_inertia: (0..n).map(|k| fixed(k, 1.0 / j)).collect(),
            ..Default::default()
        };
        let contacts = (1..n)
            .map(|k| {
                let (im, ii) = (
                    [fixed(k - 1, 1.0 / M), 1.0 / M],
                    [fixed(k - 1, 1.0 / j), 1.0 / j],
                );
                let w_nn = im[0] + im[1];
                Contact {
                    i: (k - 1) as u32,
                    j: k as u32,
                    n: up,
                    a_i: R * up,
                    a_j: -R * up,
                    gap: 0.0,
                    bias: 0.0,
                    inv_mass: im,
                    inv_inertia: ii,
                    inv_w_nn: 1.0 / w_nn,
                    inv_w_tt: 1.0 / (w_nn + R * R * (ii[0] + ii[1])),
                    mu: 0.4,
                    r_c: 0.0,
                    mu_r_eff: 0.0,
                    r_eff: R / 2.0,
                    inv_w_rr: 0.0,
                    impulse: Impulse::default(),
                    key: ContactKey::default(),
                }
            })
            .collect();
        (bodies, contacts)
    }

    #[test]
    fn nncg_finds_the_column_s_weights_in_fewer_sweeps_than_plain_sweeps() {
        let n = 40;
        let sweeps = |conjugate| {
            let (mut bodies, mut contacts) = cold_column(n);
            let until = Settled::Impulses(1e-10);
            let scheme = Scheme::FullSweeps { until, conjugate };
            let report = solve(&mut bodies, &mut contacts, scheme, f64::INFINITY, 1_000_000);
            assert!(report.converged, "conjugate {conjugate}: {report:?}");
            let weight = 1e-6 * 9.81e-4;
            for (k, c) in contacts.iter().enumerate() {
                let expected = (n - 1 - k) as f64 * weight;
                let error = (c.impulse.r_n - expected).abs() / expected;
                assert!(
                    error < 1e-6,
                    "conjugate {conjugate}, contact {k}: {error:e}"
                );
                assert_eq!(c.impulse.r_t, Vector::ZERO);
            }
            report.iterations
        };
        let (plain, nncg) = (sweeps(false), sweeps(true));
        assert!(2 * nncg < plain, "{nncg} sweeps with NNCG, {plain} without");
    }

    #[test]
    fn the_wake_test_on_squares_decides_as_the_sum_of_the_norms() {
        let mut next = uniform_sequence(3);
        let mut vector =
            |scale: f64| Vector::from_array(std::array::from_fn(|_| scale * (next() - 0.5)));
        let (r, tol_u) = (1e-4, 1e-4);
        let (mut woken, mut asleep) = (0, 0);
        for k in 0..20_000 {
            // velocity changes of the order of the bound, some of them right on it
            let dv = vector(2.0 * tol_u);
            let spin = vector(2.0 * tol_u / r);
            #[cfg(feature = "dim2")]
            let dw: AngVector = spin.x;
            #[cfg(feature = "dim3")]
            let dw: AngVector = spin;
            let then = BodyVelocity::default();
            let mut now = BodyVelocity { v: dv, w: dw };
            if k % 4 == 0 {
                // onto the bound itself: |dv| + r |dw| = tol_u up to a rounding
                let sum = now.v.length() + r * ang_norm2(now.w).sqrt();
                now.v *= tol_u / sum;
                now.w *= tol_u / sum;
            }
            let sum = now.v.length() + r * ang_norm2(now.w).sqrt();
            assert_eq!(surface_moved(now, then, r, tol_u), sum > tol_u, "{now:?}");
            if sum > tol_u { woken += 1 } else { asleep += 1 }
        }
        assert!(
            woken > 1000 && asleep > 1000,
            "{woken} woken, {asleep} asleep"
        );
    }
}
