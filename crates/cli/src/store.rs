//! The files of a run folder that frames are made from and written to:
//! `snapshots/snapshot_NNNNN.json` (compact JSON, one per output interval) and
//! `frames/frame_NNNNN.png`, numbered alike.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use talus_snapshot::Snapshot;

/// The snapshots' folder in a run folder.
pub const SNAPSHOTS: &str = "snapshots";
/// The frames' folder in a run folder.
pub const FRAMES: &str = "frames";

/// A stored snapshot: its number, its file and its simulated time (s).
#[derive(Clone, Debug, PartialEq)]
pub struct Stored {
    /// The number `NNNNN` of its file (and of its frame).
    pub index: u32,
    /// The snapshot file.
    pub path: PathBuf,
    /// Simulated time (s).
    pub time: f64,
}

/// The path of snapshot `index` in `rundir`.
pub fn snapshot_path(rundir: &Path, index: u32) -> PathBuf {
    rundir
        .join(SNAPSHOTS)
        .join(format!("snapshot_{index:05}.json"))
}

/// The path of frame `index` in `rundir`.
pub fn frame_path(rundir: &Path, index: u32) -> PathBuf {
    rundir.join(FRAMES).join(format!("frame_{index:05}.png"))
}

/// Writes `snapshot` as snapshot `index` of `rundir`, through a temporary file and a rename.
pub fn write(rundir: &Path, index: u32, snapshot: &Snapshot) -> Result<PathBuf> {
    let path = snapshot_path(rundir, index);
    let json = serde_json::to_vec(snapshot).context("cannot encode a snapshot")?;
    write_atomic(&path, &json)?;
    Ok(path)
}

/// Writes `bytes` to `path` through a temporary file and a rename, naming the file on failure.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    talus2d::output::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Reads a snapshot file.
pub fn read(path: &Path) -> Result<Snapshot> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: not a talus snapshot", path.display()))
}

/// The snapshots of `rundir` with their numbers, in order.
pub fn list(rundir: &Path) -> Result<Vec<(u32, PathBuf)>> {
    if !rundir.is_dir() {
        bail!("{}: no such run folder", rundir.display());
    }
    let dir = rundir.join(SNAPSHOTS);
    let mut found = numbered(&dir, "snapshot_", ".json")?;
    if found.is_empty() {
        bail!(
            "{}: no snapshots (snapshot_NNNNN.json); `talus run` writes them",
            dir.display()
        );
    }
    found.sort();
    Ok(found)
}

/// Removes the snapshots of an earlier run in `rundir`, so that a new run never mixes with
/// them.
pub fn clear_snapshots(rundir: &Path) -> Result<()> {
    clear_numbered(&rundir.join(SNAPSHOTS), "snapshot_", ".json")
}

/// Removes the frames in `rundir` and the files `names`, where they exist.
pub fn clear_images(rundir: &Path, names: &[&str]) -> Result<()> {
    clear_numbered(&rundir.join(FRAMES), "frame_", ".png")?;
    names.iter().try_for_each(|name| remove(&rundir.join(name)))
}

/// Removes the files `{prefix}NNNNN{suffix}` of `dir`, where they exist.
pub(crate) fn clear_numbered(dir: &Path, prefix: &str, suffix: &str) -> Result<()> {
    let files = numbered(dir, prefix, suffix)?;
    files.iter().try_for_each(|(_, path)| remove(path))
}

/// Removes a file; one that is not there is no error.
pub(crate) fn remove(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).with_context(|| format!("cannot remove {}", path.display()))
        }
        _ => Ok(()),
    }
}

/// The files `{prefix}NNNNN{suffix}` of `dir` with their numbers; none if `dir` is missing.
fn numbered(dir: &Path, prefix: &str, suffix: &str) -> Result<Vec<(u32, PathBuf)>> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("cannot list {}", dir.display())),
    };
    let mut found = Vec::new();
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list {}", dir.display()))?;
        let name = entry.file_name();
        let number = name
            .to_str()
            .and_then(|n| n.strip_prefix(prefix)?.strip_suffix(suffix)?.parse().ok());
        if let Some(number) = number {
            found.push((number, entry.path()));
        }
    }
    Ok(found)
}
