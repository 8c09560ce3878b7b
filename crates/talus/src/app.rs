//! The application: a hecs world, the resources, and a schedule of named systems
//! (`schedule.rs`).

use crate::components::{
    AngularVelocity, BodyId, Grain, GrainBundle, Orientation, Origin, Position, RotationLocked,
    Velocity, Wall, WallBundle, Wet,
};
use crate::geometry::WallShape;
use crate::materials::MaterialId;
use crate::math::{ANG_ZERO, IDENTITY, Rotation, Vector};
use crate::params::SettleParams;
use crate::resources::Resources;
use crate::schedule::Schedule;
use hecs::{Entity, World};
use std::ops::ControlFlow;

/// Where a new grain goes and how it moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainSpec {
    /// Centre (m).
    pub position: Vector,
    /// Radius (m).
    pub radius: f64,
    /// Material.
    pub material: MaterialId,
    /// Initial velocity (m/s).
    pub velocity: Vector,
}

/// How a deposit settled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settled {
    /// Simulated time it took (s).
    pub time: f64,
    /// Steps it took.
    pub steps: u64,
    /// Root-mean-square speed of the grains at the end (m/s).
    pub speed: f64,
}

/// A deposit that was still moving at `settle.max_time`.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "the deposit did not settle: its grains still move at {speed:.3e} m/s (root mean square) after {time} s, above settle.speed = {threshold:e} m/s; give it a longer settle.max_time or a larger settle.speed"
)]
pub struct SettleError {
    /// Simulated time (s).
    pub time: f64,
    /// Root-mean-square speed of the grains (m/s).
    pub speed: f64,
    /// The speed it had to fall below (m/s).
    pub threshold: f64,
}

/// A simulation: the world of entities, the shared resources and the schedule.
pub struct App {
    /// Grains, walls and bridges.
    pub world: World,
    /// Parameters and the systems' shared state.
    pub resources: Resources,
    /// The systems, in the order each step runs them.
    pub schedule: Schedule,
}

impl App {
    /// An empty simulation with `params`, `materials` and the standard schedule.
    pub fn new(params: crate::Params, materials: crate::MaterialTable) -> Self {
        App {
            world: World::new(),
            resources: Resources {
                params,
                materials,
                ..Resources::default()
            },
            schedule: Schedule::standard(),
        }
    }

    fn next_id(&mut self) -> BodyId {
        let id = BodyId(self.resources.next_id);
        self.resources.next_id += 1;
        id
    }

    /// Spawns a grain; its mass and inertia follow from its radius, its material's density and
    /// the mass model.
    pub fn spawn_grain(&mut self, spec: GrainSpec) -> Entity {
        let density = self.resources.materials.density(spec.material);
        let (mass, inertia) = self
            .resources
            .params
            .mass_model
            .mass_inertia(spec.radius, density);
        let id = self.next_id();
        self.world.spawn(GrainBundle {
            id,
            grain: Grain {
                radius: spec.radius,
                mass,
                inertia,
                material: spec.material,
            },
            position: Position(spec.position),
            origin: Origin(spec.position),
            orientation: Orientation(IDENTITY),
            velocity: Velocity(spec.velocity),
            angular_velocity: AngularVelocity(ANG_ZERO),
        })
    }

    /// Spawns a grain that cannot rotate.
    pub fn spawn_locked_grain(&mut self, spec: GrainSpec) -> Entity {
        let e = self.spawn_grain(spec);
        self.world
            .insert_one(e, RotationLocked)
            .expect("the grain was just spawned");
        e
    }

    /// Spawns a wet grain: it forms capillary bridges with the wet grains it touches.
    pub fn spawn_wet_grain(&mut self, spec: GrainSpec) -> Entity {
        let e = self.spawn_grain(spec);
        self.make_wet(e);
        e
    }

    /// Makes the grain `entity` wet (bridges form from its next touch on).
    ///
    /// # Panics
    /// If `entity` does not exist.
    pub fn make_wet(&mut self, entity: Entity) {
        self.world
            .insert_one(entity, Wet)
            .expect("make_wet needs a live grain");
    }

    /// Makes every grain wet.
    pub fn make_all_wet(&mut self) {
        let grains: Vec<Entity> = self
            .world
            .query::<(Entity, &Grain)>()
            .iter()
            .map(|(e, _)| e)
            .collect();
        for e in grains {
            self.make_wet(e);
        }
    }

    /// Spawns a fixed wall of `shape` at `position` with orientation `rotation`.
    pub fn spawn_wall(
        &mut self,
        shape: WallShape,
        material: MaterialId,
        position: Vector,
        rotation: Rotation,
    ) -> Entity {
        let id = self.next_id();
        self.world.spawn(WallBundle {
            id,
            wall: Wall { shape, material },
            position: Position(position),
            orientation: Orientation(rotation),
            velocity: Velocity(Vector::ZERO),
            angular_velocity: AngularVelocity(ANG_ZERO),
        })
    }

    /// Runs one time step: every system in order, each timed, with the structural changes
    /// they requested applied after each; then the clock counts the step.
    pub fn step(&mut self) {
        let App {
            world,
            resources,
            schedule,
        } = self;
        schedule.run(world, resources, |name, world, resources, elapsed| {
            resources.commands.run_on(world);
            resources.profile.record(name, elapsed);
        });
        resources.clock.step += 1;
        resources.clock.time = resources.clock.step as f64 * resources.params.dt;
    }

    /// Lets the grains settle under gravity with every wall fixed until their root-mean-square
    /// speed is below `settle.speed`, and no sooner than a grain takes to fall one largest
    /// diameter (a deposit starts at rest: it must have had time to move); then starts the
    /// experiment: the clock goes back to 0, every grain's [`Origin`] is where it rests, and
    /// the step statistics start afresh. `progress` gets the settling time every step.
    pub fn settle(
        &mut self,
        settle: &SettleParams,
        mut progress: impl FnMut(&App),
    ) -> Result<Settled, SettleError> {
        let settled = self.settle_or_stop(settle, |app| {
            progress(app);
            ControlFlow::Continue(())
        })?;
        Ok(settled.continue_value().expect("never stopped"))
    }

    /// [`App::settle`], stopped after the step where `progress` breaks: the deposit is left
    /// as it is, still settling, and [`App::settle_or_stop`] goes on with it (as from a
    /// checkpoint taken then).
    pub fn settle_or_stop(
        &mut self,
        settle: &SettleParams,
        mut progress: impl FnMut(&App) -> ControlFlow<()>,
    ) -> Result<ControlFlow<(), Settled>, SettleError> {
        let (mass, r_max) = self
            .world
            .query::<&Grain>()
            .iter()
            .fold((0.0, 0.0f64), |(m, r), g| (m + g.mass, r.max(g.radius)));
        let g = self.resources.params.gravity.length();
        let at_least = if g > 0.0 {
            (4.0 * r_max / g).sqrt()
        } else {
            0.0
        };
        self.resources.settling = true;
        let rms_speed = |app: &App| (2.0 * app.resources.stats.kinetic_energy / mass).sqrt();
        loop {
            self.step();
            if progress(self).is_break() {
                return Ok(ControlFlow::Break(()));
            }
            let time = self.resources.clock.time;
            if time >= at_least && (mass == 0.0 || rms_speed(self) < settle.speed) {
                break;
            }
            if time >= settle.max_time {
                self.resources.settling = false;
                return Err(SettleError {
                    time: self.resources.clock.time_to_print(),
                    speed: rms_speed(self),
                    threshold: settle.speed,
                });
            }
        }
        let settled = Settled {
            time: self.resources.clock.time,
            steps: self.resources.clock.step,
            speed: rms_speed(self),
        };
        for (x, origin) in self.world.query_mut::<(&Position, &mut Origin)>() {
            origin.0 = x.0;
        }
        let res = &mut self.resources;
        res.settling = false;
        res.clock = Default::default();
        res.unconverged_steps = 0;
        res.profile = Default::default();
        Ok(ControlFlow::Continue(settled))
    }

    /// Runs steps until the simulated time reaches `time` (s).
    pub fn run_until(&mut self, time: f64) {
        while self.resources.clock.time < time - 0.5 * self.resources.params.dt {
            self.step();
        }
    }

    /// Number of grains.
    pub fn grain_count(&self) -> usize {
        self.world.query::<&Grain>().iter().count()
    }
}
