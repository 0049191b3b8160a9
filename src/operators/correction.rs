//! The kernel-gradient correction matrix L_i (Bonet & Lok 1999; Bonet & Kulasegaram 2000;
//! Randles & Libersky 1996).

use super::StencilInput;
use super::small::min_singular_value;
use nalgebra::{DMatrix, SMatrix};
use rayon::prelude::*;

/// L_i = [Σ_j V_j ∇_iW_ij ⊗ x_ji]⁻¹ per particle (NOTES §2.2), with x_ji = x_j − x_i;
/// `L_i ∇_iW_ij` is the corrected kernel gradient that makes the gradient exact for linear
/// fields. Where the moment matrix has a singular value below the limit
/// ([`super::Conditioning::min_moment_singular_value`]), L_i = I and the particle is flagged.
#[derive(Debug, Clone)]
pub struct CorrectionMatrices<const D: usize> {
    /// L_i, one per particle (the identity where `fallback[i]`).
    pub matrix: Vec<SMatrix<f64, D, D>>,
    /// Particles whose moment matrix was ill-conditioned.
    pub fallback: Vec<bool>,
}

impl<const D: usize> CorrectionMatrices<D> {
    /// Number of particles that fell back to L_i = I.
    pub fn fallbacks(&self) -> usize {
        self.fallback.iter().filter(|&&f| f).count()
    }
}

/// Builds L_i for every particle; see [`CorrectionMatrices`].
pub fn correction_matrices<const D: usize>(
    input: &StencilInput<D>,
    min_singular: f64,
) -> CorrectionMatrices<D> {
    let g = input.graph;
    let (matrix, fallback) = (0..g.len())
        .into_par_iter()
        .map(|i| {
            if !input.is_active(i) {
                return (SMatrix::identity(), false);
            }
            let mut a = SMatrix::<f64, D, D>::zeros();
            for (&j, d) in g.neighbours_of(i).iter().zip(g.displacements_of(i)) {
                let grad = input.kernel.gradient(&(-d), d.norm());
                a += (grad * input.volume[j as usize]) * d.transpose();
            }
            let dyn_a = DMatrix::from_fn(D, D, |r, c| a[(r, c)]);
            if min_singular_value(&dyn_a) < min_singular_value_limit(min_singular) {
                return (SMatrix::identity(), true);
            }
            match dyn_a.try_inverse() {
                Some(inv) => (SMatrix::from_fn(|r, c| inv[(r, c)]), false),
                None => (SMatrix::identity(), true),
            }
        })
        .unzip();
    CorrectionMatrices { matrix, fallback }
}

/// A limit of zero still rejects exactly singular matrices.
fn min_singular_value_limit(limit: f64) -> f64 {
    limit.max(f64::MIN_POSITIVE)
}
