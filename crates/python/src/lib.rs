//! The Python package `talus`: scenarios, simulations of either dimension and run folders,
//! with numpy arrays, on the engine's public API and the command line's library (`talus run`'s
//! run folders, frames and parameter keys are the command line's own).
//!
//! The module is made of [`scenario`] (`talus.Scenario`), [`simulation`]
//! (`talus.Simulation`), [`run_folder`] (`talus.run`, `talus.read_run`), [`arrays`] (the
//! dicts of numpy arrays), [`frame`] (the off-screen renderer) and [`compute`] (the engine's
//! work with the GIL released, Ctrl-C and panics).

mod arrays;
mod compute;
mod frame;
mod run_folder;
mod scenario;
mod simulation;

use pyo3::prelude::*;

pyo3::create_exception!(
    talus,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "A scenario that cannot be read or built: the message is the command line's, naming the \
     file, the key's full path and its line (`pile.toml: grains[0].fill.count (line 18): ...`)."
);

pyo3::create_exception!(
    talus,
    RunError,
    pyo3::exceptions::PyRuntimeError,
    "A run that cannot go on: a deposit that does not settle, a broken checkpoint, a run \
     folder that holds an earlier run, an output that cannot be written, an internal error."
);

/// talus: Non-Smooth Contact Dynamics of dry and wet granular piles, in 2D and 3D.
///
/// A scenario file (TOML, the command line's) is read with `Scenario.load(path)`, changed
/// with `scenario.set(key, value)`, and simulated with `Simulation(scenario)`: `settle()`,
/// `step(n)`, `run(until)`, then `grains()`, `contacts()`, `measure()`, `summary()` and
/// `frame()` read the state as numpy arrays and dicts. `run(path)` is `talus run` into a run
/// folder, and `read_run(folder)` reads one back (series, summary, snapshots).
///
/// Lengths are in metres, times in seconds, forces in newtons; vectors have `dim`
/// components (the height along y in 2D, along z in 3D).
#[pymodule]
#[pyo3(name = "talus")]
fn talus_python(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<run_folder::Run>()?;
    m.add_class::<run_folder::Snapshots>()?;
    m.add_function(wrap_pyfunction!(run_folder::run, m)?)?;
    m.add_function(wrap_pyfunction!(run_folder::read_run, m)?)?;
    // what `from talus import *` gives (and what maturin's package of the module re-exports)
    let names = [
        "__version__",
        "ScenarioError",
        "RunError",
        "Scenario",
        "Simulation",
        "Run",
        "Snapshots",
        "run",
        "read_run",
    ];
    m.add("__all__", names.to_vec())?;
    Ok(())
}
