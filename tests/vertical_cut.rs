//! The vertical cut in a purely cohesive TLSPH soil (issue 9): it stands below the critical
//! height of limit analysis (3.64–3.83 c/γ), fails above it, and its failed soil changes
//! phase into a fluid without losing or gaining mass.

use ryushi::scene::ParticleKind;
use ryushi::validate::rheology::vertical_cut::{
    CutConfig, CutFlowConfig, LOWER_BOUND_STABILITY_NUMBER, flow_after_failure, run_cut,
};

fn coarse() -> CutConfig {
    CutConfig {
        per_height: 12,
        ..CutConfig::default()
    }
}

#[test]
fn a_cohesive_cut_stands_at_3_and_fails_at_5_c_over_gamma() {
    let cfg = coarse();
    // Below Pastor's lower bound (3.64) no mechanism exists: the cut must stand.
    const { assert!(3.0 < LOWER_BOUND_STABILITY_NUMBER) };
    let (low, _) = run_cut(&cfg, 3.0).unwrap();
    assert!(!low.failed, "{low:?}");
    // At rest: the crest moved less than a hundredth of H (elastic displacement γH²/E scale).
    assert!(low.crest_displacement < 0.01, "{low:?}");
    // Above the upper bound 3.83 a mechanism exists: the cut must fail.
    let (high, _) = run_cut(&cfg, 5.0).unwrap();
    assert!(high.failed, "{high:?}");
}

#[test]
fn the_failed_soil_changes_phase_and_flows_with_its_mass() {
    let cfg = coarse();
    let (failed, body) = run_cut(&cfg, 5.0).unwrap();
    assert!(failed.failed, "{failed:?}");
    let flow = CutFlowConfig {
        max_time: 2.0,
        ..CutFlowConfig::default()
    };
    let (out, sim) = flow_after_failure(&cfg, &flow, 5.0, &body, &mut |_, _| {}).unwrap();
    assert!(out.converted > 0 && out.frozen > 0, "{out:?}");
    assert_eq!(out.converted + out.frozen, body.len());
    // Every converted particle keeps its mass: the fluid's mass is the failed solid's, to
    // round-off, at every step of the flow.
    assert!(out.mass_error < 1e-12, "{out:?}");
    let p = &sim.particles;
    let fluid: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid)
        .collect();
    assert_eq!(fluid.len(), out.converted);
    // It flows: the front has moved out beyond the face.
    assert!(out.runout > 0.1, "{out:?}");
}
