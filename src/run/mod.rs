//! Running a case: `ryushi check` ([`check`]) and `ryushi run` ([`driver`]) with progress,
//! probes and the start-up free-surface test; dispatches once on the case's dimension.

pub mod check;
pub mod driver;
pub mod free_surface;
pub mod probes;
pub mod progress;

pub use check::CheckReport;
pub use driver::{RunOptions, RunSummary};
pub use progress::ProgressMode;

use crate::Result;
use crate::case::load_case;
use std::path::Path;

/// Validates the case file at `path` and reports on it (see [`check::check_dim`]).
pub fn check_case(path: &Path) -> Result<CheckReport> {
    let case = load_case(path)?;
    match case.dimension {
        2 => check::check_dim::<2>(&case),
        _ => check::check_dim::<3>(&case),
    }
}

/// Runs the case file at `path` (see [`driver::run_dim`]).
pub fn run_case(path: &Path, opts: &RunOptions) -> Result<RunSummary> {
    let case = load_case(path)?;
    match case.dimension {
        2 => driver::run_dim::<2>(&case, opts),
        _ => driver::run_dim::<3>(&case, opts),
    }
}
