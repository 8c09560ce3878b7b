//! A scenario run to its end with its outputs: `series.csv` (a row per output interval) and
//! `summary.json`, both in the run folder.

use crate::app::App;
use crate::checkpoint::{Checkpoint, CheckpointError, RunTotals};
use crate::components::{Grain, Position};
use crate::measure::Observables;
use crate::scenario::{Scenario, ScenarioError};
use crate::snapshot::{self, Snapshot};
use serde::Serialize;
use std::hash::Hasher;
use std::io::Write;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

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

pub use talus_snapshot::RunStatus;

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

/// The final state of a run.
#[derive(Clone, Debug, Serialize)]
pub struct FinalState {
    /// Simulated time (s).
    pub time_s: f64,
    /// Kinetic energy of the grains (J).
    pub kinetic_energy_j: f64,
    /// Angle of repose left of the axis by the surface fit (deg).
    pub angle_left_fit_deg: f64,
    /// Angle of repose right of the axis by the surface fit (deg).
    pub angle_right_fit_deg: f64,
    /// Angle of repose left of the axis by the extreme grains (deg).
    pub angle_left_extreme_deg: f64,
    /// Angle of repose right of the axis by the extreme grains (deg).
    pub angle_right_extreme_deg: f64,
    /// Flank angle left of the axis, from the free surface's crossings (deg).
    pub angle_left_flank_deg: f64,
    /// Flank angle right of the axis (deg).
    pub angle_right_flank_deg: f64,
    /// Height of the pile on the axis (m).
    pub height_m: f64,
    /// Packing fraction of the pile.
    pub packing_fraction: f64,
    /// Coordination without rattlers.
    pub coordination: f64,
    /// Capillary bridges per grain.
    pub bridges_per_grain: f64,
    /// Fabric anisotropy of the force-carrying contacts.
    pub anisotropy: f64,
    /// Grains removed because they left the domain.
    pub grains_lost: u64,
    /// Every measurement of the last step.
    pub observables: Observables,
    /// A hash of the bits of the final positions: equal hashes, identical runs.
    pub state_hash: String,
}

/// How the run went.
#[derive(Clone, Debug, Serialize)]
pub struct Perf {
    /// Time steps.
    pub steps: u64,
    /// Wall-clock time (s).
    pub wall_s: f64,
    /// Mean NLGS sweeps per step.
    pub mean_iterations: f64,
    /// Steps whose solve did not converge.
    pub unconverged_steps: u64,
    /// Largest overlap seen at the end of a step, over the smallest radius.
    pub max_overlap_rel: f64,
    /// Wall-clock time per system (s), in schedule order.
    pub systems_s: Vec<(String, f64)>,
}

/// How the deposit settled.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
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

/// `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The scenario file.
    pub scenario: String,
    /// Whether the run reached its end.
    pub status: RunEnd,
    /// Number of dimensions.
    pub dim: usize,
    /// Number of grains at the start.
    pub grains: usize,
    /// The scenario's seed.
    pub seed: u64,
    /// How the deposit settled before t = 0 (absent without a `[settle]` section).
    pub settle: Option<SettleSummary>,
    /// The final state.
    #[serde(rename = "final")]
    pub end: FinalState,
    /// Performance.
    pub perf: Perf,
}

/// The columns of `series.csv` before the [`Observables`].
const SERIES_HEADER: [&str; 10] = [
    "time_s",
    "kinetic_energy_j",
    "contacts",
    "active_contacts",
    "iterations",
    "residual",
    "converged",
    "max_overlap_m",
    "unconverged_steps",
    "bridges",
];

/// The checkpoint of a run folder, rewritten at every output interval.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// Runs `scenario` to its end, writing `series.csv`, `summary.json` and a checkpoint into
/// `out`, and handing `on_output` the status and a snapshot at the start, at every output
/// interval and at each of the `extra` times (s) that falls between two (to draw a frame,
/// store the state or show progress; a figure's times need not be whole intervals). Each
/// extra time is taken at the nearest step; it changes nothing of the run itself.
pub fn run(
    scenario: &Scenario,
    out: &Path,
    extra: &[f64],
    on_output: impl FnMut(RunStatus, &Snapshot),
) -> Result<Summary, RunError> {
    run_from(scenario, out, None, extra, on_output)
}

/// Goes on with the run of `scenario` in `out` from its checkpoint, to the same end, the same
/// files and the same final state as a run never interrupted. `on_output` is called as by
/// [`run`], from the checkpoint on.
pub fn resume(
    scenario: &Scenario,
    out: &Path,
    extra: &[f64],
    on_output: impl FnMut(RunStatus, &Snapshot),
) -> Result<Summary, RunError> {
    run_from(scenario, out, Some(read_checkpoint(out)?), extra, on_output)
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

fn run_from(
    scenario: &Scenario,
    out: &Path,
    checkpoint: Option<Checkpoint>,
    extra: &[f64],
    mut on_output: impl FnMut(RunStatus, &Snapshot),
) -> Result<Summary, RunError> {
    let mut app = scenario.build()?;
    let io = |path: &Path| {
        let path = path.to_owned();
        move |cause| RunError::Io { path, cause }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let series_path = out.join("series.csv");
    let checkpoint_path = out.join(CHECKPOINT);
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
    // stops the run where it stands: its checkpoint and its summary so far
    let interrupt = |app: &App, totals: RunTotals, signal: usize| {
        let totals = RunTotals {
            wall_s: totals.wall_s + started.elapsed().as_secs_f64(),
            ..totals
        };
        Checkpoint::capture(app, totals).write(&checkpoint_path)?;
        write_summary(out, &summary(scenario, app, &totals, RunEnd::Interrupted))?;
        Err(RunError::Interrupted {
            out: out.to_owned(),
            signal,
            settling: app.resources.settling,
            time: app.resources.clock.time_to_print(),
        })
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
    // a new run, or one resumed from a checkpoint of its settling
    if let Some(settle) = &scenario.settle
        && resumed_at.is_none()
    {
        let settled = settle_deposit(scenario, &mut app, settle, |app| {
            if app.resources.clock.step % steps_per_row == 0 {
                on_output(status(app, None), &snapshot::capture(app));
            }
            match interrupted() {
                0 => ControlFlow::Continue(()),
                signal => ControlFlow::Break(signal),
            }
        })?;
        match settled {
            ControlFlow::Continue(settled) => totals.settle = Some(settled),
            ControlFlow::Break(signal) => return interrupt(&app, totals, signal),
        }
    }
    let mut series = open_series(&series_path, resumed_at).map_err(io(&series_path))?;
    let start = snapshot::capture(&app);
    if resumed_at.is_none() {
        // the state the experiment starts from, measured as `talus measure` measures its
        // snapshot: the rows before the first measurement interval hold it, not zeros
        let gravity = app.resources.params.gravity.length();
        let measured = snapshot::MeasureInput::new(&start, gravity);
        app.resources.observables = measured.observe(&app.resources.params.measure);
        write_row(&mut series, &app, totals.interval_overlap).map_err(io(&series_path))?;
    }
    on_output(
        status(&app, schedule.interval_at(app.resources.clock.step)),
        &start,
    );
    while app.resources.clock.step < total_steps {
        app.step();
        let stats = app.resources.stats;
        totals.iterations += u64::from(stats.solve.iterations);
        totals.interval_overlap = totals.interval_overlap.max(stats.solve.max_overlap);
        let clock = app.resources.clock;
        if let Some(interval) = schedule.interval_at(clock.step) {
            write_row(&mut series, &app, totals.interval_overlap).map_err(io(&series_path))?;
            totals.worst_overlap = totals.worst_overlap.max(totals.interval_overlap);
            totals.interval_overlap = 0.0;
            Checkpoint::capture(
                &app,
                RunTotals {
                    wall_s: totals.wall_s + started.elapsed().as_secs_f64(),
                    ..totals
                },
            )
            .write(&checkpoint_path)?;
            on_output(status(&app, Some(interval)), &snapshot::capture(&app));
        } else if extra_steps.binary_search(&clock.step).is_ok() {
            on_output(status(&app, None), &snapshot::capture(&app));
        }
        let signal = interrupted();
        if signal != 0 && app.resources.clock.step < total_steps {
            series.flush().map_err(io(&series_path))?;
            return interrupt(&app, totals, signal);
        }
    }
    series.flush().map_err(io(&series_path))?;
    totals.wall_s += started.elapsed().as_secs_f64();
    let summary = summary(scenario, &app, &totals, RunEnd::Completed);
    write_summary(out, &summary)?;
    Ok(summary)
}

/// Writes the row of `series.csv` of `app`'s present step, whose interval's largest overlap
/// is `overlap` (m), and flushes it: a row per interval is cheap to flush, and lets a long
/// run be watched.
fn write_row(series: &mut Series, app: &App, overlap: f64) -> std::io::Result<()> {
    let (res, stats) = (&app.resources, &app.resources.stats);
    let solve = &stats.solve;
    let mut row = vec![
        res.clock.time_to_print().to_string(),
        stats.kinetic_energy.to_string(),
        solve.contacts.to_string(),
        solve.active_contacts.to_string(),
        solve.iterations.to_string(),
        solve.residual.to_string(),
        u8::from(solve.converged).to_string(),
        overlap.to_string(),
        res.unconverged_steps.to_string(),
        stats.bridges.to_string(),
    ];
    row.extend(res.observables.columns().iter().map(|c| c.1.to_string()));
    series.write_record(&row)?;
    series.flush()
}

/// How a run ended, as `summary.json` says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunEnd {
    /// It reached its duration.
    Completed,
    /// A signal stopped it; its checkpoint is where it stopped.
    Interrupted,
}

/// The summary of the run of `scenario` in `app` so far, with its `totals`.
fn summary(scenario: &Scenario, app: &App, totals: &RunTotals, status: RunEnd) -> Summary {
    let steps = app.resources.clock.step;
    let last = crate::systems::observables(&app.world, &app.resources);
    Summary {
        scenario: scenario.file.display().to_string(),
        status,
        dim: crate::DIM,
        grains: totals.grains,
        seed: scenario.seed,
        settle: totals.settle,
        end: FinalState {
            time_s: app.resources.clock.time,
            kinetic_energy_j: app.resources.stats.kinetic_energy,
            angle_left_fit_deg: last.angle_left_fit_deg,
            angle_right_fit_deg: last.angle_right_fit_deg,
            angle_left_extreme_deg: last.angle_left_extreme_deg,
            angle_right_extreme_deg: last.angle_right_extreme_deg,
            angle_left_flank_deg: last.angle_left_flank_deg,
            angle_right_flank_deg: last.angle_right_flank_deg,
            height_m: last.height_m,
            packing_fraction: last.packing_fraction,
            coordination: last.coordination_no_rattlers,
            bridges_per_grain: last.bridges_per_grain,
            anisotropy: last.anisotropy,
            grains_lost: app.resources.grains_lost,
            observables: last,
            state_hash: state_hash(app),
        },
        perf: Perf {
            steps,
            wall_s: totals.wall_s,
            mean_iterations: totals.iterations as f64 / steps.max(1) as f64,
            unconverged_steps: app.resources.unconverged_steps,
            max_overlap_rel: totals.worst_overlap.max(totals.interval_overlap) / totals.r_min,
            systems_s: app
                .resources
                .profile
                .systems
                .iter()
                .map(|(name, total, _)| (name.clone(), total.as_secs_f64()))
                .collect(),
        },
    }
}

/// Writes `summary.json` into the run folder `out`.
fn write_summary(out: &Path, summary: &Summary) -> Result<(), RunError> {
    let json = serde_json::to_string_pretty(summary).expect("the summary is plain data");
    let path = out.join("summary.json");
    write_atomic(&path, json.as_bytes()).map_err(|cause| RunError::Io { path, cause })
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

/// The writer of `series.csv`.
type Series = csv::Writer<std::fs::File>;

/// `series.csv` with its header, ready for the rows after `resumed_at` (s): a new file, or,
/// for a resumed run, the file with its rows up to `resumed_at`, those after it dropped
/// (written after the checkpoint by the interrupted run).
fn open_series(path: &Path, resumed_at: Option<f64>) -> std::io::Result<Series> {
    let observables = Observables::default();
    let header = SERIES_HEADER.iter().copied();
    let mut kept = csv::Writer::from_writer(Vec::new());
    kept.write_record(header.chain(observables.columns().iter().map(|c| c.0)))?;
    if let Some(at) = resumed_at {
        // flexible: a row written after the checkpoint may be torn
        let old = csv::ReaderBuilder::new().flexible(true).from_path(path)?;
        for row in old.into_records() {
            let row = row?;
            let time = row.get(0).and_then(|t| t.parse::<f64>().ok());
            // the rows' times are rounded to the nanosecond (`Clock::time_to_print`)
            if time.is_some_and(|t| t <= at + 1e-9) {
                kept.write_record(&row)?;
            }
        }
    }
    let text = kept.into_inner().map_err(|e| e.into_error())?;
    write_atomic(path, &text)?;
    let file = std::fs::OpenOptions::new().append(true).open(path)?;
    Ok(csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(file))
}

/// Writes `bytes` to `path` through a temporary file of its own in the same folder, synced to
/// the disk, then renamed over `path`: a killed run leaves the old file or the new one, never
/// a torn one, and two files written at once never share a temporary.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    // readable as a file created in place is (0666 less the umask), not the owner's only
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut file = builder.tempfile_in(dir)?;
    file.write_all(bytes)?;
    file.as_file().sync_all()?;
    file.persist(path).map(drop).map_err(|e| e.error)
}

/// The smallest grain radius (m), infinite without grains.
pub fn smallest_radius(app: &App) -> f64 {
    app.world
        .query::<&Grain>()
        .iter()
        .map(|g| g.radius)
        .fold(f64::INFINITY, f64::min)
}

/// A hash of the bits of every grain's position, in id order.
pub fn state_hash(app: &App) -> String {
    let mut grains: Vec<_> = app
        .world
        .query::<(&crate::BodyId, &Grain, &Position)>()
        .iter()
        .map(|(id, _, x)| (id.0, x.0))
        .collect();
    grains.sort_by_key(|g| g.0);
    let mut hasher = rustc_hash::FxHasher::default();
    for (id, x) in grains {
        hasher.write_u32(id);
        for c in x.to_array() {
            hasher.write_u64(c.to_bits());
        }
    }
    format!("{:016x}", hasher.finish())
}
