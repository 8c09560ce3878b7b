//! Frames of a state as RGBA numpy arrays and PNG files, drawn by the command line's frames
//! (`talus run`'s colours, views, scale bar and time stamp) on one off-screen renderer per
//! process.

use std::path::Path;
use std::sync::Mutex;

use clap::ValueEnum;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use talus_cli::frames::{ColorMode, FrameStyle, Framing, View};
use talus_render::{Renderer, RgbaImage};
use talus_snapshot::Snapshot;

use crate::RunError;
use crate::compute::guard;

/// The process's renderer, made at the first frame.
static RENDERER: Mutex<Option<Renderer>> = Mutex::new(None);

/// The style of `frame(width, height, colour, view, force_scale)`, checked as `talus run
/// --size --color --view --force-scale` checks it.
pub(crate) fn style(
    width: u32,
    height: u32,
    colour: &str,
    view: &str,
    force_scale: Option<f64>,
) -> PyResult<FrameStyle> {
    if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
        return Err(PyValueError::new_err(format!(
            "{width}x{height}: each side must be 16 to 8192 pixels"
        )));
    }
    if force_scale.is_some_and(|f| !(f.is_finite() && f > 0.0)) {
        return Err(PyValueError::new_err(
            "force_scale: a force in newtons, finite and positive (None: the mean contact \
             force of the first state)",
        ));
    }
    Ok(FrameStyle {
        color: choice::<ColorMode>("colour", colour)?,
        size: (width, height),
        view: choice::<View>("view", view)?,
        force_scale,
    })
}

/// The value of `E` named `name` (as the command line spells it).
fn choice<E: ValueEnum>(what: &str, name: &str) -> PyResult<E> {
    E::from_str(name, true).map_err(|_| {
        let names: Vec<String> = E::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|v| format!("{:?}", v.get_name()))
            .collect();
        PyValueError::new_err(format!("{what}: {name:?} is none of {}", names.join(", ")))
    })
}

/// The framing a frame of `style` uses: fixed by `first`, the state the experiment started
/// from, so that frames of one simulation share their camera (as a run's frames do).
pub(crate) fn framing(first: &Snapshot, style: &FrameStyle) -> Framing {
    Framing::new(first, style)
}

/// `snapshot` drawn with `framing` as `style` says, with the GIL released.
pub(crate) fn render(
    py: Python<'_>,
    snapshot: &Snapshot,
    framing: &Framing,
    style: &FrameStyle,
) -> PyResult<RgbaImage> {
    quiet_headless_vulkan(py)?;
    py.detach(|| {
        guard(|| {
            let mut renderer = RENDERER
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if renderer.is_none() {
                *renderer = Some(Renderer::new().map_err(|e| format!("cannot render: {e}"))?);
            }
            let frame = talus_cli::frames::frame(snapshot, framing, style);
            match renderer.as_mut() {
                Some(r) => r.render(&frame).map_err(|e| format!("cannot render: {e}")),
                None => Err("cannot render: no renderer".to_owned()),
            }
        })
    })?
    .map_err(RunError::new_err)
}

/// `image` as an `height x width x 4` array of `uint8` (RGBA), as matplotlib's `imshow` takes.
pub(crate) fn to_array<'py>(py: Python<'py>, image: RgbaImage) -> PyResult<Bound<'py, PyAny>> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    Ok(PyArray1::from_vec(py, image.into_raw())
        .reshape([h, w, 4])?
        .into_any())
}

/// Writes `image` as a PNG file at `path`.
pub(crate) fn save(py: Python<'_>, image: &RgbaImage, path: &Path) -> PyResult<()> {
    py.detach(|| talus_cli::store::save_png(image, path))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{e:#}")))
}

/// Mesa's Vulkan drivers print an error line when the renderer starts on a headless machine
/// without `XDG_RUNTIME_DIR`: it is pointed at the temporary folder where unset, as the
/// `talus` command does (through Python's `os.environ`).
fn quiet_headless_vulkan(py: Python<'_>) -> PyResult<()> {
    let os = py.import("os")?;
    let temp = py.import("tempfile")?.call_method0("gettempdir")?;
    os.getattr("environ")?
        .call_method1("setdefault", ("XDG_RUNTIME_DIR", temp))?;
    Ok(())
}
