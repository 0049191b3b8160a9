//! Solids: total-Lagrangian SPH (TLSPH) for finite-strain elastic and elastoplastic bodies in 2D
//! plane strain and 3D (NOTES §5; docs/solids.md).
//!
//! The pieces, each in its own file:
//!
//! | file | what it computes |
//! |---|---|
//! | [`reference`](mod@reference) | reference configuration: X, V⁰, neighbours fixed at t = 0, W⁰_ij, ∇₀W_ij, L⁰_i |
//! | [`deformation`] | F_i = [Σ_j V⁰_j (x_j − x_i) ⊗ ∇₀W_ij] L⁰_iᵀ (exact for homogeneous deformations) |
//! | [`material`] | Kirchhoff stress from F: Neo-Hookean; Hencky + Drucker–Prager/Mohr–Coulomb with tension cut-off; Hencky + J2 |
//! | [`forces`] | momentum balance with the first Piola–Kirchhoff stress, hourglass control |
//! | [`boundary`] | clamps, rigid platens (frictionless contact or bonded) with reactions, surface pressures |
//! | [`body`] | the body ([`Solid`]) and its explicit step with Δt = CFL · h / c_p |
//! | [`phase_change`] | failed solid particles into fluid particles, the rest into walls (NOTES §5.4) |
//! | [`coupled`] | solids in an ISPH fluid: their surface layers moving walls of the fluid, the fluid force on them, sub-stepped |

pub mod body;
pub mod boundary;
pub mod coupled;
pub mod deformation;
pub mod forces;
pub mod material;
pub mod phase_change;
pub mod reference;

pub use body::{Solid, SolidOptions};
pub use boundary::{Platen, PlatenContact, SurfaceLoad, face_particles, smooth_ramp};
pub use coupled::FluidSolids;
pub use deformation::material_gradient;
pub use material::{DpMatching, Elastic, J2, MaterialState, MohrCoulomb, SolidMaterial, YieldMode};
pub use phase_change::{FailureMeasure, PhaseChanged, solid_to_fluid};
pub use reference::{Reference, SolidGradient};
