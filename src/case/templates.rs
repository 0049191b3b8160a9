//! `ryushi new`: the commented example cases of `examples/`, compiled in, written out as
//! starting points.

use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// (template name, file name, text) of every template.
pub const TEMPLATES: [(&str, &str, &str); 5] = [
    (
        "cavity",
        "cavity.toml",
        include_str!("../../examples/cavity.toml"),
    ),
    (
        "dam-break-2d",
        "dam_break_2d.toml",
        include_str!("../../examples/dam_break_2d.toml"),
    ),
    (
        "sloshing-tank",
        "sloshing_tank.toml",
        include_str!("../../examples/sloshing_tank.toml"),
    ),
    (
        "couette",
        "couette.toml",
        include_str!("../../examples/couette.toml"),
    ),
    (
        "landslide",
        "landslide_into_reservoir.toml",
        include_str!("../../examples/landslide_into_reservoir.toml"),
    ),
];

/// Writes template `name` into folder `dir` (created if missing) and returns the file's path.
/// Refuses to overwrite an existing file.
pub fn write_template(name: &str, dir: &Path) -> Result<PathBuf> {
    let Some((_, file, text)) = TEMPLATES.iter().find(|t| t.0 == name) else {
        let names: Vec<&str> = TEMPLATES.iter().map(|t| t.0).collect();
        let hint = super::parse::closest(name, &names)
            .map(|c| format!("did you mean `{c}`? "))
            .unwrap_or_default();
        return Err(Error::invalid(
            format!("template `{name}`"),
            format!("{hint}one of {}", names.join(", ")),
        ));
    };
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let path = dir.join(file);
    if path.exists() {
        return Err(Error::invalid(
            format!("{} already exists", path.display()),
            "a folder without a file of that name (ryushi new does not overwrite)",
        ));
    }
    std::fs::write(&path, text).map_err(|source| Error::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}
