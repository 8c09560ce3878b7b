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

use super::{Contact, SolverBodies};
use crate::math::{AngVector, ang_norm2, cross, rolling_part};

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
        let p = c.impulse.r_n * c.n + c.impulse.r_t;
        push(bodies, c, p);
        if c.mu_r_eff > 0.0 {
            push_moment(bodies, c, c.impulse.m_r);
        }
    }
}

/// Solves `contacts` until the [`Tolerance`] is met or `max_iter` sweeps (or as many
/// updates) are done; `bodies.vel` ends as the end-of-step velocities.
pub fn solve(
    bodies: &mut SolverBodies,
    contacts: &mut [Contact],
    tolerance: Tolerance,
    max_iter: u32,
) -> SolveReport {
    apply_impulses(bodies, contacts);
    match tolerance {
        Tolerance::Impulse(tol) => sweep(bodies, contacts, tol, max_iter),
        Tolerance::Displacement { tol, dt } => active_set(bodies, contacts, tol, dt, max_iter),
    }
}

/// Sweeps every contact in order until the impulses change by less than `tol` (relative, in
/// both the quadratic-mean and the max norm).
fn sweep(
    bodies: &mut SolverBodies,
    contacts: &mut [Contact],
    tol: f64,
    max_iter: u32,
) -> SolveReport {
    let mut report = SolveReport::default();
    while report.iterations < max_iter {
        let (mut sum_dr2, mut sum_r2, mut max_dr2, mut max_r2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for c in contacts.iter_mut() {
            let (dr2, _) = update(bodies, c);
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
        if report.residual < tol && report.residual_max < tol {
            report.converged = true;
            break;
        }
    }
    report
}

/// Sweeps the contacts in order, solving only the active ones: all of them at first, then
/// those of a grain whose velocity has changed by more than `tol / dt` at its surface
/// (`|dv| + r |dw|`) since its contacts were last woken, or that took part in a single update
/// whose correction `|W_aa dr|` was that large (walls are not moved by impulses, so their
/// contacts are not woken). Work goes where the contacts still change, as with MigFlow's
/// queue, and the sweeps keep the memory order of the contacts. Ends when a sweep wakes no
/// contact.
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
    max_iter: u32,
) -> SolveReport {
    let m = contacts.len();
    let neighbours = ContactsOfGrains::new(bodies.grains, contacts);
    let mut active = vec![true; m];
    // each grain's velocity when it last woke its contacts
    let mut woke_at = bodies.vel[..bodies.grains].to_vec();
    let tol_u = tol / dt;
    let tol2 = tol_u * tol_u;
    let (mut updates, mut sweeps, mut woken) = (0u64, 0u32, true);
    while woken && sweeps < max_iter {
        woken = false;
        for k in 0..m {
            if !active[k] {
                continue;
            }
            active[k] = false;
            updates += 1;
            let (_, du2) = update(bodies, &mut contacts[k]);
            let c = &contacts[k];
            for b in [c.i, c.j] {
                let grain = b as usize;
                let Some(then) = woke_at.get_mut(grain) else {
                    continue;
                };
                let now = bodies.vel[grain];
                let change = (now.v - then.v).length()
                    + bodies.radius[grain] * ang_norm2(now.w - then.w).sqrt();
                if du2 > tol2 || change > tol_u {
                    *then = now;
                    woken = true;
                    for &other in neighbours.of(b) {
                        active[other as usize] = other as usize != k;
                    }
                }
            }
        }
        sweeps += 1;
    }
    SolveReport {
        iterations: updates.div_ceil(m.max(1) as u64) as u32,
        updates,
        residual: 0.0,
        residual_max: 0.0,
        converged: !woken,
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

/// The local Signorini–Coulomb update of one contact, then its rolling resistance if any;
/// returns the squared changes of the impulse (as [`Contact::impulse_norm2`] counts it) and
/// of the contact's own relative velocity `W_aa dr` (the rolling part as `r_eff W_rr dm_r`).
#[inline]
fn update(bodies: &mut SolverBodies, c: &mut Contact) -> (f64, f64) {
    let u = c.relative_velocity(&bodies.vel);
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
    push(bodies, c, dp);
    let mut du2 = (dr_n / c.inv_w_nn).powi(2) + dr_t.length_squared() / (c.inv_w_tt * c.inv_w_tt);
    let mut dr2 = dp.length_squared();
    if c.mu_r_eff > 0.0 {
        // m_r^+ = proj_{|.| <= mu_r r_eff (r_n - r_c)} (m_r - w / W_rr), with the angular
        // velocities the push above left: a Gauss–Seidel step within the contact
        let (w_i, w_j) = (bodies.vel[c.i as usize].w, bodies.vel[c.j as usize].w);
        let trial = old.m_r - rolling_part(w_j - w_i, c.n) * c.inv_w_rr;
        let m_r = project(trial, ang_norm2(trial), c.mu_r_eff * (r_n - c.r_c));
        let dm = m_r - old.m_r;
        c.impulse.m_r = m_r;
        push_moment(bodies, c, dm);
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
        trial * (bound / length2.sqrt())
    } else {
        trial
    }
}

/// Applies the impulse `p` to body `j` and its opposite to body `i`.
#[inline(always)]
fn push(bodies: &mut SolverBodies, c: &Contact, p: crate::Vector) {
    let (i, j) = (c.i as usize, c.j as usize);
    let (mi, mj) = (bodies.inv_mass[i], bodies.inv_mass[j]);
    let (ji, jj) = (bodies.inv_inertia[i], bodies.inv_inertia[j]);
    bodies.vel[j].v += mj * p;
    bodies.vel[j].w += jj * cross(c.a_j, p);
    bodies.vel[i].v -= mi * p;
    bodies.vel[i].w -= ji * cross(c.a_i, p);
}

/// Applies the impulse-moment `m` to body `j` and its opposite to body `i`.
#[inline(always)]
fn push_moment(bodies: &mut SolverBodies, c: &Contact, m: AngVector) {
    let (i, j) = (c.i as usize, c.j as usize);
    bodies.vel[j].w += bodies.inv_inertia[j] * m;
    bodies.vel[i].w -= bodies.inv_inertia[i] * m;
}
