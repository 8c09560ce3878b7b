//! Helpers the commands share: reading a file, naming a run folder, a progress bar.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

/// The text of the file at `path`; not UTF-8, the error names the file and the line.
pub(crate) fn read(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(talus2d::scenario::decode(bytes, path)?)
}

/// `runs/<scenario name>`, where every command writes unless told otherwise.
pub(crate) fn default_out(path: &Path) -> PathBuf {
    folder_of(Path::new("runs"), path)
}

/// `root/<scenario name>` for the scenario at `path`.
pub(crate) fn folder_of(root: &Path, path: &Path) -> PathBuf {
    root.join(path.file_stem().unwrap_or("run".as_ref()))
}

pub(crate) fn progress_bar(length: u64, template: &str) -> ProgressBar {
    let bar = ProgressBar::new(length);
    bar.set_style(ProgressStyle::with_template(template).expect("a valid template"));
    bar
}

/// `work(k)` for every `k` in `0..n`, at most `jobs` at once, each on a scoped thread that
/// `start` first prepares (a thread pool of its own, say): the results in the order of `k`.
pub(crate) fn at_most<S, R: Send>(
    n: usize,
    jobs: usize,
    start: impl Fn() -> S + Sync,
    work: impl Fn(&S, usize) -> R + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, n.max(1)) {
            scope.spawn(|| {
                let state = start();
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= n {
                        break;
                    }
                    let result = work(&state, k);
                    results.lock().expect("no worker panics")[k] = Some(result);
                }
            });
        }
    });
    let results = results.into_inner().expect("no worker panics");
    results
        .into_iter()
        .map(|r| r.expect("every k ran"))
        .collect()
}
