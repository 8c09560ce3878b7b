//! One Moreau–Jean step of the contact dynamics (`model.md` sections 2–4) on the bodies'
//! arrays: prediction, contact preparation, the NLGS solve, the push-out, the integration and
//! the warm start's bookkeeping.
//!
//! With `theta` in [0.5, 1], contact geometry is taken at the predicted configuration
//! `q_m = q^n + (1 - theta) dt v^n` and Signorini is imposed on `g_m + dt u_n^{n+1} >= 0`, so
//! that the end-of-step gap `g_m + theta dt u_n^{n+1}` stays non-negative (the scheme of
//! LMGC90; with `theta = 1` it is the plain `g^n + dt u_n^{n+1} >= 0`). Then
//! `q^{n+1} = q^n + dt ((1 - theta) v^n + theta v^{n+1} + w)`, where `w` is the split-impulse
//! pseudo-velocity that removes residual overlap at most `max_push_speed`: the overlap a
//! contact starts the step with is left out of the velocity problem (`g_m - min(g^n, 0)` in
//! place of `g_m`) and pushed out by a position correction, so that the push-out leaves no
//! kinetic energy behind; an overlap within the slop ([`push_out`]) is left as it is.

use super::{
    BodyVelocity, Contact, ContactKey, Impulse, Scheme, Settled, SolverBodies, WarmStart, pair_key,
    solve,
};
use crate::materials::MaterialTable;
use crate::math::{ANG_ZERO, Vector, pose, rolling_part, rotate};
use crate::params::{Acceleration, OVERLAP_TOL_REL, SolverParams};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// What a step reads besides the bodies.
pub struct StepInput<'a> {
    /// The time step (s).
    pub dt: f64,
    /// The acceleration of gravity (m/s^2).
    pub gravity: Vector,
    /// The `[solver]` settings.
    pub solver: &'a SolverParams,
    /// Friction and rolling resistance of each pair of materials.
    pub materials: &'a MaterialTable,
    /// The broad phase's candidate contacts `[i, j, feature]`.
    pub candidates: &'a [[u32; 3]],
    /// The capillary bridges' cohesive impulses over the step (N s, <= 0), by pair key.
    pub cohesion: &'a FxHashMap<u64, f64>,
}

/// What a step measured of itself.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// NLGS sweeps (over all sub-steps).
    pub iterations: u32,
    /// Single-contact NLGS updates (the push-out's not counted).
    pub updates: u64,
    /// Relative quadratic change of the impulses over the last sweep.
    pub residual: f64,
    /// Whether the solve converged within `max_iter` (in every sub-step).
    pub converged: bool,
    /// Sub-steps the step was done in (1 unless a body would have travelled more than
    /// `solver.max_step_travel` smallest radii).
    pub sub_steps: u32,
    /// Contacts in the problem (pairs within the alert distance).
    pub contacts: usize,
    /// Contacts carrying a normal impulse.
    pub active_contacts: usize,
    /// Largest overlap at the end of the step (m), from the linearised gaps.
    pub max_overlap: f64,
}

/// Solves the contact problem of the step, integrates the bodies and keeps the impulses for
/// the next step's warm start. A step in which a body would travel more than
/// `solver.max_step_travel` smallest radii is done as that many sub-steps, each with its own
/// contact geometry, so that the linearised gaps stay close to the true ones.
pub fn step(
    input: &StepInput,
    bodies: &mut SolverBodies,
    contacts: &mut Vec<Contact>,
    warm_start: &mut WarmStart,
) -> StepReport {
    let r_min = bodies.radius[..bodies.grains]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let sub_steps = sub_steps(bodies, input.dt, input.solver, r_min);
    let h = input.dt / sub_steps as f64;
    let mut step = StepReport {
        converged: true,
        sub_steps,
        ..StepReport::default()
    };
    for _ in 0..sub_steps {
        let sub = sub_step(
            input,
            bodies,
            contacts,
            warm_start,
            h,
            1.0 / sub_steps as f64,
            r_min,
        );
        step = StepReport {
            iterations: step.iterations + sub.iterations,
            updates: step.updates + sub.updates,
            residual: sub.residual,
            converged: step.converged && sub.converged,
            contacts: sub.contacts,
            active_contacts: sub.active_contacts,
            max_overlap: step.max_overlap.max(sub.max_overlap),
            ..step
        };
    }
    step
}

/// The NLGS scheme of the settings for a step of `dt` seconds: without acceleration, the
/// active set where a displacement tolerance is set; otherwise full sweeps, until no grain's
/// surface velocity changes by more than that tolerance over `dt`, or else to the impulse
/// tolerance.
fn scheme(solver: &SolverParams, dt: f64) -> Scheme {
    let conjugate = solver.acceleration == Acceleration::Nncg;
    match solver.displacement_tol {
        Some(displacement_tol) if !conjugate => Scheme::ActiveSet {
            displacement_tol,
            dt,
        },
        Some(displacement_tol) => Scheme::FullSweeps {
            until: Settled::Surfaces(displacement_tol / dt),
            conjugate,
        },
        None => Scheme::FullSweeps {
            until: Settled::Impulses(solver.tol),
            conjugate,
        },
    }
}

/// How many sub-steps the step takes: enough that no body travels more than
/// `solver.max_step_travel` smallest grain radii (`r_min`) in one.
fn sub_steps(bodies: &SolverBodies, dt: f64, solver: &SolverParams, r_min: f64) -> u32 {
    let travel = bodies.max_speed() * dt / (solver.max_step_travel * r_min);
    if travel > 1.0 {
        travel.ceil().min(MAX_SUB_STEPS as f64) as u32
    } else {
        1
    }
}

/// The most sub-steps of one step: a body that would need more (a pile blown apart) takes
/// longer strides rather than stall the run.
const MAX_SUB_STEPS: u32 = 1 << 16;

/// One Moreau–Jean (sub-)step of `h` seconds, with `cohesion_share` of the step's cohesive
/// impulses, among grains whose smallest radius is `r_min`.
fn sub_step(
    input: &StepInput,
    bodies: &mut SolverBodies,
    contacts: &mut Vec<Contact>,
    warm_start: &mut WarmStart,
    h: f64,
    cohesion_share: f64,
    r_min: f64,
) -> StepReport {
    let StepInput {
        solver,
        gravity,
        materials,
        candidates,
        cohesion,
        ..
    } = *input;
    let (dt, theta) = (h, solver.theta);
    let start = bodies.vel.clone();
    let lead = (1.0 - theta) * dt;
    let x_mid: Vec<Vector> = bodies
        .x
        .iter()
        .zip(&start)
        .map(|(&x, b)| x + lead * b.v)
        .collect();

    // a fixed grain (zero inverse mass) is not weighed
    let weighed = bodies.vel[..bodies.grains].iter_mut().zip(&bodies.inv_mass);
    for (b, _) in weighed.filter(|(_, im)| **im > 0.0) {
        b.v += dt * gravity;
    }
    contacts.clear();
    let cohesion = Cohesion {
        impulses: cohesion,
        share: cohesion_share,
    };
    contacts.par_extend(prepare(
        bodies, &start, &x_mid, candidates, solver, dt, materials, warm_start, &cohesion,
    ));
    let overlap_tol = solver.overlap_tol.unwrap_or(OVERLAP_TOL_REL * r_min);
    let report = solve(
        bodies,
        contacts,
        scheme(solver, dt),
        overlap_tol / dt,
        solver.max_iter,
    );
    let push = push_out(bodies, contacts, solver, dt, overlap_tol);

    warm_start.clear();
    let mut max_overlap = 0.0f64;
    let mut active = 0;
    for c in contacts.iter() {
        if c.impulse != Impulse::default() {
            warm_start.insert(c.key, c.impulse);
        }
        active += usize::from(c.impulse.r_n > 0.0);
        let pushed = push
            .as_deref()
            .map_or(0.0, |w| c.relative_velocity(w).dot(c.n));
        max_overlap = max_overlap.max(-(end_gap(c, &bodies.vel, theta, dt) + dt * pushed));
    }
    advance(bodies, &start, push.as_deref(), dt, theta);
    StepReport {
        iterations: report.iterations,
        updates: report.updates,
        residual: report.residual,
        converged: report.converged,
        sub_steps: 1,
        contacts: contacts.len(),
        active_contacts: active,
        max_overlap,
    }
}

/// The cohesive impulses of the step's bridges, of which a sub-step takes its share.
struct Cohesion<'a> {
    impulses: &'a FxHashMap<u64, f64>,
    share: f64,
}

impl Cohesion<'_> {
    /// The cohesive impulse of the pair with key `key` over the sub-step (0 without a bridge).
    fn of(&self, key: u64) -> f64 {
        self.impulses.get(&key).map_or(0.0, |r_c| r_c * self.share)
    }
}

/// The gap at the end of the step, linearised: `g_m + theta dt u_n^{n+1}` (m).
fn end_gap(c: &Contact, vel: &[BodyVelocity], theta: f64, dt: f64) -> f64 {
    c.gap + theta * dt * c.relative_velocity(vel).dot(c.n)
}

/// The split-impulse pseudo-velocities that remove the overlap left at the end of the step
/// beyond the slop, half the step's `overlap_tol`, at most `max_push_speed`: a frictionless
/// NLGS on the contacts overlapping by more than the slop, with `g_end + slop + dt w_n >= 0`,
/// solved on velocities that enter the positions only. `None` when nothing overlaps by more.
///
/// An overlap within the slop is what a converged solve leaves (it may add `overlap_tol` in a
/// step), as with Box2D's linear slop: pushing it out too only moves the grains of a pile at
/// rest by the push-out's own error every step, which the next solve meets as new work and
/// leaves as new velocities (the pile then never stops: `docs/numerics.md`).
fn push_out(
    bodies: &mut SolverBodies,
    contacts: &[Contact],
    solver: &SolverParams,
    dt: f64,
    overlap_tol: f64,
) -> Option<Vec<BodyVelocity>> {
    let theta = solver.theta;
    let limit = solver.max_push_speed * dt;
    let slop = overlap_tol / 2.0;
    let mut overlapping: Vec<Contact> = contacts
        .iter()
        .filter_map(|c| {
            let excess = end_gap(c, &bodies.vel, theta, dt) + slop;
            (excess < 0.0).then(|| Contact {
                bias: excess.max(-limit) / dt,
                mu: 0.0,
                r_c: 0.0,
                mu_r_eff: 0.0,
                impulse: Impulse::default(),
                ..*c
            })
        })
        .collect();
    if overlapping.is_empty() {
        return None;
    }
    let resting = vec![BodyVelocity::default(); bodies.len()];
    let velocities = std::mem::replace(&mut bodies.vel, resting);
    solve(
        bodies,
        &mut overlapping,
        scheme(solver, dt),
        // its own bias is the overlap it removes, a part of it in this step
        f64::INFINITY,
        solver.max_iter,
    );
    Some(std::mem::replace(&mut bodies.vel, velocities))
}

/// The contacts of the candidate pairs at the predicted configuration `x_mid` of a step of
/// `dt` seconds, warm started from the previous step's impulses, with the cohesive impulse of
/// their bridge (0 if none).
#[allow(clippy::too_many_arguments)]
fn prepare<'a>(
    bodies: &'a SolverBodies,
    start: &'a [BodyVelocity],
    x_mid: &'a [Vector],
    candidates: &'a [[u32; 3]],
    solver: &SolverParams,
    dt: f64,
    materials: &'a MaterialTable,
    warm_start: &'a WarmStart,
    cohesion: &'a Cohesion<'a>,
) -> impl ParallelIterator<Item = Contact> + 'a {
    let lead = (1.0 - solver.theta) * dt;
    let wall_poses: Vec<_> = (bodies.grains..bodies.len())
        .map(|k| pose(x_mid[k], rotate(bodies.q[k], bodies.vel[k].w, lead)))
        .collect();
    candidates
        .par_iter()
        .enumerate()
        .filter_map(move |(k, &[i, j, feature])| {
            let (iu, ju) = (i as usize, j as usize);
            // a bridge to a wall acts through its pair's nearest part, which comes first
            let first_of_pair = k == 0 || candidates[k - 1][..2] != [i, j];
            let r_j = bodies.radius[ju];
            let (n, gap, a_i, r_eff) = if iu < bodies.grains {
                let x_ij = x_mid[ju] - x_mid[iu];
                let d = x_ij.length();
                let r_i = bodies.radius[iu];
                (
                    x_ij / d,
                    d - r_i - r_j,
                    r_i * x_ij / d,
                    r_i * r_j / (r_i + r_j),
                )
            } else {
                let k = iu - bodies.grains;
                let wc =
                    bodies.walls[k]
                        .0
                        .feature_contact(&wall_poses[k], feature, x_mid[ju], r_j)?;
                (wc.normal, wc.gap, wc.point - x_mid[iu], r_j)
            };
            let a_j = -r_j * n;
            let (im, ij) = (&bodies.inv_mass, &bodies.inv_inertia);
            let w_nn = im[iu] + im[ju];
            // two fixed bodies (fixed grains, or one against a wall) have nothing to solve
            if w_nn == 0.0 {
                return None;
            }
            let w_tt = w_nn + a_i.length_squared() * ij[iu] + a_j.length_squared() * ij[ju];
            let (ma, mb) = (bodies.material[iu], bodies.material[ju]);
            let w_rr = ij[iu] + ij[ju];
            // nothing to resist when neither body can turn
            let (mu_r_eff, inv_w_rr) = match materials.rolling_resistance(ma, mb) {
                mu_r if mu_r > 0.0 && w_rr > 0.0 => (mu_r * r_eff, 1.0 / w_rr),
                _ => (0.0, 0.0),
            };
            let pair = pair_key(bodies.id[iu], bodies.id[ju]);
            let key = ContactKey { pair, feature };
            let impulse = warm_start
                .get(&key)
                .map_or(Impulse::default(), |w| Impulse {
                    r_n: w.r_n,
                    r_t: w.r_t - w.r_t.dot(n) * n,
                    m_r: if mu_r_eff > 0.0 {
                        rolling_part(w.m_r, n)
                    } else {
                        ANG_ZERO
                    },
                });
            let mut contact = Contact {
                i,
                j,
                n,
                a_i,
                a_j,
                gap,
                bias: 0.0,
                inv_mass: [im[iu], im[ju]],
                inv_inertia: [ij[iu], ij[ju]],
                inv_w_nn: 1.0 / w_nn,
                inv_w_tt: 1.0 / w_tt,
                mu: materials.friction(ma, mb),
                r_c: if first_of_pair {
                    cohesion.of(pair)
                } else {
                    0.0
                },
                mu_r_eff,
                r_eff,
                inv_w_rr,
                impulse,
                key,
            };
            // the gap at the start of the step, g^n = g_m - (1 - theta) dt u_n^n: its overlap is
            // left to `push_out`
            let g_start = gap - lead * contact.relative_velocity(start).dot(n);
            contact.bias = (gap - g_start.min(0.0)) / dt;
            Some(contact)
        })
}

/// `q^{n+1} = q^n + dt ((1 - theta) v^n + theta v^{n+1} + w)` for every body, with `w` the
/// push-out pseudo-velocity, on the bodies' arrays.
fn advance(
    bodies: &mut SolverBodies,
    start: &[BodyVelocity],
    push: Option<&[BodyVelocity]>,
    dt: f64,
    theta: f64,
) {
    for k in 0..bodies.len() {
        let (b0, b1) = (start[k], bodies.vel[k]);
        let v = (1.0 - theta) * b0.v + theta * b1.v + push.map_or(Vector::ZERO, |w| w[k].v);
        let w = (1.0 - theta) * b0.w + theta * b1.w;
        bodies.x[k] += dt * v;
        bodies.q[k] = rotate(bodies.q[k], w, dt);
    }
}
