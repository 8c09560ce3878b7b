//! `talus converge`: how a scenario's final values depend on the solver's tolerance and on the
//! time step. A [`sweep`](crate::sweep) over the tolerance (three values, each a third of the
//! one before, by default) and `dt` (the scenario's and half of it), and over seeds when asked
//! (a pile's final state is chaotic: the seeds' spread says which changes can be resolved);
//! then `converge.md` (the table, with each setting's change to the next tighter one and the
//! verdict) and `angle_vs_tolerance.png`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use talus_render::plot::{Chart, PlotAxis};
use toml::Value;

use crate::sweep::{self, Axis, PointResult, SweepOptions};

/// A setting has converged when the next tighter one moves no judged angle by more than this
/// (deg)...
pub const ANGLE_LIMIT_DEG: f64 = 0.5;
/// ...and the height and packing by no more than this fraction.
pub const RELATIVE_LIMIT: f64 = 0.01;

/// The angles judged: the fitted and the flank angles, both sides, and in 3D the mean flank
/// over the sectors.
const ANGLES: [&str; 5] = [
    "angle_left_fit_deg",
    "angle_right_fit_deg",
    "angle_left_flank_deg",
    "angle_right_flank_deg",
    "angle_sectors_flank_mean_deg",
];
/// The values judged relative to their size.
const RELATIVE: [&str; 2] = ["height_m", "packing_fraction"];

/// What a convergence study runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// The tolerance's key: `solver.displacement_tol` where the scenario sets it, else
    /// `solver.tol`.
    pub key: &'static str,
    /// The tolerances, loosest first.
    pub tols: Vec<f64>,
    /// The time steps (s), longest first.
    pub dts: Vec<f64>,
    /// The seeds; empty: the scenario's own.
    pub seeds: Vec<i64>,
}

impl Study {
    /// The study of the scenario `text` (from `path`): the given tolerances, time steps and
    /// seeds, and where none are given, the scenario's tolerance with a third and a ninth of
    /// it, and its `dt` with half of it.
    pub fn of(path: &Path, text: &str, tols: &[f64], dts: &[f64], seeds: &[i64]) -> Result<Study> {
        let doc: Value = toml::from_str(text)
            .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message()))?;
        let solver = doc.get("solver");
        let number = |v: &Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        let (key, tol) = match solver.and_then(|s| s.get("displacement_tol")) {
            Some(tol) => ("solver.displacement_tol", number(tol)),
            None => {
                let default = talus2d::SolverParams::default().tol;
                let tol = solver.and_then(|s| s.get("tol"));
                ("solver.tol", tol.map_or(Some(default), number))
            }
        };
        let dt = doc.get("dt").and_then(number);
        let given_or = |given: &[f64], own: Option<f64>, name: &str, factors: &[f64]| {
            let mut values = if given.is_empty() {
                let own = own.with_context(|| {
                    format!("{}: no number `{name}` to start from", path.display())
                })?;
                factors.iter().map(|f| significant(own * f)).collect()
            } else {
                given.to_vec()
            };
            if let Some(bad) = values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                bail!("{name} {bad}: not a positive number");
            }
            values.sort_by(|a, b| b.total_cmp(a));
            values.dedup();
            Ok(values)
        };
        let key_name = key.rsplit('.').next().expect("a dotted key");
        Ok(Study {
            key,
            tols: given_or(tols, tol, key_name, &[1.0, 1.0 / 3.0, 1.0 / 9.0])?,
            dts: given_or(dts, dt, "dt", &[1.0, 0.5])?,
            seeds: seeds.to_vec(),
        })
    }

    /// The sweep's keys: the seed (when given), the tolerance, the time step.
    fn axes(&self) -> Vec<Axis> {
        let floats = |values: &[f64]| values.iter().map(|v| Value::Float(*v)).collect();
        let mut axes = Vec::new();
        if !self.seeds.is_empty() {
            let seeds = self.seeds.iter().map(|s| Value::Integer(*s)).collect();
            axes.push(axis("seed", seeds));
        }
        axes.push(axis(self.key, floats(&self.tols)));
        axes.push(axis("dt", floats(&self.dts)));
        axes
    }
}

fn axis(path: &str, values: Vec<Value>) -> Axis {
    Axis {
        name: path.to_owned(),
        path: path.to_owned(),
        values,
    }
}

/// `v` to four significant digits: a third of 3e-8 is 1e-8, not 1.0000000000000001e-8.
fn significant(v: f64) -> f64 {
    format!("{v:.3e}")
        .parse()
        .expect("a formatted float parses")
}

/// One tolerance and time step: the mean of its runs over the seeds, and their spread.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    /// The solver's tolerance.
    pub tol: f64,
    /// The time step (s).
    pub dt: f64,
    /// The mean over the seeds of each of the sweep's final values.
    pub mean: Vec<f64>,
    /// Their standard deviation over the seeds (0 with one seed).
    pub spread: Vec<f64>,
    /// Mean solver sweeps a step, over the seeds.
    pub sweeps_per_step: f64,
    /// Mean wall-clock time of a run (s).
    pub wall_s: f64,
}

impl Setting {
    fn mean_of(&self, column: &str) -> f64 {
        self.mean[column_index(column)]
    }

    fn spread_of(&self, column: &str) -> f64 {
        self.spread[column_index(column)]
    }

    /// The largest change of a judged angle (deg) and of a relative value (fraction) from
    /// `self` to `other`; NaN angles (a side with no slope) on both are skipped.
    pub fn change_to(&self, other: &Setting) -> (f64, f64) {
        let change = |c: &str| (other.mean_of(c) - self.mean_of(c)).abs();
        let angle = ANGLES.iter().map(|c| change(c)).filter(|d| !d.is_nan());
        let relative = RELATIVE.iter().map(|c| change(c) / self.mean_of(c).abs());
        // a NaN on one side only is a change the limits cannot pass
        let lost = ANGLES
            .iter()
            .any(|c| self.mean_of(c).is_nan() != other.mean_of(c).is_nan());
        let angle = angle.fold(if lost { f64::INFINITY } else { 0.0 }, f64::max);
        (angle, relative.fold(0.0, |a, r| a.max(r)))
    }
}

/// Whether a change passes the limits.
fn within((angle, relative): (f64, f64)) -> bool {
    angle <= ANGLE_LIMIT_DEG && relative <= RELATIVE_LIMIT
}

fn column_index(column: &str) -> usize {
    let k = sweep::COLUMNS.iter().position(|c| *c == column);
    k.expect("a column of sweep.csv")
}

/// What a convergence study found and wrote.
#[derive(Clone, Debug)]
pub struct ConvergeReport {
    /// The settings, by time step (longest first) then tolerance (loosest first).
    pub settings: Vec<Setting>,
    /// Points that were not run again.
    pub reused: usize,
    /// The loosest tolerance whose next tighter one (at the longest time step) passes the
    /// limits; none when no pair of tolerances run does.
    pub converged_tol: Option<f64>,
    /// `converge.md`: the table and the verdict.
    pub table: PathBuf,
    /// `angle_vs_tolerance.png`.
    pub plot: PathBuf,
    /// The table's text, as written.
    pub text: String,
}

/// Runs `study` of `scenario` as a sweep into `options.out` and writes its table and plot.
pub fn converge(scenario: &Path, study: &Study, options: &SweepOptions) -> Result<ConvergeReport> {
    let axes = study.axes();
    let report = sweep::sweep(scenario, &axes, options)?;
    let settings = settings(study, &report.points);
    let by_dt: Vec<&[Setting]> = settings.chunks(study.tols.len()).collect();
    let converged_tol = by_dt[0]
        .windows(2)
        .find(|pair| within(pair[0].change_to(&pair[1])))
        .map(|pair| pair[0].tol);
    let text = table(scenario, study, &settings, converged_tol);
    let table = options.out.join("converge.md");
    crate::store::write_atomic(&table, text.as_bytes())?;
    let plot = options.out.join("angle_vs_tolerance.png");
    plot_angles(study, &settings, &plot)?;
    Ok(ConvergeReport {
        settings,
        reused: report.reused,
        converged_tol,
        table,
        plot,
        text,
    })
}

/// The points grouped by time step then tolerance, averaged over the seeds.
fn settings(study: &Study, points: &[PointResult]) -> Vec<Setting> {
    let seeded = usize::from(!study.seeds.is_empty());
    let value = |v: &Value| v.as_float().expect("the study's values are floats");
    let mut settings = Vec::new();
    for &dt in &study.dts {
        for &tol in &study.tols {
            let runs: Vec<&PointResult> = points
                .iter()
                .filter(|p| {
                    value(&p.settings[seeded]) == tol && value(&p.settings[seeded + 1]) == dt
                })
                .collect();
            let n = runs.len() as f64;
            let mean_of =
                |f: &dyn Fn(&PointResult) -> f64| runs.iter().map(|p| f(p)).sum::<f64>() / n;
            let columns = 0..sweep::COLUMNS.len();
            let mean: Vec<f64> = columns.clone().map(|c| mean_of(&|p| p.finals[c])).collect();
            let spread = columns
                .map(|c| {
                    let m = mean[c];
                    let var = mean_of(&|p| (p.finals[c] - m).powi(2));
                    if n > 1.0 {
                        (var * n / (n - 1.0)).sqrt()
                    } else {
                        0.0
                    }
                })
                .collect();
            settings.push(Setting {
                tol,
                dt,
                mean,
                spread,
                sweeps_per_step: mean_of(&|p| p.sweeps_per_step),
                wall_s: mean_of(&|p| p.wall_s),
            });
        }
    }
    settings
}

/// `converge.md`: a row per setting with its change to the next tighter tolerance (and, for
/// the longest step, to the next shorter step), then the verdict.
fn table(scenario: &Path, study: &Study, settings: &[Setting], converged: Option<f64>) -> String {
    let seeds = match study.seeds.len() {
        0 => String::from("its own seed"),
        n => format!(
            "{n} seeds ({}), means with their spread (standard deviation)",
            study
                .seeds
                .iter()
                .map(i64::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut text = format!(
        "# Convergence of {}\n\n`{}` and `dt`, {seeds}. \"next tol\": the largest change of an \
         angle (fit, flank) and of the height or packing at the next tighter tolerance; \
         \"dt/2\": the same at the next shorter step. Limits: {ANGLE_LIMIT_DEG} deg and {} %.\n\n",
        scenario.display(),
        study.key,
        100.0 * RELATIVE_LIMIT,
    );
    text += "| tol | dt (s) | fit L / R (deg) | flank L / R (deg) | sectors' flank (deg) \
             | height (mm) | packing | coordination | sweeps/step | wall (s) | next tol | dt/2 |\n";
    text += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    let n_tol = study.tols.len();
    for (k, s) in settings.iter().enumerate() {
        let shown = |c: &str, scale: f64, digits: usize| {
            let (m, d) = (scale * s.mean_of(c), scale * s.spread_of(c));
            if m.is_nan() {
                String::from("–")
            } else if study.seeds.len() > 1 {
                format!("{m:.digits$} ± {d:.digits$}")
            } else {
                format!("{m:.digits$}")
            }
        };
        let change = |other: Option<&Setting>| {
            other.map_or(String::from("–"), |o| {
                let (angle, relative) = s.change_to(o);
                let mark = if within((angle, relative)) {
                    ""
                } else {
                    " ✗"
                };
                format!("{angle:.2}°, {:.2} %{mark}", 100.0 * relative)
            })
        };
        let next_tol = if (k + 1) % n_tol == 0 {
            None
        } else {
            settings.get(k + 1)
        };
        let next_dt = settings.get(k + n_tol);
        writeln!(
            text,
            "| {:e} | {:e} | {} / {} | {} / {} | {} | {} | {} | {} | {:.1} | {:.0} | {} | {} |",
            s.tol,
            s.dt,
            shown("angle_left_fit_deg", 1.0, 1),
            shown("angle_right_fit_deg", 1.0, 1),
            shown("angle_left_flank_deg", 1.0, 1),
            shown("angle_right_flank_deg", 1.0, 1),
            shown("angle_sectors_flank_mean_deg", 1.0, 1),
            shown("height_m", 1e3, 2),
            shown("packing_fraction", 1.0, 3),
            shown("coordination", 1.0, 2),
            s.sweeps_per_step,
            s.wall_s,
            change(next_tol),
            change(next_dt),
        )
        .expect("writing to a String");
    }
    text += "\n";
    text += &match converged {
        Some(tol) => format!(
            "Converged in the tolerance at {} = {tol:e} (dt = {:e} s): the next tighter one \
             moves no angle by more than {ANGLE_LIMIT_DEG} deg and the height and packing by \
             less than {} %.\n",
            study.key,
            study.dts[0],
            100.0 * RELATIVE_LIMIT
        ),
        None => format!(
            "Not converged in the tolerance: no tolerance run (dt = {:e} s) is within the \
             limits of the next tighter one. Run tighter ones (--tol) or more seeds (--seeds) \
             to tell a trend from the chaotic spread.\n",
            study.dts[0]
        ),
    };
    text
}

/// `angle_vs_tolerance.png`: the mean fitted and flank angles (left and right averaged), and
/// in 3D the sectors' mean flank, against the tolerance on a log axis, a line of each per
/// time step; over several seeds, with the standard error of each mean as a bar.
fn plot_angles(study: &Study, settings: &[Setting], path: &Path) -> Result<()> {
    let seeds = study.seeds.len();
    // the standard error of a mean over the seeds (none with one seed); the two sides'
    // spreads are pooled as those of independent values, one flank not holding up the other
    let error = |spread: f64| {
        if seeds > 1 {
            spread / (seeds as f64).sqrt()
        } else {
            0.0
        }
    };
    let (mut series, mut errors) = (Vec::new(), Vec::new());
    for (dt, group) in study.dts.iter().zip(settings.chunks(study.tols.len())) {
        for (method, left, right) in [
            ("fit", "angle_left_fit_deg", "angle_right_fit_deg"),
            ("flank", "angle_left_flank_deg", "angle_right_flank_deg"),
        ] {
            let points = group
                .iter()
                .map(|s| (s.tol, 0.5 * (s.mean_of(left) + s.mean_of(right))))
                .collect();
            series.push((format!("{method}, dt = {dt:e} s"), points));
            let pooled = |s: &Setting| 0.5 * s.spread_of(left).hypot(s.spread_of(right));
            errors.push(group.iter().map(|s| error(pooled(s))).collect());
        }
        let sectors = "angle_sectors_flank_mean_deg";
        let measured: Vec<&Setting> = group
            .iter()
            .filter(|s| s.mean_of(sectors).is_finite())
            .collect();
        if !measured.is_empty() {
            let points = measured.iter().map(|s| (s.tol, s.mean_of(sectors)));
            series.push((format!("sectors' flank, dt = {dt:e} s"), points.collect()));
            errors.push(
                measured
                    .iter()
                    .map(|s| error(s.spread_of(sectors)))
                    .collect(),
            );
        }
    }
    let title = match seeds {
        0 | 1 => String::from("final angles against the solver's tolerance"),
        n => format!("final angles, ± standard error of {n} seeds"),
    };
    let chart = Chart {
        title: &title,
        x: PlotAxis::log(study.key),
        y: PlotAxis::linear("angle, left and right averaged (deg)"),
        series: &series,
        errors: &errors,
    };
    let image = talus_render::plot::panels(&[chart], 1, crate::figures::PLOT_SIZE)
        .with_context(|| format!("cannot draw {}", path.display()))?;
    crate::store::save_png(&image, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENARIO: &str = "dim = 2\ndt = 1e-4\n[solver]\ndisplacement_tol = 3e-8\n";

    #[test]
    fn the_default_study_divides_the_tolerance_by_three_and_halves_the_step() {
        let study = Study::of(Path::new("a.toml"), SCENARIO, &[], &[], &[]).unwrap();
        assert_eq!(study.key, "solver.displacement_tol");
        assert_eq!(study.tols, [3e-8, 1e-8, 3.333e-9]);
        assert_eq!(study.dts, [1e-4, 5e-5]);
        let names: Vec<_> = study.axes().iter().map(|a| a.path.clone()).collect();
        assert_eq!(names, ["solver.displacement_tol", "dt"]);
    }

    #[test]
    fn given_values_are_sorted_loosest_first_and_seeds_come_first() {
        let study = Study::of(
            Path::new("a"),
            "dt = 1e-4\n",
            &[1e-5, 1e-4],
            &[1e-5],
            &[1, 2],
        )
        .unwrap();
        assert_eq!(
            study.key, "solver.tol",
            "no displacement_tol: the relative one"
        );
        assert_eq!(study.tols, [1e-4, 1e-5]);
        assert_eq!(study.axes()[0].path, "seed");
        let bad = Study::of(Path::new("a"), SCENARIO, &[-1.0], &[], &[]);
        assert!(bad.unwrap_err().to_string().contains("-1"));
    }

    fn setting(angle: f64, height: f64) -> Setting {
        let mut mean = vec![0.6; sweep::COLUMNS.len()];
        for c in ANGLES {
            mean[column_index(c)] = angle;
        }
        mean[column_index("height_m")] = height;
        Setting {
            tol: 1.0,
            dt: 1.0,
            spread: vec![0.0; mean.len()],
            mean,
            sweeps_per_step: 1.0,
            wall_s: 1.0,
        }
    }

    #[test]
    fn a_change_passes_only_within_both_limits() {
        let base = setting(30.0, 0.010);
        assert!(within(base.change_to(&setting(30.4, 0.01009))));
        assert!(!within(base.change_to(&setting(30.6, 0.010))));
        assert!(!within(base.change_to(&setting(30.0, 0.0102))));
        // a slope that appears or vanishes is not converged
        assert!(!within(base.change_to(&setting(f64::NAN, 0.010))));
        assert!(within(
            setting(f64::NAN, 0.01).change_to(&setting(f64::NAN, 0.01))
        ));
    }
}
