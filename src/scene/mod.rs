//! The particle set and the lattices that fill regions with particles.

pub mod lattice;
pub mod particles;

pub use lattice::{lattice_points, perturb_points};
pub use particles::{NO_BODY, ParticleKind, Particles, retain_flagged};
