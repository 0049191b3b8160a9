//! A body that runs away in a coupled run (a pressure blow-up around it) stops the run at
//! once with an error naming it (issue 7): without the check the CFL step collapses with the
//! body's speed and the run crawls on for many minutes (an L-shape thrown off the floor at
//! 1 km/s stepped at 3·10⁻⁷ s).

mod common;

use common::tank_with_square;
use nalgebra::{SVector, Vector3};

#[test]
fn the_runaway_speed_is_ten_falls_through_the_scene() {
    let sim = tank_with_square();
    // The tank's particles span at least its 0.3 m × 0.25 m inside, at most a few spacings
    // more with its wall layers: L between 0.39 m and 0.45 m.
    let (lo, hi) = (
        10.0 * (2.0 * 9.81 * 0.39f64).sqrt(),
        10.0 * (2.0 * 9.81 * 0.45f64).sqrt(),
    );
    assert!(
        sim.runaway_speed > lo && sim.runaway_speed < hi,
        "{} not in ({lo}, {hi})",
        sim.runaway_speed
    );
}

#[test]
fn a_body_at_a_kilometre_per_second_stops_the_run() {
    let mut sim = tank_with_square();
    sim.step().unwrap();
    sim.bodies.bodies[0].velocity = SVector::from([0.0, 1000.0]);
    let e = sim.step().unwrap_err().to_string();
    assert!(e.contains("body 0 has run away"), "{e}");
    assert!(e.contains("step 2"), "{e}");
}

#[test]
fn a_body_spinning_its_rim_past_the_runaway_speed_stops_the_run() {
    let mut sim = tank_with_square();
    // The square's corner particles are about 0.03 m from its centre: 3·10⁴ rad/s puts its
    // rim near 1 km/s while its centre is at rest.
    sim.bodies.bodies[0].angular_velocity = Vector3::new(0.0, 0.0, 3.0e4);
    let e = sim.step().unwrap_err().to_string();
    assert!(e.contains("body 0 has run away"), "{e}");
    assert!(e.contains("its rim at"), "{e}");
}
