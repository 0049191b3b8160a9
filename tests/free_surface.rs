//! Free-surface treatment of the ISPH step: a droplet in free flight falls at exactly g, and
//! the particles next to a surface take the standard Laplacian.

use nalgebra::SVector;
use ryushi::fluid::{FreeSurface, Isph, IsphOptions, PositionUpdate};
use ryushi::kernel::{Kernel, KernelKind};
use ryushi::operators::{StencilInput, laplacian_standard, second_order};
use ryushi::scene::{ParticleKind, Particles, lattice_points};

#[test]
fn a_droplet_with_no_neighbour_falls_freely_at_g() {
    let dx = 0.01;
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).unwrap();
    let mut particles = Particles::<2>::new();
    // A block of water on the left and one droplet far from it.
    for x in lattice_points::<2>(SVector::from([0.005, 0.005]), dx, [6, 6]) {
        particles.push(x, ParticleKind::Fluid, dx * dx, 1000.0);
    }
    let drop = particles.len();
    particles.push(
        SVector::from([0.5, 0.5]),
        ParticleKind::Fluid,
        dx * dx,
        1000.0,
    );
    let g = -9.81;
    let options = IsphOptions {
        gravity: SVector::from([0.0, g]),
        free_surface: Some(FreeSurface::kernel_sum(0.95)),
        position_update: PositionUpdate::Projected,
        shifting: None,
        ..IsphOptions::default()
    };
    let mut sim = Isph::new(particles, kernel, options).unwrap();
    let (x0, mut y) = (
        sim.particles.position[drop][0],
        sim.particles.position[drop][1],
    );
    let mut v = 0.0;
    for _ in 0..20 {
        let r = sim
            .step()
            .expect("a droplet is no error with a free surface");
        // Semi-implicit Euler under gravity alone: v += g Δt, y += v Δt.
        v += g * r.dt;
        y += v * r.dt;
        assert!(sim.free_surface()[drop]);
    }
    let p = sim.particles.position[drop];
    let u = sim.particles.velocity[drop];
    assert!((u[1] - v).abs() <= 1e-12 * v.abs(), "{} vs {v}", u[1]);
    assert_eq!(u[0], 0.0);
    assert!((p[1] - y).abs() <= 1e-12, "{} vs {y}", p[1]);
    assert_eq!(p[0], x0);
    assert_eq!(sim.particles.pressure[drop], 0.0);
}

#[test]
fn the_standard_rows_replace_exactly_the_flagged_particles() {
    let dx = 0.05;
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).unwrap();
    let x: Vec<SVector<f64, 2>> = lattice_points::<2>(SVector::from([0.025, 0.025]), dx, [12, 12])
        .into_iter()
        .collect();
    let search = ryushi::neighbours::NeighbourSearch::new(kernel.support_radius()).unwrap();
    let graph = search.build(&x).unwrap();
    let volume = vec![dx * dx; x.len()];
    let input = StencilInput::new(&graph, &kernel, &volume).unwrap();
    let correction = ryushi::operators::correction_matrices(&input, 0.3);
    let second = second_order(&input, &correction, 1e5);
    let standard = laplacian_standard(&input);
    let rows: Vec<bool> = (0..x.len()).map(|i| i % 3 == 0).collect();
    let mut mixed = second.laplacian.clone();
    mixed.use_standard_rows(&input, &rows);
    for (i, &row) in rows.iter().enumerate() {
        let range = graph.pair_range(i);
        let expect = if row {
            &standard.weights[range.clone()]
        } else {
            &second.laplacian.weights[range.clone()]
        };
        assert_eq!(&mixed.weights[range], expect, "particle {i}");
        assert!(!row || mixed.fallback[i]);
    }
}

/// Marrone et al.'s (2010) scan: a column of particles squeezed against a wall (one wide, at
/// 0.6 Δx apart, air beside it) reaches a full kernel sum, wall particles counting as filled
/// space, and is not a free surface to the kernel-sum criterion; with the scan each of its
/// particles is, while the inside of a block of water is still inside.
#[test]
fn the_scan_finds_a_column_squeezed_against_a_wall() {
    let dx = 0.01;
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).unwrap();
    let flags = |scan: bool| {
        let mut particles = Particles::<2>::new();
        // A block of water 10 × 6 against a wall on its left, on a floor.
        for x in lattice_points::<2>(SVector::from([0.5 * dx, 0.5 * dx]), dx, [10, 6]) {
            particles.push(x, ParticleKind::Fluid, dx * dx, 1000.0);
        }
        let block = particles.len();
        // The squeezed column above it along the wall.
        for k in 0..10 {
            let x = SVector::from([0.5 * dx, 6.5 * dx + 0.6 * dx * k as f64]);
            particles.push(x, ParticleKind::Fluid, dx * dx, 1000.0);
        }
        let column = block..particles.len();
        for x in lattice_points::<2>(SVector::from([-2.5 * dx, -2.5 * dx]), dx, [3, 20]) {
            particles.push(x, ParticleKind::Wall, dx * dx, 1000.0);
        }
        for x in lattice_points::<2>(SVector::from([0.5 * dx, -2.5 * dx]), dx, [12, 3]) {
            particles.push(x, ParticleKind::Wall, dx * dx, 1000.0);
        }
        let mut surface = FreeSurface::kernel_sum(0.95);
        surface.scan = scan;
        let options = IsphOptions {
            gravity: SVector::from([0.0, -9.81]),
            free_surface: Some(surface),
            ..IsphOptions::default()
        };
        let sim = Isph::new(particles, kernel, options).unwrap();
        let inside: Vec<usize> = (0..block)
            .filter(|&i| {
                let x = sim.particles.position[i];
                x[0] < 6.0 * dx && x[1] < 3.0 * dx
            })
            .collect();
        // The column's particles more than a kernel support (3 Δx) above the block's top row.
        let free: Vec<usize> = column
            .filter(|&i| sim.particles.position[i][1] > 8.5 * dx)
            .collect();
        let f = sim.free_surface();
        (
            free.iter().filter(|&&i| f[i]).count(),
            free.len(),
            inside.iter().filter(|&&i| f[i]).count(),
        )
    };
    let (without, free, _) = flags(false);
    // Below its top one, the column's particles have a full kernel sum.
    assert!(without <= 1, "{without} of {free} flagged without the scan");
    let (with, _, inside) = flags(true);
    assert_eq!(with, free, "the scan flags {with} of {free}");
    assert_eq!(
        inside, 0,
        "the scan flags {inside} particles inside the block"
    );
}

/// A fluid particle with no fluid neighbour is a droplet, and a free-surface particle, also where
/// wall particles fill its whole support (a hole one spacing wide in a wall block, its kernel sum
/// a full one, its surface normal zero so the scan does not see it either). As an inside particle
/// it was a one-particle all-Neumann block of the PPE with the walls around it, whose pressure
/// the null-space shift set; with its Dirichlet row it keeps the surface value through a step.
#[test]
fn a_particle_alone_in_a_hole_in_a_wall_is_a_free_surface_particle() {
    let dx = 0.01;
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).unwrap();
    let mut particles = Particles::<2>::new();
    let hole = SVector::from([3.5 * dx, 3.5 * dx]);
    particles.push(hole, ParticleKind::Fluid, dx * dx, 1000.0);
    for x in lattice_points::<2>(SVector::from([0.5 * dx, 0.5 * dx]), dx, [7, 7]) {
        if (x - hole).norm() > 0.1 * dx {
            particles.push(x, ParticleKind::Wall, dx * dx, 1000.0);
        }
    }
    let mut surface = FreeSurface::kernel_sum(0.95);
    surface.scan = true;
    let options = IsphOptions {
        gravity: SVector::from([0.0, -9.81]),
        free_surface: Some(surface),
        max_dt: 1e-3,
        ..IsphOptions::default()
    };
    let mut sim = Isph::new(particles, kernel, options).unwrap();
    assert!(sim.free_surface()[0], "the particle in the hole is inside");
    sim.step().unwrap();
    assert!(sim.free_surface()[0]);
    // The surface value is at most the hydrostatic pressure of half a spacing, ρ g Δx/2.
    let p = sim.particles.pressure[0];
    assert!(
        p.abs() <= 1000.0 * 9.81 * 0.5 * dx * (1.0 + 1e-9),
        "pressure {p} Pa in the hole"
    );
}

/// The top of a collapsing dam-break column (20 particles across, to t = 0.07 s) falls as one
/// with the last-gradient completion of the surface band (`BandCompletion::LastGradient`): in
/// the middle column the top four particles keep their spacing and move at one speed, as the
/// smooth incompressible flow does over 3 Δx. With the hydrostatic completion the second row,
/// whose standard gradient row saw (I − M)(ρ₀ g − ∇p), fell at 0.78 g under a surface row at g:
/// their gap closed to 0.57 Δx and their speeds differed by 14 % (docs/isph.md).
#[test]
fn the_top_of_a_collapsing_column_falls_as_one() {
    use ryushi::fluid::BandCompletion;
    use ryushi::validate::dambreak::{DamBreakConfig, build_dambreak};
    let nx = 20;
    let mut cfg = DamBreakConfig::new(nx);
    cfg.band_completion = BandCompletion::LastGradient;
    // Without the fluid collisions, which would hold any closing rows at 0.8 Δx.
    cfg.fluid_collision = None;
    let mut sim = build_dambreak(&cfg).unwrap();
    let dx = 0.146 / nx as f64;
    // The middle column's particles, by id (column 10 of 20 from the left wall).
    let x_mid = 9.5 * dx;
    let column: Vec<u64> = (0..sim.particles.len())
        .filter(|&i| {
            sim.particles.kind[i] == ParticleKind::Fluid
                && (sim.particles.position[i][0] - x_mid).abs() < 0.1 * dx
        })
        .map(|i| sim.particles.id[i])
        .collect();
    assert_eq!(column.len(), 2 * nx);
    while sim.time < 0.07 {
        sim.step().unwrap();
    }
    let p = &sim.particles;
    let mut top: Vec<usize> = (0..p.len())
        .filter(|&i| column.contains(&p.id[i]))
        .collect();
    top.sort_by(|&a, &b| p.position[b][1].total_cmp(&p.position[a][1]));
    let top = &top[..4];
    for w in top.windows(2) {
        let gap = (p.position[w[0]] - p.position[w[1]]).norm() / dx;
        assert!(gap > 0.95, "gap of {gap} Δx between rows near the top");
    }
    let v: Vec<f64> = top.iter().map(|&i| p.velocity[i][1]).collect();
    let mean = v.iter().sum::<f64>() / 4.0;
    assert!(mean < -0.5, "the top falls at {mean} m/s");
    for vi in &v {
        assert!(
            ((vi - mean) / mean).abs() < 0.02,
            "speeds {v:?} near the top of the column"
        );
    }
}
