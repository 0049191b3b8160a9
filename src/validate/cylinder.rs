//! `ryushi validate cylinder` (issue 6): 2D flow past a fixed circular cylinder of diameter D in
//! a uniform stream U through an open channel (inflow buffer upstream, outflow buffer
//! downstream, periodic across), Re = U D/ν. Reports the mean drag coefficient
//! C_D = F_x/(½ρU²D), the lift amplitude (C_L = F_y/(½ρU²D)), the Strouhal number St = f D/U of
//! the lift's dominant frequency (NOTES §6.2) against Williamson's relation (Phys. Fluids 31
//! (1988) 2742: St = −3.3265/Re + 0.1816 + 1.6·10⁻⁴ Re), and for a steady wake the recirculation
//! length behind the cylinder. Non-dimensional units: D = U = ρ = 1.
//!
//! The mean drag is the momentum balance of a control volume around the cylinder
//! ([`CylinderFlow::control_volume_force`]); the lift history (and so St) and the per-step drag
//! are the pair forces on the cylinder's particles. [`CylinderConfig::schafer_turek`] is the
//! confined DFG benchmark 2D-1 (walls, parabolic inflow, Re = 20), whose published drag checks
//! the estimate with the blockage part of the benchmark.

use crate::boundary::{Inflow, OpenChannel};
use crate::fluid::{Isph, IsphOptions, Shifting};
use crate::kernel::{Kernel, KernelKind};
use crate::neighbours::NeighbourGraph;
use crate::rigid::Shape;
use crate::rigid::rings::body_fitted_rings;
use crate::scene::{NO_BODY, ParticleKind, Particles, lattice_points};
use crate::{Error, Result};
use nalgebra::{Matrix2, SVector};
use serde::Serialize;

/// The flow past a cylinder: geometry, resolution and run length.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderConfig {
    /// Reynolds number U D/ν.
    pub re: f64,
    /// Particles across the diameter, D/Δx.
    pub resolution: usize,
    /// Channel length from the inlet to the outlet plane, in D.
    pub length: f64,
    /// Channel width (the periodic period across the stream), in D.
    pub width: f64,
    /// Distance of the cylinder's centre from the inlet plane, in D.
    pub upstream: f64,
    /// Simulated time, in D/U.
    pub end_time: f64,
    /// The statistics (mean C_D, lift amplitude, Strouhal number) are taken over
    /// [average_from, end_time], in D/U.
    pub average_from: f64,
    /// The cylinder turns at surface speed `kick` U over [1, 6] D/U, then stops: a brief
    /// asymmetry that starts the shedding of an unstable wake (0 for none).
    pub kick: f64,
    /// No-slip on the cylinder in the viscous term by the pairwise linear extrapolation
    /// through the wall (Morris, Fox & Zhu 1997, Eq. 29; [`Isph::set_wall_distances`]) rather
    /// than the Adami et al. (2012) wall velocity 2U_w − ũ. The default: with the Shepard
    /// average ũ the wall shear is too weak and the steady wake at Re = 40 too long (D/Δx = 5:
    /// L_r/D = 2.54 against 2.25 pairwise, references 2.13–2.35).
    pub pairwise_wall_velocity: bool,
    /// The sides of the channel: `false` periodic across a uniform stream U, `true` no-slip
    /// walls with a parabolic inflow of mean speed U (peak 1.5 U), as in the DFG benchmark of
    /// Schäfer & Turek (1996).
    pub confined: bool,
    /// Height of the cylinder's centre above the lower side, in D (`None`: the middle).
    pub centre_height: Option<f64>,
    /// The cylinder and the fluid next to it as concentric rings of particles (see
    /// [`body_fitted_rings`]) instead of the lattice points inside (wall) and outside (fluid)
    /// the circle: the staircase of the lattice changes its shape with every resolution (its
    /// area is that of a circle 0.995–1.017 D across at D/Δx = 10–16), the rings are the same
    /// arrangement at every resolution.
    pub body_fitted: bool,
    /// The Courant number of the time step ([`IsphOptions::cfl`]).
    pub cfl: f64,
    /// The density-invariance relaxation α of the PPE ([`IsphOptions::alpha`]; Asai et al.
    /// 2012).
    pub alpha: f64,
    /// Particle shifting ([`IsphOptions::shifting`]; `None`: off).
    pub shifting: Option<Shifting>,
}

impl CylinderConfig {
    /// The validation's set-up at `re` and `resolution`: a channel 25 D long and 20 D wide, the
    /// cylinder 8 D downstream of the inlet; run to 80 D/U with statistics over the last
    /// 40 D/U for a shedding wake (6.6 periods at Re = 100, 7.9 at Re = 200), over the last
    /// 20 D/U for a steady one (Re < 47). The shedding flow is periodic well before the window:
    /// at Re = 100, D/Δx = 10, run to 150 D/U, the control-volume C_D over successive 20 D/U
    /// blocks from t = 30 D/U stayed within ±0.5 % of its mean, and St and C_D over 40–80 D/U
    /// were within 0.5 % of those over 90–150 (README); [`CylinderReport::cd_halves`] checks it
    /// in every run.
    pub fn new(re: f64, resolution: usize) -> Self {
        let steady = re < 47.0;
        CylinderConfig {
            re,
            resolution,
            length: 25.0,
            width: 20.0,
            upstream: 8.0,
            end_time: 80.0,
            average_from: if steady { 60.0 } else { 40.0 },
            kick: if steady { 0.0 } else { 0.2 },
            pairwise_wall_velocity: true,
            confined: false,
            centre_height: None,
            body_fitted: false,
            cfl: IsphOptions::<2>::default().cfl,
            alpha: IsphOptions::<2>::default().alpha,
            shifting: IsphOptions::<2>::default().shifting,
        }
    }

    /// The steady DFG benchmark 2D-1 of Schäfer & Turek (1996, Notes Numer. Fluid Mech. 52,
    /// 547): a channel 2.2 m × 0.41 m with no-slip walls, a cylinder of D = 0.1 m centred at
    /// (0.2, 0.2) m, parabolic inflow of mean speed 0.2 m/s, ν = 10⁻³ m²/s: Re = 20. In units
    /// of D and the mean speed: 22 D × 4.1 D, the centre 2 D from the inlet and 2 D above the
    /// lower wall. Started from the Poiseuille flow everywhere; run to 40 D/U, statistics over
    /// the last 10. `resolution` D/Δx must make 4.1 D a whole number of spacings (10, 20, …).
    pub fn schafer_turek(resolution: usize) -> Self {
        CylinderConfig {
            re: 20.0,
            resolution,
            length: 22.0,
            width: 4.1,
            upstream: 2.0,
            end_time: 40.0,
            average_from: 30.0,
            kick: 0.0,
            pairwise_wall_velocity: true,
            confined: true,
            centre_height: Some(2.0),
            body_fitted: false,
            cfl: IsphOptions::<2>::default().cfl,
            alpha: IsphOptions::<2>::default().alpha,
            shifting: IsphOptions::<2>::default().shifting,
        }
    }

    /// The periodic DFG benchmark 2D-2 of Schäfer & Turek (1996): the channel and cylinder of
    /// [`CylinderConfig::schafer_turek`] with a parabolic inflow of mean speed 1 m/s (peak
    /// 1.5 m/s), ν = 10⁻³ m²/s: Re = 100, a Kármán street whose published maxima over a
    /// period (C_D,max 3.22–3.24, C_L,max 0.99–1.01) and Strouhal number (0.295–0.305, with the
    /// mean speed) are [`SCHAFER_TUREK_2D2`]. The cylinder's 0.05 D offset from the middle
    /// starts the shedding, so there is no kick. Started from the Poiseuille flow; run to
    /// 60 D/U, statistics over 30–60 D/U (9 periods).
    pub fn schafer_turek_2d2(resolution: usize) -> Self {
        CylinderConfig {
            re: 100.0,
            end_time: 60.0,
            average_from: 30.0,
            ..Self::schafer_turek(resolution)
        }
    }

    fn check(&self) -> Result<()> {
        let bad = |what: String, expected: &str| Err(Error::invalid(what, expected));
        if !(self.re.is_finite() && self.re > 0.0) {
            return bad(format!("Reynolds number {}", self.re), "a positive number");
        }
        if self.resolution < 4 {
            return bad(
                format!("resolution D/Δx = {}", self.resolution),
                "at least 4 particles across the cylinder",
            );
        }
        if !(self.upstream > 1.0 && self.length > self.upstream + 1.0 && self.width > 2.0) {
            return bad(
                format!(
                    "channel {} D × {} D with the cylinder {} D from the inlet",
                    self.length, self.width, self.upstream
                ),
                "the cylinder at least 1 D from the inlet, the outlet and the sides",
            );
        }
        if let Some(h) = self.centre_height {
            if !(h > 1.0 && h < self.width - 1.0) {
                return bad(
                    format!(
                        "cylinder centre {h} D above the side of a {} D channel",
                        self.width
                    ),
                    "the cylinder at least 1 D from both sides",
                );
            }
        }
        let spacings = self.width * self.resolution as f64;
        if self.confined && (spacings - spacings.round()).abs() > 1e-6 {
            return bad(
                format!(
                    "a walled channel {} D wide at D/Δx = {}",
                    self.width, self.resolution
                ),
                "a width that is a whole number of particle spacings",
            );
        }
        if !(self.end_time > 0.0 && self.average_from >= 0.0 && self.average_from < self.end_time) {
            return bad(
                format!(
                    "statistics over [{}, {}] D/U",
                    self.average_from, self.end_time
                ),
                "0 ≤ average_from < end_time",
            );
        }
        Ok(())
    }
}

/// Fewest shedding periods in the statistics window for a Strouhal number that the lift's
/// spectrum resolves to better than about 1/4 of itself (the frequency bins are 1/T apart for a
/// window of length T).
pub const MIN_WINDOW_PERIODS: f64 = 4.0;

/// The largest difference (%) between the mean drag of a statistics window's two halves
/// ([`CylinderReport::cd_halves`]) for which the flow counts as periodic (or steady); the CLI
/// warns above it.
pub const HALVES_TOLERANCE: f64 = 1.0;

/// The outcome of one run.
#[derive(Debug, Clone, Serialize)]
pub struct CylinderReport {
    /// Always `"cylinder"`.
    pub benchmark: &'static str,
    /// Reynolds number.
    pub re: f64,
    /// D/Δx.
    pub resolution: usize,
    /// Whether the cylinder was built from rings ([`CylinderConfig::body_fitted`]).
    pub body_fitted: bool,
    /// Mean drag coefficient over the statistics window from the momentum balance of a
    /// control volume around the cylinder ([`CylinderFlow::control_volume_force`], with the
    /// momentum change over the window). On the DFG benchmark 2D-1 at D/Δx = 10 it is within
    /// 1 % of Schäfer & Turek's band where the pair forces are 6 % high (README).
    pub cd_mean: f64,
    /// Mean drag coefficient over the statistics window from the pair forces on the
    /// cylinder's particles (the C_D of `history`).
    pub cd_pair: f64,
    /// Mean lift coefficient over the statistics window (≈ 0 for a symmetric set-up).
    pub cl_mean: f64,
    /// Front-minus-rear stagnation pressure at the end over ρU²
    /// ([`CylinderFlow::stagnation_pressure_drop`]).
    pub pressure_drop: f64,
    /// The negative pressure and the particle arrangement under it at the end.
    pub negative_pressure: NegativePressure,
    /// Amplitude of the lift's dominant oscillation over the statistics window (see
    /// [`dominant_frequency`]; the step-to-step pressure noise of C_L is left out).
    pub cl_amp: f64,
    /// Amplitude of the drag's oscillation at twice the shedding frequency (the pair forces'
    /// C_D projected on that harmonic over whole periods, [`harmonic_amplitude`]; 0 for a
    /// steady wake).
    pub cd_amp: f64,
    /// The largest drag coefficient over a period (the DFG 2D-2 benchmark's C_D,max): the
    /// largest value of the pair forces' C_D series of four harmonics of the shedding frequency
    /// ([`periodic_maximum`]), less their mean plus `cd_mean`; `cd_mean` for a steady wake.
    pub cd_max: f64,
    /// The largest lift coefficient over a period (the DFG 2D-2 benchmark's C_L,max): the
    /// largest value of the C_L series of four harmonics of the shedding frequency; `cl_mean`
    /// for a steady wake.
    pub cl_max: f64,
    /// St = f D/U of the lift's dominant frequency (0 for a steady wake).
    pub strouhal: f64,
    /// Williamson's (1988) St at this Re (for 49 < Re < 178; an extrapolation outside).
    pub strouhal_ref: f64,
    /// Shedding periods in the statistics window (its length in D/U × `strouhal`; 0 for a
    /// steady wake): the spectrum's St is resolved to about one part in this many, so a window
    /// of fewer than [`MIN_WINDOW_PERIODS`] gives a coarse St.
    pub window_periods: f64,
    /// Length of the statistics window (D/U).
    pub window: f64,
    /// The control-volume mean drag over the first and the second half of the statistics
    /// window: a periodic (or steady) flow gives the same mean in both, a flow still developing
    /// does not.
    pub cd_halves: (f64, f64),
    /// Recirculation length behind the cylinder over D (0 when there is no reversed flow on
    /// the wake axis at the end).
    pub recirculation_length: f64,
    /// Particles at the end (fluid, buffers and the cylinder).
    pub particles: usize,
    /// Fluid particles in the channel at the start and the range over the run.
    pub fluid_start: usize,
    /// Fewest fluid particles in the channel during the run.
    pub fluid_min: usize,
    /// Most fluid particles in the channel during the run.
    pub fluid_max: usize,
    /// Steps taken.
    pub steps: usize,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// (t, C_D, C_L) after every step.
    #[serde(skip)]
    pub history: Vec<(f64, f64, f64)>,
    /// The control volume's surface integral and momentum after every step.
    #[serde(skip)]
    pub control_volume: Vec<ControlVolumeSample>,
}

/// The fluid under tension (see [`CylinderFlow::negative_pressure`]).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct NegativePressure {
    /// The lowest fluid pressure over ρU².
    pub min_pressure: f64,
    /// The fraction of the fluid particles at p < 0.
    pub negative_fraction: f64,
    /// The closest distance between two fluid particles both at p < 0, over Δx (a lattice
    /// has 1; tensile pairing drives it towards 0).
    pub closest_pair: f64,
    /// The fraction of the fluid particles at p < 0 with a fluid neighbour closer than Δx/2
    /// (tensile pairing puts most of the particles of a region under tension in such pairs;
    /// a disordered but regular arrangement has few).
    pub paired_fraction: f64,
    /// The range (lowest, highest) of the kernel sum Σ_j V_j W_ij over the fluid particles at
    /// p < 0 whose neighbours are all fluid (1 for a uniform arrangement; voids and clumps
    /// show as departures).
    pub number_density: (f64, f64),
}

/// The control volume's balance after one step (see [`CylinderReport::control_volume`]).
#[derive(Debug, Clone, Copy)]
pub struct ControlVolumeSample {
    /// Time (D/U).
    pub t: f64,
    /// (C_D, C_L) of [`CylinderFlow::control_volume_force`] (its surface integral alone).
    pub coefficients: (f64, f64),
    /// [`CylinderFlow::control_volume_momentum`].
    pub momentum: SVector<f64, 2>,
}

/// The mean drag coefficient of the control-volume samples: the mean surface integral less
/// the momentum's rate of change between the first and the last (C = 2F with ρ = U = D = 1).
pub fn control_volume_drag(samples: &[ControlVolumeSample]) -> f64 {
    let (Some(a), Some(b)) = (samples.first(), samples.last()) else {
        return f64::NAN;
    };
    let mean = samples.iter().map(|s| s.coefficients.0).sum::<f64>() / samples.len() as f64;
    let rate = if b.t > a.t {
        (b.momentum[0] - a.momentum[0]) / (b.t - a.t)
    } else {
        0.0
    };
    mean - 2.0 * rate
}

/// Williamson's (1988) universal Strouhal–Reynolds relation for parallel laminar shedding,
/// St = A/Re + B + C Re with A = −3.3265, B = 0.1816, C = 1.6·10⁻⁴ (valid 49 < Re < 178;
/// `reference/cylinder_strouhal_williamson1998.csv`).
pub fn williamson_strouhal(re: f64) -> f64 {
    -3.3265 / re + 0.1816 + 1.6e-4 * re
}

/// The published mean drag coefficient band (low, high) for an unbounded 2D cylinder at `re`
/// from `reference/cylinder_drag_reference.csv`: the literature bands at Re = 20 (2.00–2.09)
/// and Re = 40 (1.50–1.58), the consensus band at Re = 100 (1.31–1.35) and Braza et al. (1986)
/// at Re = 200 (1.40, no band: ±0.05 taken); `None` at other Re.
pub fn drag_reference(re: f64) -> Option<(f64, f64)> {
    let near = |r: f64| (re - r).abs() < 1e-9;
    if near(20.0) {
        Some((2.00, 2.09))
    } else if near(40.0) {
        Some((1.50, 1.58))
    } else if near(100.0) {
        Some((1.31, 1.35))
    } else if near(200.0) {
        Some((1.35, 1.45))
    } else {
        None
    }
}

/// The published recirculation length band (low, high) over D at `re` (Re = 20: 0.91–0.94,
/// Re = 40: 2.10–2.35; `reference/cylinder_drag_reference.csv`).
pub fn recirculation_reference(re: f64) -> Option<(f64, f64)> {
    if (re - 20.0).abs() < 1e-9 {
        Some((0.91, 0.94))
    } else if (re - 40.0).abs() < 1e-9 {
        Some((2.10, 2.35))
    } else {
        None
    }
}

/// The reference bands of the DFG benchmark 2D-1 (Schäfer & Turek 1996, the bounds of their
/// Table 3 as given in `reference/cylinder_drag_reference.csv`), in units of D, the mean
/// inflow speed U and ρ: C_D, C_L, the recirculation length L_a/D and the stagnation
/// pressure difference Δp/(ρU²) (0.1172–0.1176 Pa/(kg/m³) over (0.2 m/s)²).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SchaferTurekReference {
    /// Drag coefficient band.
    pub cd: (f64, f64),
    /// Lift coefficient band.
    pub cl: (f64, f64),
    /// Recirculation length over D.
    pub recirculation_length: (f64, f64),
    /// Front-minus-rear stagnation pressure over ρU².
    pub pressure_drop: (f64, f64),
}

/// The reference bands of the periodic DFG benchmark 2D-2 (Schäfer & Turek 1996, the bounds of
/// their Table 4 as given in `reference/cylinder_drag_reference.csv`), in units of D and the
/// mean inflow speed U: the largest drag and lift coefficients over a period and the Strouhal
/// number f D/U.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SchaferTurekPeriodicReference {
    /// Band of the largest drag coefficient over a period.
    pub cd_max: (f64, f64),
    /// Band of the largest lift coefficient over a period.
    pub cl_max: (f64, f64),
    /// Strouhal number band.
    pub strouhal: (f64, f64),
}

/// The DFG 2D-2 reference bands (see [`SchaferTurekPeriodicReference`]).
pub const SCHAFER_TUREK_2D2: SchaferTurekPeriodicReference = SchaferTurekPeriodicReference {
    cd_max: (3.22, 3.24),
    cl_max: (0.99, 1.01),
    strouhal: (0.295, 0.305),
};

/// The DFG 2D-1 reference bands (see [`SchaferTurekReference`]).
pub const SCHAFER_TUREK_2D1: SchaferTurekReference = SchaferTurekReference {
    cd: (5.57, 5.59),
    cl: (0.0104, 0.0110),
    recirculation_length: (0.842, 0.852),
    pressure_drop: (0.1172 / 0.04, 0.1176 / 0.04),
};

/// The flow past a cylinder, built and stepped.
pub struct CylinderFlow {
    /// The solver; the cylinder's particles are wall particles with body id 0.
    pub sim: Isph<2>,
    /// The configuration.
    pub config: CylinderConfig,
    /// Centre of the cylinder.
    pub centre: SVector<f64, 2>,
    /// Particle spacing Δx.
    pub dx: f64,
}

impl CylinderFlow {
    /// Builds the channel: a lattice of fluid moving with the inflow over the channel and both
    /// buffers, periodic across (or between no-slip wall layers running past both buffers),
    /// with the cylinder's particles (those within a kernel support of its surface) as fixed
    /// walls with outward normals and body id 0.
    pub fn new(config: &CylinderConfig) -> Result<Self> {
        config.check()?;
        let dx = 1.0 / config.resolution as f64;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2)?;
        let layers = (kernel.support_radius() / dx).ceil() as usize;
        let buffer = layers as f64 * dx;
        let along = ((config.length + 2.0 * buffer) / dx).round() as usize;
        let across = (config.width / dx).round() as usize;
        let width = across as f64 * dx;
        let centre = SVector::from([config.upstream, config.centre_height.unwrap_or(0.5 * width)]);
        let inflow = if config.confined {
            Inflow::Parabolic {
                peak: 1.5,
                across: 1,
                lower: 0.0,
                upper: width,
            }
        } else {
            Inflow::Uniform { speed: 1.0 }
        };
        let radius = 0.5;
        let mut p = Particles::<2>::new();
        let (mut normals, mut distances) = (Vec::new(), Vec::new());
        let start = SVector::from([-buffer + 0.5 * dx, 0.5 * dx]);
        let depth = kernel.support_radius() + 0.5 * dx;
        // A fluid particle of area `volume` at x, moving with the inflow, without a wall normal
        // or distance.
        let push_fluid = |p: &mut Particles<2>,
                          normals: &mut Vec<SVector<f64, 2>>,
                          distances: &mut Vec<f64>,
                          x: SVector<f64, 2>,
                          volume: f64| {
            let i = p.push(x, ParticleKind::Fluid, volume, 1.0);
            p.velocity[i] = SVector::from([inflow.speed(&x), 0.0]);
            normals.push(SVector::zeros());
            distances.push(0.0);
        };
        if config.body_fitted {
            let rings = body_fitted_rings(radius, dx, depth, layers, 0.0);
            let ring_fluid: Vec<SVector<f64, 2>> = rings
                .iter()
                .filter(|r| r.depth < 0.0)
                .map(|r| centre + r.offset)
                .collect();
            // The lattice beyond the fluid rings, less the points that would crowd them.
            let outer = radius + layers as f64 * dx;
            for x in lattice_points::<2>(start, dx, [along, across]) {
                let r = (x - centre).norm();
                if r < outer
                    || (r < outer + dx && ring_fluid.iter().any(|y| (x - y).norm() < 0.75 * dx))
                {
                    continue;
                }
                push_fluid(&mut p, &mut normals, &mut distances, x, dx * dx);
            }
            for ring in &rings {
                let x = centre + ring.offset;
                if ring.depth < 0.0 {
                    push_fluid(&mut p, &mut normals, &mut distances, x, ring.volume);
                } else {
                    let i = p.push(x, ParticleKind::Wall, ring.volume, 1.0);
                    p.body[i] = 0;
                    // The radial normal (none for a particle at the centre).
                    let r = ring.offset.norm();
                    normals.push(if r > 0.0 {
                        ring.offset / r
                    } else {
                        SVector::zeros()
                    });
                    distances.push(ring.depth);
                }
            }
        } else {
            let shape = Shape::Ball { radius };
            let body = shape.particles(dx, &SVector::zeros(), depth)?;
            let body_points: Vec<SVector<f64, 2>> =
                body.iter().map(|b| centre + b.offset).collect();
            for x in lattice_points::<2>(start, dx, [along, across]) {
                let r = (x - centre).norm();
                if r < radius + dx {
                    let near = r < radius || body_points.iter().any(|y| (x - y).norm() < 0.75 * dx);
                    if near {
                        continue;
                    }
                }
                push_fluid(&mut p, &mut normals, &mut distances, x, dx * dx);
            }
            for (b, x) in body.iter().zip(&body_points) {
                let i = p.push(*x, ParticleKind::Wall, dx * dx, 1.0);
                p.body[i] = 0;
                normals.push(b.normal);
                // Each cylinder particle's depth below the surface (floored so that the
                // outermost layer, which may sit on the surface, still counts as a wall with a
                // distance).
                distances.push(b.depth.max(1e-3 * dx));
            }
        }
        if config.confined {
            // Wall layers below and above, running past both buffers by a kernel support,
            // normals into the fluid, distances from the wall surfaces y = 0 and y = width.
            let wall_along = along + 2 * layers;
            for (y0, normal) in [(0.5 * dx - buffer, 1.0), (width + 0.5 * dx, -1.0)] {
                let start = SVector::from([-2.0 * buffer + 0.5 * dx, y0]);
                for x in lattice_points::<2>(start, dx, [wall_along, layers]) {
                    p.push(x, ParticleKind::Wall, dx * dx, 1.0);
                    normals.push(SVector::from([0.0, normal]));
                    distances.push(if normal > 0.0 { -x[1] } else { x[1] - width });
                }
            }
        }
        let options = IsphOptions {
            density: 1.0,
            viscosity: 1.0 / config.re,
            cfl: config.cfl,
            alpha: config.alpha,
            shifting: config.shifting,
            ..IsphOptions::default()
        };
        let mut sim = Isph::new(p, kernel, options)?;
        sim.set_wall_normals(normals)?;
        if config.pairwise_wall_velocity {
            sim.set_wall_distances(distances)?;
        }
        if !config.confined {
            sim.set_periodic(1, 0.0, width)?;
        }
        sim.set_open_channel(OpenChannel {
            axis: 0,
            inlet: 0.0,
            outlet: config.length,
            layers,
            spacing: dx,
            inflow,
        })?;
        Ok(CylinderFlow {
            sim,
            config: config.clone(),
            centre,
            dx,
        })
    }

    /// The cylinder's particles.
    fn cylinder(&self) -> impl Iterator<Item = usize> + '_ {
        let p = &self.sim.particles;
        (0..p.len()).filter(move |&i| p.body[i] != NO_BODY)
    }

    /// One step: sets the cylinder's surface velocity (the kick, or at rest) and steps the
    /// fluid; returns (C_D, C_L) of the step.
    pub fn step(&mut self) -> Result<(f64, f64)> {
        let t = self.sim.time;
        let spin = if (1.0..6.0).contains(&t) {
            self.config.kick / 0.5
        } else {
            0.0
        };
        let ids: Vec<usize> = self.cylinder().collect();
        for &i in &ids {
            let r = self.sim.particles.position[i] - self.centre;
            self.sim.particles.velocity[i] = SVector::from([-spin * r[1], spin * r[0]]);
        }
        // The solver keeps the particles inside the periodic width (its open boundaries wrap
        // them after each step).
        self.sim.step()?;
        // The open boundaries create and delete particles in the step, which renumbers them:
        // the cylinder's particles are found again in the new order.
        let f = self.sim.body_particle_forces();
        let force = self
            .cylinder()
            .fold(SVector::<f64, 2>::zeros(), |a, i| a + f[i]);
        // C = F/(½ ρ U² D) with ρ = U = D = 1.
        Ok((2.0 * force[0], 2.0 * force[1]))
    }

    /// The recirculation length over D: the distance from the rear of the cylinder to the
    /// first point on the wake axis where the kernel-interpolated streamwise velocity turns
    /// positive again (0 if it is not negative just behind the cylinder).
    pub fn recirculation_length(&self) -> f64 {
        let p = &self.sim.particles;
        let kernel = self.sim.kernel();
        let support = kernel.support_radius();
        let rear = self.centre[0] + 0.5;
        let step = 0.25 * self.dx;
        let fluid: Vec<usize> = (0..p.len())
            .filter(|&i| {
                p.kind[i] == ParticleKind::Fluid
                    && (p.position[i][1] - self.centre[1]).abs() < support
                    && p.position[i][0] > rear - support
            })
            .collect();
        let u_at = |x: f64| {
            let at = SVector::from([x, self.centre[1]]);
            let (mut s, mut w) = (0.0, 0.0);
            for &i in &fluid {
                let r = (p.position[i] - at).norm();
                if r < support {
                    let k = kernel.w(r);
                    s += k * p.velocity[i][0];
                    w += k;
                }
            }
            if w > 0.0 { s / w } else { f64::NAN }
        };
        let mut x = rear + step;
        let behind = u_at(x);
        if behind.is_nan() || behind >= 0.0 {
            return 0.0;
        }
        while x < self.config.length {
            let (a, b) = (u_at(x), u_at(x + step));
            if b >= 0.0 {
                // Linear interpolation of the sign change.
                let s = if b > a { -a / (b - a) } else { 0.0 };
                return x + s * step - rear;
            }
            x += step;
        }
        self.config.length - rear
    }

    /// The half-side of the square control volume around the cylinder of
    /// [`CylinderFlow::control_volume_force`], in D.
    pub const CONTROL_HALF_SIDE: f64 = 1.5;

    /// The fluid force on the cylinder from the momentum balance of the fluid in a square
    /// control volume V of half-side [`CylinderFlow::CONTROL_HALF_SIDE`] around it (e.g.
    /// Anderson, Fundamentals of Aerodynamics, §2.6): F = ∮_∂V (−p n + μ(∇u + ∇uᵀ) n − ρ u (u·n)) dS
    /// − d/dt ∫_V ρ u dV, n the outward normal of ∂V. Returns the surface integral, by the
    /// midpoint rule at points Δx/2 apart with p, u, ∇u from quadratic weighted least-squares
    /// fits over the fluid particles within 3 Δx ([`CylinderFlow::interior_fit`]); the momentum
    /// term is [`CylinderFlow::control_volume_momentum`]'s rate of change, which averages out
    /// over a steady or periodic window. ∂V lies in the fluid, away from the cylinder's wall
    /// particles, so the estimate does not depend on how the wall's pair forces are split.
    pub fn control_volume_force(&self) -> SVector<f64, 2> {
        let half = Self::CONTROL_HALF_SIDE;
        let p = &self.sim.particles;
        let reach = half + 3.0 * self.dx;
        let near: Vec<usize> = (0..p.len())
            .filter(|&i| {
                let d = p.position[i] - self.centre;
                p.kind[i] == ParticleKind::Fluid && d[0].abs() < reach && d[1].abs() < reach
            })
            .collect();
        let per_side = (2.0 * half / (0.5 * self.dx)).ceil() as usize;
        let ds = 2.0 * half / per_side as f64;
        let (rho, mu) = (
            self.sim.options().density,
            self.sim.options().density * self.sim.options().viscosity,
        );
        let mut force = SVector::<f64, 2>::zeros();
        // The four sides: outward normal n and the direction t along the side.
        for (n, t) in [
            ([1.0, 0.0], [0.0, 1.0]),
            ([-1.0, 0.0], [0.0, 1.0]),
            ([0.0, 1.0], [1.0, 0.0]),
            ([0.0, -1.0], [1.0, 0.0]),
        ] {
            let (n, t) = (SVector::from(n), SVector::<f64, 2>::from(t));
            for k in 0..per_side {
                let s = -half + (k as f64 + 0.5) * ds;
                let x = self.centre + n * half + t * s;
                if let Some((pressure, u, grad)) = self.interior_fit(&near, &x) {
                    let stress = -n * pressure + (grad + grad.transpose()) * n * mu;
                    force += (stress - u * (rho * u.dot(&n))) * ds;
                }
            }
        }
        force
    }

    /// Σ m_i u_i over the fluid particles inside the control volume of
    /// [`CylinderFlow::control_volume_force`] (its momentum ∫_V ρ u dV).
    pub fn control_volume_momentum(&self) -> SVector<f64, 2> {
        let half = Self::CONTROL_HALF_SIDE;
        let p = &self.sim.particles;
        (0..p.len())
            .filter(|&i| {
                let d = p.position[i] - self.centre;
                p.kind[i] == ParticleKind::Fluid && d[0].abs() < half && d[1].abs() < half
            })
            .fold(SVector::zeros(), |a, i| a + p.velocity[i] * p.mass[i])
    }

    /// Pressure, velocity and velocity gradient at `x` inside the fluid by quadratic weighted
    /// least squares over the fluid particles `near` within 3 Δx (weights the Wendland C2
    /// kernel stretched to 3 Δx): φ ≈ a + b·d + ½ dᵀC d for p and each velocity component.
    /// `None` with fewer than 10 neighbours or a singular fit.
    pub fn interior_fit(
        &self,
        near: &[usize],
        x: &SVector<f64, 2>,
    ) -> Option<(f64, SVector<f64, 2>, Matrix2<f64>)> {
        let p = &self.sim.particles;
        let values = |i: usize| [p.pressure[i], p.velocity[i][0], p.velocity[i][1]];
        let [cp, cu, cv] = self.quadratic_fits(near, x, 3.0 * self.dx, 10, values)?;
        let u = SVector::from([cu[0], cv[0]]);
        let grad = Matrix2::new(cu[1], cu[2], cv[1], cv[2]) / self.dx;
        Some((cp[0], u, grad))
    }

    /// Weighted least-squares quadratic fits φ ≈ c₀ + c₁q_x + c₂q_y + ½c₃q_x² + c₄q_xq_y + ½c₅q_y²
    /// (q = (x − x₀)/Δx) of the `N` fields `values(i)` over the particles `near` within `reach`
    /// of `x0`, weighted by the Wendland C2 kernel stretched to `reach`: the coefficients
    /// c₀…c₅ of each field (per power of Δx). `None` with fewer than `min_count` particles in
    /// reach or a singular system.
    fn quadratic_fits<const N: usize>(
        &self,
        near: &[usize],
        x0: &SVector<f64, 2>,
        reach: f64,
        min_count: usize,
        values: impl Fn(usize) -> [f64; N],
    ) -> Option<[nalgebra::SVector<f64, 6>; N]> {
        use nalgebra::{SMatrix, SVector as V};
        let p = &self.sim.particles;
        let kernel = self.sim.kernel();
        let scale = kernel.support_radius() / reach;
        let mut a = SMatrix::<f64, 6, 6>::zeros();
        let mut b = [V::<f64, 6>::zeros(); N];
        let mut count = 0;
        for &i in near {
            let d = p.position[i] - x0;
            let r = d.norm();
            if r >= reach {
                continue;
            }
            let w = kernel.w(r * scale);
            let q = d / self.dx;
            let phi = V::<f64, 6>::from([
                1.0,
                q[0],
                q[1],
                0.5 * q[0] * q[0],
                q[0] * q[1],
                0.5 * q[1] * q[1],
            ]);
            a += phi * phi.transpose() * w;
            for (bc, v) in b.iter_mut().zip(values(i)) {
                *bc += phi * (w * v);
            }
            count += 1;
        }
        if count < min_count {
            return None;
        }
        let l = a.cholesky()?;
        Some(b.map(|bc| l.solve(&bc)))
    }

    /// The pressure difference between the front (upstream) and rear stagnation points of the
    /// cylinder, p(−D/2, 0) − p(D/2, 0) relative to the centre, in ρU² (the Schäfer & Turek
    /// 1996 Δp), from [`CylinderFlow::surface_pressure`]; NaN where a fit fails.
    pub fn stagnation_pressure_drop(&self) -> f64 {
        let near = self.near_surface();
        let at = |theta| self.surface_pressure(&near, theta).unwrap_or(f64::NAN);
        (at(std::f64::consts::PI) - at(0.0)) / self.sim.options().density
    }

    /// Fluid particles within the fits' reach of the cylinder's surface.
    fn near_surface(&self) -> Vec<usize> {
        let p = &self.sim.particles;
        let reach = 0.5 + 4.0 * self.dx;
        (0..p.len())
            .filter(|&i| {
                p.kind[i] == ParticleKind::Fluid && (p.position[i] - self.centre).norm() < reach
            })
            .collect()
    }

    /// The pressure at the surface point at angle `theta` (from the downstream axis) by
    /// weighted least squares over the fluid particles `near` within 4 Δx of it,
    /// p ≈ a + b·d + ½ dᵀC d (d = x − x_s, weights the Wendland C2 kernel stretched to 4 Δx):
    /// a, extrapolated from one side. `None` with fewer than 8 neighbours or a singular fit.
    pub fn surface_pressure(&self, near: &[usize], theta: f64) -> Option<f64> {
        let p = &self.sim.particles;
        let xs = self.centre + SVector::from([theta.cos(), theta.sin()]) * 0.5;
        let [c] = self.quadratic_fits(near, &xs, 4.0 * self.dx, 8, |i| [p.pressure[i]])?;
        Some(c[0])
    }

    /// The negative pressure in the fluid and the particle arrangement where it is negative
    /// (the tensile instability of SPH under tension shows as particles pairing up and
    /// leaving voids: Swegle, Hicks & Attaway 1995, J. Comput. Phys. 116:123), on the last
    /// step's neighbour graph.
    pub fn negative_pressure(&self) -> NegativePressure {
        let p = &self.sim.particles;
        let graph: &NeighbourGraph<2> = self.sim.graph();
        let kernel = self.sim.kernel();
        let n = p.len().min(graph.len());
        let fluid = |i: usize| i < n && p.kind[i] == ParticleKind::Fluid;
        let (mut min_pressure, mut negative, mut count) = (f64::INFINITY, 0usize, 0usize);
        let mut closest = f64::INFINITY;
        let mut density = (f64::INFINITY, f64::NEG_INFINITY);
        let mut paired = 0usize;
        for i in (0..n).filter(|&i| fluid(i)) {
            count += 1;
            min_pressure = min_pressure.min(p.pressure[i]);
            if p.pressure[i] >= 0.0 {
                continue;
            }
            negative += 1;
            let (mut sum, mut full, mut near) = (kernel.w(0.0) * p.volume[i], true, false);
            for (&j, d) in graph.neighbours_of(i).iter().zip(graph.displacements_of(i)) {
                let j = j as usize;
                if !fluid(j) {
                    full = false;
                    continue;
                }
                sum += kernel.w(d.norm()) * p.volume[j];
                near |= d.norm() < 0.5 * self.dx;
                if p.pressure[j] < 0.0 {
                    closest = closest.min(d.norm());
                }
            }
            if full {
                density = (density.0.min(sum), density.1.max(sum));
            }
            paired += usize::from(near);
        }
        NegativePressure {
            min_pressure: min_pressure / self.sim.options().density,
            negative_fraction: negative as f64 / count.max(1) as f64,
            closest_pair: closest / self.dx,
            paired_fraction: paired as f64 / negative.max(1) as f64,
            number_density: density,
        }
    }

    /// Vorticity ω = ∂v/∂x − ∂u/∂y of each fluid particle (NaN for the others) from the
    /// difference form of the SPH gradient ∇u_i = Σ_j V_j (u_j − u_i) ∇_i W_ij, on the last
    /// step's neighbour graph.
    pub fn vorticity(&self) -> Vec<f64> {
        let p = &self.sim.particles;
        let graph: &NeighbourGraph<2> = self.sim.graph();
        let kernel = self.sim.kernel();
        (0..p.len().min(graph.len()))
            .map(|i| {
                if p.kind[i] != ParticleKind::Fluid {
                    return f64::NAN;
                }
                let mut w = 0.0;
                for (&j, d) in graph.neighbours_of(i).iter().zip(graph.displacements_of(i)) {
                    let j = j as usize;
                    if j >= p.len() {
                        continue;
                    }
                    let g = kernel.gradient(&(-d), d.norm());
                    let du = p.velocity[j] - p.velocity[i];
                    w += p.volume[j] * (du[1] * g[0] - du[0] * g[1]);
                }
                w
            })
            .collect()
    }
}

/// The dominant frequency f and its amplitude A (y ≈ mean + A sin(2π f t + φ)) of the samples
/// (t, y) over their time span: resampled uniformly (linear interpolation), mean removed,
/// Hann-windowed, the largest bin of the FFT magnitude (rustfft) above the lowest, refined by
/// a parabola through its neighbours; A = 2 |X(f)| / Σ w_m (the window's coherent gain), which
/// leaves out the broadband noise that a peak-to-peak range would count. (0, 0) for fewer than
/// 16 samples or a constant signal.
pub fn dominant_frequency(samples: &[(f64, f64)]) -> (f64, f64) {
    use rustfft::{FftPlanner, num_complex::Complex};
    if samples.len() < 16 {
        return (0.0, 0.0);
    }
    let (t0, t1) = (samples[0].0, samples[samples.len() - 1].0);
    let n = samples.len().next_power_of_two();
    let dt = (t1 - t0) / (n - 1) as f64;
    let mut k = 0;
    let mut y: Vec<f64> = (0..n)
        .map(|m| {
            let t = t0 + m as f64 * dt;
            while k + 2 < samples.len() && samples[k + 1].0 < t {
                k += 1;
            }
            let (a, b) = (samples[k], samples[k + 1]);
            let w = if b.0 > a.0 {
                ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            a.1 + w * (b.1 - a.1)
        })
        .collect();
    let mean = y.iter().sum::<f64>() / n as f64;
    let mut gain = 0.0;
    for (m, v) in y.iter_mut().enumerate() {
        let hann = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * m as f64 / (n - 1) as f64).cos();
        gain += hann;
        *v = (*v - mean) * hann;
    }
    let mut buf: Vec<Complex<f64>> = y.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let mag: Vec<f64> = buf[..n / 2].iter().map(|c| c.norm()).collect();
    let Some((peak, &top)) = mag
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))
    else {
        return (0.0, 0.0);
    };
    if top <= 1e-12 * mag.iter().sum::<f64>().max(1e-300) || peak + 1 >= mag.len() {
        return (0.0, 0.0);
    }
    let (a, b, c) = (mag[peak - 1], mag[peak], mag[peak + 1]);
    let denom = a - 2.0 * b + c;
    let shift = if denom.abs() > 0.0 {
        (0.5 * (a - c) / denom).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    // The parabola's vertex height: the peak between the bins.
    let height = b - 0.25 * (a - c) * shift;
    ((peak as f64 + shift) / (n as f64 * dt), 2.0 * height / gain)
}

/// The Fourier series of the samples (t, y) at `frequency` over the longest whole number of
/// periods T from the first sample: the mean ȳ = (1/T) ∫ y dt and, for k = 1 … `harmonics`,
/// a_k = (2/T) ∫ (y − ȳ) cos 2πkft dt, b_k = (2/T) ∫ (y − ȳ) sin 2πkft dt (trapezoidal rule over
/// the samples as they are spaced). Noise at other frequencies (the inlet's column jolts every
/// few steps) averages out over the periods. `None` when the span holds no whole period or
/// the frequency is not positive.
pub fn fourier_series(
    samples: &[(f64, f64)],
    frequency: f64,
    harmonics: usize,
) -> Option<(f64, Vec<(f64, f64)>)> {
    let (first, last) = (samples.first()?, samples.last()?);
    if frequency.is_nan() || frequency <= 0.0 {
        return None;
    }
    let periods = ((last.0 - first.0) * frequency).floor();
    if periods < 1.0 {
        return None;
    }
    let end = first.0 + periods / frequency;
    let span: Vec<(f64, f64)> = samples.iter().copied().filter(|s| s.0 <= end).collect();
    let length = span[span.len() - 1].0 - span[0].0;
    if span.len() < 2 || length <= 0.0 {
        return None;
    }
    let integral = |f: &dyn Fn(f64, f64) -> f64| {
        span.windows(2)
            .map(|p| 0.5 * (p[1].0 - p[0].0) * (f(p[0].0, p[0].1) + f(p[1].0, p[1].1)))
            .sum::<f64>()
    };
    let mean = integral(&|_, y| y) / length;
    let terms = (1..=harmonics)
        .map(|k| {
            let w = 2.0 * std::f64::consts::PI * frequency * k as f64;
            (
                2.0 / length * integral(&|t, y| (y - mean) * (w * t).cos()),
                2.0 / length * integral(&|t, y| (y - mean) * (w * t).sin()),
            )
        })
        .collect();
    Some((mean, terms))
}

/// The amplitude √(a₁² + b₁²) of the samples' Fourier component at `frequency`
/// ([`fourier_series`]); 0 when the span holds no whole period.
pub fn harmonic_amplitude(samples: &[(f64, f64)], frequency: f64) -> f64 {
    fourier_series(samples, frequency, 1).map_or(0.0, |(_, t)| t[0].0.hypot(t[0].1))
}

/// The largest value over a period of the samples' Fourier series at the fundamental
/// `frequency` truncated after `harmonics` terms ([`fourier_series`]), found on 512 points of
/// the period: the maximum of the periodic signal without the noise that the largest sample
/// would pick up. NaN when the span holds no whole period.
pub fn periodic_maximum(samples: &[(f64, f64)], frequency: f64, harmonics: usize) -> f64 {
    let Some((mean, terms)) = fourier_series(samples, frequency, harmonics) else {
        return f64::NAN;
    };
    (0..512)
        .map(|m| {
            let phase = 2.0 * std::f64::consts::PI * m as f64 / 512.0;
            mean + terms
                .iter()
                .enumerate()
                .map(|(k, (a, b))| {
                    let x = (k + 1) as f64 * phase;
                    a * x.cos() + b * x.sin()
                })
                .sum::<f64>()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Whether the lift samples (t, C_L) show vortex shedding at `frequency`: the window holds at
/// least two periods, and the lift averaged over 1 D/U (which removes the step-to-step
/// pressure noise of the inlet's particle columns, with periods of a few steps, and keeps
/// 96 % of a shedding oscillation at St ≈ 0.2) has a dominant oscillation of amplitude above
/// 0.02. A steady wake's lift is noise about zero: its FFT peak is a noise frequency.
pub fn sheds(lift: &[(f64, f64)], frequency: f64) -> bool {
    let (Some(a), Some(b)) = (lift.first(), lift.last()) else {
        return false;
    };
    if frequency * (b.0 - a.0) < 2.0 {
        return false;
    }
    let (mut lo, mut hi, mut sum) = (0, 0, 0.0);
    let mut smooth = Vec::new();
    for s in lift {
        while hi < lift.len() && lift[hi].0 <= s.0 + 0.5 {
            sum += lift[hi].1;
            hi += 1;
        }
        while lift[lo].0 < s.0 - 0.5 {
            sum -= lift[lo].1;
            lo += 1;
        }
        // Only samples with the full 1 D/U around them.
        if s.0 - a.0 >= 0.5 && b.0 - s.0 >= 0.5 {
            smooth.push((s.0, sum / (hi - lo) as f64));
        }
    }
    dominant_frequency(&smooth).1 > 0.02
}

/// Runs the flow past the cylinder to `config.end_time`, calling `progress(t, c_d, c_l)` after
/// every step, and returns the statistics over the averaging window.
pub fn run_cylinder(
    config: &CylinderConfig,
    progress: &mut dyn FnMut(&CylinderFlow, f64, f64),
) -> Result<(CylinderReport, CylinderFlow)> {
    let start = std::time::Instant::now();
    let mut flow = CylinderFlow::new(config)?;
    let fluid_start = flow.sim.open_flow_counts().map_or(0, |c| c.fluid);
    let (mut fluid_min, mut fluid_max) = (fluid_start, fluid_start);
    let mut history = Vec::new();
    let mut control_volume = Vec::new();
    while flow.sim.time < config.end_time {
        let (cd, cl) = flow.step()?;
        history.push((flow.sim.time, cd, cl));
        // C = F/(½ ρ U² D) with ρ = U = D = 1.
        let g = flow.control_volume_force() * 2.0;
        control_volume.push(ControlVolumeSample {
            t: flow.sim.time,
            coefficients: (g[0], g[1]),
            momentum: flow.control_volume_momentum(),
        });
        if let Some(c) = flow.sim.open_flow_counts() {
            fluid_min = fluid_min.min(c.fluid);
            fluid_max = fluid_max.max(c.fluid);
        }
        progress(&flow, cd, cl);
    }
    let window: Vec<(f64, f64, f64)> = history
        .iter()
        .copied()
        .filter(|s| s.0 >= config.average_from)
        .collect();
    let cd_pair = window.iter().map(|s| s.1).sum::<f64>() / window.len().max(1) as f64;
    let in_window: Vec<ControlVolumeSample> = control_volume
        .iter()
        .copied()
        .filter(|s| s.t >= config.average_from)
        .collect();
    let cd_mean = control_volume_drag(&in_window);
    // The samples are in time order: the window's halves are its two slices at the middle.
    let middle = 0.5 * (config.average_from + config.end_time);
    let (first, second) = in_window.split_at(in_window.partition_point(|s| s.t < middle));
    let cd_halves = (control_volume_drag(first), control_volume_drag(second));
    let lift: Vec<(f64, f64)> = window.iter().map(|s| (s.0, s.2)).collect();
    let cl_mean = lift.iter().map(|s| s.1).sum::<f64>() / lift.len().max(1) as f64;
    let (frequency, cl_amp) = dominant_frequency(&lift);
    let strouhal = if sheds(&lift, frequency) {
        frequency
    } else {
        0.0
    };
    let drag: Vec<(f64, f64)> = window.iter().map(|s| (s.0, s.1)).collect();
    let cd_amp = harmonic_amplitude(&drag, 2.0 * strouhal);
    // The maxima over a period: the pair forces' series at the shedding frequency (four
    // harmonics: the drag oscillates at 2f, and at f too where the set-up is not symmetric),
    // the drag's shifted by the control volume's mean, the better estimate of it (README).
    let (cd_max, cl_max) = if strouhal > 0.0 {
        (
            periodic_maximum(&drag, strouhal, 4) - cd_pair + cd_mean,
            periodic_maximum(&lift, strouhal, 4),
        )
    } else {
        (cd_mean, cl_mean)
    };
    let window_length = match (lift.first(), lift.last()) {
        (Some(a), Some(b)) => b.0 - a.0,
        _ => 0.0,
    };
    let report = CylinderReport {
        benchmark: "cylinder",
        re: config.re,
        resolution: config.resolution,
        body_fitted: config.body_fitted,
        cd_mean,
        cd_pair,
        cl_mean,
        pressure_drop: flow.stagnation_pressure_drop(),
        negative_pressure: flow.negative_pressure(),
        cl_amp,
        cd_amp,
        cd_max,
        cl_max,
        strouhal,
        strouhal_ref: williamson_strouhal(config.re),
        window_periods: window_length * strouhal,
        window: window_length,
        cd_halves,
        recirculation_length: flow.recirculation_length(),
        particles: flow.sim.particles.len(),
        fluid_start,
        fluid_min,
        fluid_max,
        steps: flow.sim.steps,
        wall_s: start.elapsed().as_secs_f64(),
        history,
        control_volume,
    };
    Ok((report, flow))
}

/// Writes `cylinder_re{Re}_d{D/Δx}_forces.png` (the pair forces' C_D and C_L against t from
/// 2 D/U, with their means over 1 D/U, and the control volume's C_D over 1 D/U),
/// `cylinder_re{Re}_d{D/Δx}_vorticity.png` (the vorticity around and behind the cylinder at the
/// end) and `cylinder_re{Re}_d{D/Δx}_forces.csv` (t, the pair forces' C_D and C_L, the control
/// volume's surface integral as C_D and C_L, and its momentum) into `out`.
pub fn write_cylinder_outputs(
    report: &CylinderReport,
    flow: &CylinderFlow,
    out: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>> {
    use crate::io::plot::{
        LinearPanel, Marker, ParticleField, Series, draw_linear, draw_particle_field,
    };
    let tag = format!("cylinder_re{}_d{}", report.re, report.resolution);
    let mut text = String::from("t,cd,cl,cd_control_volume,cl_control_volume,px,py\n");
    for (s, e) in report.history.iter().zip(&report.control_volume) {
        text.push_str(&format!(
            "{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{:.8e},{:.8e}\n",
            s.0, s.1, s.2, e.coefficients.0, e.coefficients.1, e.momentum[0], e.momentum[1]
        ));
    }
    let csv = out.join(format!("{tag}_forces.csv"));
    std::fs::write(&csv, text).map_err(|source| Error::Io {
        path: csv.clone(),
        source,
    })?;
    // After the impulsive start (whose first steps' force dwarfs the rest): each step, and the
    // mean over the surrounding 1 D/U (the step-to-step pressure noise, with the period of the
    // inlet's particle columns, averaged out).
    let shown: Vec<(f64, f64, f64)> = report
        .history
        .iter()
        .copied()
        .filter(|s| s.0 >= 2.0)
        .collect();
    let series = |label: &str, pick: &dyn Fn(&(f64, f64, f64)) -> f64, color| Series {
        label: label.into(),
        points: shown.iter().map(|s| (s.0, pick(s))).collect(),
        color,
        marker: Marker::Circle,
        dashed: false,
    };
    let smooth = |label: &str, pick: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let (mut lo, mut hi, mut sum) = (0, 0, 0.0);
        let mut points = Vec::with_capacity(shown.len());
        for s in &shown {
            while hi < shown.len() && shown[hi].0 <= s.0 + 0.5 {
                sum += pick(&shown[hi]);
                hi += 1;
            }
            while shown[lo].0 < s.0 - 0.5 {
                sum -= pick(&shown[lo]);
                lo += 1;
            }
            points.push((s.0, sum / (hi - lo) as f64));
        }
        Series {
            label: label.into(),
            points,
            color: (0, 0, 0),
            marker: Marker::Circle,
            dashed: false,
        }
    };
    // The control volume's C_D over the surrounding 1 D/U (its momentum term needs a span).
    let cv = &report.control_volume;
    let (mut lo, mut hi) = (0, 0);
    let mut cv_points = Vec::new();
    for s in cv.iter().filter(|s| s.t >= 2.0) {
        while hi < cv.len() && cv[hi].t <= s.t + 0.5 {
            hi += 1;
        }
        while cv[lo].t < s.t - 0.5 {
            lo += 1;
        }
        cv_points.push((s.t, control_volume_drag(&cv[lo..hi])));
    }
    let control_volume_mean = Series {
        label: "control volume, mean over 1 D/U".into(),
        points: cv_points,
        color: (44, 160, 44),
        marker: Marker::Circle,
        dashed: false,
    };
    let forces = out.join(format!("{tag}_forces.png"));
    draw_linear(
        &forces,
        &[
            LinearPanel {
                title: format!("Re = {}: drag coefficient", report.re),
                x_label: "t U/D".into(),
                y_label: "C_D".into(),
                series: vec![
                    series("C_D", &|s| s.1, (31, 119, 180)),
                    smooth("mean over 1 D/U", &|s| s.1),
                    control_volume_mean,
                ],
            },
            LinearPanel {
                title: format!("Re = {}: lift coefficient", report.re),
                x_label: "t U/D".into(),
                y_label: "C_L".into(),
                series: vec![
                    series("C_L", &|s| s.2, (214, 39, 40)),
                    smooth("mean over 1 D/U", &|s| s.2),
                ],
            },
        ],
        1400,
        500,
    )?;
    let omega = flow.vorticity();
    let p = &flow.sim.particles;
    let (c, half) = (flow.centre, 0.5 * flow.config.width.min(8.0));
    let (mut points, mut value) = (Vec::new(), Vec::new());
    for (i, &w) in omega.iter().enumerate() {
        let x = p.position[i];
        let inside = x[0] > c[0] - 3.0
            && x[0] < (c[0] + 2.0 * half + 3.0).min(flow.config.length)
            && (x[1] - c[1]).abs() < half;
        if inside && (p.kind[i] == ParticleKind::Fluid || p.body[i] != NO_BODY) {
            points.push((x[0], x[1]));
            value.push(w);
        }
    }
    let vort = out.join(format!("{tag}_vorticity.png"));
    draw_particle_field(
        &vort,
        &ParticleField {
            title: &format!(
                "Re = {}, D/Δx = {}, t = {:.1} D/U: vorticity −2 (blue) to 2 (red) U/D",
                report.re, report.resolution, flow.sim.time
            ),
            points: &points,
            value: &value,
            range: (-2.0, 2.0),
            size: flow.dx,
            arrows: &[],
        },
        900,
    )?;
    Ok(vec![csv, forces, vort])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominant_frequency_finds_a_noisy_sine() {
        // y = 0.3 + 0.7 sin(2π 0.165 t) plus a faster, weaker tone, unevenly sampled.
        let samples: Vec<(f64, f64)> = (0..3000)
            .map(|k| {
                let t = 20.0 + 0.02 * k as f64 + 0.004 * ((k * 7919) % 13) as f64 / 13.0;
                let y = 0.3
                    + 0.7 * (2.0 * std::f64::consts::PI * 0.165 * t).sin()
                    + 0.1 * (2.0 * std::f64::consts::PI * 2.3 * t).sin();
                (t, y)
            })
            .collect();
        let (f, a) = dominant_frequency(&samples);
        assert!((f / 0.165 - 1.0).abs() < 0.01, "frequency {f}");
        assert!((a / 0.7 - 1.0).abs() < 0.05, "amplitude {a}");
        assert_eq!(dominant_frequency(&samples[..10]), (0.0, 0.0));
    }

    #[test]
    fn shedding_is_told_from_inlet_noise() {
        // A shedding lift 0.3 sin(2π 0.165 t) and a steady wake's lift: noise of amplitude
        // 0.1 at a period of four steps (Δt = 0.025), over 20 D/U.
        let t = |k: usize| 60.0 + 0.025 * k as f64;
        let noise = |k: usize| 0.1 * [1.0, -0.6, 0.3, -0.7][k % 4];
        let shed: Vec<(f64, f64)> = (0..2400)
            .map(|k| {
                let y = 0.3 * (2.0 * std::f64::consts::PI * 0.165 * t(k)).sin();
                (t(k), y + noise(k))
            })
            .collect();
        let steady: Vec<(f64, f64)> = (0..800).map(|k| (t(k), noise(k))).collect();
        let (f, _) = dominant_frequency(&shed);
        assert!(sheds(&shed, f));
        let (f, a) = dominant_frequency(&steady);
        assert!(
            a > 0.02,
            "the raw noise alone passes an amplitude test: {a}"
        );
        assert!(!sheds(&steady, f));
        // Two periods at least: 20 D/U at St = 0.165 holds 3.3.
        assert!(!sheds(&shed[..400], 0.165));
    }

    #[test]
    fn periodic_maximum_reads_a_known_signal_through_step_noise() {
        // A DFG-like drag 3.2 + 0.03 sin(2π 0.6 t) + 0.01 cos(2π 0.3 t) on unevenly spaced
        // samples with noise of amplitude 0.2 at a period of four steps: its largest value over
        // a period, found on a fine grid of the exact signal, and the amplitude at 0.6.
        let f = 0.3;
        let w = 2.0 * std::f64::consts::PI * f;
        let exact = |t: f64| 3.2 + 0.03 * (2.0 * w * t).sin() + 0.01 * (w * t).cos();
        let mut t = 30.0;
        let samples: Vec<(f64, f64)> = (0..4000)
            .map(|k| {
                t += 0.0075 + 0.0002 * (k % 3) as f64;
                (t, exact(t) + 0.2 * [1.0, -0.6, 0.3, -0.7][k % 4])
            })
            .collect();
        let truth = (0..100_000)
            .map(|m| exact(m as f64 / 100_000.0 / f))
            .fold(f64::NEG_INFINITY, f64::max);
        let max = periodic_maximum(&samples, f, 4);
        assert!((max - truth).abs() < 2e-3, "{max} against {truth}");
        let a = harmonic_amplitude(&samples, 2.0 * f);
        assert!((a - 0.03).abs() < 2e-3, "amplitude {a}");
        assert!(periodic_maximum(&samples[..100], f, 4).is_nan());
    }

    #[test]
    fn williamson_relation_at_re_100() {
        // The tabulated value in reference/cylinder_strouhal_williamson1998.csv.
        assert!((williamson_strouhal(100.0) - 0.16434).abs() < 1e-5);
    }
}
