//! The engine's work, done with the GIL released on a thread pool of its own while the
//! calling thread watches for Ctrl-C; and the guard that keeps a Rust panic from reaching
//! Python.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyKeyboardInterrupt, PyOSError, PyPermissionError,
    PyValueError,
};
use pyo3::prelude::*;

use crate::RunError;

/// How often the calling thread looks for a signal while the work runs.
const POLL: Duration = Duration::from_millis(20);

/// Work that ended: its result, and the exception a signal raised meanwhile (Python's
/// `KeyboardInterrupt` for Ctrl-C), after which the work was asked to stop.
pub(crate) struct Computed<R> {
    pub result: R,
    pub interrupt: Option<PyErr>,
}

/// A panic of the engine: the state it worked on is not known any more.
pub(crate) struct Panicked(pub String);

impl From<Panicked> for PyErr {
    fn from(p: Panicked) -> PyErr {
        RunError::new_err(p.0)
    }
}

/// Runs `job` on `pool` with the GIL released. The calling thread looks for signals every
/// 20 ms (only Python's main thread sees them): when a handler raises, `stop` is set for the
/// job to stop at the end of its current step, `on_stop` is called, and the exception is kept
/// for the caller to raise once the job has returned. `tick` is called with the GIL at each
/// look (a progress display). A panic of the job comes back as [`Panicked`].
pub(crate) fn compute<R: Send>(
    py: Python<'_>,
    pool: &rayon::ThreadPool,
    job: impl FnOnce(&AtomicBool) -> R + Send,
    on_stop: impl Fn() + Send + Sync,
    mut tick: impl FnMut(Python<'_>) + Send,
) -> Result<Computed<R>, Panicked> {
    py.detach(|| {
        let stop = AtomicBool::new(false);
        let stop = &stop;
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel::<()>();
            let worker = scope.spawn(move || {
                let result = catch_unwind(AssertUnwindSafe(|| pool.install(|| job(stop))));
                // the receiver lives until the join below
                let _ = done.send(());
                result
            });
            let mut interrupt = None;
            while let Err(RecvTimeoutError::Timeout) = finished.recv_timeout(POLL) {
                Python::attach(|py| {
                    if interrupt.is_none()
                        && let Err(e) = py.check_signals()
                    {
                        stop.store(true, Ordering::Relaxed);
                        on_stop();
                        interrupt = Some(e);
                    }
                    tick(py);
                });
            }
            match worker.join() {
                Ok(Ok(result)) => Ok(Computed { result, interrupt }),
                Ok(Err(panic)) | Err(panic) => Err(Panicked(panic_message(panic.as_ref()))),
            }
        })
    })
}

/// `f()`, a panic in it turned into [`Panicked`].
pub(crate) fn guard<T>(f: impl FnOnce() -> T) -> Result<T, Panicked> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|panic| Panicked(panic_message(panic.as_ref())))
}

fn panic_message(panic: &(dyn Any + Send)) -> String {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".to_owned());
    format!("internal error of talus (please report it, with the scenario): {what}")
}

/// A thread pool of `threads` threads (`None`: one per core, or `RAYON_NUM_THREADS`).
pub(crate) fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(PyValueError::new_err(
            "threads: must be at least 1 (None: one per core)",
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .thread_name(|k| format!("talus-{k}"))
        .build()
        .map_err(|e| RunError::new_err(format!("cannot start the threads: {e}")))
}

/// The exception to raise for an interrupted piece of work: a `KeyboardInterrupt` with
/// `message` (what became of the run) in place of Python's bare one; any other exception a
/// signal handler raised, as it is.
pub(crate) fn interrupted(py: Python<'_>, raised: PyErr, message: String) -> PyErr {
    if raised.is_instance_of::<PyKeyboardInterrupt>(py) {
        PyKeyboardInterrupt::new_err(message)
    } else {
        raised
    }
}

/// The Python exception of an I/O error on `path`: `FileNotFoundError` and its kin.
pub(crate) fn os_error(what: String, e: &std::io::Error) -> PyErr {
    let message = format!("{what}: {e}");
    match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        std::io::ErrorKind::IsADirectory => PyIsADirectoryError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}
