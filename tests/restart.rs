//! The solver state round trip: N steps straight and N/2 steps, a checkpoint written and read
//! back, a new solver from it, N/2 more steps give bitwise the same particles.

use ryushi::case::{build_scene, load_case};
use ryushi::fluid::Isph;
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
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("checkpoint.bin");
    write_checkpoint(
        &path,
        &Checkpoint {
            case_name: case.name.clone(),
            state: first.state(),
            frames: vec![],
            next_output: 0.0,
        },
    )
    .expect("written");
    drop(first);
    let c = read_checkpoint::<2>(&path).expect("read");
    let fresh = build_scene::<2>(&case).expect("scene");
    let mut resumed = Isph::from_state(c.state, fresh.kernel, fresh.options).expect("restored");
    for _ in 0..n / 2 {
        resumed.step().expect("step");
    }
    assert_eq!(resumed.steps, straight.steps);
    assert!(
        bits(&resumed) == bits(&straight),
        "restart changed the result"
    );
}
