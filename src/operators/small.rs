//! Small dense linear algebra on per-particle matrices (nalgebra, dynamically sized so that the
//! same code serves 2D and 3D systems of any size).

use nalgebra::DMatrix;

/// Smallest singular value of a square matrix (0 when not finite).
pub(crate) fn min_singular_value(m: &DMatrix<f64>) -> f64 {
    if m.iter().any(|v| !v.is_finite()) {
        return 0.0;
    }
    m.singular_values().min()
}

/// ‖A‖₁: the largest absolute column sum.
fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// A⁻¹ by LU with partial pivoting and the 1-norm condition number κ₁ = ‖A‖₁ ‖A⁻¹‖₁;
/// `None` when A is singular or not finite.
pub(crate) fn inverse_with_condition(m: &DMatrix<f64>) -> Option<(DMatrix<f64>, f64)> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let inv = m.clone().lu().try_inverse()?;
    let cond = norm1(m) * norm1(&inv);
    cond.is_finite().then_some((inv, cond))
}

/// A⁻¹ of a symmetric positive-definite matrix by Cholesky, with κ₁ = ‖A‖₁ ‖A⁻¹‖₁;
/// `None` when A is not positive definite or not finite.
pub(crate) fn spd_inverse_with_condition(m: &DMatrix<f64>) -> Option<(DMatrix<f64>, f64)> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let inv = m.clone().cholesky()?.inverse();
    let cond = norm1(m) * norm1(&inv);
    cond.is_finite().then_some((inv, cond))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condition_number_of_a_diagonal_matrix_is_the_ratio_of_its_entries() {
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![4.0, 2.0, 0.5]));
        let (inv, c) = inverse_with_condition(&m).unwrap();
        assert!((c - 8.0).abs() < 1e-12);
        assert!((inv[(2, 2)] - 2.0).abs() < 1e-12);
        let (_, c) = spd_inverse_with_condition(&m).unwrap();
        assert!((c - 8.0).abs() < 1e-12);
        assert!(inverse_with_condition(&DMatrix::zeros(2, 2)).is_none());
        assert!(spd_inverse_with_condition(&(-m)).is_none());
        assert!((min_singular_value(&DMatrix::identity(3, 3)) - 1.0).abs() < 1e-12);
    }
}
