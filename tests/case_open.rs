//! Case files with `inflow` and `outflow` regions (issue 6): a parabolic-inflow channel runs
//! with particles created at the inlet and deleted past the outlet and a bounded number of fluid
//! particles, `check` describes the open channel, `--restart` is refused (a checkpoint does not
//! hold the buffers) and the example checks cleanly. The malformed ones are in
//! `tests/bad_cases/open_*.toml` (run by `tests/case_files.rs`); here their messages are
//! checked against the keys they must name.

mod common;
use common::{ryushi, series_column};
use ryushi::boundary::Inflow;
use ryushi::case::{RegionKind, build_scene, load_case_text};
use std::path::Path;

/// A plane Poiseuille channel 3 m long and 1 m high at Δx = 0.1 m (10 particles across),
/// ν = 0.1 m²/s, parabolic inflow of peak 1 m/s: three-layer buffers, walls along both, the
/// fluid started at the mean speed. About 8.4 s: ≈ 300 steps, two flow-through times.
const CHANNEL: &str = r#"
[simulation]
name = "open_poiseuille"
dimension = 2
spacing = 0.1
end_time = 8.4
output_interval = 4.2

[materials.fluid]
density = 1.0
viscosity = 0.1

[[regions]]
name = "inlet"
kind = "inflow"
shape = { type = "box", lower = [-0.3, 0.0], upper = [0.0, 1.0] }
velocity = [1.0, 0.0]
profile = "parabolic"

[[regions]]
name = "channel"
kind = "fluid"
shape = { type = "box", lower = [0.0, 0.0], upper = [3.0, 1.0] }
velocity = [0.6667, 0.0]

[[regions]]
name = "outlet"
kind = "outflow"
shape = { type = "box", lower = [3.0, 0.0], upper = [3.3, 1.0] }

[[regions]]
name = "walls"
kind = "wall"
shape = { type = "box_shell", lower = [-0.3, 0.0], upper = [3.3, 1.0] }

[[probes]]
name = "centre"
point = [2.0, 0.5]
quantity = "velocity"
"#;

fn write_case(dir: &Path, text: &str) -> String {
    let path = dir.join("open_poiseuille.toml");
    std::fs::write(&path, text).expect("write the case");
    path.to_str().expect("UTF-8").to_string()
}

#[test]
fn the_case_becomes_an_open_channel_along_x_with_a_parabolic_inflow_over_the_inflow_box() {
    let case = load_case_text(CHANNEL, Path::new("open_poiseuille.toml")).expect("valid");
    let open = case.open.expect("an open channel");
    assert_eq!(case.regions[open.inflow].kind, RegionKind::Inflow);
    assert_eq!(case.regions[open.outflow].kind, RegionKind::Outflow);
    let c = open.channel;
    assert_eq!((c.axis, c.layers), (0, 3));
    assert_eq!((c.inlet, c.outlet, c.spacing), (0.0, 3.0, 0.1));
    assert_eq!(
        c.inflow,
        Inflow::Parabolic {
            peak: 1.0,
            across: 1,
            lower: 0.0,
            upper: 1.0
        }
    );
    let scene = build_scene::<2>(&case).expect("scene");
    assert_eq!(scene.open, Some(c));
    // The buffers are filled with fluid at t = 0 (the solver turns it into buffer particles).
    let counts: Vec<usize> = scene.regions.iter().map(|r| r.particles).collect();
    assert_eq!(counts[..3], [30, 300, 30]);
    // A uniform inflow without `profile`.
    let uniform = CHANNEL.replace("profile = \"parabolic\"\n", "");
    let case = load_case_text(&uniform, Path::new("u.toml")).expect("valid");
    assert_eq!(
        case.open.expect("open").channel.inflow,
        Inflow::Uniform { speed: 1.0 }
    );
}

#[test]
fn a_parabolic_inflow_channel_runs_with_particles_created_and_deleted_and_a_bounded_fluid_count() {
    let dir = tempfile::tempdir().expect("temp dir");
    let case = write_case(dir.path(), CHANNEL);
    let out = dir.path().join("out");
    let (code, stdout, err) = ryushi(&["run", &case, "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series.csv");
    let steps = series_column(&series, "step");
    let (fluid, inlet, outlet) = (
        series_column(&series, "fluid_particles"),
        series_column(&series, "inlet_particles"),
        series_column(&series, "outlet_particles"),
    );
    let (created, deleted) = (
        series_column(&series, "created"),
        series_column(&series, "deleted"),
    );
    let last = steps.len() - 1;
    assert!(steps[last] >= 250.0, "only {} steps", steps[last]);
    // Two flow-through times at the mean speed 2/3 m/s through 10 rows: ≈ 8.4 × 2/3 / 0.1 ×
    // 10 ≈ 560 particles in and out.
    assert!(created[last] > 400.0, "created {}", created[last]);
    assert!(deleted[last] > 400.0, "deleted {}", deleted[last]);
    assert!((created[last] - deleted[last]).abs() <= 20.0);
    // At t = 0: the channel's fluid, full buffers and nothing created yet.
    assert_eq!(
        (fluid[0], inlet[0], outlet[0], created[0]),
        (300.0, 30.0, 30.0, 0.0)
    );
    // Bounded: never more than two lattice columns (20 particles) from the start; the inlet
    // buffer stays full.
    for (k, f) in fluid.iter().enumerate() {
        assert!((f - 300.0).abs() <= 20.0, "step {k}: {f} fluid particles");
        assert_eq!(inlet[k], 30.0, "step {k}: inlet buffer");
    }
    // The flow through the channel is the Poiseuille flow: the centreline speed is the peak.
    let u = series_column(&series, "centre_u");
    assert!(
        (u[last] - 1.0).abs() < 0.1,
        "centreline speed {} (peak 1 m/s)",
        u[last]
    );
    // No checkpoint: it would not hold the buffers.
    assert!(!out.join("checkpoint.bin").exists());
}

#[test]
fn check_describes_the_open_channel_and_run_refuses_to_restart_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let case = write_case(dir.path(), CHANNEL);
    let (code, out, err) = ryushi(&["check", &case]);
    assert_eq!(code, 0, "{err}");
    for (region, kind) in [("inlet", "inflow"), ("outlet", "outflow")] {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("region {region} ")))
            .unwrap_or_else(|| panic!("no region `{region}` in {out}"));
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(words[2..], [kind, "30", "particles"], "{line}");
    }
    for needle in [
        "open channel along +x: inlet plane x = 0 m (inflow `inlet`, parabolic across y over [0, 1] m, peak 1 m/s",
        "outlet plane x = 3 m (outflow `outlet`, p = 0); buffers 3 layers (0.3 m) deep",
        "at t = 0: 300 fluid particles between the planes, 30 inlet and 30 outlet buffer particles",
        "enclosed flow",
        "no problems found",
    ] {
        assert!(out.contains(needle), "no `{needle}` in {out}");
    }
    let out_dir = dir.path().join("out");
    let checkpoint = dir.path().join("checkpoint.bin");
    let (code, _, err) = ryushi(&[
        "run",
        &case,
        "--out",
        out_dir.to_str().unwrap(),
        "--restart",
        checkpoint.to_str().unwrap(),
    ]);
    assert_ne!(code, 0, "restart accepted: {err}");
    assert!(
        err.contains("restarting is not supported for cases with inflow/outflow regions"),
        "{err}"
    );
    assert!(!out_dir.exists(), "the refused restart wrote output");
}

#[test]
fn every_open_boundary_bad_case_names_its_key() {
    // The bad cases of this feature and the key each must name (the whole `# expect:` line is
    // checked by tests/case_files.rs; here the key is checked to be the problem's key).
    let expected = [
        ("open_3d_parabolic_without_across", "regions[0].across"),
        ("open_across_flow_axis", "regions[0].across"),
        ("open_across_with_uniform", "regions[0].across"),
        ("open_fluid_beyond_buffers", "regions[4].shape"),
        ("open_inflow_negative", "regions[0].velocity"),
        ("open_inflow_not_box", "regions[0].shape.type"),
        ("open_inflow_off_lattice", "regions[0].shape.lower"),
        ("open_inflow_too_shallow", "regions[0].shape"),
        ("open_inflow_two_axes", "regions[0].velocity"),
        ("open_inflow_without_outflow", "regions[0].kind"),
        ("open_inflow_without_velocity", "regions[0].velocity"),
        ("open_outflow_cross_section", "regions[2].shape"),
        ("open_outflow_depth_mismatch", "regions[2].shape"),
        ("open_outflow_upstream", "regions[2].shape.lower"),
        ("open_outflow_with_velocity", "regions[2].velocity"),
        ("open_outflow_without_inflow", "regions[1].kind"),
        ("open_periodic_flow_axis", "domain.periodic"),
        ("open_profile_on_fluid", "regions[1].profile"),
        ("open_two_inflows", "regions[4].kind"),
        ("open_unknown_profile", "regions[0].profile"),
        ("open_with_bodies", "regions[0].kind"),
    ];
    let mut files: Vec<String> = std::fs::read_dir("tests/bad_cases")
        .expect("tests/bad_cases")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("open_"))
        .filter_map(|n| n.strip_suffix(".toml").map(str::to_string))
        .collect();
    files.sort();
    let listed: Vec<&str> = expected.iter().map(|e| e.0).collect();
    assert_eq!(files, listed, "every open_*.toml bad case is listed here");
    for (name, key) in expected {
        let path = format!("tests/bad_cases/{name}.toml");
        let (code, _, err) = ryushi(&["check", &path]);
        assert_eq!(code, 2, "{path}: exit {code}: {err}");
        let problem = err
            .lines()
            .map(str::trim)
            .find(|l| l.starts_with(&format!("{key}: ")))
            .unwrap_or_else(|| panic!("{path}: no problem keyed `{key}`: {err}"));
        let expect = std::fs::read_to_string(&path).expect("readable");
        let expect = expect
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .expect("# expect: line");
        assert!(
            problem.starts_with(expect),
            "{path}: `{problem}` is not `{expect}…`"
        );
        assert!(err.contains(&path), "{path}: the file is not named: {err}");
    }
}

#[test]
fn the_open_channel_cylinder_example_checks_cleanly() {
    let (code, out, err) = ryushi(&["check", "examples/open_channel_cylinder.toml"]);
    assert_eq!(code, 0, "{err}");
    for needle in [
        "open channel along +x: inlet plane x = 0 m (inflow `inlet`, parabolic across y over [0, 0.41] m, peak 0.3 m/s",
        "outlet plane x = 2.2 m",
        "enclosed flow",
        "no problems found",
    ] {
        assert!(out.contains(needle), "no `{needle}` in {out}");
    }
}
