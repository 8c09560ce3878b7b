//! `nscd_solve`: one Moreau–Jean step of the contact dynamics (`model.md` sections 2–4).
//!
//! With `theta` in [0.5, 1], contact geometry is taken at the predicted configuration
//! `q_m = q^n + (1 - theta) dt v^n` and Signorini is imposed on `g_m + dt u_n^{n+1} >= 0`, so
//! that the end-of-step gap `g_m + theta dt u_n^{n+1}` stays non-negative (the scheme of
//! LMGC90; with `theta = 1` it is the plain `g^n + dt u_n^{n+1} >= 0`). Then
//! `q^{n+1} = q^n + dt ((1 - theta) v^n + theta v^{n+1})`.

use crate::components::{AngularVelocity, Orientation, Position, Velocity};
use crate::materials::MaterialTable;
use crate::math::{Vector, pose, rotate};
use crate::params::Params;
use crate::resources::{Resources, StepStats};
use crate::solver::{BodyVelocity, Contact, Impulse, SolverBodies, WarmStart, pair_key, solve};
use hecs::World;
use rustc_hash::FxHashMap;

/// Solves the contact problem of the step, integrates the bodies and writes them back.
pub fn nscd_solve(world: &mut World, res: &mut Resources) {
    let Resources {
        params,
        materials,
        bodies,
        candidates,
        contacts,
        warm_start,
        cohesion,
        stats,
        unconverged_steps,
        ..
    } = res;
    let (dt, theta) = (params.dt, params.solver.theta);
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
    contacts.extend(prepare(
        bodies, &x_mid, candidates, params, materials, warm_start, cohesion,
    ));
    let report = solve(bodies, contacts, params.solver.tol, params.solver.max_iter);

    warm_start.clear();
    let mut max_overlap = 0.0f64;
    let mut active = 0;
    for c in contacts.iter() {
        if c.impulse != Impulse::default() {
            warm_start.insert(c.key, c.impulse);
        }
        active += usize::from(c.impulse.r_n > 0.0);
        let end_gap = c.gap + theta * dt * c.relative_velocity(&bodies.vel).dot(c.n);
        max_overlap = max_overlap.max(-end_gap);
    }
    *unconverged_steps += u64::from(!report.converged);
    *stats = StepStats {
        iterations: report.iterations,
        residual: report.residual,
        converged: report.converged,
        contacts: contacts.len(),
        active_contacts: active,
        max_overlap,
        ..*stats
    };
    integrate(world, bodies, &start, dt, theta);
}

/// The contacts of the candidate pairs at the predicted configuration `x_mid`, warm started
/// from the previous step's impulses, with the cohesive impulse of their bridge (0 if none).
fn prepare<'a>(
    bodies: &'a SolverBodies,
    x_mid: &'a [Vector],
    candidates: &'a [[u32; 2]],
    params: &Params,
    materials: &'a MaterialTable,
    warm_start: &'a WarmStart,
    cohesion: &'a FxHashMap<u64, f64>,
) -> impl Iterator<Item = Contact> + 'a {
    let (dt, lead) = (params.dt, (1.0 - params.solver.theta) * params.dt);
    let push_limit = params.solver.max_push_speed * dt;
    let wall_poses: Vec<_> = (bodies.grains..bodies.len())
        .map(|k| pose(x_mid[k], rotate(bodies.q[k], bodies.vel[k].w, lead)))
        .collect();
    candidates.iter().filter_map(move |&[i, j]| {
        let (iu, ju) = (i as usize, j as usize);
        let r_j = bodies.radius[ju];
        let (n, gap, a_i) = if iu < bodies.grains {
            let x_ij = x_mid[ju] - x_mid[iu];
            let d = x_ij.length();
            let r_i = bodies.radius[iu];
            (x_ij / d, d - r_i - r_j, r_i * x_ij / d)
        } else {
            let k = iu - bodies.grains;
            let wc = bodies.walls[k].0.contact(&wall_poses[k], x_mid[ju], r_j)?;
            (wc.normal, wc.gap, wc.point - x_mid[iu])
        };
        let a_j = -r_j * n;
        let (im, ij) = (&bodies.inv_mass, &bodies.inv_inertia);
        let w_nn = im[iu] + im[ju];
        let w_tt = w_nn + a_i.length_squared() * ij[iu] + a_j.length_squared() * ij[ju];
        let key = pair_key(bodies.id[iu], bodies.id[ju]);
        let impulse = warm_start
            .get(&key)
            .map_or(Impulse::default(), |w| Impulse {
                r_n: w.r_n,
                r_t: w.r_t - w.r_t.dot(n) * n,
            });
        Some(Contact {
            i,
            j,
            n,
            a_i,
            a_j,
            gap,
            bias: gap.max(-push_limit) / dt,
            inv_w_nn: 1.0 / w_nn,
            inv_w_tt: 1.0 / w_tt,
            mu: materials.friction(bodies.material[iu], bodies.material[ju]),
            r_c: cohesion.get(&key).copied().unwrap_or(0.0),
            impulse,
            key,
        })
    })
}

/// `q^{n+1} = q^n + dt ((1 - theta) v^n + theta v^{n+1})` for every body, written back to
/// the world with the end-of-step velocities.
fn integrate(
    world: &mut World,
    bodies: &SolverBodies,
    start: &[BodyVelocity],
    dt: f64,
    theta: f64,
) {
    for (k, &entity) in bodies.entity.iter().enumerate() {
        let (b0, b1) = (start[k], bodies.vel[k]);
        let v = (1.0 - theta) * b0.v + theta * b1.v;
        let w = (1.0 - theta) * b0.w + theta * b1.w;
        let (x, q, vel, ang) = world
            .query_one_mut::<(
                &mut Position,
                &mut Orientation,
                &mut Velocity,
                &mut AngularVelocity,
            )>(entity)
            .expect("bodies are gathered from the world this step");
        x.0 = bodies.x[k] + dt * v;
        q.0 = rotate(bodies.q[k], w, dt);
        vel.0 = b1.v;
        ang.0 = b1.w;
    }
}
