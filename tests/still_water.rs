//! Still water in a tank stays still: the hydrostatic state is an equilibrium of the ISPH
//! step with a free surface (issue 5). Known to fail: the surface particles jitter at
//! 0.4–0.8 m/s within 0.6 s in a 0.6 m × 0.3 m tank at Δx = 5 mm (with the standard gradient
//! on the surface layer they were thrown out at 4–20 m/s); the floating-box and falling-body
//! benchmarks of `validate rigid --fluid` wait on it.

use ryushi::rigid::ContactTable;
use ryushi::validate::rigid_fluid::tank_with_bodies;

#[test]
#[ignore = "known failure: the free surface of still water is not at rest (issue 5)"]
fn still_water_stays_still() {
    let dx = 0.005;
    let mut sim = tank_with_bodies(
        0.6,
        0.6,
        0.3,
        dx,
        vec![],
        &[],
        ContactTable::uniform(0.5, 0.0),
    )
    .unwrap();
    sim.fluid.options_mut().max_dt = 1e-3;
    let mut worst: f64 = 0.0;
    while sim.fluid.time < 0.5 {
        let r = sim.step().unwrap();
        worst = worst.max(r.fluid.max_speed);
    }
    // The spurious velocity of a hydrostatic tank should be a small fraction of the
    // gravity-wave speed sqrt(g Δx) ≈ 0.22 m/s.
    assert!(worst < 0.01, "largest speed {worst} m/s");
}
