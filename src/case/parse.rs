//! Reading a TOML case file into the [`CaseFile`] schema, with errors that name the file, the
//! line, the key path and, for a misspelt key, the closest valid one.

use super::schema::CaseFile;
use super::validate::Problem;
use crate::{Error, Result};
use std::path::Path;

/// Parses case-file text; `file` names it in errors. A syntax error, an unknown key, a wrong
/// type or a missing required key is an [`Error::Case`] naming the file, the key path
/// (`simulation.spacing`), the line and column, and what is allowed.
pub fn parse_case_text(text: &str, file: &Path) -> Result<CaseFile> {
    let de = toml::Deserializer::parse(text).map_err(|e| toml_error(file, text, "", &e))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        toml_error(file, text, &path, e.inner())
    })
}

/// Reads and parses a case file ([`parse_case_text`]).
pub fn read_case_file(file: &Path) -> Result<(String, CaseFile)> {
    let text = std::fs::read_to_string(file).map_err(|source| Error::Io {
        path: file.to_path_buf(),
        source,
    })?;
    let case = parse_case_text(&text, file)?;
    Ok((text, case))
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn toml_error(file: &Path, text: &str, path: &str, e: &toml::de::Error) -> Error {
    let at = e
        .span()
        .map(|span| {
            let (l, c) = line_column(text, span.start);
            format!(" (line {l}, column {c})")
        })
        .unwrap_or_default();
    let message = e.message().trim().to_string();
    let path = if path == "." { "" } else { path };
    let join = |given: &str| {
        if path.is_empty() {
            given.to_string()
        } else if path.ends_with(given) {
            path.to_string()
        } else {
            format!("{path}.{given}")
        }
    };
    let problem = if let Some((given, allowed)) = unknown_field(&message) {
        let hint = closest(&given, &allowed)
            .map(|c| format!("did you mean `{c}`? "))
            .unwrap_or_default();
        Problem {
            key: join(&given),
            message: format!(
                "unknown key{at}: {hint}valid keys here: {}",
                allowed.join(", ")
            ),
        }
    } else if let Some(missing) = message
        .strip_prefix("missing field `")
        .and_then(|m| m.split('`').next())
    {
        Problem {
            key: join(missing),
            message: format!("missing{at}: this key is required (see docs/case-format.md)"),
        }
    } else if path.is_empty() {
        Problem {
            key: "TOML syntax".into(),
            message: format!("{message}{at}"),
        }
    } else {
        Problem {
            key: path.to_string(),
            message: format!("{message}{at}"),
        }
    };
    super::case_error(file, vec![problem])
}

/// Splits serde's "unknown field `x`, expected one of `a`, `b`" (or "expected `a`", "there
/// are no fields") into the given name and the allowed ones.
fn unknown_field(message: &str) -> Option<(String, Vec<String>)> {
    let rest = message.strip_prefix("unknown field ")?;
    let names: Vec<String> = rest
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    let (given, allowed) = names.split_first()?;
    Some((given.clone(), allowed.to_vec()))
}

/// The allowed name closest to `given` by edit distance, if it is plausibly a typo.
pub(crate) fn closest<S: AsRef<str>>(given: &str, allowed: &[S]) -> Option<String> {
    allowed
        .iter()
        .map(|a| (strsim::damerau_levenshtein(given, a.as_ref()), a.as_ref()))
        .filter(|(d, a)| *d <= 2.max(a.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse_case_text(text, Path::new("t.toml"))
            .expect_err("the text is invalid")
            .to_string()
    }

    const OK: &str = "[simulation]\ndimension = 2\nspacing = 0.1\nend_time = 1.0\n";

    #[test]
    fn a_minimal_file_parses() {
        let c = parse_case_text(OK, Path::new("t.toml")).expect("valid");
        assert_eq!(c.simulation.dimension, 2);
        assert!(c.regions.is_empty());
    }

    #[test]
    fn a_misspelt_key_names_its_path_and_the_closest_valid_key() {
        let e = err("[simulation]\ndimension = 2\nspacng = 0.1\nend_time = 1.0\n");
        assert!(e.contains("simulation.spacng"), "{e}");
        assert!(e.contains("did you mean `spacing`"), "{e}");
        assert!(e.contains("line 3"), "{e}");
    }

    #[test]
    fn a_wrong_type_names_the_key_path() {
        let e = err(&format!(
            "{OK}[[regions]]\nkind = \"fluid\"\nshape = {{ type = \"box\", lower = [0, \"a\"] }}\n"
        ));
        assert!(e.contains("regions[0].shape.lower"), "{e}");
    }

    #[test]
    fn a_missing_required_key_is_named() {
        let e = err("[simulation]\ndimension = 2\nend_time = 1.0\n");
        assert!(e.contains("spacing"), "{e}");
    }
}
