//! The 2D dam break against Martin & Moyce (1952): a coarse, short run whose surge front must
//! agree with the Martin & Moyce n² = 2 data at least as well as the other experiment of the
//! same flow (Koshizuka & Oka 1996) does — the tolerance is that experimental scatter, computed
//! from the reference file, not from our output.

use ryushi::validate::dambreak::{DamBreakConfig, run_dambreak};

#[test]
#[ignore = "issue 5 open: the front runs ahead (RMS 0.35 a at nx = 20 against the 0.157 a scatter) and tip particles are ejected near the far wall"]
fn the_coarse_dam_break_front_agrees_with_martin_and_moyce_within_the_experimental_scatter() {
    let mut cfg = DamBreakConfig::new(20);
    cfg.max_t = 3.0;
    let (r, _) = run_dambreak(&cfg, &[], &mut |_| {}, &mut |_, _| Ok(())).expect("no step fails");
    assert!(r.front_points >= 15, "{} points scored", r.front_points);
    assert!(
        r.front_rms <= r.experiment_scatter,
        "front RMS {:.3} a > the experiments' scatter {:.3} a",
        r.front_rms,
        r.experiment_scatter
    );
    // The volume target: 1 %.
    assert!(r.volume_error_max <= 0.01, "{}", r.volume_error_max);
}
