//! A Laplacian exact for cubic fields: a kernel-weighted least-squares Taylor fit of the
//! gradient, the Hessian and the third derivatives around each particle (beyond the published
//! SPH(2) model; NOTES §2.4 "Cubic-exact least-squares Laplacian"; the moving-least-squares
//! idea of Lancaster & Šalkauskas 1981 and the LSMPS of Tamai & Koshizuka 2014, one order up).
//!
//! With s_j = (x_j − x_i)/R (R the support radius) and a_j the 9 (2D) or 19 (3D) monomials of
//! degree 1–3 in s_j, the coefficients minimise Σ_j W_ij (φ_ji − a_j·c)², so c = N⁻¹ Σ_j W_ij a_j
//! φ_ji with N = Σ_j W_ij a_j a_jᵀ, and ∇²φ_i = (2/R²) Σ_k c_kk. As a stencil,
//! c_ij = W_ij (z·a_j) with N z = (2/R²) e. Because cubic terms are fitted rather than left in
//! the remainder, the Laplacian's error is O(h²) on disordered clouds too.

use super::StencilInput;
use super::laplacian::LaplacianStencil;
use super::small::spd_inverse_with_condition;
use super::taylor::{MAX_CUBIC, cubic_basis, cubic_len};
use nalgebra::{DMatrix, DVector};

/// The cubic-exact least-squares Laplacian (module docs). A particle whose normal matrix has a
/// condition number above `max_condition`, or too few neighbours, takes its row from
/// `fallback` (normally the 2nd-order Laplacian): a cubic fit is singular wherever the
/// neighbours lie on three parallel lines, as at the edge of a lattice with h = 1.5Δx.
pub fn laplacian_cubic<const D: usize>(
    input: &StencilInput<D>,
    max_condition: f64,
    fallback: &LaplacianStencil,
) -> LaplacianStencil {
    let graph = input.graph;
    let radius = input.kernel.support_radius();
    let inv_r = 1.0 / radius;
    let mut weights = vec![0.0; graph.num_pairs()];
    let fallback = graph.par_fill_rows(&mut weights, |i, row| {
        if !input.is_active(i) {
            return false;
        }
        let disp = graph.displacements_of(i);
        let n = cubic_len(D);
        let mut normal = [0.0; MAX_CUBIC * MAX_CUBIC];
        for d in disp {
            let w = input.kernel.w(d.norm());
            let (a, _) = cubic_basis(&(d * inv_r));
            for r in 0..n {
                let wa = w * a[r];
                for c in r..n {
                    normal[r * n + c] += wa * a[c];
                }
            }
        }
        let nm = DMatrix::from_fn(n, n, |r, c| {
            if r <= c {
                normal[r * n + c]
            } else {
                normal[c * n + r]
            }
        });
        // Selector of the squares s_k², which sit right after the D linear terms.
        let rhs = DVector::from_fn(n, |a, _| {
            if (D..2 * D).contains(&a) {
                2.0 * inv_r * inv_r
            } else {
                0.0
            }
        });
        let z = match spd_inverse_with_condition(&nm) {
            Some((inv, cond)) if disp.len() >= n && cond <= max_condition => Some(inv * rhs),
            _ => None,
        };
        match z {
            Some(z) => {
                for (w, d) in row.iter_mut().zip(disp) {
                    let (a, _) = cubic_basis(&(d * inv_r));
                    let za: f64 = (0..n).map(|k| z[k] * a[k]).sum();
                    *w = input.kernel.w(d.norm()) * za;
                }
                false
            }
            None => {
                row.copy_from_slice(&fallback.weights[graph.pair_range(i)]);
                true
            }
        }
    });
    LaplacianStencil { weights, fallback }
}
