//! The solver state round trip: N steps straight and N/2 steps, a checkpoint written and read
//! back, a new solver from it, N/2 more steps give bitwise the same particles.

use ryushi::case::{build_scene, load_case};
use ryushi::fluid::{Isph, IsphState};
use ryushi::io::checkpoint::{Checkpoint, read_checkpoint, write_checkpoint};
use std::path::Path;

fn bits(sim: &Isph<2>) -> Vec<u64> {
    let p = &sim.particles;
    let mut b: Vec<u64> = Vec::new();
    for i in 0..p.len() {
        b.extend(p.position[i].iter().map(|x| x.to_bits()));
        b.extend(p.velocity[i].iter().map(|x| x.to_bits()));
        b.push(p.pressure[i].to_bits());
        b.push(p.density[i].to_bits());
    }
    b.push(sim.time.to_bits());
    b
}

/// `state` written to a checkpoint file and read back.
fn through_checkpoint(state: IsphState<2>, case_name: &str) -> IsphState<2> {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("checkpoint.bin");
    write_checkpoint(
        &path,
        &Checkpoint {
            case_name: case_name.into(),
            state,
            frames: vec![],
            next_output: 0.0,
        },
    )
    .expect("written");
    read_checkpoint::<2>(&path).expect("read").state
}

#[test]
fn n_steps_equal_n_over_2_then_a_checkpoint_restart_then_n_over_2_bit_for_bit() {
    let case = load_case(Path::new("tests/cases/tiny_cavity.toml")).expect("valid case");
    let make = || {
        let scene = build_scene::<2>(&case).expect("scene");
        let mut sim = Isph::new(scene.particles, scene.kernel, scene.options).expect("solver");
        sim.set_wall_normals(scene.wall_normal).expect("normals");
        sim
    };
    let n = 8;
    let mut straight = make();
    for _ in 0..n {
        straight.step().expect("step");
    }
    let mut first = make();
    for _ in 0..n / 2 {
        first.step().expect("step");
    }
    let state = through_checkpoint(first.state(), &case.name);
    drop(first);
    let fresh = build_scene::<2>(&case).expect("scene");
    let mut resumed = Isph::from_state(state, fresh.kernel, fresh.options).expect("restored");
    for _ in 0..n / 2 {
        resumed.step().expect("step");
    }
    assert_eq!(resumed.steps, straight.steps);
    assert!(
        bits(&resumed) == bits(&straight),
        "restart changed the result"
    );
}

/// The same with a free surface and the last-gradient completion of the surface band, whose
/// per-particle gradients are part of the state (a dam break, 10 particles across).
#[test]
fn the_last_gradient_band_completion_restarts_bit_for_bit() {
    use ryushi::fluid::BandCompletion;
    use ryushi::validate::dambreak::{DamBreakConfig, build_dambreak};
    let mut cfg = DamBreakConfig::new(10);
    cfg.band_completion = BandCompletion::LastGradient;
    let n = 8;
    let mut straight = build_dambreak(&cfg).expect("dam break");
    for _ in 0..n {
        straight.step().expect("step");
    }
    let mut first = build_dambreak(&cfg).expect("dam break");
    for _ in 0..n / 2 {
        first.step().expect("step");
    }
    let state = through_checkpoint(first.state(), "dam break");
    let (kernel, options) = (*first.kernel(), first.options().clone());
    drop(first);
    let mut resumed = Isph::from_state(state, kernel, options).expect("restored");
    for _ in 0..n / 2 {
        resumed.step().expect("step");
    }
    assert!(
        bits(&resumed) == bits(&straight),
        "restart changed the result"
    );
}
