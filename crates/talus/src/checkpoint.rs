//! Checkpoints: the whole state of a run in a compact binary file, so that a run resumed
//! from one ends bit-identical to a run never interrupted. Walls keep their shapes from the
//! scenario; everything that changes during a run is here, down to the warm-start impulses.

use crate::app::App;
use crate::components::Motion;
use crate::components::{
    AngularVelocity, BodyId, Bridge, Fixed, Grain, GrainBundle, GrainQuery, Orientation, Origin,
    Position, RotationLocked, Velocity, Wall, WallQuery, Wet,
};
use crate::math::{AngVector, DIM, Rotation, Vector};
use crate::measure::Observables;
use crate::resources::Clock;
use crate::solver::{ContactKey, Impulse};
use hecs::Entity;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The layout of the checkpoint file, raised at each change of it (the checkpoints before the
/// first numbered layout start with the dimension, 2 or 3).
const FORMAT: u32 = 100;

/// A grain as it moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct GrainState {
    id: u32,
    grain: (f64, f64, f64, crate::MaterialId),
    position: Vector,
    origin: Vector,
    orientation: Rotation,
    velocity: Vector,
    angular_velocity: AngVector,
    wet: bool,
    locked: bool,
    fixed: bool,
    /// A kinematic grain's prescribed motion.
    motion: Option<Motion>,
}

/// A wall's motion (its shape and lift come from the scenario).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct WallState {
    id: u32,
    position: Vector,
    orientation: Rotation,
    velocity: Vector,
    angular_velocity: AngVector,
}

/// A capillary bridge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct BridgeState {
    ids: [u32; 2],
    volume: f64,
    d_rupture: f64,
    formed_at: f64,
}

/// How the deposit settled.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SettleSummary {
    /// Simulated time (s).
    pub time_s: f64,
    /// Steps.
    pub steps: u64,
    /// Root-mean-square speed of the grains at the end (m/s).
    pub rms_speed_m_s: f64,
    /// Wall-clock time (s).
    pub wall_s: f64,
}

/// What a run adds up as it goes, kept so that a resumed run reports the same summary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunTotals {
    /// Grains at t = 0.
    pub grains: usize,
    /// Smallest radius at t = 0 (m).
    pub r_min: f64,
    /// How the deposit settled.
    pub settle: Option<SettleSummary>,
    /// NLGS sweeps over all steps.
    pub iterations: u64,
    /// Largest overlap so far (m), up to the last output interval.
    pub worst_overlap: f64,
    /// Largest overlap since the last output interval (m).
    pub interval_overlap: f64,
    /// Wall-clock time so far (s).
    pub wall_s: f64,
}

/// The state of a run at the end of a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// [`FORMAT`], first, so that a checkpoint of another layout is told apart.
    format: u32,
    dim: usize,
    time: f64,
    step: u64,
    /// Whether the deposit was still settling.
    settling: bool,
    next_id: u32,
    grains_lost: u64,
    unconverged_steps: u64,
    kinetic_energy: f64,
    grains: Vec<GrainState>,
    walls: Vec<WallState>,
    bridges: Vec<BridgeState>,
    warm_start: Vec<(ContactKey, Impulse)>,
    observables: Observables,
    /// The run's running totals.
    pub totals: RunTotals,
}

/// Why a checkpoint could not be read or used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// The file is not a checkpoint of this build.
    #[error("{}: not a talus {DIM}D checkpoint ({reason})", path.display())]
    Format {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl Checkpoint {
    /// The state of `app` now, with the run's totals.
    pub fn capture(app: &App, totals: RunTotals) -> Checkpoint {
        let world = &app.world;
        let res = &app.resources;
        let mut grains: Vec<GrainState> = world
            .query::<GrainQuery>()
            .iter()
            .map(|g| GrainState {
                id: g.id.0,
                grain: (
                    g.grain.radius,
                    g.grain.mass,
                    g.grain.inertia,
                    g.grain.material,
                ),
                position: g.position.0,
                origin: g.origin.0,
                orientation: g.orientation.0,
                velocity: g.velocity.0,
                angular_velocity: g.angular_velocity.0,
                wet: g.wet.is_some(),
                locked: g.locked.is_some(),
                fixed: g.fixed.is_some(),
                motion: g.motion.cloned(),
            })
            .collect();
        grains.sort_by_key(|g| g.id);
        let mut walls: Vec<WallState> = world
            .query::<WallQuery>()
            .iter()
            .map(|w| WallState {
                id: w.id.0,
                position: w.position.0,
                orientation: w.orientation.0,
                velocity: w.velocity.0,
                angular_velocity: w.angular_velocity.0,
            })
            .collect();
        walls.sort_by_key(|w| w.id);
        let mut bridges: Vec<BridgeState> = world
            .query::<&Bridge>()
            .iter()
            .map(|b| BridgeState {
                ids: b.ids.map(|id| id.0),
                volume: b.volume,
                d_rupture: b.d_rupture,
                formed_at: b.formed_at,
            })
            .collect();
        bridges.sort_by_key(|b| b.ids);
        let mut warm_start: Vec<(ContactKey, Impulse)> =
            res.warm_start.iter().map(|(&k, &r)| (k, r)).collect();
        warm_start.sort_by_key(|w| w.0);
        Checkpoint {
            format: FORMAT,
            dim: DIM,
            time: res.clock.time,
            step: res.clock.step,
            settling: res.settling,
            next_id: res.next_id,
            grains_lost: res.grains_lost,
            unconverged_steps: res.unconverged_steps,
            kinetic_energy: res.stats.kinetic_energy,
            grains,
            walls,
            bridges,
            warm_start,
            observables: res.observables.clone(),
            totals,
        }
    }

    /// Simulated time (s): the settling time while [`Checkpoint::settling`].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether the deposit was still settling.
    pub fn settling(&self) -> bool {
        self.settling
    }

    /// Puts this state into `app`, freshly built from the same scenario: its grains and
    /// bridges are replaced, its walls moved (and removed where they were lifted away).
    pub fn restore(&self, app: &mut App) {
        let world = &mut app.world;
        let stale: Vec<Entity> = world
            .query::<(Entity, hecs::Or<&Grain, &Bridge>)>()
            .iter()
            .map(|(e, _)| e)
            .collect();
        let walls: Vec<(Entity, u32)> = world
            .query::<(Entity, &BodyId, &Wall)>()
            .iter()
            .map(|(e, id, _)| (e, id.0))
            .collect();
        for e in stale {
            world.despawn(e).expect("listed just now");
        }
        for (entity, id) in walls {
            match self.walls.iter().find(|w| w.id == id) {
                Some(w) => {
                    let (x, q, v, a) = world
                        .query_one_mut::<(
                            &mut Position,
                            &mut Orientation,
                            &mut Velocity,
                            &mut AngularVelocity,
                        )>(entity)
                        .expect("a wall has a pose and velocities");
                    (x.0, q.0, v.0, a.0) =
                        (w.position, w.orientation, w.velocity, w.angular_velocity);
                }
                None => world.despawn(entity).expect("listed just now"),
            }
        }
        let mut entities = rustc_hash::FxHashMap::default();
        for g in &self.grains {
            let (radius, mass, inertia, material) = g.grain;
            let e = world.spawn(GrainBundle {
                id: BodyId(g.id),
                grain: Grain {
                    radius,
                    mass,
                    inertia,
                    material,
                },
                position: Position(g.position),
                origin: Origin(g.origin),
                orientation: Orientation(g.orientation),
                velocity: Velocity(g.velocity),
                angular_velocity: AngularVelocity(g.angular_velocity),
            });
            if g.wet {
                world.insert_one(e, Wet).expect("just spawned");
            }
            if g.locked {
                world.insert_one(e, RotationLocked).expect("just spawned");
            }
            if g.fixed {
                world.insert_one(e, Fixed).expect("just spawned");
            }
            if let Some(motion) = &g.motion {
                world.insert_one(e, motion.clone()).expect("just spawned");
            }
            entities.insert(g.id, e);
        }
        let wall_entities: Vec<(u32, Entity)> = world
            .query::<(Entity, &BodyId, &Wall)>()
            .iter()
            .map(|(e, id, _)| (id.0, e))
            .collect();
        entities.extend(wall_entities);
        for b in &self.bridges {
            world.spawn((Bridge {
                a: entities[&b.ids[0]],
                b: entities[&b.ids[1]],
                ids: b.ids.map(BodyId),
                volume: b.volume,
                d_rupture: b.d_rupture,
                formed_at: b.formed_at,
            },));
        }
        let res = &mut app.resources;
        res.clock = Clock {
            time: self.time,
            step: self.step,
        };
        res.settling = self.settling;
        res.next_id = self.next_id;
        res.grains_lost = self.grains_lost;
        res.unconverged_steps = self.unconverged_steps;
        res.stats.kinetic_energy = self.kinetic_energy;
        res.warm_start = self.warm_start.iter().copied().collect();
        res.observables = self.observables.clone();
    }

    /// Writes the checkpoint to `path` through a temporary file and a rename.
    pub fn write(&self, path: &Path) -> Result<(), CheckpointError> {
        let bytes = postcard::to_stdvec(self).expect("a checkpoint is plain data");
        crate::files::write_atomic(path, &bytes).map_err(|cause| CheckpointError::Io {
            path: path.to_owned(),
            cause,
        })
    }

    /// Reads the checkpoint at `path`.
    pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|cause| CheckpointError::Io {
            path: path.to_owned(),
            cause,
        })?;
        let format = |reason: String| CheckpointError::Format {
            path: path.to_owned(),
            reason,
        };
        let (written, _) =
            postcard::take_from_bytes::<u32>(&bytes).map_err(|e| format(e.to_string()))?;
        if written != FORMAT {
            return Err(format(format!(
                "layout {written}, this build reads layout {FORMAT}: written by another talus"
            )));
        }
        let checkpoint: Checkpoint =
            postcard::from_bytes(&bytes).map_err(|e| format(e.to_string()))?;
        if checkpoint.dim != DIM {
            return Err(format(format!("it is {}D", checkpoint.dim)));
        }
        Ok(checkpoint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_of_another_layout_is_refused_by_its_layout() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint.bin");
        // a checkpoint before the numbered layouts starts with its dimension
        std::fs::write(&path, postcard::to_stdvec(&(DIM, 0.5f64)).unwrap()).unwrap();
        let message = Checkpoint::read(&path).unwrap_err().to_string();
        assert!(
            message.contains(&format!("layout {DIM}, this build reads layout {FORMAT}")),
            "{message}"
        );
    }
}
