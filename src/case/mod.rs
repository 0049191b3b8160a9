//! Case files: the TOML schema ([`schema`]), parsing with key-path errors ([`parse`]), value
//! checks ([`validate`]) into a [`Case`] ([`model`]), shapes ([`shapes`]), the open channel
//! of `inflow` and `outflow` regions ([`open`]) and the particle scene they make ([`scene`]). `docs/case-format.md` documents every key.

pub mod model;
pub mod open;
pub mod parse;
pub mod scene;
pub mod schema;
pub mod shapes;
pub mod templates;
pub mod validate;

pub use model::{
    BodyMotion, BodySpec, Case, ContactSpec, FreeSurfaceDetection, OpenSpec, ProbeQuantity,
    ProbeSpec, RegionKind, RegionSpec, ShapeSpec,
};
pub use scene::{
    ExtraParticles, ParticleKindCount, RegionCount, Scene, build_scene, build_scene_with,
    position_update_for, wall_guard_for, wall_pressure_for,
};
pub use validate::{Problem, validate_case};

use crate::{Error, Result};
use std::path::Path;

/// The [`Error::Case`] for `problems` of `file`.
pub fn case_error(file: &Path, problems: Vec<Problem>) -> Error {
    Error::Case {
        file: file.to_path_buf(),
        problems: problems.iter().map(Problem::to_string).collect(),
    }
}

/// Reads, parses and validates a case file. Parse errors are [`Error::InvalidInput`]; value
/// problems are one [`Error::Case`] listing all of them.
pub fn load_case(file: &Path) -> Result<Case> {
    let (_, raw) = parse::read_case_file(file)?;
    validate_case(&raw, file).map_err(|p| case_error(file, p))
}

/// Validates case-file text (as [`load_case`], without reading a file).
pub fn load_case_text(text: &str, file: &Path) -> Result<Case> {
    let raw = parse::parse_case_text(text, file)?;
    validate_case(&raw, file).map_err(|p| case_error(file, p))
}
