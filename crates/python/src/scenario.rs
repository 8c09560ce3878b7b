//! `talus.Scenario`: a scenario file's text, parsed by the engine of its `dim`, changed key by
//! key as `talus sweep --set` changes it.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString, PyTuple};
use talus_cli::engine::Scenario as Engine;

use crate::ScenarioError;
use crate::compute::{guard, os_error};

/// A scenario: what to simulate, as the command line reads it from a TOML file.
///
/// Read one with `Scenario.load(path)` or `Scenario.from_toml(text)`; every key is checked as
/// `talus run` checks it, and an error raises `ScenarioError` naming the file, the key and
/// its line. `set(key, value)` changes a key (the dotted keys of `talus sweep --set`), and
/// `to_toml()` gives the text back, to write a file `talus run` runs.
#[pyclass(module = "talus")]
#[derive(Clone)]
pub struct Scenario {
    /// The file it was read from (or the name given to its text), as errors name it.
    pub(crate) path: PathBuf,
    /// Its TOML text: the file's, or the text of its table after a `set`.
    pub(crate) text: String,
    /// Parsed by the engine of its dimension.
    pub(crate) engine: Engine,
}

impl Scenario {
    /// Parses `text`, named `path` in errors.
    pub(crate) fn parse(path: &Path, text: String) -> PyResult<Scenario> {
        let engine = guard(|| Engine::parse(path, &text))?
            .map_err(|e| ScenarioError::new_err(format!("{e:#}")))?;
        Ok(Scenario {
            path: path.to_owned(),
            text,
            engine,
        })
    }

    /// Reads and parses the file at `path`.
    pub(crate) fn read(path: &Path) -> PyResult<Scenario> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| os_error(format!("cannot read {}", path.display()), &e))?;
        Scenario::parse(path, text)
    }

    /// A `Scenario`, or the path of a scenario file, as a function's argument.
    pub(crate) fn from_arg(arg: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        if let Ok(scenario) = arg.cast::<Scenario>() {
            return Ok(scenario.borrow().clone());
        }
        match arg.extract::<PathBuf>() {
            Ok(path) => Scenario::read(&path),
            Err(_) => Err(PyTypeError::new_err(format!(
                "a talus.Scenario or the path of a scenario file, not {}",
                arg.get_type().name()?
            ))),
        }
    }

    /// The TOML table of its text.
    fn table(&self) -> PyResult<toml::Table> {
        self.text
            .parse::<toml::Table>()
            .map_err(|e| ScenarioError::new_err(format!("{}: {}", self.path.display(), e)))
    }

    pub(crate) fn dimension(&self) -> usize {
        self.engine.dim()
    }
}

#[pymethods]
impl Scenario {
    /// Reads the scenario file at `path` (a `str` or a `pathlib.Path`).
    ///
    /// Raises `ScenarioError` for a file that is not a scenario (the message names the file,
    /// the key and its line), `FileNotFoundError` for a missing one.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Scenario> {
        Scenario::read(&path)
    }

    /// Parses the TOML `text` of a scenario; `name` stands for the file in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_toml(text: String, name: &str) -> PyResult<Scenario> {
        Scenario::parse(Path::new(name), text)
    }

    /// Sets the key at the dotted path `key` to `value`, as `talus sweep --set KEY=VALUE`
    /// does: table keys and array entries by number (`"solver.displacement_tol"`,
    /// `"friction.0.mu"`, `"wall.1.lift.start"`), or the aliases `"mu"` (`default_friction`)
    /// and `"mu_r"` (`default_rolling_resistance`). An optional key the file lacks is added;
    /// an integer stands for a float where the key holds one. `value` is a number, a bool, a
    /// string, a list (or numpy array) or a dict.
    ///
    /// Raises `ScenarioError` for a key that is neither in the file nor an optional key of
    /// the format, or a value the scenario's parser refuses; the scenario is then unchanged.
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let file = self.path.display().to_string();
        let name = key.trim();
        if name.is_empty() || name.split('.').any(str::is_empty) {
            return Err(ScenarioError::new_err(format!(
                "{file}: set {key:?}: not a dotted key"
            )));
        }
        let path = talus_cli::sweep::ALIASES
            .iter()
            .find(|(alias, _)| *alias == name)
            .map_or(name, |(_, path)| path);
        let value = to_toml(value)?;
        let mut doc = toml::Value::Table(self.table()?);
        let existed = talus_cli::sweep::set(&mut doc, path, &value)
            .map_err(|e| ScenarioError::new_err(format!("{file}: set {name}: {e}")))?;
        let text = toml::to_string(&doc)
            .map_err(|e| ScenarioError::new_err(format!("{file}: set {name}: {e}")))?;
        let engine = guard(|| Engine::parse(&self.path, &text))?.map_err(|e| {
            ScenarioError::new_err(if existed {
                format!("set {name}: {e:#}")
            } else {
                format!(
                    "{file}: set {name}: `{path}` is not a key of the scenario nor an optional \
                     one ({e:#})"
                )
            })
        })?;
        self.text = text;
        self.engine = engine;
        Ok(())
    }

    /// The value at the dotted path `key` (the keys of `set`), as Python values.
    ///
    /// Raises `KeyError` where the scenario has no such key (a default is not shown).
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let name = key.trim();
        let path = talus_cli::sweep::ALIASES
            .iter()
            .find(|(alias, _)| *alias == name)
            .map_or(name, |(_, path)| path);
        let table = self.table()?;
        let mut node = None::<&toml::Value>;
        for part in path.split('.') {
            let next = match node {
                None => table.get(part),
                Some(toml::Value::Table(t)) => t.get(part),
                Some(toml::Value::Array(a)) => part.parse::<usize>().ok().and_then(|k| a.get(k)),
                Some(_) => None,
            };
            node = Some(next.ok_or_else(|| PyKeyError::new_err(key.to_owned()))?);
        }
        match node {
            Some(value) => to_python(py, value),
            None => Err(PyKeyError::new_err(key.to_owned())),
        }
    }

    /// The scenario as TOML text: the file's own text until a `set` changes it, then its
    /// table written anew (comments dropped). `talus run` of a file holding it runs the same
    /// simulation.
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    /// A copy, to `set` keys of without changing this one.
    fn copy(&self) -> Scenario {
        self.clone()
    }

    fn __copy__(&self) -> Scenario {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Scenario {
        self.clone()
    }

    /// The number of dimensions, 2 or 3.
    #[getter]
    fn dim(&self) -> usize {
        self.dimension()
    }

    /// The file it was read from, or the name given to its text.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "talus.Scenario({:?}, dim={})",
            self.path.display().to_string(),
            self.dimension()
        )
    }
}

/// A Python value as a TOML value.
fn to_toml(value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    // ints and numpy's integers (a float is not taken for an int)
    if let Ok(i) = value.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = value.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("a table's keys are strings"))?;
            table.insert(key, to_toml(&v)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .map(|item| to_toml(&item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // a numpy array or scalar of another type
    if value.hasattr("tolist")? {
        let plain = value.call_method0("tolist")?;
        if !plain.is(value) {
            return to_toml(&plain);
        }
    }
    Err(PyTypeError::new_err(format!(
        "a scenario value is a number, bool, string, list or dict, not {}",
        value.get_type().name()?
    )))
}

/// A TOML value as a Python value.
fn to_python<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (k, v) in table {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any()
        }
    })
}
