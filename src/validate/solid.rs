//! `ryushi validate solid`: total-Lagrangian SPH against closed forms (solid_benchmarks.md §4–5,
//! NOTES §5.6): the Gray–Monaghan–Swift cantilever plate's first-mode period, uniaxial and
//! biaxial compression and tension of a Mohr–Coulomb block between frictionless platens, and the
//! Brazilian splitting test. All in 2D plane strain, per metre of depth.

mod plot;

pub use plot::plot_solid;

use crate::solid::{
    DpMatching, Elastic, J2, MohrCoulomb, Platen, PlatenContact, Solid, SolidGradient,
    SolidMaterial, SolidOptions, SurfaceLoad, face_particles,
};
use crate::{Error, Result};
use nalgebra::{SVector, Vector2, Vector3};
use serde::Serialize;
use std::time::Instant;

/// Resolutions and numerical settings of the solid benchmarks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidBenchConfig {
    /// Particles across the plate thickness H (10 in the acceptance run).
    pub plate_layers: usize,
    /// Initial tip velocity over the bulk sound speed, V_f (small: linear vibration).
    pub plate_vf: f64,
    /// Particles across the width of the compression/tension block (its height is twice that).
    pub block_particles: usize,
    /// Particles across the Brazilian disc's diameter.
    pub disc_particles: usize,
    /// Particles across the width of the 3D J2 tension block (its height is twice that).
    pub j2_particles: usize,
    /// Kelvin–Voigt damping ζ of the J2 test. Its viscous stress ζ ρ₀ c_p h ε̇, with
    /// ε̇ ≈ 5 ε_y / (0.875 · 30 H/c_p), is ≈ 0.19 ζ (h/H) ρ₀c_p² ε_y ≈ 0.033 ζ σ_y at 5
    /// particles across (h/H = 0.13, ρ₀c_p² = 1.35 E): ζ = 0.05 keeps this bias of the measured
    /// stress below 0.2 % of σ_y (the block tests' ζ = 0.2 would give 0.7 %).
    pub j2_viscosity: f64,
    /// Hourglass coefficient α_HG.
    pub hourglass: f64,
    /// Kelvin–Voigt damping ζ of the quasi-static tests (the plate runs undamped).
    pub viscosity: f64,
    /// Loading time of the quasi-static tests in elastic wave transit times of the specimen.
    pub load_transits: f64,
    /// Reference gradient of F in the quasi-static (damped) tests: the corrected one (the
    /// 2nd-order gradient with Kelvin–Voigt damping was unstable at the default time step).
    pub gradient: SolidGradient,
    /// Reference gradient of F in the (undamped) plate: 2nd order, whose exact strains of the
    /// bending field at the free surfaces make the period converge much faster.
    pub plate_gradient: SolidGradient,
}

impl Default for SolidBenchConfig {
    fn default() -> Self {
        SolidBenchConfig {
            plate_layers: 10,
            plate_vf: 0.005,
            block_particles: 40,
            disc_particles: 60,
            j2_particles: 12,
            j2_viscosity: 0.05,
            hourglass: 1.0,
            viscosity: 0.2,
            load_transits: 60.0,
            gradient: SolidGradient::Corrected,
            plate_gradient: SolidGradient::SecondOrder,
        }
    }
}

impl SolidBenchConfig {
    /// Rejects resolutions too coarse for a kernel support and non-physical settings.
    pub fn validate(&self) -> Result<()> {
        for (name, n, min) in [
            ("plate layers", self.plate_layers, 3),
            ("block particles", self.block_particles, 4),
            ("disc particles", self.disc_particles, 10),
            ("J2 block particles", self.j2_particles, 4),
        ] {
            if n < min {
                return Err(Error::invalid(
                    format!("{name} {n}"),
                    format!("at least {min}"),
                ));
            }
        }
        if !(self.plate_vf.is_finite() && self.plate_vf > 0.0 && self.plate_vf <= 0.1) {
            return Err(Error::invalid(
                format!("plate V_f {}", self.plate_vf),
                "a velocity factor in (0, 0.1]",
            ));
        }
        if !(self.load_transits.is_finite() && self.load_transits >= 5.0) {
            return Err(Error::invalid(
                format!("loading time {} transit times", self.load_transits),
                "at least 5 wave transit times (quasi-static)",
            ));
        }
        let ok = self.hourglass.is_finite()
            && self.hourglass >= 0.0
            && self.viscosity.is_finite()
            && self.viscosity >= 0.0
            && self.j2_viscosity.is_finite()
            && self.j2_viscosity >= 0.0;
        if !ok {
            return Err(Error::invalid(
                "hourglass coefficient or viscosity",
                "finite values ≥ 0",
            ));
        }
        Ok(())
    }
}

/// One benchmark's outcome, as printed by `--json`.
#[derive(Debug, Clone, Serialize)]
pub struct SolidResult {
    /// Sub-benchmark name (`plate_period`, `uniaxial_compression`, …).
    pub name: String,
    /// Simulated value.
    pub measured: f64,
    /// Closed-form value.
    pub expected: f64,
}

/// A curve for the plots: label and (x, y) points.
#[derive(Debug, Clone, Default)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// Everything `ryushi validate solid` produces.
#[derive(Debug, Clone, Serialize)]
pub struct SolidReport {
    /// Always `"solid"`.
    pub benchmark: &'static str,
    /// One entry per sub-benchmark.
    pub results: Vec<SolidResult>,
    /// Plate tip deflection y(t) (m against s).
    #[serde(skip)]
    pub plate_tip: Curve,
    /// Axial stress against axial strain of every block test (Pa against −).
    #[serde(skip)]
    pub stress_strain: Vec<Curve>,
    /// Axial stress against axial log strain of the 3D J2 tension test (Pa against −).
    #[serde(skip)]
    pub j2_curve: Curve,
    /// Brazilian load 2P/(πD) against platen closure over D.
    #[serde(skip)]
    pub brazilian_curve: Curve,
    /// Brazilian disc at the first cut-off: positions and largest principal stress (Pa).
    #[serde(skip)]
    pub brazilian_disc: Vec<((f64, f64), f64)>,
    /// The first cut-off particle's position.
    #[serde(skip)]
    pub brazilian_origin: (f64, f64),
    /// Wall time of each sub-benchmark (s).
    #[serde(skip)]
    pub wall_times: Vec<(String, f64)>,
}

// ------------------------------------------------------------------------------------------
// Plate (solid_benchmarks.md §4)

/// Geometry and material of the Gray–Monaghan–Swift plate (solid_benchmarks.md §4).
pub const PLATE_LENGTH: f64 = 0.2;
/// Plate thickness H (m).
pub const PLATE_THICKNESS: f64 = 0.02;
/// Plate material: ρ = 1000 kg/m³, E = 2 MPa, ν = 0.3975.
pub const PLATE_MATERIAL: Elastic = Elastic {
    density: 1000.0,
    young: 2.0e6,
    poisson: 0.3975,
};
/// First root of cos z cosh z = −1.
pub const KL_FIRST_MODE: f64 = 1.875104;

/// First-mode period of a plane-strain Euler–Bernoulli cantilever, T = 2π/ω with
/// ω² = E H² k⁴ / (12 ρ (1 − ν²)), k = 1.875104/L (solid_benchmarks.md §4: 0.2540 s).
pub fn plate_period_expected() -> f64 {
    let e = PLATE_MATERIAL;
    let k = KL_FIRST_MODE / PLATE_LENGTH;
    let omega2 = e.young * PLATE_THICKNESS.powi(2) * k.powi(4)
        / (12.0 * e.density * (1.0 - e.poisson * e.poisson));
    2.0 * std::f64::consts::PI / omega2.sqrt()
}

/// The plate's initial transverse velocity v_y(x) = V_f c₀ [M (cos kx − cosh kx) −
/// N (sin kx − sinh kx)] / Q (solid_benchmarks.md §4; zero for x ≤ 0, in the clamp).
pub fn plate_initial_velocity(x: f64, vf: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let kl = 1.875;
    let k = kl / PLATE_LENGTH;
    let m = kl.sin() + kl.sinh();
    let n = kl.cos() + kl.cosh();
    let q = 2.0 * (kl.cos() * kl.sinh() - kl.sin() * kl.cosh());
    let c0 = PLATE_MATERIAL.bulk_sound_speed();
    vf * c0 * (m * ((k * x).cos() - (k * x).cosh()) - n * ((k * x).sin() - (k * x).sinh())) / q
}

/// Runs the plate with `layers` particles across H for about 2¼ nominal periods and returns the
/// measured period (from the up- and down-crossings of the tip deflection after the first) and
/// the tip trajectory. The clamp is three particle columns at x < 0 held fixed.
pub fn run_plate(
    layers: usize,
    vf: f64,
    hourglass: f64,
    gradient: SolidGradient,
) -> Result<(f64, Curve)> {
    let dx = PLATE_THICKNESS / layers as f64;
    let columns = (PLATE_LENGTH / dx).round() as usize;
    let clamp_columns = 3;
    let mut pos = Vec::new();
    for i in 0..columns + clamp_columns {
        for j in 0..layers {
            let x = (i as f64 - clamp_columns as f64 + 0.5) * dx;
            let y = -0.5 * PLATE_THICKNESS + (j as f64 + 0.5) * dx;
            pos.push(Vector2::new(x, y));
        }
    }
    let opts = SolidOptions {
        hourglass,
        gradient,
        ..SolidOptions::default()
    };
    let mut body = Solid::new(pos, dx, SolidMaterial::NeoHookean(PLATE_MATERIAL), opts)?;
    body.clamp(|_, x| x[0] < 0.0);
    body.set_velocity(|_, x| Vector2::new(0.0, plate_initial_velocity(x[0], vf)));
    let tip: Vec<usize> = face_particles(&body.reference().position, 0, true, 0.25 * dx);
    let t_end = 2.3 * plate_period_expected();
    let mut curve = Curve {
        label: format!("TLSPH, H/Δx = {layers}"),
        points: Vec::new(),
    };
    let mut crossings = Vec::new();
    let mut last = (0.0, 0.0);
    while body.time() < t_end {
        body.step()?;
        let y = tip.iter().map(|&i| body.position[i][1]).sum::<f64>() / tip.len() as f64;
        let t = body.time();
        if body.steps() % 20 == 0 {
            curve.points.push((t, y));
        }
        if body.steps() > 1 && last.1 * y < 0.0 {
            crossings.push(last.0 + (t - last.0) * last.1 / (last.1 - y));
        }
        last = (t, y);
    }
    if crossings.len() < 3 {
        return Err(Error::StepFailed {
            step: body.steps(),
            time: body.time(),
            message: format!(
                "the plate tip crossed zero only {} times; no period",
                crossings.len()
            ),
        });
    }
    let n = crossings.len() - 1;
    let period = 2.0 * (crossings[n] - crossings[0]) / n as f64;
    Ok((period, curve))
}

// ------------------------------------------------------------------------------------------
// Block tests

/// Width W of the test block (m); its height is 2W.
pub const BLOCK_WIDTH: f64 = 1.0;

/// The block tests' rock-like Mohr–Coulomb material: ρ = 2000, E = 100 MPa, ν = 0.25,
/// c = 100 kPa, φ = ψ = 30° (associated, so the plane-strain Drucker–Prager match reproduces
/// Mohr–Coulomb exactly), σ_t = 30 kPa, brittle cut-off.
pub fn block_material() -> MohrCoulomb {
    MohrCoulomb {
        elastic: Elastic {
            density: 2000.0,
            young: 1e8,
            poisson: 0.25,
        },
        cohesion: 1e5,
        friction_angle: 30f64.to_radians(),
        dilatancy_angle: 30f64.to_radians(),
        tension_cutoff: 3e4,
        brittle: true,
        matching: DpMatching::PlaneStrain,
    }
}

/// Which block test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BlockTest {
    /// Frictionless platens push, sides free (confining 0) or under a confining pressure (Pa).
    Compression {
        /// Confining pressure σ₃ on the sides (Pa, ≥ 0).
        confining: f64,
    },
    /// Bonded platens pull, sides free.
    UniaxialTension,
    /// Bonded platens on all four sides pull with equal strain rates.
    BiaxialTension,
}

/// A block test's outcome: the peak axial stress magnitude (Pa) and the stress–strain curve.
#[derive(Debug, Clone)]
pub struct BlockOutcome {
    /// Peak of |axial Cauchy stress| = platen load / current width (Pa).
    pub peak: f64,
    /// Axial stress magnitude against axial strain magnitude.
    pub curve: Curve,
    /// Reference position of the first particle that reached the tension cut-off, if any.
    pub first_crack: Option<(f64, f64)>,
}

/// Runs a block test with `n` particles across the width W (2n along the height H = 2W):
/// after a confining pressure is ramped on (if any), the top platen moves with a smoothly ramped
/// speed to an axial strain of 4 × the elastic strain at the expected peak over `load_transits`
/// P-wave transit times H/c_p. The axial stress is the mean of the two platen loads divided by
/// the current width (current volume / platen gap).
pub fn run_block(
    test: BlockTest,
    material: &MohrCoulomb,
    n: usize,
    cfg: &SolidBenchConfig,
) -> Result<BlockOutcome> {
    let w = BLOCK_WIDTH;
    let h = 2.0 * w;
    let dx = w / n as f64;
    let pos =
        crate::scene::lattice_points::<2>(SVector::from([0.5 * dx, 0.5 * dx]), dx, [n, 2 * n]);
    let opts = SolidOptions {
        hourglass: cfg.hourglass,
        viscosity: cfg.viscosity,
        gradient: cfg.gradient,
        ..SolidOptions::default()
    };
    // The compression closed forms are Mohr–Coulomb's alone: the compression tests run
    // without the cut-off (a brittle cut-off would crack the contact rows, where the discrete
    // stress is least accurate, before the shear limit is reached).
    let mut material = *material;
    if matches!(test, BlockTest::Compression { .. }) {
        material.tension_cutoff = f64::INFINITY;
    }
    let material = &material;
    let mut body = Solid::new(pos, dx, SolidMaterial::MohrCoulomb(*material), opts)?;
    let e = material.elastic;
    let plane_modulus = e.young / (1.0 - e.poisson * e.poisson);
    let (expected, tension) = match test {
        BlockTest::Compression { confining } => (material.confined_strength(confining), false),
        _ => (material.tension_cutoff, true),
    };
    let transit = h / e.p_wave_speed();
    let confine_time = match test {
        BlockTest::Compression { confining } if confining > 0.0 => 10.0 * transit,
        _ => 0.0,
    };
    let load_time = cfg.load_transits * transit;
    let target_strain = 4.0 * expected / plane_modulus;
    // Average speed over the ramp (a quarter of the loading time) is half the full speed.
    let speed = target_strain * h / (load_time * (1.0 - 0.25 * 0.5));
    let sign = if tension { 1.0 } else { -1.0 };
    let contact = if tension {
        PlatenContact::Symmetric
    } else {
        PlatenContact::Frictionless
    };
    let bottom = body.add_platen(Platen {
        normal: Vector2::new(0.0, 1.0),
        point: Vector2::new(0.0, 0.0),
        velocity: Vector2::zeros(),
        start: 0.0,
        ramp: 0.0,
        offset: 0.5 * dx,
        contact,
    })?;
    let top = body.add_platen(Platen {
        normal: Vector2::new(0.0, -1.0),
        point: Vector2::new(0.0, h),
        velocity: Vector2::new(0.0, sign * speed),
        start: confine_time,
        ramp: 0.25 * load_time,
        offset: 0.5 * dx,
        contact,
    })?;
    let mut sides = Vec::new();
    match test {
        BlockTest::Compression { confining } if confining > 0.0 => {
            for (upper, nx) in [(false, -1.0), (true, 1.0)] {
                let particles = face_particles(&body.reference().position, 0, upper, 0.25 * dx);
                let m = particles.len();
                body.add_surface_load(SurfaceLoad {
                    particles,
                    normal: vec![Vector2::new(nx, 0.0); m],
                    area: vec![dx; m],
                    pressure: confining,
                    ramp: 0.8 * confine_time,
                })?;
            }
        }
        BlockTest::BiaxialTension => {
            sides.push(body.add_platen(Platen {
                normal: Vector2::new(1.0, 0.0),
                point: Vector2::new(0.0, 0.0),
                velocity: Vector2::zeros(),
                start: 0.0,
                ramp: 0.0,
                offset: 0.5 * dx,
                contact,
            })?);
            sides.push(body.add_platen(Platen {
                normal: Vector2::new(-1.0, 0.0),
                point: Vector2::new(w, 0.0),
                velocity: Vector2::new(speed * w / h, 0.0),
                start: 0.0,
                ramp: 0.25 * load_time,
                offset: 0.5 * dx,
                contact,
            })?);
        }
        _ => {}
    }
    let t_end = confine_time + load_time;
    let mut curve = Curve::default();
    let mut peak: f64 = 0.0;
    let mut gap0 = None;
    let mut first_crack = None;
    while body.time() < t_end {
        body.step()?;
        if first_crack.is_none() {
            if let Some(i) = body.material_state().iter().position(|s| s.cracked) {
                let x = body.reference().position[i];
                first_crack = Some((x[0], x[1]));
            }
        }
        let gap = |a: usize, b: usize| -> f64 {
            let (pa, pb) = (
                body.platen(a).expect("added"),
                body.platen(b).expect("added"),
            );
            (pb.point - pa.point).dot(&pa.normal)
        };
        let height = gap(bottom, top);
        let volume: f64 = body
            .deformation()
            .iter()
            .zip(&body.reference().volume)
            .map(|(f, v)| f.determinant() * v)
            .sum();
        let load = |k: usize| {
            let p = body.platen(k).expect("added");
            -body.platen_reaction(k).expect("added").dot(&p.normal) * sign
        };
        let stress = 0.5 * (load(bottom) + load(top)) / (volume / height);
        let h0 = *gap0.get_or_insert(h);
        if body.time() >= confine_time {
            let strain = (h0 - height).abs() / h0;
            peak = peak.max(stress);
            if body.steps() % 10 == 0 {
                curve.points.push((strain, stress));
            }
        } else {
            gap0 = Some(height);
        }
    }
    Ok(BlockOutcome {
        peak,
        curve,
        first_crack,
    })
}

// ------------------------------------------------------------------------------------------
// Brazilian test (NOTES §5.6, solid_benchmarks.md §5)

/// The Brazilian disc's material: ρ = 2000, E = 100 MPa, ν = 0.25, σ_t = 1 MPa (brittle),
/// c = 10 MPa, φ = ψ = 30° (shear strength well above the contact stresses, so only the
/// cut-off fails). σ_t/E = 0.01 makes the flat platens' Hertzian contact spread over ±10°.
pub fn disc_material() -> MohrCoulomb {
    MohrCoulomb {
        elastic: Elastic {
            density: 2000.0,
            young: 1e8,
            poisson: 0.25,
        },
        cohesion: 1e7,
        friction_angle: 30f64.to_radians(),
        dilatancy_angle: 30f64.to_radians(),
        tension_cutoff: 1e6,
        brittle: true,
        matching: DpMatching::PlaneStrain,
    }
}

/// Disc diameter D (m).
pub const DISC_DIAMETER: f64 = 1.0;

/// The Brazilian outcome.
#[derive(Debug, Clone)]
pub struct BrazilianOutcome {
    /// Indirect tensile strength 2 P_max / (π D) (Pa).
    pub strength: f64,
    /// Distance of the first cut-off particle from the disc centre, over D.
    pub origin_distance: f64,
    /// Where that particle was.
    pub origin: (f64, f64),
    /// 2P/(πD) against closure/D.
    pub curve: Curve,
    /// Particles and their largest principal stress at the first cut-off.
    pub snapshot: Vec<((f64, f64), f64)>,
}

/// Runs the Brazilian test with `n` particles across D: two frictionless flat platens close on
/// the disc symmetrically, ramped smoothly, reaching a closure of 0.06 D in `load_transits` ×
/// 2.5 transit times D/c_p; stops when the load has fallen 10 % below its peak after the
/// cut-off was first reached, and reports that first peak.
pub fn run_brazilian(
    material: &MohrCoulomb,
    n: usize,
    cfg: &SolidBenchConfig,
) -> Result<BrazilianOutcome> {
    let d = DISC_DIAMETER;
    let r = 0.5 * d;
    let dx = d / n as f64;
    let half = n as f64 / 2.0;
    let mut pos = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let p = Vector2::new((i as f64 + 0.5 - half) * dx, (j as f64 + 0.5 - half) * dx);
            if p.norm() < r {
                pos.push(p);
            }
        }
    }
    let opts = SolidOptions {
        hourglass: cfg.hourglass,
        viscosity: cfg.viscosity,
        gradient: cfg.gradient,
        ..SolidOptions::default()
    };
    let mut body = Solid::new(pos, dx, SolidMaterial::MohrCoulomb(*material), opts)?;
    let y_max = body.position.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
    let transit = d / material.elastic.p_wave_speed();
    let load_time = 2.5 * cfg.load_transits * transit;
    let closure = 0.06 * d;
    let speed = 0.5 * closure / (load_time * (1.0 - 0.125));
    let mut platens = [0; 2];
    for (k, s) in [1.0f64, -1.0].iter().enumerate() {
        platens[k] = body.add_platen(Platen {
            normal: Vector2::new(0.0, -s),
            point: Vector2::new(0.0, s * (y_max + 0.5 * dx)),
            velocity: Vector2::new(0.0, -s * speed),
            start: 0.0,
            ramp: 0.25 * load_time,
            offset: 0.5 * dx,
            contact: PlatenContact::Frictionless,
        })?;
    }
    let mut curve = Curve::default();
    let mut peak: f64 = 0.0;
    let mut origin = None;
    let mut snapshot = Vec::new();
    let gap0 = 2.0 * (y_max + 0.5 * dx);
    while body.time() < load_time {
        body.step()?;
        let load: f64 = platens
            .iter()
            .map(|&k| {
                let p = body.platen(k).expect("added");
                body.platen_reaction(k).expect("added").dot(&p.normal)
            })
            .sum::<f64>()
            * 0.5;
        let sigma = 2.0 * load / (std::f64::consts::PI * d);
        peak = peak.max(sigma);
        let gap = (body.platen(platens[1]).expect("added").point
            - body.platen(platens[0]).expect("added").point)
            .norm();
        if body.steps() % 10 == 0 {
            curve.points.push(((gap0 - gap) / d, sigma));
        }
        if origin.is_none() {
            let states = body.material_state();
            let first = (0..body.len())
                .filter(|&i| states[i].cracked)
                .max_by(|&a, &b| {
                    states[a]
                        .trial_max_principal
                        .total_cmp(&states[b].trial_max_principal)
                });
            if let Some(i) = first {
                origin = Some(i);
                snapshot = body
                    .position
                    .iter()
                    .zip(states)
                    .map(|(p, s)| ((p[0], p[1]), s.trial_max_principal))
                    .collect();
            }
        }
        // The splitting load is the first peak: once the cut-off has been reached, stop when
        // the load has dropped by 10 % (the crack has run; a cracked disc then carries a rising
        // load again as two halves pressed together, which is not the tensile strength).
        if origin.is_some() && sigma < 0.9 * peak {
            break;
        }
    }
    let Some(i) = origin else {
        return Err(Error::StepFailed {
            step: body.steps(),
            time: body.time(),
            message: "the Brazilian disc never reached its tension cut-off".into(),
        });
    };
    let (top, bottom) = (
        body.platen(platens[0]).expect("added").point,
        body.platen(platens[1]).expect("added").point,
    );
    let centre = (top + bottom) * 0.5;
    let p = snapshot[i].0;
    let origin_distance = (Vector2::new(p.0, p.1) - centre).norm() / d;
    Ok(BrazilianOutcome {
        strength: peak,
        origin_distance,
        origin: p,
        curve,
        snapshot,
    })
}

// ------------------------------------------------------------------------------------------
// J2 (von Mises) uniaxial tension in 3D

/// The J2 check's steel-like material: ρ = 7800 kg/m³, E = 200 GPa, ν = 0.3, σ_y = 250 MPa,
/// perfectly plastic (H = 0).
pub fn j2_material() -> J2 {
    J2 {
        elastic: Elastic {
            density: 7800.0,
            young: 2e11,
            poisson: 0.3,
        },
        yield_stress: 2.5e8,
        hardening: 0.0,
    }
}

/// The 3D J2 tension test's outcome.
#[derive(Debug, Clone)]
pub struct J2Outcome {
    /// Mean axial Cauchy stress over the axial log strains 3 ε_y … 5 ε_y (ε_y = σ_y/E): the
    /// perfectly plastic plateau, closed form σ_y + H ε̄ᵖ (Pa).
    pub plateau: f64,
    /// Axial Cauchy stress when the axial log strain first reaches ε_y/2 (Pa).
    pub elastic_stress: f64,
    /// Its closed form for Hencky elasticity in uniaxial stress: τ = E ln λ, σ = τ/J, with λ the
    /// platen stretch and J = V/V⁰ measured at the same step (Pa).
    pub elastic_expected: f64,
    /// Axial stress against axial log strain.
    pub curve: Curve,
}

/// Runs uniaxial tension of a J2 block (W × W × 2W, `n` particles across W) in 3D between two
/// symmetry platens (frictionless, bonded through mirror particles), its four sides free, to an
/// axial log strain of 5 ε_y over `cfg.load_transits` / 2 P-wave transit times of its height,
/// with the Kelvin–Voigt damping `cfg.j2_viscosity`. The stress is homogeneous (uniaxial), so
/// the closed forms are those of one material point: σ = E ln λ / J in the elastic range and
/// the plateau σ_y (perfect plasticity) after yield.
pub fn run_j2_tension_3d(material: &J2, n: usize, cfg: &SolidBenchConfig) -> Result<J2Outcome> {
    let w = BLOCK_WIDTH;
    let h = 2.0 * w;
    let dx = w / n as f64;
    let pos = crate::scene::lattice_points::<3>(SVector::repeat(0.5 * dx), dx, [n, n, 2 * n]);
    let opts = SolidOptions {
        hourglass: cfg.hourglass,
        viscosity: cfg.j2_viscosity,
        gradient: cfg.gradient,
        ..SolidOptions::default()
    };
    let mut body = Solid::new(pos, dx, SolidMaterial::J2(*material), opts)?;
    let e = material.elastic;
    let yield_strain = material.yield_stress / e.young;
    let transit = h / e.p_wave_speed();
    let load_time = 0.5 * cfg.load_transits * transit;
    let target = 5.0 * yield_strain;
    let speed = h * target.exp_m1() / (load_time * (1.0 - 0.25 * 0.5));
    let platen = |normal: Vector3<f64>, point: Vector3<f64>, velocity: Vector3<f64>| Platen {
        normal,
        point,
        velocity,
        start: 0.0,
        ramp: 0.25 * load_time,
        offset: 0.5 * dx,
        contact: PlatenContact::Symmetric,
    };
    let bottom = body.add_platen(platen(Vector3::z(), Vector3::zeros(), Vector3::zeros()))?;
    let top = body.add_platen(platen(
        -Vector3::z(),
        Vector3::new(0.0, 0.0, h),
        Vector3::new(0.0, 0.0, speed),
    ))?;
    let volume0: f64 = body.reference().volume[..body.len()].iter().sum();
    let mut curve = Curve {
        label: format!("J2 uniaxial tension, 3D, {n} across"),
        points: Vec::new(),
    };
    let (mut plateau_sum, mut plateau_count) = (0.0, 0usize);
    let mut elastic = None;
    loop {
        body.step()?;
        let (pb, pt) = (
            body.platen(bottom).expect("added"),
            body.platen(top).expect("added"),
        );
        let height = (pt.point - pb.point).dot(&pb.normal);
        let strain = (height / h).ln();
        let volume: f64 = body
            .deformation()
            .iter()
            .zip(&body.reference().volume)
            .map(|(f, v)| f.determinant() * v)
            .sum();
        let load = |k: usize| {
            let p = body.platen(k).expect("added");
            -body.platen_reaction(k).expect("added").dot(&p.normal)
        };
        let stress = 0.5 * (load(bottom) + load(top)) / (volume / height);
        if body.steps() % 10 == 0 {
            curve.points.push((strain, stress));
        }
        if elastic.is_none() && strain >= 0.5 * yield_strain {
            elastic = Some((stress, e.young * strain * volume0 / volume));
        }
        if strain >= 3.0 * yield_strain {
            plateau_sum += stress;
            plateau_count += 1;
        }
        if strain >= target {
            break;
        }
        if body.time() > 2.0 * load_time {
            return Err(Error::StepFailed {
                step: body.steps(),
                time: body.time(),
                message: "the J2 block did not reach its target strain".into(),
            });
        }
    }
    let (elastic_stress, elastic_expected) = elastic.expect("the target strain is past ε_y/2");
    Ok(J2Outcome {
        plateau: plateau_sum / plateau_count.max(1) as f64,
        elastic_stress,
        elastic_expected,
        curve,
    })
}

// ------------------------------------------------------------------------------------------

/// Confining pressures of `biaxial_compression_1..3`, in units of the cohesion.
pub const CONFINING_OVER_COHESION: [f64; 3] = [0.5, 1.0, 2.0];

/// Runs every sub-benchmark, logging progress through `log`.
pub fn run_solid(cfg: &SolidBenchConfig, log: &mut dyn FnMut(String)) -> Result<SolidReport> {
    cfg.validate()?;
    let mut report = SolidReport {
        benchmark: "solid",
        results: Vec::new(),
        plate_tip: Curve::default(),
        stress_strain: Vec::new(),
        j2_curve: Curve::default(),
        brazilian_curve: Curve::default(),
        brazilian_disc: Vec::new(),
        brazilian_origin: (0.0, 0.0),
        wall_times: Vec::new(),
    };
    let push = |report: &mut SolidReport,
                name: &str,
                measured: f64,
                expected: f64,
                t: Instant,
                log: &mut dyn FnMut(String)| {
        let secs = t.elapsed().as_secs_f64();
        log(format!(
            "{name:<24} measured {measured:.6e}  expected {expected:.6e}  error {:+.2} %  ({secs:.1} s)",
            100.0 * (measured - expected) / if expected != 0.0 { expected } else { 1.0 }
        ));
        report.results.push(SolidResult {
            name: name.into(),
            measured,
            expected,
        });
        report.wall_times.push((name.into(), secs));
    };
    let t = Instant::now();
    let (period, tip) = run_plate(
        cfg.plate_layers,
        cfg.plate_vf,
        cfg.hourglass,
        cfg.plate_gradient,
    )?;
    push(
        &mut report,
        "plate_period",
        period,
        plate_period_expected(),
        t,
        log,
    );
    report.plate_tip = tip;

    let mat = block_material();
    let cases: Vec<(String, BlockTest, f64)> = std::iter::once((
        "uniaxial_compression".to_string(),
        BlockTest::Compression { confining: 0.0 },
        mat.unconfined_strength(),
    ))
    .chain(std::iter::once((
        "uniaxial_tension".to_string(),
        BlockTest::UniaxialTension,
        mat.tension_cutoff,
    )))
    .chain(CONFINING_OVER_COHESION.iter().enumerate().map(|(k, s)| {
        let confining = s * mat.cohesion;
        (
            format!("biaxial_compression_{}", k + 1),
            BlockTest::Compression { confining },
            mat.confined_strength(confining),
        )
    }))
    .chain(std::iter::once((
        "biaxial_tension".to_string(),
        BlockTest::BiaxialTension,
        mat.tension_cutoff,
    )))
    .collect();
    for (name, test, expected) in cases {
        let t = Instant::now();
        let out = run_block(test, &mat, cfg.block_particles, cfg)?;
        push(&mut report, &name, out.peak, expected, t, log);
        report.stress_strain.push(Curve {
            label: name,
            points: out.curve.points,
        });
    }

    let t = Instant::now();
    let j2 = j2_material();
    let out = run_j2_tension_3d(&j2, cfg.j2_particles, cfg)?;
    push(
        &mut report,
        "j2_tension_3d_elastic",
        out.elastic_stress,
        out.elastic_expected,
        t,
        log,
    );
    push(
        &mut report,
        "j2_tension_3d_plateau",
        out.plateau,
        j2.yield_stress,
        t,
        log,
    );
    report.j2_curve = out.curve;

    let t = Instant::now();
    let disc = disc_material();
    let b = run_brazilian(&disc, cfg.disc_particles, cfg)?;
    push(
        &mut report,
        "brazilian",
        b.strength,
        disc.tension_cutoff,
        t,
        log,
    );
    report.results.push(SolidResult {
        name: "brazilian_first_cutoff_distance".into(),
        measured: b.origin_distance,
        expected: 0.0,
    });
    log(format!(
        "brazilian first cut-off at {:.3} D from the centre",
        b.origin_distance
    ));
    report.brazilian_curve = b.curve;
    report.brazilian_disc = b.snapshot;
    report.brazilian_origin = b.origin;
    Ok(report)
}
