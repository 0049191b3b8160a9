//! The lid-driven cavity, fast variants: agreement with Ghia et al. (1982) at coarse resolution,
//! incompressibility of the projected velocity, and bitwise reproducibility across thread counts.

use ryushi::scene::ParticleKind;
use ryushi::validate::cavity::{CavityConfig, build_cavity, run_cavity};

#[test]
fn coarse_re100_cavity_matches_ghia_to_two_percent_of_the_lid_speed() {
    // 24 × 24 fluid particles to t = 8 (the Re = 100 flow is within about 1 % of steady by then).
    // A 2 % RMS tolerance on Ghia's 15 interior points per centreline is what a second-order
    // discretisation with ~24 points across should reach (published SPH at 50² reaches ~1 %).
    let mut cfg = CavityConfig::new(100, 24);
    cfg.max_time = 8.0;
    let r = run_cavity(&cfg, &mut |_| {}).unwrap();
    assert!(r.u_rms <= 0.02, "u RMS {:.4}", r.u_rms);
    assert!(r.v_rms <= 0.02, "v RMS {:.4}", r.v_rms);
    assert!(
        r.u_max <= 0.05 && r.v_max <= 0.05,
        "max {:.4} {:.4}",
        r.u_max,
        r.v_max
    );
}

#[test]
fn projection_removes_most_of_the_divergence_and_solves_the_ppe_to_tolerance() {
    let cfg = CavityConfig::new(100, 20);
    let mut sim = build_cavity(&cfg).unwrap();
    for _ in 0..20 {
        let r = sim.step().unwrap();
        assert!(
            r.ppe_residual <= cfg.krylov.relative_tolerance,
            "residual {:e}",
            r.ppe_residual
        );
    }
    // Away from the lid's corner singularities the corrected field is nearly solenoidal: the
    // RMS of ∇·u over the interior, in units of U/L, is small against the lid's U/Δx = 20.
    let graph = sim.graph().clone();
    let p = &sim.particles;
    let volume: Vec<f64> = p.mass.clone(); // V = m / ρ₀ with ρ₀ = 1
    let input = ryushi::operators::StencilInput::new(&graph, sim.kernel(), &volume).unwrap();
    let corr = ryushi::operators::correction_matrices(&input, 0.3);
    let g = ryushi::operators::gradient_corrected(&input, &corr);
    let div = g.divergence(&graph, &p.velocity);
    let inner: Vec<f64> = (0..p.len())
        .filter(|&i| {
            p.kind[i] == ParticleKind::Fluid
                && p.position[i].iter().all(|&x| (0.2..0.8).contains(&x))
        })
        .map(|i| div[i])
        .collect();
    let rms = (inner.iter().map(|d| d * d).sum::<f64>() / inner.len() as f64).sqrt();
    assert!(rms < 0.2, "interior RMS ∇·u = {rms}");
}

#[test]
fn cavity_steps_are_bitwise_identical_with_one_and_two_threads() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sim = build_cavity(&CavityConfig::new(100, 16)).unwrap();
                for _ in 0..15 {
                    sim.step().unwrap();
                }
                (
                    sim.particles.position,
                    sim.particles.velocity,
                    sim.particles.pressure,
                )
            })
    };
    assert_eq!(run(1), run(2));
}
