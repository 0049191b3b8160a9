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

#[test]
fn a_clamp_shape_holds_the_solid_particles_inside_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let case = dir.path().join("cantilever.toml");
    // A 1 m × 0.1 m cantilever at Δx = 0.025 m (4 layers) clamped over x < 0.075 m: the lattice
    // columns at x = 0.0125, 0.0375, 0.0625 m, i.e. 3 × 4 = 12 particles.
    std::fs::write(
        &case,
        "[simulation]\ndimension = 2\nspacing = 0.025\nsmoothing_ratio = 1.3\nend_time = 0.002\n\
         gravity = [0.0, -9.81]\n\
         [materials.rubber]\nmodel = \"neo_hookean\"\nyoung = 1.0e6\npoisson = 0.3\n\
         [[regions]]\nkind = \"solid\"\nshape = { type = \"box\", lower = [0.0, 0.0], upper = [1.0, 0.1] }\n\
         clamp = { type = \"box\", lower = [-1.0, -1.0], upper = [0.075, 1.0] }\n",
    )
    .expect("writable");
    let path = case.to_str().expect("UTF-8");
    let (code, out, err) = ryushi(&["check", path]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("160 particles (12 clamped"), "{out}");
    let out_dir = dir.path().join("out");
    let (code, _, err) = ryushi(&[
        "run",
        path,
        "--out",
        out_dir.to_str().expect("UTF-8"),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out_dir.join("series.csv").exists());
}
