//! Nonlinear Gauss–Seidel on the Signorini–Coulomb contact problem (`model.md` section 4):
//! sweeps of the local update (`local.rs`) over the contacts, by one of two schemes
//! ([`Scheme`]): every contact in every sweep until the impulses settle, or only the contacts
//! that may still change (`active_set.rs`).

use super::active_set::active_set;
use super::local::{Ends, update_in};
use super::{BodyVelocity, Contact, SolverBodies};

/// Which contacts each sweep solves, and when the sweeps stop: the scheme of the NLGS.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scheme {
    /// Every contact in every sweep, until the relative change of the impulses over a sweep
    /// is below `impulse_tol`, in both the quadratic-mean and the max norm (`model.md`
    /// section 4, LMGC90's criterion).
    FullSweeps {
        /// Largest relative change of the impulses.
        impulse_tol: f64,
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
        Scheme::FullSweeps { impulse_tol } => sweep(bodies, contacts, impulse_tol, stop),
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
