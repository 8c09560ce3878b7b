//! `movie.mp4` from the frames, with the `ffmpeg` found on PATH.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::store::FRAMES;

/// The movie's file in a run folder.
pub use talus_snapshot::run_folder::MOVIE as FILE;
/// Frames per second of the movie.
pub const FPS: u32 = 25;

/// Encodes `rundir/frames/frame_NNNNN.png` in the order of their numbers (which may have
/// gaps: a redrawing draws the intervals whose snapshot was kept) into `rundir/movie.mp4` and
/// returns its path. Without ffmpeg, or when it fails, says so in one line and returns `None`:
/// the movie is a convenience, the frames are the output.
pub fn encode(rundir: &Path) -> Option<PathBuf> {
    let movie = rundir.join(FILE);
    // Written under a temporary name and renamed, as every other output.
    let tmp = rundir.join(".movie.tmp.mp4");
    let result = Command::new("ffmpeg")
        .args([
            "-y",
            "-loglevel",
            "error",
            "-framerate",
            &FPS.to_string(),
            "-pattern_type",
            "glob",
            "-i",
        ])
        .arg(rundir.join(FRAMES).join("frame_*.png"))
        // H.264 in yuv420p (what players accept) needs even sizes.
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
        ])
        .arg(&tmp)
        .stdin(Stdio::null())
        .output();
    let failure = match result {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            "ffmpeg is not on PATH (install it for an MP4)".to_string()
        }
        Err(e) => format!("cannot start ffmpeg: {e}"),
        Ok(out) if !out.status.success() => format!(
            "ffmpeg failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ),
        Ok(_) => match std::fs::rename(&tmp, &movie) {
            Ok(()) => return Some(movie),
            Err(e) => format!("cannot rename {}: {e}", tmp.display()),
        },
    };
    let _ = std::fs::remove_file(&tmp); // best effort: the failure is what is reported
    eprintln!(
        "no MP4: {failure}; the frames are in {}",
        rundir.join(FRAMES).display()
    );
    None
}
