//! A deformable solid under water, the two-way coupling of TLSPH and ISPH
//! (`ryushi::solid::FluidSolids`): an elastic layer 0.1 m thick on the floor of a tank 0.2 m
//! wide, on symmetry planes at the floor and both side walls (an oedometer: no lateral strain),
//! carries 0.2 m of water. At rest the middle half of the layer carries the weight of the
//! water above it, ρ_w g H_w W/2 per metre of depth, and the water's load compresses it by the
//! closed form of linear elasticity, u(y) = ρ_w g H_w y / M at height y (M = E(1 − ν)/((1 + ν)(1 − 2ν))
//! the constrained modulus; the layer's own weight is taken out by the same layer run dry).
//! Without the coupling iterations this staggered scheme diverged within 10 steps: the water
//! column is ten times heavier than the layer's top particles (the added-mass effect).

use nalgebra::{SVector, Vector2};
use ryushi::boundary::box_walls;
use ryushi::kernel::{Kernel, KernelKind};
use ryushi::scene::{ParticleKind, Particles, lattice_points};
use ryushi::solid::{
    Elastic, FluidSolids, Platen, PlatenContact, Solid, SolidGradient, SolidMaterial, SolidOptions,
};
use ryushi::validate::rigid_fluid::tank_options;

const G: f64 = 9.81;
const RHO_W: f64 = 1000.0;
const RHO_S: f64 = 2000.0;
const DX: f64 = 0.01;
/// Tank width (m).
const W: f64 = 0.2;
/// Height of the layer (m).
const HS: f64 = 0.1;
/// Water depth above the layer (m).
const HW: f64 = 0.2;
const POISSON: f64 = 0.3;

/// The constrained modulus M for E.
fn constrained(young: f64) -> f64 {
    young * (1.0 - POISSON) / ((1.0 + POISSON) * (1.0 - 2.0 * POISSON))
}

/// The oedometer: the layer on symmetry planes (mirror particles) at the floor and both side
/// walls: no normal displacement and no shear stress there.
fn layer(young: f64) -> Solid<2> {
    let nx = (W / DX).round() as usize;
    let ns = (HS / DX).round() as usize;
    let x: Vec<SVector<f64, 2>> =
        lattice_points::<2>(SVector::from([0.5 * DX, 0.5 * DX]), DX, [nx, ns]);
    let material = SolidMaterial::NeoHookean(Elastic {
        density: RHO_S,
        young,
        poisson: POISSON,
    });
    let options = SolidOptions {
        gravity: Vector2::new(0.0, -G),
        // Kelvin–Voigt damping: the layer rings at c_p/(4 H_s) ≈ 25 Hz when the water load
        // comes on at t = 0; damped, it settles within ≈ 0.3 s.
        viscosity: 0.2,
        gradient: SolidGradient::Corrected,
        ..SolidOptions::default()
    };
    let mut solid = Solid::new(x, DX, material, options).unwrap();
    for (normal, point) in [
        (Vector2::new(0.0, 1.0), Vector2::zeros()),
        (Vector2::new(1.0, 0.0), Vector2::zeros()),
        (Vector2::new(-1.0, 0.0), Vector2::new(W, 0.0)),
    ] {
        solid
            .add_platen(Platen {
                normal,
                point,
                velocity: Vector2::zeros(),
                start: 0.0,
                ramp: 0.0,
                offset: 0.5 * DX,
                contact: PlatenContact::Symmetric,
            })
            .unwrap();
    }
    solid
}

/// The tank with the water above the layer, coupled with it.
fn tank(solid: Solid<2>) -> FluidSolids<2> {
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * DX, 2).unwrap();
    let layers = (kernel.support_radius() / DX).ceil() as usize;
    let nx = (W / DX).round() as usize;
    let nw = (HW / DX).round() as usize;
    let mut particles = Particles::<2>::new();
    for x in lattice_points::<2>(SVector::from([0.5 * DX, HS + 0.5 * DX]), DX, [nx, nw]) {
        particles.push(x, ParticleKind::Fluid, DX * DX, RHO_W);
    }
    let mut normals = vec![SVector::<f64, 2>::zeros(); particles.len()];
    for w in box_walls::<2>(
        SVector::zeros(),
        SVector::from([W, 2.0 * (HS + HW)]),
        DX,
        layers,
    ) {
        if w.face == (1, true) {
            continue;
        }
        particles.push(w.position, ParticleKind::Wall, DX * DX, RHO_W);
        normals.push(w.normal);
    }
    let options = tank_options(DX, HS + HW);
    FluidSolids::new(particles, normals, kernel, options, vec![solid], 0).unwrap()
}

/// Mean downward displacement of the layer's particles whose reference height is `y`.
fn settlement_at(solid: &Solid<2>, y: f64) -> f64 {
    let u = solid.displacement();
    let row: Vec<f64> = (0..solid.len())
        .filter(|&i| (solid.reference().position[i].y - y).abs() < 1e-9)
        .map(|i| -u[i].y)
        .collect();
    row.iter().sum::<f64>() / row.len() as f64
}

#[test]
fn an_elastic_layer_under_water_carries_the_water_and_settles_as_an_oedometer() {
    let young = 1.5e6;
    let m = constrained(young);
    // A row in the middle of the layer, below the reach of the fluid's kernel (3Δx): the
    // water's load has entered the solid in full above it.
    let y = 0.5 * HS - 0.5 * DX;
    let (t0, t1) = (0.1, 0.15);
    // The same layer dry: its own weight alone.
    let mut dry = layer(young);
    let (mut dry_settle, mut n_dry) = (0.0, 0);
    while dry.time() < t1 {
        dry.step().unwrap();
        if dry.time() > t0 {
            dry_settle += settlement_at(&dry, y);
            n_dry += 1;
        }
    }
    let dry_settle = dry_settle / n_dry as f64;
    // Under water.
    let mut sim = tank(layer(young));
    let middle: Vec<usize> = sim
        .solid_particles(0)
        .filter(|&i| {
            let x = sim.fluid.particles.position[i].x;
            x > 0.25 * W && x < 0.75 * W
        })
        .collect();
    let (mut force, mut settle, mut samples, mut iterations) = (0.0, 0.0, 0, 0);
    while sim.fluid.time < t1 {
        let r = sim.step().unwrap();
        iterations = iterations.max(sim.iterations);
        assert!(
            r.max_speed < 0.05,
            "t = {}: water at {} m/s",
            r.time,
            r.max_speed
        );
        if sim.fluid.time > t0 {
            let f = sim.fluid.body_particle_forces();
            force += middle.iter().map(|&i| f[i].y).sum::<f64>();
            settle += settlement_at(&sim.solids[0], y);
            samples += 1;
        }
    }
    let force = force / samples as f64;
    let settle = settle / samples as f64;
    // The middle half of the layer carries the weight of the water above it (per metre of
    // depth); near the side walls the walls' particles beside the layer take a share.
    let weight = RHO_W * G * HW * 0.5 * W;
    assert!(
        (force + weight).abs() < 0.02 * weight,
        "fluid force on the middle half {force:.2} N/m against −{weight:.2}"
    );
    // The water's share of the settlement there: p_w y/M (linear elasticity: the wet and dry
    // layers differ by the water's load alone; the floor is the symmetry plane y = 0).
    let expected = RHO_W * G * HW * y / m;
    let measured = settle - dry_settle;
    assert!(
        (measured - expected).abs() < 0.05 * expected,
        "settlement by the water {measured:.4e} m against {expected:.4e} m ({iterations} iterations)"
    );
}
