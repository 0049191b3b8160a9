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
            if min_singular_value_small(&a) < min_singular_value_limit(min_singular) {
                return (SMatrix::identity(), true);
            }
            match a.try_inverse() {
                Some(inv) => (inv, false),
                None => (SMatrix::identity(), true),
            }
        })
        .unzip();
    CorrectionMatrices { matrix, fallback }
}

/// Smallest singular value of a D×D matrix: in 2D from the closed-form eigenvalues of AᵀA,
/// in 3D from nalgebra's fixed-size SVD (0 when not finite).
fn min_singular_value_small<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    if a.iter().any(|v| !v.is_finite()) {
        return 0.0;
    }
    match D {
        2 => {
            let b = a.transpose() * a;
            let (tr, det) = (
                b[(0, 0)] + b[(1, 1)],
                b[(0, 0)] * b[(1, 1)] - b[(0, 1)] * b[(1, 0)],
            );
            let disc = (tr * tr - 4.0 * det).max(0.0).sqrt();
            (0.5 * (tr - disc)).max(0.0).sqrt()
        }
        3 => nalgebra::Matrix3::from_fn(|r, c| a[(r, c)])
            .singular_values()
            .min(),
        _ => min_singular_value(&DMatrix::from_fn(D, D, |r, c| a[(r, c)])),
    }
}

/// A limit of zero still rejects exactly singular matrices.
fn min_singular_value_limit(limit: f64) -> f64 {
    limit.max(f64::MIN_POSITIVE)
}
