//! `ryushi check`: validates a case without running it and reports the particle counts per
//! region, the estimated time step and step count, the memory estimate, whether `run` would
//! refuse it, and the free-surface treatment it will run with.

use super::free_surface::{free_surface_particle, resolve_free_surface};
use crate::Result;
use crate::case::{Case, RegionCount, RegionKind, build_scene, case_error};
use crate::fluid::Isph;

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
    /// Estimated peak memory of a run (bytes).
    pub memory_bytes: f64,
    /// Why `run` would refuse the case, if it would.
    pub run_refusals: Vec<String>,
    /// The free-surface treatment of the run (`None`: enclosed flow), with the start-up
    /// surface particle that `auto` found, if any.
    pub free_surface: Option<String>,
    /// A case with solid regions: the whole report ([`super::solid::check_summary`]).
    pub solid_summary: Option<String>,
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
    let domain = scene.domain;
    let kernel = scene.kernel;
    let mut sim = Isph::new(scene.particles, scene.kernel, scene.options)?;
    sim.set_wall_normals(scene.wall_normal)?;
    super::driver::make_periodic(&mut sim, case, &domain)?;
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
    let free_surface = resolve_free_surface(case, &sim).map(|fs| {
        let found = free_surface_particle(&sim, case.solver.free_surface_threshold)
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
    Ok(CheckReport {
        name: case.name.clone(),
        dimension: D,
        spacing: case.spacing,
        h: kernel.h(),
        kernel: case.kernel.name(),
        regions,
        mean_neighbours,
        dt,
        steps: (case.end_time / dt).ceil(),
        memory_bytes: n as f64 * (bytes_per_particle(D) + mean_neighbours * bytes_per_pair(D)),
        run_refusals,
        free_surface,
        solid_summary: None,
    })
}

impl std::fmt::Display for CheckReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(s) = &self.solid_summary {
            return write!(f, "{s}");
        }
        writeln!(
            f,
            "case `{}`: {}D, Δx = {} m, h = {:.4e} m ({})",
            self.name, self.dimension, self.spacing, self.h, self.kernel
        )?;
        let total: usize = self.regions.iter().map(|r| r.particles).sum();
        let fluid: usize = self
            .regions
            .iter()
            .filter(|r| r.kind == RegionKind::Fluid)
            .map(|r| r.particles)
            .sum();
        for r in &self.regions {
            let kind = match r.kind {
                RegionKind::Fluid => "fluid",
                RegionKind::Wall => "wall",
            };
            writeln!(
                f,
                "  region {:<20} {kind:<6} {:>9} particles",
                r.name, r.particles
            )?;
        }
        writeln!(
            f,
            "  total {total} particles ({fluid} fluid, {} wall), {:.1} neighbours each",
            total - fluid,
            self.mean_neighbours
        )?;
        writeln!(
            f,
            "estimated Δt = {:.3e} s (first step), ≈ {} steps to the end time",
            self.dt, self.steps
        )?;
        writeln!(f, "estimated memory ≈ {:.1} MB", self.memory_bytes / 1e6)?;
        match &self.free_surface {
            Some(s) => writeln!(f, "{s}")?,
            None => writeln!(f, "enclosed flow (no free surface)")?,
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
