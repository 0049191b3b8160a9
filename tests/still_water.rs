//! Still water in a tank stays still: the hydrostatic state is an equilibrium of the ISPH
//! step with a free surface (issue 5). The surface band's standard rows act on p − ρ₀ g·x and
//! its PPE rows carry no α term (a truncated support cannot reach the reference density); the
//! wall rows carry the hydrostatic variation along the wall. Before, the surface particles
//! jittered at 0.4–0.8 m/s within 0.5 s.

use ryushi::rigid::ContactTable;
use ryushi::validate::rigid_fluid::tank_with_bodies;

/// Runs a tank `width` wide with water `depth` deep at Δx = 5 mm for `end_time` and returns
/// the largest fluid speed seen and the pressure error at mid-depth of the middle column.
fn still_tank(width: f64, depth: f64, end_time: f64) -> (f64, f64) {
    let dx = 0.005;
    let mut sim = tank_with_bodies(
        width,
        2.0 * depth,
        depth,
        dx,
        vec![],
        &[],
        ContactTable::uniform(0.5, 0.0),
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    while sim.fluid.time < end_time {
        let r = sim.step().unwrap();
        worst = worst.max(r.fluid.max_speed);
    }
    // The particle nearest to (W/2, d/2) against ρ₀ g (d − y).
    // centres are the p = 0 level.
    let p = &sim.fluid.particles;
    let target = nalgebra::Vector2::new(0.5 * width, 0.5 * depth);
    let i = (0..p.len())
        .filter(|&i| p.kind[i] == ryushi::scene::ParticleKind::Fluid)
        .min_by(|&a, &b| {
            (p.position[a] - target)
                .norm()
                .total_cmp(&(p.position[b] - target).norm())
        })
        .unwrap();
    let hydrostatic = 1000.0 * 9.81 * (depth - p.position[i][1]);
    (worst, (p.pressure[i] - hydrostatic).abs() / hydrostatic)
}

#[test]
fn still_water_stays_still() {
    let (worst, pressure_error) = still_tank(0.3, 0.15, 1.5);
    // The spurious velocity of a hydrostatic tank: a small fraction of the gravity-wave speed
    // of the particle scale, sqrt(g Δx) ≈ 0.22 m/s.
    assert!(worst < 1e-3, "largest speed {worst} m/s");
    assert!(
        pressure_error < 1e-3,
        "mid-depth pressure error {pressure_error}"
    );
}
