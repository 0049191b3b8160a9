//! Flow past a cylinder through the open channel (issue 6), coarse and short: at Re = 100 the
//! wake is unstable, so once the brief kick has ended the lift must keep changing sign at the
//! shedding frequency (Williamson 1988: St = 0.164), while the inflow and outflow buffers keep
//! the number of fluid particles bounded, and the drag must stay positive at every step (and
//! above a third of its mean on all but a few). The
//! wake is under tension (p < 0 behind the cylinder and in the vortices): the particles there
//! must neither pair up nor open voids (no tensile instability).

use ryushi::validate::cylinder::{CylinderConfig, dominant_frequency, run_cylinder};

#[test]
fn vortex_shedding_starts_and_the_particle_count_stays_bounded() {
    let mut cfg = CylinderConfig::new(100.0, 5);
    cfg.length = 16.0;
    cfg.width = 8.0;
    cfg.end_time = 40.0;
    cfg.average_from = 12.0;
    let (r, _) = run_cylinder(&cfg, &mut |_, _, _| {}).unwrap();
    let tension = r.negative_pressure;
    assert!(
        tension.min_pressure < -0.2 && tension.negative_fraction > 0.01,
        "no real suction in the wake: {tension:?}"
    );
    // Tensile instability pairs up most of the particles of a region under tension (Swegle et
    // al. 1995); a regular arrangement has a few close pairs from its disorder.
    assert!(
        tension.paired_fraction < 0.01,
        "particles at p < 0 paired up: {tension:?}"
    );
    assert!(
        tension.number_density.0 > 0.9 && tension.number_density.1 < 1.1,
        "voids or clumps where p < 0: {tension:?}"
    );
    // The stream pushes the cylinder downstream at every step once the impulsive start is
    // over. The open boundaries renumber the particles as they create and delete them: a force
    // summed over stale indices read zero or a fraction of the drag on every such step (one in
    // five here, a new inlet column every Δx/U). At D/Δx = 5 the pair drag of a single step
    // is noisy, σ ≈ 0.2–0.5 about its mean of 1.5, so that over the ~950 steps one may dip
    // below 0.5 (0.51 and 0.18 in two runs that differ by round-off only, the second in a
    // noisy spell at t ≈ 39); the renumbering fault would put a fifth of the steps there.
    let drag: Vec<f64> = r
        .history
        .iter()
        .filter(|s| s.0 >= 1.0)
        .map(|s| s.1)
        .collect();
    let weakest = drag.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        weakest > 0.0,
        "the drag coefficient fell to {weakest:.3} in a step"
    );
    let weak = drag.iter().filter(|&&c| c < 0.5).count();
    assert!(
        weak * 100 < drag.len(),
        "{weak} of {} steps with a drag coefficient below 0.5",
        drag.len()
    );
    // The lift averaged over 1 D/U (its step-to-step pressure noise removed), after the kick.
    let lift: Vec<(f64, f64)> = r
        .history
        .iter()
        .filter(|s| s.0 >= 8.0)
        .map(|s| (s.0, s.2))
        .collect();
    let smooth: Vec<f64> = lift
        .iter()
        .map(|&(t, _)| {
            let near: Vec<f64> = lift
                .iter()
                .filter(|s| (s.0 - t).abs() <= 0.5)
                .map(|s| s.1)
                .collect();
            near.iter().sum::<f64>() / near.len() as f64
        })
        .collect();
    let changes = smooth
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count();
    // 32 D/U at St ≈ 0.16 is about 5 periods: 10 sign changes.
    assert!(
        changes >= 6,
        "the smoothed lift changed sign {changes} times"
    );
    let window: Vec<(f64, f64)> = lift.into_iter().filter(|s| s.0 >= 12.0).collect();
    let (f, _) = dominant_frequency(&window);
    assert!(
        (f / 0.164 - 1.0).abs() < 0.15,
        "shedding at St = {f:.4} (Williamson: 0.164; coarse D/Δx = 5 and a channel 8 D wide)"
    );
    assert!(
        r.fluid_max <= r.fluid_start + r.fluid_start / 50
            && r.fluid_min + r.fluid_start / 50 >= r.fluid_start,
        "fluid particles ranged over {}..{} from {}",
        r.fluid_min,
        r.fluid_max,
        r.fluid_start
    );
}
