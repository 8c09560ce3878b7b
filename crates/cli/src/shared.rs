//! Helpers the commands share: reading a file, naming a run folder, a progress bar.

use std::path::{Path, PathBuf};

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
