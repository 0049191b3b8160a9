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
    // The last frame, read by the independent Python reader.
    let py = std::process::Command::new("python3")
        .arg("tests/read_vtp.py")
        .arg(&out_dir)
        .output()
        .expect("python3 is installed (CI installs it)");
    assert!(
        py.status.success(),
        "{}",
        String::from_utf8_lossy(&py.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&py.stdout).expect("one JSON object");
    assert_eq!(v["points"], 160);
    let clamped: Vec<i64> = serde_json::from_value(v["clamped"].clone()).expect("clamped");
    let u: Vec<f64> = serde_json::from_value(v["displacement"].clone()).expect("displacement");
    assert_eq!(clamped.iter().filter(|&&c| c == 1).count(), 12);
    // The last series row: time t and step Δt.
    let series = std::fs::read_to_string(out_dir.join("series.csv")).expect("series.csv");
    let last: Vec<f64> = series
        .lines()
        .last()
        .expect("rows")
        .split(',')
        .map(|x| x.parse().expect("a number"))
        .collect();
    let (t, dt) = (last[0], last[2]);
    // Beyond the elastic wave from the clamp (c_p t ≈ 0.07 m plus a support) the beam falls
    // freely: symplectic Euler gives u_y = −g Δt² n(n + 1)/2 = −½ g t (t + Δt) exactly. The
    // explicit scheme's numerical precursor reaches one support (0.065 m) further each step with
    // an amplitude falling about as CFL^k = 0.15^k after k supports, so from x > 0.8 m (11
    // supports from the clamp, ≈ 10⁻⁹) the free fall holds to 10⁻⁶.
    let free_fall = -0.5 * 9.81 * t * (t + dt);
    // Particles are numbered x fastest, 40 per row: column c = i % 40 at x = (c + ½) Δx.
    for i in 0..160 {
        let (ux, uy) = (u[3 * i], u[3 * i + 1]);
        if clamped[i] == 1 {
            assert_eq!((ux, uy), (0.0, 0.0), "clamped particle {i} moved");
        } else if i % 40 >= 32 {
            assert!(
                (uy - free_fall).abs() < 1e-6 * free_fall.abs()
                    && ux.abs() < 1e-6 * free_fall.abs(),
                "particle {i}: u = ({ux:e}, {uy:e}) vs free fall {free_fall:e}"
            );
        }
    }
}
