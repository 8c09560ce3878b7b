//! The commands: what `talus` does with its arguments, and how it reports and exits.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Parser;

use crate::args::{Cli, Command, DEFAULT_SCENARIO, RunOptions};
use crate::run::{Outputs, Start, render_run, run_data, run_scenario};
use crate::shared::{default_out, folder_of, read};
use crate::{bench, check, converge, measure, store, sweep};

/// The exit status of a failed command: 128 plus the signal's number for a run a signal
/// stopped (130 for SIGINT, 143 for SIGTERM), else 2.
pub fn exit_code(error: &anyhow::Error) -> u8 {
    let signal = error
        .downcast_ref::<talus2d::output::RunError>()
        .and_then(|e| e.signal())
        .or_else(|| (error.downcast_ref::<talus3d::output::RunError>()).and_then(|e| e.signal()));
    signal.map_or(2, |s| (128 + s).min(255) as u8)
}

/// Runs the command line with the process's arguments.
pub fn main() -> Result<()> {
    let cli = Cli::parse();
    set_threads(match &cli.command {
        Some(Command::Run { threads, .. } | Command::Check { threads, .. })
        | Some(Command::Bench { threads, .. }) => *threads,
        _ => None,
    })?;
    if matches!(
        cli.command,
        None | Some(Command::Run { .. } | Command::Check { .. })
    ) {
        crate::run::stop_runs_on_signals()?;
    }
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
        Some(Command::Check {
            files, out, jobs, ..
        }) => {
            let files = if files.is_empty() {
                check::default_scenarios(Path::new(check::SCENARIOS))?
            } else {
                files
            };
            let jobs = jobs.unwrap_or_else(rayon::current_num_threads).max(1);
            // the runs' times added up, shared among the jobs
            let (estimate, how) = check::estimate(&files, &out)?;
            let at_once = jobs.min(files.len()).max(1) as f64;
            let plural = if files.len() == 1 { "" } else { "s" };
            println!(
                "checking {} scenario{plural}: about {:.0} min ({how})",
                files.len(),
                (estimate / at_once / 60.0).ceil()
            );
            let rows = check::check(&files, &out, jobs)?;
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
pub(crate) fn sweep_options(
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
pub(crate) fn set_threads(threads: Option<usize>) -> Result<()> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .use_current_thread()
        .build_global()
        .context("cannot set the thread count")
}

/// The default pile (`talus` with no command), rendered into `renders/<scenario name>`: the
/// README's main job, whose folder is its own (each run replaces it).
pub(crate) fn run_default(path: &Path, text: &str, options: &RunOptions) -> Result<()> {
    let out = folder_of(Path::new("renders"), path);
    let outputs = run_scenario(path, text, &out, options, Start::Replace)?;
    report(&out, &outputs);
    Ok(())
}

/// Prints where the images went.
pub(crate) fn report(dir: &Path, outputs: &Outputs) {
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
