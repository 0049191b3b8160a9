//! Archimedes: the fluid force on a fixed box half-way into still water is the weight of the
//! water it displaces, ρ₀ g B d (issue 7). The body's particles are moving-wall particles of the
//! ISPH step, the force the symmetric pair force with the PPE's wall pressure. Before the
//! surface particles' Dirichlet value became the hydrostatic pressure of their half-spacing
//! depth, the pressure vanished Δx/2 below the surface and the force was 5.3 % short at
//! Δx = 5 mm (a floating box sank by Δx/2).

use nalgebra::SVector;
use ryushi::rigid::{ContactTable, Motion, RigidBody, Shape};
use ryushi::validate::rigid_fluid::tank_with_bodies;

#[test]
fn fixed_box_feels_the_weight_of_the_displaced_water() {
    let (width, depth, bw, bh, draft) = (0.6, 0.3, 0.2, 0.1, 0.05);
    let dx = 0.01;
    let shape = Shape::Box {
        size: SVector::from([bw, bh]),
    };
    let props = shape.mass_properties(500.0);
    let particles = shape.particles(dx, &props.centre, f64::INFINITY).unwrap();
    let centre = SVector::from([0.5 * width, depth - draft + 0.5 * bh]);
    let b = RigidBody::new(&props, particles, centre, Motion::Fixed);
    let mut sim = tank_with_bodies(
        width,
        2.0 * depth,
        depth,
        dx,
        vec![b],
        &[bw * bh],
        ContactTable::uniform(0.5, 0.0),
    )
    .unwrap();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let force = sim.forces[0].0;
    let archimedes = 1000.0 * 9.81 * bw * draft;
    assert!(
        (force[1] / archimedes - 1.0).abs() < 0.01,
        "vertical fluid force {} N/m, ρ g B d = {archimedes} N/m",
        force[1]
    );
    assert!(
        force[0].abs() < 1e-3 * archimedes,
        "sideways {} N/m",
        force[0]
    );
}
