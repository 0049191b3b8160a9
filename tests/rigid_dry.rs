//! Dry rigid-body contact benchmarks at a coarse resolution (issue 7): each against its
//! analytic answer.

use ryushi::validate::rigid::{DryConfig, restitution, slopes, stack, two_point};

fn coarse() -> DryConfig {
    DryConfig {
        resolution: 10,
        dt: 2e-4,
        stack_time: 0.5,
        slope_time: 0.5,
    }
}

#[test]
fn disc_rebounds_at_e_and_bounce_heights_fall_by_e_squared() {
    let r = restitution(&coarse()).unwrap();
    eprintln!("{r:?}");
    assert!((r.measured / r.expected - 1.0).abs() < 0.01, "{r:?}");
    for (name, v) in &r.details {
        assert!((v / 0.25 - 1.0).abs() < 0.05, "{name}: {v}");
    }
}

#[test]
fn flat_bar_bounces_with_its_energy_and_without_spin() {
    let (e, w) = two_point(&coarse()).unwrap();
    eprintln!("{e:?} {w:?}");
    assert!((e.measured - 1.0).abs() < 0.005, "{e:?}");
    assert!(w.measured.abs() < 1e-6, "{w:?}");
}

#[test]
fn block_sticks_below_the_friction_angle_and_slides_with_coulomb_acceleration_above() {
    let (stick, slide) = slopes(&coarse()).unwrap();
    eprintln!("{stick:?} {slide:?}");
    assert!(stick.measured.abs() < 1e-6, "{stick:?}");
    assert!(
        (slide.measured / slide.expected - 1.0).abs() < 0.02,
        "{slide:?}"
    );
}

#[test]
fn stack_of_five_boxes_stays_at_rest() {
    let r = stack(&coarse()).unwrap();
    eprintln!("{r:?}");
    assert!(r.measured < 0.01, "{r:?}");
}
