//! The 2D dam break (collapse of a water column on a dry bed) against Martin & Moyce (1952)
//! and Koshizuka & Oka (1996): a column a wide and 2a high (a = 0.146 m, Martin & Moyce's
//! n² = 2) at the left wall of a tank 4a wide with an open top, released at t = 0 under
//! g = 9.81 m/s²; the surge-front position Z = x/a against T = t·sqrt(2g/a) until the front
//! reaches the far wall (`reference/dambreak_martin_moyce1952.csv`, sources in its header).

use crate::boundary::box_walls;
use crate::case::{ProbeQuantity, ProbeSpec};
use crate::fluid::{
    BandCompletion, FreeSurface, Isph, IsphOptions, PositionUpdate, Shifting, StepReport,
    WallPressure,
};
use crate::kernel::{Kernel, KernelKind};
use crate::linalg::KrylovOptions;
use crate::operators::{GradientModel, LaplacianModel};
use crate::run::probes::sample_probes;
use crate::scene::{ParticleKind, lattice_points};
use crate::{Error, Result};
use nalgebra::SVector;
use serde::Serialize;
use std::time::Instant;

/// The reference front positions (long format: series, T, Z, t_raw, x_raw).
pub const DAMBREAK_REFERENCE: &str = include_str!("../../reference/dambreak_martin_moyce1952.csv");

/// The column width a of Martin & Moyce's n² = 2 experiment as set up by Koshizuka & Oka
/// (1996) (m).
pub const COLUMN_WIDTH: f64 = 0.146;

/// Height of the tank walls in units of a (five times the column). The tip of the run-up jet on
/// the far wall climbs to 7.6 a at 40 across (t ≈ 0.69 s; the surge front meets the wall at
/// ≈ 2.5 m/s, and the thin tip leaves faster): with walls 4a high 15 of 3 200 particles left the
/// tank over them, with 6a 3 (each drifted over the far wall's top, one across the tank and over
/// the near wall).
pub const TANK_HEIGHT: f64 = 10.0;

/// Gravitational acceleration of the benchmark (m/s²).
pub const GRAVITY: f64 = 9.81;

/// The reference series of Martin & Moyce (1952), n² = 2, that the front is scored against.
pub const MARTIN_MOYCE_SERIES: [&str; 3] = [
    "MM1952_n2=2_a=1.125in_pysph",
    "MM1952_n2=2_a=2.25in_pysph",
    "MM1952_lethe",
];

/// Koshizuka & Oka's (1996) own experiment, a second measurement of the same flow.
pub const KOSHIZUKA_OKA_SERIES: &str = "KO1996_experiment_pysph";

/// Koshizuka & Oka's (1996) MPS simulation of the same flow: a published numerical solution
/// of the same (inviscid, gate-free) problem. The simulations of this flow run ahead of the
/// experiments by ≈ 0.3 a (this series scores an RMS of 0.28–0.32 a against the Martin & Moyce
/// points up to T = 3; the release of the column in the experiments is not instantaneous).
pub const KOSHIZUKA_OKA_MPS_SERIES: &str = "KO1996_MPS_pysph";

/// The last reference time T of the score (the acceptance: up to T = 3).
pub const SCORE_UNTIL: f64 = 3.0;

/// One named (T, Z) series of the reference file.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontSeries {
    /// The `series` column.
    pub name: String,
    /// (T, Z) points in file order.
    pub points: Vec<(f64, f64)>,
}

/// The (T, Z) series of the reference CSV (rows without T are skipped: their time axis is not
/// the n² = 2 normalisation, see the file's header).
pub fn reference_fronts() -> Result<Vec<FrontSeries>> {
    let mut out: Vec<FrontSeries> = Vec::new();
    let mut lines = DAMBREAK_REFERENCE
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let header = lines.next().unwrap_or_default();
    if !header.starts_with("series,T,Z") {
        return Err(Error::invalid(
            format!("dam-break reference header `{header}`"),
            "series,T,Z,…",
        ));
    }
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 3 || f[1].is_empty() {
            continue;
        }
        let parse = |s: &str| {
            s.parse::<f64>().map_err(|e| {
                Error::invalid(format!("dam-break reference row `{line}`: {e}"), "numbers")
            })
        };
        let (t, z) = (parse(f[1])?, parse(f[2])?);
        match out.iter_mut().find(|s| s.name == f[0]) {
            Some(s) => s.points.push((t, z)),
            None => out.push(FrontSeries {
                name: f[0].to_string(),
                points: vec![(t, z)],
            }),
        }
    }
    Ok(out)
}

/// Linear interpolation of a series sorted by its first coordinate; `None` outside its range.
pub fn interpolate(points: &[(f64, f64)], t: f64) -> Option<f64> {
    points.windows(2).find_map(|w| {
        let ((t0, z0), (t1, z1)) = (w[0], w[1]);
        (t0 <= t && t <= t1).then(|| {
            if t1 > t0 {
                z0 + (z1 - z0) * (t - t0) / (t1 - t0)
            } else {
                z0
            }
        })
    })
}

/// RMS and largest |Z_ours(T) − Z_ref| over the Martin & Moyce n² = 2 points with
/// 0 < T ≤ `until` that `ours` covers, and the number of such points.
pub fn front_errors(
    ours: &[(f64, f64)],
    reference: &[FrontSeries],
    until: f64,
) -> (f64, f64, usize) {
    front_errors_against(ours, reference, &MARTIN_MOYCE_SERIES, until)
}

/// RMS and largest |Z_ours(T) − Z_ref| over the points with 0 < T ≤ `until` of the reference
/// series named in `names` that `ours` covers, and the number of such points.
pub fn front_errors_against(
    ours: &[(f64, f64)],
    reference: &[FrontSeries],
    names: &[&str],
    until: f64,
) -> (f64, f64, usize) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for s in reference
        .iter()
        .filter(|s| names.contains(&s.name.as_str()))
    {
        for &(t, z) in s.points.iter().filter(|p| p.0 > 0.0 && p.0 <= until) {
            if let Some(zo) = interpolate(ours, t) {
                let e = zo - z;
                sum += e * e;
                max = max.max(e.abs());
                n += 1;
            }
        }
    }
    ((sum / n.max(1) as f64).sqrt(), max, n)
}

/// The scatter of the experiments: the RMS of Koshizuka & Oka's experimental front minus the
/// Martin & Moyce n² = 2 points with 0 < T ≤ `until` (≈ 0.16 a up to T = 3), the yardstick of
/// a simulation's agreement with Martin & Moyce.
pub fn experimental_scatter(reference: &[FrontSeries], until: f64) -> f64 {
    let ko = reference
        .iter()
        .find(|s| s.name == KOSHIZUKA_OKA_SERIES)
        .map(|s| s.points.clone())
        .unwrap_or_default();
    front_errors(&ko, reference, until).0
}

/// Settings of one dam-break run.
#[derive(Debug, Clone)]
pub struct DamBreakConfig {
    /// Fluid particles across the column width a (2·nx up its height).
    pub nx: usize,
    /// Simulated time to run to (s): through the impact on the far wall and the overturning
    /// wave (default 1.5 s, T ≈ 17).
    pub end_time: f64,
    /// Stop when the front reaches the far wall (the front-position part only).
    pub front_only: bool,
    /// CFL number.
    pub cfl: f64,
    /// Density-invariance relaxation α.
    pub alpha: f64,
    /// Free-surface detection.
    pub free_surface: FreeSurface,
    /// Particle shifting.
    pub shifting: Option<Shifting>,
    /// PPE solve settings.
    pub krylov: KrylovOptions,
    /// Laplacian of the PPE and the viscous term.
    pub laplacian: LaplacianModel,
    /// The surface band's completion ([`BandCompletion`]).
    pub band_completion: BandCompletion,
    /// Fluid–fluid particle collisions ([`crate::fluid::FluidCollision`]); on by default, at
    /// 0.8 spacings and e = 0.2 (without them 30 % of the particles are in pairs closer than
    /// Δx/2 after the impact; docs/isph.md, "Free surface").
    pub fluid_collision: Option<crate::fluid::FluidCollision>,
}

impl DamBreakConfig {
    /// Defaults: Wendland C2 at h = 1.5Δx, 2nd-order Laplacian, corrected gradient, α = 0.01,
    /// CFL 0.2, kernel-sum surface detection at 0.95 (0.9 leaves the bottom layer of the thin
    /// surge tongue inside the fluid, and the tongue then runs ahead at ~5 m/s at nx = 40), shifting on, PPE tolerance 10⁻⁶, to
    /// t = 1.5 s (the front reaches the far wall, Z = 4, near T ≈ 3.2 in the experiments,
    /// t ≈ 0.28 s).
    pub fn new(nx: usize) -> Self {
        DamBreakConfig {
            nx,
            end_time: 1.5,
            front_only: false,
            cfl: 0.2,
            alpha: 0.01,
            free_surface: FreeSurface::kernel_sum(0.95),
            shifting: Some(Shifting::default()),
            krylov: KrylovOptions {
                relative_tolerance: 1e-6,
                max_iterations: 5000,
                ..KrylovOptions::default()
            },
            laplacian: LaplacianModel::SecondOrder,
            band_completion: BandCompletion::Hydrostatic,
            fluid_collision: Some(crate::fluid::FluidCollision::default()),
        }
    }
}

/// Result of a dam-break run.
#[derive(Debug, Clone, Serialize)]
pub struct DamBreakResult {
    /// Always `"dambreak"`.
    pub benchmark: &'static str,
    /// Fluid particles across the column width.
    pub nx: usize,
    /// RMS of Z_ours − Z_MM over the Martin & Moyce n² = 2 points with T ≤ 3 (units of a).
    pub front_rms: f64,
    /// Largest |Z_ours − Z_MM| over the same points.
    pub front_max: f64,
    /// Reference points scored.
    pub front_points: usize,
    /// The same RMS for Koshizuka & Oka's experiment (the experimental scatter).
    pub experiment_scatter: f64,
    /// RMS of Z_ours − Z over Koshizuka & Oka's MPS front (T ≤ 3), a published simulation of
    /// the same flow.
    pub front_rms_mps: f64,
    /// Largest relative volume error over the run (see [`Isph::fluid_volume`]).
    pub volume_error_max: f64,
    /// Particles (fluid and wall).
    pub particles: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Steps taken.
    pub steps: usize,
    /// Simulated time (s).
    pub sim_time: f64,
    /// T = t·sqrt(2g/a) reached.
    pub t_end: f64,
    /// Whether the front reached the far wall.
    pub reached_wall: bool,
    /// Largest pressure at the far-wall probe (Pa).
    pub probe_peak: f64,
    /// Time of that peak (s).
    pub probe_peak_time: f64,
    /// The hydrostatic pressure at the probe once the water is at rest, ρ₀ g (a/2 − y_probe)
    /// (the column's area 2a² spread over the tank's width 4a is a depth a/2) (Pa).
    pub probe_hydrostatic: f64,
    /// Largest probe pressure after t = 1 s over [`DamBreakResult::probe_hydrostatic`].
    pub probe_late_peak_ratio: f64,
    /// Largest probe pressure after t = 1 s over the hydrostatic pressure of the water standing
    /// at the far wall at that moment, ρ₀ g (η − y_probe) ([`wall_water_depth`]), or the at-rest
    /// value where that is smaller: how far the late pressure exceeds the weight of the water
    /// above the probe.
    pub probe_late_peak_ratio_local: f64,
    /// Fluid particles outside the tank at the end (x < 0, x > 4a or y < 0; above the open
    /// top counts as inside).
    pub particles_outside: usize,
    /// Why the run stopped before `end_time` after the front had reached the far wall (a
    /// failed step in the impact phase); `None` when it ran to the end.
    pub stopped: Option<String>,
    /// Wall-clock seconds of the time loop.
    pub wall_s: f64,
    /// Mean PPE iterations per step.
    pub mean_ppe_iterations: f64,
    /// (T, Z) after every step, Z = (largest fluid x + Δx/2)/a.
    pub front: Vec<(f64, f64)>,
    /// (T, H) after every step: the residual column height at the left wall, H = (largest y
    /// of the fluid particles within Δx of it + Δx/2)/a.
    pub height: Vec<(f64, f64)>,
    /// (t, p) after every step at the far-wall probe (Pa; 0 while no fluid is within a kernel
    /// support of it).
    pub probe: Vec<(f64, f64)>,
    /// The depth η of the water standing at the far wall at each of `probe`'s times (m,
    /// [`wall_water_depth`]).
    pub wall_depth: Vec<f64>,
}

/// Height of the far-wall pressure probe above the floor, in units of a (the issue's ≈ 0.1 a;
/// Lobovsky et al. 2014 put sensors at H/100 … 8H/30).
pub const PROBE_HEIGHT: f64 = 0.1;

/// The pressure at the far-wall probe x_p = (4a − Δx/2, 0.1 a) (half a spacing in front of the
/// wall, where the first fluid layer sits): the case files' probe, the Shepard average
/// Σ_f V_f W(x_p − x_f) p_f / Σ_f V_f W(x_p − x_f) over the fluid particles within one kernel
/// support ([`sample_probes`]), taken as 0 when there are none (a dry wall).
pub fn probe_pressure(sim: &Isph<2>, dx: f64) -> f64 {
    let probe = ProbeSpec {
        name: "far_wall".into(),
        point: vec![4.0 * COLUMN_WIDTH - 0.5 * dx, PROBE_HEIGHT * COLUMN_WIDTH],
        quantity: ProbeQuantity::Pressure,
    };
    let p = sample_probes(&[probe], &sim.particles, sim.kernel(), &sim.rest_density())[0];
    if p.is_nan() { 0.0 } else { p }
}

/// The depth η of the water standing against the far wall: the fluid particles within 2 Δx of
/// the wall, climbed from the floor while the gap to the next one up is at most 2 Δx (a jet or
/// a splash above a gap is not part of the column), to the top one plus Δx/2; 0 when none is
/// within 1.5 Δx of the floor (a dry wall).
pub fn wall_water_depth(sim: &Isph<2>, dx: f64) -> f64 {
    let p = &sim.particles;
    let wall = 4.0 * COLUMN_WIDTH;
    let mut heights: Vec<f64> = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid && p.position[i][0] > wall - 2.0 * dx)
        .map(|i| p.position[i][1])
        .collect();
    heights.sort_by(f64::total_cmp);
    let Some(&lowest) = heights.first() else {
        return 0.0;
    };
    if lowest > 1.5 * dx {
        return 0.0;
    }
    let mut top = lowest;
    for &y in &heights[1..] {
        if y - top > 2.0 * dx {
            break;
        }
        top = y;
    }
    top + 0.5 * dx
}

/// The hydrostatic pressure ρ₀ g (η − y_probe) at the probe under water standing η deep at the
/// far wall (negative below the probe).
fn standing_hydrostatic(rho_g: f64, depth: f64) -> f64 {
    rho_g * (depth - PROBE_HEIGHT * COLUMN_WIDTH)
}

/// The fluid column [0, a]×[0, 2a] on the lattice (i + ½)Δx, Δx = a/nx, in a tank [0, 4a]×[0,
/// [`TANK_HEIGHT`] a] of wall particles (enough layers for a full support) open at the top; ρ₀ = 1000 kg/m³,
/// ν = 10⁻⁶ m²/s, g = 9.81 m/s² downwards.
pub fn build_dambreak(cfg: &DamBreakConfig) -> Result<Isph<2>> {
    if !(4..=1000).contains(&cfg.nx) {
        return Err(Error::invalid(
            format!("--nx {}", cfg.nx),
            "4 to 1000 particles across the column",
        ));
    }
    let a = COLUMN_WIDTH;
    let dx = a / cfg.nx as f64;
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2)?;
    let layers = (kernel.support_radius() / dx).ceil() as usize;
    let rho0 = 1000.0;
    let mut particles = crate::scene::Particles::<2>::new();
    for x in lattice_points::<2>(
        SVector::from([0.5 * dx, 0.5 * dx]),
        dx,
        [cfg.nx, 2 * cfg.nx],
    ) {
        particles.push(x, ParticleKind::Fluid, dx * dx, rho0);
    }
    let mut normals = vec![SVector::<f64, 2>::zeros(); particles.len()];
    for w in box_walls::<2>(
        SVector::zeros(),
        SVector::from([4.0 * a, TANK_HEIGHT * a]),
        dx,
        layers,
    ) {
        if w.face == (1, true) {
            continue; // open top
        }
        particles.push(w.position, ParticleKind::Wall, dx * dx, rho0);
        normals.push(w.normal);
    }
    let options = IsphOptions {
        density: rho0,
        viscosity: 1e-6,
        gravity: SVector::from([0.0, -GRAVITY]),
        alpha: cfg.alpha,
        gradient: GradientModel::Corrected,
        laplacian: cfg.laplacian,
        krylov: cfg.krylov,
        shifting: cfg.shifting,
        cfl: cfg.cfl,
        // The CFL limit of the shallow-water wave speed sqrt(g 2a): the column starts at rest,
        // where the gravity limit alone (5.9 ms at nx = 40) lets the first steps break the
        // surface up.
        max_dt: cfg.cfl * dx / (GRAVITY * 2.0 * a).sqrt(),
        free_surface: Some(cfg.free_surface),
        position_update: PositionUpdate::Projected,
        wall_pressure: WallPressure::Pairwise,
        wall_guard: Some(crate::fluid::FREE_SURFACE_WALL_GUARD),
        band_completion: cfg.band_completion,
        fluid_collision: cfg.fluid_collision,
        ..IsphOptions::default()
    };
    let mut sim = Isph::new(particles, kernel, options)?;
    sim.set_wall_normals(normals)?;
    Ok(sim)
}

fn front_and_height(sim: &Isph<2>, dx: f64) -> (f64, f64) {
    let p = &sim.particles;
    let (mut x, mut y) = (f64::MIN, 0.0f64);
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let q = p.position[i];
        x = x.max(q[0]);
        if q[0] < dx {
            y = y.max(q[1]);
        }
    }
    ((x + 0.5 * dx) / COLUMN_WIDTH, (y + 0.5 * dx) / COLUMN_WIDTH)
}

/// Runs the dam break to `end_time` (or, with `front_only`, until the front reaches the far
/// wall: the leading particle within Δx of it), records the front until it reaches the far
/// wall and scores it against Martin & Moyce, and samples the far-wall probe every step. `progress` sees every
/// step's report; `snapshot` is called with the solver after the first step at or past each T
/// in `snapshot_times`.
pub fn run_dambreak(
    cfg: &DamBreakConfig,
    snapshot_times: &[f64],
    progress: &mut dyn FnMut(&StepReport),
    snapshot: &mut dyn FnMut(f64, &Isph<2>) -> Result<()>,
) -> Result<(DamBreakResult, Isph<2>)> {
    let reference = reference_fronts()?;
    let mut sim = build_dambreak(cfg)?;
    let a = COLUMN_WIDTH;
    let dx = a / cfg.nx as f64;
    let t_scale = (2.0 * GRAVITY / a).sqrt();
    let fluid_particles = sim
        .particles
        .kind
        .iter()
        .filter(|k| **k == ParticleKind::Fluid)
        .count();
    let (z0, h0) = front_and_height(&sim, dx);
    let mut front = vec![(0.0, z0)];
    let mut height = vec![(0.0, h0)];
    let mut volume_error_max: f64 = 0.0;
    let mut iterations = 0usize;
    let mut next_snapshot = 0usize;
    let far = 4.0 - dx / a;
    let start = Instant::now();
    let mut reached_wall = false;
    let mut probe = vec![(0.0, probe_pressure(&sim, dx))];
    let mut wall_depth = vec![wall_water_depth(&sim, dx)];
    let mut stopped = None;
    while sim.time < cfg.end_time * (1.0 - 1e-12) {
        let r = match sim.step() {
            Ok(r) => r,
            // Past the front phase a failed step ends the run with what was recorded so far.
            Err(e) if reached_wall => {
                stopped = Some(e.to_string());
                break;
            }
            Err(e) => return Err(e),
        };
        progress(&r);
        iterations += r.ppe_iterations;
        let tt = sim.time * t_scale;
        if !reached_wall {
            let (z, h) = front_and_height(&sim, dx);
            front.push((tt, z));
            height.push((tt, h));
            reached_wall = z >= far;
        }
        probe.push((sim.time, probe_pressure(&sim, dx)));
        wall_depth.push(wall_water_depth(&sim, dx));
        let (v, v0) = sim.fluid_volume();
        volume_error_max = volume_error_max.max((v / v0 - 1.0).abs());
        while next_snapshot < snapshot_times.len() && tt >= snapshot_times[next_snapshot] {
            snapshot(snapshot_times[next_snapshot], &sim)?;
            next_snapshot += 1;
        }
        if reached_wall && cfg.front_only {
            break;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let (front_rms, front_max, front_points) = front_errors(&front, &reference, SCORE_UNTIL);
    let (probe_peak_time, probe_peak) = probe
        .iter()
        .copied()
        .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    let probe_hydrostatic = sim.options().density * GRAVITY * (0.5 - PROBE_HEIGHT) * COLUMN_WIDTH;
    let probe_late_peak_ratio = probe
        .iter()
        .filter(|p| p.0 > 1.0)
        .map(|p| p.1)
        .fold(0.0, f64::max)
        / probe_hydrostatic;
    let rho_g = sim.options().density * GRAVITY;
    let probe_late_peak_ratio_local = probe
        .iter()
        .zip(&wall_depth)
        .filter(|(p, _)| p.0 > 1.0)
        .map(|(p, &d)| p.1 / standing_hydrostatic(rho_g, d).max(probe_hydrostatic))
        .fold(0.0, f64::max);
    let result = DamBreakResult {
        benchmark: "dambreak",
        nx: cfg.nx,
        front_rms,
        front_max,
        front_points,
        experiment_scatter: experimental_scatter(&reference, SCORE_UNTIL),
        front_rms_mps: front_errors_against(
            &front,
            &reference,
            &[KOSHIZUKA_OKA_MPS_SERIES],
            SCORE_UNTIL,
        )
        .0,
        volume_error_max,
        particles: sim.particles.len(),
        fluid_particles,
        steps: sim.steps,
        sim_time: sim.time,
        t_end: sim.time * t_scale,
        reached_wall,
        probe_peak,
        probe_peak_time,
        probe_hydrostatic,
        probe_late_peak_ratio,
        probe_late_peak_ratio_local,
        particles_outside: sim
            .particles
            .position
            .iter()
            .zip(&sim.particles.kind)
            .filter(|(x, k)| {
                **k == ParticleKind::Fluid && (x[0] < 0.0 || x[0] > 4.0 * a || x[1] < 0.0)
            })
            .count(),
        stopped,
        wall_s,
        mean_ppe_iterations: iterations as f64 / sim.steps.max(1) as f64,
        front,
        height,
        probe,
        wall_depth,
    };
    Ok((result, sim))
}

/// Writes `front.png` (Z(T) against the reference series) into `dir`.
pub fn plot_front(r: &DamBreakResult, dir: &std::path::Path) -> Result<std::path::PathBuf> {
    use crate::io::plot::{LinearPanel, Marker, Series, draw_linear};
    let reference = reference_fronts()?;
    let mut series = vec![Series {
        label: format!("ryushi ISPH, nx = {} (RMS {:.3} a)", r.nx, r.front_rms),
        points: r.front.clone(),
        color: (214, 39, 40),
        marker: Marker::Square,
        dashed: false,
    }];
    let styles = [
        (
            MARTIN_MOYCE_SERIES[0],
            "Martin & Moyce 1952, a = 1.125 in",
            (0, 0, 0),
            Marker::Circle,
        ),
        (
            MARTIN_MOYCE_SERIES[1],
            "Martin & Moyce 1952, a = 2.25 in",
            (80, 80, 80),
            Marker::Square,
        ),
        (
            MARTIN_MOYCE_SERIES[2],
            "Martin & Moyce 1952 (Lethe)",
            (31, 119, 180),
            Marker::Triangle,
        ),
        (
            KOSHIZUKA_OKA_SERIES,
            "Koshizuka & Oka 1996, experiment",
            (44, 160, 44),
            Marker::Circle,
        ),
        (
            KOSHIZUKA_OKA_MPS_SERIES,
            "Koshizuka & Oka 1996, MPS simulation",
            (148, 103, 189),
            Marker::Triangle,
        ),
    ];
    let t_max = r.t_end.max(1.0);
    for (name, label, color, marker) in styles {
        if let Some(s) = reference.iter().find(|s| s.name == name) {
            series.push(Series {
                label: label.into(),
                points: s.points.iter().copied().filter(|p| p.0 <= t_max).collect(),
                color,
                marker,
                dashed: true,
            });
        }
    }
    let path = dir.join("front.png");
    draw_linear(
        &path,
        &[LinearPanel {
            title: "dam break: surge front".into(),
            x_label: "T = t sqrt(2g/a)".into(),
            y_label: "Z = x/a".into(),
            series,
        }],
        900,
        650,
    )?;
    Ok(path)
}

/// Writes `probe_pressure.png`: the far-wall probe pressure p(t) with the at-rest hydrostatic
/// value and three times it (the bound on late spikes) as reference lines.
pub fn plot_probe(r: &DamBreakResult, dir: &std::path::Path) -> Result<std::path::PathBuf> {
    use crate::io::plot::{LinearPanel, Marker, Series, draw_linear};
    let t_end = r.probe.last().map_or(0.0, |p| p.0);
    let line = |v: f64| vec![(0.0, v), (t_end, v)];
    // ρ₀ g, from the at-rest value ρ₀ g (a/2 − y_probe).
    let rho_g = r.probe_hydrostatic / ((0.5 - PROBE_HEIGHT) * COLUMN_WIDTH);
    let series = vec![
        Series {
            label: format!(
                "ryushi ISPH, nx = {}, probe at y = {} a (peak {:.0} Pa at t = {:.3} s)",
                r.nx, PROBE_HEIGHT, r.probe_peak, r.probe_peak_time
            ),
            points: r.probe.clone(),
            color: (214, 39, 40),
            marker: Marker::Circle,
            dashed: false,
        },
        Series {
            label: format!("hydrostatic at rest, {:.0} Pa", r.probe_hydrostatic),
            points: line(r.probe_hydrostatic),
            color: (31, 119, 180),
            marker: Marker::Circle,
            dashed: false,
        },
        Series {
            label: "3 × hydrostatic".into(),
            points: line(3.0 * r.probe_hydrostatic),
            color: (120, 120, 120),
            marker: Marker::Circle,
            dashed: false,
        },
        Series {
            label: "hydrostatic of the water standing at the wall, ρ₀ g (η − y_probe)".into(),
            points: r
                .probe
                .iter()
                .zip(&r.wall_depth)
                .map(|(p, &d)| (p.0, standing_hydrostatic(rho_g, d).max(0.0)))
                .collect(),
            color: (44, 160, 44),
            marker: Marker::Circle,
            dashed: true,
        },
    ];
    let path = dir.join("probe_pressure.png");
    draw_linear(
        &path,
        &[LinearPanel {
            title: "dam break: pressure on the far wall".into(),
            x_label: "t (s)".into(),
            y_label: "p (Pa)".into(),
            series,
        }],
        1000,
        600,
    )?;
    Ok(path)
}

/// Writes `front.csv` (T, Z, H) and `probe.csv` (t, p, η: the water depth at the far wall)
/// into `dir`.
pub fn write_histories(r: &DamBreakResult, dir: &std::path::Path) -> Result<()> {
    let mut front = String::from("T,Z,H\n");
    for (f, h) in r.front.iter().zip(&r.height) {
        front.push_str(&format!("{},{},{}\n", f.0, f.1, h.1));
    }
    let mut probe = String::from("t,p,wall_depth\n");
    for (p, d) in r.probe.iter().zip(&r.wall_depth) {
        probe.push_str(&format!("{},{},{}\n", p.0, p.1, d));
    }
    for (name, text) in [("front.csv", front), ("probe.csv", probe)] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|source| Error::Io {
            path: path.clone(),
            source,
        })?;
    }
    Ok(())
}

/// Writes `snapshot_T{T}.png`: the fluid particles at the solver's time coloured by pressure
/// over [0, ρ₀ g 2a] (the initial hydrostatic range; walls white, drawn up to a/2 above the
/// highest fluid particle).
pub fn plot_snapshot(
    sim: &Isph<2>,
    t_label: f64,
    dir: &std::path::Path,
) -> Result<std::path::PathBuf> {
    use crate::io::plot::{ParticleField, draw_particle_field};
    let p = &sim.particles;
    let mut pts = Vec::new();
    let mut val = Vec::new();
    let p_max = sim.options().density * GRAVITY * 2.0 * COLUMN_WIDTH;
    // The tank's walls up to half a column width above the highest fluid particle (the
    // tank is taller than the flow ever is at most times).
    let top = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid)
        .map(|i| p.position[i][1])
        .fold(0.0, f64::max)
        + 0.5 * COLUMN_WIDTH;
    for i in 0..p.len() {
        if p.kind[i] == ParticleKind::Wall && p.position[i][1] > top {
            continue;
        }
        pts.push((p.position[i][0], p.position[i][1]));
        val.push(if p.kind[i] == ParticleKind::Wall {
            0.5 * p_max
        } else {
            p.pressure[i]
        });
    }
    let path = dir.join(format!("snapshot_T{t_label}.png"));
    let title = format!(
        "dam break, T = {:.2} (t = {:.3} s): pressure 0 (blue) to {:.0} Pa (red)",
        sim.time * (2.0 * GRAVITY / COLUMN_WIDTH).sqrt(),
        sim.time,
        p_max
    );
    let dx = sim.kernel().h() / 1.5;
    draw_particle_field(
        &path,
        &ParticleField {
            title: &title,
            points: &pts,
            value: &val,
            range: (0.0, p_max),
            size: dx,
            arrows: &[],
        },
        900,
    )?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_has_the_martin_moyce_and_koshizuka_oka_series() {
        let r = reference_fronts().unwrap();
        for name in MARTIN_MOYCE_SERIES.iter().chain([&KOSHIZUKA_OKA_SERIES]) {
            let s = r.iter().find(|s| s.name == *name).expect(name);
            assert!(s.points.windows(2).all(|w| w[0].0 < w[1].0), "{name}");
        }
        // A series scored against itself has no error.
        let mm = &r.iter().find(|s| s.name == MARTIN_MOYCE_SERIES[2]).unwrap();
        let (rms, max, n) = front_errors(&mm.points, &[(*mm).clone()], SCORE_UNTIL);
        assert_eq!((rms, max), (0.0, 0.0));
        assert!(n > 10);
        // The two experiments differ by a tenth to a fifth of a column width.
        let s = experimental_scatter(&r, SCORE_UNTIL);
        assert!(s > 0.1 && s < 0.2, "{s}");
    }
}
