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
