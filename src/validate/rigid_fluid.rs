//! The fluid benchmarks of `ryushi validate rigid` (issue 7): a floating box at its equilibrium
//! draft, and bodies falling into a water tank (cylinder, square, L-shape), with the
//! resolution study of their trajectories. 2D, per metre of depth.

use super::rigid::RigidResult;
use crate::boundary::box_walls;
use crate::fluid::{FreeSurface, IsphOptions, PositionUpdate, Shifting, WallPressure};
use crate::kernel::{Kernel, KernelKind};
use crate::linalg::KrylovOptions;
use crate::operators::{GradientModel, LaplacianModel};
use crate::rigid::{
    ContactTable, FluidBodies, Motion, Plane, RigidBody, RigidSystem, Shape, l_shape,
};
use crate::scene::{NO_BODY, ParticleKind, Particles, lattice_points};
use crate::{Error, Result};
use nalgebra::{SVector, Vector2};
use serde::Serialize;

const RHO_WATER: f64 = 1000.0;
const G: f64 = 9.81;

/// The tank's [`FreeSurface::keep_inside`]: a fluid particle inside the water in the last step
/// becomes a surface particle only when its kernel sum falls below 0.75 (0.95 for one on the
/// surface to become inside) or Marrone et al.'s (2010) scan finds the region beyond it empty.
/// 0.75 is their threshold on the analogous measure (the smallest eigenvalue of the
/// renormalisation matrix, ≈ 1 inside the fluid like the kernel sum) below which a particle may
/// be on the surface; a particle one spacing under a flat surface has ≈ 0.8. With one
/// threshold, 0.95, the slightly sparse water round a body deep under the surface blinked to
/// free surface (p = 0): 147 particles round an L at rest by the floor at D/Δx = 35 besides the
/// 210 of the surface layer. Their zero pressure, 0.12 m under the surface, was missing from
/// the body's force and from its added mass (0.2 kg/m, against 4.2 kg/m once they filled in),
/// and as they filled in the pressure rang: ±1.6 kN/m on a body of weight 23.5 N/m, which
/// launched it off the floor at 0.07 m/s. One threshold of 0.75 cured that but closed the
/// surface under the flat arm of the L entering the water at D/Δx = 50 a few spacings early (the
/// scan counts the body as filled space): its spray reached 0.45 m and it sank 9 mm deeper by
/// t = 0.2 s than at D/Δx = 20–35.
pub const SURFACE_KEEP_INSIDE: f64 = 0.75;

/// The ISPH settings of a water tank at spacing `dx` with water `depth` deep (2D): the
/// 2nd-order Laplacian and corrected gradient, a free surface by kernel sum with Marrone et
/// al.'s (2010) scan ([`FreeSurface::scan`]: without it a few particles of the jet closing over
/// a falling cylinder, pressed against its top, reached a full kernel sum with the body's
/// particles and lost their Dirichlet rows; the pocket's pressure, 1.4 then 19 MPa in two
/// steps, kicked the body down at D/Δx = 25), shifting, the
/// projected position update and pairwise wall pressure, and the time step capped at the CFL
/// limit of the shallow-water wave speed sqrt(g d) (the flow starts at rest, where the gravity
/// limit alone — 6.9 ms at Δx = 5 mm — breaks the surface up).
///
/// The kernel-sum threshold is 0.95, and [`SURFACE_KEEP_INSIDE`] for a particle that was
/// inside; the scan marks the surface particles with a larger sum.
pub fn tank_options(dx: f64, depth: f64) -> IsphOptions<2> {
    IsphOptions {
        density: RHO_WATER,
        viscosity: 1e-6,
        gravity: SVector::from([0.0, -G]),
        alpha: 0.01,
        gradient: GradientModel::Corrected,
        laplacian: LaplacianModel::SecondOrder,
        krylov: KrylovOptions {
            relative_tolerance: 1e-6,
            max_iterations: 5000,
            ..KrylovOptions::default()
        },
        shifting: Some(Shifting::default()),
        cfl: 0.2,
        free_surface: Some(FreeSurface {
            scan: true,
            keep_inside: Some(SURFACE_KEEP_INSIDE),
            ..FreeSurface::kernel_sum(0.95)
        }),
        position_update: PositionUpdate::Projected,
        wall_pressure: WallPressure::Pairwise,
        max_dt: 0.2 * dx / (G * depth).sqrt(),
        ..IsphOptions::default()
    }
}

/// A water tank [0, W] × [0, H] (open top) filled to `depth`, with `bodies` carved out of the
/// water (fluid particles inside a body or within 0.75 Δx of a body particle are removed),
/// coupled as [`FluidBodies`] with the added-mass estimates ρ_w `volumes`; the floor and side
/// walls are also contact planes. Fluid particles that leave the tank's outer box (splash over
/// a side wall) are removed ([`FluidBodies::set_domain`]).
pub fn tank_with_bodies(
    width: f64,
    height: f64,
    depth: f64,
    dx: f64,
    bodies: Vec<RigidBody<2>>,
    volumes: &[f64],
    laws: ContactTable,
) -> Result<FluidBodies<2>> {
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2)?;
    let layers = (kernel.support_radius() / dx).ceil() as usize;
    let nx = (width / dx).round() as usize;
    let ny = (depth / dx).round() as usize;
    let body_points: Vec<SVector<f64, 2>> = bodies
        .iter()
        .flat_map(|b| (0..b.particles.len()).map(move |a| b.particle_position(a)))
        .collect();
    let mut particles = Particles::<2>::new();
    for x in lattice_points::<2>(SVector::from([0.5 * dx, 0.5 * dx]), dx, [nx, ny]) {
        let near = body_points.iter().any(|y| (x - y).norm() < 0.75 * dx);
        if !near {
            particles.push(x, ParticleKind::Fluid, dx * dx, RHO_WATER);
        }
    }
    let mut normals = vec![SVector::<f64, 2>::zeros(); particles.len()];
    for w in box_walls::<2>(SVector::zeros(), SVector::from([width, height]), dx, layers) {
        if w.face == (1, true) {
            continue;
        }
        particles.push(w.position, ParticleKind::Wall, dx * dx, RHO_WATER);
        normals.push(w.normal);
    }
    let options = tank_options(dx, depth);
    // The added-mass estimate: the water mass of the whole body's volume (a circle's added
    // mass is exactly ρ_w V; other bluff bodies' are of that order).
    let added: Vec<f64> = volumes.iter().map(|v| v * RHO_WATER).collect();
    let mut sys = RigidSystem::new(bodies, dx, SVector::from([0.0, -G]));
    sys.laws = laws;
    sys.walls = vec![
        Plane {
            point: SVector::zeros(),
            normal: SVector::from([0.0, 1.0]),
            material: 0,
        },
        Plane {
            point: SVector::zeros(),
            normal: SVector::from([1.0, 0.0]),
            material: 0,
        },
        Plane {
            point: SVector::from([width, 0.0]),
            normal: SVector::from([-1.0, 0.0]),
            material: 0,
        },
    ];
    let mut sim = FluidBodies::new(particles, normals, kernel, options, sys, added)?;
    // Splash that falls over a side wall has left the tank for good: the domain is the tank's
    // outer box (open above).
    let margin = layers as f64 * dx;
    sim.set_domain(
        SVector::from([-margin, -margin]),
        SVector::from([width + margin, f64::INFINITY]),
    )?;
    Ok(sim)
}

/// The falling bodies' tank, 0.3 m × 0.25 m with 0.15 m of water (see [`falling_body`]), at
/// spacing `dx` with the one body `b` (of volume `volume`, for its added-mass estimate) and
/// the falling bodies' contact law (e = 0.5, μ = 0.3).
pub fn falling_tank(b: RigidBody<2>, volume: f64, dx: f64) -> Result<FluidBodies<2>> {
    tank_with_bodies(
        FALLING_TANK.0,
        FALLING_TANK.1,
        FALLING_TANK.2,
        dx,
        vec![b],
        &[volume],
        ContactTable::uniform(0.5, 0.3),
    )
}

/// Width, height and water depth (m) of the falling bodies' tank.
const FALLING_TANK: (f64, f64, f64) = (0.3, 0.25, 0.15);

/// A free body of `shape` (shape frame) and density `density` with its centre of mass at
/// `centre`, resolved at `dx`.
pub fn body(
    shape: &Shape<2>,
    density: f64,
    dx: f64,
    centre: SVector<f64, 2>,
) -> Result<RigidBody<2>> {
    let props = shape.mass_properties(density);
    let particles = shape.particles(dx, &props.centre, f64::INFINITY)?;
    Ok(RigidBody::new(&props, particles, centre, Motion::Free))
}

/// A box 0.2 m × 0.1 m of density 500 kg/m³ in a tank 0.6 m wide with 0.3 m of water,
/// released with a draft of 0.04 m (equilibrium: ρ_b/ρ_w × 0.1 = 0.05 m) at `resolution`
/// particles across its height; runs to `end_time` and reports the mean draft over its second
/// half, the draft measured from the water level beside the box: the mean height of the
/// free-surface particles more than 4 Δx from its sides, plus Δx/2 (the surface layer's centres
/// lie half a spacing below the surface). The draft that the fluid's volume would give if the
/// water were exactly incompressible, L = (N_f Δx² + B d)/W, so
/// d = (N_f Δx²/W − y_bottom)/(1 − B/W), is reported beside it (`volume_draft`): a 1 % volume
/// error moves it by 6 % of the draft.
pub fn floating_box(
    resolution: usize,
    end_time: f64,
    log: &mut dyn FnMut(&str),
) -> Result<RigidResult> {
    let (w, depth, bw, bh, rho_b) = (0.6, 0.3, 0.2, 0.1, 500.0);
    let dx = bh / resolution as f64;
    let draft0 = 0.04;
    let shape = Shape::Box {
        size: SVector::from([bw, bh]),
    };
    let b = body(
        &shape,
        rho_b,
        dx,
        SVector::from([0.5 * w, depth - draft0 + 0.5 * bh]),
    )?;
    let mut sim = tank_with_bodies(
        w,
        0.6,
        depth,
        dx,
        vec![b],
        &[bw * bh],
        ContactTable::uniform(0.5, 0.0),
    )?;
    let n_fluid = sim
        .fluid
        .particles
        .kind
        .iter()
        .filter(|k| **k == ParticleKind::Fluid)
        .count() as f64;
    let volume_draft = |y_bottom: f64| (n_fluid * dx * dx / w - y_bottom) / (1.0 - bw / w);
    let level_beside = |sim: &FluidBodies<2>| -> Option<f64> {
        let x_box = sim.bodies.bodies[0].position[0];
        let p = &sim.fluid.particles;
        let (mut sum, mut count) = (0.0, 0usize);
        for (i, &s) in sim.fluid.free_surface().iter().enumerate() {
            if s && (p.position[i][0] - x_box).abs() > 0.5 * bw + 4.0 * dx {
                sum += p.position[i][1];
                count += 1;
            }
        }
        (count > 0).then(|| sum / count as f64 + 0.5 * dx)
    };
    let (mut sum, mut sum_volume, mut span) = (0.0, 0.0, 0.0);
    let mut next_log = 0.0;
    while sim.fluid.time < end_time {
        let r = sim.step()?;
        let y_bottom = sim.bodies.bodies[0].position[1] - 0.5 * bh;
        let level = level_beside(&sim).ok_or_else(|| Error::StepFailed {
            step: r.fluid.step,
            time: r.fluid.time,
            message: "floating box: no free-surface particle beside the box".into(),
        })?;
        let d = level - y_bottom;
        let dv = volume_draft(y_bottom);
        if sim.fluid.time > 0.5 * end_time {
            sum += d * r.fluid.dt;
            sum_volume += dv * r.fluid.dt;
            span += r.fluid.dt;
        }
        if sim.fluid.time >= next_log {
            log(&format!(
                "floating box: t = {:.3} s, draft {:.5} m (from the volume {:.5} m), dt {:.2e}, ppe {}",
                sim.fluid.time, d, dv, r.fluid.dt, r.fluid.ppe_iterations
            ));
            next_log += 0.25;
        }
    }
    if span == 0.0 {
        return Err(Error::invalid(
            "floating box end time",
            "a positive end time",
        ));
    }
    let mean = sum / span;
    let mut res = RigidResult::new("floating_draft", mean, rho_b / RHO_WATER * bh);
    res.details.push(("volume_draft".into(), sum_volume / span));
    res.details
        .push(("particles".into(), sim.fluid.particles.len() as f64));
    res.details.push(("steps".into(), sim.fluid.steps as f64));
    Ok(res)
}

/// One falling-body trajectory: (t, x, y, angle) of the centre of mass.
#[derive(Debug, Clone, Serialize)]
pub struct Trajectory {
    /// Body name: cylinder, square, l_shape.
    pub name: String,
    /// Particles across the body size D.
    pub resolution: usize,
    /// (t, x, y, θ) after every step.
    pub samples: Vec<(f64, f64, f64, f64)>,
    /// Particles in the simulation.
    pub particles: usize,
    /// Steps taken.
    pub steps: usize,
    /// Fluid particles removed for leaving the tank (splash over a side wall).
    pub removed: usize,
    /// Why the run stopped before the end time (a failed step), if it did; the samples then
    /// end at the last good step.
    pub stopped: Option<String>,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

impl Trajectory {
    /// A trajectory known only by its samples (read back from a `falling_NAME.csv`): no
    /// particle or step counts, and a wall time of NaN, which marks it as not run here.
    pub fn recorded(name: &str, resolution: usize, samples: Vec<(f64, f64, f64, f64)>) -> Self {
        Self {
            name: name.to_string(),
            resolution,
            samples,
            particles: 0,
            steps: 0,
            removed: 0,
            stopped: None,
            wall_s: f64::NAN,
        }
    }
}

/// The falling-body shapes of size D = 50 mm: a cylinder of diameter D, a square of side D and
/// an L of outer size D with arms 0.4 D thick.
pub fn falling_shape(name: &str) -> Result<Shape<2>> {
    let d = 0.05;
    Ok(match name {
        "cylinder" => Shape::Ball { radius: 0.5 * d },
        "square" => Shape::Box {
            size: SVector::from([d, d]),
        },
        "l_shape" => Shape::Polygon {
            vertices: l_shape(d, 0.4 * d),
        },
        other => {
            return Err(Error::invalid(
                format!("falling body {other}"),
                "cylinder, square or l_shape",
            ));
        }
    })
}

/// A body of density 1500 kg/m³ and size D = 50 mm released at rest with its centre of mass
/// 0.02 m + D/2 above the water in a tank 0.3 m × 0.25 m with 0.15 m of water (the lecture's
/// tank; depth, density and release height ours), at `resolution` particles across D (the
/// cylinder on rings, [`Shape::body_fitted_particles`]); runs to
/// `end_time` (1 s). With `snapshots`, writes `falling_NAME_DR_tT.png` there at
/// [`SNAPSHOT_TIMES`] (see [`plot_tank`]). A step that fails stops the run: the trajectory up to
/// the last good step is returned with the reason in [`Trajectory::stopped`].
pub fn falling_body(
    name: &str,
    resolution: usize,
    end_time: f64,
    snapshots: Option<&std::path::Path>,
    log: &mut dyn FnMut(&str),
) -> Result<Trajectory> {
    let (w, _, depth) = FALLING_TANK;
    let (d, rho_b) = (0.05, 1500.0);
    let dx = d / resolution as f64;
    let shape = falling_shape(name)?;
    // Centre of mass above the tank centre; the L's offset centroid keeps its bounding box
    // centred.
    let props = shape.mass_properties(rho_b);
    let bbox_centre = match &shape {
        Shape::Polygon { vertices } => {
            let lo = vertices
                .iter()
                .fold(Vector2::repeat(f64::INFINITY), |a, v| a.inf(v));
            let hi = vertices
                .iter()
                .fold(Vector2::repeat(f64::NEG_INFINITY), |a, v| a.sup(v));
            SVector::from([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])])
        }
        _ => SVector::zeros(),
    };
    let offset = props.centre - bbox_centre;
    let centre = SVector::from([0.5 * w, depth + 0.02 + 0.5 * d]) + offset;
    let particles = shape.body_fitted_particles(dx, &props.centre, f64::INFINITY)?;
    let b = RigidBody::new(&props, particles, centre, Motion::Free);
    let start = std::time::Instant::now();
    let volume = props.mass / rho_b;
    let mut sim = falling_tank(b, volume, dx)?;
    let mut samples = vec![(0.0, centre[0], centre[1], 0.0)];
    let mut next_log = 0.0;
    let mut next_snapshot = 0;
    let mut stopped = None;
    while sim.fluid.time < end_time {
        let r = match sim.step() {
            Ok(r) => r,
            // A failed step (a blow-up) stops the run; what it ran so far is kept.
            Err(e) => {
                log(&format!(
                    "falling {name} D/Δx = {resolution}: stopped at t = {:.4} s: {e}",
                    sim.fluid.time
                ));
                stopped = Some(e.to_string());
                break;
            }
        };
        if let Some(dir) = snapshots {
            while next_snapshot < SNAPSHOT_TIMES.len()
                && sim.fluid.time >= SNAPSHOT_TIMES[next_snapshot]
            {
                let t = SNAPSHOT_TIMES[next_snapshot];
                let path = dir.join(format!("falling_{name}_D{resolution}_t{t}.png"));
                plot_tank(&sim, &path, &format!("falling {name}, D/Δx = {resolution}"))?;
                next_snapshot += 1;
            }
        }
        let b = &sim.bodies.bodies[0];
        samples.push((sim.fluid.time, b.position[0], b.position[1], b.angle()));
        if sim.fluid.time >= next_log {
            log(&format!(
                "falling {name} D/Δx = {resolution}: t = {:.3} s, x = {:.4} m, y = {:.4} m, θ = {:.3}, dt {:.2e}, {} removed",
                sim.fluid.time,
                b.position[0],
                b.position[1],
                b.angle(),
                r.fluid.dt,
                sim.removed
            ));
            next_log += 0.1;
        }
    }
    Ok(Trajectory {
        name: name.to_string(),
        resolution,
        samples,
        particles: sim.fluid.particles.len(),
        steps: sim.fluid.steps,
        removed: sim.removed,
        stopped,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The times (s) of the falling bodies' snapshots.
pub const SNAPSHOT_TIMES: [f64; 5] = [0.1, 0.2, 0.3, 0.5, 1.0];

/// Writes a PNG of the tank at the simulation's time: fluid particles coloured by pressure
/// from 0 (blue) to the still-water bottom pressure ρ₀ g d (red), walls and bodies grey;
/// particles that have left the tank (splash over a wall) are counted in the title, not drawn.
pub fn plot_tank(sim: &FluidBodies<2>, path: &std::path::Path, title: &str) -> Result<()> {
    use crate::io::plot::{ParticleField, draw_particle_field};
    let p = &sim.fluid.particles;
    let depth = 0.15;
    let p_max = RHO_WATER * G * depth;
    // The tank: the box of its wall particles (the bodies' are walls with a body id).
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Wall && p.body[i] == NO_BODY) {
        lo = lo.inf(&p.position[i]);
        hi = hi.sup(&p.position[i]);
    }
    let inside = |x: &SVector<f64, 2>| x[0] >= lo[0] && x[0] <= hi[0] && x[1] >= lo[1];
    let (mut points, mut value, mut outside) = (Vec::new(), Vec::new(), 0usize);
    for i in 0..p.len() {
        if !inside(&p.position[i]) {
            outside += 1;
            continue;
        }
        points.push((p.position[i][0], p.position[i][1]));
        value.push(if p.kind[i] == ParticleKind::Fluid {
            p.pressure[i]
        } else {
            f64::NAN
        });
    }
    let left = match (outside, sim.removed) {
        (0, 0) => String::new(),
        (0, r) => format!(" ({r} left the tank, removed)"),
        (o, 0) => format!(" ({o} outside the tank not drawn)"),
        (o, r) => format!(" ({o} outside the tank not drawn, {r} removed)"),
    };
    let title = format!(
        "{title}, t = {:.3} s: pressure 0 (blue) to {p_max:.0} Pa (red){left}",
        sim.fluid.time
    );
    draw_particle_field(
        path,
        &ParticleField {
            title: &title,
            points: &points,
            value: &value,
            range: (0.0, p_max),
            size: sim.bodies.spacing,
            arrows: &[],
        },
        800,
    )
}
