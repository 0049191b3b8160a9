//! Differential operators as stencils on the neighbour graph.
//!
//! Every operator here is a set of per-pair weights aligned with the [`NeighbourGraph`]'s
//! pairs, so that applying it is a sparse product:
//!
//! * gradient: ⟨∇φ⟩_i = Σ_j g_ij (φ_j − φ_i)  ([`GradientStencil`]);
//! * Laplacian: ⟨∇²φ⟩_i = Σ_j c_ij (φ_j − φ_i)  ([`LaplacianStencil`]), whose weights are
//!   also the off-diagonal entries of a pressure-Poisson matrix row (diagonal −Σ_j c_ij).
//!
//! The models, by accuracy on a disordered particle cloud:
//!
//! | model | gradient | Laplacian | exact for |
//! |---|---|---|---|
//! | standard | [`gradient_standard`] | [`laplacian_standard`] (Morris 1997 / Shao & Lo 2003) | constants |
//! | corrected | [`gradient_corrected`] (Bonet & Lok 1999) | — | linear fields |
//! | 2nd order, "SPH(2)" | [`second_order`] gradient | [`second_order`] Laplacian (full inverse, Asai et al. 2023) | quadratics |
//! | cubic | — | [`laplacian_cubic`] (weighted least squares) | cubics |
//!
//! Where a correction matrix is ill-conditioned (a truncated support at a free surface, wall or
//! cloud edge) a particle falls back to the next simpler model; each stencil counts and flags
//! those particles.
//!
//! [`NeighbourGraph`]: crate::neighbours::NeighbourGraph

mod correction;
mod cubic;
mod gradient;
mod input;
mod laplacian;
mod models;
mod second_order;
mod small;
mod taylor;
mod volume;

pub use correction::{CorrectionMatrices, correction_matrices};
pub use cubic::laplacian_cubic;
pub use gradient::{GradientStencil, gradient_corrected, gradient_standard};
pub use input::{Conditioning, StencilInput};
pub use laplacian::{LaplacianStencil, laplacian_standard};
pub use models::{GradientModel, LaplacianModel, Operators};
pub use second_order::{SecondOrder, full_inverse_decoupled, second_order};
pub use volume::number_density_volumes;
