//! The files of a run folder that frames are made from and written to:
//! `snapshots/snapshot_NNNNN.bin` (numbered in time order: the snapshot in postcard's binary
//! form, zlib-compressed, after a magic line; which ones a run keeps is its [`Cadence`]) and
//! `frames/frame_NNNNN.png` (numbered by the output interval they end). The JSON snapshots of
//! older runs (`snapshot_NNNNN.json`) are read as well.

use std::path::{Path, PathBuf};

use std::io::{Read, Write};

use anyhow::{Context, Result, bail};
use talus_snapshot::Snapshot;

/// The frames' folder in a run folder.
pub use talus_snapshot::run_folder::FRAMES;
/// The snapshots' folder in a run folder.
pub use talus_snapshot::run_folder::SNAPSHOTS;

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

/// Which output intervals keep their snapshot (`talus run --snapshots`). The snapshots of
/// the evolution figure's times and of the run's end are kept whatever it says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cadence {
    /// Every `N`th output interval (`1`: each one).
    Every(u64),
    /// None but those of the figures.
    None,
}

impl Cadence {
    /// `--snapshots`' default, as typed: every fifth output interval, which keeps the
    /// default pile's folder under 25 MB with a frame at every interval.
    pub const DEFAULT: &str = "5";

    /// Parses `every`, `none` or a whole number of intervals.
    pub fn parse(text: &str) -> Result<Cadence, String> {
        match text {
            "every" => Ok(Cadence::Every(1)),
            "none" => Ok(Cadence::None),
            n => match n.parse::<u64>() {
                Ok(n) if n > 0 => Ok(Cadence::Every(n)),
                _ => Err(format!(
                    "{text:?}: `every`, `none` or every how many output intervals (1 or more)"
                )),
            },
        }
    }

    /// Whether output interval `interval` keeps its snapshot.
    pub fn keeps(&self, interval: u64) -> bool {
        match self {
            Cadence::Every(n) => interval.is_multiple_of(*n),
            Cadence::None => false,
        }
    }
}

impl Default for Cadence {
    fn default() -> Self {
        Cadence::parse(Cadence::DEFAULT).expect("a valid default")
    }
}

/// The first bytes of a snapshot file: what it is, and the version of its encoding.
const MAGIC: &[u8] = b"talus snapshot 1\n";
/// The suffix of a snapshot file, and that of the JSON ones of older runs.
const SUFFIXES: [&str; 2] = [".bin", ".json"];

/// The path of snapshot `index` in `rundir`.
pub fn snapshot_path(rundir: &Path, index: u32) -> PathBuf {
    rundir
        .join(SNAPSHOTS)
        .join(format!("snapshot_{index:05}{}", SUFFIXES[0]))
}

/// The path of the frame of output interval `interval` in `rundir`.
pub fn frame_path(rundir: &Path, interval: u64) -> PathBuf {
    rundir.join(FRAMES).join(format!("frame_{interval:05}.png"))
}

/// Writes `snapshot` as snapshot `index` of `rundir`, through a temporary file and a rename.
pub fn write(rundir: &Path, index: u32, snapshot: &Snapshot) -> Result<PathBuf> {
    let path = snapshot_path(rundir, index);
    write_atomic(&path, &encode(snapshot)?)?;
    Ok(path)
}

/// `snapshot` as the bytes of a snapshot file: exact (every float as it is).
pub fn encode(snapshot: &Snapshot) -> Result<Vec<u8>> {
    let plain = postcard::to_stdvec(snapshot).context("cannot encode a snapshot")?;
    let mut zlib = flate2::write::ZlibEncoder::new(MAGIC.to_vec(), flate2::Compression::new(6));
    zlib.write_all(&plain)
        .context("cannot compress a snapshot")?;
    zlib.finish().context("cannot compress a snapshot")
}

/// The snapshot of the bytes of a snapshot file.
fn decode(bytes: &[u8]) -> Result<Snapshot> {
    let compressed = bytes
        .strip_prefix(MAGIC)
        .context("not a talus snapshot (no `talus snapshot 1` line)")?;
    let mut plain = Vec::new();
    flate2::read::ZlibDecoder::new(compressed)
        .read_to_end(&mut plain)
        .context("a damaged snapshot")?;
    postcard::from_bytes(&plain).context("a damaged snapshot")
}

/// Writes `bytes` to `path` through a temporary file and a rename, naming the file on failure.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    talus2d::files::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Writes `image` as a PNG to `path` through [`write_atomic`].
pub fn save_png(image: &talus_render::RgbaImage, path: &Path) -> Result<()> {
    write_atomic(path, &talus_render::encode_png(image)?)
}

/// Reads a snapshot file, binary or (from an older run) JSON.
pub fn read(path: &Path) -> Result<Snapshot> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    if path.extension().is_some_and(|e| e == "json") {
        serde_json::from_slice(&bytes).map_err(anyhow::Error::from)
    } else {
        decode(&bytes)
    }
    .with_context(|| format!("{}: not a talus snapshot", path.display()))
}

/// The snapshots of `rundir` with their numbers, in order.
pub fn list(rundir: &Path) -> Result<Vec<(u32, PathBuf)>> {
    if !rundir.is_dir() {
        bail!("{}: no such run folder", rundir.display());
    }
    let dir = rundir.join(SNAPSHOTS);
    let mut found = Vec::new();
    for suffix in SUFFIXES {
        found.extend(numbered(&dir, "snapshot_", suffix)?);
    }
    if found.is_empty() {
        bail!(
            "{}: no snapshots (snapshot_NNNNN.bin); `talus run` writes them",
            dir.display()
        );
    }
    found.sort();
    Ok(found)
}

/// Removes the snapshots of an earlier run in `rundir`, so that a new run never mixes with
/// them.
pub fn clear_snapshots(rundir: &Path) -> Result<()> {
    let dir = rundir.join(SNAPSHOTS);
    SUFFIXES
        .iter()
        .try_for_each(|suffix| clear_numbered(&dir, "snapshot_", suffix))
}

/// The frames of `rundir` with their numbers (the output intervals they end), unordered.
pub fn frames(rundir: &Path) -> Result<Vec<(u32, PathBuf)>> {
    numbered(&rundir.join(FRAMES), "frame_", ".png")
}

/// Removes the frames in `rundir` and the files `names`, where they exist.
pub fn clear_images(rundir: &Path, names: &[&str]) -> Result<()> {
    frames(rundir)?
        .iter()
        .try_for_each(|(_, path)| remove(path))?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use talus_snapshot::{ContactState, GrainState, WallState};

    fn snapshot() -> Snapshot {
        let grain = |id: u32, x: f64| GrainState {
            id,
            position: [x, 1.0 / 3.0, 0.0],
            velocity: [1e-300, -2.5, 0.0],
            angular_velocity: [0.0, 0.0, f64::MIN_POSITIVE],
            radius: 1.5e-4,
            mass: 2e-8,
            origin: [x, 0.1, 0.0],
            wet: id.is_multiple_of(2),
            fixed: id == 0,
        };
        Snapshot {
            dim: 2,
            time: 0.060000000000000005,
            step: 600,
            grains: vec![grain(0, 0.1), grain(7, -0.2)],
            walls: vec![WallState {
                id: 9,
                velocity: [0.0, 0.01, 0.0],
                outline: vec![[[0.0; 3], [1.0, 0.0, 0.0]]],
            }],
            contacts: vec![ContactState {
                i: 0,
                j: 7,
                wall: false,
                point: [0.0, 0.3, 0.0],
                normal: [0.6, 0.8, 0.0],
                normal_force: 1.234e-5,
            }],
            bridges: vec![[0, 7]],
        }
    }

    #[test]
    fn cadences_are_parsed_and_bad_ones_refused() {
        assert_eq!(Cadence::parse("every"), Ok(Cadence::Every(1)));
        assert_eq!(Cadence::parse("none"), Ok(Cadence::None));
        assert_eq!(Cadence::parse("10"), Ok(Cadence::Every(10)));
        for bad in ["0", "-1", "2.5", "all", ""] {
            assert!(Cadence::parse(bad).is_err(), "{bad}");
        }
        let kept = |c: Cadence| (0..12).filter(|&k| c.keeps(k)).collect::<Vec<_>>();
        assert_eq!(kept(Cadence::Every(5)), [0, 5, 10]);
        assert_eq!(kept(Cadence::Every(1)).len(), 12);
        assert!(kept(Cadence::None).is_empty());
    }

    #[test]
    fn a_snapshot_reads_back_exactly_in_binary_and_from_older_json() {
        let dir = std::env::temp_dir().join(format!("talus-store-{}", std::process::id()));
        let original = snapshot();
        std::fs::create_dir_all(dir.join(SNAPSHOTS)).unwrap();
        let binary = write(&dir, 3, &original).unwrap();
        assert_eq!(binary, dir.join("snapshots/snapshot_00003.bin"));
        assert_eq!(read(&binary).unwrap(), original);
        #[cfg(unix)]
        {
            // as readable as a file created in place, whatever the umask
            use std::os::unix::fs::PermissionsExt;
            let plain = dir.join("plain");
            std::fs::write(&plain, b"x").unwrap();
            let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode(&binary), mode(&plain));
            std::fs::remove_file(plain).unwrap();
        }
        let json = dir.join("snapshots/snapshot_00004.json");
        std::fs::write(&json, serde_json::to_vec(&original).unwrap()).unwrap();
        assert_eq!(read(&json).unwrap(), original);
        let indices: Vec<u32> = list(&dir).unwrap().iter().map(|s| s.0).collect();
        assert_eq!(indices, [3, 4]);

        let bytes = encode(&original).unwrap();
        std::fs::write(&binary, &bytes[..bytes.len() - 4]).unwrap();
        let cut = format!("{:#}", read(&binary).unwrap_err());
        assert!(
            cut.contains("snapshot_00003.bin") && cut.contains("damaged"),
            "{cut}"
        );
        std::fs::write(&binary, b"{}").unwrap();
        let foreign = format!("{:#}", read(&binary).unwrap_err());
        assert!(foreign.contains("not a talus snapshot"), "{foreign}");
        clear_snapshots(&dir).unwrap();
        assert!(list(&dir).is_err(), "binary and JSON snapshots are cleared");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
