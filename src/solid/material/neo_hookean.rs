//! Compressible Neo-Hookean hyperelasticity (Bonet & Wood 2008, Eqs. 6.27–6.28).

use super::{Elastic, MaterialState};
use nalgebra::Matrix3;

/// Kirchhoff stress τ = μ(b − I) + λ ln J I with b = F Fᵀ, J = det F, from the strain energy
/// Ψ = μ/2 (tr C − 3) − μ ln J + λ/2 (ln J)² (Bonet & Wood 2008, Eq. 6.28). Linearises to
/// Hooke's law with Lamé constants λ, μ. Also records the largest principal Cauchy stress.
pub(super) fn kirchhoff(e: &Elastic, f: &Matrix3<f64>, state: &mut MaterialState) -> Matrix3<f64> {
    let j = f.determinant();
    let b = f * f.transpose();
    let tau = (b - Matrix3::identity()) * e.shear() + Matrix3::identity() * (e.lame() * j.ln());
    state.trial_max_principal = tau.symmetric_eigenvalues().max() / j;
    tau
}
