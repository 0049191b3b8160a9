//! Helpers shared by the integration tests that drive the `ryushi` binary.

use std::process::Command;

/// Runs the `ryushi` binary with `args`: (exit code, stdout, stderr).
pub fn ryushi(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ryushi"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The column `name` of a `series.csv` text as numbers, one per row.
#[allow(dead_code)] // not every test binary that shares this module reads a series
pub fn series_column(series: &str, name: &str) -> Vec<f64> {
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column `{name}` in {header:?}"));
    lines
        .map(|l| l.split(',').nth(k).expect("value").parse().expect("number"))
        .collect()
}
