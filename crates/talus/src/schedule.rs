//! The schedule: an ordered list of named systems, each with what it reads and writes of the
//! step's data ([`Access`]), so that an order in which a system would read a stale copy is
//! refused when it is made rather than found in the results.

use crate::resources::Resources;
use crate::systems;
use hecs::World;

/// A system: a plain function of the world and the resources, run once a step.
pub type SystemFn = Box<dyn FnMut(&mut World, &mut Resources) + Send>;

/// The data that the systems of a step pass on to each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Data {
    /// The clock (`Resources::clock`, advanced by [`crate::App::step`] after the last system,
    /// so that a system sees the time at the start of the step) and whether the deposit is
    /// settling (`Resources::settling`, set by [`crate::App::settle`]).
    Clock,
    /// The walls in the world: their poses and velocities.
    Walls,
    /// The grains in the world: which there are, their positions and velocities.
    Grains,
    /// The solver's dense copy of the grains and walls (`Resources::bodies`).
    Bodies,
    /// The broad phase's candidate contacts (`Resources::candidates`).
    Candidates,
    /// The capillary bridges in the world and their cohesive impulses of the step
    /// (`Resources::cohesion`).
    Bridges,
    /// The last solve's contacts, their impulses and the warm start (`Resources::contacts`,
    /// `warm_start`, `stats`).
    Contacts,
    /// The measured observables (`Resources::observables`).
    Observables,
}

impl Data {
    /// The data this one is a copy of: a system that changes them after the copy is made,
    /// without changing the copy too, leaves the systems that read it a stale copy.
    fn copy_of(self) -> &'static [Data] {
        match self {
            Data::Bodies => &[Data::Grains, Data::Walls],
            Data::Candidates => &[Data::Bodies],
            _ => &[],
        }
    }

    /// How an error names it.
    fn name(self) -> &'static str {
        match self {
            Data::Clock => "the clock",
            Data::Walls => "the walls",
            Data::Grains => "the grains",
            Data::Bodies => "the solver's bodies",
            Data::Candidates => "the candidate contacts",
            Data::Bridges => "the bridges",
            Data::Contacts => "the contacts",
            Data::Observables => "the observables",
        }
    }
}

/// What a system reads and writes of the step's [`Data`]. A datum no system before it writes
/// in the step is read as the previous step left it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Access {
    /// What it reads.
    pub reads: &'static [Data],
    /// What it writes (reading it too, or not).
    pub writes: &'static [Data],
}

impl Access {
    /// A system that reads and writes nothing of the step's data (a probe, a logger).
    pub const NONE: Access = Access {
        reads: &[],
        writes: &[],
    };

    fn writes(&self, data: Data) -> bool {
        self.writes.contains(&data)
    }
}

/// One system of the schedule.
struct System {
    name: String,
    access: Access,
    run: SystemFn,
}

/// An ordered list of named systems: the step reads like the pipeline.
#[derive(Default)]
pub struct Schedule {
    systems: Vec<System>,
}

/// An error editing the schedule.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum ScheduleError {
    /// No system has this name.
    #[error("no system named `{0}` in the schedule")]
    Unknown(String),
    /// A system already has this name.
    #[error("a system named `{0}` is already in the schedule")]
    Duplicate(String),
    /// A system changes what a copy read later in the step was made from.
    #[error(
        "`{writer}` changes {source_data} after `{copier}` copied them into {copy}, which `{reader}` reads later in the step: it would read a stale copy; insert `{writer}` before `{copier}`"
    )]
    Stale {
        /// The system that changes the source.
        writer: String,
        /// The source it changes.
        source_data: &'static str,
        /// The system that made the copy.
        copier: String,
        /// The copy.
        copy: &'static str,
        /// The system that reads the copy.
        reader: String,
    },
}

impl Schedule {
    /// The standard NSCD step:
    /// `wall_lift -> lost_grains -> gather -> broad_phase -> capillary -> nscd_solve -> measure`.
    pub fn standard() -> Self {
        let mut s = Schedule::default();
        for (name, access, system) in systems::STANDARD {
            s.push(name, access, system)
                .expect("the standard schedule is in order");
        }
        s
    }

    /// The names of the systems, in the order they run.
    pub fn names(&self) -> Vec<&str> {
        self.systems.iter().map(|s| s.name.as_str()).collect()
    }

    /// Appends a system at the end.
    pub fn push(
        &mut self,
        name: &str,
        access: Access,
        system: impl FnMut(&mut World, &mut Resources) + Send + 'static,
    ) -> Result<(), ScheduleError> {
        self.insert(self.systems.len(), name, access, system)
    }

    fn position(&self, name: &str) -> Result<usize, ScheduleError> {
        self.systems
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| ScheduleError::Unknown(name.to_owned()))
    }

    fn insert(
        &mut self,
        at: usize,
        name: &str,
        access: Access,
        system: impl FnMut(&mut World, &mut Resources) + Send + 'static,
    ) -> Result<(), ScheduleError> {
        if self.position(name).is_ok() {
            return Err(ScheduleError::Duplicate(name.to_owned()));
        }
        let system = System {
            name: name.to_owned(),
            access,
            run: Box::new(system),
        };
        self.systems.insert(at, system);
        self.check().inspect_err(|_| drop(self.systems.remove(at)))
    }

    /// Inserts a system just before the one called `anchor`.
    pub fn insert_before(
        &mut self,
        anchor: &str,
        name: &str,
        access: Access,
        system: impl FnMut(&mut World, &mut Resources) + Send + 'static,
    ) -> Result<(), ScheduleError> {
        let at = self.position(anchor)?;
        self.insert(at, name, access, system)
    }

    /// Inserts a system just after the one called `anchor`.
    pub fn insert_after(
        &mut self,
        anchor: &str,
        name: &str,
        access: Access,
        system: impl FnMut(&mut World, &mut Resources) + Send + 'static,
    ) -> Result<(), ScheduleError> {
        let at = self.position(anchor)? + 1;
        self.insert(at, name, access, system)
    }

    /// Replaces the system called `name`, keeping its place and name.
    pub fn replace(
        &mut self,
        name: &str,
        access: Access,
        system: impl FnMut(&mut World, &mut Resources) + Send + 'static,
    ) -> Result<(), ScheduleError> {
        let at = self.position(name)?;
        let old = std::mem::replace(&mut self.systems[at].access, access);
        self.check()
            .inspect_err(|_| self.systems[at].access = old)?;
        self.systems[at].run = Box::new(system);
        Ok(())
    }

    /// Removes the system called `name`.
    pub fn remove(&mut self, name: &str) -> Result<(), ScheduleError> {
        let at = self.position(name)?;
        drop(self.systems.remove(at));
        Ok(())
    }

    /// Runs every system in order, `each` after each with its name and the time it took.
    pub(crate) fn run(
        &mut self,
        world: &mut World,
        resources: &mut Resources,
        mut each: impl FnMut(&str, &mut World, &mut Resources, std::time::Duration),
    ) {
        for system in &mut self.systems {
            let start = std::time::Instant::now();
            (system.run)(world, resources);
            each(&system.name, world, resources, start.elapsed());
        }
    }

    /// Refuses an order in which a system reads a copy whose source a system between the
    /// copy's maker and it changes.
    fn check(&self) -> Result<(), ScheduleError> {
        for (r, reader) in self.systems.iter().enumerate() {
            for &copy in reader.access.reads {
                let Some(made) = (0..r).rev().find(|&k| self.systems[k].access.writes(copy)) else {
                    continue;
                };
                for writer in &self.systems[made + 1..r] {
                    let stale = copy.copy_of().iter().find(|&&source| {
                        writer.access.writes(source) && !writer.access.writes(copy)
                    });
                    if let Some(&source) = stale {
                        return Err(ScheduleError::Stale {
                            writer: writer.name.clone(),
                            source_data: source.name(),
                            copier: self.systems[made].name.clone(),
                            copy: copy.name(),
                            reader: reader.name.clone(),
                        });
                    }
                }
            }
        }
        Ok(())
    }
}
