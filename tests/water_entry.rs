//! A cylinder dropped into a water tank enters the water and is slowed by it (issue 7): the
//! coarse variant of `validate rigid --fluid`'s falling cylinder. Before the body surface got
//! one normal per fluid particle in the pairwise wall pressure, the splash ran over the top of
//! the cylinder and the run blew up within 0.05 s of the entry.

use ryushi::validate::rigid_fluid::falling_body;

#[test]
fn cylinder_enters_the_water_and_is_slowed() {
    // D = 50 mm at 10 particles across, released with its bottom 20 mm above the water
    // (0.15 m deep); it touches the water at t = sqrt(2·0.02/g) = 0.064 s.
    let run = falling_body("cylinder", 10, 0.25, None, &mut |_| {}).unwrap();
    let samples = &run.samples;
    let (t1, _, y1, _) = samples[samples.len() - 1];
    let (t0, _, y0, _) = *samples
        .iter()
        .rev()
        .find(|s| s.0 < t1 - 0.02)
        .expect("samples over the last 0.02 s");
    let speed = (y0 - y1) / (t1 - t0);
    let free_fall = 9.81 * t1;
    // Under water: the centre below the still-water level minus the radius.
    assert!(y1 < 0.15 - 0.025, "centre at {y1} m at t = {t1} s");
    // Sinking, and far slower than in free fall (a cylinder of ρ = 1500 kg/m³ in water has an
    // effective gravity of g (1 − 1/1.5)/(1 + 1/1.5) = 0.2 g, before any drag).
    assert!(speed > 0.0, "rising at {speed} m/s");
    assert!(
        speed < 0.5 * free_fall,
        "sinking at {speed} m/s, free fall would be {free_fall} m/s"
    );
}

/// At D/Δx = 25 the water closing over the top of the falling cylinder (t ≈ 0.144 s) once left a
/// few particles pressed on its top with a full kernel sum (the body's particles filling their
/// support): they lost their free-surface rows, the pocket's pressure rose to 19 MPa in two
/// steps and kicked the body down at 1.7 m/s, faster than free fall from its release. With
/// Marrone et al.'s surface scan in the tank's options the body never outruns free fall
/// (v ≤ g t: the water only resists a body that starts at rest above it). About 80 s on 2 cores.
#[test]
#[ignore = "about 80 s: cargo test --release -- --ignored"]
fn cylinder_closed_over_by_the_water_is_never_faster_than_free_fall() {
    let run = falling_body("cylinder", 25, 0.17, None, &mut |_| {}).unwrap();
    assert!(run.stopped.is_none(), "stopped: {:?}", run.stopped);
    for w in run.samples.windows(2) {
        let ((t0, _, y0, _), (t1, _, y1, _)) = (w[0], w[1]);
        let speed = (y0 - y1) / (t1 - t0);
        assert!(
            speed <= 9.81 * t1,
            "sinking at {speed} m/s at t = {t1} s, faster than free fall ({} m/s)",
            9.81 * t1
        );
    }
}
