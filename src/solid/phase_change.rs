//! Solid-to-fluid phase change (NOTES §5.4): a TLSPH particle whose failure measure has passed
//! its threshold becomes a fluid particle; the rest of the body stays behind as the boundary of
//! the flow.
//!
//! On conversion a particle keeps its mass m = ρ₀V⁰, position and velocity, and takes the
//! pressure from the solid's mean stress, p = −tr σ/3 (σ the Cauchy stress with its out-of-plane
//! component in plane strain). The fluid is incompressible at the solid's reference density
//! ρ₀, so the fluid particle's volume is m/ρ₀ = V⁰: mass is conserved exactly, particle by
//! particle. The particles that have not failed — and the clamped ones — become wall particles at
//! their current positions, at rest: the staged form of the phase change, in which the remaining
//! solid is frozen as the flow's wall (it keeps its shape; it does not deform further under the
//! load of the flowing material).

use super::Solid;
use crate::scene::{ParticleKind, Particles};

/// What makes a solid particle fail (change phase).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FailureMeasure {
    /// Accumulated equivalent plastic strain ε̄ᵖ at or above this threshold.
    PlasticStrain(f64),
    /// The failing mechanism of a body that was loaded quasi-statically: ε̄ᵖ at or above
    /// `plastic_strain`, or a speed at or above `speed` (m/s). A block that slides on a shear
    /// band moves without straining; the rest of the body is at rest.
    Mechanism {
        /// Threshold of ε̄ᵖ.
        plastic_strain: f64,
        /// Threshold of |v| (m/s).
        speed: f64,
    },
}

impl FailureMeasure {
    /// Whether solid particle `i` of `solid` has failed.
    pub fn failed<const D: usize>(&self, solid: &Solid<D>, i: usize) -> bool {
        match *self {
            FailureMeasure::PlasticStrain(limit) => {
                !solid.clamped()[i] && solid.material_state()[i].plastic_strain >= limit
            }
            FailureMeasure::Mechanism {
                plastic_strain,
                speed,
            } => {
                !solid.clamped()[i]
                    && (solid.material_state()[i].plastic_strain >= plastic_strain
                        || solid.velocity[i].norm() >= speed)
            }
        }
    }
}

/// A failure criterion as a case file gives it ([`FailureMeasure`] once the fastest speed is
/// known): ε̄ᵖ at or above `plastic_strain`, or — with `speed_fraction` — a speed at or above
/// that fraction of the fastest solid particle's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailureMeasureSpec {
    /// Threshold of ε̄ᵖ.
    pub plastic_strain: f64,
    /// Fraction of the fastest speed at which a particle counts as moving with the mechanism.
    pub speed_fraction: Option<f64>,
}

impl FailureMeasureSpec {
    /// The measure for solids whose fastest particle moves at `fastest` (m/s).
    pub fn measure(&self, fastest: f64) -> FailureMeasure {
        match self.speed_fraction {
            None => FailureMeasure::PlasticStrain(self.plastic_strain),
            Some(f) => FailureMeasure::Mechanism {
                plastic_strain: self.plastic_strain,
                speed: f * fastest,
            },
        }
    }
}

/// The particles after a phase change, and where each came from.
#[derive(Debug, Clone)]
pub struct PhaseChanged<const D: usize> {
    /// Fluid particles (the failed ones, first) and wall particles (the rest of the body).
    pub particles: Particles<D>,
    /// The solid particle each one came from.
    pub source: Vec<usize>,
    /// How many became fluid.
    pub fluid: usize,
}

/// Converts the failed particles of `solid` (by `measure`) into fluid particles of material
/// `material` and the others into walls; see the module documentation for what is kept.
pub fn solid_to_fluid<const D: usize>(
    solid: &Solid<D>,
    measure: &FailureMeasure,
    material: u16,
) -> PhaseChanged<D> {
    let n = solid.len();
    let rho0 = solid.material().elastic().density;
    let failed: Vec<bool> = (0..n).map(|i| measure.failed(solid, i)).collect();
    let order: Vec<usize> = (0..n)
        .filter(|&i| failed[i])
        .chain((0..n).filter(|&i| !failed[i]))
        .collect();
    let mut particles = Particles::<D>::new();
    let mass = solid.mass();
    let stress = solid.cauchy_stress();
    for &i in &order {
        let kind = if failed[i] {
            ParticleKind::Fluid
        } else {
            ParticleKind::Wall
        };
        let k = particles.push(solid.position[i], kind, mass[i] / rho0, rho0);
        // Exactly the solid's mass (volume · density can differ from it in the last bit).
        particles.mass[k] = mass[i];
        particles.material[k] = material;
        if failed[i] {
            particles.velocity[k] = solid.velocity[i];
            particles.pressure[k] = -stress[i].trace() / 3.0;
        }
    }
    PhaseChanged {
        particles,
        source: order,
        fluid: failed.iter().filter(|&&f| f).count(),
    }
}
