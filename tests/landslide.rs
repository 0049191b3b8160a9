//! The landslide example (issue 9) through the CLI: the slope fails while gravity is ramped on
//! (its stability number γH/c = 9.8 is nearly twice Taylor's 5.2 for a 60° slope in clay), part
//! of it changes phase and flows into the reservoir, and the mass of each material is
//! conserved to round-off through the phase change. Bad `[phase_change]` tables are named.

mod common;
use common::ryushi;
use ryushi::io::vtk::{read_pvd, read_vtp};

const EXAMPLE: &str = include_str!("../examples/landslide_into_reservoir.toml");
const DX: f64 = 0.025;

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Runs the case `text` in `dir` (output in `dir/out`) and returns the output folder and its
/// `phase_change.json`.
fn run_example(dir: &tempfile::TempDir, text: &str) -> (std::path::PathBuf, serde_json::Value) {
    let case = dir.path().join("landslide.toml");
    std::fs::write(&case, text).expect("write the case");
    let out = dir.path().join("out");
    let (code, _, err) = ryushi(&[
        "run",
        case.to_str().expect("UTF-8"),
        "--out",
        out.to_str().expect("UTF-8"),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let record = serde_json::from_str(
        &std::fs::read_to_string(out.join("phase_change.json")).expect("phase_change.json"),
    )
    .expect("JSON");
    (out, record)
}

#[test]
fn the_slope_fails_changes_phase_and_flows_into_the_reservoir_conserving_mass() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The flow stage cut short (≈ 0.9 s after the phase change): the debris is in the water.
    let text = EXAMPLE
        .replace("end_time = 4.0", "end_time = 1.6")
        .replace("time = 2.5  ", "time = 1.5  ");
    assert_ne!(text, EXAMPLE, "the example's end_time line");
    let (out, record) = run_example(&dir, &text);
    let num = |k: &str| record[k].as_f64().unwrap_or_else(|| panic!("no {k}"));
    // It failed (a particle moved 0.05 H) before gravity was fully on (1 s).
    assert_eq!(record["by_displacement"], serde_json::Value::Bool(true));
    assert!(num("time") < 1.0, "failed at t = {}", num("time"));
    // Part of the slope failed and part stands (the crest behind the slip surface and the
    // clamped base): 192 of the 1 197 particles are the base.
    let (solid, converted) = (num("solid_particles"), num("converted"));
    assert_eq!(solid, 1197.0);
    let free = solid - 192.0;
    assert!(
        converted > 0.1 * free && converted < 0.9 * free,
        "{converted} of {free} unclamped particles changed phase"
    );
    // Mass through the phase change: ρ V⁰ of every solid particle; the fluid keeps the failed
    // particles' mass, the walls the rest.
    let solid_mass = num("solid_mass");
    assert!(relative(solid_mass, 2000.0 * solid * DX * DX) < 1e-12);
    assert!(relative(num("fluid_mass") + num("wall_mass"), solid_mass) < 1e-12);
    assert!(relative(num("fluid_mass"), 2000.0 * converted * DX * DX) < 1e-12);

    // Every row of the flow's series: the debris is the failed soil's mass, the water its
    // 80 × 20 particles' (2 m × 0.5 m).
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series.csv");
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let (c_conv, c_water, c_debris) = (col("converted"), col("mass_water"), col("mass_debris"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("a number")).collect())
        .collect();
    assert!(rows.len() > 100, "{} rows", rows.len());
    let water = 1000.0 * 1600.0 * DX * DX;
    for r in &rows {
        assert_eq!(r[c_conv], converted);
        assert!(relative(r[c_water], water) < 1e-12, "water {}", r[c_water]);
        assert!(relative(r[c_debris], num("fluid_mass")) < 1e-12);
    }
    assert!(relative(rows[0][col("time")], num("time")) < 1e-12);

    // The solid stage's frames and the flow's; at the end debris is in the reservoir (beyond
    // the bench's edge at x = 1.6 m, below the still-water level y = 0).
    assert!(read_pvd(&out.join("solid/landslide_into_reservoir.pvd")).is_ok());
    let frames = read_pvd(&out.join("landslide_into_reservoir.pvd")).expect("the .pvd");
    let last = read_vtp(&out.join(&frames.last().expect("a frame").1)).expect("the last frame");
    assert!(
        (last.time - 1.6).abs() < 0.01,
        "last frame at {}",
        last.time
    );
    let vtp = std::fs::read_to_string(out.join(&frames.last().expect("a frame").1))
        .expect("the last frame");
    assert!(vtp.contains("Name=\"material\""));
    let debris_in_water = (0..last.points.len())
        .filter(|&i| last.is_fluid(i) && last.material[i] == 1)
        .filter(|&i| last.points[i][0] > 1.6 && last.points[i][1] < 0.0)
        .count();
    assert!(
        debris_in_water > 20,
        "{debris_in_water} debris particles in the reservoir"
    );
    // No fluid inside the bench (x < 1.6 m below its top rows) or under the floor: fluid does
    // not enter walls (the wall guard of free-surface cases).
    let inside = (0..last.points.len())
        .filter(|&i| last.is_fluid(i))
        .filter(|&i| {
            let x = last.points[i];
            (x[0] < 1.6 - DX / 2.0 && x[1] < -0.075 - DX / 2.0) || x[1] < -0.5
        })
        .count();
    assert_eq!(inside, 0, "fluid particles inside the walls");
    // Water is material 0, the debris 1: its particles are the converted ones.
    let debris = (0..last.points.len())
        .filter(|&i| last.is_fluid(i) && last.material[i] == 1)
        .count();
    assert_eq!(debris as f64, converted);
    let frames_dir = dir.path().join("frames");
    let (code, _, err) = ryushi(&[
        "render",
        out.to_str().expect("UTF-8"),
        "--field",
        "material",
        "--out",
        frames_dir.to_str().expect("UTF-8"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_dir(&frames_dir).expect("frames").count(),
        frames.len()
    );
}

#[test]
fn the_example_checks_and_bad_phase_change_tables_are_named() {
    let (code, out, err) = ryushi(&["check", "examples/landslide_into_reservoir.toml"]);
    assert_eq!(code, 0, "{err}");
    for needle in [
        "1197 particles",
        "phase change:",
        "`debris` fluid",
        "reservoir",
        "1600 particles",
        "no problems found",
    ] {
        assert!(out.contains(needle), "no `{needle}` in {out}");
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let bad = [
        (
            EXAMPLE.replace("material = \"debris\"", "material = \"clay\""),
            "phase_change.material",
            "is a solid material",
        ),
        (
            EXAMPLE.replace(
                "density = 2000.0               # the clay's",
                "density = 1800.0               # the clay's",
            ),
            "phase_change.material",
            "expected the solid's density",
        ),
        (
            EXAMPLE.replace("time = 2.5  ", "time = 9.5  "),
            "phase_change.time",
            "simulation.end_time",
        ),
        (
            EXAMPLE.replace("time = 2.5  ", "remaining = \"rubble\"\ntime = 2.5  "),
            "phase_change.remaining",
            "expected `wall`",
        ),
        (
            {
                let (a, b) = (
                    EXAMPLE.find("[phase_change]").expect("the table"),
                    EXAMPLE.find("[solver]").expect("the solver"),
                );
                format!("{}{}", &EXAMPLE[..a], &EXAMPLE[b..])
            },
            ".kind",
            "with a [phase_change] table",
        ),
        (
            // The soil's base reaching into the reservoir.
            EXAMPLE.replacen("upper = [1.6, 0.0]", "upper = [1.8, 0.0]", 1),
            "regions[0].shape",
            "overlaps",
        ),
    ];
    for (k, (text, key, message)) in bad.iter().enumerate() {
        let file = dir.path().join(format!("bad{k}.toml"));
        std::fs::write(&file, text).expect("write");
        let (code, out, err) = ryushi(&["check", file.to_str().expect("UTF-8")]);
        assert_ne!(code, 0, "case {k} passed: {out}");
        assert!(
            err.contains(key) && err.contains(message),
            "case {k}: no `{key}` / `{message}` in {err}"
        );
    }
}

#[test]
fn with_remaining_solid_the_standing_slope_deforms_with_the_flow_and_mass_is_conserved() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The flow stage cut short (≈ 0.3 s after the phase change), the standing soil a solid
    // coupled with the fluid (`src/solid/coupled.rs`).
    let text = EXAMPLE
        .replace("end_time = 4.0", "end_time = 1.0")
        .replace("time = 2.5  ", "remaining = \"solid\"\ntime = 1.0  ");
    let (out, record) = run_example(&dir, &text);
    let num = |k: &str| record[k].as_f64().unwrap_or_else(|| panic!("no {k}"));
    let (solid, converted) = (num("solid_particles"), num("converted"));
    assert!(converted > 0.0 && converted < solid - 192.0);
    let solid_mass = num("solid_mass");
    assert!(relative(num("fluid_mass") + num("wall_mass"), solid_mass) < 1e-12);
    // The debris' mass in every row of the flow's series.
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series.csv");
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let c_debris = header
        .iter()
        .position(|h| *h == "mass_debris")
        .expect("mass_debris");
    let mut rows = 0;
    for l in lines {
        let v: f64 = l
            .split(',')
            .nth(c_debris)
            .expect("a value")
            .parse()
            .expect("a number");
        assert!(relative(v, num("fluid_mass")) < 1e-12, "debris {v}");
        rows += 1;
    }
    assert!(rows > 20, "{rows} rows");
    // The standing soil's surface layer is in the frames as wall particles, and it has moved
    // since the phase change (it is not frozen): between the first and the last frame of the
    // flow some wall particle left its place, while the tank's and the bench's stay.
    let frames = read_pvd(&out.join("landslide_into_reservoir.pvd")).expect("the .pvd");
    let first = read_vtp(&out.join(&frames[0].1)).expect("the first frame");
    let last = read_vtp(&out.join(&frames.last().expect("a frame").1)).expect("the last frame");
    assert_eq!(first.points.len(), last.points.len());
    let moved = (0..last.points.len())
        .filter(|&i| !last.is_fluid(i))
        .map(|i| {
            let (a, b) = (first.points[i], last.points[i]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    assert!(
        moved > 1e-4 && moved < 0.5,
        "the standing soil moved {moved} m"
    );
}
