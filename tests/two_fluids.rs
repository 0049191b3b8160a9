//! Several fluids of different densities in one ISPH simulation (issue 9): a heavy layer
//! (ρ_h = 2000 kg/m³) under a light one (ρ_l = 1000 kg/m³) in a tank at rest stays at rest with
//! the hydrostatic pressure of both layers — ρ_l g a at the interface and (ρ_l + ρ_h) g a at the
//! floor, the slope of p changing by the density ratio at the interface (which the PPE's pair
//! weights ½(1 + ρ₀,i/ρ₀,j) make: with a plain Laplacian the slope could not change there). And a
//! case file with two fluid materials of different densities builds a scene whose particles
//! carry their own material's mass.

use nalgebra::SVector;
use ryushi::boundary::box_walls;
use ryushi::case::{build_scene, load_case_text};
use ryushi::fluid::{FreeSurface, Isph, IsphOptions, PositionUpdate, WallPressure};
use ryushi::kernel::{Kernel, KernelKind};
use ryushi::scene::{ParticleKind, Particles, lattice_points};
use std::path::Path;

mod common;
use common::ryushi;

const G: f64 = 9.81;
const LIGHT: f64 = 1000.0;
const HEAVY: f64 = 2000.0;
/// Layer depth a and tank width (m).
const A: f64 = 0.1;
const WIDTH: f64 = 0.2;
const DX: f64 = 0.01;

/// The tank: material 0 (light) above y = a, material 1 (heavy) below.
fn two_layers() -> Isph<2> {
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * DX, 2).unwrap();
    let layers = (kernel.support_radius() / DX).ceil() as usize;
    let across = (WIDTH / DX).round() as usize;
    let up = (2.0 * A / DX).round() as usize;
    let mut p = Particles::<2>::new();
    for x in lattice_points::<2>(SVector::from([0.5 * DX, 0.5 * DX]), DX, [across, up]) {
        let heavy = x[1] < A;
        let i = p.push(
            x,
            ParticleKind::Fluid,
            DX * DX,
            if heavy { HEAVY } else { LIGHT },
        );
        p.material[i] = u16::from(heavy);
    }
    let mut normals = vec![SVector::<f64, 2>::zeros(); p.len()];
    for w in box_walls::<2>(
        SVector::zeros(),
        SVector::from([WIDTH, 3.0 * A]),
        DX,
        layers,
    ) {
        if w.face == (1, true) {
            continue;
        }
        p.push(w.position, ParticleKind::Wall, DX * DX, LIGHT);
        normals.push(w.normal);
    }
    let options = IsphOptions {
        density: LIGHT,
        material_density: vec![Some(LIGHT), Some(HEAVY)],
        viscosity: 1e-3,
        gravity: SVector::from([0.0, -G]),
        max_dt: 0.2 * DX / (2.0 * G * 2.0 * A).sqrt(),
        free_surface: Some(FreeSurface::kernel_sum(0.95)),
        position_update: PositionUpdate::Projected,
        wall_pressure: WallPressure::Pairwise,
        ..IsphOptions::default()
    };
    let mut sim = Isph::new(p, kernel, options).unwrap();
    sim.set_wall_normals(normals).unwrap();
    sim
}

/// The Shepard average of the fluid pressure within a kernel support of `x`.
fn pressure_at(sim: &Isph<2>, x: SVector<f64, 2>) -> f64 {
    let p = &sim.particles;
    let k = sim.kernel();
    let (mut sw, mut s) = (0.0, 0.0);
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let d = (p.position[i] - x).norm();
        if d < k.support_radius() {
            let w = k.w(d);
            sw += w;
            s += w * p.pressure[i];
        }
    }
    s / sw
}

#[test]
fn a_heavy_layer_under_a_light_one_stays_at_rest_with_both_hydrostatic_slopes() {
    let mut sim = two_layers();
    assert_eq!(&sim.rest_density()[..2], &[HEAVY, HEAVY]);
    let t_unit = (A / G).sqrt();
    let mut speed = 0.0;
    while sim.time < 10.0 * t_unit {
        speed = sim.step().unwrap().max_speed;
    }
    // At rest: the largest speed under 1 % of the free-fall speed over the depth (measured
    // 0.44 %, at the free surface).
    let scale = (2.0 * G * 2.0 * A).sqrt();
    assert!(speed < 0.01 * scale, "max |u| = {speed} m/s");
    // The pressure in the middle of each layer and at the interface, against the two layers'
    // hydrostatics (free surface at y = 2a, p = 0 there).
    let exact = |y: f64| {
        if y > A {
            LIGHT * G * (2.0 * A - y)
        } else {
            LIGHT * G * A + HEAVY * G * (A - y)
        }
    };
    for y in [1.5 * A, A, 0.5 * A, 0.2 * A] {
        let got = pressure_at(&sim, SVector::from([0.5 * WIDTH, y]));
        let want = exact(y);
        assert!(
            (got / want - 1.0).abs() < 0.03,
            "p({y}) = {got} Pa, hydrostatic {want} Pa"
        );
    }
    // The layers have not mixed: no heavy particle above the interface by more than Δx.
    let p = &sim.particles;
    let top_heavy = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid && p.material[i] == 1)
        .map(|i| p.position[i][1])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(top_heavy < A + DX, "a heavy particle at y = {top_heavy}");
}

/// From rest in the hydrostatic arrangement the first step should not accelerate the fluid:
/// away from the free surface and the walls no particle gains more than g/10 (the most, at the
/// light side of the interface, 0.043 g; with the plain Laplacian in the PPE and the unscaled
/// corrector it was 0.98 g, with the pair weights in the PPE alone 0.22 g).
#[test]
fn the_first_step_from_hydrostatic_rest_does_not_accelerate_the_interface() {
    let mut sim = two_layers();
    let r = sim.step().unwrap();
    let p = &sim.particles;
    let inside = |x: &SVector<f64, 2>| {
        let m = 4.0 * DX;
        x[0] > m && x[0] < WIDTH - m && x[1] > m && x[1] < 2.0 * A - m
    };
    let worst = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid && inside(&p.position[i]))
        .map(|i| p.velocity[i].norm() / r.dt)
        .fold(0.0, f64::max);
    assert!(worst < 0.1 * G, "largest acceleration {worst} m/s²");
}

/// Water over a Bingham mud of 1.8 times its density in a closed box.
const TWO_FLUIDS: &str = r#"
[simulation]
dimension = 2
spacing = 0.1
end_time = 0.2
gravity = [0.0, -9.81]

[materials.water]
density = 1000.0
viscosity = 1.0e-6

[materials.mud]
density = 1800.0
rheology = "bingham"
plastic_viscosity = 1.0
yield_stress = 5.0

[[regions]]
name = "water"
kind = "fluid"
material = "water"
shape = { type = "box", lower = [0.0, 0.5], upper = [1.0, 1.0] }

[[regions]]
name = "mud"
kind = "fluid"
material = "mud"
shape = { type = "box", lower = [0.0, 0.0], upper = [1.0, 0.5] }

[[regions]]
name = "tank"
kind = "wall"
material = "water"
shape = { type = "box_shell", lower = [0.0, 0.0], upper = [1.0, 1.0] }
"#;

#[test]
fn a_case_with_two_fluid_densities_gives_each_particle_its_materials_mass() {
    let c = load_case_text(TWO_FLUIDS, Path::new("two.toml"))
        .expect("two fluid densities are accepted");
    let scene = build_scene::<2>(&c).expect("scene");
    assert_eq!(
        scene.options.material_density,
        vec![Some(1000.0), Some(1800.0)]
    );
    let p = &scene.particles;
    let volume = 0.1 * 0.1;
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let rho = if p.position[i][1] < 0.5 {
            1800.0
        } else {
            1000.0
        };
        assert!(
            (p.mass[i] - rho * volume).abs() < 1e-12 * rho,
            "particle at {:?}: mass {}",
            p.position[i],
            p.mass[i]
        );
    }
}

/// A run of the two-fluid case writes the largest apparent dynamic viscosity ρ₀,i ν_i: at rest,
/// the mud's Bingham law μ_p + τ_y m = 1 + 5 · 1000 Pa·s (Papanastasiou's limit), not the
/// water's density times the mud's kinematic viscosity.
#[test]
fn a_two_fluid_run_writes_the_muds_dynamic_viscosity() {
    let dir = tempfile::tempdir().expect("temp dir");
    let case = dir.path().join("two.toml");
    std::fs::write(&case, TWO_FLUIDS).expect("write");
    let out = dir.path().join("out");
    let (code, stdout, err) = ryushi(&[
        "run",
        case.to_str().expect("UTF-8"),
        "--out",
        out.to_str().expect("UTF-8"),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series.csv");
    let header: Vec<&str> = series.lines().next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "max_viscosity")
        .expect("a max_viscosity column");
    let first: f64 = series
        .lines()
        .nth(1)
        .expect("a row")
        .split(',')
        .nth(col)
        .expect("a value")
        .parse()
        .expect("a number");
    assert!(
        (first / 5001.0 - 1.0).abs() < 1e-9,
        "max_viscosity {first} Pa·s"
    );
}
