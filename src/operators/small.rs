//! Small dense linear algebra on per-particle matrices (nalgebra, dynamically sized so that the
//! same code serves 2D and 3D systems of any size).

use nalgebra::DMatrix;

/// Condition number σ_max / σ_min of a square matrix (∞ when singular or not finite).
pub(crate) fn condition_number(m: &DMatrix<f64>) -> f64 {
    if m.iter().any(|v| !v.is_finite()) {
        return f64::INFINITY;
    }
    let s = m.singular_values();
    let max = s.max();
    let min = s.min();
    if min > 0.0 { max / min } else { f64::INFINITY }
}

/// Smallest singular value of a square matrix (0 when not finite).
pub(crate) fn min_singular_value(m: &DMatrix<f64>) -> f64 {
    if m.iter().any(|v| !v.is_finite()) {
        return 0.0;
    }
    m.singular_values().min()
}

/// Condition number λ_max / λ_min of a symmetric positive semi-definite matrix
/// (∞ when not positive definite or not finite).
pub(crate) fn spd_condition_number(m: &DMatrix<f64>) -> f64 {
    if m.iter().any(|v| !v.is_finite()) {
        return f64::INFINITY;
    }
    let e = m.clone().symmetric_eigenvalues();
    let max = e.max();
    let min = e.min();
    if min > 0.0 { max / min } else { f64::INFINITY }
}
