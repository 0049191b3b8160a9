//! Boundary conditions of a solid: rigid platens that move with a prescribed velocity and
//! either touch the solid (frictionless, unilateral contact) or are bonded to it (frictionless,
//! bilateral), with the reaction force each exerts; surface pressures (follower loads); and a
//! smooth ramp for starting loads without a shock.

use nalgebra::SVector;

/// Smooth start s(τ): 0 for τ ≤ 0, ½(1 − cos πτ) for 0 < τ < 1, 1 for τ ≥ 1.
pub fn smooth_ramp(tau: f64) -> f64 {
    if tau <= 0.0 {
        0.0
    } else if tau >= 1.0 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * tau).cos())
    }
}

/// How a platen acts on the particles near it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlatenContact {
    /// Frictionless unilateral contact: a particle may not come closer to the plane than the
    /// platen's offset; it is free to leave it and to slide along it.
    Frictionless,
    /// Frictionless bilateral contact: the particles within the offset at the start move with the
    /// platen's normal velocity for ever (a glued specimen end that can still slide sideways), so
    /// the platen can also pull.
    Bonded,
    /// Frictionless bilateral contact as a plane of symmetry: the solid is continued across the
    /// plane by mirror particles (the reflections of the particles within one kernel support of
    /// it, and of their reflections in other, orthogonal symmetry platens), whose deformation
    /// gradient and stress are the reflections of their sources' (F' = R F Rᵀ, P' = R P Rᵀ,
    /// R = I − 2nnᵀ) and whose gradient weights towards the solid are the reflections of the
    /// solid's weights towards them. Every particle near the plane then has the support it has
    /// inside the body, so a homogeneous stress is a discrete equilibrium up to the plane (a
    /// one-sided support at a bonded row is not: it leaves a boundary layer whose corners
    /// concentrate stress; docs/solids.md). The reaction is the force of the mirror particles on
    /// the solid. Must be added before the first step, with the body on the normal's side.
    Symmetric,
}

/// A rigid plane that moves with velocity `velocity · s((t − start)/ramp)` ([`smooth_ramp`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Platen<const D: usize> {
    /// Unit normal of the plane, pointing into the solid.
    pub normal: SVector<f64, D>,
    /// A point of the plane (moves with the platen).
    pub point: SVector<f64, D>,
    /// Full velocity of the platen (m/s).
    pub velocity: SVector<f64, D>,
    /// Time at which the platen starts to move (s).
    pub start: f64,
    /// Duration of the smooth velocity ramp (s; 0 for a sudden start).
    pub ramp: f64,
    /// The distance from the plane at which a particle centre touches it (Δx/2 for a plane
    /// laid on the solid's outer particle row).
    pub offset: f64,
    /// Contact or bonded.
    pub contact: PlatenContact,
}

impl<const D: usize> Platen<D> {
    /// Platen velocity at time t.
    pub fn velocity_at(&self, t: f64) -> SVector<f64, D> {
        let s = if self.ramp > 0.0 {
            smooth_ramp((t - self.start) / self.ramp)
        } else if t >= self.start {
            1.0
        } else {
            0.0
        };
        self.velocity * s
    }

    /// Signed distance of `x` from the plane, positive on the solid's side.
    pub fn distance(&self, x: &SVector<f64, D>) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}

/// A pressure p(t) = p · s(t/ramp) on a set of surface particles, applied as the follower force
/// f_i = −p J_i F_i⁻ᵀ N_i A⁰_i (Nanson's formula: the current area vector is J F⁻ᵀ N dA⁰).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceLoad<const D: usize> {
    /// The loaded particles.
    pub particles: Vec<usize>,
    /// Outward unit normal N_i of the reference surface at each.
    pub normal: Vec<SVector<f64, D>>,
    /// Reference surface area A⁰_i each represents (m per metre of depth in 2D, m² in 3D).
    pub area: Vec<f64>,
    /// Full pressure (Pa, positive pushes inward).
    pub pressure: f64,
    /// Duration of the smooth ramp from 0 to the full pressure (s).
    pub ramp: f64,
}

impl<const D: usize> SurfaceLoad<D> {
    /// Pressure at time t.
    pub fn pressure_at(&self, t: f64) -> f64 {
        if self.ramp > 0.0 {
            self.pressure * smooth_ramp(t / self.ramp)
        } else {
            self.pressure
        }
    }
}

/// Indices of the particles whose coordinate along `axis` is within `tolerance` of the
/// extreme (the largest if `upper`, else the smallest): the outer particle layer of a face.
pub fn face_particles<const D: usize>(
    position: &[SVector<f64, D>],
    axis: usize,
    upper: bool,
    tolerance: f64,
) -> Vec<usize> {
    let coord = |i: usize| position[i][axis.min(D - 1)];
    let extreme =
        (0..position.len())
            .map(coord)
            .fold(if upper { f64::MIN } else { f64::MAX }, |a, b| {
                if upper { a.max(b) } else { a.min(b) }
            });
    (0..position.len())
        .filter(|&i| (coord(i) - extreme).abs() <= tolerance)
        .collect()
}
