//! A run folder's scenario (`scenario.toml`, written by `talus run`) and `talus measure`: the
//! observables of its stored snapshots measured again without simulating, into
//! `measure.csv` (a row per snapshot) and `measure.json` (the last snapshot's).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use talus_snapshot::Snapshot;

use crate::store;

/// The scenario's copy in a run folder.
pub const SCENARIO: &str = "scenario.toml";
/// The observables of every snapshot, measured again.
pub const CSV: &str = "measure.csv";
/// The observables of the last snapshot, measured again.
pub const JSON: &str = "measure.json";

/// A scenario of either dimension.
#[derive(Clone, Debug)]
pub enum Scenario {
    /// A 2D scenario.
    Two(talus2d::scenario::Scenario),
    /// A 3D scenario.
    Three(talus3d::scenario::Scenario),
}

/// The names and values of the [`Observables`](talus2d::measure::Observables) of one time, as
/// in `series.csv`, and all of them as JSON (as in `summary.json`'s `final.observables`).
pub struct Observed {
    /// The scalar columns, in `series.csv`'s order.
    pub columns: [(&'static str, f64); talus2d::measure::Observables::COLUMNS],
    /// Every observable.
    pub json: serde_json::Value,
}

/// Measures a snapshot in the engine of the scenario's dimension.
macro_rules! observe_in {
    ($engine:ident, $scenario:expr, $snapshot:expr) => {{
        let params = $scenario.params()?;
        let input = $engine::snapshot::MeasureInput::new($snapshot, params.gravity.length());
        let observables = input.observe(&params.measure);
        Observed {
            columns: observables.columns(),
            json: serde_json::to_value(&observables).context("cannot encode the observables")?,
        }
    }};
}

impl Scenario {
    /// The simulated time (s) of the checkpoint in `rundir`, or `None` if it was taken while
    /// the deposit settled (before any snapshot).
    pub fn checkpoint_time(&self, rundir: &Path) -> Result<Option<f64>> {
        let (time, settling) = match self {
            Scenario::Two(_) => {
                let c = talus2d::output::read_checkpoint(rundir)?;
                (c.time(), c.settling())
            }
            Scenario::Three(_) => {
                let c = talus3d::output::read_checkpoint(rundir)?;
                (c.time(), c.settling())
            }
        };
        Ok((!settling).then_some(time))
    }

    /// Its `[expect]` table, checked: `(name, value, tolerance)`.
    pub fn expectations(&self) -> Result<Vec<(&'static str, f64, f64)>> {
        Ok(match self {
            Scenario::Two(s) => s.expectations()?,
            Scenario::Three(s) => s.expectations()?,
        })
    }

    /// Parses the scenario `text` (read from `path`) in the build of its `dim`.
    pub fn parse(path: &Path, text: &str) -> Result<Scenario> {
        Ok(match dim_of(path, text)? {
            2 => Scenario::Two(talus2d::scenario::Scenario::parse(text, path)?),
            3 => Scenario::Three(talus3d::scenario::Scenario::parse(text, path)?),
            d => bail!("{}: dim: must be 2 or 3, not {d}", path.display()),
        })
    }

    /// Builds the simulation once, to check every value before a run writes anything, and
    /// prints the scenario's warnings (legal but unusual values) on stderr.
    pub fn check(&self, path: &Path) -> Result<()> {
        let warnings = match self {
            Scenario::Two(s) => s.build().map(|_| s.warnings())?,
            Scenario::Three(s) => s.build().map(|_| s.warnings())?,
        };
        for warning in warnings {
            eprintln!("warning: {}: {warning}", path.display());
        }
        Ok(())
    }

    /// The scenario that `talus run` kept in `rundir`.
    pub fn of_run(rundir: &Path) -> Result<Scenario> {
        let path = rundir.join(SCENARIO);
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "cannot read {} (`talus run` keeps the scenario there)",
                path.display()
            )
        })?;
        Scenario::parse(&path, &text)
    }

    /// The number of the output interval that ends at the time `time` (s) of a run of this
    /// scenario (the number of its frame), or `None` where none ends.
    pub fn interval_at(&self, time: f64) -> Option<u64> {
        match self {
            Scenario::Two(s) => {
                talus2d::output::Schedule::of(s).interval_at((time / s.dt).round() as u64)
            }
            Scenario::Three(s) => {
                talus3d::output::Schedule::of(s).interval_at((time / s.dt).round() as u64)
            }
        }
    }

    /// The grains and the time steps (after the settling) of a run of it, built once.
    pub fn size(&self) -> Result<(usize, u64)> {
        Ok(match self {
            Scenario::Two(s) => (
                s.build()?.grain_count(),
                talus2d::output::Schedule::of(s).total_steps,
            ),
            Scenario::Three(s) => (
                s.build()?.grain_count(),
                talus3d::output::Schedule::of(s).total_steps,
            ),
        })
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        match self {
            Scenario::Two(_) => 2,
            Scenario::Three(_) => 3,
        }
    }

    /// The observables of `snapshot` as the run of this scenario measured them.
    pub fn observe(&self, snapshot: &Snapshot) -> Result<Observed> {
        if snapshot.dim != self.dim() {
            bail!(
                "a {}D snapshot for a {}D scenario",
                snapshot.dim,
                self.dim()
            );
        }
        Ok(match self {
            Scenario::Two(s) => observe_in!(talus2d, s, snapshot),
            Scenario::Three(s) => observe_in!(talus3d, s, snapshot),
        })
    }
}

/// The `dim` key of a scenario, read before choosing the 2D or the 3D build.
fn dim_of(path: &Path, text: &str) -> Result<i64> {
    let table: toml::Table = match text.parse() {
        Ok(table) => table,
        // not TOML: the engine's parser names the key and the line (either build's does)
        Err(e) => {
            let e: toml::de::Error = e;
            return Err(match talus2d::scenario::Scenario::parse(text, path) {
                Err(named) => named.into(),
                Ok(_) => anyhow::anyhow!("{}: {}", path.display(), e.message()),
            });
        }
    };
    match table.get("dim") {
        Some(toml::Value::Integer(d)) => Ok(*d),
        Some(other) => bail!("{}: dim: must be 2 or 3, not {other}", path.display()),
        None => bail!("{}: dim: missing key (2 or 3)", path.display()),
    }
}

/// What `talus measure` wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// Snapshots measured (rows of `measure.csv`).
    pub rows: usize,
    /// `measure.csv`.
    pub csv: PathBuf,
    /// `measure.json`.
    pub json: PathBuf,
}

/// Measures every snapshot of `rundir` again with its scenario's measurement settings:
/// `measure.csv` has `time_s` and the observable columns of `series.csv` for each snapshot
/// (the first at time 0, before any step), and `measure.json` the last snapshot's
/// `{ "snapshot", "time_s", "final" }`, `final` as `summary.json`'s `final.observables`.
pub fn measure_run(rundir: &Path) -> Result<Measured> {
    let snapshots = store::list(rundir)?;
    let scenario = Scenario::of_run(rundir)?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut last = None;
    for (k, (_, path)) in snapshots.iter().enumerate() {
        let snapshot = store::read(path)?;
        let observed = scenario
            .observe(&snapshot)
            .with_context(|| format!("cannot measure {}", path.display()))?;
        if k == 0 {
            let names = observed.columns.iter().map(|c| c.0);
            csv.write_record(std::iter::once("time_s").chain(names))?;
        }
        // rounded to the nanosecond, as in series.csv
        let time = (snapshot.time * 1e9).round() / 1e9;
        let values = observed.columns.iter().map(|c| c.1.to_string());
        csv.write_record(std::iter::once(time.to_string()).chain(values))?;
        last = Some((path, snapshot.time, observed.json));
    }
    let (path, time, observables) = last.expect("store::list finds at least one snapshot");
    let csv_path = rundir.join(CSV);
    store::write_atomic(&csv_path, &csv.into_inner()?)?;
    let relative = path.strip_prefix(rundir).unwrap_or(path);
    let json = serde_json::json!({
        "snapshot": relative.display().to_string(),
        "time_s": time,
        "final": observables,
    });
    let json_path = rundir.join(JSON);
    let text = serde_json::to_string_pretty(&json).context("cannot encode the observables")?;
    store::write_atomic(&json_path, text.as_bytes())?;
    Ok(Measured {
        rows: snapshots.len(),
        csv: csv_path,
        json: json_path,
    })
}
