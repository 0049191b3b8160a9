//! `ryushi check` and `ryushi run` of a case with `solid` regions: each region becomes one
//! total-Lagrangian SPH body ([`crate::solid::Solid`]) with its material, clamp and initial
//! velocity; every platen acts on every body; the bodies are stepped together with the
//! smallest stable time step. Output: `.vtp` frames with the solid fields
//! ([`crate::io::solid_vtk`]), a `.pvd`, and `series.csv` with the platen reactions.

use super::driver::{RunOptions, RunSummary};
use crate::case::shapes::{Lattice, MAX_LATTICE_POINTS, bounding_box, contains};
use crate::case::{Case, Problem, case_error};
use crate::io::series::SeriesWriter;
use crate::io::solid_vtk::write_solid_vtp;
use crate::io::vtk::{frame_name, write_pvd};
use crate::solid::{Platen, Solid, SolidOptions};
use crate::{Error, Result};
use nalgebra::SVector;
use std::time::Instant;

fn vec_d<const D: usize>(v: &[f64]) -> SVector<f64, D> {
    SVector::from_fn(|k, _| v[k])
}

/// The solid bodies of `case` (`D` = its dimension), or every problem found: a region with no
/// particles, regions that overlap, a body the TLSPH reference rejects (too few neighbours), a
/// platen with particles behind it.
pub fn build_solids<const D: usize>(
    case: &Case,
) -> std::result::Result<Vec<Solid<D>>, Vec<Problem>> {
    let dx = case.spacing;
    let lattice = Lattice {
        origin: case.lattice_origin.clone(),
        spacing: dx,
        default_layers: 1,
    };
    let options = SolidOptions::<D> {
        kernel: case.kernel,
        gradient: case.solid_numerics.gradient,
        smoothing_ratio: case.smoothing_ratio,
        hourglass: case.solid_numerics.hourglass,
        viscosity: case.solid_numerics.damping,
        cfl: case.solid_numerics.cfl,
        gravity: vec_d(&case.gravity),
    };
    let mut problems = Vec::new();
    let total: f64 = case
        .solids
        .iter()
        .map(|r| {
            let (lo, hi) = bounding_box(&r.shape, &lattice);
            lattice.count_in(&lo, &hi)
        })
        .sum();
    if total > MAX_LATTICE_POINTS {
        problems.push(Problem {
            key: "simulation.spacing".into(),
            message: format!(
                "{dx} m makes about {total:.2e} lattice points in the solid regions' bounding boxes: expected at most {MAX_LATTICE_POINTS:.0e} (a coarser spacing)"
            ),
        });
        return Err(problems);
    }
    let mut owner = std::collections::HashMap::new();
    let mut bodies = Vec::new();
    for (ri, r) in case.solids.iter().enumerate() {
        let mut points = Vec::new();
        for cell in lattice.fill(&r.shape) {
            if let Some(&other) = owner.get(&cell) {
                let other: &crate::case::model::SolidRegionSpec = &case.solids[other];
                problems.push(Problem {
                    key: format!("{}.shape", r.key),
                    message: format!(
                        "region `{}` overlaps region `{}` ({}) at {:?}: expected solid regions that do not overlap",
                        r.name,
                        other.name,
                        other.key,
                        lattice.point(&cell)
                    ),
                });
                break;
            }
            owner.insert(cell.clone(), ri);
            points.push(lattice.point(&cell));
        }
        if points.is_empty() {
            problems.push(Problem {
                key: format!("{}.shape", r.key),
                message: format!(
                    "region `{}` makes no particles at spacing {dx} m: expected a shape that contains lattice points",
                    r.name
                ),
            });
            continue;
        }
        let clamp: Vec<bool> = points
            .iter()
            .map(|x| r.clamp.as_ref().is_some_and(|c| contains(c, x, &lattice)))
            .collect();
        let x: Vec<SVector<f64, D>> = points.iter().map(|p| vec_d(p)).collect();
        let mut body = match Solid::new(x, dx, r.material, options) {
            Ok(b) => b,
            Err(e) => {
                problems.push(Problem {
                    key: r.key.clone(),
                    message: format!("region `{}`: {e}", r.name),
                });
                continue;
            }
        };
        body.clamp(|i, _| clamp[i]);
        let v = vec_d::<D>(&r.velocity);
        body.set_velocity(|_, _| v);
        for (k, p) in case.platens.iter().enumerate() {
            let platen = Platen {
                normal: vec_d(&p.normal),
                point: vec_d(&p.point),
                velocity: vec_d(&p.velocity),
                start: p.start,
                ramp: p.ramp,
                offset: p.offset,
                contact: p.contact,
            };
            if let Err(e) = body.add_platen(platen) {
                problems.push(Problem {
                    key: format!("platens[{k}]"),
                    message: format!("on region `{}`: {e}", r.name),
                });
            }
        }
        bodies.push(body);
    }
    if problems.is_empty() {
        Ok(bodies)
    } else {
        Err(problems)
    }
}

/// The common time step of the bodies: the smallest stable one, capped by `simulation.max_dt`.
fn common_dt<const D: usize>(case: &Case, bodies: &[Solid<D>]) -> f64 {
    let dt = bodies.iter().map(Solid::dt).fold(f64::INFINITY, f64::min);
    case.max_dt.map_or(dt, |m| dt.min(m))
}

/// What `check` reports on a solid case.
pub fn check_summary<const D: usize>(case: &Case) -> Result<String> {
    let bodies = build_solids::<D>(case).map_err(|p| case_error(&case.file, p))?;
    let dt = common_dt(case, &bodies);
    let mut out = format!(
        "case `{}`: {}D, Δx = {} m, h = {:.4e} m ({}), total-Lagrangian SPH solids\n",
        case.name,
        D,
        case.spacing,
        case.smoothing_ratio * case.spacing,
        case.kernel.name()
    );
    let mut total = 0;
    let mut pairs = 0;
    for (r, b) in case.solids.iter().zip(&bodies) {
        let clamped = b.clamped().iter().filter(|&&c| c).count();
        total += b.len();
        pairs += b.reference().graph.num_pairs();
        out.push_str(&format!(
            "  region {:<20} solid  {:>9} particles ({clamped} clamped, {} mirror particles), c_p = {:.4e} m/s\n",
            r.name,
            b.len(),
            b.mirror_count(),
            b.material().elastic().p_wave_speed()
        ));
    }
    for p in &case.platens {
        out.push_str(&format!(
            "  platen {:<20} {:?}, normal {:?}, velocity {:?} m/s\n",
            p.name, p.contact, p.normal, p.velocity
        ));
    }
    let steps = (case.end_time / dt).ceil();
    out.push_str(&format!(
        "  total {total} particles, {:.1} neighbours each\n",
        pairs as f64 / total.max(1) as f64
    ));
    out.push_str(&format!(
        "estimated Δt = {dt:.3e} s (CFL {} · h / c_p), ≈ {steps} steps to the end time\n",
        case.solid_numerics.cfl
    ));
    let bytes = total as f64 * (8.0 * (40 * D + 30) as f64)
        + pairs as f64 * (4.0 + 8.0 * (3 * D + 1) as f64);
    out.push_str(&format!("estimated memory ≈ {:.1} MB\n", bytes / 1e6));
    out.push_str("no problems found");
    Ok(out)
}

/// The `series.csv` columns of a solid case: time, step, Δt, kinetic energy, the solids' current
/// volume Σ_i det F_i V⁰_i (m² per metre of depth in 2D, m³ in 3D), then per platen
/// its reaction force (N, per metre of depth in 2D) on all bodies, one column per axis, and its
/// displacement along its normal (m).
fn series_columns(case: &Case) -> Vec<String> {
    let mut c: Vec<String> = ["time", "step", "dt", "kinetic_energy", "solid_volume"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for p in &case.platens {
        for k in 0..case.dimension {
            c.push(format!("{}_f{}", p.name, ["x", "y", "z"][k]));
        }
        c.push(format!("{}_displacement", p.name));
    }
    c
}

fn series_row<const D: usize>(case: &Case, bodies: &[Solid<D>], dt: f64) -> Vec<f64> {
    let b0 = &bodies[0];
    let ke: f64 = bodies.iter().map(Solid::kinetic_energy).sum();
    let volume: f64 = bodies
        .iter()
        .map(|b| {
            b.deformation()
                .iter()
                .zip(&b.reference().volume)
                .map(|(f, v)| crate::solid::deformation::embed3(f).determinant() * v)
                .sum::<f64>()
        })
        .sum();
    let mut row = vec![b0.time(), b0.steps() as f64, dt, ke, volume];
    for (k, spec) in case.platens.iter().enumerate() {
        let f = bodies.iter().fold(SVector::<f64, D>::zeros(), |acc, b| {
            acc + b.platen_reaction(k).unwrap_or_else(SVector::zeros)
        });
        row.extend(f.iter());
        let p = b0.platen(k).expect("every body has every platen");
        row.push((p.point - vec_d::<D>(&spec.point)).dot(&p.normal));
    }
    row
}

/// When a solid stage ends: at `time`, or as soon as an unclamped particle has moved
/// `displacement` from its reference position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageEnd {
    /// The latest end (s).
    pub time: f64,
    /// The displacement that ends the stage early (m).
    pub displacement: Option<f64>,
}

/// What a solid stage did.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidStage {
    /// Steps taken.
    pub steps: usize,
    /// Time reached (s).
    pub time: f64,
    /// Frames written.
    pub frames: usize,
    /// Largest displacement of an unclamped particle at the end (m).
    pub max_displacement: f64,
    /// Whether it ended on [`StageEnd::displacement`].
    pub by_displacement: bool,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// The largest displacement |x − X| of an unclamped particle of the bodies (m).
pub fn max_displacement<const D: usize>(bodies: &[Solid<D>]) -> f64 {
    bodies
        .iter()
        .flat_map(|b| {
            b.displacement()
                .into_iter()
                .zip(b.clamped().to_vec())
                .filter(|(_, c)| !c)
                .map(|(u, _)| u.norm())
        })
        .fold(0.0, f64::max)
}

/// Gravity on the bodies at time `t`: the case's, ramped on over `solid.gravity_ramp` with
/// ½(1 − cos πt/T) ([`crate::solid::boundary::smooth_ramp`]).
pub(crate) fn apply_gravity<const D: usize>(
    case: &Case,
    bodies: &mut [Solid<D>],
    t: f64,
) -> Result<()> {
    let ramp = case.solid_numerics.gravity_ramp;
    let factor = if ramp > 0.0 {
        crate::solid::boundary::smooth_ramp(t / ramp)
    } else {
        1.0
    };
    let g = vec_d::<D>(&case.gravity) * factor;
    for b in bodies {
        b.set_gravity(g)?;
    }
    Ok(())
}

/// Steps the bodies (with the common time step set) until `end`, writing `.vtp` frames every
/// `simulation.output_interval`, the `.pvd` and `series.csv` into `dir`. A failed step
/// flushes the series and returns its error.
pub fn solid_stage<const D: usize>(
    case: &Case,
    bodies: &mut [Solid<D>],
    dir: &std::path::Path,
    end: StageEnd,
    opts: &RunOptions,
) -> Result<SolidStage> {
    let dt = common_dt(case, bodies);
    for b in bodies.iter_mut() {
        b.set_dt(dt)?;
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let pvd = dir.join(format!("{}.pvd", case.name));
    let mut frames: Vec<(f64, String)> = Vec::new();
    let frame = |bodies: &[Solid<D>], frames: &mut Vec<(f64, String)>| -> Result<()> {
        let name = frame_name(frames.len());
        let (t, s) = (bodies[0].time(), bodies[0].steps());
        write_solid_vtp(&dir.join(&name), bodies, t, s)?;
        frames.push((t, name));
        write_pvd(&pvd, frames)
    };
    let mut series = SeriesWriter::create(&dir.join("series.csv"), &series_columns(case))?;
    series.row(&series_row(case, bodies, 0.0))?;
    frame(bodies, &mut frames)?;
    let n: usize = bodies.iter().map(Solid::len).sum();
    let progress = super::progress::Progress::new(opts.progress, 0.0, 0, end.time, n);
    progress.line(&format!(
        "{}: {} solid particles in {} bodies, {}D, Δt = {dt:.3e} s, to t = {} s{}; output in {}",
        case.name,
        n,
        bodies.len(),
        D,
        end.time,
        end.displacement
            .map(|d| format!(" or until a particle has moved {d} m"))
            .unwrap_or_default(),
        dir.display()
    ));
    let interval = case.output_interval;
    let mut next_output = interval;
    let start = Instant::now();
    let mut by_displacement = false;
    while bodies[0].time() < end.time * (1.0 - 1e-12) {
        apply_gravity(case, bodies, bodies[0].time())?;
        for b in bodies.iter_mut() {
            if let Err(e) = b.step() {
                series.flush()?;
                return Err(e);
            }
        }
        series.row(&series_row(case, bodies, dt))?;
        let t = bodies[0].time();
        by_displacement = end
            .displacement
            .is_some_and(|d| max_displacement(bodies) >= d);
        if t >= next_output * (1.0 - 1e-12) {
            frame(bodies, &mut frames)?;
            series.flush()?;
            next_output = ((t / interval + 1e-9).floor() + 1.0) * interval;
        }
        if by_displacement {
            break;
        }
    }
    let t = bodies[0].time();
    if frames.last().map(|f| f.0) != Some(t) {
        frame(bodies, &mut frames)?;
    }
    series.flush()?;
    progress.finish();
    Ok(SolidStage {
        steps: bodies[0].steps(),
        time: t,
        frames: frames.len(),
        max_displacement: max_displacement(bodies),
        by_displacement,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Runs a solid case to its end time (no restart: solid checkpoints are not written yet).
pub fn run_solid_dim<const D: usize>(case: &Case, opts: &RunOptions) -> Result<RunSummary> {
    if let Some(r) = &opts.restart {
        return Err(Error::invalid(
            format!("--restart {} of a case with solid regions", r.display()),
            "a fluid case (solid runs write no checkpoints yet)",
        ));
    }
    let mut bodies = build_solids::<D>(case).map_err(|p| case_error(&case.file, p))?;
    let dir = opts.out.clone().unwrap_or_else(|| case.output_dir.clone());
    let end = StageEnd {
        time: case.end_time,
        displacement: None,
    };
    let stage = solid_stage(case, &mut bodies, &dir, end, opts)?;
    Ok(RunSummary {
        out: dir,
        steps: stage.steps,
        time: stage.time,
        frames: stage.frames,
        particles: bodies.iter().map(Solid::len).sum(),
        wall_s: stage.wall_s,
        mean_ppe_iterations: 0.0,
        steps_taken: stage.steps,
        phases: Default::default(),
    })
}
