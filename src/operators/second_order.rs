//! The 2nd-order "SPH(2)" operators: the full-inverse (FI) Hessian with mixed derivatives
//! (Asai, Fujioka, Saeki, Morikawa & Tsuji, CMAME 2023; NOTES §2.4) and the 2nd-order gradient
//! fed back from it.
//!
//! With d = x_j − x_i, r = |d|, φ_ji = φ_j − φ_i, the corrected gradient weight
//! G_ij = V_j L_i ∇_iW_ij and the quadratic monomials q_ij (x², y², xy in 2D; six in 3D), the
//! Taylor series φ_ji = d·∇φ_i + ½ q_ij·D_i + O(r³) with D_i = [φ_xx, φ_yy, 2φ_xy] gives two
//! equations per particle:
//!
//! * the FI Hessian (NOTES §2.4), weighted by ω_ij = (d·G_ij)/r⁴ = −V_j (x_ij·L_i∇_iW_ij)/r⁴:
//!   M_i D_i = 2 Σ_j ω_ij q_ij (φ_ji − d·∇φ_i),  M_i = Σ_j ω_ij q_ij q_ijᵀ  (3×3, 6×6 in 3D);
//! * the 2nd-order gradient (NOTES §2.4, "FI applied to the first derivative"):
//!   ∇φ_i = Σ_j G_ij (φ_ji − ½ q_ij·D_i).
//!
//! The published model solves the first with the 1st-order (corrected) gradient in place of
//! ∇φ_i ([`full_inverse_decoupled`]); then it is exact for quadratics only on symmetric
//! neighbourhoods, and on a disordered cloud it keeps an O(1)·ε² error floor relative to |H|
//! (NOTES §2.4, "Important implementation finding"). [`second_order`] solves both equations
//! together — the fixed point of feeding the 2nd-order gradient back into FI — by eliminating
//! the gradient: with B = ½ Σ G qᵀ, C = 2 Σ ω q dᵀ and a = Σ G φ_ji,
//!
//!   (M_i − C B) D_i = 2 Σ_j ω_ij q_ij φ_ji − C a,      ∇φ_i = a − B D_i,
//!
//! still one small solve per particle, and exact for every quadratic on any cloud where the
//! matrix is regular. Both results are linear in φ_ji, so they are stencils.

use super::laplacian::{LaplacianStencil, fill_standard_row};
use super::small::condition_number;
use super::taylor::{hessian_len, quadratic};
use super::{CorrectionMatrices, GradientStencil, StencilInput};
use nalgebra::{DMatrix, DVector, SVector};

/// The 2nd-order gradient and Laplacian of one build.
#[derive(Debug, Clone)]
pub struct SecondOrder<const D: usize> {
    /// 2nd-order gradient (exact for quadratics); falls back to the corrected gradient.
    pub gradient: GradientStencil<D>,
    /// 2nd-order Laplacian (exact for quadratics); falls back to the standard Laplacian.
    pub laplacian: LaplacianStencil,
}

/// Per-pair quantities of the second-order system: G_ij, ω_ij, q_ij and d_ij.
struct Pair<const D: usize> {
    g: SVector<f64, D>,
    omega: f64,
    q: [f64; 6],
    d: SVector<f64, D>,
}

fn pairs<'a, const D: usize>(
    input: &'a StencilInput<D>,
    correction: &'a CorrectionMatrices<D>,
    i: usize,
) -> impl Iterator<Item = Pair<D>> + 'a {
    let graph = input.graph;
    let l = correction.matrix[i];
    graph
        .neighbours_of(i)
        .iter()
        .zip(graph.displacements_of(i))
        .map(move |(&j, d)| {
            let r = d.norm();
            let g = l * input.kernel.gradient(&(-d), r) * input.volume[j as usize];
            let r2 = r * r;
            Pair {
                omega: d.dot(&g) / (r2 * r2),
                q: quadratic(d),
                g,
                d: *d,
            }
        })
}

/// The matrices M, C (nH × D) and B (D × nH) of particle i.
fn assemble<const D: usize>(
    input: &StencilInput<D>,
    correction: &CorrectionMatrices<D>,
    i: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let nh = hessian_len(D);
    let mut m = DMatrix::<f64>::zeros(nh, nh);
    let mut c = DMatrix::<f64>::zeros(nh, D);
    let mut b = DMatrix::<f64>::zeros(D, nh);
    for p in pairs(input, correction, i) {
        for a in 0..nh {
            let wq = p.omega * p.q[a];
            for e in 0..nh {
                m[(a, e)] += wq * p.q[e];
            }
            for k in 0..D {
                c[(a, k)] += 2.0 * wq * p.d[k];
                b[(k, a)] += 0.5 * p.g[k] * p.q[a];
            }
        }
    }
    (m, c, b)
}

/// The Laplacian selector e = [1, …, 1, 0, …] (the squares of the quadratic basis).
fn laplacian_selector(d: usize) -> DVector<f64> {
    DVector::from_fn(hessian_len(d), |a, _| if a < d { 1.0 } else { 0.0 })
}

/// The self-consistent 2nd-order gradient and full-inverse Laplacian (module docs): exact for
/// quadratic fields on any cloud. A particle whose matrix M_i − C B has a condition number
/// above `max_condition` falls back to the corrected gradient and the standard Laplacian.
pub fn second_order<const D: usize>(
    input: &StencilInput<D>,
    correction: &CorrectionMatrices<D>,
    max_condition: f64,
) -> SecondOrder<D> {
    let graph = input.graph;
    let e = laplacian_selector(D);
    let mut lap = vec![0.0; graph.num_pairs()];
    let mut grad = vec![SVector::<f64, D>::zeros(); graph.num_pairs()];
    // Two passes over the same rows keep each pass writing one array; the solve is repeated,
    // which is cheap next to the pair loops.
    let solve = |i: usize| {
        let (m, c, b) = assemble(input, correction, i);
        let s = &m - &c * &b;
        if !(condition_number(&s) <= max_condition) {
            return None;
        }
        let lu = s.transpose().lu();
        let sv = lu.solve(&e)?; // Sᵀ s = e
        let x = lu.solve(&b.transpose())?; // Sᵀ X = Bᵀ, X = (B S⁻¹)ᵀ
        let cts = c.transpose() * &sv; // Cᵀ s (D)
        let xtc = x.transpose() * &c; // (B S⁻¹) C (D × D)
        Some((sv, x, cts, xtc))
    };
    let fallback = graph.par_fill_rows(&mut lap, |i, row| match solve(i) {
        Some((sv, _, cts, _)) => {
            for (w, p) in row.iter_mut().zip(pairs(input, correction, i)) {
                let sq: f64 = (0..sv.len()).map(|a| sv[a] * p.q[a]).sum();
                let cg: f64 = (0..D).map(|k| cts[k] * p.g[k]).sum();
                *w = 2.0 * p.omega * sq - cg;
            }
            false
        }
        None => {
            fill_standard_row(input, i, row);
            true
        }
    });
    graph.par_fill_rows(&mut grad, |i, row| match solve(i) {
        Some((_, x, _, xtc)) => {
            let nh = x.nrows();
            for (w, p) in row.iter_mut().zip(pairs(input, correction, i)) {
                let mut out = p.g;
                for k in 0..D {
                    let mut t = 0.0;
                    for a in 0..nh {
                        t += x[(a, k)] * 2.0 * p.omega * p.q[a];
                    }
                    let mut u = 0.0;
                    for l in 0..D {
                        u += xtc[(k, l)] * p.g[l];
                    }
                    out[k] += u - t;
                }
                *w = out;
            }
        }
        None => {
            for (w, p) in row.iter_mut().zip(pairs(input, correction, i)) {
                *w = p.g;
            }
        }
    });
    let gradient_fallback = fallback
        .iter()
        .zip(&correction.fallback)
        .map(|(&a, &b)| a || b)
        .collect();
    SecondOrder {
        gradient: GradientStencil {
            weights: grad,
            fallback: gradient_fallback,
        },
        laplacian: LaplacianStencil {
            weights: lap,
            fallback,
        },
    }
}

/// The published full-inverse Laplacian (Asai et al. 2023; NOTES §2.4 and the PPE row form of
/// §2.6): the FI Hessian solved with the 1st-order corrected gradient, ŵ_ij = 2ω_ij (c_i·q_ij)
/// − V_j b_i·(L_i∇_iW_ij), c_i = M_i⁻¹e, b_i = Σ_j 2ω_ij (c_i·q_ij) d_ij. 2nd-order on
/// lattices; on disordered clouds only exact for quadratics up to an O(ε²) floor. Falls back to
/// the standard Laplacian where cond(M_i) exceeds `max_condition`.
pub fn full_inverse_decoupled<const D: usize>(
    input: &StencilInput<D>,
    correction: &CorrectionMatrices<D>,
    max_condition: f64,
) -> LaplacianStencil {
    let graph = input.graph;
    let e = laplacian_selector(D);
    let mut weights = vec![0.0; graph.num_pairs()];
    let fallback = graph.par_fill_rows(&mut weights, |i, row| {
        let (m, c, _) = assemble(input, correction, i);
        let cv = if condition_number(&m) <= max_condition {
            m.lu().solve(&e)
        } else {
            None
        };
        match cv {
            Some(cv) => {
                let b = c.transpose() * &cv;
                for (w, p) in row.iter_mut().zip(pairs(input, correction, i)) {
                    let cq: f64 = (0..cv.len()).map(|a| cv[a] * p.q[a]).sum();
                    let bg: f64 = (0..D).map(|k| b[k] * p.g[k]).sum();
                    *w = 2.0 * p.omega * cq - bg;
                }
                false
            }
            None => {
                fill_standard_row(input, i, row);
                true
            }
        }
    });
    LaplacianStencil { weights, fallback }
}
