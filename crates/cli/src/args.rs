//! The command line's arguments: the commands and their options, parsed and checked by clap.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::{Args, Parser, Subcommand};

use crate::frames::{ColorMode, FrameStyle, View};
use crate::{bench, figures, store, sweep};

/// The scenario `talus` runs when given no command: the quick 2D dry pile.
pub(crate) const DEFAULT_SCENARIO: (&str, &str) = (
    "assets/scenarios/quick-2d-dry.toml",
    include_str!("../../../assets/scenarios/quick-2d-dry.toml"),
);

/// `talus --version`: the version and the commit built (`build.rs`).
pub(crate) const VERSION: &str =
    concat!(env!("CARGO_PKG_VERSION"), " (", env!("TALUS_COMMIT"), ")");

/// talus: dry and wet granular piles by Non-Smooth Contact Dynamics.
///
/// With no command, runs the quick 2D dry pile into renders/quick-2d-dry.
#[derive(Parser)]
#[command(name = "talus", version = VERSION, about)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Option<Command>,
}

#[derive(Subcommand)]
pub(crate) enum Command {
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
    /// when any value is off. The five quick presets take about three minutes on 2 cores.
    Check {
        /// The scenarios. Default: every assets/scenarios/quick-*.toml with an [expect] table.
        files: Vec<PathBuf>,
        /// The folder of the runs, one subfolder per scenario.
        #[arg(long, default_value = "runs/check")]
        out: PathBuf,
        /// Worker threads. Default: all cores. Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Scenarios run at once, each on its share of the threads. Default: one per thread.
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Run a scenario over the grid of values of one or more keys, as parallel `talus run`
    /// processes: writes sweep.csv (a row per point) and sweep.png (the final angles). Points
    /// already run in the folder are not run again; a point stopped part-way goes on from its
    /// checkpoint.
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
    /// angle_vs_tolerance.png. Points already run in the folder are not run again; a point
    /// stopped part-way goes on from its checkpoint.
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
pub(crate) struct RenderArgs {
    /// What the grains' colours show.
    #[arg(long, value_enum, default_value_t)]
    pub(crate) color: ColorMode,
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub(crate) size: (u32, u32),
    /// The view of a 3D run (a 2D run is always seen face on).
    #[arg(long, value_enum, default_value_t)]
    pub(crate) view: View,
    /// Times (s) of the evolution figure's panels, comma-separated: the nearest snapshots are
    /// shown, and times past the run's end skipped.
    #[arg(long, value_delimiter = ',', value_parser = parse_time,
          default_value = figures::DEFAULT_TIMES_ARG)]
    pub(crate) times: Vec<f64>,
    /// The normal force (N) drawn half a mean radius wide by --color force, the same in
    /// every frame. Default: the mean contact force of the first snapshot.
    #[arg(long, value_parser = parse_force)]
    pub(crate) force_scale: Option<f64>,
}

impl RenderArgs {
    pub(crate) fn options(self) -> Result<RenderOptions> {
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
pub(crate) fn parse_size(text: &str) -> Result<(u32, u32), String> {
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
pub(crate) fn parse_force(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(f) if f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(format!("{text:?} is not a force in newtons (more than 0)")),
    }
}

/// A time in seconds, finite and not negative.
pub(crate) fn parse_time(text: &str) -> Result<f64, String> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;
    use std::path::Path;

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
