//! The `talus` command line.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// The scenario `talus` runs when given no command: the quick 2D dry pile.
const DEFAULT_SCENARIO: (&str, &str) = (
    "assets/scenarios/quick-2d-dry.toml",
    include_str!("../../../assets/scenarios/quick-2d-dry.toml"),
);

/// talus: dry and wet granular piles by Non-Smooth Contact Dynamics.
///
/// With no command, runs the quick 2D dry pile into renders/quick-2d-dry.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file: writes series.csv and summary.json into the run folder.
    Run {
        /// The scenario (TOML).
        scenario: PathBuf,
        /// The run folder. Default: renders/<scenario name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads. Default: all cores. Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
}

/// Runs the command line with the process's arguments.
pub fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        None => {
            let (path, text) = DEFAULT_SCENARIO;
            run(Path::new(path), text, None, None)
        }
        Some(Command::Run {
            scenario,
            out,
            threads,
        }) => {
            let text = std::fs::read_to_string(&scenario)
                .with_context(|| format!("cannot read {}", scenario.display()))?;
            run(&scenario, &text, out, threads)
        }
    }
}

fn run(path: &Path, text: &str, out: Option<PathBuf>, threads: Option<usize>) -> Result<()> {
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("cannot set the thread count")?;
    }
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    let out = out.unwrap_or_else(|| Path::new("renders").join(name));
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {msg} (eta {eta})",
        )
        .expect("a valid template"),
    );
    let started = std::time::Instant::now();
    let progress = |s: RunStatus| {
        bar.set_position((1000.0 * s.time / s.duration) as u64);
        let rate = s.steps as f64 / started.elapsed().as_secs_f64();
        bar.set_message(format!("t = {:.3} / {:.3} s, {rate:.0} steps/s", s.time, s.duration));
    };
    let summary = match dim_of(path, text)? {
        2 => {
            let scenario = talus2d::scenario::Scenario::parse(text, path)?;
            let s = talus2d::output::run(&scenario, &out, |s| progress(s.into()))?;
            (s.grains, s.perf.steps, s.perf.wall_s, s.end.state_hash)
        }
        3 => {
            let scenario = talus3d::scenario::Scenario::parse(text, path)?;
            let s = talus3d::output::run(&scenario, &out, |s| progress(s.into()))?;
            (s.grains, s.perf.steps, s.perf.wall_s, s.end.state_hash)
        }
        d => bail!("{}: dim: must be 2 or 3, not {d}", path.display()),
    };
    bar.finish_and_clear();
    let (grains, steps, wall, hash) = summary;
    println!(
        "{}: {grains} grains, {steps} steps in {wall:.1} s (state {hash}); outputs in {}",
        path.display(),
        out.display()
    );
    Ok(())
}

/// The progress of a run, whichever the dimension.
struct RunStatus {
    time: f64,
    duration: f64,
    steps: u64,
}

impl From<talus2d::output::RunStatus> for RunStatus {
    fn from(s: talus2d::output::RunStatus) -> Self {
        RunStatus { time: s.time, duration: s.duration, steps: s.steps }
    }
}

impl From<talus3d::output::RunStatus> for RunStatus {
    fn from(s: talus3d::output::RunStatus) -> Self {
        RunStatus { time: s.time, duration: s.duration, steps: s.steps }
    }
}

/// The `dim` key of a scenario, read before choosing the 2D or the 3D build.
fn dim_of(path: &Path, text: &str) -> Result<i64> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("{}: {}", path.display(), e.message()))?;
    match table.get("dim") {
        Some(toml::Value::Integer(d)) => Ok(*d),
        Some(other) => bail!("{}: dim: must be 2 or 3, not {other}", path.display()),
        None => bail!("{}: dim: missing key (2 or 3)", path.display()),
    }
}
