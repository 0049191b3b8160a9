//! A total-Lagrangian SPH solid body and its explicit time step (NOTES §5.1–5.3).

use super::boundary::{Platen, PlatenContact, SurfaceLoad};
use super::deformation::{embed3, leading_block, material_gradient};
use super::forces::pair_forces;
use super::material::{MaterialState, SolidMaterial};
use super::reference::{Reference, SolidGradient};
use crate::kernel::{Kernel, KernelKind};
use crate::{Error, Result};
use nalgebra::{Matrix3, SMatrix, SVector};
use rayon::prelude::*;

/// Numerical options of a TLSPH body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidOptions<const D: usize> {
    /// Smoothing kernel (default Wendland C2).
    pub kernel: KernelKind,
    /// Reference gradient for F (default 2nd order).
    pub gradient: SolidGradient,
    /// Smoothing length over particle spacing, h/Δx (default 1.3).
    pub smoothing_ratio: f64,
    /// Hourglass coefficient α_HG of Ganzenmüller (2015) (NOTES §5.2; default 1, 0 for none).
    pub hourglass: f64,
    /// Dimensionless Kelvin–Voigt damping ζ: a viscous Cauchy stress σ_v = ζ ρ₀ c_p h d with
    /// d = sym(Ḟ F⁻¹) the rate of deformation (default 0). It acts on strain rates
    /// only, so it damps elastic ringing of a quasi-static test without changing its limit loads.
    pub viscosity: f64,
    /// Time step over h / c_p (c_p the P-wave speed; default 0.15: the 2nd-order gradient's
    /// largest weights, at a body's edges and corners, made 0.3 unstable within a few steps,
    /// 0.15 ran the plate and every block test; the corrected gradient is stable at 0.3).
    pub cfl: f64,
    /// Body force per unit mass (m/s²).
    pub gravity: SVector<f64, D>,
}

impl<const D: usize> Default for SolidOptions<D> {
    fn default() -> Self {
        SolidOptions {
            kernel: KernelKind::WendlandC2,
            gradient: SolidGradient::default(),
            smoothing_ratio: 1.3,
            hourglass: 1.0,
            viscosity: 0.0,
            cfl: 0.15,
            gravity: SVector::zeros(),
        }
    }
}

impl<const D: usize> SolidOptions<D> {
    /// Rejects options outside their ranges.
    pub fn validate(&self) -> Result<()> {
        if !(self.smoothing_ratio.is_finite() && self.smoothing_ratio >= 1.0) {
            return Err(Error::invalid(
                format!("h/Δx = {}", self.smoothing_ratio),
                "a ratio ≥ 1 (1.2–1.5 is usual)",
            ));
        }
        if !(self.hourglass.is_finite() && self.hourglass >= 0.0) {
            return Err(Error::invalid(
                format!("hourglass coefficient {}", self.hourglass),
                "a coefficient ≥ 0",
            ));
        }
        if !(self.viscosity.is_finite() && self.viscosity >= 0.0) {
            return Err(Error::invalid(
                format!("solid viscosity {}", self.viscosity),
                "a coefficient ≥ 0",
            ));
        }
        if !(self.cfl.is_finite() && self.cfl > 0.0 && self.cfl <= 1.0) {
            return Err(Error::invalid(
                format!("solid CFL number {}", self.cfl),
                "a number in (0, 1]",
            ));
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err(Error::invalid("non-finite gravity", "a finite vector"));
        }
        Ok(())
    }
}

/// A platen added to a body, with the particles it holds and its latest reaction.
#[derive(Debug, Clone)]
struct PlatenState<const D: usize> {
    platen: Platen<D>,
    bonded: Vec<usize>,
    reaction: SVector<f64, D>,
}

/// One deformable body of total-Lagrangian SPH particles: a single material, reference
/// neighbours fixed at t = 0, explicit symplectic-Euler time stepping.
#[derive(Debug, Clone)]
pub struct Solid<const D: usize> {
    reference: Reference<D>,
    material: SolidMaterial,
    options: SolidOptions<D>,
    spacing: f64,
    /// Current positions x_i.
    pub position: Vec<SVector<f64, D>>,
    /// Velocities v_i.
    pub velocity: Vec<SVector<f64, D>>,
    mass: Vec<f64>,
    deformation: Vec<SMatrix<f64, D, D>>,
    cauchy: Vec<Matrix3<f64>>,
    state: Vec<MaterialState>,
    clamped: Vec<bool>,
    platens: Vec<PlatenState<D>>,
    loads: Vec<SurfaceLoad<D>>,
    time: f64,
    steps: usize,
    dt: f64,
}

impl<const D: usize> Solid<D> {
    /// A body of particles at `position` (reference configuration, at rest), each of volume
    /// `spacing`^D, made of `material`, with smoothing length h = `smoothing_ratio` · `spacing`.
    pub fn new(
        position: Vec<SVector<f64, D>>,
        spacing: f64,
        material: SolidMaterial,
        options: SolidOptions<D>,
    ) -> Result<Self> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::invalid(
                format!("particle spacing {spacing}"),
                "a positive length",
            ));
        }
        if let Some(i) = position
            .iter()
            .position(|x| x.iter().any(|c| !c.is_finite()))
        {
            return Err(Error::NonFinite {
                quantity: "solid reference position",
                particle: i,
            });
        }
        material.validate()?;
        options.validate()?;
        let n = position.len();
        let kernel = Kernel::new(options.kernel, options.smoothing_ratio * spacing, D)?;
        let volume = vec![spacing.powi(D as i32); n];
        let reference = Reference::new(position.clone(), volume, kernel, options.gradient)?;
        let rho = material.elastic().density;
        let mass = reference.volume.iter().map(|v| rho * v).collect();
        let dt = options.cfl * kernel.h() / material.elastic().p_wave_speed();
        Ok(Solid {
            reference,
            material,
            options,
            spacing,
            velocity: vec![SVector::zeros(); n],
            position,
            mass,
            deformation: vec![SMatrix::identity(); n],
            cauchy: vec![Matrix3::zeros(); n],
            state: vec![MaterialState::default(); n],
            clamped: vec![false; n],
            platens: Vec::new(),
            loads: Vec::new(),
            time: 0.0,
            steps: 0,
            dt,
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether the body has no particles (never true: construction requires one).
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// The reference configuration.
    pub fn reference(&self) -> &Reference<D> {
        &self.reference
    }

    /// The material.
    pub fn material(&self) -> &SolidMaterial {
        &self.material
    }

    /// The particle spacing Δx.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The time step Δt = CFL · h / c_p (stable for the explicit scheme; Ganzenmüller 2015 §4).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Sets a smaller time step than the stable one (e.g. to check convergence in Δt).
    pub fn set_dt(&mut self, dt: f64) -> Result<()> {
        let stable =
            self.options.cfl * self.reference.kernel.h() / self.material.elastic().p_wave_speed();
        if !(dt.is_finite() && dt > 0.0 && dt <= stable * (1.0 + 1e-12)) {
            return Err(Error::invalid(
                format!("solid time step {dt}"),
                format!("a positive step ≤ the stable {stable:.3e} s"),
            ));
        }
        self.dt = dt;
        Ok(())
    }

    /// Particle masses m_i = ρ₀ V⁰_i.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Deformation gradients F_i at the start of the latest step.
    pub fn deformation(&self) -> &[SMatrix<f64, D, D>] {
        &self.deformation
    }

    /// Cauchy stresses σ_i (3 × 3; σ_zz of plane strain included) at the start of the latest step.
    pub fn cauchy_stress(&self) -> &[Matrix3<f64>] {
        &self.cauchy
    }

    /// Material history of every particle (plastic strain, cut-off flag, …).
    pub fn material_state(&self) -> &[MaterialState] {
        &self.state
    }

    /// Von Mises stress sqrt(3/2 s:s) of every particle.
    pub fn von_mises(&self) -> Vec<f64> {
        self.cauchy
            .iter()
            .map(|s| {
                let dev = s - Matrix3::identity() * (s.trace() / 3.0);
                (1.5 * dev.norm_squared()).sqrt()
            })
            .collect()
    }

    /// Mean stress tr σ / 3 of every particle (positive in tension).
    pub fn mean_stress(&self) -> Vec<f64> {
        self.cauchy.iter().map(|s| s.trace() / 3.0).collect()
    }

    /// Displacements u_i = x_i − X_i.
    pub fn displacement(&self) -> Vec<SVector<f64, D>> {
        self.position
            .iter()
            .zip(&self.reference.position)
            .map(|(x, big_x)| x - big_x)
            .collect()
    }

    /// Holds the particles with `clamp[i]` fixed in place (zero velocity) for ever.
    pub fn clamp(&mut self, clamp: impl Fn(usize, &SVector<f64, D>) -> bool) {
        for (i, x) in self.reference.position.iter().enumerate() {
            if clamp(i, x) {
                self.clamped[i] = true;
                self.velocity[i] = SVector::zeros();
            }
        }
    }

    /// Whether each particle is clamped.
    pub fn clamped(&self) -> &[bool] {
        &self.clamped
    }

    /// Sets initial velocities v_i = `v(i, X_i)` (clamped particles stay at rest).
    pub fn set_velocity(&mut self, v: impl Fn(usize, &SVector<f64, D>) -> SVector<f64, D>) {
        for (i, x) in self.reference.position.iter().enumerate() {
            self.velocity[i] = if self.clamped[i] {
                SVector::zeros()
            } else {
                v(i, x)
            };
        }
    }

    /// Adds a platen and returns its index; a bonded platen holds the particles whose centres
    /// are within 1.5 × its offset of the plane now.
    pub fn add_platen(&mut self, mut platen: Platen<D>) -> Result<usize> {
        let norm = platen.normal.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(Error::invalid("platen normal", "a non-zero finite vector"));
        }
        platen.normal /= norm;
        let finite_vectors = platen
            .velocity
            .iter()
            .chain(platen.point.iter())
            .all(|c| c.is_finite());
        let ok = platen.offset.is_finite()
            && platen.offset >= 0.0
            && platen.ramp.is_finite()
            && platen.ramp >= 0.0
            && platen.start.is_finite()
            && finite_vectors;
        if !ok {
            return Err(Error::invalid(
                "platen offset, ramp, start, point or velocity",
                "finite values, offset and ramp ≥ 0",
            ));
        }
        let bonded = match platen.contact {
            PlatenContact::Bonded => (0..self.len())
                .filter(|&i| platen.distance(&self.position[i]) <= 1.5 * platen.offset)
                .collect(),
            PlatenContact::Frictionless => Vec::new(),
        };
        self.platens.push(PlatenState {
            platen,
            bonded,
            reaction: SVector::zeros(),
        });
        Ok(self.platens.len() - 1)
    }

    /// Platen `k` in its current position.
    pub fn platen(&self, k: usize) -> Option<&Platen<D>> {
        self.platens.get(k).map(|p| &p.platen)
    }

    /// The force platen `k` exerted on the solid during the latest step (N per metre of depth
    /// in 2D): Σ_i m_i Δv_i / Δt over the particles it constrained, summed in particle order.
    pub fn platen_reaction(&self, k: usize) -> Option<SVector<f64, D>> {
        self.platens.get(k).map(|p| p.reaction)
    }

    /// Adds a surface pressure.
    pub fn add_surface_load(&mut self, load: SurfaceLoad<D>) -> Result<()> {
        let n = load.particles.len();
        if load.normal.len() != n || load.area.len() != n {
            return Err(Error::invalid(
                "surface load with lists of different lengths",
                "one normal and one area per loaded particle",
            ));
        }
        if let Some(&i) = load.particles.iter().find(|&&i| i >= self.len()) {
            return Err(Error::invalid(
                format!("surface-load particle {i}"),
                format!("an index below {}", self.len()),
            ));
        }
        if !(load.pressure.is_finite() && load.ramp.is_finite() && load.ramp >= 0.0) {
            return Err(Error::invalid(
                "surface pressure or ramp",
                "finite values, ramp ≥ 0",
            ));
        }
        self.loads.push(load);
        Ok(())
    }

    /// Total linear momentum Σ m_i v_i, summed in particle order.
    pub fn momentum(&self) -> SVector<f64, D> {
        self.mass
            .iter()
            .zip(&self.velocity)
            .fold(SVector::zeros(), |acc, (m, v)| acc + v * *m)
    }

    /// Total kinetic energy ½ Σ m_i |v_i|², summed in particle order.
    pub fn kinetic_energy(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(m, v)| 0.5 * m * v.norm_squared())
            .sum()
    }

    /// Updates F, the material state and the stress at the current positions and returns
    /// P_i per particle. Errors when some det F ≤ 0 (an inverted particle).
    fn stress_update(&mut self) -> Result<Vec<SMatrix<f64, D, D>>> {
        self.deformation = material_gradient(&self.reference, &self.position);
        let rate = (self.options.viscosity > 0.0)
            .then(|| material_gradient(&self.reference, &self.velocity));
        let material = self.material;
        let visc = self.options.viscosity
            * material.elastic().density
            * material.elastic().p_wave_speed()
            * self.reference.kernel.h();
        let out: Vec<Option<(Matrix3<f64>, SMatrix<f64, D, D>)>> = self
            .deformation
            .par_iter()
            .zip(self.state.par_iter_mut())
            .enumerate()
            .map(|(i, (f, state))| {
                let f3 = embed3(f);
                let j = f3.determinant();
                if !(j.is_finite() && j > 0.0) {
                    return None;
                }
                let mut tau = material.update(&f3, state);
                let f_inv = f3.try_inverse()?;
                if let Some(rate) = &rate {
                    let mut fdot = Matrix3::zeros();
                    for r in 0..D.min(3) {
                        for c in 0..D.min(3) {
                            fdot[(r, c)] = rate[i][(r, c)];
                        }
                    }
                    let l = fdot * f_inv;
                    let d = (l + l.transpose()) * 0.5;
                    tau += d * (visc * j);
                }
                let p = leading_block::<D>(&(tau * f_inv.transpose()));
                Some((tau / j, p))
            })
            .collect();
        let mut pl = Vec::with_capacity(out.len());
        for (i, o) in out.into_iter().enumerate() {
            match o {
                Some((sigma, a)) => {
                    self.cauchy[i] = sigma;
                    pl.push(a);
                }
                None => {
                    return Err(Error::StepFailed {
                        step: self.steps + 1,
                        time: self.time + self.dt,
                        message: format!(
                            "solid particle {i} inverted (det F = {:.3e})",
                            embed3(&self.deformation[i]).determinant()
                        ),
                    });
                }
            }
        }
        Ok(pl)
    }

    /// One explicit step of length [`Self::dt`]:
    /// F(x) → material update → P → forces (NOTES §5.1–5.2, plus surface loads and gravity) →
    /// v ← v + Δt f/m → constraints (clamps, platens) → x ← x + Δt v.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.dt;
        let pl = self.stress_update()?;
        let young = self.material.elastic().young;
        let mut force = pair_forces(
            &self.reference,
            &self.position,
            &pl,
            &self.deformation,
            self.options.hourglass,
            young,
        );
        for load in &self.loads {
            let p = load.pressure_at(self.time);
            for ((&i, n), a) in load.particles.iter().zip(&load.normal).zip(&load.area) {
                let f = &self.deformation[i];
                let j = embed3(f).determinant();
                let area_vector = match f.try_inverse() {
                    Some(inv) => inv.transpose() * n * (j * a),
                    None => n * *a,
                };
                force[i] -= area_vector * p;
            }
        }
        let gravity = self.options.gravity;
        let mass = &self.mass;
        let clamped = &self.clamped;
        self.velocity
            .par_iter_mut()
            .zip(force.par_iter())
            .enumerate()
            .for_each(|(i, (v, f))| {
                if clamped[i] {
                    *v = SVector::zeros();
                } else {
                    *v += (f / mass[i] + gravity) * dt;
                }
            });
        let t_mid = self.time + 0.5 * dt;
        for ps in &mut self.platens {
            let vp = ps.platen.velocity_at(t_mid);
            let next_point = ps.platen.point + vp * dt;
            let n = ps.platen.normal;
            let mut reaction = SVector::zeros();
            match ps.platen.contact {
                PlatenContact::Bonded => {
                    for &i in &ps.bonded {
                        if self.clamped[i] {
                            continue;
                        }
                        let dv = (vp - self.velocity[i]).dot(&n);
                        self.velocity[i] += n * dv;
                        reaction += n * (self.mass[i] * dv / dt);
                    }
                }
                PlatenContact::Frictionless => {
                    for i in 0..self.position.len() {
                        if self.clamped[i] {
                            continue;
                        }
                        let x_next = self.position[i] + self.velocity[i] * dt;
                        let gap = (x_next - next_point).dot(&n) - ps.platen.offset;
                        if gap < 0.0 {
                            let dv = -gap / dt;
                            self.velocity[i] += n * dv;
                            reaction += n * (self.mass[i] * dv / dt);
                        }
                    }
                }
            }
            ps.reaction = reaction;
            ps.platen.point = next_point;
        }
        self.position
            .par_iter_mut()
            .zip(self.velocity.par_iter())
            .for_each(|(x, v)| *x += v * dt);
        self.steps += 1;
        self.time += dt;
        if let Some(i) = self
            .position
            .iter()
            .zip(&self.velocity)
            .position(|(x, v)| x.iter().chain(v.iter()).any(|c| !c.is_finite()))
        {
            return Err(Error::StepFailed {
                step: self.steps,
                time: self.time,
                message: format!("non-finite position or velocity of solid particle {i}"),
            });
        }
        Ok(())
    }
}
