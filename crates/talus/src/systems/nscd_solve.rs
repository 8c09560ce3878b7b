//! `nscd_solve`: one Moreau–Jean step of the contact dynamics (`model.md` sections 2–4).
//!
//! With `theta` in [0.5, 1], contact geometry is taken at the predicted configuration
//! `q_m = q^n + (1 - theta) dt v^n` and Signorini is imposed on `g_m + dt u_n^{n+1} >= 0`, so
//! that the end-of-step gap `g_m + theta dt u_n^{n+1}` stays non-negative (the scheme of
//! LMGC90; with `theta = 1` it is the plain `g^n + dt u_n^{n+1} >= 0`). Then
//! `q^{n+1} = q^n + dt ((1 - theta) v^n + theta v^{n+1} + w)`, where `w` is the split-impulse
//! pseudo-velocity that removes residual overlap at most `max_push_speed`: the overlap a
//! contact starts the step with is left out of the velocity problem (`g_m - min(g^n, 0)` in
//! place of `g_m`) and pushed out by a position correction, so that the push-out leaves no
//! kinetic energy behind.

use crate::components::{AngularVelocity, Orientation, Position, Velocity};
use crate::materials::MaterialTable;
use crate::math::{ANG_ZERO, Vector, pose, rolling_part, rotate};
use crate::params::Params;
use crate::resources::{Resources, StepStats};
use crate::solver::{BodyVelocity, Contact, Impulse, SolverBodies, WarmStart, pair_key, solve};
use hecs::World;
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// Solves the contact problem of the step, integrates the bodies and writes them back. A step
/// in which a body would travel more than `solver.max_step_travel` smallest radii is done as
/// that many sub-steps, each with its own contact geometry, so that the linearised gaps stay
/// close to the true ones.
pub fn nscd_solve(world: &mut World, res: &mut Resources) {
    let r_min = res.bodies.radius[..res.bodies.grains]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let sub_steps = sub_steps(&res.bodies, &res.params, r_min);
    let h = res.params.dt / sub_steps as f64;
    let mut step = StepStats {
        iterations: 0,
        updates: 0,
        converged: true,
        max_overlap: 0.0,
        sub_steps,
        ..res.stats
    };
    for _ in 0..sub_steps {
        let sub = sub_step(res, h, 1.0 / sub_steps as f64, r_min);
        step = StepStats {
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
    res.unconverged_steps += u64::from(!step.converged);
    res.stats = step;
    write_back(world, &res.bodies);
}

/// How many sub-steps the step takes: enough that no body travels more than
/// `solver.max_step_travel` smallest grain radii (`r_min`) in one.
fn sub_steps(bodies: &SolverBodies, params: &Params, r_min: f64) -> u32 {
    let travel = bodies.max_speed() * params.dt / (params.solver.max_step_travel * r_min);
    if travel > 1.0 {
        travel.ceil().min(u32::MAX as f64) as u32
    } else {
        1
    }
}

/// One Moreau–Jean (sub-)step of `h` seconds on the bodies' arrays, with `cohesion_share` of
/// the step's cohesive impulses, among grains whose smallest radius is `r_min`; returns what it measured of itself (the counts and the
/// largest overlap, not the kinetic energy and bridges, which other systems measure).
fn sub_step(res: &mut Resources, h: f64, cohesion_share: f64, r_min: f64) -> StepStats {
    let Resources {
        params,
        materials,
        bodies,
        candidates,
        contacts,
        warm_start,
        cohesion,
        ..
    } = res;
    let (dt, theta) = (h, params.solver.theta);
    let start = bodies.vel.clone();
    let lead = (1.0 - theta) * dt;
    let x_mid: Vec<Vector> = bodies
        .x
        .iter()
        .zip(&start)
        .map(|(&x, b)| x + lead * b.v)
        .collect();

    for b in &mut bodies.vel[..bodies.grains] {
        b.v += dt * params.gravity;
    }
    contacts.clear();
    let cohesion = Cohesion {
        impulses: cohesion,
        share: cohesion_share,
    };
    contacts.par_extend(prepare(
        bodies, &start, &x_mid, candidates, params, dt, materials, warm_start, &cohesion,
    ));
    let tolerance = params.solver.tolerance(dt);
    let max_violation = params.solver.overlap_tol(r_min) / dt;
    let report = solve(
        bodies,
        contacts,
        tolerance,
        max_violation,
        params.solver.max_iter,
    );
    let push = push_out(bodies, contacts, params, dt);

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
    StepStats {
        iterations: report.iterations,
        updates: report.updates,
        residual: report.residual,
        converged: report.converged,
        contacts: contacts.len(),
        active_contacts: active,
        max_overlap,
        ..StepStats::default()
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

/// The split-impulse pseudo-velocities that remove the overlap left at the end of the step,
/// at most `max_push_speed`: a frictionless NLGS on the overlapping contacts with
/// `g_end + dt w_n >= 0`, solved on velocities that enter the positions only. `None` when
/// nothing overlaps.
fn push_out(
    bodies: &mut SolverBodies,
    contacts: &[Contact],
    params: &Params,
    dt: f64,
) -> Option<Vec<BodyVelocity>> {
    let theta = params.solver.theta;
    let limit = params.solver.max_push_speed * dt;
    let mut overlapping: Vec<Contact> = contacts
        .iter()
        .filter_map(|c| {
            let gap = end_gap(c, &bodies.vel, theta, dt);
            (gap < 0.0).then(|| Contact {
                bias: gap.max(-limit) / dt,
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
        params.solver.tolerance(dt),
        // its own bias is the overlap it removes, a part of it in this step
        f64::INFINITY,
        params.solver.max_iter,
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
    candidates: &'a [[u32; 2]],
    params: &Params,
    dt: f64,
    materials: &'a MaterialTable,
    warm_start: &'a WarmStart,
    cohesion: &'a Cohesion<'a>,
) -> impl ParallelIterator<Item = Contact> + 'a {
    let lead = (1.0 - params.solver.theta) * dt;
    let wall_poses: Vec<_> = (bodies.grains..bodies.len())
        .map(|k| pose(x_mid[k], rotate(bodies.q[k], bodies.vel[k].w, lead)))
        .collect();
    candidates.par_iter().filter_map(move |&[i, j]| {
        let (iu, ju) = (i as usize, j as usize);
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
            let wc = bodies.walls[k].0.contact(&wall_poses[k], x_mid[ju], r_j)?;
            (wc.normal, wc.gap, wc.point - x_mid[iu], r_j)
        };
        let a_j = -r_j * n;
        let (im, ij) = (&bodies.inv_mass, &bodies.inv_inertia);
        let w_nn = im[iu] + im[ju];
        let w_tt = w_nn + a_i.length_squared() * ij[iu] + a_j.length_squared() * ij[ju];
        let (ma, mb) = (bodies.material[iu], bodies.material[ju]);
        let w_rr = ij[iu] + ij[ju];
        // nothing to resist when neither body can turn
        let (mu_r_eff, inv_w_rr) = match materials.rolling_resistance(ma, mb) {
            mu_r if mu_r > 0.0 && w_rr > 0.0 => (mu_r * r_eff, 1.0 / w_rr),
            _ => (0.0, 0.0),
        };
        let key = pair_key(bodies.id[iu], bodies.id[ju]);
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
            r_c: cohesion.of(key),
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

/// Writes the bodies' positions, orientations and velocities back to the world.
fn write_back(world: &mut World, bodies: &SolverBodies) {
    for (k, &entity) in bodies.entity.iter().enumerate() {
        let (x, q, vel, ang) = world
            .query_one_mut::<(
                &mut Position,
                &mut Orientation,
                &mut Velocity,
                &mut AngularVelocity,
            )>(entity)
            .expect("bodies are gathered from the world this step");
        x.0 = bodies.x[k];
        q.0 = bodies.q[k];
        vel.0 = bodies.vel[k].v;
        ang.0 = bodies.vel[k].w;
    }
}
