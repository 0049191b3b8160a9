//! `ryushi run` of a case with solid regions, fluid regions and a `[phase_change]` table: the
//! staged solid-to-fluid phase change (NOTES §5.4). The solids are stepped alone (the fluid
//! beside them is at rest and not stepped: the case must keep it clear of them) until a solid
//! particle has moved `phase_change.displacement` or until `phase_change.time`; then every
//! failed particle becomes a fluid particle of `phase_change.material` — keeping its mass,
//! position and velocity, its pressure from the mean stress — and the rest of each solid a
//! wall at rest ([`solid_to_fluid`]), or with `phase_change.remaining = "solid"` a solid that
//! goes on deforming, coupled two-way with the fluid ([`crate::solid::FluidSolids`]); the fluid
//! (the case's fluid regions and the failed soil, of their own densities and rheologies) is
//! then stepped to `simulation.end_time`.
//!
//! Output: the solid stage in `OUT/solid/` (its `.vtp` frames, `.pvd` and `series.csv`), the
//! fluid stage in `OUT/` as any fluid run (with the columns `converted` and `mass_MATERIAL` in
//! `series.csv`), and `OUT/phase_change.json`: when it happened, how many particles changed
//! phase and the solids' mass before and after.

use super::driver::{FluidStage, RunOptions, RunSummary, run_scene};
use super::solid::{StageEnd, build_solids, solid_stage};
use crate::case::{Case, ExtraParticles, Problem, build_scene, build_scene_with, case_error};
use crate::scene::ParticleKind;
use crate::solid::Solid;
use crate::solid::phase_change::{PhaseChanged, solid_to_fluid};
use crate::{Error, Result};
use serde::Serialize;
use std::collections::HashMap;

/// What the phase change did, as written to `phase_change.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseChangeRecord {
    /// When the solid stage ended and the particles changed phase (s).
    pub time: f64,
    /// Steps of the solid stage.
    pub solid_steps: usize,
    /// Whether the stage ended on `phase_change.displacement` (else at `phase_change.time`).
    pub by_displacement: bool,
    /// Largest displacement of an unclamped solid particle then (m).
    pub max_displacement: f64,
    /// Speed of the fastest solid particle then (m/s).
    pub fastest: f64,
    /// Solid particles in all.
    pub solid_particles: usize,
    /// Solid particles that became fluid.
    pub converted: usize,
    /// Σ m of the solids before the phase change (kg; per metre of depth in 2D).
    pub solid_mass: f64,
    /// Σ m of the particles that became fluid (kg).
    pub fluid_mass: f64,
    /// Σ m of the particles that did not fail (kg): they became walls (whose particles carry
    /// the case's wall mass instead) or, with `remaining = "solid"`, stayed a solid.
    pub wall_mass: f64,
}

/// Solid particles on a lattice point of the fluid or wall regions: the regions must not
/// overlap (the first shared point of each solid region is reported).
fn overlap_problems<const D: usize>(
    case: &Case,
    scene: &crate::case::Scene<D>,
    bodies: &[Solid<D>],
) -> Vec<Problem> {
    let lattice = crate::case::shapes::Lattice {
        origin: case.lattice_origin.clone(),
        spacing: case.spacing,
        default_layers: 1,
    };
    let cell = |x: &nalgebra::SVector<f64, D>| lattice.cell_of(x.as_slice());
    let mut owner: HashMap<Vec<i64>, usize> = HashMap::new();
    let mut first = 0;
    for (ri, count) in scene.regions.iter().enumerate() {
        for i in first..first + count.particles {
            owner.insert(cell(&scene.particles.position[i]), ri);
        }
        first += count.particles;
    }
    let mut problems = Vec::new();
    for (region, body) in case.solids.iter().zip(bodies) {
        if let Some((x, ri)) = body
            .reference()
            .position
            .iter()
            .take(body.len())
            .find_map(|x| owner.get(&cell(x)).map(|&ri| (x, ri)))
        {
            let other = &case.regions[ri];
            problems.push(Problem {
                key: format!("{}.shape", region.key),
                message: format!(
                    "solid region `{}` overlaps {} (`{}`) at {:?}: expected solid, fluid and wall regions that do not overlap",
                    region.name,
                    other.key,
                    other.name,
                    x.as_slice()
                ),
            });
        }
    }
    problems
}

/// What `check` reports on the solid stage of a phase-change case: the solids (as for a solid
/// case), that they do not overlap the fluid and wall regions, and the phase change's
/// criterion and end of the solid stage.
pub fn check_summary<const D: usize>(case: &Case) -> Result<String> {
    let spec = case
        .phase_change
        .as_ref()
        .ok_or_else(|| Error::invalid("a case without [phase_change]", "one with it"))?;
    let solids = super::solid::check_summary::<D>(case)?;
    let fluid_scene = build_scene::<D>(case).map_err(|p| case_error(&case.file, p))?;
    let bodies = build_solids::<D>(case).map_err(|p| case_error(&case.file, p))?;
    let overlaps = overlap_problems(case, &fluid_scene, &bodies);
    if !overlaps.is_empty() {
        return Err(case_error(&case.file, overlaps));
    }
    let mut out = solids
        .trim_end_matches("no problems found")
        .trim_end()
        .to_string();
    let m = &spec.measure;
    out.push_str(&format!(
        "\nphase change: the solids alone to t = {} s{}; then particles with ε̄ᵖ ≥ {}{} become `{}` fluid, the others {}",
        spec.time,
        spec.displacement
            .map(|d| format!(" or until a particle has moved {d} m"))
            .unwrap_or_default(),
        m.plastic_strain,
        m.speed_fraction
            .map(|f| format!(" or moving at ≥ {f} of the fastest"))
            .unwrap_or_default(),
        case.fluid_materials[usize::from(spec.material)].0,
        if spec.coupled {
            "a solid coupled with the fluid (remaining = \"solid\")"
        } else {
            "walls"
        }
    ));
    if case.solid_numerics.gravity_ramp > 0.0 {
        out.push_str(&format!(
            " (gravity ramped on over {} s)",
            case.solid_numerics.gravity_ramp
        ));
    }
    out.push_str("\nthe fluid stage (before the phase change adds the failed soil):");
    Ok(out)
}

/// Runs a case with a phase change (see the module documentation).
pub fn run_phase_change_dim<const D: usize>(case: &Case, opts: &RunOptions) -> Result<RunSummary> {
    let spec = case
        .phase_change
        .as_ref()
        .ok_or_else(|| Error::invalid("a case without [phase_change]", "one with it"))?;
    if let Some(r) = &opts.restart {
        return Err(Error::invalid(
            format!(
                "--restart {} of a case with a phase change ({})",
                r.display(),
                case.file.display()
            ),
            "a fluid case (a phase-change run writes no checkpoints: they would not hold the solid stage)",
        ));
    }
    // The fluid scene first: its problems are reported before the solid stage runs.
    let fluid_scene = build_scene::<D>(case).map_err(|p| case_error(&case.file, p))?;
    let mut bodies = build_solids::<D>(case).map_err(|p| case_error(&case.file, p))?;
    let overlaps = overlap_problems(case, &fluid_scene, &bodies);
    if !overlaps.is_empty() {
        return Err(case_error(&case.file, overlaps));
    }
    drop(fluid_scene);
    let dir = opts.out.clone().unwrap_or_else(|| case.output_dir.clone());
    let end = StageEnd {
        time: spec.time,
        displacement: spec.displacement,
    };
    let stage = solid_stage(case, &mut bodies, &dir.join("solid"), end, opts)?;
    let fastest = bodies
        .iter()
        .flat_map(|b| b.velocity.iter().take(b.len()).map(|v| v.norm()))
        .fold(0.0, f64::max);
    let measure = spec.measure.measure(fastest);
    let mut changed: Vec<PhaseChanged<D>> = bodies
        .iter()
        .map(|b| solid_to_fluid(b, &measure, spec.material))
        .collect();
    // With `remaining = "solid"` the particles that have not failed stay a solid (coupled with
    // the fluid) instead of becoming walls.
    let remaining: Vec<Solid<D>> = if spec.coupled {
        let mut kept = Vec::with_capacity(bodies.len());
        for b in &bodies {
            let keep: Vec<bool> = (0..b.len()).map(|i| !measure.failed(b, i)).collect();
            if keep.iter().any(|&k| k) {
                kept.push(b.retained(&keep)?);
            }
        }
        kept
    } else {
        Vec::new()
    };
    let fluid_mass: f64 = changed
        .iter()
        .map(|c| c.particles.mass[..c.fluid].iter().sum::<f64>())
        .sum();
    let wall_mass: f64 = changed
        .iter()
        .map(|c| {
            (0..c.particles.len())
                .filter(|&i| c.particles.kind[i] == ParticleKind::Wall)
                .map(|i| c.particles.mass[i])
                .sum::<f64>()
        })
        .sum();
    let record = PhaseChangeRecord {
        time: stage.time,
        solid_steps: stage.steps,
        by_displacement: stage.by_displacement,
        max_displacement: stage.max_displacement,
        fastest,
        solid_particles: bodies.iter().map(Solid::len).sum(),
        converted: changed.iter().map(|c| c.fluid).sum(),
        solid_mass: bodies.iter().map(|b| b.mass().iter().sum::<f64>()).sum(),
        fluid_mass,
        wall_mass,
    };
    let json = dir.join("phase_change.json");
    let text = serde_json::to_string_pretty(&record)
        .map_err(|e| Error::invalid(format!("phase_change.json: {e}"), "serialisable"))?;
    std::fs::write(&json, text + "\n").map_err(|source| Error::Io {
        path: json.clone(),
        source,
    })?;
    super::progress::Progress::new(opts.progress, 0.0, 0, 1.0, 0).line(&format!(
        "phase change at t = {:.4} s ({}): {} of {} solid particles became `{}` fluid ({:.6e} kg of {:.6e}), the rest {}",
        record.time,
        if record.by_displacement {
            format!("a particle moved {:.3e} m", record.max_displacement)
        } else {
            "phase_change.time".to_string()
        },
        record.converted,
        record.solid_particles,
        case.fluid_materials[usize::from(spec.material)].0,
        record.fluid_mass,
        record.solid_mass,
        if spec.coupled {
            "a solid coupled with the fluid"
        } else {
            "walls"
        }
    ));
    if spec.coupled {
        for c in &mut changed {
            let keep: Vec<bool> = (0..c.particles.len()).map(|i| i < c.fluid).collect();
            c.particles.retain(&keep);
        }
    }
    let extras: Vec<ExtraParticles<'_, D>> = case
        .solids
        .iter()
        .zip(&changed)
        .map(|(r, c)| ExtraParticles {
            name: &r.name,
            particles: &c.particles,
        })
        .collect();
    let scene = build_scene_with::<D>(case, &extras).map_err(|p| case_error(&case.file, p))?;
    let fluid = FluidStage {
        start_time: stage.time,
        converted: record.converted,
    };
    let mut summary = run_scene(case, scene, opts, Some(&fluid), &remaining)?;
    summary.steps += stage.steps;
    summary.wall_s += stage.wall_s;
    Ok(summary)
}
