//! A total-Lagrangian SPH solid body and its explicit time step (NOTES §5.1–5.3).

use super::boundary::{Platen, PlatenContact, SurfaceLoad};
use super::deformation::{embed3, leading_block, material_gradient};
use super::forces::{pair_forces_rows, pair_term};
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

/// A mirror particle of the symmetry platens ([`PlatenContact::Symmetric`]): the reflection of
/// real particle `source` in the planes of `mirrors` (platen indices, applied in order).
#[derive(Debug, Clone, PartialEq)]
struct Mirror {
    source: usize,
    mirrors: Vec<usize>,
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
    /// Mirror particles, numbered after the real ones in the reference.
    ghosts: Vec<Mirror>,
    /// External force on each real particle (N; empty for none), e.g. the pressure and viscous
    /// force of a fluid around the body ([`super::FluidSolids`]).
    external: Vec<SVector<f64, D>>,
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
            ghosts: Vec::new(),
            external: Vec::new(),
            time: 0.0,
            steps: 0,
            dt,
        })
    }

    /// Number of (real) particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Number of mirror particles of the symmetry platens.
    pub fn mirror_count(&self) -> usize {
        self.ghosts.len()
    }

    /// Whether the body has no particles (never true: construction requires one).
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// The reference configuration: the [`Self::len`] real particles first, then the mirror
    /// particles of the symmetry platens ([`PlatenContact::Symmetric`]), if any.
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

    /// The stable time step CFL · h / c_p of the explicit scheme (Ganzenmüller 2015 §4), the
    /// largest [`Self::set_dt`] accepts.
    pub fn stable_dt(&self) -> f64 {
        self.options.cfl * self.reference.kernel.h() / self.material.elastic().p_wave_speed()
    }

    /// Sets a smaller time step than the stable one (e.g. to check convergence in Δt).
    pub fn set_dt(&mut self, dt: f64) -> Result<()> {
        let stable = self.stable_dt();
        if !(dt.is_finite() && dt > 0.0 && dt <= stable * (1.0 + 1e-12)) {
            return Err(Error::invalid(
                format!("solid time step {dt}"),
                format!("a positive step ≤ the stable {stable:.3e} s"),
            ));
        }
        self.dt = dt;
        Ok(())
    }

    /// Sets the body force per unit mass from the next step on (e.g. gravity ramped on slowly
    /// so that a body settles quasi-statically under its own weight).
    pub fn set_gravity(&mut self, gravity: SVector<f64, D>) -> Result<()> {
        if gravity.iter().any(|g| !g.is_finite()) {
            return Err(Error::invalid("non-finite gravity", "a finite vector"));
        }
        self.options.gravity = gravity;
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
        let n = self.len();
        for (i, x) in self.reference.position.iter().take(n).enumerate() {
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
        let n = self.len();
        for (i, x) in self.reference.position.iter().take(n).enumerate() {
            self.velocity[i] = if self.clamped[i] {
                SVector::zeros()
            } else {
                v(i, x)
            };
        }
    }

    /// Adds a platen and returns its index; a bonded platen holds the particles whose centres
    /// are within 1.5 × its offset of the plane now; a symmetry platen adds the mirror particles
    /// of the solid in its plane (and in the planes of it and the orthogonal symmetry platens
    /// added before) and must be added before the first step, with every particle on the side
    /// its normal points to; two symmetry platens must be orthogonal or parallel, and no particle
    /// may lie within a kernel support of two parallel ones.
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
            PlatenContact::Frictionless | PlatenContact::Symmetric => Vec::new(),
        };
        if platen.contact == PlatenContact::Symmetric {
            self.check_symmetry_platen(&platen)?;
        }
        self.platens.push(PlatenState {
            platen,
            bonded,
            reaction: SVector::zeros(),
        });
        let k = self.platens.len() - 1;
        if self.platens[k].platen.contact == PlatenContact::Symmetric {
            if let Err(e) = self.add_mirrors(k) {
                self.platens.pop();
                return Err(e);
            }
        }
        Ok(k)
    }

    /// Rejects a symmetry platen added after the first step, with a particle on its far side, or
    /// oblique to (or, for a thin body, parallel to) an earlier one.
    fn check_symmetry_platen(&self, platen: &Platen<D>) -> Result<()> {
        if self.steps > 0 {
            return Err(Error::invalid(
                "a symmetry platen added after the first step",
                "symmetry platens added before the body moves",
            ));
        }
        let n = self.len();
        let x = &self.reference.position[..n];
        if let Some(i) = (0..n).find(|&i| platen.distance(&x[i]) <= 0.0) {
            return Err(Error::invalid(
                format!(
                    "solid particle {i} at {:?} on or behind a symmetry platen",
                    x[i].as_slice()
                ),
                "every particle on the side the platen's normal points to",
            ));
        }
        let support = self.reference.kernel.support_radius();
        for ps in &self.platens {
            if ps.platen.contact != PlatenContact::Symmetric {
                continue;
            }
            let c = ps.platen.normal.dot(&platen.normal).abs();
            if c > 1e-9 && c < 1.0 - 1e-9 {
                return Err(Error::invalid(
                    "two oblique symmetry platens",
                    "symmetry platens orthogonal or parallel to each other",
                ));
            }
            let near_both = (0..n)
                .any(|i| platen.distance(&x[i]) < support && ps.platen.distance(&x[i]) < support);
            if c >= 1.0 - 1e-9 && near_both {
                return Err(Error::invalid(
                    "a body thinner than two kernel supports between parallel symmetry platens",
                    "at least two kernel supports (4h) between parallel symmetry platens",
                ));
            }
        }
        Ok(())
    }

    /// The linear part R = Π_k (I − 2 n_k n_kᵀ) of the reflections in the platens `mirrors`,
    /// applied in order.
    fn mirror_matrix(&self, mirrors: &[usize]) -> SMatrix<f64, D, D> {
        mirrors.iter().fold(SMatrix::identity(), |r, &k| {
            let n = self.platens[k].platen.normal;
            (SMatrix::<f64, D, D>::identity() - n * n.transpose() * 2.0) * r
        })
    }

    /// Adds the mirror particles of symmetry platen `k`: the reflections of the real particles
    /// within a kernel support of its plane, and, for every set S of orthogonal symmetry
    /// platens already mirrored, the reflections in S and then k of the particles within a
    /// support of all those planes; then rebuilds the reference with them.
    fn add_mirrors(&mut self, k: usize) -> Result<()> {
        let n = self.len();
        let support = self.reference.kernel.support_radius();
        let normal = self.platens[k].platen.normal;
        let mut sets: Vec<Vec<usize>> = vec![Vec::new()];
        for g in &self.ghosts {
            if !sets.contains(&g.mirrors) {
                sets.push(g.mirrors.clone());
            }
        }
        let mut added = Vec::new();
        for set in sets {
            if set
                .iter()
                .any(|&m| self.platens[m].platen.normal.dot(&normal).abs() > 1e-9)
            {
                continue;
            }
            let mut mirrors = set;
            mirrors.push(k);
            for i in 0..n {
                let x = &self.reference.position[i];
                if mirrors
                    .iter()
                    .all(|&m| self.platens[m].platen.distance(x) < support)
                {
                    added.push(Mirror {
                        source: i,
                        mirrors: mirrors.clone(),
                    });
                }
            }
        }
        self.ghosts.extend(added);
        self.rebuild_reference()
    }

    /// Rebuilds the reference of the real particles and their mirror particles (reflected
    /// reference positions, the sources' volumes), then sets each mirror particle's gradient
    /// weight towards a real particle i to the reflection R g_{s, m(i)} of its source s's weight
    /// towards the mirror m(i) of i in the same planes: the weights the mirror particle has in
    /// the body continued across the planes.
    fn rebuild_reference(&mut self) -> Result<()> {
        let n = self.len();
        let mut position = self.reference.position[..n].to_vec();
        let mut volume = self.reference.volume[..n].to_vec();
        for g in &self.ghosts {
            let mut x = position[g.source];
            for &m in &g.mirrors {
                let p = &self.platens[m].platen;
                x -= p.normal * (2.0 * p.distance(&x));
            }
            position.push(x);
            volume.push(volume[g.source]);
        }
        let mut reference = Reference::new(
            position,
            volume,
            self.reference.kernel,
            self.options.gradient,
        )?;
        let index: std::collections::HashMap<(usize, &[usize]), usize> = self
            .ghosts
            .iter()
            .enumerate()
            .map(|(g, m)| ((m.source, m.mirrors.as_slice()), n + g))
            .collect();
        let graph = &reference.graph;
        let mut updates = Vec::new();
        for (g, m) in self.ghosts.iter().enumerate() {
            let r = self.mirror_matrix(&m.mirrors);
            for k in graph.pair_range(n + g) {
                let i = graph.neighbours()[k] as usize;
                if i >= n {
                    continue;
                }
                let Some(&mi) = index.get(&(i, m.mirrors.as_slice())) else {
                    continue;
                };
                if let Some(pos) = graph
                    .neighbours_of(m.source)
                    .iter()
                    .position(|&q| q as usize == mi)
                {
                    let ks = graph.pair_range(m.source).start + pos;
                    updates.push((k, r * reference.gradient_weight[ks]));
                }
            }
        }
        for (k, w) in updates {
            reference.gradient_weight[k] = w;
        }
        self.reference = reference;
        Ok(())
    }

    /// Positions and velocities of the real particles followed by those of the mirror
    /// particles: x' = x − 2((x − p)·n) n and v' = v − 2((v − v_p)·n) n for each plane in turn
    /// (p, v_p the platen's point and velocity now).
    fn full_kinematics(&self) -> (Vec<SVector<f64, D>>, Vec<SVector<f64, D>>) {
        let mut x = self.position.clone();
        let mut v = self.velocity.clone();
        for g in &self.ghosts {
            let (mut xg, mut vg) = (self.position[g.source], self.velocity[g.source]);
            for &m in &g.mirrors {
                let p = &self.platens[m].platen;
                let n = p.normal;
                xg -= n * (2.0 * (xg - p.point).dot(&n));
                vg -= n * (2.0 * (vg - p.velocity_at(self.time)).dot(&n));
            }
            x.push(xg);
            v.push(vg);
        }
        (x, v)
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

    /// Sets the external force on each real particle, applied from the next step on until set
    /// again (an empty list removes it): f_i enters the momentum balance
    /// m_i dv_i/dt = f_i^int + f_i + m_i g beside the internal forces.
    pub fn set_external_force(&mut self, force: Vec<SVector<f64, D>>) -> Result<()> {
        if !force.is_empty() && force.len() != self.len() {
            return Err(Error::invalid(
                format!(
                    "{} external forces for {} solid particles",
                    force.len(),
                    self.len()
                ),
                "one force per particle (or none)",
            ));
        }
        if let Some(i) = force.iter().position(|f| f.iter().any(|c| !c.is_finite())) {
            return Err(Error::NonFinite {
                quantity: "external force on a solid particle",
                particle: i,
            });
        }
        self.external = force;
        Ok(())
    }

    /// The body made of the particles with `keep[i]` only, as they are now: their reference
    /// positions (the reference neighbours, kernel sums and corrections rebuilt without the
    /// others, so that where particles were taken away the kept ones have a free surface),
    /// current positions, velocities, material histories and clamps, and the same time, step
    /// and Δt. Used after a phase change ([`super::phase_change`]): the particles that became
    /// fluid leave the body, the rest goes on deforming. Frictionless and bonded platens are
    /// carried over; a body with symmetry platens (mirror particles) or surface loads is
    /// refused.
    pub fn retained(&self, keep: &[bool]) -> Result<Solid<D>> {
        let n = self.len();
        if keep.len() != n {
            return Err(Error::invalid(
                format!("{} flags for {n} solid particles", keep.len()),
                "one flag per particle",
            ));
        }
        if !(self.loads.is_empty() && self.ghosts.is_empty()) {
            return Err(Error::invalid(
                "a solid with symmetry platens or surface loads to split",
                "a solid held by clamps, frictionless or bonded platens",
            ));
        }
        let kept: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
        let mut new_index = vec![usize::MAX; n];
        for (k, &i) in kept.iter().enumerate() {
            new_index[i] = k;
        }
        let reference = kept.iter().map(|&i| self.reference.position[i]).collect();
        let mut body = Solid::new(reference, self.spacing, self.material, self.options)?;
        for (k, &i) in kept.iter().enumerate() {
            body.position[k] = self.position[i];
            body.velocity[k] = self.velocity[i];
            body.deformation[k] = self.deformation[i];
            body.cauchy[k] = self.cauchy[i];
            body.state[k] = self.state[i];
            body.clamped[k] = self.clamped[i];
        }
        // The platens as they are now (a bonded one keeps the kept particles it holds).
        body.platens = self
            .platens
            .iter()
            .map(|ps| PlatenState {
                platen: ps.platen.clone(),
                bonded: ps
                    .bonded
                    .iter()
                    .filter(|&&i| keep[i])
                    .map(|&i| new_index[i])
                    .collect(),
                reaction: ps.reaction,
            })
            .collect();
        body.time = self.time;
        body.steps = self.steps;
        body.dt = self.dt.min(body.stable_dt());
        Ok(body)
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

    /// Updates F, the material state and the stress at the positions `x` and velocities `v` (real
    /// then mirror particles, [`Self::full_kinematics`]) and returns P_i and F_i of every real and
    /// mirror particle (a mirror's are its source's reflected, R P Rᵀ and R F Rᵀ). Errors when
    /// some det F ≤ 0 (an inverted particle).
    #[allow(clippy::type_complexity)]
    fn stress_update(
        &mut self,
        x: &[SVector<f64, D>],
        v: &[SVector<f64, D>],
    ) -> Result<(Vec<SMatrix<f64, D, D>>, Vec<SMatrix<f64, D, D>>)> {
        let n = self.len();
        let mut full_f = material_gradient(&self.reference, x);
        full_f.truncate(n);
        self.deformation = full_f.clone();
        let rate = (self.options.viscosity > 0.0).then(|| material_gradient(&self.reference, v));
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
        for g in &self.ghosts {
            let r = self.mirror_matrix(&g.mirrors);
            pl.push(r * pl[g.source] * r.transpose());
            full_f.push(r * full_f[g.source] * r.transpose());
        }
        Ok((pl, full_f))
    }

    /// One explicit step of length [`Self::dt`]:
    /// F(x) → material update → P → forces (NOTES §5.1–5.2, plus surface loads and gravity) →
    /// v ← v + Δt f/m → constraints (clamps, platens) → x ← x + Δt v.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.dt;
        let n = self.len();
        let (x_full, v_full) = self.full_kinematics();
        let (pl, f_full) = self.stress_update(&x_full, &v_full)?;
        let young = self.material.elastic().young;
        let alpha = self.options.hourglass;
        let mut force = pair_forces_rows(&self.reference, &x_full, &pl, &f_full, alpha, young, n);
        // Normal force of each symmetry platen's mirror particles on the solid, summed per
        // mirror particle in parallel and then in mirror order.
        let mut mirror_reaction = vec![SVector::<f64, D>::zeros(); self.platens.len()];
        if !self.ghosts.is_empty() {
            let reference = &self.reference;
            let graph = &reference.graph;
            let per_mirror: Vec<SVector<f64, D>> = (0..self.ghosts.len())
                .into_par_iter()
                .map(|g| {
                    let j = n + g;
                    graph
                        .pair_range(j)
                        .filter(|&k| (graph.neighbours()[k] as usize) < n)
                        .fold(SVector::zeros(), |acc, k| {
                            acc - pair_term(reference, &x_full, &pl, &f_full, alpha, young, j, k)
                        })
                })
                .collect();
            for (g, f) in self.ghosts.iter().zip(&per_mirror) {
                for &k in &g.mirrors {
                    let nk = self.platens[k].platen.normal;
                    mirror_reaction[k] += nk * f.dot(&nk);
                }
            }
        }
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
        for (f, e) in force.iter_mut().zip(&self.external) {
            *f += e;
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
        for (k, ps) in self.platens.iter_mut().enumerate() {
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
                PlatenContact::Symmetric => reaction = mirror_reaction[k],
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
