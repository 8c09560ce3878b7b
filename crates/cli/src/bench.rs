//! `talus bench`: the standard scenarios timed, each a run of the library's run loop in its
//! folder beside the table (`out/<case>/`, as `talus run --no-render` writes it).
//!
//! A case is the paper's dry preset of its dimension (`paper-2d-dry`, `paper-3d-dry`) with
//! `N` grains: the enclosure, the floor and the domain scaled by `(N / 20 000)^(1/dim)`, so
//! that every case fills its enclosure to the paper's aspect. Each case settles its deposit,
//! then runs the lift for the scenario's duration (4 s) or `--duration`; only the lift is
//! timed. `scripts/compare-peers` runs the MigFlow and Rapier runners on the same enclosure
//! (the `width_m` of the case's line).

use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};
use toml::Value;

use crate::engine::{Scenario, with_engine};

/// The presets the cases scale, with the number of grains they hold.
const BASES: [(u8, &str, &str); 2] = [
    (
        2,
        "assets/scenarios/paper-2d-dry.toml",
        include_str!("../../../assets/scenarios/paper-2d-dry.toml"),
    ),
    (
        3,
        "assets/scenarios/paper-3d-dry.toml",
        include_str!("../../../assets/scenarios/paper-3d-dry.toml"),
    ),
];

/// Grains of the paper presets.
const BASE_GRAINS: f64 = 20_000.0;

/// The standard cases (issue 6): 2D with 2 000, 5 000 and 20 000 grains, 3D with 2 000 and
/// 20 000.
pub const STANDARD: [Case; 5] = [
    Case {
        dim: 2,
        grains: 2_000,
    },
    Case {
        dim: 2,
        grains: 5_000,
    },
    Case {
        dim: 2,
        grains: 20_000,
    },
    Case {
        dim: 3,
        grains: 2_000,
    },
    Case {
        dim: 3,
        grains: 20_000,
    },
];

/// Simulated seconds of lift of `talus bench` without `--case`.
pub const QUICK_LIFT_S: f64 = 0.1;

/// A pile of `grains` grains in `dim` dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Case {
    /// 2 or 3.
    pub dim: u8,
    /// Number of grains.
    pub grains: usize,
}

impl Case {
    /// Parses `2d-2000` or `3d-20000`.
    pub fn parse(text: &str) -> Result<Case, String> {
        let bad = || format!("{text:?} is not a case like 2d-2000 or 3d-20000");
        let (dim, grains) = text.split_once('-').ok_or_else(bad)?;
        let dim = match dim {
            "2d" => 2,
            "3d" => 3,
            _ => return Err(bad()),
        };
        let grains: usize = grains.parse().map_err(|_| bad())?;
        if grains == 0 {
            return Err(format!("{text:?}: a case needs grains"));
        }
        Ok(Case { dim, grains })
    }

    /// `2d-2000`.
    pub fn name(&self) -> String {
        format!("{}d-{}", self.dim, self.grains)
    }

    /// The factor on the paper preset's lengths.
    fn scale(&self) -> f64 {
        (self.grains as f64 / BASE_GRAINS).powf(1.0 / f64::from(self.dim))
    }

    /// The case's scenario as TOML text, its lift lasting `duration` seconds (default: the
    /// preset's) and starting after `rest` seconds, and the width of its enclosure (m).
    pub fn scenario(&self, duration: Option<f64>, rest: f64) -> Result<(String, f64)> {
        let (_, file, text) = BASES
            .iter()
            .find(|(dim, ..)| *dim == self.dim)
            .expect("a case is 2D or 3D");
        let mut doc: Value = toml::from_str(text).context(*file)?;
        let f = self.scale();
        let horizontal = usize::from(self.dim) - 1;
        // every length of the enclosure (the deposit fills it `within`), the floor's and the
        // domain's horizontal extents
        let lengths: [(&str, usize); 7] = [
            ("wall.1.shape.radius", 1),
            ("wall.1.shape.height", 1),
            ("wall.1.shape.center", usize::from(self.dim)),
            ("wall.0.shape.half_extents", horizontal),
            ("wall.0.shape.center", horizontal),
            ("domain.min", horizontal),
            ("domain.max", horizontal),
        ];
        for (path, components) in lengths {
            let scaled = scaled(lookup(&doc, path, file)?, f, components)
                .ok_or_else(|| anyhow!("{file}: `{path}` is not a length"))?;
            crate::sweep::set(&mut doc, path, &scaled).map_err(|e| anyhow!("{file}: {e}"))?;
        }
        let count = Value::Integer(self.grains as i64);
        crate::sweep::set(&mut doc, "grains.0.fill.count", &count)
            .map_err(|e| anyhow!("{file}: {e}"))?;
        let lift = match duration {
            Some(duration) => duration,
            None => lookup(&doc, "duration", file)?
                .as_float()
                .ok_or_else(|| anyhow!("{file}: the duration is not a number"))?,
        };
        if duration.is_some() || rest > 0.0 {
            crate::sweep::set(&mut doc, "duration", &Value::Float(rest + lift))
                .map_err(|e| anyhow!("{file}: {e}"))?;
        }
        if rest > 0.0 {
            crate::sweep::set(&mut doc, "wall.1.lift.start", &Value::Float(rest))
                .map_err(|e| anyhow!("{file}: {e}"))?;
        }
        let radius = lookup(&doc, "wall.1.shape.radius", file)?
            .as_float()
            .ok_or_else(|| anyhow!("{file}: the enclosure's radius is not a number"))?;
        Ok((toml::to_string(&doc)?, 2.0 * radius))
    }
}

/// The value at the dotted `path` of `doc`.
fn lookup<'a>(doc: &'a Value, path: &str, file: &str) -> Result<&'a Value> {
    path.split('.')
        .try_fold(doc, |node, key| match key.parse::<usize>() {
            Ok(index) => node.get(index),
            Err(_) => node.get(key),
        })
        .ok_or_else(|| anyhow!("{file}: no `{path}`"))
}

/// A number times `f`, or an array whose first `components` numbers are multiplied by `f`.
fn scaled(value: &Value, f: f64, components: usize) -> Option<Value> {
    match value {
        Value::Float(x) => Some(Value::Float(x * f)),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(k, item)| {
                let x = item.as_float()?;
                Some(Value::Float(if k < components { x * f } else { x }))
            })
            .collect::<Option<Vec<_>>>()
            .map(Value::Array),
        _ => None,
    }
}

/// What a case measured of itself.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timing {
    /// The case.
    pub name: String,
    /// Grains at the start.
    pub grains: usize,
    /// Width of the enclosure (m).
    pub width_m: f64,
    /// Threads of the pool it ran on.
    pub threads: usize,
    /// Wall-clock time of the settling (s).
    pub settle_s: f64,
    /// Simulated time of the lift (s).
    pub simulated_s: f64,
    /// Steps of the lift.
    pub steps: u64,
    /// Wall-clock time of the lift (s).
    pub wall_s: f64,
    /// Mean contacts per step.
    pub contacts: f64,
    /// Mean NLGS sweeps per step (contact updates over contacts).
    pub sweeps: f64,
    /// Wall-clock time of the `nscd_solve` system over its contact updates (ns): the NLGS
    /// kernel with the contact preparation and the push-out, an upper bound of the kernel's.
    pub ns_per_update: f64,
    /// Wall-clock time of the `nscd_solve` system over its contacts and steps (ns): what a
    /// contact costs a step, whatever the sweeps, the figure that users feel.
    pub ns_per_contact_step: f64,
    /// Largest overlap at the end of a step over the smallest radius.
    pub max_overlap_rel: f64,
    /// Steps whose solve did not converge.
    pub unconverged: u64,
    /// With a rest before the lift: the grains' root-mean-square speed `sqrt(2 E_k / M)`
    /// (rotation included) over the second half of the rest (m/s), and their largest
    /// displacement over the whole rest, over the smallest radius.
    pub rest: Option<Rest>,
}

/// How still a settled deposit stays with its walls held (`model.md` section 8: a pile at
/// rest has a root-mean-square speed of at most 1e-5 m/s, and no grain drifts).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rest {
    /// Root-mean-square speed over the second half of the rest (m/s).
    pub rms_speed: f64,
    /// Largest displacement of a grain over the rest, over the smallest radius.
    pub max_displacement_rel: f64,
}

/// Runs `case`, its lift lasting `duration` (s, default the preset's 4 s) after `rest`
/// seconds with the walls held (none if 0), after writing its scenario to
/// `out/<case>.toml`; the run is the library's ([`output::run`](talus2d::output::run)), its
/// folder `out/<case>/`, with a [`Meter`] on each of its steps.
pub fn time(case: Case, duration: Option<f64>, rest: f64, out: &Path) -> Result<Timing> {
    let (text, width_m) = case.scenario(duration, rest)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let path = out.join(format!("{}.toml", case.name()));
    std::fs::write(&path, &text).with_context(|| format!("cannot write {}", path.display()))?;
    let scenario = Scenario::parse(&path, &text)?;
    let (label, rundir) = (path.display().to_string(), out.join(case.name()));
    let (meter, settle_s, dt) = with_engine!(&scenario, |engine, s| {
        use engine::output::{Moment, Output, RunError};

        /// The case's [`Meter`] and progress bar, on the engine's run.
        struct Glue<'a> {
            meter: Meter,
            bar: indicatif::ProgressBar,
            label: &'a str,
        }

        impl Output for Glue<'_> {
            fn on_output(&mut self, moment: &Moment) -> Result<(), RunError> {
                let (app, status) = (moment.app, moment.status);
                if status.settling {
                    let message = format!("{}: settling, {:.3} s", self.label, status.time);
                    self.bar.set_message(message);
                } else if status.steps == 0 {
                    self.bar
                        .set_message(format!("{}: the experiment", self.label));
                    let mut grains = app.world.query::<&engine::Grain>();
                    let mass = grains.iter().map(|g| g.mass).sum();
                    let solve = solve_time(&app.resources.profile.systems);
                    self.meter.start(mass, moment.totals.r_min, solve);
                }
                Ok(())
            }

            fn on_step(&mut self, app: &engine::App) -> Result<(), RunError> {
                self.bar.inc(1);
                let stats = &app.resources.stats;
                let rested = self.meter.step(
                    app.resources.clock.step,
                    &Step {
                        kinetic_energy: stats.kinetic_energy,
                        updates: stats.solve.updates,
                        contacts: stats.solve.contacts as u64,
                        max_overlap: stats.solve.max_overlap,
                        converged: stats.solve.converged,
                        solve: solve_time(&app.resources.profile.systems),
                    },
                );
                if rested {
                    let moved = app
                        .world
                        .query::<(&engine::Position, &engine::Origin)>()
                        .iter()
                        .map(|(x, origin)| (x.0 - origin.0).length())
                        .fold(0.0, f64::max);
                    self.meter.rested(moved);
                }
                Ok(())
            }
        }

        let schedule = engine::output::Schedule::of(s);
        let mut glue = Glue {
            meter: Meter::new((rest / s.dt).round() as u64, schedule.total_steps),
            bar: crate::shared::progress_bar(
                schedule.total_steps,
                "{spinner} [{elapsed_precise}] {wide_bar} {msg} (eta {eta})",
            ),
            label: &label,
        };
        let summary = engine::output::run(s, &rundir, &[], &mut [&mut glue])?;
        glue.bar.finish_and_clear();
        let settle_s = summary.settle.map_or(0.0, |settled| settled.wall_s);
        (glue.meter, settle_s, s.dt)
    });
    Ok(Timing {
        name: case.name(),
        grains: case.grains,
        width_m,
        threads: rayon::current_num_threads(),
        settle_s,
        ..meter.timing(dt)
    })
}

/// What one step of a case did.
struct Step {
    kinetic_energy: f64,
    updates: u64,
    contacts: u64,
    max_overlap: f64,
    converged: bool,
    /// The `nscd_solve` system's time so far.
    solve: Duration,
}

/// What a case adds up, step by step: the rest's energy over its second half and the
/// grains' drift, then the lift's work, wall-clock and solve time.
#[derive(Default)]
struct Meter {
    /// The step the rest ends with (0: no rest).
    rest_end: u64,
    /// The step the lift ends with.
    lift_end: u64,
    mass: f64,
    r_min: f64,
    rest_energy: f64,
    rest: Option<Rest>,
    /// When the lift started, and the solve's time then.
    lift_start: Option<(Instant, Duration)>,
    updates: u64,
    contacts: u64,
    max_overlap: f64,
    unconverged: u64,
    wall_s: f64,
    solve_s: f64,
}

impl Meter {
    fn new(rest_end: u64, lift_end: u64) -> Meter {
        Meter {
            rest_end,
            lift_end,
            ..Meter::default()
        }
    }

    /// The experiment starts: its grains' `mass`, their smallest radius and the solve's time.
    fn start(&mut self, mass: f64, r_min: f64, solve: Duration) {
        (self.mass, self.r_min) = (mass, r_min);
        if self.rest_end == 0 {
            self.lift_start = Some((Instant::now(), solve));
        }
    }

    /// Step `step` ended as `s` says; true if it ended the rest (then call [`Meter::rested`]).
    fn step(&mut self, step: u64, s: &Step) -> bool {
        if step <= self.rest_end {
            if 2 * step > self.rest_end {
                self.rest_energy += s.kinetic_energy;
            }
            if step == self.rest_end {
                self.lift_start = Some((Instant::now(), s.solve));
            }
            return step == self.rest_end;
        }
        self.updates += s.updates;
        self.contacts += s.contacts;
        self.max_overlap = self.max_overlap.max(s.max_overlap);
        self.unconverged += u64::from(!s.converged);
        if step == self.lift_end
            && let Some((started, solve)) = self.lift_start
        {
            self.wall_s = started.elapsed().as_secs_f64();
            self.solve_s = (s.solve - solve).as_secs_f64();
        }
        false
    }

    /// The rest has ended, its grains having drifted `moved` (m) at most.
    fn rested(&mut self, moved: f64) {
        let half = (self.rest_end - self.rest_end / 2).max(1) as f64;
        self.rest = Some(Rest {
            rms_speed: (2.0 * self.rest_energy / half / self.mass).sqrt(),
            max_displacement_rel: moved / self.r_min,
        });
    }

    /// What the meter added up, of steps `dt` (s) long.
    fn timing(&self, dt: f64) -> Timing {
        let steps = self.lift_end - self.rest_end;
        Timing {
            simulated_s: steps as f64 * dt,
            steps,
            wall_s: self.wall_s,
            contacts: self.contacts as f64 / steps.max(1) as f64,
            sweeps: self.updates as f64 / self.contacts.max(1) as f64,
            ns_per_update: 1e9 * self.solve_s / self.updates.max(1) as f64,
            ns_per_contact_step: 1e9 * self.solve_s / self.contacts.max(1) as f64,
            max_overlap_rel: self.max_overlap / self.r_min,
            unconverged: self.unconverged,
            rest: self.rest,
            ..Timing::default()
        }
    }
}

/// The `nscd_solve` system's time in a [`Profile`](talus2d::Profile)'s `systems`.
fn solve_time(systems: &[(String, Duration, u64)]) -> Duration {
    systems
        .iter()
        .find(|(name, ..)| name == "nscd_solve")
        .map_or(Duration::ZERO, |(_, total, _)| *total)
}

/// The header of [`row`].
pub const HEADER: &str = "case,grains,threads,width_m,settle_s,simulated_s,steps,wall_s,wall_s_per_simulated_s,contacts_per_step,sweeps_per_step,ns_per_update,ns_per_contact_step,max_overlap_rel,unconverged_steps,rest_rms_speed,rest_max_displacement_rel";

/// A case's line of `bench.csv` and of the printed table.
pub fn row(t: &Timing) -> String {
    let mut line = String::new();
    write!(
        line,
        "{},{},{},{:.6},{:.1},{:.3},{},{:.1},{:.1},{:.0},{:.2},{:.1},{:.0},{:.2e},{}",
        t.name,
        t.grains,
        t.threads,
        t.width_m,
        t.settle_s,
        t.simulated_s,
        t.steps,
        t.wall_s,
        t.wall_s / t.simulated_s.max(f64::MIN_POSITIVE),
        t.contacts,
        t.sweeps,
        t.ns_per_update,
        t.ns_per_contact_step,
        t.max_overlap_rel,
        t.unconverged
    )
    .expect("writing to a String");
    match t.rest {
        Some(rest) => write!(
            line,
            ",{:.2e},{:.2e}",
            rest.rms_speed, rest.max_displacement_rel
        ),
        None => write!(line, ",,"),
    }
    .expect("writing to a String");
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step's counts: `updates` updates of 10 contacts, the solve's time at `solve_ms`.
    fn step(kinetic_energy: f64, updates: u64, solve_ms: u64) -> Step {
        Step {
            kinetic_energy,
            updates,
            contacts: 10,
            max_overlap: 1e-9 * updates as f64,
            converged: updates < 40,
            solve: Duration::from_millis(solve_ms),
        }
    }

    #[test]
    fn the_meter_adds_up_the_rest_and_the_lift_apart() {
        // 4 steps of rest, then 3 of lift
        let mut meter = Meter::new(4, 7);
        meter.start(2.0, 1e-3, Duration::from_millis(5));
        let rested: Vec<bool> = (1..=4)
            .map(|k| meter.step(k, &step(k as f64, 1000, 10 * k)))
            .collect();
        assert_eq!(rested, [false, false, false, true]);
        meter.rested(5e-4);
        for k in 5..=7 {
            meter.step(k, &step(0.0, 10 * k, 10 * k));
        }
        let t = meter.timing(1e-4);
        // the rest's second half: steps 3 and 4, E = 3 + 4 J over 2 steps, M = 2 kg
        let rest = t.rest.unwrap();
        assert!((rest.rms_speed - (2.0 * 7.0 / 2.0 / 2.0f64).sqrt()).abs() < 1e-15);
        assert_eq!(rest.max_displacement_rel, 0.5);
        // the lift alone: 50 + 60 + 70 updates of 10 contacts a step (6 sweeps), the solve's
        // 70 - 40 ms
        assert_eq!(t.steps, 3);
        assert!((t.simulated_s - 3e-4).abs() < 1e-15, "{} s", t.simulated_s);
        assert_eq!(t.contacts, 10.0);
        assert_eq!(t.sweeps, 6.0);
        assert!((t.ns_per_update - 30e6 / 180.0).abs() < 1e-6);
        assert!((t.ns_per_contact_step - 30e6 / 30.0).abs() < 1e-6);
        assert!((t.max_overlap_rel - 70e-9 / 1e-3).abs() < 1e-15);
        assert_eq!(t.unconverged, 3);
    }

    #[test]
    fn a_case_is_a_run_in_its_folder() {
        let out = tempfile::tempdir().unwrap();
        let case = Case { dim: 2, grains: 60 };
        let t = time(case, Some(0.002), 0.001, out.path()).unwrap();
        assert_eq!((t.steps, t.grains), (20, 60));
        assert!(t.rest.is_some() && t.contacts > 0.0 && t.sweeps >= 1.0);
        for file in ["2d-60.toml", "2d-60/series.csv", "2d-60/summary.json"] {
            assert!(out.path().join(file).is_file(), "{file}");
        }
    }

    #[test]
    fn cases_parse_and_name_themselves() {
        for case in STANDARD {
            assert_eq!(Case::parse(&case.name()), Ok(case));
        }
        for bad in ["2d", "4d-10", "2d-x", "2d-0", "2000"] {
            assert!(Case::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_paper_size_case_is_the_paper_preset() {
        let (text, width) = STANDARD[2].scenario(None, 0.0).unwrap();
        let case: Value = toml::from_str(&text).unwrap();
        let preset: Value = toml::from_str(BASES[0].2).unwrap();
        assert_eq!(case, preset);
        assert_eq!(width, 0.15);
    }

    #[test]
    fn a_rest_holds_the_walls_before_the_lift() {
        let case = Case {
            dim: 2,
            grains: 2_000,
        };
        let (text, _) = case.scenario(Some(0.1), 1.0).unwrap();
        let doc: Value = toml::from_str(&text).unwrap();
        let number = |path: &str| lookup(&doc, path, "case").unwrap().as_float().unwrap();
        assert_eq!(number("wall.1.lift.start"), 1.0);
        assert!((number("duration") - 1.1).abs() < 1e-15);
        // the preset's 4 s of lift after the rest when no duration is given
        let (text, _) = case.scenario(None, 0.5).unwrap();
        let doc: Value = toml::from_str(&text).unwrap();
        assert_eq!(
            lookup(&doc, "duration", "case").unwrap().as_float(),
            Some(4.5)
        );
    }

    #[test]
    fn a_smaller_case_scales_the_enclosure_floor_and_domain() {
        let (text, width) = Case {
            dim: 3,
            grains: 2_500,
        }
        .scenario(Some(0.5), 0.0)
        .unwrap();
        let doc: Value = toml::from_str(&text).unwrap();
        // (2 500 / 20 000)^(1/3) = 1/2
        assert!((width - 0.0075).abs() < 1e-15);
        let number = |path: &str| lookup(&doc, path, "case").unwrap().clone();
        assert_eq!(number("duration"), Value::Float(0.5));
        assert_eq!(number("grains.0.fill.count"), Value::Integer(2_500));
        let cylinder = number("wall.1.shape.radius").as_float().unwrap();
        assert!((cylinder - 0.00375).abs() < 1e-15);
        let floor = number("wall.0.shape.half_extents");
        let floor: Vec<f64> = floor
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect();
        // horizontal extents halved, thickness kept
        assert!((floor[0] - 0.03).abs() < 1e-15 && (floor[1] - 0.03).abs() < 1e-15);
        assert_eq!(floor[2], 0.005);
        talus3d::scenario::Scenario::parse(&text, Path::new("case")).unwrap();
    }
}
