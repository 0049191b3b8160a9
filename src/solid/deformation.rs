//! The deformation gradient F_i and its rate Ḟ_i from the corrected reference gradients
//! (Bonet & Kulasegaram 2000; Ganzenmüller 2015, Eq. 9; NOTES §5.1).

use super::Reference;
use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;

/// F_i = Σ_j (u_j − u_i) ⊗ g_ij for a field u, with the reference gradient weights g_ij
/// (for the corrected gradient g_ij = V⁰_j L⁰_i ∇₀W_ij, so F_i = [Σ_j V⁰_j (u_j − u_i) ⊗ ∇₀W_ij]
/// L⁰_iᵀ, NOTES §5.1): with u = x (current positions) the deformation gradient, with u = v its
/// rate Ḟ_i. Exact (to round-off) when u is affine in X, for any particle arrangement (the patch
/// test).
pub fn material_gradient<const D: usize>(
    reference: &Reference<D>,
    field: &[SVector<f64, D>],
) -> Vec<SMatrix<f64, D, D>> {
    let g = &reference.graph;
    (0..g.len())
        .into_par_iter()
        .map(|i| {
            let mut a = SMatrix::<f64, D, D>::zeros();
            for k in g.pair_range(i) {
                let j = g.neighbours()[k] as usize;
                a += (field[j] - field[i]) * reference.gradient_weight[k].transpose();
            }
            a
        })
        .collect()
}

/// Embeds a D × D deformation gradient into 3 × 3 with F_zz = 1 (and F_yy = 1 when D = 1):
/// the plane-strain kinematics of a 2D body.
pub fn embed3<const D: usize>(f: &SMatrix<f64, D, D>) -> nalgebra::Matrix3<f64> {
    let mut out = nalgebra::Matrix3::identity();
    for r in 0..D.min(3) {
        for c in 0..D.min(3) {
            out[(r, c)] = f[(r, c)];
        }
    }
    out
}

/// The leading D × D block of a 3 × 3 matrix.
pub fn leading_block<const D: usize>(m: &nalgebra::Matrix3<f64>) -> SMatrix<f64, D, D> {
    SMatrix::from_fn(|r, c| m[(r, c)])
}
