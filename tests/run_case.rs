//! `ryushi run`: the output files parse with an independent reader and match the particle set,
//! a restart continues bit for bit, the thread count changes nothing, an unstable case stops
//! with exit code 1 and keeps its last good state, a free-surface case runs with its surface
//! flagged in the output.

use ryushi::case::{ParticleKindCount, load_case};
use ryushi::io::checkpoint::read_checkpoint;
use ryushi::io::vtk::{read_pvd, read_vtp};
use std::path::{Path, PathBuf};
use std::process::Command;

const TINY: &str = "tests/cases/tiny_cavity.toml";

mod common;
use common::{ryushi, series_column};

fn run_ok(args: &[&str]) -> String {
    let (code, out, err) = ryushi(args);
    assert_eq!(code, 0, "{args:?}: {out}\n{err}");
    out
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temp path")
}

/// Writes the case file `src` into `dir` as `name`, with its text `from` (which must occur)
/// replaced by `to`: a case cut to another end time. Returns the new file's path.
fn edited_case(src: &str, dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(src).expect("the case file");
    assert!(text.contains(from), "{src} no longer holds {from:?}");
    let path = dir.join(name);
    std::fs::write(&path, text.replace(from, to)).expect("write the edited case");
    path
}

/// The last frame listed in a run folder's `.pvd`.
fn last_frame(dir: &Path, name: &str) -> PathBuf {
    let frames = read_pvd(&dir.join(format!("{name}.pvd"))).expect("the .pvd reads");
    dir.join(&frames.last().expect("a frame").1)
}

#[test]
fn run_output_parses_with_python_and_matches_the_particle_set() {
    let dir = tempfile::tempdir().expect("temp dir");
    run_ok(&["run", TINY, "--out", s(dir.path()), "--quiet"]);
    // The particle set the case makes, from the library.
    let case = load_case(Path::new(TINY)).expect("the case is valid");
    let scene = ryushi::case::build_scene::<2>(&case).expect("the scene builds");
    let counts = ParticleKindCount::of(&scene.particles);
    let out = Command::new("python3")
        .arg("tests/read_vtp.py")
        .arg(dir.path())
        .output()
        .expect("python3 is installed (CI installs it)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let n = scene.particles.len();
    assert_eq!(v["points"], n);
    assert_eq!(v["verts"], n);
    for (name, comps) in [
        ("velocity", 3),
        ("pressure", 1),
        ("density", 1),
        ("mass", 1),
        ("kind", 1),
        ("id", 1),
    ] {
        assert_eq!(v["arrays"][name]["tuples"], n, "{name}");
        assert_eq!(v["arrays"][name]["components"], comps, "{name}");
    }
    let kinds: Vec<i64> = serde_json::from_value(v["kind"].clone()).expect("kinds");
    assert_eq!(kinds.iter().filter(|&&k| k == 0).count(), counts.fluid);
    assert_eq!(kinds.iter().filter(|&&k| k == 1).count(), counts.wall);
    let ids: Vec<u64> = serde_json::from_value(v["id"].clone()).expect("ids");
    assert_eq!(ids, scene.particles.id);
    // The last frame is the final state, which is also the final checkpoint: bit for bit.
    let c = read_checkpoint::<2>(&dir.path().join("checkpoint.bin")).expect("checkpoint");
    let p = &c.state.particles;
    let bits = |key: &str| -> Vec<u64> { serde_json::from_value(v[key].clone()).expect("bits") };
    let pad = |x: &[nalgebra::SVector<f64, 2>]| -> Vec<u64> {
        x.iter()
            .flat_map(|x| [x[0].to_bits(), x[1].to_bits(), 0.0f64.to_bits()])
            .collect()
    };
    assert_eq!(bits("points_bits"), pad(&p.position));
    assert_eq!(bits("velocity_bits"), pad(&p.velocity));
    let pb: Vec<u64> = p.pressure.iter().map(|x| x.to_bits()).collect();
    assert_eq!(bits("pressure_bits"), pb);
    // The .pvd lists the frames at increasing times ending at the final time.
    let times: Vec<f64> = serde_json::from_value(v["times"].clone()).expect("times");
    assert!(times.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(times.last().copied(), Some(c.state.time));
    assert!(c.state.time >= case.end_time * (1.0 - 1e-12));
    // series.csv: a header with the probe columns, one row per step from step 0.
    let series = std::fs::read_to_string(dir.path().join("series.csv")).expect("series.csv");
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(&header[..3], &["time", "step", "dt"]);
    assert!(header.contains(&"centre_u") && header.contains(&"centre_v"));
    let steps: Vec<usize> = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "{l}");
            cells[1].parse().expect("a step number")
        })
        .collect();
    assert_eq!(steps, (0..=c.state.steps).collect::<Vec<_>>());
}

#[test]
fn a_restart_from_the_midpoint_gives_bitwise_the_same_state_as_an_uninterrupted_run() {
    let straight = tempfile::tempdir().expect("temp dir");
    run_ok(&["run", TINY, "--out", s(straight.path()), "--quiet"]);
    // The same case stopped halfway (same name, half the end time), then restarted with the
    // full case from its checkpoint.
    let half = tempfile::tempdir().expect("temp dir");
    let half_case = edited_case(
        TINY,
        half.path(),
        "tiny_half.toml",
        "end_time = 0.3\n",
        "end_time = 0.15\n",
    );
    let out = half.path().join("out");
    run_ok(&["run", s(&half_case), "--out", s(&out), "--quiet"]);
    let mid = read_checkpoint::<2>(&out.join("checkpoint.bin")).expect("midpoint checkpoint");
    let full = read_checkpoint::<2>(&straight.path().join("checkpoint.bin")).expect("final");
    assert!(mid.state.steps > 0 && mid.state.steps < full.state.steps);
    let restart = out.join("checkpoint.bin");
    run_ok(&[
        "run",
        TINY,
        "--out",
        s(&out),
        "--restart",
        s(&restart),
        "--quiet",
    ]);
    let resumed = read_checkpoint::<2>(&out.join("checkpoint.bin")).expect("resumed");
    let (a, b) = (&full.state, &resumed.state);
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.time.to_bits(), b.time.to_bits());
    assert_eq!(a.last_acceleration.to_bits(), b.last_acceleration.to_bits());
    let vb = |v: &[nalgebra::SVector<f64, 2>]| -> Vec<u64> {
        v.iter()
            .flat_map(|x| [x[0].to_bits(), x[1].to_bits()])
            .collect()
    };
    let sb = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
    assert_eq!(vb(&a.particles.position), vb(&b.particles.position));
    assert_eq!(vb(&a.particles.velocity), vb(&b.particles.velocity));
    assert_eq!(sb(&a.particles.pressure), sb(&b.particles.pressure));
    assert_eq!(sb(&a.particles.density), sb(&b.particles.density));
    // And the last particle files are the same bytes.
    let fa = std::fs::read(last_frame(straight.path(), "tiny")).expect("frame");
    let fb = std::fs::read(last_frame(&out, "tiny")).expect("frame");
    assert!(fa == fb, "the final frames differ");
    // series.csv after the restart has each step once.
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series");
    assert_eq!(series.lines().count(), a.steps + 2);
}

#[test]
fn the_output_does_not_depend_on_the_thread_count() {
    let one = tempfile::tempdir().expect("temp dir");
    let two = tempfile::tempdir().expect("temp dir");
    run_ok(&[
        "--threads",
        "1",
        "run",
        TINY,
        "--out",
        s(one.path()),
        "--quiet",
    ]);
    run_ok(&[
        "run",
        TINY,
        "--out",
        s(two.path()),
        "--threads",
        "2",
        "--quiet",
    ]);
    let fa = std::fs::read(last_frame(one.path(), "tiny")).expect("frame");
    let fb = std::fs::read(last_frame(two.path(), "tiny")).expect("frame");
    assert!(fa == fb, "1 and 2 threads gave different final frames");
}

#[test]
fn an_unstable_case_exits_1_naming_step_time_and_particle_and_keeps_the_last_good_state() {
    for (case, needle) in [
        ("tests/cases/unstable.toml", "left the domain"),
        ("tests/cases/ppe_fails.toml", "pressure Poisson equation"),
    ] {
        let dir = tempfile::tempdir().expect("temp dir");
        let (code, _, err) = ryushi(&["run", case, "--out", s(dir.path()), "--quiet"]);
        assert_eq!(code, 1, "{case}: {err}");
        for n in [
            needle,
            "step ",
            "t = ",
            "particle id",
            "x = (",
            "Last good state",
        ] {
            assert!(err.contains(n), "{case}: stderr lacks `{n}`: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        let failed: usize = err
            .split("step ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|v| v.parse().ok())
            .expect("the failed step is named");
        let c = read_checkpoint::<2>(&dir.path().join("checkpoint.bin")).expect("checkpoint");
        assert_eq!(
            c.state.steps + 1,
            failed,
            "the checkpoint is the step before"
        );
        let f = read_vtp(&dir.path().join("last_good.vtp")).expect("last_good.vtp");
        assert_eq!(f.points.len(), c.state.particles.len());
        assert!(f.points.iter().flatten().all(|x| x.is_finite()));
        assert_eq!(f.time.to_bits(), c.state.time.to_bits());
    }
}

#[test]
fn the_dam_break_example_runs_and_flags_its_free_surface() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The example, cut to its first 0.05 s.
    let text = std::fs::read_to_string("examples/dam_break_2d.toml").expect("the example");
    let short: String = text
        .lines()
        .map(|l| {
            if l.starts_with("end_time") {
                "end_time = 0.05".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let case = dir.path().join("dam_break_2d.toml");
    std::fs::write(&case, short).expect("write");
    let out = dir.path().join("out");
    run_ok(&["run", s(&case), "--out", s(&out), "--quiet"]);
    let frame = last_frame(&out, "dam_break_2d");
    let text = std::fs::read_to_string(&frame).expect("the frame");
    assert!(text.contains("Name=\"free_surface\""), "no surface flags");
    let f = read_vtp(&frame).expect("the frame reads");
    // The column is 1 m × 2 m at Δx = 0.02 m.
    let fluid = (0..f.kind.len()).filter(|&i| f.is_fluid(i)).count();
    assert_eq!(fluid, 5000);
    // Nothing has left the tank [0, 4] × [0, 3].
    for (i, x) in f.points.iter().enumerate() {
        if f.is_fluid(i) {
            assert!(
                x[0] > 0.0 && x[0] < 4.0 && x[1] > 0.0 && x[1] < 3.0,
                "{x:?}"
            );
        }
    }
}

#[test]
fn render_draws_one_png_per_frame() {
    let dir = tempfile::tempdir().expect("temp dir");
    run_ok(&["run", TINY, "--out", s(dir.path()), "--quiet"]);
    let frames = read_pvd(&dir.path().join("tiny.pvd")).expect("pvd").len();
    let png = dir.path().join("png");
    run_ok(&[
        "render",
        s(dir.path()),
        "--field",
        "pressure",
        "--out",
        s(&png),
    ]);
    let mut files: Vec<_> = std::fs::read_dir(&png)
        .expect("png folder")
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    assert_eq!(files.len(), frames);
    let head = std::fs::read(&files[0]).expect("png");
    assert_eq!(&head[..8], b"\x89PNG\r\n\x1a\n");
    let (code, _, err) = ryushi(&["render", s(dir.path()), "--field", "vorticity"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("velocity"), "{err}");
}

/// Start-up of plane Couette flow between a wall at rest (y = 0) and one sliding at U (y = H):
/// u(y, t) = U y/H − Σₙ (2U/(nπ)) (−1)ⁿ⁺¹ sin(nπy/H) exp(−ν n²π² t/H²) (separation of
/// variables; e.g. Pozrikidis, "Introduction to Theoretical and Computational Fluid Dynamics").
fn couette(y: f64, t: f64, u: f64, h: f64, nu: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut v = u * y / h;
    for n in 1..200 {
        let n = n as f64;
        let sign = if n as u64 % 2 == 1 { 1.0 } else { -1.0 };
        v -= 2.0 * u / (n * pi)
            * sign
            * (n * pi * y / h).sin()
            * (-nu * n * n * pi * pi * t / (h * h)).exp();
    }
    v
}

#[test]
fn a_periodic_couette_start_up_matches_the_analytic_series_and_restarts_bit_for_bit() {
    let case = "examples/couette.toml";
    let dir = tempfile::tempdir().expect("temp dir");
    run_ok(&["run", case, "--out", s(dir.path()), "--quiet"]);
    let series = std::fs::read_to_string(dir.path().join("series.csv")).expect("series");
    let header: Vec<&str> = series.lines().next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect("a column");
    let last: Vec<f64> = series
        .lines()
        .last()
        .expect("a row")
        .split(',')
        .map(|v| v.parse().expect("a number"))
        .collect();
    let (t, u_mid, v_mid) = (last[col("time")], last[col("mid_u")], last[col("mid_v")]);
    // U = 0.1 m/s, H = 0.5 m, ν = 0.01 m²/s, probe at y = H/2 (examples/couette.toml).
    let exact = couette(0.25, t, 0.1, 0.5, 0.01);
    assert!(
        (u_mid - exact).abs() < 0.01 * 0.1,
        "u(H/2, {t}) = {u_mid}, exact {exact}"
    );
    assert!(v_mid.abs() < 0.01 * 0.1, "v(H/2) = {v_mid}");
    // Every fluid particle stayed in the periodic interval [0, 0.5).
    let c = read_checkpoint::<2>(&dir.path().join("checkpoint.bin")).expect("checkpoint");
    let p = &c.state.particles;
    assert!((0..p.len()).all(|i| (0.0..0.5).contains(&p.position[i][0])));
    // Half the run, then a restart to the end: the same final frame, byte for byte.
    let half = tempfile::tempdir().expect("temp dir");
    let half_case = edited_case(
        case,
        half.path(),
        "couette_half.toml",
        "end_time = 5.0 ",
        "end_time = 2.5 ",
    );
    let out = half.path().join("out");
    run_ok(&["run", s(&half_case), "--out", s(&out), "--quiet"]);
    let ckpt = out.join("checkpoint.bin");
    let mid = read_checkpoint::<2>(&ckpt).expect("midpoint");
    assert!(mid.state.steps > 0 && mid.state.steps < c.state.steps);
    run_ok(&[
        "run",
        case,
        "--out",
        s(&out),
        "--restart",
        s(&ckpt),
        "--quiet",
    ]);
    let fa = std::fs::read(last_frame(dir.path(), "couette")).expect("frame");
    let fb = std::fs::read(last_frame(&out, "couette")).expect("frame");
    assert!(fa == fb, "the restarted periodic run differs");
}

/// Ritter's (1892) dam-break front speed 2 √(g H), the fastest a column of height H released
/// on a dry bed gets (the front of the shallow-water solution).
fn ritter_front_speed(g: f64, height: f64) -> f64 {
    2.0 * (g * height).sqrt()
}

#[test]
fn the_dualsphysics_dam_break_example_throws_no_particle_out_of_its_column() {
    // The example (a 1 m × 2 m column at Δx = 0.01 m), cut to its first 0.1 s: without its
    // fluid collisions a particle of the column's top row was shot upwards at 12–13 m/s at
    // t ≈ 0.075 s and left the tank at t = 0.16 s.
    let dir = tempfile::tempdir().expect("temp dir");
    let case = edited_case(
        "examples/dam_break_dualsphysics.toml",
        dir.path(),
        "dam_break_dualsphysics.toml",
        "\nend_time = 0.75 ",
        "\nend_time = 0.1 ",
    );
    let out = dir.path().join("out");
    run_ok(&["run", s(&case), "--out", s(&out), "--quiet"]);
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series.csv");
    let (time, speed) = (
        series_column(&series, "time"),
        series_column(&series, "max_speed"),
    );
    let bound = ritter_front_speed(9.81, 2.0);
    for (t, u) in time.iter().zip(&speed) {
        assert!(
            *u < bound,
            "a fluid particle at {u} m/s at t = {t} s (Ritter's front: {bound:.2} m/s)"
        );
    }
    let last = time.last().copied().unwrap_or(0.0);
    assert!(last >= 0.1 * (1.0 - 1e-12), "the run stopped at t = {last}");
}
