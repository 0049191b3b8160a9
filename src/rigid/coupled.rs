//! Rigid bodies in an ISPH fluid (NOTES §4.3, §4.6): the particles of each body are moving
//! wall particles of the fluid solver; per step the fluid step (its PPE sees the bodies'
//! velocities in the wall rows) gives the fluid force and torque on each body, the bodies are
//! advanced with their contacts by ETI in sub-steps, and their particles are placed and given
//! the rigid velocity field and rotated normals for the next fluid step.
//!
//! Bodies lighter than the water they displace are unstable in a plain staggered scheme
//! (the pressure force answers the body's own acceleration one step late, and the added mass
//! m_a exceeds the body's mass M). The body equation is therefore written with an estimate
//! m̃_a of the added mass on both sides (the artificial added mass of the partitioned-coupling
//! literature, e.g. Idelsohn, Del Pin, Rossi & Oñate 2009):
//! (M + m̃_a) (Vⁿ⁺¹ − Vⁿ)/Δt = F_fluid + M g + m̃_a (Vⁿ − Vⁿ⁻¹)/Δt, which has the same steady
//! acceleration as M a = F + M g but damps the one-step-late feedback (amplification
//! (m̃_a − m_a)/(M + m̃_a) instead of −m_a/M).
//!
//! A fixed estimate is not enough near a wall: the water film under a body landing on the
//! floor has an added mass ∝ 1/gap (ρ L³/(12 h) per unit depth under a flat face of length L at
//! gap h), many times the body's, and an L-shape landing on an arm at D/Δx = 35–50 rang in
//! force and torque, each step's reversing the last with growing amplitude, until the run blew
//! up. Every [`FluidBodies::added_mass_interval`] steps the estimate is therefore replaced by the
//! discrete scheme's own added-mass matrix: the pressure force's response to a unit translation
//! and rotation of each body, from the last step's pressure system
//! ([`Isph::wall_velocity_response`], `fluid/isph/added_mass.rs`), coupled translation and
//! rotation, symmetrised, its eigenvalues clamped to [0, a cap] (each body's response to its
//! own motion: the coupling of two bodies through the water between them is left out). The
//! scheme is stable wherever the estimate exceeds half the true added mass less half the body's
//! mass, so an estimate a few steps old (the gap closing by a few per cent) is still stable.
//!
//! A body settling on a wall or on another body squeezes out the water between them. The last
//! layer of fluid particles cannot drain at the particle scale: the PPE asks it to leave
//! sideways at a speed ∝ 1/gap, and its pressure and the force on the body grow without bound
//! (a square landing flat on the floor at D/Δx = 20 was thrown back up at 20 m/s). The contacts
//! therefore keep one particle layer of water, [`RigidSystem::film`] = Δx, between the surfaces:
//! a body resting on the floor stands Δx higher than a dry one.

use super::body::{lift, lower};
use super::system::{RigidReport, RigidSystem};
use crate::fluid::{Isph, IsphOptions, StepReport};
use crate::kernel::Kernel;
use crate::scene::{ParticleKind, Particles};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, SVector, Vector3};

/// An ISPH fluid with rigid bodies.
#[derive(Debug)]
pub struct FluidBodies<const D: usize> {
    /// The fluid solver; the bodies' particles are its wall particles with a body id.
    pub fluid: Isph<D>,
    /// The bodies, walls and contact laws.
    pub bodies: RigidSystem<D>,
    /// For each body, (body-particle index, fluid-particle index) of its particles in the fluid.
    map: Vec<Vec<(usize, usize)>>,
    /// Added-mass matrix M̃_a of each body over its generalised velocity (the D components of
    /// the velocity, then the angular velocity: its z component in 2D, all three in 3D): at
    /// first the caller's scalar estimate (m̃ on the translations, the same ratio to the body's
    /// inertia on the rotations), then the scheme's own (see the module notes).
    added_mass: Vec<DMatrix<f64>>,
    /// Recompute each free body's added-mass matrix from the pressure system every this many
    /// steps (0: keep the caller's estimate). Default 5: three extra solves (six in 3D) per
    /// body at a loose tolerance, ≈ 15 % on a falling body's step, and a five-step-old matrix
    /// kept an L-shape landing on an arm at D/Δx = 50 stable.
    pub added_mass_interval: usize,
    /// The caller's scalar added-mass estimate of each body (see [`FluidBodies::new`]).
    estimate: Vec<f64>,
    /// Added-mass updates skipped because a response's solve failed (the body kept its
    /// previous matrix).
    pub added_mass_failures: usize,
    /// Each body's velocity and angular velocity before the last step.
    previous: Vec<(SVector<f64, D>, Vector3<f64>)>,
    /// Fluid force and torque on each body in the last step.
    pub forces: Vec<(SVector<f64, D>, Vector3<f64>)>,
    /// The domain box (lower and upper corner; infinite components for unbounded axes): fluid
    /// particles that leave it are removed after the step (see [`FluidBodies::set_domain`]).
    domain: Option<(SVector<f64, D>, SVector<f64, D>)>,
    /// Fluid particles removed so far for leaving the domain.
    pub removed: usize,
    /// A free body faster than this (its centre's speed, or its angular speed times its
    /// largest particle radius) has run away: the step fails with an error naming the body
    /// (see [`FluidBodies::new`] for the default; infinite turns the check off).
    pub runaway_speed: f64,
    /// Each body's largest distance from its centre of mass to one of its particles.
    radius: Vec<f64>,
}

/// What one coupled step did.
#[derive(Debug, Clone)]
pub struct CoupledReport {
    /// The fluid step.
    pub fluid: StepReport,
    /// The bodies' step.
    pub bodies: RigidReport,
    /// Fluid particles removed in this step for leaving the domain.
    pub removed: usize,
}

impl<const D: usize> FluidBodies<D> {
    /// Couples `bodies` with the fluid and wall particles `particles` (with `wall_normals`, one
    /// per particle, zero for fluid). Each body contributes its particles no deeper than the
    /// kernel support below its surface (all the fluid sees) as wall particles of mass ρ₀Δx^D.
    /// The bodies' contact film is set to Δx unless already set (see the module notes).
    /// `added_mass[b]` is the added-mass estimate of body b (0 for none; the displaced fluid
    /// mass is a good one for bluff bodies).
    ///
    /// The runaway speed ([`FluidBodies::runaway_speed`]) is set to
    /// 10 (sqrt(2 |g| L) + u₀), with L the diagonal of the box holding every particle and u₀ the
    /// fastest initial particle or body point: the speed of a fall through the whole scene on
    /// top of the fastest initial motion. Neither gravity nor the flow a body sits in can drive
    /// it past that (a hundred times the kinetic energy); a pressure blow-up does within a few
    /// steps, and without the check the CFL step then collapses and the run crawls (an L-shape
    /// thrown off the floor at 1 km/s at Δt ≈ 3·10⁻⁷ s). With neither gravity nor initial
    /// motion the check is off (infinite).
    pub fn new(
        mut particles: Particles<D>,
        wall_normals: Vec<SVector<f64, D>>,
        kernel: Kernel,
        options: IsphOptions<D>,
        mut bodies: RigidSystem<D>,
        added_mass: Vec<f64>,
    ) -> Result<Self> {
        if wall_normals.len() != particles.len() || added_mass.len() != bodies.bodies.len() {
            return Err(Error::invalid(
                format!(
                    "{} wall normals for {} particles, {} added masses for {} bodies",
                    wall_normals.len(),
                    particles.len(),
                    added_mass.len(),
                    bodies.bodies.len()
                ),
                "one normal per particle and one added mass per body",
            ));
        }
        let dx = bodies.spacing;
        if bodies.film == 0.0 {
            bodies.film = dx;
        }
        let volume = dx.powi(D as i32);
        let depth = kernel.support_radius() + 0.5 * dx;
        let mut normals = wall_normals;
        let mut map = Vec::new();
        for (bi, b) in bodies.bodies.iter().enumerate() {
            let mut m = Vec::new();
            for a in 0..b.particles.len() {
                if b.particles[a].depth > depth {
                    continue;
                }
                let x = b.particle_position(a);
                let i = particles.push(x, ParticleKind::Wall, volume, options.density);
                particles.velocity[i] = b.point_velocity(&x);
                particles.body[i] = bi as u32;
                normals.push(b.particle_normal(a));
                m.push((a, i));
            }
            map.push(m);
        }
        let radius: Vec<f64> = bodies.bodies.iter().map(|b| b.particle_radius()).collect();
        let runaway_speed = runaway_speed(&particles, &bodies, &radius, options.gravity.norm());
        let mut fluid = Isph::new(particles, kernel, options)?;
        fluid.set_wall_normals(normals)?;
        let previous = bodies
            .bodies
            .iter()
            .map(|b| (b.velocity, b.angular_velocity))
            .collect();
        let added = bodies
            .bodies
            .iter()
            .zip(&added_mass)
            .map(|(b, &ma)| {
                // Rotational estimate: the same ratio to the body's own inertia.
                generalised_mass::<D>(b.mass, &b.world_inertia()) * (ma / b.mass)
            })
            .collect();
        let n = bodies.bodies.len();
        Ok(FluidBodies {
            fluid,
            bodies,
            map,
            added_mass: added,
            added_mass_interval: 5,
            added_mass_failures: 0,
            estimate: added_mass,
            previous,
            forces: vec![(SVector::zeros(), Vector3::zeros()); n],
            domain: None,
            removed: 0,
            runaway_speed,
            radius,
        })
    }

    /// An error when a free body is faster than [`FluidBodies::runaway_speed`] after a step of
    /// `dt`, naming the body, its speeds and position, the step and the time.
    fn check_runaway(&self, dt: f64) -> Result<()> {
        for (b, body) in self.bodies.bodies.iter().enumerate() {
            let v = body.velocity.norm();
            let rim = body.angular_velocity.norm() * self.radius[b];
            let fast = v.is_nan() || rim.is_nan() || v.max(rim) > self.runaway_speed;
            if body.is_free() && fast {
                return Err(Error::StepFailed {
                    step: self.fluid.steps,
                    time: self.fluid.time,
                    message: format!(
                        "body {b} has run away (a blow-up of the pressure around it): its \
                         centre moves at {v:.3e} m/s and its rim at {rim:.3e} m/s, above the \
                         runaway speed {:.3e} m/s (ten times a fall through the whole scene \
                         plus the fastest initial motion); centre at x = {:?}, time step \
                         {:.3e} s",
                        self.runaway_speed,
                        body.position.as_slice(),
                        dt,
                    ),
                });
            }
        }
        Ok(())
    }

    /// Sets the domain box [lo, hi] (use ±∞ for an unbounded side, e.g. an open top). Fluid
    /// particles outside it after a step have left the flow for good (splash fallen over a
    /// tank wall, which would otherwise fall forever and shrink the CFL time step); they are
    /// removed and counted in [`FluidBodies::removed`], as DualSPHysics excludes particles
    /// that leave its domain (Domínguez et al. 2022, Comput. Part. Mech. 9). Walls and bodies
    /// are never removed.
    pub fn set_domain(&mut self, lo: SVector<f64, D>, hi: SVector<f64, D>) -> Result<()> {
        if (0..D).any(|k| lo[k].is_nan() || hi[k].is_nan() || lo[k] >= hi[k]) {
            return Err(Error::invalid(
                format!("domain box {lo:?} to {hi:?}"),
                "a lower corner below the upper corner in every axis",
            ));
        }
        self.domain = Some((lo, hi));
        Ok(())
    }

    /// Removes the fluid particles outside the domain box; returns how many.
    fn exclude_outside(&mut self) -> Result<usize> {
        let Some((lo, hi)) = self.domain else {
            return Ok(0);
        };
        let p = &self.fluid.particles;
        let keep: Vec<bool> = (0..p.len())
            .map(|i| {
                p.kind[i] != ParticleKind::Fluid
                    || (0..D).all(|k| p.position[i][k] >= lo[k] && p.position[i][k] <= hi[k])
            })
            .collect();
        let gone = keep.iter().filter(|&&k| !k).count();
        if gone == 0 {
            return Ok(0);
        }
        // New index of each kept particle: its rank among the kept ones.
        let mut rank = Vec::with_capacity(keep.len());
        let mut next = 0;
        for &k in &keep {
            rank.push(next);
            next += usize::from(k);
        }
        for m in &mut self.map {
            for (_, i) in m.iter_mut() {
                *i = rank[*i];
            }
        }
        self.fluid.remove_particles(&keep)?;
        self.removed += gone;
        Ok(gone)
    }

    /// Fluid indices of body `b`'s particles.
    pub fn body_particles(&self, b: usize) -> impl Iterator<Item = usize> + '_ {
        self.map[b].iter().map(|&(_, i)| i)
    }

    /// Replaces each free body's added-mass matrix by the scheme's own: for each of its
    /// generalised velocity components, the response of the fluid's force and torque on the
    /// body to a unit velocity of that component in the last step's pressure system
    /// ([`Isph::wall_velocity_response`]), times `dt`; symmetrised, its eigenvalues clamped to
    /// [0, cap] (below). A body whose response cannot be solved keeps its previous matrix.
    /// Called after the fluid step, before any particle is removed.
    fn update_added_mass(&mut self, dt: f64) -> Result<()> {
        let n = self.fluid.particles.len();
        let r = rotations(D);
        'bodies: for (b, m) in self.map.iter().enumerate() {
            let body = &self.bodies.bodies[b];
            if !body.is_free() {
                continue;
            }
            let centre = body.position;
            let x = &self.fluid.particles.position;
            let mut response = DMatrix::zeros(D + r, D + r);
            for k in 0..D + r {
                let mut du = vec![SVector::<f64, D>::zeros(); n];
                for &(_, i) in m {
                    du[i] = if k < D {
                        SVector::<f64, D>::from_fn(|c, _| if c == k { 1.0 } else { 0.0 })
                    } else {
                        let mut axis = Vector3::zeros();
                        axis[3 - r + (k - D)] = 1.0;
                        lower::<D>(&axis.cross(&lift(&(x[i] - centre))))
                    };
                }
                // A response that cannot be solved keeps the body's previous estimate.
                let Ok(df) = self.fluid.wall_velocity_response(&du, dt) else {
                    self.added_mass_failures += 1;
                    continue 'bodies;
                };
                let (mut f, mut t) = (SVector::<f64, D>::zeros(), Vector3::zeros());
                for &(_, i) in m {
                    f += df[i];
                    t += lift(&(x[i] - centre)).cross(&lift(&df[i]));
                }
                response.set_column(k, &(generalised(&f, &t) * (-dt)));
            }
            // In units of mass throughout: the rotations scaled by the radius of gyration r_g.
            let iw = body.world_inertia();
            let r_g = (if D == 2 { iw[(2, 2)] } else { iw.trace() / 3.0 } / body.mass).sqrt();
            let scale = DVector::from_iterator(
                D + r,
                (0..D + r).map(|k| if k < D { 1.0 } else { 1.0 / r_g }),
            );
            let scaled =
                DMatrix::from_diagonal(&scale) * &response * DMatrix::from_diagonal(&scale);
            let symmetric = (&scaled + scaled.transpose()) * 0.5;
            // An added mass is at least 0; and at most the larger of the body's mass and its
            // first estimate times its size in spacings, 2 r_g/Δx (twelve times the squeeze
            // film of a face of that size at a gap of one spacing, ρ L³/(12 Δx)): a pocket of
            // water with no free surface touching the body (a droplet caught against it) is an
            // all-Neumann block of the pressure system, regularised only by its diagonal shift,
            // and its response is not an added mass.
            let cap = self.estimate[b].max(body.mass) * (2.0 * r_g / self.bodies.spacing).max(1.0);
            let eigen = symmetric.symmetric_eigen();
            let clamped =
                DVector::from_iterator(D + r, eigen.eigenvalues.iter().map(|&l| l.clamp(0.0, cap)));
            let unscale = scale.map(|v| 1.0 / v);
            self.added_mass[b] = DMatrix::from_diagonal(&unscale)
                * (&eigen.eigenvectors
                    * DMatrix::from_diagonal(&clamped)
                    * eigen.eigenvectors.transpose())
                * DMatrix::from_diagonal(&unscale);
        }
        Ok(())
    }

    /// The added-mass matrix of body `b` over its generalised velocity (v, ω_z) in 2D or
    /// (v, ω) in 3D, as the last step's coupling used it (see the module notes).
    pub fn added_mass(&self, b: usize) -> &DMatrix<f64> {
        &self.added_mass[b]
    }

    /// One coupled step: fluid, then the bodies over the same Δt, then the body particles.
    pub fn step(&mut self) -> Result<CoupledReport> {
        let fluid = self.fluid.step()?;
        let dt = fluid.dt;
        // Fluid force and torque on each body.
        let f = self.fluid.body_particle_forces();
        let x = &self.fluid.particles.position;
        for (b, m) in self.map.iter().enumerate() {
            let centre = self.bodies.bodies[b].position;
            let mut force = SVector::<f64, D>::zeros();
            let mut torque = Vector3::zeros();
            for &(_, i) in m {
                force += f[i];
                torque += lift(&(x[i] - centre)).cross(&lift(&f[i]));
            }
            self.forces[b] = (force, torque);
        }
        if self.added_mass_interval > 0 && self.fluid.steps % self.added_mass_interval == 0 {
            self.update_added_mass(dt)?;
        }
        // Artificial added mass: (M + M̃)(Vⁿ⁺¹ − Vⁿ) = Δt (F + M g) + M̃ (Vⁿ − Vⁿ⁻¹) over the
        // generalised velocity V = (v, ω), the previous acceleration without its contact
        // impulses, passed to the bodies as the force M a − M g and the torque I α.
        let mut effective = Vec::with_capacity(self.forces.len());
        for (b, body) in self.bodies.bodies.iter().enumerate() {
            let (force, torque) = self.forces[b];
            let (v_prev, w_prev) = self.previous[b];
            let mass = generalised_mass::<D>(body.mass, &body.world_inertia());
            let gravity = generalised(&self.bodies.gravity, &Vector3::zeros());
            let a_prev = generalised(
                &((body.velocity - v_prev) / dt),
                &((body.angular_velocity - w_prev) / dt),
            );
            let ma = &self.added_mass[b];
            let rhs = generalised(&force, &torque) + &mass * &gravity + ma * a_prev;
            let accel = (&mass + ma).lu().solve(&rhs).ok_or_else(|| {
                Error::invalid(
                    format!("the mass matrix of body {b} with its added mass"),
                    "an invertible matrix (a body of positive mass and inertia)",
                )
            })?;
            effective.push(split::<D>(&(&mass * (accel - gravity))));
        }
        let before: Vec<(SVector<f64, D>, Vector3<f64>)> = self
            .bodies
            .bodies
            .iter()
            .map(|b| (b.velocity, b.angular_velocity))
            .collect();
        let bodies = self.bodies.advance(dt, &effective)?;
        self.check_runaway(dt)?;
        self.previous = before
            .iter()
            .zip(&self.bodies.bodies)
            .zip(bodies.impulse.iter().zip(&bodies.angular_impulse))
            .map(|(((v, w), b), (j, l))| {
                let dw = b.inverse_inertia() * l;
                (v + lower::<D>(j) / b.mass, w + dw)
            })
            .collect();
        // Place the body particles for the next fluid step.
        for (b, m) in self.map.iter().enumerate() {
            let body = &self.bodies.bodies[b];
            for &(a, i) in m {
                let xa = body.particle_position(a);
                self.fluid.particles.position[i] = xa;
                self.fluid.particles.velocity[i] = body.point_velocity(&xa);
                self.fluid.set_wall_normal(i, body.particle_normal(a));
            }
        }
        let removed = self.exclude_outside()?;
        Ok(CoupledReport {
            fluid,
            bodies,
            removed,
        })
    }
}

/// The default runaway speed of [`FluidBodies::new`]: 10 (sqrt(2 |g| L) + u₀), L the diagonal
/// of the box around all particles and body particles, u₀ the fastest initial particle or body
/// point (body `b`'s rim at `radius[b]`); infinite when that is zero.
fn runaway_speed<const D: usize>(
    particles: &Particles<D>,
    bodies: &RigidSystem<D>,
    radius: &[f64],
    gravity: f64,
) -> f64 {
    let mut lo = SVector::<f64, D>::repeat(f64::INFINITY);
    let mut hi = SVector::<f64, D>::repeat(f64::NEG_INFINITY);
    let mut u0 = 0.0f64;
    for (x, u) in particles.position.iter().zip(&particles.velocity) {
        lo = lo.inf(x);
        hi = hi.sup(x);
        u0 = u0.max(u.norm());
    }
    for (b, body) in bodies.bodies.iter().enumerate() {
        for a in 0..body.particles.len() {
            let x = body.particle_position(a);
            lo = lo.inf(&x);
            hi = hi.sup(&x);
        }
        u0 = u0.max(body.velocity.norm() + body.angular_velocity.norm() * radius[b]);
    }
    let extent = if lo[0] <= hi[0] {
        (hi - lo).norm()
    } else {
        0.0
    };
    let speed = 10.0 * ((2.0 * gravity * extent).sqrt() + u0);
    if speed > 0.0 { speed } else { f64::INFINITY }
}

/// Number of rotational degrees of freedom in D dimensions (1 in 2D, 3 in 3D).
fn rotations(d: usize) -> usize {
    if d == 2 { 1 } else { 3 }
}

/// The generalised vector (v, ω) of a body: v's D components, then ω_z in 2D or ω in 3D.
fn generalised<const D: usize>(v: &SVector<f64, D>, w: &Vector3<f64>) -> DVector<f64> {
    let r = rotations(D);
    DVector::from_iterator(
        D + r,
        v.iter().copied().chain(w.iter().copied().skip(3 - r)),
    )
}

/// The inverse of [`generalised`]: (v, ω) with ω_x = ω_y = 0 in 2D.
fn split<const D: usize>(g: &DVector<f64>) -> (SVector<f64, D>, Vector3<f64>) {
    let r = rotations(D);
    let v = SVector::<f64, D>::from_iterator(g.iter().copied().take(D));
    let mut w = Vector3::zeros();
    for k in 0..r {
        w[3 - r + k] = g[D + k];
    }
    (v, w)
}

/// The generalised mass matrix diag(m, …, m, I) of a body of mass `mass` and world inertia
/// `inertia` in D dimensions (its zz entry in 2D).
fn generalised_mass<const D: usize>(mass: f64, inertia: &nalgebra::Matrix3<f64>) -> DMatrix<f64> {
    let r = rotations(D);
    let mut m = DMatrix::zeros(D + r, D + r);
    for k in 0..D {
        m[(k, k)] = mass;
    }
    for a in 0..r {
        for b in 0..r {
            m[(D + a, D + b)] = inertia[(3 - r + a, 3 - r + b)];
        }
    }
    m
}
