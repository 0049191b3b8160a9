//! `ryushi check`: validates a case without running it and reports the particle counts per
//! region, the estimated time step and step count, the memory estimate, whether `run` would
//! refuse it, the free-surface treatment it will run with and its open channel, if any.

use super::driver::Simulation;
use super::free_surface::{free_surface_particle, resolve_free_surface};
use crate::Result;
use crate::case::{Case, RegionCount, Scene, build_scene, case_error};
use crate::scene::ParticleKind;
use nalgebra::SVector;

/// What `check` found.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Case name.
    pub name: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Particle spacing (m).
    pub spacing: f64,
    /// Smoothing length h (m).
    pub h: f64,
    /// Kernel name.
    pub kernel: &'static str,
    /// Particles per region.
    pub regions: Vec<RegionCount>,
    /// Mean neighbours per particle in the initial arrangement.
    pub mean_neighbours: f64,
    /// The first step's Δt from the initial velocities, viscosity and gravity (s).
    pub dt: f64,
    /// end_time / Δt (a lower bound when the flow speeds up).
    pub steps: f64,
    /// With gravity and a free surface: the estimate once the fluid moves at its free-fall
    /// speed over its own height, √(2|g|H) (the scale of a collapsing column's or a falling
    /// jet's velocity; Ritter's dam-break front runs at 2√(|g|H)).
    pub free_fall: Option<FreeFallEstimate>,
    /// Estimated peak memory of a run (bytes).
    pub memory_bytes: f64,
    /// Why `run` would refuse the case, if it would.
    pub run_refusals: Vec<String>,
    /// The free-surface treatment of the run (`None`: enclosed flow), with the start-up
    /// surface particle that `auto` found, if any.
    pub free_surface: Option<String>,
    /// A case with solid regions: the whole report ([`super::solid::check_summary`]).
    pub solid_summary: Option<String>,
    /// A case with rigid bodies: one line per body and a summary line (empty otherwise).
    pub bodies: Vec<String>,
    /// Body particles in the fluid solver (wall particles of the bodies).
    pub body_particles: usize,
    /// With a non-Newtonian fluid material: one line per fluid material (its law and its
    /// apparent viscosity at rest) and the viscous solve (empty otherwise).
    pub rheology: Vec<String>,
    /// With inflow and outflow regions: the open channel (axis, planes, buffer layers, inflow
    /// profile) and its particle counts once opened (empty otherwise).
    pub open: Vec<String>,
}

/// The time step of a free-surface flow under gravity once its fluid moves at the free-fall
/// speed of its height: U = √(2|g|H), H the fluid's extent along g (particle centres plus one
/// spacing), Δt = min(first Δt, CFL h/U).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeFallEstimate {
    /// H (m).
    pub height: f64,
    /// √(2|g|H) (m/s).
    pub speed: f64,
    /// Δt at that speed (s).
    pub dt: f64,
    /// end_time / Δt.
    pub steps: f64,
}

/// [`FreeFallEstimate`] of the fluid particles at `positions` (`None` without gravity or fluid).
pub fn free_fall_estimate<const D: usize>(
    positions: impl Iterator<Item = SVector<f64, D>>,
    gravity: &SVector<f64, D>,
    spacing: f64,
    cfl_h: f64,
    first_dt: f64,
    end_time: f64,
) -> Option<FreeFallEstimate> {
    let g = gravity.norm();
    if g == 0.0 {
        return None;
    }
    let down = gravity / g;
    let (lo, hi) = positions.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        let z = x.dot(&down);
        (lo.min(z), hi.max(z))
    });
    if lo > hi {
        return None;
    }
    let height = hi - lo + spacing;
    let speed = (2.0 * g * height).sqrt();
    let dt = first_dt.min(cfl_h / speed);
    Some(FreeFallEstimate {
        height,
        speed,
        dt,
        steps: (end_time / dt).ceil(),
    })
}

/// Bytes per particle: fields, solver state and per-step temporaries (≈ 24 D + 20 doubles).
fn bytes_per_particle(d: usize) -> f64 {
    8.0 * (24 * d + 20) as f64
}

/// Bytes per neighbour pair: index, displacement, gradient and Laplacian weights, PPE matrix
/// entry (value + column) — each stored once per step.
fn bytes_per_pair(d: usize) -> f64 {
    4.0 + 8.0 * d as f64 + 8.0 * d as f64 + 8.0 + 12.0
}

/// Checks `case` (`D` = its dimension).
pub fn check_dim<const D: usize>(case: &Case) -> Result<CheckReport> {
    let scene = build_scene::<D>(case).map_err(|p| case_error(&case.file, p))?;
    let regions = scene.regions.clone();
    let kernel = scene.kernel;
    let simulation = super::driver::Simulation::new(&scene, &scene.options, case)?;
    let bodies = body_lines(&scene, &simulation);
    let sim = simulation.fluid();
    let n = sim.particles.len();
    let mean_neighbours = sim.graph().num_pairs() as f64 / n.max(1) as f64;
    let dt = sim.next_dt();
    if !(dt.is_finite() && dt > 0.0) {
        return Err(case_error(
            &case.file,
            vec![crate::case::Problem {
                key: "simulation.max_dt".into(),
                message: "nothing sets a time step (no velocity, viscosity or gravity): expected a max_dt (s)".into(),
            }],
        ));
    }
    let run_refusals = Vec::new();
    let surface = resolve_free_surface(case, sim);
    let free_fall = surface.as_ref().and_then(|_| {
        let p = &sim.particles;
        free_fall_estimate(
            (0..n)
                .filter(|&i| p.kind[i] == ParticleKind::Fluid)
                .map(|i| p.position[i]),
            &sim.options().gravity,
            case.spacing,
            sim.options().cfl * kernel.h(),
            dt,
            case.end_time,
        )
    });
    let free_surface = surface.map(|fs| {
        let found = free_surface_particle(sim, case.solver.free_surface_threshold)
            .map(|(i, fill)| {
                format!(
                    " (at t = 0 fluid particle id {} at {:?} has its kernel support filled to {fill:.2})",
                    sim.particles.id[i],
                    sim.particles.position[i].as_slice()
                )
            })
            .unwrap_or_default();
        format!(
            "free surface: detected each step by {} < {}, p = 0 there{found}",
            fs.criterion.name(),
            fs.criterion.threshold()
        )
    });
    let rheology = rheology_lines(case);
    let mut open = Vec::new();
    if let (Some(spec), Some(counts)) = (&case.open, sim.open_flow_counts()) {
        open.push(crate::case::open::describe(spec, &case.regions));
        open.push(format!(
            "at t = 0: {} fluid particles between the planes, {} inlet and {} outlet buffer particles",
            counts.fluid, counts.inlet, counts.outlet
        ));
    }
    Ok(CheckReport {
        rheology,
        open,
        name: case.name.clone(),
        dimension: D,
        spacing: case.spacing,
        h: kernel.h(),
        kernel: case.kernel.name(),
        regions,
        mean_neighbours,
        dt,
        steps: (case.end_time / dt).ceil(),
        free_fall,
        memory_bytes: n as f64 * (bytes_per_particle(D) + mean_neighbours * bytes_per_pair(D)),
        run_refusals,
        free_surface,
        solid_summary: None,
        bodies,
        body_particles: simulation.bodies().map_or(0, |b| {
            (0..b.bodies.bodies.len())
                .map(|k| b.body_particles(k).count())
                .sum()
        }),
    })
}

/// With a non-Newtonian fluid material: a line per fluid material with its law and its
/// apparent viscosity at rest (γ̇ = 0, p = 0; capped), and the viscous solve of the run.
fn rheology_lines(case: &Case) -> Vec<String> {
    use crate::fluid::rheology::Rheology;
    if case
        .fluid_materials
        .iter()
        .all(|(_, m)| m.rheology.is_none())
    {
        return Vec::new();
    }
    let mut out: Vec<String> = case
        .fluid_materials
        .iter()
        .map(|(name, m)| {
            let model = m.viscosity_model();
            let law = match model.rheology {
                Rheology::Newtonian { .. } => "newtonian",
                Rheology::Bingham { .. } => "bingham",
                Rheology::HerschelBulkley { .. } => "herschel_bulkley",
                Rheology::MohrCoulomb { .. } => "mohr_coulomb",
                Rheology::MuI { .. } => "mu_i",
            };
            format!(
                "fluid material `{name}`: {law}, apparent viscosity at rest {:.3e} Pa·s",
                model.apparent_viscosity(0.0, 0.0)
            )
        })
        .collect();
    out.push(format!(
        "viscous term: {} ({}){}{}",
        crate::case::validate::viscous_solve_name(case.solver.viscous_solve),
        crate::case::validate::viscous_form_name(case.solver.viscous_form),
        match case.solver.viscous_stencil {
            crate::fluid::ViscousStencil::Operator => String::new(),
            s => format!(
                ", {} stencil",
                crate::case::validate::viscous_stencil_name(s)
            ),
        },
        if case.solver.predictor_pressure {
            ", the last pressure gradient in the predictor"
        } else {
            ""
        }
    ));
    out
}

/// One line per rigid body of `scene`: name, motion, mass, centre, particles (in the fluid:
/// those no deeper than the kernel support), and a summary line with the fluid removed and the
/// contact planes.
fn body_lines<const D: usize>(scene: &Scene<D>, sim: &Simulation<D>) -> Vec<String> {
    let (Some(b), Some(fb)) = (&scene.bodies, sim.bodies()) else {
        return Vec::new();
    };
    let mut out: Vec<String> = b
        .system
        .bodies
        .iter()
        .enumerate()
        .map(|(k, body)| {
            format!(
                "body {:<22} {:<5} {:>9} particles, mass {:.4e} kg{}, centre ({}) m, added mass {:.4e}",
                b.names[k],
                if body.is_free() { "free" } else { "fixed" },
                fb.body_particles(k).count(),
                body.mass,
                if D == 2 { "/m" } else { "" },
                body.position
                    .iter()
                    .map(|v| format!("{v:.4}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                b.added_mass[k]
            )
        })
        .collect();
    out.push(format!(
        "{} fluid particles inside or within {} Δx of a body removed; {} contact planes (box_shell faces)",
        b.removed_fluid,
        crate::case::scene::BODY_CLEARANCE,
        b.system.walls.len()
    ));
    out
}

impl std::fmt::Display for CheckReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(s) = &self.solid_summary {
            // A solid case is the summary alone; a phase-change case goes on with its fluid.
            if self.regions.is_empty() {
                return write!(f, "{s}");
            }
            writeln!(f, "{s}")?;
        }
        writeln!(
            f,
            "case `{}`: {}D, Δx = {} m, h = {:.4e} m ({})",
            self.name, self.dimension, self.spacing, self.h, self.kernel
        )?;
        let total: usize =
            self.regions.iter().map(|r| r.particles).sum::<usize>() + self.body_particles;
        let fluid: usize = self
            .regions
            .iter()
            .filter(|r| r.kind.is_fluid())
            .map(|r| r.particles)
            .sum();
        for r in &self.regions {
            writeln!(
                f,
                "  region {:<20} {:<7} {:>9} particles",
                r.name,
                r.kind.name(),
                r.particles
            )?;
        }
        for b in &self.bodies {
            writeln!(f, "  {b}")?;
        }
        let body = if self.body_particles > 0 {
            format!(", {} of them body particles", self.body_particles)
        } else {
            String::new()
        };
        writeln!(
            f,
            "  total {total} particles ({fluid} fluid, {} wall{body}), {:.1} neighbours each",
            total - fluid,
            self.mean_neighbours
        )?;
        writeln!(
            f,
            "estimated Δt = {:.3e} s (first step), ≈ {} steps to the end time",
            self.dt, self.steps
        )?;
        if let Some(e) = &self.free_fall {
            writeln!(
                f,
                "  once the fluid moves at the free-fall speed of its height, √(2|g|H) = {:.2} m/s \
                 (H = {:.3} m): Δt ≈ {:.3e} s, ≈ {} steps",
                e.speed, e.height, e.dt, e.steps
            )?;
        }
        writeln!(f, "estimated memory ≈ {:.1} MB", self.memory_bytes / 1e6)?;
        for line in &self.rheology {
            writeln!(f, "{line}")?;
        }
        match &self.free_surface {
            Some(s) => writeln!(f, "{s}")?,
            None => writeln!(f, "enclosed flow (no free surface)")?,
        }
        for line in &self.open {
            writeln!(f, "{line}")?;
        }
        if self.run_refusals.is_empty() {
            write!(f, "no problems found")
        } else {
            writeln!(f, "the case file is valid, but:")?;
            for r in &self.run_refusals {
                writeln!(f, "  {r}")?;
            }
            Ok(())
        }
    }
}
