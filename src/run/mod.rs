//! Running a case: `ryushi check` ([`check`]) and `ryushi run` ([`driver`]) with progress,
//! probes and the start-up free-surface test; dispatches once on the case's dimension.

pub mod check;
pub mod driver;
pub mod free_surface;
pub mod phase_change;
pub mod probes;
pub mod progress;
pub mod solid;

pub use check::CheckReport;
pub use driver::{RunOptions, RunSummary};
pub use progress::ProgressMode;

use crate::Result;
use crate::case::load_case;
use std::path::Path;

/// Validates the case file at `path` and reports on it (see [`check::check_dim`]).
pub fn check_case(path: &Path) -> Result<CheckReport> {
    let case = load_case(path)?;
    if case.phase_change.is_some() {
        let (solids, mut report) = match case.dimension {
            2 => (
                phase_change::check_summary::<2>(&case)?,
                check::check_dim::<2>(&case)?,
            ),
            _ => (
                phase_change::check_summary::<3>(&case)?,
                check::check_dim::<3>(&case)?,
            ),
        };
        report.solid_summary = Some(solids);
        return Ok(report);
    }
    if !case.solids.is_empty() {
        let summary = match case.dimension {
            2 => solid::check_summary::<2>(&case)?,
            _ => solid::check_summary::<3>(&case)?,
        };
        return Ok(CheckReport {
            name: case.name.clone(),
            dimension: case.dimension,
            spacing: case.spacing,
            h: case.smoothing_ratio * case.spacing,
            kernel: case.kernel.name(),
            regions: Vec::new(),
            mean_neighbours: 0.0,
            dt: 0.0,
            steps: 0.0,
            free_fall: None,
            memory_bytes: 0.0,
            run_refusals: Vec::new(),
            free_surface: None,
            solid_summary: Some(summary),
            bodies: Vec::new(),
            body_particles: 0,
            rheology: Vec::new(),
            open: Vec::new(),
        });
    }
    match case.dimension {
        2 => check::check_dim::<2>(&case),
        _ => check::check_dim::<3>(&case),
    }
}

/// Runs the case file at `path` (see [`driver::run_dim`]).
pub fn run_case(path: &Path, opts: &RunOptions) -> Result<RunSummary> {
    let case = load_case(path)?;
    if case.phase_change.is_some() {
        return match case.dimension {
            2 => phase_change::run_phase_change_dim::<2>(&case, opts),
            _ => phase_change::run_phase_change_dim::<3>(&case, opts),
        };
    }
    if !case.solids.is_empty() {
        return match case.dimension {
            2 => solid::run_solid_dim::<2>(&case, opts),
            _ => solid::run_solid_dim::<3>(&case, opts),
        };
    }
    match case.dimension {
        2 => driver::run_dim::<2>(&case, opts),
        _ => driver::run_dim::<3>(&case, opts),
    }
}
