//! Solid cases through the CLI: the example checks cleanly, `ryushi run` of a coarse uniaxial
//! tension case writes `.vtp` frames with the solid fields and a `series.csv` whose platen
//! reaction peaks at the tension cut-off.

mod common;
use common::ryushi;

#[test]
fn the_solid_example_checks_cleanly() {
    let (code, out, err) = ryushi(&["check", "examples/uniaxial_compression.toml"]);
    assert_eq!(code, 0, "{err}");
    for needle in [
        "total-Lagrangian SPH solids",
        "800 particles",
        "estimated Δt",
        "no problems found",
    ] {
        assert!(out.contains(needle), "no `{needle}` in {out}");
    }
}

#[test]
fn a_solid_run_writes_the_solid_fields_and_the_platen_reactions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().to_str().expect("UTF-8");
    let case = "tests/cases/solid_tension_coarse.toml";
    let (code, _, err) = ryushi(&["run", case, "--out", out, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let frames = ryushi::io::vtk::read_pvd(&dir.path().join("solid_tension_coarse.pvd"))
        .expect("the .pvd reads");
    assert!(frames.len() >= 6, "{} frames", frames.len());
    let vtp = std::fs::read_to_string(dir.path().join(&frames.last().expect("a frame").1))
        .expect("the last frame reads");
    assert!(vtp.contains("NumberOfPoints=\"200\""));
    for name in ryushi::io::solid_vtk::SOLID_POINT_ARRAYS {
        assert!(vtp.contains(&format!("Name=\"{name}\"")), "no {name} array");
    }
    let series = std::fs::read_to_string(dir.path().join("series.csv")).expect("series.csv");
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    for c in [
        "time",
        "solid_volume",
        "bottom_fy",
        "top_fx",
        "top_fy",
        "top_displacement",
    ] {
        assert!(header.contains(&c), "no column {c} in {header:?}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).expect("a column");
    let (top, bottom) = (col("top_fy"), col("bottom_fy"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
        .collect();
    // The block is 1 m wide (per metre of depth) and, between symmetry platens, uniformly
    // stressed: the mean platen load is the axial stress (its lateral contraction at the peak,
    // ν σ_t/E ≈ 10⁻⁴, is negligible). It peaks when every particle reaches σ_t at once: within
    // the 3 % of the issue at any resolution.
    let peak = rows
        .iter()
        .map(|r| 0.5 * (r[top] - r[bottom]))
        .fold(0.0, f64::max);
    let cutoff = 3e4;
    assert!(
        (peak - cutoff).abs() < 0.03 * cutoff,
        "peak {peak} vs σ_t = {cutoff}"
    );
    let last = rows.last().expect("rows");
    assert!(
        0.5 * (last[top] - last[bottom]) < 0.5 * cutoff,
        "the block did not break: load {} at the end",
        0.5 * (last[top] - last[bottom])
    );
}
