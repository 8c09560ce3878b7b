//! `talus measure`: the observables of a run folder's stored snapshots measured again without
//! simulating, into `measure.csv` (a row per snapshot) and `measure.json` (the last
//! snapshot's).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::engine::Scenario;
use crate::store;

/// The observables of every snapshot, measured again.
pub use talus_snapshot::run_folder::MEASURE_CSV as CSV;
/// The observables of the last snapshot, measured again.
pub use talus_snapshot::run_folder::MEASURE_JSON as JSON;
/// The scenario's copy in a run folder.
pub use talus_snapshot::run_folder::SCENARIO;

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
