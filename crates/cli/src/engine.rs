//! The one place the command line chooses the dimension: a [`Scenario`] of either, and
//! [`with_engine!`], which runs a piece of code with the engine crate of its dimension.

use std::path::Path;

use anyhow::{Context, Result, bail};
use talus_snapshot::Snapshot;

use crate::measure::SCENARIO;

/// Runs `$body` with `$engine` naming the engine crate of `$scenario`'s dimension (`talus2d`
/// or `talus3d`) and `$s` bound to its engine scenario; the body is compiled once for each.
macro_rules! with_engine {
    ($scenario:expr, |$engine:ident, $s:pat_param| $body:expr) => {
        match $scenario {
            $crate::engine::Scenario::Two($s) => {
                #[allow(unused_imports)]
                use talus2d as $engine;
                $body
            }
            $crate::engine::Scenario::Three($s) => {
                #[allow(unused_imports)]
                use talus3d as $engine;
                $body
            }
        }
    };
}
pub(crate) use with_engine;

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

impl Scenario {
    /// The simulated time (s) of the checkpoint in `rundir`, or `None` if it was taken while
    /// the deposit settled (before any snapshot).
    pub fn checkpoint_time(&self, rundir: &Path) -> Result<Option<f64>> {
        let (time, settling) = with_engine!(self, |engine, _| {
            let c = engine::output::read_checkpoint(rundir)?;
            (c.time(), c.settling())
        });
        Ok((!settling).then_some(time))
    }

    /// Its `[expect]` table, checked: `(name, value, tolerance)`.
    pub fn expectations(&self) -> Result<Vec<(&'static str, f64, f64)>> {
        Ok(with_engine!(self, |_engine, s| s.expectations()?))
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
        let warnings = with_engine!(self, |_engine, s| s.build().map(|_| s.warnings())?);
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
        with_engine!(self, |engine, s| {
            engine::output::Schedule::of(s).interval_at((time / s.dt).round() as u64)
        })
    }

    /// The grains and the time steps (after the settling) of a run of it, built once.
    pub fn size(&self) -> Result<(usize, u64)> {
        Ok(with_engine!(self, |engine, s| (
            s.build()?.grain_count(),
            engine::output::Schedule::of(s).total_steps,
        )))
    }

    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        with_engine!(self, |engine, _| engine::DIM)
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
        Ok(with_engine!(self, |engine, s| {
            let params = s.params()?;
            let input = engine::measure::MeasureInput::new(snapshot, params.gravity.length());
            let observables = input.observe(&params.measure);
            Observed {
                columns: observables.columns(),
                json: serde_json::to_value(&observables)
                    .context("cannot encode the observables")?,
            }
        }))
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
