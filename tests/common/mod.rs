//! Helpers shared by the integration tests: driving the `ryushi` binary, reading its series,
//! and the scenes several tests start from.

use std::process::Command;

/// Runs the `ryushi` binary with `args`: (exit code, stdout, stderr).
#[allow(dead_code)] // the tests that start from a scene of their own do not run the binary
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

/// The falling-body validation's tank (0.3 m × 0.25 m, 0.15 m of water) at Δx = 5 mm with a
/// neutrally buoyant square (D = 50 mm) at rest in the middle of the water.
#[allow(dead_code)] // only the coupled-body tests start from it
pub fn tank_with_square() -> ryushi::rigid::FluidBodies<2> {
    use ryushi::validate::rigid_fluid::{body, falling_shape, falling_tank};
    let dx = 0.005;
    let shape = falling_shape("square").unwrap();
    let props = shape.mass_properties(1000.0);
    let b = body(&shape, 1000.0, dx, nalgebra::SVector::from([0.15, 0.075])).unwrap();
    falling_tank(b, props.mass / 1000.0, dx).unwrap()
}
