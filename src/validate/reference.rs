//! Readers for the published reference data in `shared/reference/` (CSV with `#` comments).

use crate::{Error, Result};

/// A reference table: column names and rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names from the header line.
    pub columns: Vec<String>,
    /// Rows, each with one value per column.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parses the text of a reference CSV: lines starting with `#` are comments, the first other
    /// line is the header, the rest are numeric rows.
    pub fn parse(text: &str, origin: &str) -> Result<Table> {
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        let header = lines.next().ok_or_else(|| {
            Error::invalid(
                format!("{origin}: no header line"),
                "a CSV header after the comments",
            )
        })?;
        let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            let row: std::result::Result<Vec<f64>, _> =
                line.split(',').map(|v| v.trim().parse::<f64>()).collect();
            let row = row.map_err(|e| {
                Error::invalid(
                    format!("{origin}: data row {} `{line}`: {e}", k + 1),
                    "comma-separated numbers",
                )
            })?;
            if row.len() != columns.len() {
                return Err(Error::invalid(
                    format!("{origin}: data row {} has {} values", k + 1, row.len()),
                    format!("{} values, one per column", columns.len()),
                ));
            }
            rows.push(row);
        }
        Ok(Table { columns, rows })
    }

    /// The column whose name is `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// Ghia, Ghia & Shin (1982), Table I: u/U along the vertical centreline x = 0.5 of the lid-driven
/// cavity (`reference/ghia1982_u_vertical_centerline.csv`, sources in its header).
pub const GHIA_U: &str = include_str!("../../reference/ghia1982_u_vertical_centerline.csv");

/// Ghia, Ghia & Shin (1982), Table II: v/U along the horizontal centreline y = 0.5
/// (`reference/ghia1982_v_horizontal_centerline.csv`).
pub const GHIA_V: &str = include_str!("../../reference/ghia1982_v_horizontal_centerline.csv");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_ghia_tables_have_17_points_and_the_lid_value() {
        let u = Table::parse(GHIA_U, "u").unwrap();
        let v = Table::parse(GHIA_V, "v").unwrap();
        assert_eq!(u.rows.len(), 17);
        assert_eq!(v.rows.len(), 17);
        assert_eq!(*u.column("Re100").unwrap().last().unwrap(), 1.0);
    }

    #[test]
    fn parses_comments_header_and_rows_and_rejects_bad_rows() {
        let t = Table::parse("# c\n# d\ny,a\n0,1\n0.5, 2\n", "t").unwrap();
        assert_eq!(t.columns, vec!["y", "a"]);
        assert_eq!(t.column("a").unwrap(), vec![1.0, 2.0]);
        assert!(Table::parse("y,a\n0,x\n", "t").is_err());
        assert!(Table::parse("y,a\n0\n", "t").is_err());
        assert!(Table::parse("# only\n", "t").is_err());
    }
}
