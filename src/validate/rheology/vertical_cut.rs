//! The stability of a vertical cut in a purely cohesive soil (issue 9): a TLSPH block of
//! Mohr–Coulomb soil with φ = 0 (cohesion c, unit weight γ = ρg) on a rough rigid base, with a
//! vertical free face of height H, loaded by its own weight. Limit analysis puts the critical
//! height of such a cut at H_c = N c/γ with the stability number N between Pastor's (1978) lower
//! bound 3.64 and the upper bound 3.83 of a circular slip through the toe (Taylor 1948; Chen 1975,
//! *Limit Analysis and Soil Plasticity*, §10); 3.83 is the textbook value.
//!
//! The set-up, in plane strain per metre: soil x ∈ [0, L], y ∈ [0, H] with the face at x = L and
//! L = `behind` · H; a plane of symmetry at x = 0 (a smooth back wall: mirror particles); below
//! y = 0 clamped particles a kernel support deep that run a kernel support past the face (the
//! rigid base, rough; the soil's toe has full support). Gravity is ramped on smoothly over
//! `ramp_transits` P-wave transit times H/c_p and then held for `hold` · sqrt(H/g) (≈ 100
//! transit times). A perfectly plastic cut above its critical height forms a mechanism that keeps
//! moving under the constant load; one below it comes to rest with a displacement of order γH²/E
//! (≈ 0.005 H at H = 5 c/γ with E = 1000 c) once gravity stops growing. So the cut *fails* when
//! the crest (the top-face particles within 0.1 H of the face) moves outwards under full gravity
//! by more than it did while gravity was ramped on, or by more than `fail_displacement` · H in
//! all (the run stops there, before the total-Lagrangian reference is distorted), and *stands*
//! otherwise.
//!
//! The TLSPH body runs without hourglass control (α_HG = 0): its stiffness is E, and it resists
//! the non-affine motion across a shear band as if it were elastic — with α_HG = 1 a 5 c/γ cut
//! at 12 particles across H stood (crest displacement 0.018 H, at rest); Kelvin–Voigt damping
//! ζ = 0.05 keeps the ramp quasi-static.

use crate::Result;
use crate::fluid::rheology::{Regularisation, Rheology, ViscosityModel};
use crate::fluid::{Isph, StepReport};
use crate::kernel::{Kernel, KernelKind};
use crate::scene::{ParticleKind, lattice_points};
use crate::solid::{
    DpMatching, Elastic, FailureMeasure, MohrCoulomb, Platen, PlatenContact, Solid, SolidGradient,
    SolidMaterial, SolidOptions, smooth_ramp, solid_to_fluid,
};
use nalgebra::{SVector, Vector2};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// The textbook stability number of a vertical cut in a φ = 0 soil: H_c = 3.83 c/γ (Taylor 1948,
/// the toe circle; Chen 1975's upper bound).
pub const CRITICAL_STABILITY_NUMBER: f64 = 3.83;

/// Pastor's (1978) lower bound of the same stability number, 3.64: the exact value lies between
/// this and [`CRITICAL_STABILITY_NUMBER`].
pub const LOWER_BOUND_STABILITY_NUMBER: f64 = 3.64;

/// The tolerance on the critical height found by the sweep (15 % of 3.8 c/γ).
pub const CUT_TOLERANCE: f64 = 0.15;

/// Soil, resolution and loading of the vertical-cut runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutConfig {
    /// Particles across the cut's height H.
    pub per_height: usize,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Density ρ (kg/m³); γ = ρ g.
    pub density: f64,
    /// Gravity g (m/s²).
    pub gravity: f64,
    /// Young's modulus over the cohesion, E/c (stiff: elastic displacements ≪ H).
    pub stiffness: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Length of soil behind the face over H.
    pub behind: f64,
    /// Gravity ramp time in P-wave transit times H/c_p.
    pub ramp_transits: f64,
    /// Time under full gravity after the ramp, in units of sqrt(H/g).
    pub hold: f64,
    /// Crest displacement over H that counts as failure.
    pub fail_displacement: f64,
    /// Kelvin–Voigt damping ζ of the TLSPH body (damps the elastic ringing of the ramp).
    pub viscosity: f64,
    /// Hourglass coefficient α_HG of the TLSPH body.
    pub hourglass: f64,
}

impl Default for CutConfig {
    fn default() -> Self {
        CutConfig {
            per_height: 20,
            cohesion: 1e4,
            density: 2000.0,
            gravity: 9.81,
            stiffness: 1000.0,
            poisson: 0.3,
            behind: 2.5,
            ramp_transits: 60.0,
            hold: 8.0,
            fail_displacement: 0.05,
            viscosity: 0.05,
            hourglass: 0.0,
        }
    }
}

impl CutConfig {
    /// The soil: Mohr–Coulomb with φ = ψ = 0 (the plane-strain Drucker–Prager match is then
    /// von Mises with k = c, Tresca's limit state in plane strain) and no tension cut-off.
    pub fn material(&self) -> MohrCoulomb {
        MohrCoulomb {
            elastic: Elastic {
                density: self.density,
                young: self.stiffness * self.cohesion,
                poisson: self.poisson,
            },
            cohesion: self.cohesion,
            friction_angle: 0.0,
            dilatancy_angle: 0.0,
            tension_cutoff: f64::INFINITY,
            brittle: false,
            matching: DpMatching::PlaneStrain,
        }
    }

    /// c/γ (m): the unit of the cut's height.
    pub fn length_unit(&self) -> f64 {
        self.cohesion / (self.density * self.gravity)
    }

    fn check(&self) -> Result<()> {
        let positive = [
            ("cohesion", self.cohesion),
            ("density", self.density),
            ("gravity", self.gravity),
            ("E/c", self.stiffness),
            ("soil length behind the face", self.behind),
            ("gravity ramp", self.ramp_transits),
            ("hold time", self.hold),
            ("failure displacement", self.fail_displacement),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(crate::Error::invalid(
                format!("vertical cut {name} {v}"),
                "a positive finite value",
            ));
        }
        if self.per_height < 6 {
            return Err(crate::Error::invalid(
                format!(
                    "vertical cut with {} particles across its height",
                    self.per_height
                ),
                "at least 6",
            ));
        }
        Ok(())
    }
}

/// One cut: its height and what it did.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CutOutcome {
    /// Height H in units of c/γ.
    pub height: f64,
    /// Whether the cut failed: the crest moved out under full gravity by more than while
    /// gravity was ramped on, or by more than the failure displacement in all.
    pub failed: bool,
    /// Outward crest displacement over H at the end of the run (at failure, or after the hold).
    pub crest_displacement: f64,
    /// Crest displacement over H when gravity reached its full value (the end of the ramp; the
    /// final one if it failed before).
    pub crest_at_full_gravity: f64,
    /// Fraction of the soil (not the base) with plastic strain at the end.
    pub yielded_fraction: f64,
    /// Largest accumulated equivalent plastic strain.
    pub max_plastic_strain: f64,
    /// Simulated time at the end (s).
    pub sim_time: f64,
    /// Time steps taken.
    pub steps: usize,
    /// Soil and base particles.
    pub particles: usize,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

impl CutOutcome {
    /// "fails" or "stands".
    pub fn verdict(&self) -> &'static str {
        if self.failed { "fails" } else { "stands" }
    }
}

/// Runs one cut of height `height` · c/γ; returns its outcome and the body at the end.
pub fn run_cut(cfg: &CutConfig, height: f64) -> Result<(CutOutcome, Solid<2>)> {
    cfg.check()?;
    if !(height.is_finite() && height > 0.0) {
        return Err(crate::Error::invalid(
            format!("vertical cut height {height} c/γ"),
            "a positive height",
        ));
    }
    let start = Instant::now();
    let h_cut = height * cfg.length_unit();
    let dx = h_cut / cfg.per_height as f64;
    let along = (cfg.behind * cfg.per_height as f64).round() as usize;
    let length = along as f64 * dx;
    let options = SolidOptions::<2> {
        gradient: SolidGradient::Corrected,
        cfl: 0.3,
        viscosity: cfg.viscosity,
        hourglass: cfg.hourglass,
        ..SolidOptions::default()
    };
    // The base: clamped rows a kernel support deep, running a support past the face.
    let support = 2.0 * options.smoothing_ratio * dx;
    let layers = (support / dx).ceil() as usize;
    let mut position = lattice_points::<2>(
        Vector2::new(0.5 * dx, 0.5 * dx),
        dx,
        [along, cfg.per_height],
    );
    let soil = position.len();
    position.extend(lattice_points::<2>(
        Vector2::new(0.5 * dx, 0.5 * dx - layers as f64 * dx),
        dx,
        [along + layers, layers],
    ));
    let material = cfg.material();
    let mut body = Solid::new(position, dx, SolidMaterial::MohrCoulomb(material), options)?;
    body.clamp(|i, _| i >= soil);
    body.add_platen(Platen {
        normal: Vector2::new(1.0, 0.0),
        point: Vector2::zeros(),
        velocity: Vector2::zeros(),
        start: 0.0,
        ramp: 0.0,
        offset: 0.5 * dx,
        contact: PlatenContact::Symmetric,
    })?;
    let crest: Vec<usize> = (0..soil)
        .filter(|&i| {
            let x = body.reference().position[i];
            x[1] > h_cut - dx && x[0] > length - 0.1 * h_cut
        })
        .collect();
    let crest_displacement = |b: &Solid<2>| {
        crest
            .iter()
            .map(|&i| b.position[i][0] - b.reference().position[i][0])
            .sum::<f64>()
            / (crest.len() as f64 * h_cut)
    };
    let ramp = cfg.ramp_transits * h_cut / material.elastic.p_wave_speed();
    let end = ramp + cfg.hold * (h_cut / cfg.gravity).sqrt();
    let mut at_full = None;
    let mut failed = false;
    while body.time() < end {
        let g = cfg.gravity * smooth_ramp(body.time() / ramp);
        body.set_gravity(SVector::from([0.0, -g]))?;
        body.step()?;
        let d = crest_displacement(&body);
        if at_full.is_none() && body.time() >= ramp {
            at_full = Some(d);
        }
        if d > cfg.fail_displacement {
            failed = true;
            break;
        }
    }
    let d = crest_displacement(&body);
    if let Some(full) = at_full {
        failed |= d - full > full;
    }
    let states = &body.material_state()[..soil];
    let yielded = states.iter().filter(|s| s.plastic_strain > 0.0).count();
    let outcome = CutOutcome {
        height,
        failed,
        crest_displacement: d,
        crest_at_full_gravity: at_full.unwrap_or(d),
        yielded_fraction: yielded as f64 / soil as f64,
        max_plastic_strain: states.iter().map(|s| s.plastic_strain).fold(0.0, f64::max),
        sim_time: body.time(),
        steps: body.steps(),
        particles: body.len(),
        wall_s: start.elapsed().as_secs_f64(),
    };
    Ok((outcome, body))
}

/// A sweep of cut heights: the runs in the order made and the bracket of the critical height.
#[derive(Debug, Clone, Serialize)]
pub struct CutSweep {
    /// Every run.
    pub runs: Vec<CutOutcome>,
    /// The highest height that stood and the lowest that failed (c/γ).
    pub bracket: (f64, f64),
    /// The critical height: the middle of the bracket (c/γ).
    pub critical: f64,
}

/// Runs the cut at `low` and `high` (c/γ), then bisects the bracket `bisections` times; the
/// critical height is the middle of the final bracket. If `low` fails or `high` stands the
/// bracket is left as found (the critical height is then outside [low, high]) and reported as
/// such: bracket (low, low) or (high, high). Returns the sweep and the body of the `high` cut at
/// its end (what flows after a phase change).
pub fn sweep_cut(
    cfg: &CutConfig,
    low: f64,
    high: f64,
    bisections: usize,
    progress: &mut dyn FnMut(&CutOutcome),
) -> Result<(CutSweep, Solid<2>)> {
    let mut runs = Vec::new();
    let mut run = |h: f64, runs: &mut Vec<CutOutcome>| -> Result<(bool, Solid<2>)> {
        let (o, b) = run_cut(cfg, h)?;
        progress(&o);
        runs.push(o);
        Ok((o.failed, b))
    };
    let (low_fails, _) = run(low, &mut runs)?;
    let (high_fails, high_body) = run(high, &mut runs)?;
    let bracket = if low_fails {
        (low, low)
    } else if !high_fails {
        (high, high)
    } else {
        let (mut a, mut b) = (low, high);
        for _ in 0..bisections {
            let m = 0.5 * (a + b);
            if run(m, &mut runs)?.0 {
                b = m;
            } else {
                a = m;
            }
        }
        (a, b)
    };
    Ok((
        CutSweep {
            runs,
            bracket,
            critical: 0.5 * (bracket.0 + bracket.1),
        },
        high_body,
    ))
}

/// The flow of a failed cut after its phase change (NOTES §5.4): the failed soil as a
/// Mohr–Coulomb viscoplastic fluid with the solid's cohesion and friction angle, the rest of
/// the body frozen as its wall, a floor in front of the cut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutFlowConfig {
    /// Plastic strain ε̄ᵖ at which a solid particle changes phase.
    pub plastic_strain: f64,
    /// A solid particle moving at this fraction of the fastest one also changes phase: it is
    /// part of the failing mechanism ([`FailureMeasure::Mechanism`]).
    pub moving: f64,
    /// Viscosity of the yielded soil μ_p (Pa·s).
    pub plastic_viscosity: f64,
    /// Papanastasiou growth exponent m (s) of the yield stress.
    pub exponent: f64,
    /// Cap of the apparent viscosity (Pa·s).
    pub max_viscosity: f64,
    /// Longest flow, in sqrt(H/g).
    pub max_time: f64,
    /// The flow has stopped when its largest speed stays below this fraction of sqrt(gH) for
    /// 0.5 sqrt(H/g).
    pub rest_speed: f64,
    /// Length of the floor in front of the face, in H.
    pub floor: f64,
}

impl Default for CutFlowConfig {
    fn default() -> Self {
        CutFlowConfig {
            plastic_strain: 0.01,
            moving: 0.25,
            plastic_viscosity: 10.0,
            exponent: 100.0,
            max_viscosity: 1e6,
            max_time: 48.0,
            rest_speed: 0.01,
            floor: 3.0,
        }
    }
}

/// What the failed soil did after its phase change.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct CutFlowOutcome {
    /// Solid particles that became fluid.
    pub converted: usize,
    /// Solid particles frozen as walls (the remaining soil and the base).
    pub frozen: usize,
    /// Largest relative difference between the mass of the fluid and the solid mass it came
    /// from, over the flow (round-off: particles keep their masses).
    pub mass_error: f64,
    /// Run-out: the furthest fluid particle beyond the face at the end, over H.
    pub runout: f64,
    /// Largest fluid speed at the end over sqrt(gH).
    pub final_speed: f64,
    /// Whether the flow came to rest before the time limit.
    pub stopped: bool,
    /// Simulated time of the flow (s).
    pub sim_time: f64,
    /// Steps of the flow.
    pub steps: usize,
    /// Wall-clock seconds of the flow.
    pub wall_s: f64,
}

/// Converts the failed particles of the cut `body` (height `height` c/γ, run by [`run_cut`]
/// with `cfg`) into fluid and lets them flow (ISPH, free surface, implicit viscosity) until
/// they stop or `flow.max_time` passes.
pub fn flow_after_failure(
    cfg: &CutConfig,
    flow: &CutFlowConfig,
    height: f64,
    body: &Solid<2>,
    progress: &mut dyn FnMut(&Isph<2>, &StepReport),
) -> Result<(CutFlowOutcome, Isph<2>)> {
    let start = Instant::now();
    let h_cut = height * cfg.length_unit();
    let dx = h_cut / cfg.per_height as f64;
    let fastest = body.velocity.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let failure = FailureMeasure::Mechanism {
        plastic_strain: flow.plastic_strain,
        speed: flow.moving * fastest,
    };
    let changed = solid_to_fluid(body, &failure, 0);
    let solid_mass: f64 = changed.particles.mass[..changed.fluid].iter().sum();
    let mut particles = changed.particles;
    // The floor in front of the cut: wall rows under y = 0 from where the solid's base ends.
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2)?;
    let layers = (kernel.support_radius() / dx).ceil() as usize;
    let base_end = body
        .reference()
        .position
        .iter()
        .take(body.len())
        .map(|x| x[0])
        .fold(0.0, f64::max)
        + 0.5 * dx;
    let floor = (flow.floor * h_cut / dx).round() as usize;
    let rho = cfg.density;
    for x in lattice_points::<2>(
        Vector2::new(base_end + 0.5 * dx, 0.5 * dx - layers as f64 * dx),
        dx,
        [floor, layers],
    ) {
        particles.push(x, ParticleKind::Wall, dx * dx, rho);
    }
    let model = ViscosityModel {
        rheology: Rheology::MohrCoulomb {
            cohesion: cfg.cohesion,
            friction_angle: cfg.material().friction_angle,
            plastic_viscosity: flow.plastic_viscosity,
            regularisation: Regularisation::Papanastasiou {
                exponent: flow.exponent,
            },
        },
        max_viscosity: flow.max_viscosity,
    };
    let speed = (2.0 * cfg.gravity * h_cut).sqrt();
    let options = super::viscoplastic_flow_options(rho, cfg.gravity, dx, speed, model);
    let mut sim = Isph::new(particles, kernel, options)?;
    let t_unit = (h_cut / cfg.gravity).sqrt();
    let rest = flow.rest_speed * (cfg.gravity * h_cut).sqrt();
    let mut mass_error: f64 = 0.0;
    let mut stopped = false;
    let mut rest = super::RestDetector::new(rest, 0.5 * t_unit, t_unit);
    let mut last_speed = 0.0;
    while sim.time < flow.max_time * t_unit {
        let r = sim.step()?;
        progress(&sim, &r);
        let p = &sim.particles;
        let fluid_mass: f64 = (0..p.len())
            .filter(|&i| p.kind[i] == ParticleKind::Fluid)
            .map(|i| p.mass[i])
            .sum();
        mass_error = mass_error.max((fluid_mass / solid_mass - 1.0).abs());
        last_speed = r.max_speed;
        if rest.at_rest(sim.time, r.max_speed) {
            stopped = true;
            break;
        }
    }
    let face = (cfg.behind * cfg.per_height as f64).round() * dx;
    let p = &sim.particles;
    let front = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid)
        .map(|i| p.position[i][0])
        .fold(f64::NEG_INFINITY, f64::max);
    let outcome = CutFlowOutcome {
        converted: changed.fluid,
        frozen: body.len() - changed.fluid,
        mass_error,
        runout: ((front + 0.5 * dx - face) / h_cut).max(0.0),
        final_speed: last_speed / (cfg.gravity * h_cut).sqrt(),
        stopped,
        sim_time: sim.time,
        steps: sim.steps,
        wall_s: start.elapsed().as_secs_f64(),
    };
    Ok((outcome, sim))
}

/// The vertical-cut benchmark: the height sweep and the flow of the highest cut after its
/// phase change.
#[derive(Debug, Clone, Serialize)]
pub struct CutReport {
    /// Always `"vertical_cut"`.
    pub name: &'static str,
    /// The critical height from the sweep (c/γ).
    pub measured: f64,
    /// The textbook critical height [`CRITICAL_STABILITY_NUMBER`] (c/γ).
    pub expected: f64,
    /// Relative difference of the two.
    pub error: f64,
    /// Whether the lowest height of the sweep stood.
    pub stands_at_low: bool,
    /// Whether the highest height of the sweep failed.
    pub fails_at_high: bool,
    /// Particles across H.
    pub per_height: usize,
    /// The sweep.
    pub sweep: CutSweep,
    /// The flow of the highest cut after its phase change (if it failed).
    pub flow: Option<CutFlowOutcome>,
}

impl CutReport {
    /// Whether the criteria hold: the lowest cut stands, the highest fails and the
    /// critical height is within [`CUT_TOLERANCE`] of the textbook value.
    pub fn passes(&self) -> bool {
        self.stands_at_low && self.fails_at_high && self.error.abs() <= CUT_TOLERANCE
    }
}

/// Runs [`sweep_cut`] between `low` and `high` (c/γ) with `bisections`, then lets the highest
/// cut flow after its phase change ([`flow_after_failure`]) if it failed; with `out`, writes
/// `vertical_cut_failure.png` (the highest cut when it failed, coloured by plastic strain),
/// `vertical_cut_flow.png` (its deposit: fluid by speed, walls grey) and `vertical_cut_sweep.csv`
/// there.
pub fn run_vertical_cut(
    cfg: &CutConfig,
    flow: &CutFlowConfig,
    (low, high, bisections): (f64, f64, usize),
    out: Option<&Path>,
    progress: &mut dyn FnMut(String),
) -> Result<CutReport> {
    let (sweep, body) = sweep_cut(cfg, low, high, bisections, &mut |o| {
        progress(format!(
            "vertical cut H = {:.4} c/γ: {}, crest displacement {:.4} H ({:.4} H at full gravity), {:.0} % yielded, {} steps, {:.1} s",
            o.height,
            o.verdict(),
            o.crest_displacement,
            o.crest_at_full_gravity,
            100.0 * o.yielded_fraction,
            o.steps,
            o.wall_s
        ))
    })?;
    let fails_at_high = sweep.runs.get(1).is_some_and(|o| o.failed);
    let stands_at_low = sweep.runs.first().is_some_and(|o| !o.failed);
    let mut flow_outcome = None;
    if fails_at_high {
        let outcome = sweep.runs[1];
        let mut next = 0.0;
        let t_unit = (high * cfg.length_unit() / cfg.gravity).sqrt();
        let (f, sim) = flow_after_failure(cfg, flow, high, &body, &mut |sim, r| {
            if sim.time >= next {
                next += 0.5 * t_unit;
                progress(format!(
                    "vertical cut H = {high} c/γ after the phase change: t = {:.3} s, max |u| = {:.4} m/s, viscous iterations {}",
                    sim.time, r.max_speed, r.viscous_iterations
                ));
            }
        })?;
        if let Some(dir) = out {
            write_cut_plots(cfg, &outcome, &body, &f, &sim, dir)?;
        }
        flow_outcome = Some(f);
    }
    if let Some(dir) = out {
        let path = dir.join("vertical_cut_sweep.csv");
        let mut text = String::from(
            "height_c_over_gamma,failed,crest_displacement_over_h,crest_at_full_gravity_over_h,yielded_fraction,max_plastic_strain,steps\n",
        );
        for o in &sweep.runs {
            text.push_str(&format!(
                "{},{},{:.6e},{:.6e},{:.4},{:.4e},{}\n",
                o.height,
                o.failed,
                o.crest_displacement,
                o.crest_at_full_gravity,
                o.yielded_fraction,
                o.max_plastic_strain,
                o.steps
            ));
        }
        std::fs::write(&path, text).map_err(|source| crate::Error::Io { path, source })?;
    }
    Ok(CutReport {
        name: "vertical_cut",
        measured: sweep.critical,
        expected: CRITICAL_STABILITY_NUMBER,
        error: sweep.critical / CRITICAL_STABILITY_NUMBER - 1.0,
        stands_at_low,
        fails_at_high,
        per_height: cfg.per_height,
        sweep,
        flow: flow_outcome,
    })
}

fn write_cut_plots(
    cfg: &CutConfig,
    failed: &CutOutcome,
    body: &Solid<2>,
    flow: &CutFlowOutcome,
    sim: &Isph<2>,
    out: &Path,
) -> Result<()> {
    use crate::io::plot::{ParticleField, draw_particle_field};
    let dx = failed.height * cfg.length_unit() / cfg.per_height as f64;
    let points: Vec<(f64, f64)> = body.position.iter().map(|x| (x[0], x[1])).collect();
    let strain: Vec<f64> = body
        .material_state()
        .iter()
        .take(body.len())
        .map(|s| s.plastic_strain)
        .collect();
    draw_particle_field(
        &out.join("vertical_cut_failure.png"),
        &ParticleField {
            title: &format!(
                "vertical cut H = {} c/γ at failure (t = {:.2} s, crest {:.3} H out): plastic strain 0–0.1",
                failed.height, failed.sim_time, failed.crest_displacement
            ),
            points: &points,
            value: &strain,
            range: (0.0, 0.1),
            size: dx,
            arrows: &[],
        },
        1000,
    )?;
    let p = &sim.particles;
    let h_cut = failed.height * cfg.length_unit();
    let reach = (cfg.behind + flow.runout + 0.5) * h_cut;
    let (mut points, mut value) = (Vec::new(), Vec::new());
    for i in (0..p.len()).filter(|&i| p.position[i][0] <= reach) {
        points.push((p.position[i][0], p.position[i][1]));
        value.push(if p.kind[i] == ParticleKind::Fluid {
            1.0
        } else {
            0.0
        });
    }
    draw_particle_field(
        &out.join("vertical_cut_flow.png"),
        &ParticleField {
            title: &format!(
                "after the phase change: {} particles flowed (red), {} frozen (blue); t = {:.2} s, run-out {:.2} H",
                flow.converted, flow.frozen, flow.sim_time, flow.runout
            ),
            points: &points,
            value: &value,
            range: (0.0, 1.0),
            size: dx,
            arrows: &[],
        },
        1000,
    )?;
    Ok(())
}
