//! Dry rigid-body contact benchmarks at a coarse resolution (issue 7): each against its
//! analytic answer.

use nalgebra::{SVector, Vector3};
use ryushi::rigid::{ContactTable, Plane, RigidSystem, Shape};
use ryushi::validate::rigid::{DryConfig, free_body, restitution, slopes, stack, two_point};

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

/// A disc spinning clockwise dropped on a rough floor: the contacts' angular impulse about the
/// centre is what changes the spin (I ΔΩ = L: no other torque acts), and at the first impact,
/// sliding (friction saturated, J_x = μ J_y), it is the moment of the impulse about the centre,
/// r × J with the contact under the centre (r = −R ŷ: L_z = R J_x, the lever arm short of R
/// by at most one particle spacing). The fluid coupling takes the contacts' share of the last
/// step's angular acceleration out with it (`rigid/coupled.rs`), as it does the linear share.
#[test]
fn contact_angular_impulse_is_the_moment_of_the_contact_impulse() {
    let (radius, dx, mu) = (0.05, 0.01, 0.3);
    let mut disc = free_body(
        &Shape::Ball { radius },
        1000.0,
        dx,
        SVector::from([0.0, radius + 0.01]),
    )
    .unwrap();
    disc.angular_velocity = Vector3::new(0.0, 0.0, -10.0);
    let mut sys = RigidSystem::new(vec![disc], dx, SVector::from([0.0, -9.81]));
    sys.walls.push(Plane {
        point: SVector::zeros(),
        normal: SVector::from([0.0, 1.0]),
        material: 0,
    });
    sys.laws = ContactTable::uniform(0.5, mu);
    let zero = [(SVector::zeros(), Vector3::zeros())];
    let mut hits = 0;
    for _ in 0..2000 {
        let w0 = sys.bodies[0].angular_velocity[2];
        let r = sys.advance(1e-4, &zero).unwrap();
        let (j, l) = (r.impulse[0], r.angular_impulse[0]);
        if j[1] <= 0.0 {
            continue;
        }
        hits += 1;
        let b = &sys.bodies[0];
        let change = b.world_inertia()[(2, 2)] * (b.angular_velocity[2] - w0);
        assert!(
            (change - l[2]).abs() <= 1e-9 * l[2].abs(),
            "I ΔΩ = {change} but the angular impulse is {l:?}"
        );
        assert!(l[0] == 0.0 && l[1] == 0.0, "{l:?}");
        if hits == 1 {
            // The bottom slides backwards (−x): friction pushes +x and slows the spin.
            assert!(
                (j[0] / (mu * j[1]) - 1.0).abs() < 1e-6,
                "not sliding: J = {j:?}"
            );
            let arm = l[2] / j[0];
            assert!(
                arm <= radius * (1.0 + 1e-9) && arm >= radius - dx,
                "lever arm {arm} m (J = {j:?}, L = {l:?}), not within a spacing of R = {radius} m"
            );
        }
    }
    assert!(hits > 1, "the disc touched the floor {hits} times");
}
