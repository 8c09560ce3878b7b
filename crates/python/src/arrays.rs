//! The state as dicts of numpy arrays: a row per grain, contact, bridge or wall; vectors with
//! `dim` columns.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use talus_snapshot::Snapshot;

/// A numpy column of `values`.
pub(crate) fn column<'py, T: numpy::Element>(py: Python<'py>, values: Vec<T>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, values).into_any()
}

/// An `n x dim` numpy array of the first `dim` coordinates of each of `rows`.
pub(crate) fn vectors<'py>(
    py: Python<'py>,
    rows: impl IntoIterator<Item = [f64; 3]>,
    dim: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let mut data = Vec::new();
    for row in rows {
        data.extend_from_slice(&row[..dim]);
    }
    let n = data.len() / dim;
    Ok(PyArray1::from_vec(py, data).reshape([n, dim])?.into_any())
}

/// Angular velocities: a column in 2D (about z), `n x 3` in 3D.
pub(crate) fn angular<'py>(
    py: Python<'py>,
    rows: impl IntoIterator<Item = [f64; 3]>,
    dim: usize,
) -> PyResult<Bound<'py, PyAny>> {
    if dim == 2 {
        Ok(column(py, rows.into_iter().map(|w| w[2]).collect()))
    } else {
        vectors(py, rows, 3)
    }
}

/// The ids of bodies as an int64 column.
pub(crate) fn ids<'py>(py: Python<'py>, ids: impl IntoIterator<Item = u32>) -> Bound<'py, PyAny> {
    column(py, ids.into_iter().map(i64::from).collect())
}

/// What `Simulation.grains()` returns, of `snapshot`'s grains in id order.
pub(crate) fn grains<'py>(py: Python<'py>, snapshot: &Snapshot) -> PyResult<Bound<'py, PyDict>> {
    let (g, dim) = (&snapshot.grains, snapshot.dim);
    let dict = PyDict::new(py);
    dict.set_item("id", ids(py, g.iter().map(|g| g.id)))?;
    dict.set_item("position", vectors(py, g.iter().map(|g| g.position), dim)?)?;
    dict.set_item("velocity", vectors(py, g.iter().map(|g| g.velocity), dim)?)?;
    let w = g.iter().map(|g| g.angular_velocity);
    dict.set_item("angular_velocity", angular(py, w, dim)?)?;
    dict.set_item("radius", column(py, g.iter().map(|g| g.radius).collect()))?;
    dict.set_item("mass", column(py, g.iter().map(|g| g.mass).collect()))?;
    dict.set_item("wet", column(py, g.iter().map(|g| g.wet).collect()))?;
    dict.set_item("origin", vectors(py, g.iter().map(|g| g.origin), dim)?)?;
    dict.set_item("fixed", column(py, g.iter().map(|g| g.fixed).collect()))?;
    Ok(dict)
}

/// Contacts as columns: what `Simulation.contacts()` returns.
#[derive(Default)]
pub(crate) struct Contacts {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    pub wall: Vec<bool>,
    pub point: Vec<[f64; 3]>,
    pub normal: Vec<[f64; 3]>,
    pub normal_force: Vec<f64>,
    /// NaN where it is not known (a stored snapshot keeps only the normal force).
    pub tangential_force: Vec<[f64; 3]>,
}

impl Contacts {
    /// The force-carrying contacts of `snapshot`, without their tangential force.
    pub(crate) fn of_snapshot(snapshot: &Snapshot) -> Contacts {
        let mut rows = Contacts::default();
        for c in &snapshot.contacts {
            rows.i.push(c.i);
            rows.j.push(c.j);
            rows.wall.push(c.wall);
            rows.point.push(c.point);
            rows.normal.push(c.normal);
            rows.normal_force.push(c.normal_force);
            rows.tangential_force.push([f64::NAN; 3]);
        }
        rows
    }

    pub(crate) fn into_dict(self, py: Python<'_>, dim: usize) -> PyResult<Bound<'_, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("i", ids(py, self.i))?;
        dict.set_item("j", ids(py, self.j))?;
        dict.set_item("wall", column(py, self.wall))?;
        dict.set_item("point", vectors(py, self.point, dim)?)?;
        dict.set_item("normal", vectors(py, self.normal, dim)?)?;
        dict.set_item("normal_force", column(py, self.normal_force))?;
        dict.set_item("tangential_force", vectors(py, self.tangential_force, dim)?)?;
        Ok(dict)
    }
}

/// The walls' outlines: a list of `k x 2 x dim` arrays (segments), one per wall.
pub(crate) fn outlines<'py>(py: Python<'py>, snapshot: &Snapshot) -> PyResult<Bound<'py, PyList>> {
    let dim = snapshot.dim;
    let list = PyList::empty(py);
    for w in &snapshot.walls {
        let mut data = Vec::with_capacity(w.outline.len() * 2 * dim);
        for [a, b] in &w.outline {
            data.extend_from_slice(&a[..dim]);
            data.extend_from_slice(&b[..dim]);
        }
        list.append(PyArray1::from_vec(py, data).reshape([w.outline.len(), 2, dim])?)?;
    }
    Ok(list)
}

/// What `read_run(...).snapshots[k]` is: the grains' dict plus `time`, `step`, `contacts`,
/// `bridges` and `walls`.
pub(crate) fn snapshot<'py>(py: Python<'py>, snapshot: &Snapshot) -> PyResult<Bound<'py, PyDict>> {
    let dim = snapshot.dim;
    let dict = grains(py, snapshot)?;
    dict.set_item("time", snapshot.time)?;
    dict.set_item("step", snapshot.step)?;
    dict.set_item(
        "contacts",
        Contacts::of_snapshot(snapshot).into_dict(py, dim)?,
    )?;
    let pairs: Vec<i64> = (snapshot.bridges.iter().flatten())
        .map(|&id| i64::from(id))
        .collect();
    let n = pairs.len() / 2;
    dict.set_item("bridges", PyArray1::from_vec(py, pairs).reshape([n, 2])?)?;
    let walls = PyDict::new(py);
    walls.set_item("id", ids(py, snapshot.walls.iter().map(|w| w.id)))?;
    let v = snapshot.walls.iter().map(|w| w.velocity);
    walls.set_item("velocity", vectors(py, v, dim)?)?;
    walls.set_item("outline", outlines(py, snapshot)?)?;
    dict.set_item("walls", walls)?;
    Ok(dict)
}

/// `json.loads(text)`.
pub(crate) fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}
