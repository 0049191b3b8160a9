//! The lid-driven cavity against Ghia, Ghia & Shin (1982): unit square, lid speed U = 1,
//! Re = U L / ν, run to a steady state, centreline velocity profiles compared at Ghia's points.

use super::reference::{GHIA_U, GHIA_V, Table};
use crate::boundary::box_walls;
use crate::fluid::{Isph, IsphOptions, PhaseTimes, Shifting, StepReport};
use crate::kernel::{Kernel, KernelKind};
use crate::linalg::KrylovOptions;
use crate::operators::{GradientModel, LaplacianModel};
use crate::scene::{ParticleKind, Particles, lattice_points};
use crate::validate::steady::SteadyWatch;
use crate::{Error, Result};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::Serialize;
use std::time::Instant;

/// Reynolds numbers with reference data in Ghia et al. (1982).
pub const GHIA_RE: [u32; 7] = [100, 400, 1000, 3200, 5000, 7500, 10000];

/// Settings of one cavity run.
#[derive(Debug, Clone)]
pub struct CavityConfig {
    /// Reynolds number U L / ν (one of [`GHIA_RE`]).
    pub re: u32,
    /// Fluid particles per side.
    pub nx: usize,
    /// Laplacian model (PPE and viscous term).
    pub laplacian: LaplacianModel,
    /// Gradient model (∇p, ∇·u*).
    pub gradient: GradientModel,
    /// Kernel and h/Δx.
    pub kernel: KernelKind,
    /// h/Δx.
    pub h_over_dx: f64,
    /// Density-invariance relaxation α.
    pub alpha: f64,
    /// CFL number.
    pub cfl: f64,
    /// Viscous number C_ν of the time-step limit Δt ≤ C_ν h²/ν.
    pub viscous_number: f64,
    /// No-slip in the viscous term by the pairwise linear extrapolation through the wall
    /// (Morris et al. 1997) instead of the Adami et al. (2012) wall velocity.
    pub pairwise_wall_velocity: bool,
    /// Stop at this time even if not steady.
    pub max_time: f64,
    /// Steady when the kinetic energy changes by less than this, relative, per unit time.
    pub steady_tolerance: f64,
    /// PPE solve settings.
    pub krylov: KrylovOptions,
    /// Particle shifting.
    pub shifting: Option<Shifting>,
}

impl CavityConfig {
    /// The default settings for a Reynolds number and resolution: Wendland C2, h = 1.5Δx,
    /// 2nd-order Laplacian and corrected gradient, α = 0.01, CFL 0.3, viscous number 0.25, PPE
    /// tolerance 10⁻⁶, shifting on, and a time limit for the flow to settle (15 at Re ≤ 100,
    /// 40 above).
    pub fn new(re: u32, nx: usize) -> Self {
        CavityConfig {
            re,
            nx,
            laplacian: LaplacianModel::SecondOrder,
            gradient: GradientModel::Corrected,
            kernel: KernelKind::WendlandC2,
            h_over_dx: 1.5,
            alpha: 0.01,
            cfl: 0.3,
            viscous_number: 0.25,
            pairwise_wall_velocity: false,
            max_time: match re {
                0..=100 => 15.0,
                _ => 40.0,
            },
            steady_tolerance: 1e-6,
            krylov: KrylovOptions {
                relative_tolerance: 1e-6,
                max_iterations: 5000,
                ..KrylovOptions::default()
            },
            shifting: Some(Shifting::default()),
        }
    }
}

/// One centreline point: position along the line, our value, Ghia's value.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ProfilePoint {
    /// y (for u on x = 0.5) or x (for v on y = 0.5).
    pub s: f64,
    /// Our velocity component / U.
    pub ours: f64,
    /// Ghia et al. (1982).
    pub ghia: f64,
}

/// Result of a cavity run.
#[derive(Debug, Clone, Serialize)]
pub struct CavityResult {
    /// Always `"cavity"`.
    pub benchmark: &'static str,
    /// Reynolds number.
    pub re: u32,
    /// Fluid particles per side.
    pub nx: usize,
    /// Laplacian model name.
    pub laplacian: &'static str,
    /// Gradient model name.
    pub gradient: &'static str,
    /// RMS of (ours − Ghia)/U for u on x = 0.5 over the 15 interior points.
    pub u_rms: f64,
    /// Largest |ours − Ghia|/U for u.
    pub u_max: f64,
    /// RMS for v on y = 0.5.
    pub v_rms: f64,
    /// Largest for v.
    pub v_max: f64,
    /// Steps taken.
    pub steps: usize,
    /// Simulated time.
    pub sim_time: f64,
    /// Whether the steady criterion was met before the time limit.
    pub steady: bool,
    /// Wall-clock seconds of the time loop.
    pub wall_s: f64,
    /// Particles (fluid and wall).
    pub particles: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Particles × steps / wall seconds.
    pub particle_steps_per_s: f64,
    /// Mean BiCGSTAB iterations per step.
    pub mean_ppe_iterations: f64,
    /// Wall seconds per phase, summed over the run.
    #[serde(skip)]
    pub phases: PhaseTimes,
    /// u on x = 0.5.
    pub u_profile: Vec<ProfilePoint>,
    /// v on y = 0.5.
    pub v_profile: Vec<ProfilePoint>,
}

/// Fluid particles on the lattice (i + ½)Δx of the unit square, three-or-more layers of wall
/// particles around it (enough for a full support), the lid (the top wall above 0 < x < 1)
/// moving at U = 1; ρ₀ = 1, ν = 1/Re.
pub fn build_cavity(cfg: &CavityConfig) -> Result<Isph<2>> {
    if !GHIA_RE.contains(&cfg.re) {
        return Err(Error::invalid(
            format!("--re {}", cfg.re),
            format!("one of Ghia's {GHIA_RE:?}"),
        ));
    }
    if !(10..=2000).contains(&cfg.nx) {
        return Err(Error::invalid(
            format!("--nx {}", cfg.nx),
            "10 to 2000 particles per side",
        ));
    }
    let dx = 1.0 / cfg.nx as f64;
    let kernel = Kernel::new(cfg.kernel, cfg.h_over_dx * dx, 2)?;
    let layers = (kernel.support_radius() / dx).ceil() as usize;
    let mut particles = Particles::<2>::new();
    for x in lattice_points::<2>(SVector::from([0.5 * dx, 0.5 * dx]), dx, [cfg.nx, cfg.nx]) {
        particles.push(x, ParticleKind::Fluid, dx * dx, 1.0);
    }
    let mut normals = vec![SVector::<f64, 2>::zeros(); particles.len()];
    let mut distances = vec![0.0; particles.len()];
    for w in box_walls::<2>(SVector::zeros(), SVector::from([1.0, 1.0]), dx, layers) {
        // Distance from the unit square (to a face, or to the corner point at a corner).
        let nearest = w.position.map(|x| x.clamp(0.0, 1.0));
        distances.push((w.position - nearest).norm());
        let i = particles.push(w.position, ParticleKind::Wall, dx * dx, 1.0);
        // The lid spans 0 < x < 1; the corner blocks belong to the fixed side walls.
        if w.face == (1, true) && w.position[0] > 0.0 && w.position[0] < 1.0 {
            particles.velocity[i] = SVector::from([1.0, 0.0]);
        }
        normals.push(w.normal);
    }
    let options = IsphOptions {
        density: 1.0,
        viscosity: 1.0 / cfg.re as f64,
        gravity: SVector::zeros(),
        alpha: cfg.alpha,
        gradient: cfg.gradient,
        laplacian: cfg.laplacian,
        krylov: cfg.krylov,
        shifting: cfg.shifting,
        cfl: cfg.cfl,
        viscous_number: cfg.viscous_number,
        ..IsphOptions::default()
    };
    let mut sim = Isph::new(particles, kernel, options)?;
    sim.set_wall_normals(normals)?;
    if cfg.pairwise_wall_velocity {
        sim.set_wall_distances(distances)?;
    }
    Ok(sim)
}

/// The polynomial of the kernel-weighted least-squares fit that samples the velocity field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleFit {
    /// 1, x, y: exact for linear fields; where the support is full a smooth field's value
    /// comes out biased by ½ ∂²u/∂s²·⟨d_s²⟩ along each direction s (⟨d_s²⟩ the kernel-weighted
    /// second moment of the particles about the point, a fraction of h²) — in the Re = 1000
    /// cavity at 100 × 100 up to 0.007 U under the lid, where the profile is most curved.
    /// The centreline errors used it until the quadratic fit replaced it.
    Linear,
    /// 1, x, y, x², xy, y²: exact for quadratic fields; the sampling error is O(h³ ∇³u).
    Quadratic,
}

/// Velocity at `points` by a kernel-weighted least-squares fit to the fluid particles within
/// one support radius (exact for linear or quadratic fields, also next to a wall, where the
/// fit is one-sided). A quadratic fit whose normal matrix is singular falls back to the linear
/// one; a point with too few fluid particles for either is NaN.
pub fn sample_velocity(
    sim: &Isph<2>,
    points: &[SVector<f64, 2>],
    fit: SampleFit,
) -> Vec<SVector<f64, 2>> {
    let p = &sim.particles;
    let k = sim.kernel();
    let r = k.support_radius();
    points
        .iter()
        .map(|x0| {
            let mut m = SMatrix::<f64, 6, 6>::zeros();
            let mut b = [SVector::<f64, 6>::zeros(); 2];
            for i in 0..p.len() {
                if p.kind[i] != ParticleKind::Fluid {
                    continue;
                }
                let dist = (p.position[i] - x0).norm();
                if dist >= r {
                    continue;
                }
                // The offset in units of the support radius, for a well-scaled normal matrix.
                let d = (p.position[i] - x0) / r;
                let w = k.w(dist) * p.mass[i];
                let a = SVector::<f64, 6>::from([
                    1.0,
                    d[0],
                    d[1],
                    d[0] * d[0],
                    d[0] * d[1],
                    d[1] * d[1],
                ]);
                m += a * a.transpose() * w;
                for (c, bc) in b.iter_mut().enumerate() {
                    *bc += a * (w * p.velocity[i][c]);
                }
            }
            let quadratic = (fit == SampleFit::Quadratic)
                .then(|| m.try_inverse())
                .flatten()
                .map(|inv| SVector::from([(inv * b[0])[0], (inv * b[1])[0]]));
            quadratic.unwrap_or_else(|| {
                let m3: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
                match m3.try_inverse() {
                    Some(inv) => {
                        let b0: Vector3<f64> = b[0].fixed_rows::<3>(0).into_owned();
                        let b1: Vector3<f64> = b[1].fixed_rows::<3>(0).into_owned();
                        SVector::from([(inv * b0)[0], (inv * b1)[0]])
                    }
                    None => SVector::from([f64::NAN, f64::NAN]),
                }
            })
        })
        .collect()
}

fn ghia_column(text: &str, origin: &str, re: u32) -> Result<(Vec<f64>, Vec<f64>)> {
    let t = Table::parse(text, origin)?;
    let s = t.rows.iter().map(|r| r[0]).collect();
    let v = t.column(&format!("Re{re}")).ok_or_else(|| {
        Error::invalid(
            format!("Re = {re} in {origin}"),
            "a Reynolds number with a column",
        )
    })?;
    Ok((s, v))
}

/// Errors against Ghia over the interior points (walls excluded): (RMS, max).
/// RMS and largest |ours − Ghia| over a profile's interior points (the wall points 0 and 1 are
/// boundary conditions, not results).
pub fn profile_errors(profile: &[ProfilePoint]) -> (f64, f64) {
    let inner: Vec<f64> = profile
        .iter()
        .filter(|p| p.s > 0.0 && p.s < 1.0)
        .map(|p| p.ours - p.ghia)
        .collect();
    let rms = (inner.iter().map(|e| e * e).sum::<f64>() / inner.len() as f64).sqrt();
    (rms, inner.iter().fold(0.0, |m, e| m.max(e.abs())))
}

/// Compares the current state of a cavity simulation with Ghia et al. (1982), the velocity
/// sampled at Ghia's points by the least-squares `fit`.
pub fn compare_with_ghia(
    sim: &Isph<2>,
    re: u32,
    fit: SampleFit,
) -> Result<(Vec<ProfilePoint>, Vec<ProfilePoint>)> {
    let (ys, ug) = ghia_column(GHIA_U, "ghia1982_u_vertical_centerline.csv", re)?;
    let (xs, vg) = ghia_column(GHIA_V, "ghia1982_v_horizontal_centerline.csv", re)?;
    let up: Vec<SVector<f64, 2>> = ys.iter().map(|&y| SVector::from([0.5, y])).collect();
    let vp: Vec<SVector<f64, 2>> = xs.iter().map(|&x| SVector::from([x, 0.5])).collect();
    let us = sample_velocity(sim, &up, fit);
    let vs = sample_velocity(sim, &vp, fit);
    let u = ys
        .iter()
        .zip(&ug)
        .zip(&us)
        .map(|((&s, &g), o)| ProfilePoint {
            s,
            ours: if s >= 1.0 {
                1.0
            } else if s <= 0.0 {
                0.0
            } else {
                o[0]
            },
            ghia: g,
        })
        .collect();
    let v = xs
        .iter()
        .zip(&vg)
        .zip(&vs)
        .map(|((&s, &g), o)| ProfilePoint {
            s,
            ours: if s <= 0.0 || s >= 1.0 { 0.0 } else { o[1] },
            ghia: g,
        })
        .collect();
    Ok((u, v))
}

/// Runs the cavity to a steady state (or the time limit) and compares with Ghia.
/// `progress` sees every step's report.
pub fn run_cavity(
    cfg: &CavityConfig,
    progress: &mut dyn FnMut(&StepReport),
) -> Result<CavityResult> {
    run_cavity_with_state(cfg, progress).map(|(r, _)| r)
}

/// [`run_cavity`], also returning the final simulation state (for plots).
pub fn run_cavity_with_state(
    cfg: &CavityConfig,
    progress: &mut dyn FnMut(&StepReport),
) -> Result<(CavityResult, Isph<2>)> {
    let mut sim = build_cavity(cfg)?;
    let start = Instant::now();
    let mut phases = PhaseTimes::default();
    let mut iterations = 0usize;
    let mut watch = SteadyWatch::new(0.5, cfg.steady_tolerance);
    let mut steady = false;
    while sim.time < cfg.max_time {
        let r = sim.step()?;
        phases.add(&r.phases);
        iterations += r.ppe_iterations;
        progress(&r);
        if watch.steady(sim.time, r.kinetic_energy) {
            steady = true;
            break;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let (u_profile, v_profile) = compare_with_ghia(&sim, cfg.re, SampleFit::Quadratic)?;
    let (u_rms, u_max) = profile_errors(&u_profile);
    let (v_rms, v_max) = profile_errors(&v_profile);
    let n = sim.particles.len();
    let result = CavityResult {
        benchmark: "cavity",
        re: cfg.re,
        nx: cfg.nx,
        laplacian: cfg.laplacian.name(),
        gradient: cfg.gradient.name(),
        u_rms,
        u_max,
        v_rms,
        v_max,
        steps: sim.steps,
        sim_time: sim.time,
        steady,
        wall_s,
        particles: n,
        fluid_particles: cfg.nx * cfg.nx,
        particle_steps_per_s: n as f64 * sim.steps as f64 / wall_s,
        mean_ppe_iterations: iterations as f64 / sim.steps.max(1) as f64,
        phases,
        u_profile,
        v_profile,
    };
    Ok((result, sim))
}

/// Writes `centrelines.png` (u on x = 0.5 and v on y = 0.5 against Ghia's points) and
/// `velocity.png` (particles coloured by |u|/U with velocity arrows) into `dir`.
pub fn plot_cavity(
    sim: &Isph<2>,
    r: &CavityResult,
    dir: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>> {
    use crate::io::plot::{
        LinearPanel, Marker, ParticleField, Series, draw_linear, draw_particle_field,
    };
    let line = |pts: Vec<(f64, f64)>, label: String, color, reference: bool| Series {
        label,
        points: pts,
        color,
        marker: if reference {
            Marker::Circle
        } else {
            Marker::Square
        },
        dashed: reference,
    };
    // Sampled between the first and last fluid layers (Δx/2 from the walls: nearer, the
    // one-sided fit would extrapolate the boundary layer), joined to the walls' own values.
    let half = 0.5 / r.nx as f64;
    let inner: Vec<f64> = (0..=100)
        .map(|k| half + (1.0 - 2.0 * half) * k as f64 / 100.0)
        .collect();
    let ours_u: Vec<(f64, f64)> = {
        let pts: Vec<SVector<f64, 2>> = inner.iter().map(|&y| SVector::from([0.5, y])).collect();
        let sampled = sample_velocity(sim, &pts, SampleFit::Quadratic);
        std::iter::once((0.0, 0.0))
            .chain(sampled.iter().zip(&inner).map(|(u, &y)| (u[0], y)))
            .chain(std::iter::once((1.0, 1.0)))
            .collect()
    };
    let ours_v: Vec<(f64, f64)> = {
        let pts: Vec<SVector<f64, 2>> = inner.iter().map(|&x| SVector::from([x, 0.5])).collect();
        let sampled = sample_velocity(sim, &pts, SampleFit::Quadratic);
        std::iter::once((0.0, 0.0))
            .chain(sampled.iter().zip(&inner).map(|(u, &x)| (x, u[1])))
            .chain(std::iter::once((1.0, 0.0)))
            .collect()
    };
    let label = format!("ryushi, {} × {}, Laplacian {}", r.nx, r.nx, r.laplacian);
    let panels = [
        LinearPanel {
            title: format!("u on x = 0.5, Re = {} (RMS error {:.4})", r.re, r.u_rms),
            x_label: "u / U".into(),
            y_label: "y / L".into(),
            series: vec![
                line(ours_u, label.clone(), (214, 39, 40), false),
                line(
                    r.u_profile.iter().map(|p| (p.ghia, p.s)).collect(),
                    "Ghia et al. (1982)".into(),
                    (0, 0, 0),
                    true,
                ),
            ],
        },
        LinearPanel {
            title: format!("v on y = 0.5, Re = {} (RMS error {:.4})", r.re, r.v_rms),
            x_label: "x / L".into(),
            y_label: "v / U".into(),
            series: vec![
                line(ours_v, label, (214, 39, 40), false),
                line(
                    r.v_profile.iter().map(|p| (p.s, p.ghia)).collect(),
                    "Ghia et al. (1982)".into(),
                    (0, 0, 0),
                    true,
                ),
            ],
        },
    ];
    let profiles = dir.join("centrelines.png");
    draw_linear(&profiles, &panels, 1400, 650)?;
    let p = &sim.particles;
    let fluid: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] == ParticleKind::Fluid)
        .collect();
    let pts: Vec<(f64, f64)> = fluid
        .iter()
        .map(|&i| (p.position[i][0], p.position[i][1]))
        .collect();
    let speed: Vec<f64> = fluid.iter().map(|&i| p.velocity[i].norm()).collect();
    // Arrows on a regular 16 × 16 grid, interpolated like the centreline samples.
    let grid: Vec<SVector<f64, 2>> = (0..16 * 16)
        .map(|k| {
            SVector::from([
                (k % 16) as f64 / 16.0 + 1.0 / 32.0,
                (k / 16) as f64 / 16.0 + 1.0 / 32.0,
            ])
        })
        .collect();
    let arrows: Vec<crate::io::plot::Arrow> = grid
        .iter()
        .zip(sample_velocity(sim, &grid, SampleFit::Quadratic))
        .map(|(x, u)| ((x[0], x[1]), (u[0] / 16.0, u[1] / 16.0)))
        .collect();
    let field = dir.join("velocity.png");
    let title = format!("|u|/U, Re = {}, t = {:.1}", r.re, r.sim_time);
    draw_particle_field(
        &field,
        &ParticleField {
            title: &title,
            points: &pts,
            value: &speed,
            range: (0.0, 1.0),
            size: 1.0 / r.nx as f64,
            arrows: &arrows,
        },
        800,
    )?;
    Ok(vec![profiles, field])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quadratic velocity field u = (1 − 4(1 − y)², x y): the quadratic fit samples it
    /// exactly, in the interior and one-sided under the lid; the linear fit is off — in the
    /// interior by ½ ∂²u/∂y²·⟨d_y²⟩ = −4⟨d_y²⟩ (⟨d_y²⟩ the kernel's second moment, a fraction of
    /// h²), one-sided under the lid by an extrapolation error of the same order.
    #[test]
    fn the_quadratic_fit_samples_a_quadratic_field_exactly_also_under_the_lid() {
        let cfg = CavityConfig::new(100, 20);
        let mut sim = build_cavity(&cfg).unwrap();
        let field =
            |x: &SVector<f64, 2>| SVector::from([1.0 - 4.0 * (1.0 - x[1]).powi(2), x[0] * x[1]]);
        for i in 0..sim.particles.len() {
            let x = sim.particles.position[i];
            sim.particles.velocity[i] = field(&x);
        }
        let points = [
            SVector::from([0.5, 0.5]),
            SVector::from([0.5, 0.9766]),
            SVector::from([0.9688, 0.5]),
        ];
        let quadratic = sample_velocity(&sim, &points, SampleFit::Quadratic);
        let linear = sample_velocity(&sim, &points, SampleFit::Linear);
        let h2 = sim.kernel().h().powi(2);
        for ((x, q), l) in points.iter().zip(&quadratic).zip(&linear) {
            let exact = field(x);
            assert!(
                (q - exact).norm() < 1e-10,
                "quadratic at {x:?}: {q:?} vs {exact:?}"
            );
            let bias = exact[0] - l[0];
            assert!(
                bias.abs() > 0.1 * h2 && bias.abs() < 4.0 * h2,
                "linear-fit bias at {x:?}: {bias:e} (h² = {h2:e})"
            );
        }
        // In the full support of the centre the bias has the sign of −∂²u/∂y².
        assert!(field(&points[0])[0] > linear[0][0]);
    }
}
