//! The `talus` command line: runs scenarios and draws their frames, figures, plots and movie.
//!
//! `talus run` stores a snapshot of the state at every output interval and renders it as a
//! frame; `talus render` draws the frames again from the stored snapshots, in another colour
//! mode, size or view, without simulating again. Both end with the figures, the plots and the
//! movie ([`run_scenario`], [`render_run`]). `talus run` also writes VTK files for ParaView
//! ([`vtk`]) and keeps the scenario, from which `talus measure` measures the snapshots again
//! ([`measure::measure_run`]). `talus run --no-render` writes only the data
//! ([`run_data`]); `talus check` compares runs with their scenarios' `[expect]` tables
//! ([`check`]) and `talus sweep` runs a scenario over a grid of parameter values ([`sweep`]).
#![warn(missing_docs)]

pub mod bench;
pub mod check;
pub mod converge;
pub mod figures;
pub mod frames;
pub mod measure;
mod movie;
pub mod store;
pub mod sweep;
pub mod vtk;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use talus_render::{RenderError, Renderer};
use talus_snapshot::Snapshot;

use frames::{ColorMode, FrameStyle, Framing, View};
use measure::Scenario;
use store::Stored;

/// The scenario `talus` runs when given no command: the quick 2D dry pile.
const DEFAULT_SCENARIO: (&str, &str) = (
    "assets/scenarios/quick-2d-dry.toml",
    include_str!("../../../assets/scenarios/quick-2d-dry.toml"),
);

/// `talus --version`: the version and the commit built (`build.rs`).
const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (", env!("TALUS_COMMIT"), ")");

/// talus: dry and wet granular piles by Non-Smooth Contact Dynamics.
///
/// With no command, runs the quick 2D dry pile into renders/quick-2d-dry.
#[derive(Parser)]
#[command(name = "talus", version = VERSION, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file: writes scenario.toml, series.csv, summary.json, snapshots, VTK
    /// files, frames, figures, plots and (with ffmpeg) movie.mp4 into the run folder.
    Run {
        /// The scenario (TOML).
        #[arg(required_unless_present = "resume")]
        scenario: Option<PathBuf>,
        /// The run folder. Default: runs/<scenario name>.
        #[arg(long, conflicts_with = "resume")]
        out: Option<PathBuf>,
        /// Go on with the interrupted run in this run folder, from its last checkpoint and
        /// with its scenario.toml: it ends as the run would have without the interruption.
        #[arg(long, value_name = "RUNDIR", conflicts_with = "scenario")]
        resume: Option<PathBuf>,
        /// Replace the earlier run in the run folder, whose outputs are removed first.
        /// Without it, a folder holding a run is refused.
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Worker threads. Default: all cores. Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Write only the data (series.csv, summary.json, snapshots): no frames, figures,
        /// plots or movie. `talus render` can draw them later.
        #[arg(long)]
        no_render: bool,
        /// Which output intervals keep their snapshot and VTK files: `every`, every Nth (`N`)
        /// or `none`. Those of the evolution figure's --times and of the end are kept
        /// whatever it says (the figures, `talus render` and `talus measure` read them); a
        /// frame is drawn at every interval.
        #[arg(long, value_name = "every|N|none", default_value = store::Cadence::DEFAULT,
              value_parser = store::Cadence::parse)]
        snapshots: store::Cadence,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Run scenarios and compare their final values with their [expect] tables: prints how
    /// long it should take (each scenario's last check, or its size), then a table, and fails
    /// when any value is off. The five quick presets take about a quarter of an hour on 2
    /// cores.
    Check {
        /// The scenarios. Default: every assets/scenarios/quick-*.toml with an [expect] table.
        files: Vec<PathBuf>,
        /// The folder of the runs, one subfolder per scenario.
        #[arg(long, default_value = "runs/check")]
        out: PathBuf,
        /// Worker threads. Default: all cores. Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run a scenario over the grid of values of one or more keys, as parallel `talus run`
    /// processes: writes sweep.csv (a row per point) and sweep.png (the final angles).
    Sweep {
        /// The scenario (TOML).
        scenario: PathBuf,
        /// A key and its values, KEY=v1,v2,...: a dotted path into the scenario
        /// (`solver.tol`, `friction.0.mu`) or an alias (`mu` for `default_friction`, `mu_r`
        /// for `default_rolling_resistance`).
        /// Repeat for a grid.
        #[arg(long = "set", required = true, value_name = "KEY=V1,V2,...",
              value_parser = sweep::Axis::parse)]
        axes: Vec<sweep::Axis>,
        /// Runs at once. Default: the number of cores.
        #[arg(long)]
        jobs: Option<usize>,
        /// The sweep folder. Default: runs/sweep/<scenario name>.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// How a scenario's final angles, height and packing depend on the solver's tolerance and
    /// the time step: a sweep over both (and over seeds when given), then converge.md (the
    /// table, each setting's change to the next tighter one, the verdict) and
    /// angle_vs_tolerance.png. Points already run in the folder are not run again.
    Converge {
        /// The scenario (TOML).
        scenario: PathBuf,
        /// The solver's tolerances (solver.displacement_tol in m where the scenario sets it,
        /// else solver.tol). Default: the scenario's, a third and a ninth of it.
        #[arg(long, value_delimiter = ',', value_name = "TOL,...")]
        tol: Vec<f64>,
        /// The time steps (s). Default: the scenario's dt and half of it.
        #[arg(long, value_delimiter = ',', value_name = "DT,...")]
        dt: Vec<f64>,
        /// Seeds to run each setting with: the table gives the means and their spread.
        /// Default: the scenario's seed alone.
        #[arg(long, value_delimiter = ',', value_name = "SEED,...")]
        seeds: Vec<i64>,
        /// Runs at once. Default: the number of cores.
        #[arg(long)]
        jobs: Option<usize>,
        /// The study's folder. Default: runs/converge/<scenario name>.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Draw a run folder's frames, figures, plots and movie again from its snapshots, without
    /// simulating again.
    Render {
        /// The run folder (written by `talus run`).
        rundir: PathBuf,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Time the standard scenarios: the paper's dry presets scaled to 2 000, 5 000 and
    /// 20 000 grains in 2D and 2 000 and 20 000 in 3D, each settled, then lifted; prints a
    /// table (wall-clock, steps, sweeps per step, nanoseconds per contact update, largest
    /// overlap) and writes it to OUT/bench.csv with each case's scenario. With no --case, the
    /// two small cases for 0.1 s of lift (a few minutes); the whole standard set for the
    /// presets' 4 s takes hours (2d-20000 alone about 4 h on one thread).
    Bench {
        /// The cases, like 2d-2000 or 3d-20000 (repeat, or separate with commas). Default:
        /// 2d-2000 and 3d-2000 (the standard five: 2d-2000,2d-5000,2d-20000,3d-2000,3d-20000).
        #[arg(long = "case", value_delimiter = ',', value_parser = bench::Case::parse)]
        cases: Vec<bench::Case>,
        /// Simulated seconds of the lift. Default: the presets' 4 s with --case, 0.1 s
        /// without.
        #[arg(long, value_parser = parse_time)]
        duration: Option<f64>,
        /// Simulated seconds with the walls held between the settling and the lift, measured
        /// for how still the deposit stays (the rest_* columns). Default: none.
        #[arg(long, value_parser = parse_time, default_value_t = 0.0)]
        rest: f64,
        /// Worker threads. Default: all cores. Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// The folder of bench.csv and of the cases' scenarios.
        #[arg(long, default_value = "runs/bench")]
        out: PathBuf,
    },
    /// Measure a run folder's snapshots again with its scenario.toml, without simulating:
    /// writes measure.csv (a row per snapshot) and measure.json (the last one).
    Measure {
        /// The run folder (written by `talus run`).
        rundir: PathBuf,
    },
}

#[derive(Args)]
struct RenderArgs {
    /// What the grains' colours show.
    #[arg(long, value_enum, default_value_t)]
    color: ColorMode,
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// The view of a 3D run (a 2D run is always seen face on).
    #[arg(long, value_enum, default_value_t)]
    view: View,
    /// Times (s) of the evolution figure's panels, comma-separated: the nearest snapshots are
    /// shown, and times past the run's end skipped.
    #[arg(long, value_delimiter = ',', value_parser = parse_time,
          default_value = figures::DEFAULT_TIMES_ARG)]
    times: Vec<f64>,
    /// The normal force (N) drawn half a mean radius wide by --color force, the same in
    /// every frame. Default: the mean contact force of the first snapshot.
    #[arg(long, value_parser = parse_force)]
    force_scale: Option<f64>,
}

impl RenderArgs {
    fn options(self) -> Result<RenderOptions> {
        if self.times.len() > 26 {
            bail!(
                "--times: at most 26 panels (a) to (z), not {}",
                self.times.len()
            );
        }
        Ok(RenderOptions {
            style: FrameStyle {
                color: self.color,
                size: self.size,
                view: self.view,
                force_scale: self.force_scale,
            },
            times: self.times,
        })
    }
}

/// `WIDTHxHEIGHT`, each from 16 to 8192 pixels.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{text:?} is not WIDTHxHEIGHT in pixels, e.g. 1280x720");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(format!("{w}x{h}: each side must be 16 to 8192 pixels"));
    }
    Ok((w, h))
}

/// A force in newtons, finite and positive.
fn parse_force(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(f) if f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(format!("{text:?} is not a force in newtons (more than 0)")),
    }
}

/// A time in seconds, finite and not negative.
fn parse_time(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(format!("{text:?} is not a time in seconds (0 or more)")),
    }
}

/// How frames and figures are drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Colour mode, size and view of the frames (and of the figures' panels).
    pub style: FrameStyle,
    /// Times (s) of the evolution figure's panels.
    pub times: Vec<f64>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            style: FrameStyle::default(),
            times: figures::DEFAULT_TIMES.to_vec(),
        }
    }
}

/// How a run records itself.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// How its frames and figures are drawn; the figure's times are also output times of the
    /// run, so that its panels are the states at those times.
    pub render: RenderOptions,
    /// Which of its output intervals keep their snapshot.
    pub snapshots: store::Cadence,
}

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

/// The exit status of a failed command: 128 plus the signal's number for a run a signal
/// stopped (130 for SIGINT, 143 for SIGTERM), else 2.
pub fn exit_code(error: &anyhow::Error) -> u8 {
    let signal = error
        .downcast_ref::<talus2d::output::RunError>()
        .and_then(|e| e.signal())
        .or_else(|| (error.downcast_ref::<talus3d::output::RunError>()).and_then(|e| e.signal()));
    signal.map_or(2, |s| (128 + s).min(255) as u8)
}

/// Makes SIGINT and SIGTERM stop this process's runs where they stand, their checkpoint and
/// summary written (`output::interrupt_flag`); a second signal ends the process at once.
fn stop_runs_on_signals() -> Result<()> {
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

/// Runs the command line with the process's arguments.
pub fn main() -> Result<()> {
    let cli = Cli::parse();
    set_threads(match &cli.command {
        Some(Command::Run { threads, .. } | Command::Check { threads, .. })
        | Some(Command::Bench { threads, .. }) => *threads,
        _ => None,
    })?;
    match cli.command {
        None => {
            let (path, text) = DEFAULT_SCENARIO;
            let path = Path::new(path);
            run_default(path, text, &RunOptions::default())
        }
        Some(Command::Run {
            scenario,
            out,
            resume,
            force,
            no_render,
            snapshots,
            render,
            ..
        }) => {
            let options = RunOptions {
                render: render.options()?,
                snapshots,
            };
            let (scenario, out, start) = match (scenario, resume) {
                (_, Some(rundir)) => (rundir.join(measure::SCENARIO), rundir, Start::Resume),
                (Some(scenario), None) => {
                    let out = out.unwrap_or_else(|| default_out(&scenario));
                    let start = if force { Start::Replace } else { Start::New };
                    (scenario, out, start)
                }
                (None, None) => unreachable!("clap asks for a scenario or --resume"),
            };
            let text = read(&scenario)?;
            if no_render {
                run_data(&scenario, &text, &out, &options, start)
            } else {
                let outputs = run_scenario(&scenario, &text, &out, &options, start)?;
                report(&out, &outputs);
                Ok(())
            }
        }
        Some(Command::Check { files, out, .. }) => {
            let files = if files.is_empty() {
                check::default_scenarios(Path::new(check::SCENARIOS))?
            } else {
                files
            };
            let (estimate, how) = check::estimate(&files, &out)?;
            let plural = if files.len() == 1 { "" } else { "s" };
            println!(
                "checking {} scenario{plural}: about {:.0} min ({how})",
                files.len(),
                (estimate / 60.0).ceil()
            );
            let rows = check::check(&files, &out)?;
            print!("{}", check::table(&rows));
            let failed = rows.iter().filter(|r| !r.passed()).count();
            if failed > 0 {
                bail!("{failed} of {} expectations failed", rows.len());
            }
            println!("all {} expectations pass", rows.len());
            Ok(())
        }
        Some(Command::Sweep {
            scenario,
            axes,
            jobs,
            out,
        }) => {
            let options = sweep_options(&scenario, "runs/sweep", jobs, out)?;
            let report = sweep::sweep(&scenario, &axes, &options)?;
            println!(
                "{} points ({} already run): {}",
                report.points.len(),
                report.reused,
                report.csv.display()
            );
            if let Some(plot) = &report.plot {
                println!("{}", plot.display());
            }
            Ok(())
        }
        Some(Command::Converge {
            scenario,
            tol,
            dt,
            seeds,
            jobs,
            out,
        }) => {
            let study = converge::Study::of(&scenario, &read(&scenario)?, &tol, &dt, &seeds)?;
            let options = sweep_options(&scenario, "runs/converge", jobs, out)?;
            let report = converge::converge(&scenario, &study, &options)?;
            print!("{}", report.text);
            println!("{}\n{}", report.table.display(), report.plot.display());
            Ok(())
        }
        Some(Command::Render { rundir, render }) => {
            let outputs = render_run(&rundir, &render.options()?)?;
            report(&rundir, &outputs);
            Ok(())
        }
        Some(Command::Bench {
            cases,
            duration,
            rest,
            out,
            ..
        }) => {
            let (cases, duration) = if cases.is_empty() {
                eprintln!(
                    "note: no --case: the small cases 2d-2000 and 3d-2000 for {} s of lift; the \
                     standard set is --case {} --duration 4 (hours: 2d-20000 alone takes \
                     about 4 h on one thread)",
                    duration.unwrap_or(bench::QUICK_LIFT_S),
                    bench::STANDARD.map(|c| c.name()).join(",")
                );
                let small = bench::STANDARD.into_iter().filter(|c| c.grains <= 2_000);
                (small.collect(), duration.or(Some(bench::QUICK_LIFT_S)))
            } else {
                (cases, duration)
            };
            let mut csv = format!("{}\n", bench::HEADER);
            println!("{}", bench::HEADER);
            for case in cases {
                let line = bench::row(&bench::time(case, duration, rest, &out)?);
                println!("{line}");
                csv.push_str(&line);
                csv.push('\n');
            }
            let path = out.join("bench.csv");
            store::write_atomic(&path, csv.as_bytes())?;
            println!("{}", path.display());
            Ok(())
        }
        Some(Command::Measure { rundir }) => {
            let measured = measure::measure_run(&rundir)?;
            println!(
                "{} snapshots measured: {}, {}",
                measured.rows,
                measured.csv.display(),
                measured.json.display()
            );
            Ok(())
        }
    }
}

/// How `talus sweep` and `talus converge` run their points: `jobs` at once (default: one per
/// core), into `out` (default: `<default_root>/<scenario name>`).
fn sweep_options(
    scenario: &Path,
    default_root: &str,
    jobs: Option<usize>,
    out: Option<PathBuf>,
) -> Result<sweep::SweepOptions> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    Ok(sweep::SweepOptions {
        jobs: jobs.unwrap_or(cores),
        out: out.unwrap_or_else(|| folder_of(Path::new(default_root), scenario)),
        exe: std::env::current_exe().context("cannot find the talus executable")?,
    })
}

/// Builds rayon's global pool, of `threads` threads (default: one per core), with this
/// thread as one of them: the steps run on a thread of the pool, so that their parallel
/// parts (the broad phase, the preparation, the sweeps) are split among its threads in place,
/// not handed from outside to a pool thread and waited for. Handing them over cost a fifth of
/// a step of `2d-2000` (README, benchmarks).
fn set_threads(threads: Option<usize>) -> Result<()> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .use_current_thread()
        .build_global()
        .context("cannot set the thread count")
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// `runs/<scenario name>`, where every command writes unless told otherwise.
fn default_out(path: &Path) -> PathBuf {
    folder_of(Path::new("runs"), path)
}

/// `root/<scenario name>` for the scenario at `path`.
fn folder_of(root: &Path, path: &Path) -> PathBuf {
    root.join(path.file_stem().unwrap_or("run".as_ref()))
}

/// The default pile (`talus` with no command), rendered into `renders/<scenario name>`: the
/// README's main job, whose folder is its own (each run replaces it).
fn run_default(path: &Path, text: &str, options: &RunOptions) -> Result<()> {
    let out = folder_of(Path::new("renders"), path);
    let outputs = run_scenario(path, text, &out, options, Start::Replace)?;
    report(&out, &outputs);
    Ok(())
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
fn simulate(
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
    stop_runs_on_signals()?;
    // Kept first, so that a killed run's snapshots can still be measured.
    store::write_atomic(&out.join(measure::SCENARIO), text.as_bytes())?;
    let bar = progress_bar(
        1000,
        "{spinner} [{elapsed_precise}] {wide_bar} {msg} (eta {eta})",
    );
    let started = Instant::now();
    let mut on_output = |s: RunStatus, snapshot: &Snapshot| {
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
    macro_rules! go {
        ($engine:ident, $scenario:expr) => {{
            let on_output = |s: $engine::output::RunStatus, x: &Snapshot| on_output(s.into(), x);
            let times = &options.render.times;
            let s = match start {
                Start::New | Start::Replace => {
                    $engine::output::run($scenario, out, times, on_output)
                }
                Start::Resume => $engine::output::resume($scenario, out, times, on_output),
            }?;
            (s.grains, s.perf.steps, s.perf.wall_s, s.end.state_hash)
        }};
    }
    let summary = match &scenario {
        Scenario::Two(scenario) => go!(talus2d, scenario),
        Scenario::Three(scenario) => go!(talus3d, scenario),
    };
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
struct Recorder {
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
        let series = dir.join("series.csv");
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
        outputs.movie = movie::encode(dir);
        Ok(outputs)
    }
}

/// The data files of a run, beside its snapshots, VTK files and images.
const RUN_FILES: [&str; 6] = [
    measure::SCENARIO,
    "series.csv",
    "summary.json",
    talus2d::output::CHECKPOINT,
    measure::CSV,
    measure::JSON,
];

/// Whether `rundir` holds a run, finished or not.
fn holds_run(rundir: &Path) -> bool {
    RUN_FILES[1..].iter().any(|name| rundir.join(name).exists()) || store::list(rundir).is_ok()
}

/// Removes every output of the run in `rundir`, where there is one; other files stay.
fn remove_run(rundir: &Path) -> Result<()> {
    RUN_FILES
        .iter()
        .try_for_each(|name| store::remove(&rundir.join(name)))?;
    store::clear_snapshots(rundir)?;
    clear_images(rundir)?;
    vtk::prepare(rundir)
}

/// Removes the images of an earlier drawing of `rundir` (frames, figures, plots, movie), so
/// that none outlives its data.
fn clear_images(rundir: &Path) -> Result<()> {
    store::clear_images(rundir, &[figures::EVOLUTION, figures::FINAL, movie::FILE])?;
    figures::clear_plots(&rundir.join(figures::PLOTS))
}

/// Prints where the images went.
fn report(dir: &Path, outputs: &Outputs) {
    if outputs.frames > 0 {
        println!(
            "{} frames in {} ({:.0} ms each)",
            outputs.frames,
            dir.join(store::FRAMES).display(),
            1e3 * outputs.frame_s
        );
    }
    for path in outputs.figures.iter().chain(&outputs.movie) {
        println!("{}", path.display());
    }
    if !outputs.plots.is_empty() {
        println!(
            "{} plots in {}",
            outputs.plots.len(),
            dir.join("plots").display()
        );
    }
}

fn progress_bar(length: u64, template: &str) -> ProgressBar {
    let bar = ProgressBar::new(length);
    bar.set_style(ProgressStyle::with_template(template).expect("a valid template"));
    bar
}

/// The progress of a run, whichever the dimension.
struct RunStatus {
    time: f64,
    duration: f64,
    steps: u64,
    settling: bool,
    interval: Option<u64>,
    extra: bool,
    last: bool,
}

impl From<talus2d::output::RunStatus> for RunStatus {
    fn from(s: talus2d::output::RunStatus) -> Self {
        RunStatus {
            time: s.time,
            duration: s.duration,
            steps: s.steps,
            settling: s.settling,
            interval: s.interval,
            extra: s.extra,
            last: s.last,
        }
    }
}

impl From<talus3d::output::RunStatus> for RunStatus {
    fn from(s: talus3d::output::RunStatus) -> Self {
        RunStatus {
            time: s.time,
            duration: s.duration,
            steps: s.steps,
            settling: s.settling,
            interval: s.interval,
            extra: s.extra,
            last: s.last,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn sizes_are_width_by_height_within_bounds() {
        assert_eq!(parse_size("1280x720"), Ok((1280, 720)));
        assert_eq!(parse_size("64X48"), Ok((64, 48)));
        for bad in ["1280", "x720", "12.5x10", "-3x4", "8x8", "9000x100", ""] {
            assert!(parse_size(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn the_default_times_are_the_papers_as_typed_and_the_version_names_talus() {
        let cli = Cli::try_parse_from(["talus", "render", "runs/a"]).unwrap();
        let Some(Command::Render { render, .. }) = cli.command else {
            panic!("not the render command");
        };
        assert_eq!(render.options().unwrap().times, figures::DEFAULT_TIMES);
        let version = Cli::command().render_version();
        assert!(version.starts_with("talus 0."), "{version}");
        assert!(version.contains(" ("), "no commit in {version}");
    }

    #[test]
    fn render_options_are_parsed_and_bad_ones_refused() {
        let cli = Cli::try_parse_from([
            "talus",
            "render",
            "runs/a",
            "--color",
            "force",
            "--view",
            "cut",
            "--size",
            "640x360",
            "--times",
            "0,1.5",
            "--force-scale",
            "2e-5",
        ])
        .expect("good options");
        let Some(Command::Render { rundir, render }) = cli.command else {
            panic!("not the render command");
        };
        assert_eq!(rundir, Path::new("runs/a"));
        let options = render.options().unwrap();
        assert_eq!(
            options.style,
            FrameStyle {
                color: ColorMode::Force,
                size: (640, 360),
                view: View::Cut,
                force_scale: Some(2e-5),
            }
        );
        assert_eq!(options.times, [0.0, 1.5]);
        for bad in [
            ["--color", "pink"],
            ["--view", "below"],
            ["--size", "big"],
            ["--times", "-1"],
            ["--force-scale", "0"],
        ] {
            let args = ["talus", "render", "runs/a"].into_iter().chain(bad);
            let error = Cli::try_parse_from(args).err().expect("refused");
            assert!(error.to_string().contains(bad[1]), "{error}");
        }
    }

    #[test]
    fn the_defaults_are_the_papers_times_and_a_720p_frame() {
        let cli = Cli::try_parse_from(["talus", "run", "a.toml"]).unwrap();
        let Some(Command::Run { render, .. }) = cli.command else {
            panic!("not the run command");
        };
        assert_eq!(render.options().unwrap(), RenderOptions::default());
    }
}
