//! The time loop of `ryushi run`: case → scene → ISPH solver (with its rigid bodies, when the
//! case has `[[bodies]]`; with its open channel, when it has inflow and outflow regions) →
//! frames, series, `bodies.csv`, checkpoints, with blow-up detection that keeps the last good
//! state.

use super::free_surface::resolve_free_surface;
use super::probes::{probe_columns, sample_probes};
use super::progress::{Progress, ProgressMode};
use crate::case::{Case, Scene, build_scene, case_error};
use crate::fluid::{Isph, IsphOptions, IsphState, PhaseTimes, StepReport};
use crate::io::bodies::BodiesWriter;
use crate::io::checkpoint::{Checkpoint, read_checkpoint, write_checkpoint};
use crate::io::series::SeriesWriter;
use crate::io::vtk::{ExtraFields, frame_name, write_pvd, write_vtp_with};
use crate::rigid::FluidBodies;
use crate::scene::{ParticleKind, Particles};
use crate::solid::{FluidSolids, Solid};
use crate::{Error, Result};
use nalgebra::{SVector, Vector3};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run a case.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder (default: the case's `simulation.output_dir`).
    pub out: Option<PathBuf>,
    /// Continue from this checkpoint.
    pub restart: Option<PathBuf>,
    /// Progress display.
    pub progress: ProgressMode,
}

/// What a finished run did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The output folder.
    pub out: PathBuf,
    /// Steps taken in total (including those before a restart).
    pub steps: usize,
    /// Simulated time reached (s).
    pub time: f64,
    /// Particle frames in the `.pvd`.
    pub frames: usize,
    /// Particles.
    pub particles: usize,
    /// Wall-clock seconds of this invocation's time loop.
    pub wall_s: f64,
    /// Mean PPE iterations per step (this invocation).
    pub mean_ppe_iterations: f64,
    /// Steps taken by this invocation (without those before a restart).
    pub steps_taken: usize,
    /// Wall-clock seconds of this invocation's fluid steps by phase (the solver's timers).
    pub phases: PhaseTimes,
}

/// The output files of a run.
struct Outputs {
    dir: PathBuf,
    pvd: PathBuf,
    frames: Vec<(f64, String)>,
}

impl Outputs {
    fn frame<const D: usize>(&mut self, sim: &Isph<D>) -> Result<()> {
        let name = frame_name(self.frames.len());
        let surface = sim
            .options()
            .free_surface
            .is_some()
            .then(|| sim.free_surface());
        let (p, time, step) = (&sim.particles, sim.time, sim.steps);
        let viscosity = dynamic_viscosity(sim.viscosity(), &sim.rest_density());
        let extra = ExtraFields {
            surface,
            viscosity: Some(&viscosity),
        };
        write_vtp_with(&self.dir.join(&name), p, time, step, extra)?;
        self.frames.push((time, name));
        write_pvd(&self.pvd, &self.frames)
    }

    fn checkpoint<const D: usize>(
        &self,
        case: &Case,
        state: IsphState<D>,
        next: f64,
    ) -> Result<()> {
        write_checkpoint(
            &self.dir.join("checkpoint.bin"),
            &Checkpoint {
                case_name: case.name.clone(),
                state,
                frames: self.frames.iter().map(|f| f.0).collect(),
                next_output: next,
            },
        )
    }
}

/// The apparent dynamic viscosity μ_app = ρ₀,i ν_i of each particle (Pa·s) from the solver's
/// kinematic ones ([`Isph::viscosity`]) and reference densities ([`Isph::rest_density`]).
fn dynamic_viscosity(kinematic: &[f64], density: &[f64]) -> Vec<f64> {
    kinematic
        .iter()
        .zip(density)
        .map(|(nu, r)| r * nu)
        .collect()
}

fn series_columns(case: &Case) -> Vec<String> {
    let mut c: Vec<String> = [
        "time",
        "step",
        "dt",
        "kinetic_energy",
        "fluid_mass",
        "fluid_volume",
        "volume_error",
        "max_speed",
        "ppe_iterations",
        "ppe_residual",
        "max_divergence",
        "density_error",
        "max_viscosity",
        "viscous_iterations",
        "wall_guarded",
        "collided",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if case.open.is_some() {
        c.extend(OPEN_COLUMNS.iter().map(|s| s.to_string()));
    }
    if case.phase_change.is_some() {
        c.push("converted".into());
        c.extend(
            case.fluid_materials
                .iter()
                .map(|(name, _)| format!("mass_{name}")),
        );
    }
    c.extend(probe_columns(&case.probes, case.dimension));
    c
}

/// The `series.csv` columns of a case with an open channel ([`Isph::open_flow_counts`]): the
/// fluid particles between the inlet and outlet planes, the particles in the inlet and outlet
/// buffers, and the particles created at the inlet and deleted at the end of the outlet buffer
/// since the start.
pub const OPEN_COLUMNS: [&str; 5] = [
    "fluid_particles",
    "inlet_particles",
    "outlet_particles",
    "created",
    "deleted",
];

/// One series row: the step report's diagnostics, Σ m of the fluid, its volume and relative
/// volume error (see [`Isph::fluid_volume`]); after a phase change the particles converted
/// and Σ m of each fluid material's particles; the probes.
fn series_row<const D: usize>(
    case: &Case,
    sim: &Isph<D>,
    r: &StepReport,
    stage: Option<&FluidStage>,
) -> Vec<f64> {
    let p = &sim.particles;
    let mass: f64 = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid)
        .map(|i| p.mass[i])
        .sum();
    let (volume, volume0) = sim.fluid_volume();
    let mut row = vec![
        r.time,
        r.step as f64,
        r.dt,
        r.kinetic_energy,
        mass,
        volume,
        volume / volume0 - 1.0,
        r.max_speed,
        r.ppe_iterations as f64,
        r.ppe_residual,
        r.max_divergence,
        r.density_error,
        // The largest apparent dynamic viscosity ρ₀,i ν_i of a fluid particle (Pa·s; with one
        // density ρ₀ times the report's largest ν, to the bit).
        largest_dynamic_viscosity(sim),
        r.viscous_iterations as f64,
        r.wall_guarded as f64,
        r.collided as f64,
    ];
    if let Some(o) = sim.open_flow_counts() {
        row.extend([o.fluid, o.inlet, o.outlet, o.created, o.deleted].map(|n| n as f64));
    }
    if case.phase_change.is_some() {
        row.push(stage.map_or(0.0, |s| s.converted as f64));
        let mut by_material = vec![0.0; case.fluid_materials.len()];
        for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
            if let Some(m) = by_material.get_mut(usize::from(p.material[i])) {
                *m += p.mass[i];
            }
        }
        row.extend(by_material);
    }
    row.extend(sample_probes(
        &case.probes,
        p,
        sim.kernel(),
        &sim.rest_density(),
    ));
    row
}

/// The largest apparent dynamic viscosity ρ₀,i ν_i over the fluid particles (Pa·s), from the
/// solver's kinematic viscosities of the last step and the particles' reference densities.
fn largest_dynamic_viscosity<const D: usize>(sim: &Isph<D>) -> f64 {
    let p = &sim.particles;
    let rest = sim.rest_density();
    (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid)
        .map(|i| rest[i] * sim.viscosity()[i])
        .fold(0.0, f64::max)
}

/// The report of the state before the first step (no step taken yet).
fn initial_report<const D: usize>(sim: &Isph<D>) -> StepReport {
    let p = &sim.particles;
    let (mut ke, mut umax) = (0.0f64, 0.0f64);
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let s = p.velocity[i].norm();
        ke += 0.5 * p.mass[i] * s * s;
        umax = umax.max(s);
    }
    StepReport {
        step: sim.steps,
        time: sim.time,
        dt: 0.0,
        max_speed: umax,
        kinetic_energy: ke,
        max_divergence: 0.0,
        density_error: 0.0,
        ppe_iterations: 0,
        ppe_residual: 0.0,
        surface_particles: 0,
        fallbacks: 0,
        viscous_iterations: 0,
        max_viscosity: (0..p.len())
            .filter(|&i| p.kind[i] == ParticleKind::Fluid)
            .map(|i| sim.viscosity()[i])
            .fold(0.0, f64::max),
        wall_guarded: 0,
        collided: 0,
        phases: Default::default(),
    }
}

fn fmt_point<const D: usize>(x: &SVector<f64, D>) -> String {
    let c: Vec<String> = x.iter().map(|v| format!("{v:.6e}")).collect();
    format!("({})", c.join(", "))
}

/// A problem in the state after a step: a fluid particle with a non-finite position or
/// density, or outside the domain. Names the particle id and position.
fn state_problem<const D: usize>(
    p: &Particles<D>,
    domain: &(SVector<f64, D>, SVector<f64, D>),
) -> Option<String> {
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let x = &p.position[i];
        if x.iter().any(|v| !v.is_finite()) || !p.density[i].is_finite() {
            return Some(format!(
                "non-finite position or density at particle id {} (x = {})",
                p.id[i],
                fmt_point(x)
            ));
        }
        if !crate::case::scene::inside(x, domain) {
            return Some(format!(
                "particle id {} left the domain [{}, {}]: x = {}, |u| = {:.3e} m/s",
                p.id[i],
                fmt_point(&domain.0),
                fmt_point(&domain.1),
                fmt_point(x),
                p.velocity[i].norm()
            ));
        }
    }
    None
}

/// The fastest fluid particle, named in a message when a step fails without one.
fn fastest<const D: usize>(p: &Particles<D>) -> String {
    match p.fastest_fluid() {
        Some(i) => format!(
            "; fastest fluid particle id {} at x = {}, |u| = {:.3e} m/s",
            p.id[i],
            fmt_point(&p.position[i]),
            p.velocity[i].norm()
        ),
        None => String::new(),
    }
}

/// Makes the case's periodic axes periodic over the domain.
pub fn make_periodic<const D: usize>(
    sim: &mut Isph<D>,
    case: &Case,
    domain: &(SVector<f64, D>, SVector<f64, D>),
) -> Result<()> {
    for &k in &case.periodic {
        sim.set_periodic(k, domain.0[k], domain.1[k])?;
    }
    Ok(())
}

/// Moves fluid particles that crossed a periodic axis back by one period (a non-finite
/// coordinate is reported instead).
fn wrap_periodic<const D: usize>(
    p: &mut Particles<D>,
    case: &Case,
    domain: &(SVector<f64, D>, SVector<f64, D>),
) -> Option<String> {
    for &k in &case.periodic {
        let (lo, hi) = (domain.0[k], domain.1[k]);
        let len = hi - lo;
        for i in 0..p.len() {
            let x = &mut p.position[i][k];
            if !x.is_finite() {
                return Some(format!(
                    "non-finite position at particle id {} (x = {})",
                    p.id[i],
                    fmt_point(&p.position[i])
                ));
            }
            if *x < lo || *x >= hi {
                *x = lo + (*x - lo).rem_euclid(len);
                if *x >= hi {
                    *x = lo;
                }
            }
        }
    }
    None
}

/// The contact impulses of each body over a step: linear (N s) and angular about its centre of
/// mass in world axes (N m s; [`crate::rigid::RigidReport`]).
pub type BodyImpulses = (Vec<Vector3<f64>>, Vec<Vector3<f64>>);

/// The solver of a run: ISPH alone, or ISPH with rigid bodies.
#[derive(Debug)]
pub enum Simulation<const D: usize> {
    /// A fluid case.
    Fluid(Box<Isph<D>>),
    /// A case with `[[bodies]]`: the fluid and its bodies.
    Bodies(Box<FluidBodies<D>>),
    /// The fluid stage of a phase change with `remaining = "solid"`: the fluid and the
    /// deforming solids, coupled two-way.
    Solids(Box<FluidSolids<D>>),
}

impl<const D: usize> Simulation<D> {
    /// The solver of `scene` with `options`: [`FluidBodies`] when the scene has bodies (their
    /// particles appended to the scene's as moving wall particles), else [`Isph`]; the case's
    /// periodic axes made periodic, and its open channel opened
    /// ([`Isph::set_open_channel`]: the fluid of the inflow and outflow regions becomes the
    /// inlet and outlet buffers).
    pub fn new(scene: &Scene<D>, options: &IsphOptions<D>, case: &Case) -> Result<Self> {
        Self::with_solids(scene, options, case, &[])
    }

    /// [`Simulation::new`] with deformable `solids` coupled to the fluid ([`FluidSolids`];
    /// none: as [`Simulation::new`]). Solids and rigid bodies together are not supported.
    pub fn with_solids(
        scene: &Scene<D>,
        options: &IsphOptions<D>,
        case: &Case,
        solids: &[Solid<D>],
    ) -> Result<Self> {
        if !solids.is_empty() {
            if scene.bodies.is_some() || scene.open.is_some() {
                return Err(Error::invalid(
                    format!(
                        "{}: a phase change with `remaining = \"solid\"` in a case with [[bodies]] or inflow/outflow regions",
                        case.file.display()
                    ),
                    "`remaining = \"wall\"` there (deforming solids are coupled with a fluid of fixed particles and no rigid bodies)",
                ));
            }
            let mut sim = FluidSolids::new(
                scene.particles.clone(),
                scene.wall_normal.clone(),
                scene.kernel,
                options.clone(),
                solids.to_vec(),
                0,
            )?;
            make_periodic(&mut sim.fluid, case, &scene.domain)?;
            return Ok(Simulation::Solids(Box::new(sim)));
        }
        let mut sim = match &scene.bodies {
            None => {
                let mut sim = Isph::new(scene.particles.clone(), scene.kernel, options.clone())?;
                sim.set_wall_normals(scene.wall_normal.clone())?;
                Simulation::Fluid(Box::new(sim))
            }
            Some(b) => Simulation::Bodies(Box::new(FluidBodies::new(
                scene.particles.clone(),
                scene.wall_normal.clone(),
                scene.kernel,
                options.clone(),
                b.system.clone(),
                b.added_mass.clone(),
            )?)),
        };
        make_periodic(sim.fluid_mut(), case, &scene.domain)?;
        if let Some(channel) = scene.open {
            sim.fluid_mut().set_open_channel(channel)?;
        }
        Ok(sim)
    }

    /// The fluid solver (with the body particles as wall particles).
    pub fn fluid(&self) -> &Isph<D> {
        match self {
            Simulation::Fluid(f) => f,
            Simulation::Bodies(b) => &b.fluid,
            Simulation::Solids(s) => &s.fluid,
        }
    }

    /// The fluid solver, mutably.
    pub fn fluid_mut(&mut self) -> &mut Isph<D> {
        match self {
            Simulation::Fluid(f) => f,
            Simulation::Bodies(b) => &mut b.fluid,
            Simulation::Solids(s) => &mut s.fluid,
        }
    }

    /// The bodies, if any.
    pub fn bodies(&self) -> Option<&FluidBodies<D>> {
        match self {
            Simulation::Bodies(b) => Some(b),
            Simulation::Fluid(_) | Simulation::Solids(_) => None,
        }
    }

    /// One step; with bodies also the contact impulses of each body over it, linear and angular.
    pub fn step(&mut self) -> Result<(StepReport, Option<BodyImpulses>)> {
        match self {
            Simulation::Fluid(f) => Ok((f.step()?, None)),
            Simulation::Bodies(b) => {
                let r = b.step()?;
                Ok((r.fluid, Some((r.bodies.impulse, r.bodies.angular_impulse))))
            }
            Simulation::Solids(s) => Ok((s.step()?, None)),
        }
    }
}

/// A problem with the bodies after a step: a body particle with a non-finite position, or a
/// body outside the domain. Names the body.
fn body_problem<const D: usize>(
    sim: &FluidBodies<D>,
    names: &[String],
    domain: &(SVector<f64, D>, SVector<f64, D>),
) -> Option<String> {
    let p = &sim.fluid.particles;
    for (b, body) in sim.bodies.bodies.iter().enumerate() {
        let x = &body.position;
        let bad = !x.iter().all(|v| v.is_finite())
            || sim
                .body_particles(b)
                .any(|i| !crate::case::scene::inside(&p.position[i], domain));
        if bad {
            return Some(format!(
                "body {b} (`{}`) left the domain [{}, {}] or became non-finite: centre of mass at {}, |V| = {:.3e} m/s",
                names[b],
                fmt_point(&domain.0),
                fmt_point(&domain.1),
                fmt_point(x),
                body.velocity.norm()
            ));
        }
    }
    None
}

/// Runs `case` (`D` = its dimension) to its end time.
pub fn run_dim<const D: usize>(case: &Case, opts: &RunOptions) -> Result<RunSummary> {
    let scene = build_scene::<D>(case).map_err(|p| case_error(&case.file, p))?;
    run_scene(case, scene, opts, None, &[])
}

/// The fluid stage of a case with a phase change: it starts where the solid stage ended, with
/// the failed particles as fluid ([`crate::run::phase_change`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FluidStage {
    /// The time the fluid stage starts at (s): the end of the solid stage.
    pub start_time: f64,
    /// Solid particles that became fluid.
    pub converted: usize,
}

/// Runs `scene` of `case` (its fluid, walls, bodies, open channel) to the case's end time:
/// the time loop of [`run_dim`]; `stage` for the fluid stage of a phase change, with the
/// `solids` that stay solid in it coupled to the fluid (none: the remaining solid is a wall).
pub fn run_scene<const D: usize>(
    case: &Case,
    scene: Scene<D>,
    opts: &RunOptions,
    stage: Option<&FluidStage>,
    solids: &[Solid<D>],
) -> Result<RunSummary> {
    let names: Vec<String> = scene
        .bodies
        .as_ref()
        .map(|b| b.names.clone())
        .unwrap_or_default();
    let with_bodies = scene.bodies.is_some();
    let with_open = scene.open.is_some();
    // Neither a body's state nor the open boundaries (which particles are buffer particles, the
    // ids and counts of the inlet) are in a checkpoint: such a run cannot be continued.
    let unrestartable = [
        (
            with_bodies,
            "[[bodies]]",
            "bodies",
            "cases with bodies (their runs",
        ),
        (
            with_open,
            "inflow and outflow regions",
            "open boundaries",
            "cases with inflow/outflow regions (a checkpoint does not hold the buffers; their runs",
        ),
    ];
    if let Some(r) = &opts.restart {
        for (present, what, without, why) in unrestartable {
            if present {
                return Err(Error::invalid(
                    format!(
                        "--restart {} of a case with {what} ({})",
                        r.display(),
                        case.file.display()
                    ),
                    format!(
                        "a case without {without}: restarting is not supported for {why} write no checkpoint.bin)"
                    ),
                ));
            }
        }
    }
    // After a phase change a checkpoint would not hold the solid stage either.
    let no_checkpoints = with_bodies || with_open || stage.is_some();
    let domain = scene.domain;
    let kernel = scene.kernel;
    let mut options = scene.options.clone();
    let mut sim = Simulation::with_solids(&scene, &options, case, solids)?;
    let free_surface = resolve_free_surface(case, sim.fluid());
    if free_surface != options.free_surface {
        // `auto` found a surface: the solver is built again with the treatment on (its
        // reference densities depend on it).
        options.position_update = crate::case::position_update_for(free_surface.is_some());
        options.wall_pressure = crate::case::wall_pressure_for(free_surface.is_some());
        options.wall_guard = crate::case::wall_guard_for(free_surface.is_some());
        options.free_surface = free_surface;
        sim = Simulation::with_solids(&scene, &options, case, solids)?;
    }
    drop(scene);
    if let Some(st) = stage {
        sim.fluid_mut().time = st.start_time;
    }
    let dir = opts.out.clone().unwrap_or_else(|| case.output_dir.clone());
    std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
        path: dir.clone(),
        source,
    })?;
    let mut out = Outputs {
        pvd: dir.join(format!("{}.pvd", case.name)),
        dir: dir.clone(),
        frames: Vec::new(),
    };
    let columns = series_columns(case);
    let series_path = dir.join("series.csv");
    let interval = case.output_interval;
    let mut next_output;
    let mut series;
    let mut body_csv = None;
    match &opts.restart {
        Some(file) => {
            let c = read_checkpoint::<D>(file)?;
            let fresh = &sim.fluid().particles;
            let restored = &c.state.particles;
            if c.case_name != case.name
                || restored.len() != fresh.len()
                || restored.kind != fresh.kind
                || restored.id != fresh.id
            {
                return Err(Error::invalid(
                    format!(
                        "--restart {}: checkpoint of case `{}` with {} particles",
                        file.display(),
                        c.case_name,
                        restored.len()
                    ),
                    format!(
                        "a checkpoint of this case (`{}`, {} particles of the same kinds)",
                        case.name,
                        fresh.len()
                    ),
                ));
            }
            out.frames = c
                .frames
                .iter()
                .enumerate()
                .map(|(k, &t)| (t, frame_name(k)))
                .collect();
            next_output = c.next_output;
            let mut fluid = Isph::from_state(c.state, kernel, options)?;
            make_periodic(&mut fluid, case, &domain)?;
            sim = Simulation::Fluid(Box::new(fluid));
            write_pvd(&out.pvd, &out.frames)?;
            series = SeriesWriter::resume(&series_path, &columns, sim.fluid().steps)?;
        }
        None => {
            series = SeriesWriter::create(&series_path, &columns)?;
            series.row(&series_row(
                case,
                sim.fluid(),
                &initial_report(sim.fluid()),
                stage,
            ))?;
            if let Some(b) = sim.bodies() {
                let mut w = BodiesWriter::create(&dir.join("bodies.csv"), D, names.clone())?;
                let zero = vec![Vector3::zeros(); names.len()];
                w.rows(
                    b.fluid.time,
                    b.fluid.steps,
                    &b.bodies,
                    &b.forces,
                    (&zero, &zero),
                )?;
                body_csv = Some(w);
            }
            out.frame(sim.fluid())?;
            next_output = interval;
        }
    }
    let n = sim.fluid().particles.len();
    let fl = sim.fluid();
    let mut progress = Progress::new(opts.progress, fl.time, fl.steps, case.end_time, n);
    let with = if with_bodies {
        format!(" ({} rigid bodies; no checkpoints)", names.len())
    } else if with_open {
        " (open channel: inflow and outflow buffers; no checkpoints)".to_string()
    } else {
        String::new()
    };
    progress.line(&format!(
        "{}: {} particles{with}, {}D, to t = {} s; output in {}",
        case.name,
        n,
        D,
        case.end_time,
        dir.display()
    ));
    let start = Instant::now();
    let start_steps = sim.fluid().steps;
    let mut last_checkpoint = Instant::now();
    let mut iterations = 0usize;
    let mut phases = PhaseTimes::default();
    // A relative tolerance, so that a time reached up to rounding (0.1 + 0.1 + 0.1) counts.
    while sim.fluid().time < case.end_time * (1.0 - 1e-12) {
        let good = sim.fluid().state();
        let good_viscosity =
            dynamic_viscosity(sim.fluid().viscosity(), &sim.fluid().rest_density());
        if let Simulation::Solids(s) = &mut sim {
            // The solid stage's gravity ramp goes on for the solids.
            let t = s.fluid.time;
            super::solid::apply_gravity(case, &mut s.solids, t)?;
        }
        let failure = match sim.step() {
            Ok((r, impulses)) => match wrap_periodic(&mut sim.fluid_mut().particles, case, &domain)
                .or_else(|| state_problem(&sim.fluid().particles, &domain))
                .or_else(|| sim.bodies().and_then(|b| body_problem(b, &names, &domain)))
            {
                Some(m) => Some((r.step, r.time, m)),
                None => {
                    iterations += r.ppe_iterations;
                    phases.add(&r.phases);
                    series.row(&series_row(case, sim.fluid(), &r, stage))?;
                    if let (Some(w), Some(b), Some(j)) = (&mut body_csv, sim.bodies(), &impulses) {
                        w.rows(r.time, r.step, &b.bodies, &b.forces, (&j.0, &j.1))?;
                    }
                    let due = sim.fluid().time >= next_output * (1.0 - 1e-12);
                    if due {
                        out.frame(sim.fluid())?;
                        series.flush()?;
                        if let Some(w) = &mut body_csv {
                            w.flush()?;
                        }
                        next_output =
                            ((sim.fluid().time / interval + 1e-9).floor() + 1.0) * interval;
                    }
                    let by_steps = case
                        .checkpoint_steps
                        .is_some_and(|k| sim.fluid().steps as u64 % k == 0);
                    if !no_checkpoints
                        && (by_steps
                            || last_checkpoint.elapsed().as_secs_f64() >= case.checkpoint_seconds)
                    {
                        out.checkpoint(case, sim.fluid().state(), next_output)?;
                        last_checkpoint = Instant::now();
                    }
                    progress.update(&r, due);
                    None
                }
            },
            Err(Error::StepFailed {
                step,
                time,
                message,
            }) => {
                let named = if message.contains("fastest fluid particle") {
                    String::new()
                } else {
                    fastest(&good.particles)
                };
                // The rigid-body contact solver does not know the step number.
                let step = if step == 0 { good.steps + 1 } else { step };
                Some((step, time, format!("{message}{named}")))
            }
            Err(e) => Some((
                good.steps + 1,
                good.time,
                format!("{e}{}", fastest(&good.particles)),
            )),
        };
        if let Some((step, time, message)) = failure {
            progress.finish();
            series.flush()?;
            if let Some(w) = &mut body_csv {
                w.flush()?;
            }
            let vtp = dir.join("last_good.vtp");
            let extra = ExtraFields {
                surface: None,
                viscosity: Some(&good_viscosity),
            };
            write_vtp_with(&vtp, &good.particles, good.time, good.steps, extra)?;
            let (gs, gt) = (good.steps, good.time);
            let written = if no_checkpoints {
                // No checkpoint: it would not hold the bodies' state or the open boundaries.
                format!("{}", vtp.display())
            } else {
                out.checkpoint(case, good, next_output)?;
                format!(
                    "{} and {}",
                    vtp.display(),
                    dir.join("checkpoint.bin").display()
                )
            };
            return Err(Error::StepFailed {
                step,
                time,
                message: format!(
                    "{message}. Last good state (step {gs}, t = {gt:.6e} s) written to {written}"
                ),
            });
        }
    }
    progress.finish();
    let fl = sim.fluid();
    if out.frames.last().map(|f| f.0) != Some(fl.time) {
        out.frame(fl)?;
    }
    series.flush()?;
    if let Some(w) = &mut body_csv {
        w.flush()?;
    }
    if !no_checkpoints {
        out.checkpoint(case, fl.state(), next_output)?;
    }
    let taken = fl.steps - start_steps;
    Ok(RunSummary {
        out: dir,
        steps: fl.steps,
        time: fl.time,
        frames: out.frames.len(),
        particles: n,
        wall_s: start.elapsed().as_secs_f64(),
        mean_ppe_iterations: iterations as f64 / taken.max(1) as f64,
        steps_taken: taken,
        phases,
    })
}

/// The output folder a case would use.
pub fn output_dir(case: &Case, out: Option<&Path>) -> PathBuf {
    out.map_or_else(|| case.output_dir.clone(), Path::to_path_buf)
}
