//! The wall guard (`IsphOptions::wall_guard`, on in free-surface case files): a block of water
//! thrown at a wall at 4 m/s splashes along it without a particle crossing it — fluid cannot
//! enter a wall. Without the guard the impact carries particles into the wall's rows.

use ryushi::case::{build_scene, load_case_text};
use ryushi::fluid::Isph;
use ryushi::scene::ParticleKind;
use std::path::Path;

const THROWN: &str = r#"
[simulation]
name = "thrown_block"
dimension = 2
spacing = 0.01
smoothing_ratio = 1.5
end_time = 0.1
gravity = [0.0, -9.81]
cfl = 0.2

[solver]
free_surface = "kernel_sum"

[materials.water]
density = 1000.0
viscosity = 1.0e-6

[[regions]]
name = "block"
kind = "fluid"
shape = { type = "box", lower = [0.05, 0.1], upper = [0.15, 0.2] }
velocity = [-4.0, 0.0]

[[regions]]
name = "wall"
kind = "wall"
shape = { type = "box", lower = [-0.05, 0.0], upper = [0.0, 0.4] }
"#;

/// The deepest a fluid particle got into the wall's box past its face x = 0 (m; 0 when none
/// did) over a run of 0.1 s (the block hits the wall within 12 ms and spreads along it), and
/// how often the guard acted.
fn deepest_crossing(guard: Option<f64>) -> (f64, usize, bool) {
    let case = load_case_text(THROWN, Path::new("thrown.toml")).expect("the case is valid");
    let scene = build_scene::<2>(&case).expect("the scene builds");
    let mut options = scene.options.clone();
    assert_eq!(
        options.wall_guard,
        Some(ryushi::fluid::FREE_SURFACE_WALL_GUARD),
        "a free-surface case has the guard on"
    );
    options.wall_guard = guard;
    let mut sim = Isph::new(scene.particles.clone(), scene.kernel, options).expect("solver");
    sim.set_wall_normals(scene.wall_normal.clone())
        .expect("normals");
    let mut deepest: f64 = 0.0;
    let mut guarded = 0;
    while sim.time < 0.1 {
        let Ok(r) = sim.step() else {
            return (deepest, guarded, false);
        };
        guarded += r.wall_guarded;
        let p = &sim.particles;
        // Inside the wall's box (a particle may also splash round its ends).
        for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
            let x = p.position[i];
            if x[0] > -0.05 && x[1] > 0.0 && x[1] < 0.4 {
                deepest = deepest.max(-x[0]);
            }
        }
    }
    (deepest, guarded, true)
}

#[test]
fn water_thrown_at_a_wall_does_not_cross_it() {
    let (deepest, guarded, ran) = deepest_crossing(Some(ryushi::fluid::FREE_SURFACE_WALL_GUARD));
    assert!(ran, "the run with the guard stopped");
    // A fluid particle's centre stays the guard distance (0.6 Δx) from every wall particle, so
    // it never reaches the first wall row at x = −Δx/2 (between two of its particles it can
    // come to √(0.6² − 0.5²) Δx = 0.33 Δx of the row).
    assert!(
        deepest < 0.005,
        "a fluid particle got {deepest} m into the wall, to the first row"
    );
    assert!(guarded > 0, "the guard never acted: the test hits nothing");
    // Without it the impact carries particles into the wall's rows (where they are pushed on
    // deeper, and this run blows up).
    let (off, _, ran_off) = deepest_crossing(None);
    assert!(
        off > 0.005 || !ran_off,
        "without the guard no particle entered the wall ({off} m): the test shows nothing"
    );
}
