//! `talus.Simulation`: a scenario's simulation in the engine of its dimension, stepped as
//! `talus run` steps it (the same final state, bit for bit), its state read as numpy arrays
//! and changed between steps.

use std::collections::{HashMap, HashSet};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use talus_cli::frames::{FrameStyle, Framing};
use talus_snapshot::Snapshot;

use crate::arrays::{self, Contacts};
use crate::compute::{self, Computed, compute, guard};
use crate::scenario::Scenario;
use crate::{RunError, ScenarioError, frame};

/// The fastest a grain may be set moving (m/s), as a scenario's grains may start.
const MAX_SPEED: f64 = 1e3;

/// A simulation in the engine of one dimension: its app, scenario and the run's totals.
pub(crate) struct Live<A, S, T> {
    app: A,
    scenario: S,
    totals: T,
    /// Whether the experiment has begun: the deposit settled (or it needs no settling), the
    /// clock at 0 and the pile measured, as `talus run` starts it.
    begun: bool,
    /// Steps in an output interval and in the run ([`talus2d::output::Schedule`]).
    steps_per_row: u64,
    total_steps: u64,
    /// The largest overlap (m) since the last output interval ended.
    interval_overlap: f64,
    /// The largest overlap over the output interval up to now: `series.csv`'s
    /// `max_overlap_m` at the end of an interval.
    row_overlap: f64,
    /// The state the experiment started from (or was resumed at), which fixes the frames'
    /// camera.
    first: Option<Snapshot>,
    /// The framing of the last frame, for its style (its colour aside).
    framing: Option<(FrameStyle, Framing)>,
}

type Live2 = Live<talus2d::App, talus2d::scenario::Scenario, talus2d::checkpoint::RunTotals>;
type Live3 = Live<talus3d::App, talus3d::scenario::Scenario, talus3d::checkpoint::RunTotals>;

/// A simulation of either dimension.
pub(crate) enum State {
    Two(Box<Live2>),
    Three(Box<Live3>),
}

impl From<Live2> for State {
    fn from(live: Live2) -> State {
        State::Two(Box::new(live))
    }
}

impl From<Live3> for State {
    fn from(live: Live3) -> State {
        State::Three(Box::new(live))
    }
}

/// Runs `$body` with `$engine` naming the engine crate of `$state`'s dimension and `$s` bound
/// to its [`Live`]; the body is compiled once for each dimension.
macro_rules! with_dim {
    ($state:expr, |$engine:ident, $s:pat_param| $body:expr) => {
        match $state {
            State::Two($s) => {
                #[allow(unused_imports)]
                use talus2d as $engine;
                $body
            }
            State::Three($s) => {
                #[allow(unused_imports)]
                use talus3d as $engine;
                $body
            }
        }
    };
}

/// [`with_dim!`] for a scenario of either dimension.
macro_rules! with_scenario {
    ($scenario:expr, |$engine:ident, $s:pat_param| $body:expr) => {
        match $scenario {
            talus_cli::engine::Scenario::Two($s) => {
                #[allow(unused_imports)]
                use talus2d as $engine;
                $body
            }
            talus_cli::engine::Scenario::Three($s) => {
                #[allow(unused_imports)]
                use talus3d as $engine;
                $body
            }
        }
    };
}

/// A vector or an angular velocity of either build, from and to its components.
trait Components: Sized {
    fn from_components(c: &[f64]) -> Self;
    fn to_xyz(self) -> [f64; 3];
    fn magnitude(self) -> f64;
}

/// An angular velocity in 2D: about z.
impl Components for f64 {
    fn from_components(c: &[f64]) -> f64 {
        c[0]
    }
    fn to_xyz(self) -> [f64; 3] {
        [0.0, 0.0, self]
    }
    fn magnitude(self) -> f64 {
        self.abs()
    }
}

impl Components for talus2d::Vector {
    fn from_components(c: &[f64]) -> Self {
        Self::from_slice(c)
    }
    fn to_xyz(self) -> [f64; 3] {
        [self.x, self.y, 0.0]
    }
    fn magnitude(self) -> f64 {
        self.length()
    }
}

impl Components for talus3d::Vector {
    fn from_components(c: &[f64]) -> Self {
        Self::from_slice(c)
    }
    fn to_xyz(self) -> [f64; 3] {
        self.to_array()
    }
    fn magnitude(self) -> f64 {
        self.length()
    }
}

/// A wall's id, position, velocity and angular velocity.
type WallRow = (u32, [f64; 3], [f64; 3], [f64; 3]);

/// How far a call steps.
#[derive(Clone, Copy)]
enum Target {
    /// Only the settling (and the start of the experiment).
    Settle,
    /// This many steps of the experiment.
    Steps(u64),
    /// Up to this step of the experiment.
    Until(u64),
}

/// Where a call stands, for its progress bar: shared by the work and the calling thread.
#[derive(Default)]
struct Progress {
    step: AtomicU64,
    end: AtomicU64,
    settling: AtomicBool,
}

/// A simulation of a scenario, stepped as `talus run` steps it.
///
/// `Simulation(scenario, threads=None)` builds it from a `Scenario` (or the path of a
/// scenario file) on `threads` threads (None: one per core). `run()` settles the deposit
/// where the scenario has a `[settle]` table and runs to the scenario's duration, to the same
/// final state, bit for bit, as `talus run` of the same file (`state_hash`); `step(n)` and
/// `run(until=t)` go part of the way, and `set_grains` changes grains between steps.
///
/// The steps run with the GIL released, so that other Python threads go on. Ctrl-C
/// (`KeyboardInterrupt`, also in a notebook) stops a call at the end of the current step,
/// the state intact: `run()` goes on from there.
#[pyclass(module = "talus")]
pub struct Simulation {
    state: Mutex<State>,
    pool: rayon::ThreadPool,
    scenario: Scenario,
    /// The internal error that left the state unknown, after which every call raises.
    broken: Option<String>,
}

impl Simulation {
    /// `f` of the state, a panic in it raised as `RunError` (after which the simulation
    /// refuses to go on).
    fn query<R>(&mut self, f: impl FnOnce(&mut State) -> R) -> PyResult<R> {
        let state = self.state()?;
        guard(|| f(state)).map_err(|panic| {
            self.broken = Some(panic.0.clone());
            panic.into()
        })
    }

    fn state(&mut self) -> PyResult<&mut State> {
        if let Some(why) = &self.broken {
            return Err(RunError::new_err(format!(
                "the simulation stopped at an internal error and cannot go on: {why}"
            )));
        }
        Ok(self.state.get_mut().unwrap_or_else(PoisonError::into_inner))
    }

    /// Builds the simulation of `scenario` (or restores the checkpoint at `checkpoint` into
    /// it), warning of its unusual values as `talus run` does.
    fn build(
        py: Python<'_>,
        scenario: Scenario,
        threads: Option<usize>,
        checkpoint: Option<&Path>,
    ) -> PyResult<Simulation> {
        let pool = compute::pool(threads)?;
        let built =
            py.detach(|| guard(|| pool.install(|| build_state(&scenario.engine, checkpoint))))?;
        let (state, warnings) = built.map_err(|e| e.into_py())?;
        let warn = py.import("warnings")?;
        for warning in warnings {
            let message = format!("{}: {warning}", scenario.path.display());
            warn.call_method1(
                "warn",
                // the caller's line (this call has no Python frame of its own)
                (message, py.get_type::<pyo3::exceptions::PyUserWarning>(), 1),
            )?;
        }
        let mut sim = Simulation {
            state: Mutex::new(state),
            pool,
            scenario,
            broken: None,
        };
        // a scenario without settling starts its experiment at once, measured
        sim.advance(py, Target::Settle, false, |s| !s.needs_settling())?;
        Ok(sim)
    }

    /// Settles (where needed) and steps to `target`, with a progress bar on stderr when
    /// `progress`, unless `only_if` says no (a check of the state before any work).
    fn advance(
        &mut self,
        py: Python<'_>,
        target: Target,
        progress: bool,
        only_if: impl FnOnce(&State) -> bool,
    ) -> PyResult<()> {
        self.state()?; // refused after an internal error
        let pool = &self.pool;
        let state = self.state.get_mut().unwrap_or_else(PoisonError::into_inner);
        if !only_if(state) {
            return Ok(());
        }
        let (dt, duration) = with_dim!(&*state, |_engine, s| (
            s.app.resources.params.dt,
            s.scenario.duration
        ));
        let shared = Progress::default();
        let mut bar = Bar::new(progress, dt, duration);
        let work = compute(
            py,
            pool,
            |stop| work(state, target, stop, &shared),
            || {},
            |py| bar.tick(py, &shared, false),
        );
        bar.tick(py, &shared, true);
        let Computed { result, interrupt } = match work {
            Ok(done) => done,
            Err(panic) => {
                self.broken = Some(panic.0.clone());
                return Err(panic.into());
            }
        };
        if let Some(raised) = interrupt {
            let time = self.time()?;
            return Err(compute::interrupted(
                py,
                raised,
                format!(
                    "stopped at t = {time} s, at the end of a step: the simulation is intact, \
                     and step() or run() goes on with it"
                ),
            ));
        }
        result
    }
}

/// Why a simulation could not be built.
enum BuildError {
    Scenario(String),
    Checkpoint(String),
    Io(String, std::io::Error),
}

impl BuildError {
    fn into_py(self) -> PyErr {
        match self {
            BuildError::Scenario(message) => ScenarioError::new_err(message),
            BuildError::Checkpoint(message) => RunError::new_err(message),
            BuildError::Io(what, e) => compute::os_error(what, &e),
        }
    }
}

/// The simulation of `scenario`, built as `talus run` builds it (or restored from the
/// checkpoint at `checkpoint`), and the scenario's warnings.
fn build_state(
    scenario: &talus_cli::engine::Scenario,
    checkpoint: Option<&Path>,
) -> Result<(State, Vec<String>), BuildError> {
    with_scenario!(scenario, |engine, s| {
        let mut app = s.build().map_err(|e| BuildError::Scenario(e.to_string()))?;
        let schedule = engine::output::Schedule::of(s);
        let mut totals = engine::checkpoint::RunTotals {
            grains: app.grain_count(),
            r_min: engine::output::smallest_radius(&app),
            ..Default::default()
        };
        let mut begun = false;
        let mut first = None;
        if let Some(path) = checkpoint {
            let c = engine::checkpoint::Checkpoint::read(path).map_err(|e| match e {
                engine::checkpoint::CheckpointError::Io { path, cause } => {
                    BuildError::Io(format!("cannot read {}", path.display()), cause)
                }
                e => BuildError::Checkpoint(e.to_string()),
            })?;
            c.restore(&mut app);
            totals = c.totals;
            // a checkpoint taken while the deposit settled goes on settling
            begun = !c.settling();
            first = begun.then(|| engine::snapshot::capture(&app));
        }
        let live = Live {
            app,
            scenario: s.clone(),
            totals,
            begun,
            steps_per_row: schedule.steps_per_row,
            total_steps: schedule.total_steps,
            interval_overlap: totals.interval_overlap,
            row_overlap: totals.interval_overlap,
            first,
            framing: None,
        };
        Ok((State::from(live), s.warnings()))
    })
}

impl State {
    /// Whether the experiment waits for its deposit to settle.
    fn needs_settling(&self) -> bool {
        with_dim!(self, |_engine, s| !s.begun && s.scenario.settle.is_some())
    }
}

/// The work of a call: settle where the deposit has not (the settling stops at the end of
/// the step where `stop` is set, to go on at the next call), start the experiment, then step
/// to `target` or until `stop`.
fn work(state: &mut State, target: Target, stop: &AtomicBool, progress: &Progress) -> PyResult<()> {
    with_dim!(state, |engine, s| {
        let live = &mut **s;
        let started = Instant::now();
        if !live.begun {
            if let Some(settle) = live.scenario.settle {
                progress.settling.store(true, Ordering::Relaxed);
                let settled = live.app.settle_or_stop(&settle, |app| {
                    progress
                        .step
                        .store(app.resources.clock.step, Ordering::Relaxed);
                    if stop.load(Ordering::Relaxed) {
                        ControlFlow::Break(())
                    } else {
                        ControlFlow::Continue(())
                    }
                });
                progress.settling.store(false, Ordering::Relaxed);
                live.totals.wall_s += started.elapsed().as_secs_f64();
                match settled {
                    Err(cause) => {
                        let file = live.scenario.file.clone();
                        let e = engine::output::RunError::Settle { file, cause };
                        return Err(RunError::new_err(e.to_string()));
                    }
                    Ok(ControlFlow::Break(())) => return Ok(()),
                    Ok(ControlFlow::Continue(settled)) => {
                        live.totals.settle = Some(engine::checkpoint::SettleSummary {
                            time_s: settled.time,
                            steps: settled.steps,
                            rms_speed_m_s: settled.speed,
                            wall_s: started.elapsed().as_secs_f64(),
                        });
                    }
                }
            }
            // the state the experiment starts from, measured as `talus run` measures it
            let app = &mut live.app;
            let snapshot = engine::snapshot::capture(app);
            let gravity = app.resources.params.gravity.length();
            let input = engine::measure::MeasureInput::new(&snapshot, gravity);
            app.resources.observables = input.observe(&app.resources.params.measure);
            live.first = Some(snapshot);
            live.begun = true;
        }
        let now = live.app.resources.clock.step;
        let end = match target {
            Target::Settle => return Ok(()),
            Target::Steps(n) => now.saturating_add(n),
            Target::Until(step) => step,
        };
        progress.end.store(end, Ordering::Relaxed);
        let started = Instant::now();
        while live.app.resources.clock.step < end && !stop.load(Ordering::Relaxed) {
            live.app.step();
            let step = live.app.resources.clock.step;
            let solve = live.app.resources.stats.solve;
            let totals = &mut live.totals;
            totals.iterations += u64::from(solve.iterations);
            totals.worst_overlap = totals.worst_overlap.max(solve.max_overlap);
            live.interval_overlap = live.interval_overlap.max(solve.max_overlap);
            live.row_overlap = live.interval_overlap;
            if step.is_multiple_of(live.steps_per_row) || step == live.total_steps {
                live.interval_overlap = 0.0;
            }
            progress.step.store(step, Ordering::Relaxed);
        }
        live.totals.wall_s += started.elapsed().as_secs_f64();
        Ok(())
    })
}

/// A progress bar on Python's `sys.stderr` (a notebook shows it), drawn from half a second
/// on, five times a second.
struct Bar {
    shown: bool,
    on: bool,
    started: Instant,
    last: Instant,
    dt: f64,
    duration: f64,
    /// The first step and instant of the experiment the bar saw, for the rate.
    first: Option<(u64, Instant)>,
}

impl Bar {
    fn new(on: bool, dt: f64, duration: f64) -> Bar {
        Bar {
            shown: false,
            on,
            started: Instant::now(),
            last: Instant::now(),
            dt,
            duration,
            first: None,
        }
    }

    fn tick(&mut self, py: Python<'_>, progress: &Progress, last: bool) {
        let elapsed = self.started.elapsed().as_secs_f64();
        if !self.on || (!self.shown && (elapsed < 0.5 || last)) {
            return;
        }
        if !last && self.last.elapsed().as_secs_f64() < 0.2 {
            return;
        }
        self.last = Instant::now();
        let step = progress.step.load(Ordering::Relaxed);
        let time = step as f64 * self.dt;
        let end = progress.end.load(Ordering::Relaxed);
        let line = if progress.settling.load(Ordering::Relaxed) {
            format!("\rtalus: settling the deposit, t = {time:.4} s   ")
        } else if end == 0 {
            // a call that only settled: the clock is back at 0
            "\rtalus: the deposit has settled                    ".to_owned()
        } else {
            let (first, since) = *self.first.get_or_insert((step, Instant::now()));
            let done = (step as f64 / end as f64).clamp(0.0, 1.0);
            let filled = (30.0 * done).round() as usize;
            let rate = step.saturating_sub(first) as f64 / since.elapsed().as_secs_f64().max(1e-3);
            format!(
                "\rtalus: [{}{}] t = {time:.3} s of {:.3} s, {:.0} %, {rate:.0} steps/s   ",
                "#".repeat(filled),
                ".".repeat(30 - filled),
                self.duration.min(end as f64 * self.dt).max(time),
                100.0 * done,
            )
        };
        let line = if last { line + "\n" } else { line };
        let _ = write_stderr(py, &line);
        self.shown = true;
    }
}

fn write_stderr(py: Python<'_>, text: &str) -> PyResult<()> {
    let stderr = py.import("sys")?.getattr("stderr")?;
    if stderr.is_none() {
        return Ok(());
    }
    stderr.call_method1("write", (text,))?;
    stderr.call_method0("flush")?;
    Ok(())
}

/// `value` as `n` rows of `width` floats (numpy's broadcasting: one row stands for all).
fn rows(
    py: Python<'_>,
    what: &str,
    value: &Bound<'_, PyAny>,
    n: usize,
    width: usize,
) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let array = np
        .call_method1("asarray", (value, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: not numbers ({e})")))?;
    let shape: Vec<usize> = if width == 1 { vec![n] } else { vec![n, width] };
    let target = PyTuple::new(py, &shape)?;
    let given = array.getattr("shape")?;
    let array = np
        .call_method1("broadcast_to", (array, target))
        .map_err(|_| {
            let want = if width == 1 {
                format!("({n},)")
            } else {
                format!("({n}, {width})")
            };
            PyValueError::new_err(format!(
                "{what}: an array of shape {want} (or one that broadcasts to it), not of shape {given}"
            ))
        })?;
    let array = array.cast_into::<PyArrayDyn<f64>>()?;
    let view = array.readonly();
    Ok(view.as_array().iter().copied().collect())
}

#[pymethods]
impl Simulation {
    /// Builds the simulation of `scenario` (a `Scenario`, or the path of a scenario file) on
    /// `threads` threads (None: one per core).
    ///
    /// Raises `ScenarioError` for a value the scenario's checks refuse (a zero radius,
    /// grains overlapping a wall...), as `talus run` refuses it before running; warns
    /// (`UserWarning`) of legal but unusual values. A scenario with a `[settle]` table is
    /// built unsettled: `settle()`, `step()` and `run()` settle it first.
    #[new]
    #[pyo3(signature = (scenario, threads = None))]
    fn new(py: Python<'_>, scenario: &Bound<'_, PyAny>, threads: Option<usize>) -> PyResult<Self> {
        let scenario = Scenario::from_arg(scenario)?;
        Simulation::build(py, scenario, threads, None)
    }

    /// Goes on from a checkpoint: `path` is a folder holding `checkpoint.bin` and
    /// `scenario.toml` (one `save_checkpoint` wrote, or a `talus run` folder), or the
    /// checkpoint file itself with `scenario.toml` beside it. The simulation then goes on
    /// exactly as the one that was saved would have.
    #[staticmethod]
    #[pyo3(signature = (path, threads = None))]
    fn resume(py: Python<'_>, path: PathBuf, threads: Option<usize>) -> PyResult<Simulation> {
        let (folder, file) = if path.is_dir() {
            (path.clone(), path.join(talus2d::output::CHECKPOINT))
        } else {
            let folder = path.parent().map_or(PathBuf::from("."), Path::to_owned);
            (folder, path.clone())
        };
        let scenario = Scenario::read(&folder.join(talus_cli::measure::SCENARIO))?;
        Simulation::build(py, scenario, threads, Some(&file))
    }

    /// Lets the deposit settle, as `talus run` does before t = 0, where the scenario has a
    /// `[settle]` table and the deposit has not settled yet: the grains fall with the walls
    /// fixed until their root-mean-square speed is below `settle.speed`; then the clock
    /// starts at 0. Returns how it settled (`time_s`, `steps`, `rms_speed_m_s`, `wall_s`, as
    /// in `summary.json`), or None without a `[settle]` table.
    ///
    /// Raises `RunError` for a deposit still moving at `settle.max_time`.
    #[pyo3(signature = (progress = true))]
    fn settle<'py>(&mut self, py: Python<'py>, progress: bool) -> PyResult<Bound<'py, PyAny>> {
        self.advance(py, Target::Settle, progress, |_| true)?;
        let text = self
            .query(|state| {
                with_dim!(state, |_engine, s| {
                    serde_json::to_string(&s.totals.settle)
                })
            })?
            .map_err(|e| RunError::new_err(e.to_string()))?;
        arrays::json(py, &text)
    }

    /// Runs `n` time steps (after the settling, where the deposit has not settled yet).
    #[pyo3(signature = (n = 1, progress = false))]
    fn step(&mut self, py: Python<'_>, n: u64, progress: bool) -> PyResult<()> {
        self.advance(py, Target::Steps(n), progress, |_| true)
    }

    /// Runs to the simulated time `until` (s; None: the scenario's `duration`), settling the
    /// deposit first where it has not, with a progress bar on stderr when `progress`.
    /// Running to the end gives the final state of `talus run` of the same scenario.
    #[pyo3(signature = (until = None, progress = true))]
    fn run(&mut self, py: Python<'_>, until: Option<f64>, progress: bool) -> PyResult<()> {
        let (dt, total) = self.query(|state| {
            with_dim!(state, |_engine, s| (
                s.app.resources.params.dt,
                s.total_steps
            ))
        })?;
        let end = match until {
            None => total,
            Some(t) if t.is_finite() && t >= 0.0 => (t / dt).round() as u64,
            Some(t) => {
                return Err(PyValueError::new_err(format!(
                    "until: a time in seconds, finite and not negative, not {t}"
                )));
            }
        };
        self.advance(py, Target::Until(end), progress, |_| true)
    }

    /// Simulated time (s): the settling time while the deposit settles, then the time of the
    /// experiment from 0.
    #[getter]
    fn time(&mut self) -> PyResult<f64> {
        self.query(|state| with_dim!(state, |_engine, s| s.app.resources.clock.time))
    }

    /// Time steps done (of the settling while the deposit settles).
    #[getter]
    fn steps(&mut self) -> PyResult<u64> {
        self.query(|state| with_dim!(state, |_engine, s| s.app.resources.clock.step))
    }

    /// Whether the deposit still has to settle (or is settling) before the experiment.
    #[getter]
    fn settling(&mut self) -> PyResult<bool> {
        Ok(self.state()?.needs_settling())
    }

    /// The number of dimensions, 2 or 3.
    #[getter]
    fn dim(&self) -> usize {
        self.scenario.dimension()
    }

    /// The scenario simulated (a copy).
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// The number of grains now.
    #[getter]
    fn grain_count(&mut self) -> PyResult<usize> {
        self.query(|state| with_dim!(state, |_engine, s| s.app.grain_count()))
    }

    /// A hash of the bits of every grain's position (`summary.json`'s `final.state_hash`):
    /// equal hashes, identical states.
    #[getter]
    fn state_hash(&mut self) -> PyResult<String> {
        self.query(|state| with_dim!(state, |engine, s| engine::output::state_hash(&s.app)))
    }

    /// What the last step measured of itself: `contacts` (pairs within the alert distance),
    /// `active_contacts` (those carrying a force), `sweeps` (NLGS sweeps), `residual`,
    /// `converged`, `max_overlap_m` (the largest overlap at its end, m), `kinetic_energy_j`
    /// and `bridges`.
    #[getter]
    fn stats<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (solve, energy, bridges) = self.query(|state| {
            with_dim!(state, |_engine, s| {
                let stats = &s.app.resources.stats;
                let solve = &stats.solve;
                (
                    (
                        solve.contacts,
                        solve.active_contacts,
                        solve.iterations,
                        solve.residual,
                        solve.converged,
                        solve.max_overlap,
                    ),
                    stats.kinetic_energy,
                    stats.bridges,
                )
            })
        })?;
        let dict = PyDict::new(py);
        dict.set_item("contacts", solve.0)?;
        dict.set_item("active_contacts", solve.1)?;
        dict.set_item("sweeps", solve.2)?;
        dict.set_item("residual", solve.3)?;
        dict.set_item("converged", solve.4)?;
        dict.set_item("max_overlap_m", solve.5)?;
        dict.set_item("kinetic_energy_j", energy)?;
        dict.set_item("bridges", bridges)?;
        Ok(dict)
    }

    /// The grains, in id order, as numpy arrays: `id`, `position` (n x dim, m), `velocity`
    /// (n x dim, m/s), `angular_velocity` (rad/s: n in 2D, about z; n x 3 in 3D), `radius`
    /// (m), `mass` (kg), `wet`, `origin` (where each was when the experiment started, m) and
    /// `fixed` (fixed or kinematic grains, part of the scene).
    fn grains<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let snapshot =
            self.query(|state| with_dim!(state, |engine, s| engine::snapshot::capture(&s.app)))?;
        arrays::grains(py, &snapshot)
    }

    /// The contacts of the last step that carry a force: `i`, `j` (the bodies' ids, a wall
    /// first), `wall` (whether `i` is a wall), `point` (m), `normal` (from i to j),
    /// `normal_force` (N) and `tangential_force` (n x dim, N: the friction on j).
    fn contacts<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dim = self.dim();
        let rows = self.query(|state| {
            with_dim!(state, |engine, s| {
                let res = &s.app.resources;
                let (b, dt) = (&res.bodies, res.params.dt);
                let mut rows = Contacts::default();
                for c in res.contacts.iter().filter(|c| c.impulse.r_n > 0.0) {
                    let (i, j) = (c.i as usize, c.j as usize);
                    let (Some(&id_i), Some(&id_j), Some(&x_j)) =
                        (b.id.get(i), b.id.get(j), b.x.get(j))
                    else {
                        continue;
                    };
                    rows.i.push(id_i);
                    rows.j.push(id_j);
                    rows.wall.push(i >= b.grains);
                    rows.point.push(engine::math::to_xyz(x_j + c.a_j));
                    rows.normal.push(engine::math::to_xyz(c.n));
                    rows.normal_force.push(c.impulse.r_n / dt);
                    rows.tangential_force
                        .push(engine::math::to_xyz(c.impulse.r_t / dt));
                }
                rows
            })
        })?;
        rows.into_dict(py, dim)
    }

    /// The capillary bridges: `i`, `j` (the bodies' ids, in increasing order), `wall`
    /// (whether one is a wall), `volume` (m^3), `rupture_distance` (m) and `formed_at` (s).
    fn bridges<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut rows = self.query(|state| {
            with_dim!(state, |engine, s| {
                let world = &s.app.world;
                let walls: std::collections::HashSet<u32> = world
                    .query::<(&engine::BodyId, &engine::Wall)>()
                    .iter()
                    .map(|(id, _)| id.0)
                    .collect();
                world
                    .query::<&engine::Bridge>()
                    .iter()
                    .map(|b| {
                        let [i, j] = b.ids.map(|id| id.0);
                        let wall = walls.contains(&i) || walls.contains(&j);
                        (i, j, wall, b.volume, b.d_rupture, b.formed_at)
                    })
                    .collect::<Vec<_>>()
            })
        })?;
        rows.sort_by_key(|r| (r.0, r.1));
        let dict = PyDict::new(py);
        dict.set_item("i", arrays::ids(py, rows.iter().map(|r| r.0)))?;
        dict.set_item("j", arrays::ids(py, rows.iter().map(|r| r.1)))?;
        dict.set_item(
            "wall",
            arrays::column(py, rows.iter().map(|r| r.2).collect()),
        )?;
        dict.set_item(
            "volume",
            arrays::column(py, rows.iter().map(|r| r.3).collect()),
        )?;
        let d = rows.iter().map(|r| r.4).collect();
        dict.set_item("rupture_distance", arrays::column(py, d))?;
        let t = rows.iter().map(|r| r.5).collect();
        dict.set_item("formed_at", arrays::column(py, t))?;
        Ok(dict)
    }

    /// The walls, in id order: `id`, `position` (their frames' origins, m), `velocity`
    /// (m/s), `angular_velocity` (rad/s: n in 2D, n x 3 in 3D) and `outline` (a list, per
    /// wall, of the k x 2 x dim segments that draw it).
    fn walls<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dim = self.dim();
        let (mut rows, snapshot) = self.query(|state| {
            with_dim!(state, |engine, s| {
                let world = &s.app.world;
                let rows: Vec<WallRow> = world
                    .query::<engine::WallQuery>()
                    .iter()
                    .map(|w| {
                        (
                            w.id.0,
                            w.position.0.to_xyz(),
                            w.velocity.0.to_xyz(),
                            w.angular_velocity.0.to_xyz(),
                        )
                    })
                    .collect();
                (rows, engine::snapshot::capture(&s.app))
            })
        })?;
        rows.sort_by_key(|r| r.0);
        let dict = PyDict::new(py);
        dict.set_item("id", arrays::ids(py, rows.iter().map(|r| r.0)))?;
        dict.set_item(
            "position",
            arrays::vectors(py, rows.iter().map(|r| r.1), dim)?,
        )?;
        dict.set_item(
            "velocity",
            arrays::vectors(py, rows.iter().map(|r| r.2), dim)?,
        )?;
        let w = rows.iter().map(|r| r.3);
        dict.set_item("angular_velocity", arrays::angular(py, w, dim)?)?;
        dict.set_item("outline", arrays::outlines(py, &snapshot)?)?;
        Ok(dict)
    }

    /// Sets the velocity (n x dim, m/s), the angular velocity (rad/s: n in 2D, n x 3 in 3D)
    /// and whether it is fixed (n bools) of the grains of `ids`, each given or left as it is;
    /// one value (a vector, a bool) stands for all (numpy's broadcasting). Between steps, it
    /// drives an experiment from Python: a shaken box, a grain pulled out (fixed, with a
    /// velocity: a fixed grain moves at its velocity, held by nothing, pushing the others).
    ///
    /// Raises `ValueError` for an id that is not a grain's, an id given twice, an array of
    /// the wrong shape, a speed that is not finite or above 1 km/s, or a grain whose motion
    /// the scenario prescribes; nothing is changed then.
    #[pyo3(signature = (ids, velocity = None, angular_velocity = None, fixed = None))]
    fn set_grains(
        &mut self,
        py: Python<'_>,
        ids: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
        fixed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let dim = self.dim();
        let np = py.import("numpy")?;
        let ids = np.call_method1("asarray", (ids,))?;
        let kind: String = ids.getattr("dtype")?.getattr("kind")?.extract()?;
        let size: usize = ids.getattr("size")?.extract()?;
        let ndim: usize = ids.getattr("ndim")?.extract()?;
        if ndim > 1 || (size > 0 && kind != "i" && kind != "u") {
            return Err(PyValueError::new_err(format!(
                "ids: grain ids, integers in one dimension, not an array of kind {kind:?} and \
                 {ndim} dimensions"
            )));
        }
        let ids: Vec<i64> = np
            .call_method1("asarray", (ids, "int64"))?
            .call_method1("reshape", (-1,))?
            .extract()?;
        let n = ids.len();
        let velocity = velocity
            .map(|v| rows(py, "velocity", v, n, dim))
            .transpose()?;
        let angular_width = if dim == 2 { 1 } else { 3 };
        let angular = angular_velocity
            .map(|w| rows(py, "angular_velocity", w, n, angular_width))
            .transpose()?;
        let fixed: Option<Vec<bool>> = match fixed {
            None => None,
            Some(f) => {
                let f = np.call_method1("asarray", (f, "bool"))?;
                let target = PyTuple::new(py, [n])?;
                let given = f.getattr("shape")?;
                let f = np.call_method1("broadcast_to", (f, target)).map_err(|_| {
                    PyValueError::new_err(format!(
                        "fixed: a bool or an array of {n} bools, not of shape {given}"
                    ))
                })?;
                Some(f.call_method0("tolist")?.extract()?)
            }
        };
        let ids_text = |ids: &[i64]| {
            let shown: Vec<String> = ids.iter().take(5).map(i64::to_string).collect();
            let more = if ids.len() > 5 { ", ..." } else { "" };
            format!("{}{more}", shown.join(", "))
        };
        self.query(|state| {
            with_dim!(state, |engine, s| {
                let world = &mut s.app.world;
                let grains: HashMap<i64, (engine::hecs::Entity, f64)> = world
                    .query::<(engine::hecs::Entity, &engine::BodyId, &engine::Grain)>()
                    .iter()
                    .map(|(e, id, g)| (i64::from(id.0), (e, g.radius)))
                    .collect();
                let mut seen = HashSet::new();
                let twice: Vec<i64> = ids.iter().copied().filter(|id| !seen.insert(*id)).collect();
                if !twice.is_empty() {
                    return Err(PyValueError::new_err(format!(
                        "ids: given twice: {}",
                        ids_text(&twice)
                    )));
                }
                let unknown: Vec<i64> = (ids.iter().copied())
                    .filter(|id| !grains.contains_key(id))
                    .collect();
                if !unknown.is_empty() {
                    return Err(PyValueError::new_err(format!(
                        "ids: no grain has the id {} (the ids of grains() are)",
                        ids_text(&unknown)
                    )));
                }
                let entities: Vec<(i64, engine::hecs::Entity, f64)> = ids
                    .iter()
                    .map(|id| (*id, grains[id].0, grains[id].1))
                    .collect();
                let moved: Vec<i64> = (entities.iter())
                    .filter(|(_, e, _)| world.satisfies::<&engine::Motion>(*e))
                    .map(|(id, _, _)| *id)
                    .collect();
                if !moved.is_empty() && (velocity.is_some() || angular.is_some() || fixed.is_some())
                {
                    return Err(PyValueError::new_err(format!(
                        "ids: the scenario prescribes the motion of grain {}: it cannot be set",
                        ids_text(&moved)
                    )));
                }
                let v: Option<Vec<engine::Vector>> = velocity.map(|v| {
                    v.chunks(dim)
                        .map(<engine::Vector as Components>::from_components)
                        .collect()
                });
                let w: Option<Vec<engine::AngVector>> = angular.map(|w| {
                    w.chunks(angular_width)
                        .map(<engine::AngVector as Components>::from_components)
                        .collect()
                });
                for (k, (id, _, radius)) in entities.iter().enumerate() {
                    let speed = v.as_ref().map_or(0.0, |v| v[k].magnitude());
                    let spin = w.as_ref().map_or(0.0, |w| w[k].magnitude());
                    if !(speed.is_finite() && speed <= MAX_SPEED) {
                        return Err(PyValueError::new_err(format!(
                            "velocity: grain {id} set at {speed} m/s: a speed finite and at most \
                         {MAX_SPEED} m/s (beyond granular flow)"
                        )));
                    }
                    if !(spin.is_finite() && spin * radius <= MAX_SPEED) {
                        return Err(PyValueError::new_err(format!(
                            "angular_velocity: grain {id} set at {spin} rad/s: finite, its surface \
                         at most {MAX_SPEED} m/s"
                        )));
                    }
                }
                for (k, (_, e, _)) in entities.iter().enumerate() {
                    if let (Some(v), Ok(mut velocity)) =
                        (&v, world.get::<&mut engine::Velocity>(*e))
                    {
                        velocity.0 = v[k];
                    }
                    if let (Some(w), Ok(mut angular)) =
                        (&w, world.get::<&mut engine::AngularVelocity>(*e))
                    {
                        angular.0 = w[k];
                    }
                    match fixed.as_ref().map(|f| f[k]) {
                        Some(true) if !world.satisfies::<&engine::Fixed>(*e) => {
                            let _ = world.insert_one(*e, engine::Fixed);
                        }
                        Some(false) => {
                            let _ = world.remove_one::<engine::Fixed>(*e);
                        }
                        _ => {}
                    }
                }
                Ok(())
            })
        })?
    }

    /// The observables of a `series.csv` row, now: `time_s`, `kinetic_energy_j`,
    /// `contacts`, `active_contacts`, `iterations`, `residual`, `converged`, `max_overlap_m`
    /// (the largest overlap over the output interval so far), `unconverged_steps`, `bridges`,
    /// then the pile's measurements (angles, height, packing, coordination...; the latest
    /// measurement, taken every `measure.interval`). At the end of an output interval it is
    /// the row `talus run` writes there, value for value.
    fn measure<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let row = self.query(|state| {
            with_dim!(state, |_engine, s| {
                let res = &s.app.resources;
                let (stats, solve) = (&res.stats, &res.stats.solve);
                let mut row = vec![
                    ("time_s", res.clock.time_to_print()),
                    ("kinetic_energy_j", stats.kinetic_energy),
                    ("contacts", solve.contacts as f64),
                    ("active_contacts", solve.active_contacts as f64),
                    ("iterations", f64::from(solve.iterations)),
                    ("residual", solve.residual),
                    ("converged", f64::from(u8::from(solve.converged))),
                    ("max_overlap_m", s.row_overlap),
                    ("unconverged_steps", res.unconverged_steps as f64),
                    ("bridges", stats.bridges as f64),
                ];
                row.extend(res.observables.columns());
                row
            })
        })?;
        let dict = PyDict::new(py);
        for (name, value) in row {
            dict.set_item(name, value)?;
        }
        Ok(dict)
    }

    /// What `summary.json` holds for the simulation so far: `status` ("completed" at the
    /// scenario's end, else "interrupted"), `grains`, `settle`, `final` (the angles, height,
    /// packing, coordination, every observable, `state_hash`) and `perf`.
    fn summary<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self
            .query(|state| {
                with_dim!(state, |engine, s| {
                    let end = if s.begun && s.app.resources.clock.step >= s.total_steps {
                        engine::output::RunEnd::Completed
                    } else {
                        engine::output::RunEnd::Interrupted
                    };
                    let totals = engine::checkpoint::RunTotals {
                        interval_overlap: s.interval_overlap,
                        ..s.totals
                    };
                    let summary = engine::output::Summary::of(&s.scenario, &s.app, &totals, end);
                    serde_json::to_string(&summary)
                })
            })?
            .map_err(|e| RunError::new_err(e.to_string()))?;
        arrays::json(py, &text)
    }

    /// The state drawn as `talus run` draws its frames: an RGBA image, a `height x width x
    /// 4` array of `uint8` (`matplotlib.pyplot.imshow` shows it). `colour` is `"layer"`,
    /// `"speed"`, `"force"`, `"bridges"` or `"coordination"`; `view` (3D) `"perspective"`,
    /// `"cut"`, `"side"` or `"top"`; `force_scale` the force (N) drawn half a mean radius
    /// wide in `"force"` (None: the mean force of the experiment's first state). The camera
    /// is fixed by the state the experiment started from, as a run's frames are.
    ///
    /// Raises `RunError` where no graphics adapter is found (Mesa's lavapipe or llvmpipe
    /// draw on the CPU: `scripts/setup` installs them).
    #[pyo3(signature = (width = 1280, height = 720, colour = "layer", view = "perspective", force_scale = None))]
    fn frame<'py>(
        &mut self,
        py: Python<'py>,
        width: u32,
        height: u32,
        colour: &str,
        view: &str,
        force_scale: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let image = self.image(py, frame::style(width, height, colour, view, force_scale)?)?;
        frame::to_array(py, image)
    }

    /// Writes `frame(...)` as a PNG file at `path`.
    #[pyo3(signature = (path, width = 1280, height = 720, colour = "layer", view = "perspective", force_scale = None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of frame(), and the path
    fn save_frame(
        &mut self,
        py: Python<'_>,
        path: PathBuf,
        width: u32,
        height: u32,
        colour: &str,
        view: &str,
        force_scale: Option<f64>,
    ) -> PyResult<()> {
        let image = self.image(py, frame::style(width, height, colour, view, force_scale)?)?;
        frame::save(py, &image, &path)
    }

    /// Saves the whole state (warm-start impulses and bridges included) into the folder
    /// `path`, made where missing: `checkpoint.bin` and `scenario.toml`, as a run folder
    /// holds them. `Simulation.resume(path)` goes on from it to the same states as this
    /// simulation.
    fn save_checkpoint(&mut self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        std::fs::create_dir_all(&path)
            .map_err(|e| compute::os_error(format!("cannot create {}", path.display()), &e))?;
        let text = self.scenario.text.clone();
        let scenario = path.join(talus_cli::measure::SCENARIO);
        let checkpoint = path.join(talus2d::output::CHECKPOINT);
        let written = self.query(|state| {
            with_dim!(state, |engine, s| {
                let totals = engine::checkpoint::RunTotals {
                    interval_overlap: s.interval_overlap,
                    ..s.totals
                };
                let c = engine::checkpoint::Checkpoint::capture(&s.app, totals);
                py.detach(|| c.write(&checkpoint))
                    .map_err(|e| e.to_string())
            })
        })?;
        written.map_err(RunError::new_err)?;
        talus2d::files::write_atomic(&scenario, text.as_bytes())
            .map_err(|e| compute::os_error(format!("cannot write {}", scenario.display()), &e))
    }

    fn __repr__(&mut self) -> PyResult<String> {
        let dim = self.dim();
        let (grains, time, settling) = self.query(|state| {
            with_dim!(state, |_engine, s| (
                s.app.grain_count(),
                s.app.resources.clock.time_to_print(),
                !s.begun
            ))
        })?;
        let when = if settling { " (settling)" } else { "" };
        Ok(format!(
            "<talus.Simulation {dim}D {:?}: {grains} grains, t = {time} s{when}>",
            self.scenario.path.display().to_string()
        ))
    }
}

impl Simulation {
    /// The frame of the state now in `style`.
    fn image(&mut self, py: Python<'_>, style: FrameStyle) -> PyResult<talus_render::RgbaImage> {
        let key = FrameStyle {
            color: Default::default(),
            ..style
        };
        let (snapshot, framing) = self.query(|state| {
            with_dim!(state, |engine, s| {
                let snapshot = engine::snapshot::capture(&s.app);
                let framing = match &s.framing {
                    Some((k, framing)) if *k == key => framing.clone(),
                    _ => {
                        let first = s.first.as_ref().unwrap_or(&snapshot);
                        let framing = frame::framing(first, &style);
                        s.framing = Some((key, framing.clone()));
                        framing
                    }
                };
                (snapshot, framing)
            })
        })?;
        frame::render(py, &snapshot, &framing, &style)
    }
}
