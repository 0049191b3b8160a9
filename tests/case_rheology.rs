//! Non-Newtonian fluids in case files: the `rheology` keys of a fluid material become the
//! solver's `ViscosityModel` at the material index its particles get, the viscous solve
//! defaults to implicit with such a fluid, and a run of `examples/bingham_channel.toml` writes
//! the apparent viscosity of every particle into its frames and `series.csv`. (The refused
//! cases are in `tests/bad_cases/`, run by `tests/case_files.rs`.)

use ryushi::case::{build_scene, load_case_text};
use ryushi::fluid::rheology::{Regularisation, Rheology, ViscosityModel};
use ryushi::fluid::{ViscousForm, ViscousSolve};
use ryushi::io::vtk::{read_pvd, read_vtp};
use ryushi::scene::ParticleKind;
use std::path::Path;

mod common;
use common::{ryushi, series_column};

const HEAD: &str = "[simulation]\ndimension = 2\nspacing = 0.1\nend_time = 1.0\n";

const TANK: &str = r#"
[[regions]]
name = "tank"
kind = "wall"
shape = { type = "box_shell", lower = [0.0, 0.0], upper = [1.0, 1.0] }
"#;

fn case(materials: &str, regions: &str) -> ryushi::Result<ryushi::case::Case> {
    load_case_text(
        &format!("{HEAD}{materials}{regions}{TANK}"),
        Path::new("t.toml"),
    )
}

const ONE_FLUID: &str = r#"
[[regions]]
name = "mud"
kind = "fluid"
shape = { type = "box", lower = [0.0, 0.0], upper = [1.0, 1.0] }
"#;

#[test]
fn a_bingham_material_parses_into_its_viscosity_model_and_an_implicit_solve() {
    let c = case(
        "[materials.mud]\ndensity = 1500.0\nrheology = \"bingham\"\nplastic_viscosity = 2.0\n\
         yield_stress = 50.0\nregularisation = \"bi_viscous\"\nyield_viscosity = 1.0e4\n\
         max_viscosity = 2.0e4\n",
        ONE_FLUID,
    )
    .expect("valid");
    let model = ViscosityModel {
        rheology: Rheology::Bingham {
            plastic_viscosity: 2.0,
            yield_stress: 50.0,
            regularisation: Regularisation::BiViscous {
                yield_viscosity: 1e4,
            },
        },
        max_viscosity: 2e4,
    };
    assert_eq!(c.fluid_materials.len(), 1);
    assert_eq!(c.fluid_materials[0].0, "mud");
    assert_eq!(c.fluid_materials[0].1.rheology, Some(model));
    assert_eq!(c.fluid.density, 1500.0);
    assert_eq!(c.solver.viscous_solve, ViscousSolve::Implicit);
    assert_eq!(c.solver.viscous_form, ViscousForm::Laplacian);
    let scene = build_scene::<2>(&c).expect("scene");
    assert_eq!(scene.options.rheology, vec![Some(model)]);
    assert_eq!(scene.options.viscous_solve, ViscousSolve::Implicit);
    assert!(scene.particles.material.iter().all(|&m| m == 0));
}

#[test]
fn defaults_papanastasiou_degrees_and_explicit_overrides() {
    // Papanastasiou with the default exponent, no cap; the friction angle in degrees.
    let c = case(
        "[solver]\nviscous_solve = \"explicit\"\nviscous_form = \"full_stress\"\n\
         [materials.soil]\nrheology = \"mohr_coulomb\"\ncohesion = 10.0\nfriction_angle = 30.0\n\
         plastic_viscosity = 0.5\n",
        ONE_FLUID,
    )
    .expect("valid");
    let m = c.fluid_materials[0].1.rheology.expect("a law");
    match m.rheology {
        Rheology::MohrCoulomb {
            cohesion,
            friction_angle,
            plastic_viscosity,
            regularisation,
        } => {
            assert_eq!(cohesion, 10.0);
            assert!((friction_angle - std::f64::consts::FRAC_PI_6).abs() < 1e-15);
            assert_eq!(plastic_viscosity, 0.5);
            assert_eq!(
                regularisation,
                Regularisation::Papanastasiou { exponent: 1000.0 }
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(m.max_viscosity, f64::INFINITY);
    assert_eq!(c.solver.viscous_solve, ViscousSolve::Explicit);
    assert_eq!(c.solver.viscous_form, ViscousForm::FullStress);
    // A Newtonian case keeps the constant-viscosity solver: no laws, explicit.
    let c = case(
        "[materials.water]\ndensity = 1000.0\nviscosity = 1.0e-3\n",
        ONE_FLUID,
    )
    .expect("valid");
    assert_eq!(c.fluid_materials[0].1.rheology, None);
    assert_eq!(c.solver.viscous_solve, ViscousSolve::Explicit);
    let scene = build_scene::<2>(&c).expect("scene");
    assert!(scene.options.rheology.is_empty());
    assert_eq!(scene.options.viscosity, 1e-3);
}

#[test]
fn two_fluid_materials_of_one_density_get_their_own_material_index() {
    let c = case(
        "[materials.water]\ndensity = 1000.0\nviscosity = 1.0e-3\n\
         [materials.mud]\ndensity = 1000.0\nrheology = \"herschel_bulkley\"\nconsistency = 3.0\n\
         index = 0.5\nmax_viscosity = 1.0e3\n",
        r#"
[[regions]]
name = "mud"
kind = "fluid"
material = "mud"
shape = { type = "box", lower = [0.0, 0.0], upper = [1.0, 0.5] }

[[regions]]
name = "water"
kind = "fluid"
material = "water"
shape = { type = "box", lower = [0.0, 0.5], upper = [1.0, 1.0] }
"#,
    )
    .expect("valid");
    let names: Vec<&str> = c.fluid_materials.iter().map(|m| m.0.as_str()).collect();
    assert_eq!(names, ["mud", "water"], "in order of first use");
    let scene = build_scene::<2>(&c).expect("scene");
    let hb = ViscosityModel {
        rheology: Rheology::HerschelBulkley {
            consistency: 3.0,
            index: 0.5,
            yield_stress: 0.0,
            regularisation: Regularisation::Papanastasiou { exponent: 1000.0 },
        },
        max_viscosity: 1e3,
    };
    // Water's Newtonian law as μ = ρ ν.
    assert_eq!(
        scene.options.rheology,
        vec![Some(hb), Some(ViscosityModel::newtonian(1.0))]
    );
    let p = &scene.particles;
    for i in 0..p.len() {
        if p.kind[i] == ParticleKind::Fluid {
            let want = if p.position[i][1] < 0.5 { 0 } else { 1 };
            assert_eq!(p.material[i], want, "particle at {:?}", p.position[i]);
        }
    }
}

#[test]
fn check_names_the_law_and_the_viscous_solve() {
    let (code, out, err) = ryushi(&["check", "examples/bingham_channel.toml"]);
    assert_eq!(code, 0, "{err}");
    // μ_p + τ_y m = 100 + 100 × 1000 Pa·s, capped at 10⁵.
    assert!(
        out.contains("fluid material `mud`: bingham, apparent viscosity at rest 1.000e5 Pa·s"),
        "{out}"
    );
    assert!(out.contains("viscous term: implicit (laplacian)"), "{out}");
    assert!(out.contains("no problems found"), "{out}");
}

#[test]
fn a_short_bingham_channel_run_writes_the_apparent_viscosity() {
    let text = std::fs::read_to_string("examples/bingham_channel.toml").expect("the example");
    assert!(text.contains("end_time = 10.0 "));
    let dir = tempfile::tempdir().expect("temp dir");
    let short = dir.path().join("bingham_channel.toml");
    std::fs::write(&short, text.replace("end_time = 10.0 ", "end_time = 0.5 ")).expect("write");
    let out = dir.path().join("out");
    let (code, stdout, err) = ryushi(&[
        "run",
        short.to_str().expect("UTF-8"),
        "--out",
        out.to_str().expect("UTF-8"),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stdout}\n{err}");
    let plastic = 100.0;
    let cap = 1e5;
    let frames = read_pvd(&out.join("bingham_channel.pvd")).expect("pvd");
    assert!(frames.len() >= 2);
    for (_, name) in &frames {
        let f = read_vtp(&out.join(name)).expect("frame");
        let mu = f.viscosity.as_ref().expect("a viscosity array");
        assert_eq!(mu.len(), f.points.len());
        for i in (0..mu.len()).filter(|&i| f.is_fluid(i)) {
            assert!(
                mu[i] >= plastic && mu[i] <= cap,
                "{name}: μ = {} at {:?}",
                mu[i],
                f.points[i]
            );
        }
    }
    // series.csv: the largest apparent viscosity (Pa·s) and the implicit solve's iterations.
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series.csv");
    let last = |n: &str| *series_column(&series, n).last().expect("a row");
    let mu_max = last("max_viscosity");
    assert!(mu_max > plastic && mu_max <= cap, "max_viscosity {mu_max}");
    assert!(last("viscous_iterations") >= 1.0);
}

/// `solver.predictor_pressure` defaults to true with a pressure-dependent law (the resting
/// material's pressure is then hydrostatic, `tests/basal_friction.rs`) and false otherwise;
/// `solver.free_surface_scan` reaches the free-surface detection.
#[test]
fn a_frictional_material_gets_the_pressure_gradient_predictor() {
    let soil = "[materials.soil]\nrheology = \"mohr_coulomb\"\ncohesion = 0.0\n\
                friction_angle = 30.0\nplastic_viscosity = 0.5\n";
    let c = case(soil, ONE_FLUID).expect("valid");
    assert!(c.solver.predictor_pressure);
    assert!(build_scene::<2>(&c).unwrap().options.predictor_pressure);
    let off = case(
        &format!("[solver]\npredictor_pressure = false\n{soil}"),
        ONE_FLUID,
    )
    .expect("valid");
    assert!(!off.solver.predictor_pressure);
    let mud = case(
        "[materials.mud]\nrheology = \"bingham\"\nplastic_viscosity = 2.0\nyield_stress = 50.0\n",
        ONE_FLUID,
    )
    .expect("valid");
    assert!(!mud.solver.predictor_pressure);
    let scan = case(
        &format!("[solver]\nfree_surface = \"kernel_sum\"\nfree_surface_scan = true\n{soil}"),
        ONE_FLUID,
    )
    .expect("valid");
    let fs = build_scene::<2>(&scan).unwrap().options.free_surface;
    assert!(fs.is_some_and(|f| f.scan));
}

/// `solver.band_completion` reaches the solver, and a bad value names the key and the choices.
#[test]
fn the_band_completion_is_a_solver_key() {
    use ryushi::fluid::BandCompletion;
    let water = "[materials.water]\nviscosity = 1e-6\n";
    let default = case(water, ONE_FLUID).expect("valid");
    assert_eq!(default.solver.band_completion, BandCompletion::Hydrostatic);
    let last = case(
        &format!("[solver]\nband_completion = \"last_gradient\"\n{water}"),
        ONE_FLUID,
    )
    .expect("valid");
    assert_eq!(
        build_scene::<2>(&last).unwrap().options.band_completion,
        BandCompletion::LastGradient
    );
    let bad = case(
        &format!("[solver]\nband_completion = \"linear\"\n{water}"),
        ONE_FLUID,
    )
    .unwrap_err()
    .to_string();
    assert!(
        bad.contains("solver.band_completion") && bad.contains("last_gradient"),
        "{bad}"
    );
}

/// `solver.collision` and `solver.collision_restitution` reach the solver (off by default), and
/// a value out of range names the key and what is allowed.
#[test]
fn the_fluid_collisions_are_solver_keys() {
    use ryushi::fluid::FluidCollision;
    let water = "[materials.water]\nviscosity = 1e-6\n";
    let default = case(water, ONE_FLUID).expect("valid");
    assert_eq!(default.solver.fluid_collision, None);
    let on = case(
        &format!("[solver]\ncollision = 0.7\ncollision_restitution = 0.0\n{water}"),
        ONE_FLUID,
    )
    .expect("valid");
    assert_eq!(
        build_scene::<2>(&on).unwrap().options.fluid_collision,
        Some(FluidCollision {
            distance: 0.7,
            restitution: 0.0
        })
    );
    for (key, value) in [("collision", "1.5"), ("collision_restitution", "-0.1")] {
        let bad = case(
            &format!("[solver]\ncollision = 0.8\n{key} = {value}\n{water}")
                .replace("collision = 0.8\ncollision = 1.5", "collision = 1.5"),
            ONE_FLUID,
        )
        .unwrap_err()
        .to_string();
        assert!(
            bad.contains(&format!("solver.{key}")) && bad.contains("[0, 1"),
            "{bad}"
        );
    }
}
