//! A run of a scenario into its folder: the simulation with its progress bar, the snapshots,
//! VTK files and frames recorded as it goes, then the figures, plots and movie.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use talus_render::{RenderError, Renderer};
use talus_snapshot::run_folder;
use talus_snapshot::{RunStatus, Snapshot};

use crate::args::{RenderOptions, RunOptions};
use crate::engine::{Scenario, with_engine};
use crate::frames::{FrameStyle, Framing};
use crate::shared::progress_bar;
use crate::store::Stored;
use crate::{figures, frames, measure, movie, store, vtk};

/// What was drawn into a run folder.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    /// Frames written (`frames/frame_NNNNN.png`).
    pub frames: usize,
    /// Mean wall-clock time to render and write one frame (s).
    pub frame_s: f64,
    /// Figures written.
    pub figures: Vec<PathBuf>,
    /// Panels of the evolution figure (0: none written).
    pub panels: usize,
    /// Plots written (`plots/*.png`).
    pub plots: Vec<PathBuf>,
    /// The movie, when ffmpeg made one.
    pub movie: Option<PathBuf>,
}

/// Makes SIGINT and SIGTERM stop this process's runs where they stand, their checkpoint and
/// summary written (`output::interrupt_flag`); a second signal ends the process at once. The
/// `talus` command calls it before its runs; a program that runs scenarios through this
/// library (the Python package) handles its signals itself, setting the interrupt flag.
pub(crate) fn stop_runs_on_signals() -> Result<()> {
    static REGISTERED: std::sync::OnceLock<std::io::Result<()>> = std::sync::OnceLock::new();
    let registered = REGISTERED.get_or_init(|| {
        use signal_hook::{consts, flag};
        let pending = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        for signal in [consts::SIGINT, consts::SIGTERM] {
            // in this order: the shutdown sees the flag as the signals before left it
            flag::register_conditional_shutdown(signal, 128 + signal, pending.clone())?;
            flag::register(signal, pending.clone())?;
            let as_number = signal as usize;
            flag::register_usize(signal, talus2d::output::interrupt_flag().clone(), as_number)?;
            flag::register_usize(signal, talus3d::output::interrupt_flag().clone(), as_number)?;
        }
        Ok(())
    });
    registered
        .as_ref()
        .map_err(|e| anyhow::anyhow!("cannot handle SIGINT and SIGTERM: {e}"))
        .copied()
}

/// Whether a run starts afresh or goes on from the checkpoint of its run folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// A new run, into a folder that holds no earlier run (it is refused otherwise, so that
    /// no run is lost or mixed with another by mistake).
    New,
    /// A new run in place of the folder's earlier one, whose outputs are all removed first.
    Replace,
    /// Go on from the run folder's checkpoint, keeping the snapshots and frames up to it.
    Resume,
}

/// Runs the scenario `text` (read from `path`) into the run folder `out`: its copy
/// `scenario.toml`, `series.csv`, `summary.json`, a snapshot, its VTK files and a frame per
/// output interval, then the figures, the plots and the movie. Without a renderer it warns once and writes everything but the images.
pub fn run_scenario(
    path: &Path,
    text: &str,
    out: &Path,
    options: &RunOptions,
    start: Start,
) -> Result<Outputs> {
    run_scenario_with(path, text, out, options, Renderer::new(), start)
}

/// [`run_scenario`] with the given renderer, or the reason there is none.
pub fn run_scenario_with(
    path: &Path,
    text: &str,
    out: &Path,
    options: &RunOptions,
    renderer: Result<Renderer, RenderError>,
    start: Start,
) -> Result<Outputs> {
    // Checked before anything is written, so that a bad file leaves the run folder alone.
    let scenario = Scenario::parse(path, text)?;
    scenario.check(path)?;
    let renderer = match renderer {
        Ok(renderer) => Some(renderer),
        Err(e) => {
            eprintln!("warning: {e}\nwarning: going on without frames and figures");
            None
        }
    };
    simulate(path, text, scenario, out, options, renderer, start)?.finish(&options.render.times)
}

/// Runs the scenario `text` (read from `path`) into the run folder `out` writing only its
/// data: `series.csv`, `summary.json`, the snapshots and their VTK files (for a later
/// `talus render`, whose figure times `options` names).
pub fn run_data(
    path: &Path,
    text: &str,
    out: &Path,
    options: &RunOptions,
    start: Start,
) -> Result<()> {
    let scenario = Scenario::parse(path, text)?;
    scenario.check(path)?;
    simulate(path, text, scenario, out, options, None, start).map(drop)
}

/// Runs `scenario` (the `text` read from `path`) into `out` with a progress bar, recording its snapshots (and frames, with a
/// renderer); the recorder is left to make the figures.
pub(crate) fn simulate(
    path: &Path,
    text: &str,
    scenario: Scenario,
    out: &Path,
    options: &RunOptions,
    renderer: Option<Renderer>,
    start: Start,
) -> Result<Recorder> {
    let resumed_at = match start {
        Start::New if holds_run(out) => bail!(
            "{} holds an earlier run: give --force to replace it, --resume to go on with it, \
             or another --out",
            out.display()
        ),
        Start::New => None,
        Start::Replace => {
            remove_run(out)?;
            None
        }
        // a checkpoint of the settling has no snapshot before it: the recording starts anew
        Start::Resume => scenario.checkpoint_time(out)?,
    };
    let style = options.render.style;
    let mut recorder = match resumed_at {
        None => {
            vtk::prepare(out)?;
            Recorder::new(out, style, renderer, scenario.clone())?
        }
        Some(at) => Recorder::resume(out, style, renderer, scenario.clone(), at)?,
    };
    recorder.cadence = options.snapshots;
    // Kept first, so that a killed run's snapshots can still be measured.
    store::write_atomic(&out.join(measure::SCENARIO), text.as_bytes())?;
    let bar = progress_bar(
        1000,
        "{spinner} [{elapsed_precise}] {wide_bar} {msg} (eta {eta})",
    );
    let started = Instant::now();
    let on_output = |s: RunStatus, snapshot: &Snapshot| {
        if s.settling {
            bar.set_message(format!("settling the deposit: {:.3} s", s.time));
            return;
        }
        bar.set_position((1000.0 * s.time / s.duration) as u64);
        let rate = s.steps as f64 / started.elapsed().as_secs_f64();
        bar.set_message(format!(
            "t = {:.3} / {:.3} s, {rate:.0} steps/s",
            s.time, s.duration
        ));
        recorder.record(&s, snapshot);
    };
    let times = &options.render.times;
    let summary = with_engine!(&scenario, |engine, s| {
        let mut recording = engine::output::Snapshots(on_output);
        let outputs: &mut [&mut dyn engine::output::Output] = &mut [&mut recording];
        let s = match start {
            Start::New | Start::Replace => engine::output::run(s, out, times, outputs),
            Start::Resume => engine::output::resume(s, out, times, outputs),
        }?;
        (s.grains, s.perf.steps, s.perf.wall_s, s.end.state_hash)
    });
    bar.finish_and_clear();
    let (grains, steps, wall, hash) = summary;
    println!(
        "{}: {grains} grains, {steps} steps in {wall:.1} s (state {hash}); outputs in {}",
        path.display(),
        out.display()
    );
    match recorder.error.take() {
        Some(e) => Err(e),
        None => Ok(recorder),
    }
}

/// Draws the frames of the run folder `rundir` again from its snapshots, then its figures,
/// plots and movie. Fails when there is no renderer (the error names what to install).
pub fn render_run(rundir: &Path, options: &RenderOptions) -> Result<Outputs> {
    let snapshots = store::list(rundir)?;
    let scenario = Scenario::of_run(rundir)?;
    let renderer = Renderer::new().context("cannot render")?;
    clear_images(rundir)?;
    let mut recorder = Recorder::new(rundir, options.style, Some(renderer), scenario)?;
    let bar = progress_bar(
        snapshots.len() as u64,
        "{spinner} {wide_bar} {pos}/{len} frames",
    );
    for (index, path) in snapshots {
        let snapshot = store::read(&path)?;
        let time = snapshot.time;
        if let Some(interval) = recorder.scenario.interval_at(time) {
            recorder.draw(interval, &snapshot)?;
        }
        recorder.stored.push(Stored { index, path, time });
        bar.inc(1);
    }
    bar.finish_and_clear();
    recorder.finish(&options.times)
}

/// Stores and draws a run's snapshots as they come, then makes its figures.
pub(crate) struct Recorder {
    rundir: PathBuf,
    /// How the final figure measures the pile.
    scenario: Scenario,
    style: FrameStyle,
    renderer: Option<Renderer>,
    /// Fixed by the first snapshot.
    framing: Option<Framing>,
    stored: Vec<Stored>,
    /// Which output intervals keep their snapshot.
    cadence: store::Cadence,
    /// The time (s) of the last output recorded, the checkpoint's when a run resumes: an
    /// output no later is not recorded again.
    recorded_to: Option<f64>,
    frames: usize,
    drawing: Duration,
    /// The first failure of [`Recorder::record`], which cannot stop the simulation: returned
    /// at its end.
    error: Option<anyhow::Error>,
}

impl Recorder {
    fn new(
        rundir: &Path,
        style: FrameStyle,
        renderer: Option<Renderer>,
        scenario: Scenario,
    ) -> Result<Recorder> {
        let mut dirs = vec![store::SNAPSHOTS];
        if renderer.is_some() {
            dirs.push(store::FRAMES);
        }
        for dir in dirs {
            let dir = rundir.join(dir);
            std::fs::create_dir_all(&dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        Ok(Recorder {
            rundir: rundir.to_owned(),
            scenario,
            style,
            renderer,
            framing: None,
            stored: Vec::new(),
            cadence: store::Cadence::default(),
            recorded_to: None,
            frames: 0,
            drawing: Duration::ZERO,
            error: None,
        })
    }

    /// A recorder that goes on after the outputs of `rundir` up to `time` (s), the time of
    /// its checkpoint; the later snapshots and frames, written after it by the interrupted
    /// run, are removed.
    fn resume(
        rundir: &Path,
        style: FrameStyle,
        renderer: Option<Renderer>,
        scenario: Scenario,
        time: f64,
    ) -> Result<Recorder> {
        let last_frame = scenario.interval_at(time).unwrap_or(0);
        let mut recorder = Recorder::new(rundir, style, renderer, scenario)?;
        recorder.recorded_to = Some(time);
        for (index, path) in store::list(rundir)? {
            let snapshot = store::read(&path)?;
            if snapshot.time > time {
                store::remove(&path)?;
                continue;
            }
            if recorder.framing.is_none() {
                recorder.framing = Some(Framing::new(&snapshot, &recorder.style));
            }
            recorder.stored.push(Stored {
                index,
                path,
                time: snapshot.time,
            });
        }
        for (number, path) in store::frames(rundir)? {
            if u64::from(number) > last_frame {
                store::remove(&path)?;
            } else {
                recorder.frames += 1;
            }
        }
        Ok(recorder)
    }

    /// Records the output `status` of a run: stores `snapshot` with its VTK files where the
    /// cadence keeps it (always at a figure's time and at the end), and draws it as the frame
    /// of its output interval. A failure is kept for [`Recorder::finish`] and ends the
    /// recording. An output no later than the last one recorded (the checkpoint's, when a run
    /// resumes) is not recorded again.
    fn record(&mut self, status: &RunStatus, snapshot: &Snapshot) {
        if self.error.is_some() || self.recorded_to.is_some_and(|t| snapshot.time <= t) {
            return;
        }
        self.recorded_to = Some(snapshot.time);
        let kept =
            status.extra || status.last || status.interval.is_some_and(|k| self.cadence.keeps(k));
        let mut result = Ok(());
        if kept {
            result = self.store(snapshot);
        }
        if let Some(interval) = status.interval {
            result = result.and_then(|()| self.draw(interval, snapshot));
        }
        if let Err(e) = result {
            self.error = Some(e);
        }
    }

    /// Stores `snapshot` as the next snapshot, with its VTK files.
    fn store(&mut self, snapshot: &Snapshot) -> Result<()> {
        let index = self.stored.last().map_or(0, |s| s.index + 1);
        let path = store::write(&self.rundir, index, snapshot)?;
        self.stored.push(Stored {
            index,
            path,
            time: snapshot.time,
        });
        vtk::write(&self.rundir, &self.stored, snapshot)
    }

    /// Draws `snapshot` as the frame of output interval `interval`, when there is a renderer.
    fn draw(&mut self, interval: u64, snapshot: &Snapshot) -> Result<()> {
        let Some(renderer) = &mut self.renderer else {
            return Ok(());
        };
        let style = &self.style;
        let framing = self
            .framing
            .get_or_insert_with(|| Framing::new(snapshot, style));
        let started = Instant::now();
        let image = renderer.render(&frames::frame(snapshot, framing, style))?;
        let frame = store::frame_path(&self.rundir, interval);
        store::save_png(&image, &frame)?;
        self.drawing += started.elapsed();
        self.frames += 1;
        Ok(())
    }

    /// The plots, and with a renderer the figures and the movie.
    fn finish(mut self, times: &[f64]) -> Result<Outputs> {
        let dir = &self.rundir;
        let mut outputs = Outputs {
            frames: self.frames,
            frame_s: self.drawing.as_secs_f64() / self.frames.max(1) as f64,
            ..Outputs::default()
        };
        let series = dir.join(run_folder::SERIES);
        if series.is_file() {
            let last = self
                .stored
                .last()
                .map(|s| store::read(&s.path))
                .transpose()?;
            let radii = last.iter().flat_map(|s| s.grains.iter().map(|g| g.radius));
            let r_min = radii.reduce(f64::min);
            outputs.plots = figures::plots(&series, &dir.join(figures::PLOTS), r_min)?;
        }
        let (Some(renderer), Some(framing), Some(last)) =
            (&mut self.renderer, &self.framing, self.stored.last())
        else {
            return Ok(outputs);
        };
        let style = &self.style;
        let evolution = dir.join(figures::EVOLUTION);
        outputs.panels =
            figures::evolution(renderer, framing, style, &self.stored, times, &evolution)?;
        if outputs.panels > 0 {
            outputs.figures.push(evolution);
        } else {
            eprintln!("no evolution figure: every time of --times is past the run's end");
        }
        let last = store::read(&last.path)?;
        let final_pile = dir.join(figures::FINAL);
        figures::final_pile(renderer, framing, style, &self.scenario, &last, &final_pile)?;
        outputs.figures.push(final_pile);
        let fabric = dir.join(figures::FABRIC);
        figures::fabric(&self.scenario, &last, &fabric)?;
        outputs.figures.push(fabric);
        outputs.movie = movie::encode(dir);
        Ok(outputs)
    }
}

/// The data files of a run, beside its snapshots, VTK files and images.
pub(crate) const RUN_FILES: [&str; 6] = [
    run_folder::SCENARIO,
    run_folder::SERIES,
    run_folder::SUMMARY,
    run_folder::CHECKPOINT,
    run_folder::MEASURE_CSV,
    run_folder::MEASURE_JSON,
];

/// Whether `rundir` holds a run, finished or not.
pub(crate) fn holds_run(rundir: &Path) -> bool {
    RUN_FILES[1..].iter().any(|name| rundir.join(name).exists()) || store::list(rundir).is_ok()
}

/// Removes every output of the run in `rundir`, where there is one; other files stay.
pub(crate) fn remove_run(rundir: &Path) -> Result<()> {
    RUN_FILES
        .iter()
        .try_for_each(|name| store::remove(&rundir.join(name)))?;
    store::clear_snapshots(rundir)?;
    clear_images(rundir)?;
    vtk::prepare(rundir)
}

/// Removes the images of an earlier drawing of `rundir` (frames, figures, plots, movie), so
/// that none outlives its data.
pub(crate) fn clear_images(rundir: &Path) -> Result<()> {
    let images = [
        figures::EVOLUTION,
        figures::FINAL,
        figures::FABRIC,
        movie::FILE,
    ];
    store::clear_images(rundir, &images)?;
    figures::clear_plots(&rundir.join(figures::PLOTS))
}
