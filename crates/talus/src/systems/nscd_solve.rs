//! `nscd_solve`: the contact dynamics' Moreau–Jean step (`solver::step`, `model.md` sections
//! 2–4) on the bodies `gather` copied, written back to the world.

use crate::components::{AngularVelocity, Orientation, Position, Velocity};
use crate::resources::Resources;
use crate::schedule::{Access, Data};
use crate::solver::{SolverBodies, StepInput, step};
use hecs::World;

/// What [`nscd_solve`] reads and writes: the step solved and integrated on the bodies, written back to the grains and walls.
pub const NSCD_SOLVE: Access = Access {
    reads: &[Data::Bodies, Data::Candidates, Data::Bridges],
    writes: &[Data::Bodies, Data::Grains, Data::Contacts],
};

/// Solves the contact problem of the step, integrates the bodies and writes them back.
pub fn nscd_solve(world: &mut World, res: &mut Resources) {
    let input = StepInput {
        dt: res.params.dt,
        gravity: res.params.gravity,
        solver: &res.params.solver,
        materials: &res.materials,
        candidates: &res.candidates,
        cohesion: &res.cohesion,
    };
    let report = step(
        &input,
        &mut res.bodies,
        &mut res.contacts,
        &mut res.warm_start,
    );
    res.unconverged_steps += u64::from(!report.converged);
    res.stats.solve = report;
    write_back(world, &res.bodies);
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
