//! The checkpoint of a run folder: the whole state, rewritten at the end of every output
//! interval and where a signal stops the run, for `resume`.

use super::{Moment, Output, RunEnd, RunError, Summary};
use crate::checkpoint::Checkpoint;
use std::path::{Path, PathBuf};

pub use talus_snapshot::run_folder::CHECKPOINT;

/// The writer of the checkpoint.
pub struct Checkpoints {
    path: PathBuf,
    /// The step the run starts (or resumes) at, whose state is not written again.
    from_step: u64,
}

impl Checkpoints {
    /// The checkpoint of the run folder `out`, for a run that starts at step `from_step`.
    pub fn new(out: &Path, from_step: u64) -> Checkpoints {
        Checkpoints {
            path: out.join(CHECKPOINT),
            from_step,
        }
    }

    fn write(&self, moment: &Moment) -> Result<(), RunError> {
        Ok(Checkpoint::capture(moment.app, moment.totals).write(&self.path)?)
    }
}

impl Output for Checkpoints {
    fn on_output(&mut self, moment: &Moment) -> Result<(), RunError> {
        let s = &moment.status;
        if s.settling || s.interval.is_none() || s.steps == self.from_step {
            return Ok(());
        }
        self.write(moment)
    }

    fn on_end(&mut self, moment: &Moment, summary: &Summary) -> Result<(), RunError> {
        // at the end of a completed run the last interval's is written already
        match summary.status {
            RunEnd::Interrupted => self.write(moment),
            RunEnd::Completed => Ok(()),
        }
    }
}
