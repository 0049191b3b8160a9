//! Monomial bases of Taylor expansions about a particle, for the second-order and cubic
//! operators. Ordering (2D / 3D): squares x², y²(, z²), then products xy (2D) or xy, yz, zx (3D);
//! third degree: every x_a x_b x_c with a ≤ b ≤ c.

use nalgebra::SVector;

/// Number of independent second derivatives: 3 in 2D, 6 in 3D.
pub(crate) const fn hessian_len(d: usize) -> usize {
    d * (d + 1) / 2
}

/// Number of independent third derivatives: 4 in 2D, 10 in 3D.
pub(crate) const fn third_len(d: usize) -> usize {
    d * (d + 1) * (d + 2) / 6
}

/// Number of Taylor unknowns of degree 1 to 3: 9 in 2D, 19 in 3D.
pub(crate) const fn cubic_len(d: usize) -> usize {
    d + hessian_len(d) + third_len(d)
}

/// Largest number of Taylor unknowns up to third order (3D: 3 + 6 + 10).
pub(crate) const MAX_CUBIC: usize = 19;

/// The quadratic monomials q(x) = [x², y², xy] (2D) or [x², y², z², xy, yz, zx] (3D),
/// so that xᵀ H x = q · [H_xx, H_yy, 2H_xy] (2D) and likewise in 3D.
#[inline]
pub(crate) fn quadratic<const D: usize>(x: &SVector<f64, D>) -> [f64; 6] {
    let mut q = [0.0; 6];
    for k in 0..D {
        q[k] = x[k] * x[k];
    }
    if D == 2 {
        q[2] = x[0] * x[1];
    } else if D == 3 {
        q[3] = x[0] * x[1];
        q[4] = x[1] * x[2];
        q[5] = x[2] * x[0];
    }
    q
}

/// Every monomial of degree 1 to 3 in x: [x_k], then [`quadratic`], then x_a x_b x_c
/// (a ≤ b ≤ c). Returns the array and the number of entries used (9 in 2D, 19 in 3D).
#[inline]
pub(crate) fn cubic_basis<const D: usize>(x: &SVector<f64, D>) -> ([f64; MAX_CUBIC], usize) {
    let mut a = [0.0; MAX_CUBIC];
    let mut n = 0;
    for k in 0..D {
        a[n] = x[k];
        n += 1;
    }
    let q = quadratic(x);
    for &v in q.iter().take(hessian_len(D)) {
        a[n] = v;
        n += 1;
    }
    for i in 0..D {
        for j in i..D {
            for k in j..D {
                a[n] = x[i] * x[j] * x[k];
                n += 1;
            }
        }
    }
    (a, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_sizes_are_the_number_of_taylor_terms() {
        assert_eq!(hessian_len(2), 3);
        assert_eq!(hessian_len(3), 6);
        assert_eq!(third_len(2), 4);
        assert_eq!(third_len(3), 10);
        let (_, n2) = cubic_basis(&SVector::<f64, 2>::new(1.0, 2.0));
        let (a3, n3) = cubic_basis(&SVector::<f64, 3>::new(1.0, 2.0, 3.0));
        assert_eq!(n2, cubic_len(2));
        assert_eq!(n3, MAX_CUBIC);
        assert_eq!(a3[n3 - 1], 27.0);
    }

    #[test]
    fn quadratic_form_matches_hessian_contraction() {
        let x = SVector::<f64, 3>::new(0.3, -0.7, 1.1);
        let (hxx, hyy, hzz, hxy, hyz, hzx) = (1.0, 2.0, 3.0, 0.5, -0.25, 0.75);
        let xhx = hxx * x[0] * x[0]
            + hyy * x[1] * x[1]
            + hzz * x[2] * x[2]
            + 2.0 * (hxy * x[0] * x[1] + hyz * x[1] * x[2] + hzx * x[2] * x[0]);
        let q = quadratic(&x);
        let qd = q[0] * hxx
            + q[1] * hyy
            + q[2] * hzz
            + q[3] * 2.0 * hxy
            + q[4] * 2.0 * hyz
            + q[5] * 2.0 * hzx;
        assert!((xhx - qd).abs() < 1e-14);
    }
}
