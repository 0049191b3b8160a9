//! Rigid bodies in case files (`[[bodies]]`, `[contact]`): the case parses into bodies with
//! the exact mass properties, the scene carves the fluid around them and makes the tank's
//! contact planes, and `ryushi run` steps them with the fluid, writing the `body` point array
//! and `bodies.csv`; a body denser than water sinks. (The bad body cases are in
//! `tests/bad_cases/` and run by `tests/case_files.rs`.)

use ryushi::case::{BodyMotion, ShapeSpec, build_scene, load_case, load_case_text};
use ryushi::io::bodies::body_columns;
use ryushi::io::vtk::{read_pvd, read_vtp};
use ryushi::scene::ParticleKind;
use std::path::Path;

mod common;
use common::ryushi;

const TINY: &str = "tests/cases/tiny_bodies.toml";

#[test]
fn a_case_with_bodies_parses_into_bodies_with_exact_mass_properties_and_contact_laws() {
    let case = load_case(Path::new(TINY)).expect("valid");
    assert_eq!(case.bodies.len(), 2);
    let (stone, float) = (&case.bodies[0], &case.bodies[1]);
    assert_eq!(
        (stone.name.as_str(), float.name.as_str()),
        ("stone", "float")
    );
    assert_eq!(stone.motion, BodyMotion::Free);
    assert_eq!(stone.density, 2000.0);
    assert!(matches!(float.shape, ShapeSpec::Ball { radius, .. } if radius == 0.025));
    // Contact materials: `wall` first, then the bodies' in order of use.
    assert_eq!(case.contact.materials, ["wall", "stone", "wood"]);
    assert_eq!((stone.material, float.material), (1, 2));
    let stone_wall = case.contact.laws.law(0, 1);
    assert_eq!((stone_wall.restitution, stone_wall.friction), (0.2, 0.6));
    let wood_wall = case.contact.laws.law(2, 0);
    assert_eq!((wood_wall.restitution, wood_wall.friction), (0.5, 0.3));

    let scene = build_scene::<2>(&case).expect("the scene builds");
    let b = scene.bodies.as_ref().expect("bodies");
    let sys = &b.system;
    // Mass and inertia from the exact shapes: a 0.04 m square and a disc of radius 0.025 m.
    assert!((sys.bodies[0].mass - 2000.0 * 0.04 * 0.04).abs() < 1e-12);
    let disc = 500.0 * std::f64::consts::PI * 0.025 * 0.025;
    assert!((sys.bodies[1].mass - disc).abs() < 1e-12);
    assert!((sys.bodies[1].inertia[(2, 2)] - 0.5 * disc * 0.025 * 0.025).abs() < 1e-15);
    assert!((sys.bodies[0].position - nalgebra::Vector2::new(0.08, 0.08)).norm() < 1e-12);
    // Added mass ρ_w V; the floor and both sides of the open tank are contact planes.
    assert!((b.added_mass[0] - 1000.0 * 0.04 * 0.04).abs() < 1e-12);
    assert_eq!(sys.walls.len(), 3);
    assert!(
        sys.walls
            .iter()
            .any(|w| w.normal[1] == 1.0 && w.point[1] == 0.0)
    );
    // No fluid inside a body or within 0.75 Δx of a body particle.
    let p = &scene.particles;
    assert!(b.removed_fluid > 16, "{}", b.removed_fluid);
    for body in &sys.bodies {
        for a in 0..body.particles.len() {
            let x = body.particle_position(a);
            for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
                assert!((p.position[i] - x).norm() >= 0.75 * case.spacing - 1e-12);
            }
        }
    }
    let fluid = p.kind.iter().filter(|k| **k == ParticleKind::Fluid).count();
    assert_eq!(fluid + b.removed_fluid, 30 * 15);
    assert_eq!(scene.regions[0].particles, fluid);
}

const HEAD: &str = "[simulation]\ndimension = 2\nspacing = 0.01\nend_time = 0.1\ngravity = [0.0, -9.81]\n\
    [[regions]]\nkind = \"fluid\"\nshape = { type = \"box\", lower = [0.0, 0.0], upper = [0.3, 0.15] }\n\
    [[regions]]\nkind = \"wall\"\nshape = { type = \"box_shell\", lower = [0.0, 0.0], upper = [0.3, 0.3], open = \"top\" }\n";

#[test]
fn l_shapes_clockwise_polygons_fixed_bodies_and_2d_spins_are_read() {
    let text = format!(
        "{HEAD}[[bodies]]\nname = \"ell\"\nshape = {{ type = \"l_shape\", lower = [0.02, 0.02], upper = [0.08, 0.08], thickness = 0.02 }}\ndensity = 800.0\nangular_velocity = 2.0\n\
         [[bodies]]\nname = \"wedge\"\nshape = {{ type = \"polygon\", vertices = [[0.15, 0.02], [0.15, 0.08], [0.21, 0.02]] }}\ndensity = 800.0\nmotion = \"fixed\"\n"
    );
    let case = load_case_text(&text, Path::new("t.toml")).expect("valid");
    let ShapeSpec::Polygon { vertices } = &case.bodies[0].shape else {
        panic!("an l_shape is a polygon");
    };
    assert_eq!(vertices.len(), 6);
    assert_eq!(case.bodies[0].angular_velocity, [0.0, 0.0, 2.0]);
    assert_eq!(case.bodies[1].motion, BodyMotion::Fixed);
    let scene = build_scene::<2>(&case).expect("scene");
    let sys = &scene.bodies.expect("bodies").system;
    // The L of outer size 0.06 and arms 0.02: area 0.002, centroid 0.022 from its corner.
    assert!((sys.bodies[0].mass - 800.0 * 0.002).abs() < 1e-12);
    assert!((sys.bodies[0].position[0] - 0.042).abs() < 1e-12);
    // The clockwise triangle was turned counter-clockwise: positive mass and inertia.
    assert!((sys.bodies[1].mass - 800.0 * 0.5 * 0.06 * 0.06).abs() < 1e-12);
    assert!(sys.bodies[1].inertia[(2, 2)] > 0.0);
    assert!(!sys.bodies[1].is_free());
    // A 3-vector spin is refused in 2D.
    let bad = text.replace(
        "angular_velocity = 2.0",
        "angular_velocity = [0.0, 0.0, 2.0]",
    );
    let e = load_case_text(&bad, Path::new("t.toml"))
        .expect_err("invalid")
        .to_string();
    assert!(e.contains("bodies[0].angular_velocity"), "{e}");
}

#[test]
fn run_with_bodies_writes_the_body_field_and_bodies_csv_and_a_heavy_body_sinks() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().to_str().expect("UTF-8");
    let (code, stdout, err) = ryushi(&["run", TINY, "--out", out, "--quiet"]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let case = load_case(Path::new(TINY)).expect("valid");
    let scene = build_scene::<2>(&case).expect("scene");
    let b = scene.bodies.as_ref().expect("bodies");
    // The last frame: the scene's particles with body −1, then each body's particles.
    let frames = read_pvd(&dir.path().join("tiny_bodies.pvd")).expect("pvd");
    assert_eq!(frames.len(), 3);
    let f = read_vtp(&dir.path().join(&frames.last().expect("frame").1)).expect("vtp");
    let n0 = scene.particles.len();
    assert!(f.body[..n0].iter().all(|&k| k == -1));
    let counts: Vec<usize> = (0..2)
        .map(|k| f.body.iter().filter(|&&v| v == k).count())
        .collect();
    assert!(counts.iter().all(|&c| c > 0), "{counts:?}");
    assert_eq!(f.body.len(), n0 + counts.iter().sum::<usize>());
    // bodies.csv: the header, one row per body per step from step 0.
    let text = std::fs::read_to_string(dir.path().join("bodies.csv")).expect("bodies.csv");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    assert_eq!(header, body_columns(2));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let steps: usize = rows.last().expect("rows")[1].parse().expect("step");
    assert!(steps >= 30, "{steps} steps");
    assert_eq!(rows.len(), 2 * (steps + 1));
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), header.len());
        assert_eq!(r[1].parse::<usize>().expect("step"), k / 2);
        assert_eq!(r[3], b.names[k % 2]);
    }
    let col = |name: &str| header.iter().position(|h| h == name).expect("column");
    let value = |r: &[&str], name: &str| -> f64 { r[col(name)].parse().expect("a number") };
    // The stone (ρ = 2000 kg/m³) sinks, at less than free fall (buoyancy and added mass), with
    // an upward fluid force of about its buoyancy ρ_w g V = 15.7 N/m.
    let (first, last) = (&rows[0], &rows[rows.len() - 2]);
    assert_eq!(last[3], "stone");
    let (y0, y1) = (value(first, "y"), value(last, "y"));
    let t = value(last, "time");
    assert!(y1 < y0 - 1e-3, "the stone did not sink: {y0} → {y1}");
    assert!(value(last, "vy") < 0.0);
    assert!(
        y0 - y1 < 0.5 * 9.81 * t * t,
        "faster than free fall: {y0} → {y1}"
    );
    let fy = value(last, "fy");
    assert!(fy > 5.0 && fy < 40.0, "fluid force {fy} N/m");
    // No checkpoint for a case with bodies, and a restart is refused.
    assert!(!dir.path().join("checkpoint.bin").exists());
    let (code, _, err) = ryushi(&[
        "run",
        TINY,
        "--out",
        out,
        "--restart",
        &format!("{out}/checkpoint.bin"),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("restarting is not supported for cases with bodies"),
        "{err}"
    );
}

#[test]
fn a_3d_case_with_a_sphere_and_a_box_runs_and_writes_quaternions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let case = dir.path().join("drop3d.toml");
    std::fs::write(
        &case,
        r#"
[simulation]
dimension = 3
spacing = 0.02
end_time = 0.01
gravity = [0.0, 0.0, -9.81]
max_dt = 2.0e-3

[solver]
tolerance = 1e-6

[[regions]]
kind = "fluid"
shape = { type = "box", lower = [0.0, 0.0, 0.0], upper = [0.2, 0.2, 0.12] }

[[regions]]
kind = "wall"
shape = { type = "box_shell", lower = [0.0, 0.0, 0.0], upper = [0.2, 0.2, 0.3], open = "top" }

[[bodies]]
name = "ball"
shape = { type = "sphere", center = [0.1, 0.1, 0.08], radius = 0.03 }
density = 2500.0
angular_velocity = [0.0, 0.0, 1.0]

[[bodies]]
name = "cube"
shape = { type = "box", lower = [0.02, 0.02, 0.1], upper = [0.08, 0.08, 0.16] }
density = 600.0
"#,
    )
    .expect("write");
    let out = dir.path().join("out");
    let (code, stdout, err) = ryushi(&[
        "run",
        case.to_str().expect("UTF-8"),
        "--out",
        out.to_str().expect("UTF-8"),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let text = std::fs::read_to_string(out.join("bodies.csv")).expect("bodies.csv");
    let header: Vec<String> = text
        .lines()
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    assert_eq!(header, body_columns(3));
    let last: Vec<f64> = text
        .lines()
        .rev()
        .nth(1)
        .expect("the ball's last row")
        .split(',')
        .enumerate()
        .filter(|(k, _)| *k != 3)
        .map(|(_, v)| v.parse().expect("a number"))
        .collect();
    // (time, step, body, x, y, z, qw, qx, qy, qz, …): the ball sinks and turns about z.
    assert!(last[5] < 0.08, "z = {}", last[5]);
    let q = &last[6..10];
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-9 && q[3] > 0.0, "{q:?}");
}
