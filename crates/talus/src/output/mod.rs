//! A scenario run to its end with its outputs, in its run folder: the run loop, and the
//! writers it calls behind one small trait, [`Output`], each in its own file: `series.csv`
//! ([`series`]), the checkpoint ([`checkpoint`]) and `summary.json` ([`summary`]), plus any a
//! caller adds (the command line's snapshots, VTK files and frames, through [`Snapshots`]).

pub mod checkpoint;
pub mod series;
pub mod summary;

use crate::app::App;
use crate::checkpoint::{Checkpoint, CheckpointError, RunTotals, SettleSummary};
use crate::components::Grain;
use crate::scenario::{Scenario, ScenarioError};
use crate::snapshot::{self, Snapshot};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

pub use checkpoint::CHECKPOINT;
pub use summary::{FinalState, Perf, RunEnd, Summary, state_hash};
pub use talus_snapshot::RunStatus;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario is wrong.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The checkpoint to resume from is missing or broken.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The deposit did not settle.
    #[error("{}: settle: {cause}", file.display())]
    Settle {
        /// The scenario file.
        file: PathBuf,
        /// What happened.
        cause: crate::SettleError,
    },
    /// The run folder to resume has no checkpoint.
    #[error(
        "{}: no {CHECKPOINT} to go on from: the run was stopped before its first output interval, or never started there; run it again",
        out.display()
    )]
    NoCheckpoint {
        /// The run folder.
        out: PathBuf,
    },
    /// A signal stopped the run; its checkpoint and summary are where it stopped.
    #[error(
        "{}: stopped by signal {signal} at t = {time} s{}; its checkpoint is there: go on with `talus run --resume {}`",
        out.display(),
        if *settling { " of the settling" } else { "" },
        out.display()
    )]
    Interrupted {
        /// The run folder.
        out: PathBuf,
        /// The signal's number (2: SIGINT, 15: SIGTERM).
        signal: usize,
        /// Whether the deposit was still settling.
        settling: bool,
        /// Simulated time (s): the settling time while it settled.
        time: f64,
    },
    /// An output could not be written.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
}

impl RunError {
    /// The signal that stopped the run, if one did.
    pub fn signal(&self) -> Option<usize> {
        match self {
            RunError::Interrupted { signal, .. } => Some(*signal),
            _ => None,
        }
    }
}

/// One output of a run, as its writers see it.
pub struct Moment<'a> {
    /// Which output this is: one of the settling (`status.settling`), the start, the end of an
    /// output interval, an extra time, the end.
    pub status: RunStatus,
    /// The simulation, at the end of the step of this output.
    pub app: &'a App,
    /// What the run has added up so far, its wall-clock time up to now.
    pub totals: RunTotals,
    /// The largest overlap (m) over the output interval this output ends (0 elsewhere).
    pub interval_overlap: f64,
}

/// A writer of a run's outputs. The run loop calls [`Output::on_output`] every output
/// interval of the settling, at the start of the experiment, at the end of every output
/// interval, at each extra time asked of the run, and [`Output::on_end`] once when the run
/// stops, at its end or interrupted; [`Output::on_step`] after every step of the experiment,
/// for a writer that adds up what each step did (`talus bench`). A writer of one's own:
///
/// ```
/// # #[cfg(feature = "dim2")] use talus2d as talus;
/// # #[cfg(feature = "dim3")] use talus3d as talus;
/// use talus::output::{Moment, Output, RunError, Summary};
///
/// /// The kinetic energy at the end of every output interval.
/// #[derive(Default)]
/// struct Energy(Vec<(f64, f64)>);
///
/// impl Output for Energy {
///     fn on_output(&mut self, moment: &Moment) -> Result<(), RunError> {
///         if moment.status.interval.is_some() && !moment.status.settling {
///             let res = &moment.app.resources;
///             self.0.push((res.clock.time, res.stats.kinetic_energy));
///         }
///         Ok(())
///     }
/// }
///
/// // a grain falling for 0.01 s, an output every 0.005 s
/// let point = |up: f64| if talus::DIM == 2 { format!("[0.0, {up}]") } else { format!("[0.0, 0.0, {up}]") };
/// let text = format!(
///     r#"
/// dim = {dim}
/// duration = 0.01
/// dt = 1e-3
/// output_interval = 5e-3
/// default_friction = 0.4
/// [[material]]
/// name = "sand"
/// density = 2650.0
/// [[grains]]
/// material = "sand"
/// fill = {{ kind = "list", grains = [{{ position = {at}, radius = 3e-4 }}] }}
/// "#,
///     dim = talus::DIM,
///     at = point(0.01),
/// );
/// let scenario = talus::scenario::Scenario::parse(&text, "fall.toml".as_ref()).unwrap();
/// let out = tempfile::tempdir().unwrap();
/// let mut energy = Energy::default();
/// talus::output::run(&scenario, out.path(), &[], &mut [&mut energy]).unwrap();
/// assert_eq!(energy.0.len(), 3); // t = 0, 0.005 and 0.01 s
/// ```
pub trait Output {
    /// One output of the run.
    fn on_output(&mut self, moment: &Moment) -> Result<(), RunError>;

    /// A step of the experiment has ended (before the output it ends, if it ends one).
    fn on_step(&mut self, app: &App) -> Result<(), RunError> {
        let _ = app;
        Ok(())
    }

    /// The run has stopped, as `summary` says (its `status`: completed or interrupted).
    fn on_end(&mut self, moment: &Moment, summary: &Summary) -> Result<(), RunError> {
        let _ = (moment, summary);
        Ok(())
    }
}

/// An [`Output`] that hands each output's status and [`Snapshot`] to a function (to draw a
/// frame, store the state or show progress).
pub struct Snapshots<F: FnMut(RunStatus, &Snapshot)>(pub F);

impl<F: FnMut(RunStatus, &Snapshot)> Output for Snapshots<F> {
    fn on_output(&mut self, moment: &Moment) -> Result<(), RunError> {
        (self.0)(moment.status, &snapshot::capture(moment.app));
        Ok(())
    }
}

/// When a run of a scenario writes its outputs: at the end of each output interval (a whole
/// number of steps) and at the end of the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// Steps in an output interval.
    pub steps_per_row: u64,
    /// Steps of the run (after the settling).
    pub total_steps: u64,
}

impl Schedule {
    /// The schedule of `scenario`.
    pub fn of(scenario: &Scenario) -> Schedule {
        Schedule {
            steps_per_row: (scenario.output_interval / scenario.dt).round().max(1.0) as u64,
            total_steps: (scenario.duration / scenario.dt).round() as u64,
        }
    }

    /// The number of the output interval that ends at step `step` (0 at the start; the end of
    /// the run closes the last one, whole or not), or `None` if no interval ends there.
    pub fn interval_at(&self, step: u64) -> Option<u64> {
        (step.is_multiple_of(self.steps_per_row) || step == self.total_steps)
            .then(|| step.div_ceil(self.steps_per_row))
    }
}

/// Runs `scenario` to its end into `out`: `series.csv`, the checkpoint and `summary.json`,
/// and every writer of `outputs` called at the run's outputs ([`Output`]), among them each of
/// the `extra` times (s) that falls between two output intervals (a figure's times need not
/// be whole intervals). Each extra time is taken at the nearest step; it changes nothing of
/// the run itself.
pub fn run(
    scenario: &Scenario,
    out: &Path,
    extra: &[f64],
    outputs: &mut [&mut dyn Output],
) -> Result<Summary, RunError> {
    run_from(scenario, out, None, extra, outputs)
}

/// Goes on with the run of `scenario` in `out` from its checkpoint, to the same end, the same
/// files and the same final state as a run never interrupted. `outputs` are called as by
/// [`run`], from the checkpoint on.
pub fn resume(
    scenario: &Scenario,
    out: &Path,
    extra: &[f64],
    outputs: &mut [&mut dyn Output],
) -> Result<Summary, RunError> {
    run_from(scenario, out, Some(read_checkpoint(out)?), extra, outputs)
}

/// The checkpoint of the run folder `out`.
pub fn read_checkpoint(out: &Path) -> Result<Checkpoint, RunError> {
    let path = out.join(CHECKPOINT);
    if !path.is_file() {
        return Err(RunError::NoCheckpoint {
            out: out.to_owned(),
        });
    }
    Ok(Checkpoint::read(&path)?)
}

/// The run loop of [`run`] and [`resume`].
fn run_from(
    scenario: &Scenario,
    out: &Path,
    checkpoint: Option<Checkpoint>,
    extra: &[f64],
    outputs: &mut [&mut dyn Output],
) -> Result<Summary, RunError> {
    let mut app = scenario.build()?;
    std::fs::create_dir_all(out).map_err(|cause| RunError::Io {
        path: out.to_owned(),
        cause,
    })?;
    let schedule = Schedule::of(scenario);
    let Schedule {
        steps_per_row,
        total_steps,
    } = schedule;
    // the steps of the extra times
    let mut extra_steps: Vec<u64> = extra
        .iter()
        .map(|t| (t / scenario.dt).round())
        .filter(|&k| k >= 0.0 && k <= total_steps as f64)
        .map(|k| k as u64)
        .collect();
    extra_steps.sort_unstable();
    extra_steps.dedup();
    let status = |app: &App, interval: Option<u64>| {
        let step = app.resources.clock.step;
        let settling = app.resources.settling;
        RunStatus {
            time: app.resources.clock.time,
            duration: scenario.duration,
            steps: step,
            settling,
            interval,
            extra: !settling && extra_steps.binary_search(&step).is_ok(),
            last: !settling && step == total_steps,
        }
    };
    let started = Instant::now();
    let so_far = |totals: &RunTotals| RunTotals {
        wall_s: totals.wall_s + started.elapsed().as_secs_f64(),
        ..*totals
    };
    let resumed_at = checkpoint
        .as_ref()
        .filter(|c| !c.settling())
        .map(Checkpoint::time);
    let mut totals = match &checkpoint {
        Some(checkpoint) => {
            checkpoint.restore(&mut app);
            checkpoint.totals
        }
        None => RunTotals {
            grains: app.grain_count(),
            r_min: smallest_radius(&app),
            ..RunTotals::default()
        },
    };
    let mut checkpoints = checkpoint::Checkpoints::new(out, app.resources.clock.step);
    let mut summary_json = summary::SummaryJson::new(out);
    // stops the run where it stands: its checkpoint and its summary so far
    let interrupt = |app: &App,
                     totals: &RunTotals,
                     own: &mut [&mut dyn Output],
                     outputs: &mut [&mut dyn Output],
                     signal: usize| {
        let totals = so_far(totals);
        let summary = Summary::of(scenario, app, &totals, RunEnd::Interrupted);
        let moment = Moment {
            status: status(app, None),
            app,
            totals,
            interval_overlap: 0.0,
        };
        each(own, outputs, |o| o.on_end(&moment, &summary))?;
        Err(RunError::Interrupted {
            out: out.to_owned(),
            signal,
            settling: app.resources.settling,
            time: app.resources.clock.time_to_print(),
        })
    };
    // a new run, or one resumed from a checkpoint of its settling
    if let Some(settle) = &scenario.settle
        && resumed_at.is_none()
    {
        let mut failed = None;
        let settled = settle_deposit(scenario, &mut app, settle, |app| {
            if app.resources.clock.step % steps_per_row == 0 {
                let moment = Moment {
                    status: status(app, None),
                    app,
                    totals: so_far(&totals),
                    interval_overlap: 0.0,
                };
                if let Err(e) = outputs.iter_mut().try_for_each(|o| o.on_output(&moment)) {
                    failed = Some(e);
                    return ControlFlow::Break(0);
                }
            }
            match interrupted() {
                0 => ControlFlow::Continue(()),
                signal => ControlFlow::Break(signal),
            }
        })?;
        if let Some(e) = failed {
            return Err(e);
        }
        match settled {
            ControlFlow::Continue(settled) => totals.settle = Some(settled),
            ControlFlow::Break(signal) => {
                let own: &mut [&mut dyn Output] = &mut [&mut checkpoints, &mut summary_json];
                return interrupt(&app, &totals, own, outputs, signal);
            }
        }
    }
    let mut series = series::SeriesCsv::open(out, resumed_at)?;
    if resumed_at.is_none() {
        // the state the experiment starts from, measured as `talus measure` measures its
        // snapshot: the rows before the first measurement interval hold it, not zeros
        let gravity = app.resources.params.gravity.length();
        let measured = crate::measure::MeasureInput::new(&snapshot::capture(&app), gravity);
        app.resources.observables = measured.observe(&app.resources.params.measure);
    }
    let own: &mut [&mut dyn Output] = &mut [&mut series, &mut checkpoints, &mut summary_json];
    let start = Moment {
        status: status(&app, schedule.interval_at(app.resources.clock.step)),
        app: &app,
        totals: so_far(&totals),
        interval_overlap: totals.interval_overlap,
    };
    each(own, outputs, |o| o.on_output(&start))?;
    while app.resources.clock.step < total_steps {
        app.step();
        outputs.iter_mut().try_for_each(|o| o.on_step(&app))?;
        let stats = app.resources.stats;
        totals.iterations += u64::from(stats.solve.iterations);
        totals.interval_overlap = totals.interval_overlap.max(stats.solve.max_overlap);
        let step = app.resources.clock.step;
        let interval = schedule.interval_at(step);
        if interval.is_some() || extra_steps.binary_search(&step).is_ok() {
            let interval_overlap = totals.interval_overlap;
            if interval.is_some() {
                totals.worst_overlap = totals.worst_overlap.max(interval_overlap);
                totals.interval_overlap = 0.0;
            }
            let moment = Moment {
                status: status(&app, interval),
                app: &app,
                totals: so_far(&totals),
                interval_overlap,
            };
            each(own, outputs, |o| o.on_output(&moment))?;
        }
        let signal = interrupted();
        if signal != 0 && app.resources.clock.step < total_steps {
            return interrupt(&app, &totals, own, outputs, signal);
        }
    }
    totals.wall_s += started.elapsed().as_secs_f64();
    let summary = Summary::of(scenario, &app, &totals, RunEnd::Completed);
    let end = Moment {
        status: status(&app, schedule.interval_at(app.resources.clock.step)),
        app: &app,
        totals,
        interval_overlap: 0.0,
    };
    each(own, outputs, |o| o.on_end(&end, &summary))?;
    Ok(summary)
}

/// Calls `call` on every writer: the run's own, then the caller's.
fn each(
    own: &mut [&mut dyn Output],
    theirs: &mut [&mut dyn Output],
    mut call: impl FnMut(&mut dyn Output) -> Result<(), RunError>,
) -> Result<(), RunError> {
    own.iter_mut().try_for_each(|o| call(&mut **o))?;
    theirs.iter_mut().try_for_each(|o| call(&mut **o))
}

/// The signal that asks the runs of this process to stop where they stand (0: none). A
/// program that wants its runs interruptible registers its handlers on it (`talus` does,
/// for SIGINT and SIGTERM, with the `signal-hook` crate).
pub fn interrupt_flag() -> &'static Arc<AtomicUsize> {
    static FLAG: OnceLock<Arc<AtomicUsize>> = OnceLock::new();
    FLAG.get_or_init(Default::default)
}

/// The signal [`interrupt_flag`] holds, 0 if none.
fn interrupted() -> usize {
    interrupt_flag().load(Ordering::Relaxed)
}

/// Settles the deposit of `app` ([`App::settle_or_stop`]), unless `progress` stops it.
fn settle_deposit(
    scenario: &Scenario,
    app: &mut App,
    settle: &crate::SettleParams,
    mut progress: impl FnMut(&App) -> ControlFlow<usize>,
) -> Result<ControlFlow<usize, SettleSummary>, RunError> {
    let started = Instant::now();
    let mut stop = 0;
    let settled = app
        .settle_or_stop(settle, |app| {
            progress(app).map_break(|signal| stop = signal)
        })
        .map_err(|cause| RunError::Settle {
            file: scenario.file.clone(),
            cause,
        })?;
    Ok(match settled {
        ControlFlow::Break(()) => ControlFlow::Break(stop),
        ControlFlow::Continue(settled) => ControlFlow::Continue(SettleSummary {
            time_s: settled.time,
            steps: settled.steps,
            rms_speed_m_s: settled.speed,
            wall_s: started.elapsed().as_secs_f64(),
        }),
    })
}

/// The smallest grain radius (m), infinite without grains.
pub fn smallest_radius(app: &App) -> f64 {
    app.world
        .query::<&Grain>()
        .iter()
        .map(|g| g.radius)
        .fold(f64::INFINITY, f64::min)
}
