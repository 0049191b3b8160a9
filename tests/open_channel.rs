//! Inflow and outflow buffers (issue 6): plane Poiseuille flow through an open channel. With a
//! parabolic inflow u = u_max (1 − η²) between no-slip walls and p = 0 at the outlet, the exact
//! steady solution keeps the profile along the whole channel with a uniform pressure gradient
//! dp/dx = −2 ρ ν u_max / b² (b the half-width; White, Viscous Fluid Flow, Eq. 3-40), and the
//! buffers must keep the number of fluid particles bounded while fluid flows in and out.

use nalgebra::SVector;
use ryushi::boundary::{Inflow, OpenChannel};
use ryushi::fluid::{Isph, IsphOptions};
use ryushi::kernel::{Kernel, KernelKind};
use ryushi::scene::{ParticleKind, Particles, lattice_points};

const H: f64 = 1.0;
const LENGTH: f64 = 3.0;
const PEAK: f64 = 1.0;
const NU: f64 = 0.1;
const RHO: f64 = 1.0;

fn profile(y: f64) -> f64 {
    let eta = 2.0 * y / H - 1.0;
    PEAK * (1.0 - eta * eta)
}

/// A channel [0, LENGTH] × [0, H] at `across` particles across, with both buffers and the
/// walls along them, started from the exact solution's velocity.
fn channel(across: usize) -> Isph<2> {
    let dx = H / across as f64;
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).unwrap();
    let layers = (kernel.support_radius() / dx).ceil() as usize;
    let buffer = layers as f64 * dx;
    let along = ((LENGTH + 2.0 * buffer) / dx).round() as usize;
    let mut p = Particles::<2>::new();
    let mut normals = Vec::new();
    let start = SVector::from([-buffer + 0.5 * dx, 0.5 * dx]);
    for x in lattice_points::<2>(start, dx, [along, across]) {
        let i = p.push(x, ParticleKind::Fluid, dx * dx, RHO);
        p.velocity[i] = SVector::from([profile(x[1]), 0.0]);
        normals.push(SVector::zeros());
    }
    // Walls below and above, running past both buffers by a kernel support.
    let wall_along = along + 2 * layers;
    for (y0, normal) in [
        (-(layers as f64) * dx + 0.5 * dx, 1.0),
        (H + 0.5 * dx, -1.0),
    ] {
        let start = SVector::from([-2.0 * buffer + 0.5 * dx, y0]);
        for x in lattice_points::<2>(start, dx, [wall_along, layers]) {
            p.push(x, ParticleKind::Wall, dx * dx, RHO);
            normals.push(SVector::from([0.0, normal]));
        }
    }
    let options = IsphOptions {
        density: RHO,
        viscosity: NU,
        ..IsphOptions::default()
    };
    let mut sim = Isph::new(p, kernel, options).unwrap();
    sim.set_wall_normals(normals).unwrap();
    sim.set_open_channel(OpenChannel {
        axis: 0,
        inlet: 0.0,
        outlet: LENGTH,
        layers,
        spacing: dx,
        inflow: Inflow::Parabolic {
            peak: PEAK,
            across: 1,
            lower: 0.0,
            upper: H,
        },
    })
    .unwrap();
    sim
}

/// The slope of a least-squares line through the fluid pressures in the middle third of the
/// channel.
fn pressure_slope(sim: &Isph<2>) -> f64 {
    let p = &sim.particles;
    let (mut sx, mut sp, mut sxx, mut sxp, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let x = p.position[i][0];
        if (LENGTH / 3.0..=2.0 * LENGTH / 3.0).contains(&x) {
            let pr = p.pressure[i];
            (sx, sp, sxx, sxp, n) = (sx + x, sp + pr, sxx + x * x, sxp + x * pr, n + 1.0);
        }
    }
    (n * sxp - sx * sp) / (n * sxx - sx * sx)
}

#[test]
fn poiseuille_flow_passes_through_the_open_channel() {
    let across = 20;
    let mut sim = channel(across);
    let start = sim.open_flow_counts().unwrap();
    let (mut lo, mut hi) = (start.fluid, start.fluid);
    // Two flow-through times at the mean speed 2/3 u_max; the pressure gradient is averaged
    // over the second (it fluctuates from step to step: the inlet's Neumann condition divides
    // the velocity noise of the fluid beside it by Δt).
    let through = LENGTH / (2.0 / 3.0 * PEAK);
    let (mut slope_sum, mut slope_n) = (0.0, 0usize);
    while sim.time < 2.0 * through {
        sim.step().unwrap();
        let c = sim.open_flow_counts().unwrap();
        lo = lo.min(c.fluid);
        hi = hi.max(c.fluid);
        if sim.time > through {
            slope_sum += pressure_slope(&sim);
            slope_n += 1;
        }
    }
    let end = sim.open_flow_counts().unwrap();
    // Fluid flowed in and out: 2 × LENGTH of channel at the mean speed, ≈ 2 × 60 × 20.
    assert!(end.created > 2000, "{end:?}");
    assert!(end.deleted > 2000, "{end:?}");
    // Bounded: never more than two lattice columns above or below the start.
    assert!(
        hi <= start.fluid + 2 * across && lo + 2 * across >= start.fluid,
        "fluid particles ranged over {lo}..{hi} from {}",
        start.fluid
    );
    // The velocity profile in the middle third of the channel, binned across it.
    let p = &sim.particles;
    let dx = H / across as f64;
    let (mut sum, mut count) = (vec![0.0; across], vec![0usize; across]);
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let x = p.position[i];
        if x[0] < LENGTH / 3.0 || x[0] > 2.0 * LENGTH / 3.0 {
            continue;
        }
        let k = ((x[1] / dx) as usize).min(across - 1);
        sum[k] += p.velocity[i][0] - profile(x[1]);
        count[k] += 1;
    }
    let worst = sum
        .iter()
        .zip(&count)
        .map(|(s, &c)| (s / c.max(1) as f64).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.02 * PEAK,
        "largest mean velocity error across the channel {worst:.4} (u_max = {PEAK})"
    );
    let slope = slope_sum / slope_n as f64;
    let exact = -2.0 * RHO * NU * PEAK / (0.5 * H).powi(2);
    assert!(
        (slope / exact - 1.0).abs() < 0.05,
        "mean pressure gradient {slope:.4}, exact {exact:.4}"
    );
}
