//! Files written whole: a killed run leaves each of its files as it was or as it is, never torn.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file of its own in the same folder, synced to
/// the disk, then renamed over `path`: a killed run leaves the old file or the new one, never
/// a torn one, and two files written at once never share a temporary.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    // readable as a file created in place is (0666 less the umask), not the owner's only
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut file = builder.tempfile_in(dir)?;
    file.write_all(bytes)?;
    file.as_file().sync_all()?;
    file.persist(path).map(drop).map_err(|e| e.error)
}
