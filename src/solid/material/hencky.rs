//! The finite-strain elastoplastic predictor–corrector in principal logarithmic strains shared by
//! the plastic models (Simo 1992, Box 1; de Souza Neto, Perić & Owen 2008, Box 14.3).

use super::{Elastic, MaterialState};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Elastic trial → return mapping in principal space → update of the plastic history.
///
/// 1. bᵉ_tr = F C_p⁻¹ Fᵀ = Σ_A λ_A² n_A ⊗ n_A; trial Hencky strains εᵉ_A = ln λ_A.
/// 2. Trial principal Kirchhoff stresses τ_A = λ tr εᵉ + 2G εᵉ_A (isotropic Hooke's law in
///    logarithmic strain, NOTES §5.3 step 2).
/// 3. `ret(τ, J, state)` maps τ back onto the admissible set (it may flag the state); the
///    elastic strains follow from Hooke's law, εᵉ_A = s_A/(2G) + tr τ/(9K).
/// 4. bᵉ = Σ_A exp(2εᵉ_A) n_A ⊗ n_A, C_p⁻¹ = F⁻¹ bᵉ F⁻ᵀ, ε̄ᵖ += sqrt(2/3)|Δεᵖ|, τ = Σ_A τ_A n_A ⊗ n_A.
pub(super) fn update(
    e: &Elastic,
    f: &Matrix3<f64>,
    state: &mut MaterialState,
    ret: impl Fn(&mut Vector3<f64>, f64, &mut MaterialState),
) -> Matrix3<f64> {
    let j = f.determinant();
    let be_trial = f * state.plastic_inverse * f.transpose();
    let be_trial = (be_trial + be_trial.transpose()) * 0.5;
    let eig = SymmetricEigen::new(be_trial);
    let strain_trial = eig
        .eigenvalues
        .map(|l2| 0.5 * l2.max(f64::MIN_POSITIVE).ln());
    let (lame, g, k) = (e.lame(), e.shear(), e.bulk());
    let trace = strain_trial.sum();
    let mut tau = strain_trial.map(|eps| lame * trace + 2.0 * g * eps);
    state.trial_max_principal = tau.max() / j;
    let before = tau;
    ret(&mut tau, j, state);
    if tau != before {
        let mean = tau.sum() / 3.0;
        let strain = tau.map(|t| (t - mean) / (2.0 * g) + mean / (3.0 * k));
        let dp = strain_trial - strain;
        state.plastic_strain += (2.0 / 3.0f64).sqrt() * dp.norm();
        let n = &eig.eigenvectors;
        let be = n * Matrix3::from_diagonal(&strain.map(|s| (2.0 * s).exp())) * n.transpose();
        let f_inv = f.try_inverse().unwrap_or_else(Matrix3::identity);
        let cp = f_inv * be * f_inv.transpose();
        state.plastic_inverse = (cp + cp.transpose()) * 0.5;
    }
    let n = &eig.eigenvectors;
    n * Matrix3::from_diagonal(&tau) * n.transpose()
}
