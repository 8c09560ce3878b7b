//! Run folders: `talus.run`, the command line's `talus run` into one, and `talus.read_run`,
//! which reads one back (its series, summary, scenario and snapshots).

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use pyo3::exceptions::{PyIndexError, PyKeyboardInterrupt};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use talus_cli::{RunOptions, Start};
use talus_snapshot::run_folder as names;

use crate::compute::{self, Computed, compute, guard};
use crate::scenario::Scenario;
use crate::{RunError, ScenarioError, arrays};

/// Whether the command line's error `e` is the scenario's (a value its checks refuse).
fn is_scenario_error(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause.is::<talus2d::scenario::ScenarioError>()
            || cause.is::<talus3d::scenario::ScenarioError>()
            || matches!(
                cause.downcast_ref::<talus2d::output::RunError>(),
                Some(talus2d::output::RunError::Scenario(_))
            )
            || matches!(
                cause.downcast_ref::<talus3d::output::RunError>(),
                Some(talus3d::output::RunError::Scenario(_))
            )
    })
}

/// Sets the signal every run of this process stops at (0: none).
fn set_interrupt(signal: usize) {
    talus2d::output::interrupt_flag().store(signal, Ordering::Relaxed);
    talus3d::output::interrupt_flag().store(signal, Ordering::Relaxed);
}

/// Runs the scenario file at `path` into the run folder `out` (None: `runs/<name>`, as
/// `talus run` names it) as `talus run` does: `series.csv`, `summary.json`, the snapshots,
/// VTK files, frames, figures and plots (`render=False`: the data only, as `--no-render`),
/// on `threads` threads (None: one per core). A folder that holds an earlier run is refused
/// unless `force` (its outputs are then removed first). Returns the run folder, read by
/// `read_run`.
///
/// Raises `ScenarioError` for a scenario the checks refuse (nothing is written then),
/// `RunError` for a run that cannot go on. Ctrl-C stops the run at the end of its current
/// step with its checkpoint and summary written (`talus run --resume` goes on with it) and
/// raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (path, out = None, threads = None, *, render = true, force = false))]
pub(crate) fn run(
    py: Python<'_>,
    path: PathBuf,
    out: Option<PathBuf>,
    threads: Option<usize>,
    render: bool,
    force: bool,
) -> PyResult<Run> {
    // the scenario's own errors first, as `talus run` gives them
    let scenario = Scenario::read(&path)?;
    let out = out.unwrap_or_else(|| {
        let name = path.file_stem().unwrap_or("run".as_ref());
        Path::new("runs").join(name)
    });
    let pool = compute::pool(threads)?;
    let options = RunOptions::default();
    let start = if force { Start::Replace } else { Start::New };
    let text = &scenario.text;
    let work = compute(
        py,
        &pool,
        |_| {
            if render {
                talus_cli::run_scenario(&path, text, &out, &options, start).map(drop)
            } else {
                talus_cli::run_data(&path, text, &out, &options, start)
            }
        },
        || set_interrupt(2),
        |_| {},
    );
    let Computed { result, interrupt } = work?;
    if let Some(raised) = interrupt {
        set_interrupt(0);
        let message = match result {
            Err(e) => format!("{e:#}"),
            Ok(()) => format!("the run had ended: {} holds it", out.display()),
        };
        return Err(compute::interrupted(py, raised, message));
    }
    match result {
        Ok(()) => read(py, &out),
        Err(e) if is_scenario_error(&e) => Err(ScenarioError::new_err(format!("{e:#}"))),
        Err(e) if talus_cli::exit_code(&e) > 128 => {
            // another program's signal handler set the flag
            Err(PyKeyboardInterrupt::new_err(format!("{e:#}")))
        }
        Err(e) => Err(RunError::new_err(format!("{e:#}"))),
    }
}

/// Reads the run folder `folder` that `talus run` (or `talus.run`) wrote: its `series`
/// (`series.csv` as a dict of numpy columns), `summary` (`summary.json` as a dict, None
/// before the run stopped), `scenario` (its `scenario.toml`) and `snapshots` (the stored
/// states, each read when it is asked for).
#[pyfunction]
pub(crate) fn read_run(py: Python<'_>, folder: PathBuf) -> PyResult<Run> {
    read(py, &folder)
}

fn read(py: Python<'_>, folder: &Path) -> PyResult<Run> {
    let scenario_file = folder.join(talus_cli::measure::SCENARIO);
    if !scenario_file.is_file() {
        return Err(RunError::new_err(format!(
            "{} is not a run folder: it has no {} (`talus run` keeps the scenario there)",
            folder.display(),
            talus_cli::measure::SCENARIO
        )));
    }
    let scenario = Scenario::read(&scenario_file)?;
    let series = read_series(py, &folder.join(names::SERIES))?;
    let summary_file = folder.join(names::SUMMARY);
    let summary = match std::fs::read_to_string(&summary_file) {
        Ok(text) => arrays::json(py, &text)?.unbind(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => py.None(),
        Err(e) => {
            return Err(compute::os_error(
                format!("cannot read {}", summary_file.display()),
                &e,
            ));
        }
    };
    let paths = match talus_cli::store::list(folder) {
        Ok(list) => list.into_iter().map(|(_, path)| path).collect(),
        // a run without snapshots (`--snapshots none` and killed, or not started)
        Err(_) => Vec::new(),
    };
    Ok(Run {
        folder: folder.to_owned(),
        series: series.unbind(),
        summary,
        scenario: Py::new(py, scenario)?,
        snapshots: Py::new(py, Snapshots { paths })?,
    })
}

/// `series.csv` as a dict of float64 columns, empty where there is none.
fn read_series<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    if !path.is_file() {
        return Ok(dict);
    }
    let bad = |e: csv::Error| RunError::new_err(format!("{}: {e}", path.display()));
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(bad)?;
    let names: Vec<String> = reader
        .headers()
        .map_err(bad)?
        .iter()
        .map(String::from)
        .collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for row in reader.records() {
        let row = row.map_err(bad)?;
        // a row torn by a killed run is left out
        if row.len() != names.len() {
            continue;
        }
        for (column, cell) in columns.iter_mut().zip(row.iter()) {
            column.push(cell.trim().parse().unwrap_or(f64::NAN));
        }
    }
    for (name, column) in names.iter().zip(columns) {
        dict.set_item(name, arrays::column(py, column))?;
    }
    Ok(dict)
}

/// A run folder, as `read_run` reads it.
#[pyclass(module = "talus", frozen)]
pub struct Run {
    /// The run folder.
    #[pyo3(get)]
    folder: PathBuf,
    /// `series.csv`: a row at t = 0, then one per output interval, as a dict of numpy columns
    /// (`time_s`, `kinetic_energy_j`, `contacts`, ..., the angles, `height_m`, ...).
    #[pyo3(get)]
    series: Py<PyDict>,
    /// `summary.json` as a dict (`status`, `final`, `perf`...), None where the run has none.
    #[pyo3(get)]
    summary: Py<PyAny>,
    /// The scenario the run kept (`scenario.toml`).
    #[pyo3(get)]
    scenario: Py<Scenario>,
    /// The stored states, in time order: each a dict of the arrays `Simulation.grains()`
    /// returns, plus `time`, `step`, `contacts` (as `Simulation.contacts()`, the tangential
    /// force NaN: a snapshot does not keep it), `bridges` (pairs of ids) and `walls`.
    #[pyo3(get)]
    snapshots: Py<Snapshots>,
}

#[pymethods]
impl Run {
    fn __repr__(&self, py: Python<'_>) -> String {
        let unfinished = if self.summary.is_none(py) {
            ", no summary"
        } else {
            ""
        };
        format!(
            "<talus.Run {:?}: {} snapshots{unfinished}>",
            self.folder.display().to_string(),
            self.snapshots.get().paths.len(),
        )
    }
}

/// The snapshots of a run folder: a sequence whose items are read from their files when
/// they are asked for (`run.snapshots[-1]`, `for s in run.snapshots`).
#[pyclass(module = "talus", frozen, sequence)]
pub struct Snapshots {
    paths: Vec<PathBuf>,
}

#[pymethods]
impl Snapshots {
    fn __len__(&self) -> usize {
        self.paths.len()
    }

    fn __getitem__<'py>(&self, py: Python<'py>, index: isize) -> PyResult<Bound<'py, PyDict>> {
        let n = self.paths.len() as isize;
        let k = if index < 0 { index + n } else { index };
        if !(0..n).contains(&k) {
            return Err(PyIndexError::new_err(format!(
                "snapshot {index} of a run with {n}"
            )));
        }
        let path = &self.paths[k as usize];
        let snapshot = py
            .detach(|| guard(|| talus_cli::store::read(path)))?
            .map_err(|e| RunError::new_err(format!("{e:#}")))?;
        arrays::snapshot(py, &snapshot)
    }

    fn __iter__(slf: Py<Self>) -> SnapshotIter {
        SnapshotIter {
            snapshots: slf,
            next: 0,
        }
    }

    /// The snapshots' files, in time order.
    #[getter]
    fn paths(&self) -> Vec<PathBuf> {
        self.paths.clone()
    }

    fn __repr__(&self) -> String {
        format!("<talus.Snapshots: {}>", self.paths.len())
    }
}

/// An iterator over a run's snapshots.
#[pyclass(module = "talus")]
pub struct SnapshotIter {
    snapshots: Py<Snapshots>,
    next: usize,
}

#[pymethods]
impl SnapshotIter {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let snapshots = self.snapshots.get();
        if self.next >= snapshots.paths.len() {
            return Ok(None);
        }
        self.next += 1;
        snapshots.__getitem__(py, self.next as isize - 1).map(Some)
    }
}
