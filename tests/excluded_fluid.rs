//! Fluid that leaves the tank is removed from a coupled run (issue 7): a splash droplet fallen
//! over a side wall would otherwise fall forever and shrink the CFL time step. The removal must
//! keep the bodies' particles attached to their bodies and the run going.

mod common;

use common::tank_with_square;
use nalgebra::SVector;
use ryushi::rigid::FluidBodies;
use ryushi::scene::{NO_BODY, ParticleKind};

#[test]
fn fluid_outside_the_tank_is_removed_and_bodies_keep_their_particles() {
    let dx = 0.005;
    let mut sim = tank_with_square();
    let count = |sim: &FluidBodies<2>, kind| {
        let p = &sim.fluid.particles;
        (0..p.len()).filter(|&i| p.kind[i] == kind).count()
    };
    let (fluid0, walls0) = (
        count(&sim, ParticleKind::Fluid),
        count(&sim, ParticleKind::Wall),
    );
    let body0 = sim.body_particles(0).count();
    // Two fluid particles of the surface layer put where splash over the right wall would be:
    // beside the tank's outer face, below its top.
    let p = &sim.fluid.particles;
    let mut top: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid)
        .collect();
    top.sort_by(|&a, &b| p.position[b][1].total_cmp(&p.position[a][1]));
    for (k, &i) in top[..2].iter().enumerate() {
        sim.fluid.particles.position[i] = SVector::from([0.4, 0.1 + k as f64 * dx]);
    }
    let r = sim.step().unwrap();
    assert_eq!(r.removed, 2, "the two particles outside the tank");
    assert_eq!(sim.removed, 2);
    assert_eq!(count(&sim, ParticleKind::Fluid), fluid0 - 2);
    assert_eq!(
        count(&sim, ParticleKind::Wall),
        walls0,
        "walls are never removed"
    );
    // The body's particles are still its own, where its shape puts them.
    let ids: Vec<usize> = sim.body_particles(0).collect();
    assert_eq!(ids.len(), body0);
    let p = &sim.fluid.particles;
    for &i in &ids {
        assert_eq!(p.kind[i], ParticleKind::Wall);
        assert_eq!(p.body[i], 0);
    }
    let on_body = (0..p.len()).filter(|&i| p.body[i] != NO_BODY).count();
    assert_eq!(on_body, body0);
    // The run goes on with the smaller particle set and removes nothing more.
    for _ in 0..3 {
        let r = sim.step().unwrap();
        assert_eq!(r.removed, 0);
    }
    let b = &sim.bodies.bodies[0];
    assert!(
        b.velocity.norm() < 0.05,
        "a neutrally buoyant body at rest stays near rest: {:?}",
        b.velocity
    );
}

#[test]
fn an_empty_domain_box_is_refused() {
    let mut sim = tank_with_square();
    let e = sim
        .set_domain(SVector::from([0.0, 0.0]), SVector::from([0.3, 0.0]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("domain box"), "{e}");
}
