//! `series.csv`: a row per output interval, the step's statistics then the [`Observables`].

use super::{Moment, Output, RunError};
use crate::app::App;
use crate::files::write_atomic;
use crate::measure::Observables;
use std::path::{Path, PathBuf};

/// The columns of `series.csv` before the [`Observables`].
const SERIES_HEADER: [&str; 10] = [
    "time_s",
    "kinetic_energy_j",
    "contacts",
    "active_contacts",
    "iterations",
    "residual",
    "converged",
    "max_overlap_m",
    "unconverged_steps",
    "bridges",
];

pub use talus_snapshot::run_folder::SERIES;

/// The writer of `series.csv`: a row at the start and at the end of every output interval,
/// each flushed (a row per interval is cheap to flush, and lets a long run be watched).
pub struct SeriesCsv {
    path: PathBuf,
    csv: csv::Writer<std::fs::File>,
    /// The time (s) of the last row the file holds when the run resumes: rows up to it are
    /// not written again.
    written_to: Option<f64>,
}

impl SeriesCsv {
    /// `series.csv` in the run folder `out` with its header, ready for the rows after
    /// `resumed_at` (s): a new file, or, for a resumed run, the file with its rows up to
    /// `resumed_at`, those after it dropped (written after the checkpoint by the interrupted
    /// run).
    pub fn open(out: &Path, resumed_at: Option<f64>) -> Result<SeriesCsv, RunError> {
        let path = out.join(SERIES);
        let csv = rows_up_to(&path, resumed_at).map_err(|cause| RunError::Io {
            path: path.clone(),
            cause,
        })?;
        Ok(SeriesCsv {
            path,
            csv,
            written_to: resumed_at,
        })
    }

    /// Writes the row of `app`'s present step, whose interval's largest overlap is `overlap`
    /// (m).
    fn write_row(&mut self, app: &App, overlap: f64) -> std::io::Result<()> {
        let (res, stats) = (&app.resources, &app.resources.stats);
        let solve = &stats.solve;
        let mut row = vec![
            res.clock.time_to_print().to_string(),
            stats.kinetic_energy.to_string(),
            solve.contacts.to_string(),
            solve.active_contacts.to_string(),
            solve.iterations.to_string(),
            solve.residual.to_string(),
            u8::from(solve.converged).to_string(),
            overlap.to_string(),
            res.unconverged_steps.to_string(),
            stats.bridges.to_string(),
        ];
        row.extend(res.observables.columns().iter().map(|c| c.1.to_string()));
        self.csv.write_record(&row)?;
        self.csv.flush()
    }
}

impl Output for SeriesCsv {
    fn on_output(&mut self, moment: &Moment) -> Result<(), RunError> {
        let status = &moment.status;
        // the rows' times are rounded to the nanosecond (`Clock::time_to_print`)
        let written = self.written_to.is_some_and(|t| status.time <= t + 1e-9);
        if status.settling || status.interval.is_none() || written {
            return Ok(());
        }
        (self.write_row(moment.app, moment.interval_overlap)).map_err(|cause| RunError::Io {
            path: self.path.clone(),
            cause,
        })
    }
}

/// The file at `path` with its header and its rows up to `resumed_at` (s), open for more.
fn rows_up_to(path: &Path, resumed_at: Option<f64>) -> std::io::Result<csv::Writer<std::fs::File>> {
    let observables = Observables::default();
    let header = SERIES_HEADER.iter().copied();
    let mut kept = csv::Writer::from_writer(Vec::new());
    kept.write_record(header.chain(observables.columns().iter().map(|c| c.0)))?;
    if let Some(at) = resumed_at {
        // flexible: a row written after the checkpoint may be torn
        let old = csv::ReaderBuilder::new().flexible(true).from_path(path)?;
        for row in old.into_records() {
            let row = row?;
            let time = row.get(0).and_then(|t| t.parse::<f64>().ok());
            if time.is_some_and(|t| t <= at + 1e-9) {
                kept.write_record(&row)?;
            }
        }
    }
    let text = kept.into_inner().map_err(|e| e.into_error())?;
    write_atomic(path, &text)?;
    let file = std::fs::OpenOptions::new().append(true).open(path)?;
    Ok(csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(file))
}
