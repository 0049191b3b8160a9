//! A set of rigid bodies with walls and contact laws, advanced in time with ETI contacts
//! (NOTES §4.4–§4.6).
//!
//! Per step: velocities from the external (fluid) force, torque and gravity → contact
//! detection at the predicted configuration (a pair is a contact if its gap closes within the
//! step) → ETI impulses → positions and orientations. Contacts are between particles of
//! different bodies (|x_b − x_a| < Δx, normal along the line of centres) and between body
//! particles and wall planes (the plane's normal: a flat wall gives no bumps).

use super::body::{RigidBody, lift, lower};
use super::eti::{Contact, ContactBody, EtiOptions, EtiReport, resolve};
use crate::{Error, Result};
use nalgebra::{SVector, Vector3};

/// A wall plane: the fluid and the bodies are on the side its normal points to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane<const D: usize> {
    /// A point on the plane (m).
    pub point: SVector<f64, D>,
    /// Unit normal pointing into the domain.
    pub normal: SVector<f64, D>,
    /// Its material (index into the contact-law table).
    pub material: u16,
}

/// Restitution and friction of a pair of materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// Stronge's energetic coefficient of restitution e ∈ [0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient μ ≥ 0.
    pub friction: f64,
}

/// Contact laws per material pair, with a default for pairs not listed.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTable {
    /// The law of pairs not listed.
    pub default: ContactLaw,
    /// Laws of listed (unordered) material pairs.
    pub pairs: Vec<((u16, u16), ContactLaw)>,
}

impl ContactTable {
    /// One law for every pair.
    pub fn uniform(restitution: f64, friction: f64) -> Self {
        ContactTable {
            default: ContactLaw {
                restitution,
                friction,
            },
            pairs: Vec::new(),
        }
    }

    /// The law of materials `a` and `b` (in either order).
    pub fn law(&self, a: u16, b: u16) -> ContactLaw {
        self.pairs
            .iter()
            .find(|((x, y), _)| (*x, *y) == (a, b) || (*y, *x) == (a, b))
            .map(|(_, l)| *l)
            .unwrap_or(self.default)
    }

    /// Checks e ∈ [0, 1] and μ ≥ 0 for every law.
    pub fn validate(&self) -> Result<()> {
        for l in std::iter::once(&self.default).chain(self.pairs.iter().map(|(_, l)| l)) {
            if !((0.0..=1.0).contains(&l.restitution)
                && l.friction >= 0.0
                && l.friction.is_finite())
            {
                return Err(Error::invalid(
                    format!("contact law e = {}, μ = {}", l.restitution, l.friction),
                    "restitution in [0, 1] and friction ≥ 0",
                ));
            }
        }
        Ok(())
    }
}

/// What one step of the bodies did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RigidReport {
    /// Contact points found.
    pub contacts: usize,
    /// ETI solver report (summed over sub-steps).
    pub eti: EtiReport,
    /// Sub-steps taken.
    pub substeps: usize,
    /// Contact impulse on each body over the step (N s; per metre in 2D).
    pub impulse: Vec<SVector<f64, 3>>,
    /// Angular contact impulse on each body over the step about its centre of mass, in world
    /// axes (N m s; per metre in 2D, where only its z component is non-zero).
    pub angular_impulse: Vec<SVector<f64, 3>>,
}

/// Rigid bodies, wall planes and contact laws.
#[derive(Debug, Clone)]
pub struct RigidSystem<const D: usize> {
    /// The bodies.
    pub bodies: Vec<RigidBody<D>>,
    /// The wall planes.
    pub walls: Vec<Plane<D>>,
    /// Restitution and friction per material pair.
    pub laws: ContactTable,
    /// Gravity (m/s²).
    pub gravity: SVector<f64, D>,
    /// Particle spacing Δx of the bodies: the contact diameter.
    pub spacing: f64,
    /// Extra gap kept between surfaces in contact (m): 0 for dry contact. In water, Δx: one
    /// layer of fluid particles stays between a body and what it rests on, instead of a film
    /// thinner than a particle that the PPE would have to squeeze out at a speed ∝ 1/gap
    /// ([`crate::rigid::FluidBodies`]).
    pub film: f64,
    /// ETI settings.
    pub eti: EtiOptions,
    /// Largest displacement of a body point per sub-step, in units of Δx (NOTES §4.6: 0.1).
    pub max_substep_motion: f64,
    /// Simulated time (s).
    pub time: f64,
}

impl<const D: usize> RigidSystem<D> {
    /// A system of `bodies` resolved at spacing `spacing`, with no walls.
    pub fn new(bodies: Vec<RigidBody<D>>, spacing: f64, gravity: SVector<f64, D>) -> Self {
        RigidSystem {
            bodies,
            walls: Vec::new(),
            laws: ContactTable::uniform(0.5, 0.0),
            gravity,
            spacing,
            film: 0.0,
            eti: EtiOptions::default(),
            max_substep_motion: 0.1,
            time: 0.0,
        }
    }

    /// Contacts whose gap closes within `dt` at the current velocities.
    pub fn detect(&self, dt: f64) -> Vec<Contact> {
        let dx = self.spacing;
        let mut out = Vec::new();
        // Particles in the outer layer only can touch anything first.
        let shell: Vec<Vec<usize>> = self
            .bodies
            .iter()
            .map(|b| {
                (0..b.particles.len())
                    .filter(|&a| b.particles[a].depth < dx)
                    .collect()
            })
            .collect();
        let world: Vec<Vec<(SVector<f64, D>, SVector<f64, D>)>> = self
            .bodies
            .iter()
            .zip(&shell)
            .map(|(b, s)| {
                s.iter()
                    .map(|&a| {
                        let x = b.particle_position(a);
                        (x, b.point_velocity(&x))
                    })
                    .collect()
            })
            .collect();
        for (bi, b) in self.bodies.iter().enumerate() {
            if !b.is_free() {
                continue;
            }
            for wall in &self.walls {
                let law = self.laws.law(wall.material, b.material);
                for (x, u) in &world[bi] {
                    let gap = (x - wall.point).dot(&wall.normal) - 0.5 * dx - self.film;
                    if gap + dt * u.dot(&wall.normal).min(0.0) < 0.0 {
                        out.push(Contact {
                            a: None,
                            b: bi,
                            point: lift(&(x - wall.normal * (0.5 * dx))),
                            normal: lift(&wall.normal),
                            restitution: law.restitution,
                            friction: law.friction,
                        });
                    }
                }
            }
        }
        let reach: Vec<f64> = self
            .bodies
            .iter()
            .map(|b| b.particle_radius() + dx + self.film)
            .collect();
        for ai in 0..self.bodies.len() {
            for bi in ai + 1..self.bodies.len() {
                let (a, b) = (&self.bodies[ai], &self.bodies[bi]);
                if !(a.is_free() || b.is_free()) {
                    continue;
                }
                let rel = (b.velocity - a.velocity).norm() * dt;
                if (b.position - a.position).norm() > reach[ai] + reach[bi] + rel {
                    continue;
                }
                let law = self.laws.law(a.material, b.material);
                for (xa, ua) in &world[ai] {
                    for (xb, ub) in &world[bi] {
                        let d = xb - xa;
                        let r = d.norm();
                        let reach = dx + self.film;
                        if r >= reach + rel || r == 0.0 {
                            continue;
                        }
                        let n = d / r;
                        if r - reach + dt * (ub - ua).dot(&n).min(0.0) < 0.0 {
                            out.push(Contact {
                                a: Some(ai),
                                b: bi,
                                point: lift(&((xa + xb) * 0.5)),
                                normal: lift(&n),
                                restitution: law.restitution,
                                friction: law.friction,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// Advances the bodies over `dt` under the per-body external `forces` (force, torque about
    /// the centre of mass; constant over the step) and gravity, in sub-steps that move no body
    /// point more than `max_substep_motion` Δx.
    pub fn advance(
        &mut self,
        dt: f64,
        forces: &[(SVector<f64, D>, Vector3<f64>)],
    ) -> Result<RigidReport> {
        if forces.len() != self.bodies.len() {
            return Err(Error::invalid(
                format!(
                    "{} body forces for {} bodies",
                    forces.len(),
                    self.bodies.len()
                ),
                "one force and torque per body",
            ));
        }
        let speed = self
            .bodies
            .iter()
            .map(|b| {
                let r = b
                    .particles
                    .iter()
                    .map(|p| p.offset.norm())
                    .fold(0.0, f64::max);
                let accel = if b.is_free() {
                    (forces.iter().map(|f| f.0.norm()).fold(0.0, f64::max) / b.mass)
                        + self.gravity.norm()
                } else {
                    0.0
                };
                b.velocity.norm() + b.angular_velocity.norm() * r + accel * dt
            })
            .fold(0.0, f64::max);
        let n_sub = ((speed * dt / (self.max_substep_motion * self.spacing)).ceil() as usize)
            .clamp(1, 10_000);
        let h = dt / n_sub as f64;
        let mut report = RigidReport {
            impulse: vec![SVector::zeros(); self.bodies.len()],
            angular_impulse: vec![SVector::zeros(); self.bodies.len()],
            substeps: n_sub,
            ..Default::default()
        };
        for _ in 0..n_sub {
            self.substep(h, forces, &mut report)?;
        }
        Ok(report)
    }

    fn substep(
        &mut self,
        h: f64,
        forces: &[(SVector<f64, D>, Vector3<f64>)],
        report: &mut RigidReport,
    ) -> Result<()> {
        let t_mid = self.time + 0.5 * h;
        for (b, (f, t)) in self.bodies.iter_mut().zip(forces) {
            if let Some((v, w)) = b.prescribed_velocity(t_mid) {
                b.velocity = v;
                b.angular_velocity = w;
            } else {
                b.apply_forces(f, t, &self.gravity, h);
            }
        }
        let contacts = self.detect(h);
        report.contacts = report.contacts.max(contacts.len());
        if !contacts.is_empty() {
            let mut cb: Vec<ContactBody> = self
                .bodies
                .iter()
                .map(|b| ContactBody {
                    inverse_mass: b.inverse_mass(),
                    inverse_inertia: b.inverse_inertia(),
                    position: lift(&b.position),
                    velocity: lift(&b.velocity),
                    angular_velocity: b.angular_velocity,
                })
                .collect();
            let before: Vec<(Vector3<f64>, Vector3<f64>)> = cb
                .iter()
                .map(|c| (c.velocity, c.angular_velocity))
                .collect();
            // Approach speeds of the order of what gravity adds in a sub-step are resting
            // contact (restitution 0), or a body at rest would chatter.
            let mut eti = self.eti;
            eti.resting_speed = eti.resting_speed.max(2.0 * self.gravity.norm() * h);
            let (_, r) = resolve(&mut cb, &contacts, &eti);
            if !r.converged {
                return Err(Error::StepFailed {
                    step: 0,
                    time: self.time + h,
                    message: format!(
                        "rigid-body contacts did not resolve in {} sweeps ({} contacts)",
                        r.sweeps,
                        contacts.len()
                    ),
                });
            }
            report.eti.sweeps += r.sweeps;
            report.eti.active = report.eti.active.max(r.active);
            report.eti.normal_impulse += r.normal_impulse;
            report.eti.converged = true;
            for (k, (b, c)) in self.bodies.iter_mut().zip(&cb).enumerate() {
                if b.is_free() {
                    let mut w = c.angular_velocity;
                    if D == 2 {
                        w[0] = 0.0;
                        w[1] = 0.0;
                    }
                    report.impulse[k] += (c.velocity - before[k].0) * b.mass;
                    report.angular_impulse[k] += b.world_inertia() * (w - before[k].1);
                    b.velocity = lower(&c.velocity);
                    b.angular_velocity = w;
                }
            }
        }
        for b in &mut self.bodies {
            b.advance_position(h);
        }
        self.time += h;
        Ok(())
    }

    /// Total kinetic energy of the free bodies.
    pub fn kinetic_energy(&self) -> f64 {
        self.bodies
            .iter()
            .filter(|b| b.is_free())
            .map(|b| b.kinetic_energy())
            .sum()
    }
}
