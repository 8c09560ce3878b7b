//! `talus sweep`: a scenario run over the grid of values of some of its keys. Each point is a
//! scenario file of its own, `DIR/point-NNN/scenario.toml`, run by a `talus run --no-render`
//! process into its folder, a few at once; then `DIR/sweep.csv` gathers the final values and
//! `DIR/sweep.png` plots the final flank angles against the first key.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{Context, Result, bail};
use talus_render::plot::PlotAxis;
use talus_snapshot::run_folder;
use toml::Value;

use crate::check::{final_of, number, read_summary};
use crate::engine::Scenario;
use crate::run::Start;

/// Short names of keys for `--set`: `(alias, dotted path)`.
pub const ALIASES: &[(&str, &str)] = &[
    ("mu", "default_friction"),
    ("mu_r", "default_rolling_resistance"),
];

/// The `final.*` values of `sweep.csv`, after the swept keys (the last, a 3D pile's mean
/// flank over its sectors, from `final.observables`; NaN in 2D).
pub const COLUMNS: [&str; 10] = [
    "angle_left_fit_deg",
    "angle_right_fit_deg",
    "angle_left_extreme_deg",
    "angle_right_extreme_deg",
    "angle_left_flank_deg",
    "angle_right_flank_deg",
    "height_m",
    "packing_fraction",
    "coordination",
    "angle_sectors_flank_mean_deg",
];

/// A column of `sweep.csv` after [`COLUMNS`], present when the runs report it.
const GRAINS_LOST: &str = "grains_lost";

/// The columns of `sweep.csv` after the final values: how hard each point's solve was.
const PERF_COLUMNS: [&str; 3] = ["sweeps_per_step", "max_overlap_rel", "wall_s"];

/// A swept key and its values, from `KEY=v1,v2,...`.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The key as written (an alias or a dotted path).
    pub name: String,
    /// Its dotted path in the scenario: table keys and array indices (`friction.0.mu`).
    pub path: String,
    /// The values, in order.
    pub values: Vec<Value>,
}

impl Axis {
    /// Parses `KEY=v1,v2,...`: each value is a TOML number, boolean or string (a word that
    /// is none of these is a string).
    pub fn parse(text: &str) -> Result<Axis, String> {
        let (name, values) = text
            .split_once('=')
            .ok_or_else(|| format!("{text:?} is not KEY=v1,v2,..."))?;
        let name = name.trim();
        if name.is_empty() || name.split('.').any(str::is_empty) {
            return Err(format!("{text:?}: {name:?} is not a dotted key"));
        }
        let path = ALIASES
            .iter()
            .find(|(alias, _)| *alias == name)
            .map_or(name, |(_, path)| path);
        let values: Vec<Value> = values.split(',').map(|v| value_of(v.trim())).collect();
        if values.iter().any(|v| v.as_str() == Some("")) {
            return Err(format!("{text:?}: an empty value"));
        }
        Ok(Axis {
            name: name.to_owned(),
            path: path.to_owned(),
            values,
        })
    }
}

/// `text` as a TOML value, or as a string when it is not one.
fn value_of(text: &str) -> Value {
    let parsed = format!("v = {text}").parse::<toml::Table>();
    match parsed.ok().and_then(|mut t| t.remove("v")) {
        Some(value) => value,
        None => Value::String(text.into()),
    }
}

/// How a sweep runs.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Runs at once (at least 1).
    pub jobs: usize,
    /// The sweep folder.
    pub out: PathBuf,
    /// The `talus` executable that runs each point.
    pub exe: PathBuf,
}

/// What a point of a sweep gave, from its `summary.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    /// The value of each swept key, in the order of the keys.
    pub settings: Vec<Value>,
    /// The final values of [`COLUMNS`], in that order (NaN where the run measured none).
    pub finals: Vec<f64>,
    /// Grains lost off the floor, when the run reports it.
    pub grains_lost: Option<f64>,
    /// Mean solver sweeps a step.
    pub sweeps_per_step: f64,
    /// Largest overlap of the run, in smallest grain radii.
    pub max_overlap_rel: f64,
    /// Wall-clock time of the simulation (s), settling included.
    pub wall_s: f64,
}

impl PointResult {
    /// The final value of `column`, one of [`COLUMNS`].
    pub fn get(&self, column: &str) -> f64 {
        let k = COLUMNS.iter().position(|c| *c == column);
        self.finals[k.expect("a column of sweep.csv")]
    }
}

/// What a sweep wrote.
#[derive(Clone, Debug)]
pub struct SweepReport {
    /// The points, in the order of the grid.
    pub points: Vec<PointResult>,
    /// Points that were not run again: their folder held the run of the same scenario.
    pub reused: usize,
    /// `sweep.csv`.
    pub csv: PathBuf,
    /// `sweep.png`; none when the first key's values are not numbers.
    pub plot: Option<PathBuf>,
}

/// Runs `scenario` at every point of the grid of `axes` (the first key varying slowest), at
/// most `options.jobs` processes at once, then writes `sweep.csv` and `sweep.png`. Every point
/// is checked before any runs: a key not in the scenario, nor an optional key of its format,
/// is an error naming it. A point whose folder holds the completed run of the same scenario
/// text (an interrupted or extended sweep) is not run again; one whose run of it was stopped
/// after its first checkpoint goes on from there (`talus run --resume`).
pub fn sweep(scenario: &Path, axes: &[Axis], options: &SweepOptions) -> Result<SweepReport> {
    if axes.is_empty() {
        bail!("nothing to sweep: give --set KEY=v1,v2,...");
    }
    for (k, axis) in axes.iter().enumerate() {
        if axes[..k].iter().any(|a| a.path == axis.path) {
            bail!("--set {}: `{}` is swept twice", axis.name, axis.path);
        }
    }
    let text = crate::shared::read(scenario)?;
    Scenario::parse(scenario, &text)?;
    let base: Value = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", scenario.display(), e.message()))?;
    // Each value alone first, so that an error names its key.
    for axis in axes {
        for value in &axis.values {
            point_text(scenario, &base, &[(axis, value)])?;
        }
    }
    let grid = grid(axes);
    std::fs::create_dir_all(&options.out)
        .with_context(|| format!("cannot create {}", options.out.display()))?;
    let (mut dirs, mut to_run) = (Vec::new(), Vec::new());
    let mut folders = PointFolders::read(&options.out)?;
    for (k, point) in grid.iter().enumerate() {
        let settings: Vec<_> = axes.iter().zip(point).collect();
        let text = point_text(scenario, &base, &settings)?;
        let dir = folders.take(k, &text);
        let file = dir.join(run_folder::SCENARIO);
        match progress(&dir, &text) {
            Progress::Completed => {}
            Progress::Stopped => to_run.push((dir.clone(), Start::Resume)),
            Progress::None => {
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                std::fs::write(&file, text)
                    .with_context(|| format!("cannot write {}", file.display()))?;
                to_run.push((dir.clone(), Start::Replace));
            }
        }
        dirs.push(dir);
    }
    run_points(&to_run, options)?;

    let points = dirs
        .iter()
        .zip(&grid)
        .map(|(dir, settings)| read_point(dir, settings))
        .collect::<Result<Vec<_>>>()?;
    let csv = options.out.join("sweep.csv");
    std::fs::write(&csv, csv_text(axes, &points)?)
        .with_context(|| format!("cannot write {}", csv.display()))?;
    let plot = plot(axes, &points, &options.out.join("sweep.png"))?;
    Ok(SweepReport {
        reused: dirs.len() - to_run.len(),
        points,
        csv,
        plot,
    })
}

/// The point folders of a sweep's folder, and which of them the points have taken: a point
/// takes the folder that holds its scenario, wherever it stands in the grid, so that a sweep
/// given more values or fewer reuses every run it has and replaces none.
struct PointFolders {
    out: PathBuf,
    /// Each folder `point-NNN` found, with the scenario it holds (empty if none).
    found: Vec<(PathBuf, String)>,
    taken: Vec<PathBuf>,
}

impl PointFolders {
    /// The point folders in `out`.
    fn read(out: &Path) -> Result<Self> {
        let entries =
            std::fs::read_dir(out).with_context(|| format!("cannot read {}", out.display()))?;
        let mut found = Vec::new();
        for entry in entries {
            let dir = entry?.path();
            let is_point = dir
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("point-"));
            if is_point && dir.is_dir() {
                let text = std::fs::read_to_string(dir.join(run_folder::SCENARIO));
                found.push((dir, text.unwrap_or_default()));
            }
        }
        found.sort();
        Ok(PointFolders {
            out: out.to_path_buf(),
            found,
            taken: Vec::new(),
        })
    }

    /// The folder of the `k`-th point, whose scenario is `text`: the one holding it, else
    /// the first free `point-NNN` from `point-k` on.
    fn take(&mut self, k: usize, text: &str) -> PathBuf {
        let holding = self
            .found
            .iter()
            .find(|(dir, t)| t == text && !self.taken.contains(dir));
        let dir = match holding {
            Some((dir, _)) => dir.clone(),
            None => (k..)
                .map(|n| self.out.join(format!("point-{n:03}")))
                .find(|dir| !dir.exists() && !self.taken.contains(dir))
                .expect("a free name"),
        };
        self.taken.push(dir.clone());
        dir
    }
}

/// How far a point's folder holds the run of its scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Progress {
    /// No run of this scenario text: it runs from the start.
    None,
    /// Stopped (killed or interrupted) after a checkpoint: it goes on from there.
    Stopped,
    /// Completed: it is not run again.
    Completed,
}

/// How far `dir` holds a run of the scenario `text`.
fn progress(dir: &Path, text: &str) -> Progress {
    let same = std::fs::read_to_string(dir.join(run_folder::SCENARIO)).is_ok_and(|t| t == text);
    if !same {
        return Progress::None;
    }
    let summary = std::fs::read_to_string(dir.join(run_folder::SUMMARY)).unwrap_or_default();
    let status = serde_json::from_str::<serde_json::Value>(&summary)
        .ok()
        .and_then(|json| json.get("status").cloned());
    if status.is_some_and(|s| s == "completed") {
        Progress::Completed
    } else if dir.join(run_folder::CHECKPOINT).exists() {
        Progress::Stopped
    } else {
        Progress::None
    }
}

/// The results of the run in `dir`, made with `settings`.
fn read_point(dir: &Path, settings: &[Value]) -> Result<PointResult> {
    let summary = dir.join(run_folder::SUMMARY);
    let json = read_summary(&summary)?;
    let last = final_of(&json, &summary)?;
    let observables = last.get("observables").cloned().unwrap_or_default();
    let finals = COLUMNS
        .iter()
        .map(|c| match observables.get(*c) {
            Some(_) if last.get(*c).is_none() => number(&observables, &summary, c),
            _ => number(&last, &summary, c),
        })
        .collect::<Result<Vec<_>>>()?;
    // Older builds report no lost grains: the column appears when a run has it.
    let grains_lost = match last.get(GRAINS_LOST) {
        Some(_) => Some(number(&last, &summary, GRAINS_LOST)?),
        None => None,
    };
    let perf = json.get("perf").cloned().unwrap_or_default();
    let perf = |name: &str| {
        let value = perf.get(name).and_then(serde_json::Value::as_f64);
        value.with_context(|| format!("{}: no perf.{name}", summary.display()))
    };
    Ok(PointResult {
        settings: settings.to_vec(),
        finals,
        grains_lost,
        sweeps_per_step: perf("mean_iterations")?,
        max_overlap_rel: perf("max_overlap_rel")?,
        wall_s: perf("wall_s")?,
    })
}

/// Every combination of the axes' values, the first axis varying slowest.
fn grid(axes: &[Axis]) -> Vec<Vec<Value>> {
    axes.iter().fold(vec![Vec::new()], |points, axis| {
        points
            .iter()
            .flat_map(|p| {
                axis.values.iter().map(move |v| {
                    let mut p = p.clone();
                    p.push(v.clone());
                    p
                })
            })
            .collect()
    })
}

/// The scenario `base` with `settings` applied, as TOML text checked by the scenario parser.
fn point_text(scenario: &Path, base: &Value, settings: &[(&Axis, &Value)]) -> Result<String> {
    let mut doc = base.clone();
    let mut created = Vec::new();
    for (axis, value) in settings {
        let existed = set(&mut doc, &axis.path, value)
            .map_err(|e| anyhow::anyhow!("--set {}: {e} in {}", axis.name, scenario.display()))?;
        if !existed {
            created.push(*axis);
        }
    }
    let text = toml::to_string(&doc).context("cannot write a point's scenario")?;
    // Named as what it is: its lines are not those of the file.
    let swept = PathBuf::from(format!("{} (swept)", scenario.display()));
    if let Err(e) = Scenario::parse(&swept, &text) {
        // A key added where there was none is the likely culprit: a key of no scenario.
        return Err(match created.first() {
            Some(axis) => anyhow::anyhow!(
                "--set {}: `{}` is not a key of {} nor an optional one ({e:#})",
                axis.name,
                axis.path,
                scenario.display()
            ),
            None => e.context(format!(
                "--set {}: a value refused",
                settings
                    .iter()
                    .map(|(a, _)| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        });
    }
    Ok(text)
}

/// Sets the key at the dotted `path` of `doc` to `value`, creating missing tables and the
/// last key (the scenario parser then judges it); returns whether the key was there. An
/// integer stands for a float where the key holds one (`mu=0,1`). The Python package's
/// `Scenario.set` edits its scenarios with it.
pub fn set(doc: &mut Value, path: &str, value: &Value) -> Result<bool, String> {
    let parts: Vec<&str> = path.split('.').collect();
    let (last, parents) = parts.split_last().ok_or("an empty key")?;
    let mut node = doc;
    for (k, part) in parents.iter().enumerate() {
        let within = parts[..k].join(".");
        node = match node {
            Value::Table(table) => table
                .entry(*part)
                .or_insert(Value::Table(toml::Table::new())),
            Value::Array(array) => entry(array, &within, part)?,
            _ => return Err(format!("`{within}` is a value, not a table")),
        };
    }
    let within = parents.join(".");
    match node {
        Value::Table(table) => {
            let new = table.get(*last).map(|old| coerce(old, value));
            let existed = new.is_some();
            table.insert(last.to_string(), new.unwrap_or_else(|| value.clone()));
            Ok(existed)
        }
        Value::Array(array) => {
            let slot = entry(array, &within, last)?;
            *slot = coerce(slot, value);
            Ok(true)
        }
        _ => Err(format!("`{within}` is a value, not a table")),
    }
}

/// Entry `index` of the array at `within`.
fn entry<'a>(array: &'a mut [Value], within: &str, index: &str) -> Result<&'a mut Value, String> {
    let len = array.len();
    index
        .parse::<usize>()
        .ok()
        .and_then(|i| array.get_mut(i))
        .ok_or_else(|| format!("`{within}` has {len} entries, numbered from 0: no entry `{index}`"))
}

/// `new` in the type of `old` where an integer stands for a float (`mu=0,1`).
fn coerce(old: &Value, new: &Value) -> Value {
    match (old, new) {
        (Value::Float(_), Value::Integer(i)) => Value::Float(*i as f64),
        _ => new.clone(),
    }
}

/// Runs `talus run --no-render` on each `dir/scenario.toml`, at most `options.jobs` at once,
/// each with its share of the cores.
fn run_points(dirs: &[(PathBuf, Start)], options: &SweepOptions) -> Result<()> {
    let jobs = options.jobs.clamp(1, dirs.len().max(1));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = (cores / jobs).max(1).to_string();
    let bar = crate::shared::progress_bar(
        dirs.len() as u64,
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} points (eta {eta})",
    );
    let results = crate::shared::at_most(
        dirs.len(),
        jobs,
        || (),
        |_, k| {
            let (dir, start) = &dirs[k];
            let result = run_point(&options.exe, dir, *start, &threads);
            bar.inc(1);
            result
        },
    );
    bar.finish_and_clear();
    let mut failures = String::new();
    for result in results {
        if let Err(e) = result {
            writeln!(failures, "{e:#}").expect("writing to a String");
        }
    }
    if !failures.is_empty() {
        bail!("some points failed:\n{}", failures.trim_end());
    }
    Ok(())
}

/// Runs one point, from the start (`Start::Replace`) or from its checkpoint
/// (`Start::Resume`), its output in `dir/log.txt` (added to, when it goes on).
fn run_point(exe: &Path, dir: &Path, start: Start, threads: &str) -> Result<()> {
    let log_path = dir.join("log.txt");
    let resume = start == Start::Resume;
    let log = std::fs::OpenOptions::new()
        .create(true)
        .append(resume)
        .write(true)
        .truncate(!resume)
        .open(&log_path)
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    let mut command = Command::new(exe);
    command.arg("run");
    if resume {
        command.arg("--resume").arg(dir);
    } else {
        command
            .arg(dir.join(run_folder::SCENARIO))
            .arg("--out")
            .arg(dir)
            .arg("--force");
    }
    let status = command
        .args(["--no-render", "--threads", threads])
        .stdin(Stdio::null())
        .stdout(log.try_clone().context("cannot share the log")?)
        .stderr(log)
        .status()
        .with_context(|| format!("cannot start {}", exe.display()))?;
    if !status.success() {
        let log = std::fs::read_to_string(&log_path).unwrap_or_default();
        bail!("{}: {status}: {}", dir.display(), log.trim_end());
    }
    Ok(())
}

/// A value as a CSV cell or a label: a string as itself (the CSV writer quotes it where it
/// must), anything else as TOML writes it.
fn plain(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// `sweep.csv`: the keys, [`COLUMNS`], `grains_lost` when a run reports it, [`PERF_COLUMNS`].
fn csv_text(axes: &[Axis], points: &[PointResult]) -> Result<Vec<u8>> {
    let lost = points.iter().any(|p| p.grains_lost.is_some());
    let mut header: Vec<&str> = axes.iter().map(|a| a.name.as_str()).collect();
    header.extend(COLUMNS);
    if lost {
        header.push(GRAINS_LOST);
    }
    header.extend(PERF_COLUMNS);
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record(&header)?;
    for point in points {
        let mut cells: Vec<String> = point.settings.iter().map(plain).collect();
        let mut values = point.finals.clone();
        if lost {
            values.push(point.grains_lost.unwrap_or(f64::NAN));
        }
        values.extend([point.sweeps_per_step, point.max_overlap_rel, point.wall_s]);
        cells.extend(values.iter().map(f64::to_string));
        csv.write_record(&cells)?;
    }
    Ok(csv.into_inner()?)
}

/// The columns of [`COLUMNS`] that `sweep.png` plots: the left and right flank angles.
const PLOTTED: [usize; 2] = [4, 5];

/// `sweep.png`: the final flank angles (left, right, mean) against the first key, a line of
/// each per combination of the other keys' values. None when the first key is not numeric.
fn plot(axes: &[Axis], points: &[PointResult], path: &Path) -> Result<Option<PathBuf>> {
    let numeric = |v: &Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    if axes[0].values.iter().any(|v| numeric(v).is_none()) {
        eprintln!(
            "no sweep.png: the values of {} are not numbers",
            axes[0].name
        );
        return Ok(None);
    }
    // (label, [(x, left, right)]): a group per combination of the other keys' values
    let mut groups: Vec<(String, Vec<[f64; 3]>)> = Vec::new();
    for point in points {
        let label = axes[1..]
            .iter()
            .zip(&point.settings[1..])
            .map(|(a, v)| format!("{} = {}", a.name, plain(v)))
            .collect::<Vec<_>>()
            .join(", ");
        let x = numeric(&point.settings[0]).expect("checked numeric");
        let entry = [x, point.finals[PLOTTED[0]], point.finals[PLOTTED[1]]];
        match groups.iter_mut().find(|(l, _)| *l == label) {
            Some((_, points)) => points.push(entry),
            None => groups.push((label, vec![entry])),
        }
    }
    let mut series = Vec::new();
    for (label, mut points) in groups {
        points.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let suffix = if label.is_empty() {
            String::new()
        } else {
            format!(" ({label})")
        };
        let line = |side: &str, y: fn(&[f64; 3]) -> f64| -> (String, Vec<(f64, f64)>) {
            (
                format!("{side}{suffix}"),
                points.iter().map(|p| (p[0], y(p))).collect(),
            )
        };
        series.push(line("left", |p| p[1]));
        series.push(line("right", |p| p[2]));
        series.push(line("mean", |p| 0.5 * (p[1] + p[2])));
    }
    let image = talus_render::plot::line_plot(
        "final flank angles",
        PlotAxis::linear(&axes[0].name),
        PlotAxis::linear("angle (deg)"),
        &series,
        crate::figures::PLOT_SIZE,
    )?;
    crate::store::save_png(&image, path)?;
    Ok(Some(path.to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_quotes_a_value_with_a_comma_and_reads_back() {
        let axis = Axis {
            name: "material".into(),
            path: "grains.0.material".into(),
            values: vec![Value::String("sand, wet".into())],
        };
        let point = PointResult {
            settings: axis.values.clone(),
            finals: vec![1.5; COLUMNS.len()],
            grains_lost: None,
            sweeps_per_step: 7.0,
            max_overlap_rel: 1e-3,
            wall_s: 2.0,
        };
        let text = csv_text(&[axis], &[point]).unwrap();
        let mut reader = csv::Reader::from_reader(text.as_slice());
        let header = reader.headers().unwrap().clone();
        assert_eq!(header.len(), 1 + COLUMNS.len() + PERF_COLUMNS.len());
        let row = reader.records().next().unwrap().unwrap();
        assert_eq!(
            (&row[0], &row[1], &row[header.len() - 1]),
            ("sand, wet", "1.5", "2")
        );
    }

    #[test]
    fn the_plot_shows_the_flank_angles() {
        assert_eq!(
            PLOTTED.map(|k| COLUMNS[k]),
            ["angle_left_flank_deg", "angle_right_flank_deg"]
        );
    }

    #[test]
    fn set_values_are_toml_or_words_and_aliases_resolve() {
        let axis = Axis::parse("mu=0.2, 1,true,disc").unwrap();
        assert_eq!(
            (axis.name.as_str(), axis.path.as_str()),
            ("mu", "default_friction")
        );
        let values = [
            Value::Float(0.2),
            Value::Integer(1),
            Value::Boolean(true),
            Value::String("disc".into()),
        ];
        assert_eq!(axis.values, values);
        for bad in ["mu", "=1", "a..b=1", "mu=0.2,"] {
            assert!(Axis::parse(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn set_edits_tables_and_array_entries_and_adds_optional_keys() {
        let mut doc: Value = toml::from_str("mu = 0.5\n[[wall]]\nx = 1.0\n").unwrap();
        assert_eq!(set(&mut doc, "mu", &Value::Integer(1)), Ok(true));
        assert_eq!(doc["mu"], Value::Float(1.0), "an integer for a float");
        assert_eq!(set(&mut doc, "wall.0.x", &Value::Float(2.0)), Ok(true));
        assert_eq!(doc["wall"][0]["x"], Value::Float(2.0));
        assert_eq!(set(&mut doc, "solver.tol", &Value::Float(1e-3)), Ok(false));
        assert_eq!(doc["solver"]["tol"], Value::Float(1e-3));
        assert!(set(&mut doc, "wall.1.x", &Value::Float(2.0)).is_err());
        assert!(set(&mut doc, "mu.x", &Value::Float(2.0)).is_err());
    }

    #[test]
    fn mu_r_adds_the_rolling_resistance_to_a_scenario_without_it() {
        let scenario = Path::new("dry.toml");
        let text = "dim = 2\nduration = 0.01\ndt = 1e-4\noutput_interval = 0.005\n\
                    default_friction = 0.4\n[[material]]\nname = \"sand\"\ndensity = 2650.0\n";
        let base: Value = toml::from_str(text).unwrap();
        let axis = Axis::parse("mu_r=0.1").unwrap();
        assert_eq!(axis.path, "default_rolling_resistance");
        let point = point_text(scenario, &base, &[(&axis, &axis.values[0])]).unwrap();
        assert!(
            point.contains("default_rolling_resistance = 0.1"),
            "{point}"
        );
    }

    #[test]
    fn the_grid_varies_the_first_key_slowest() {
        let a = Axis::parse("a=1,2").unwrap();
        let b = Axis::parse("b=3,4,5").unwrap();
        let grid = grid(&[a, b]);
        let ints: Vec<Vec<i64>> = grid
            .iter()
            .map(|p| p.iter().map(|v| v.as_integer().unwrap()).collect())
            .collect();
        assert_eq!(ints, [[1, 3], [1, 4], [1, 5], [2, 3], [2, 4], [2, 5]]);
    }
}
