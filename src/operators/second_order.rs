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
//! together — the fixed point of feeding the 2nd-order gradient back into FI — as one coupled
//! system of D + D(D+1)/2 unknowns (5 in 2D, 9 in 3D; NOTES §2.4 "coupled solve"):
//!
//!   [ A  B ] [∇φ_i]   [ Σ_j G_ij φ_ji        ]      A = Σ_j G_ij d_ijᵀ (= I where L_i exists),
//!   [ C  M ] [ D_i] = [ 2 Σ_j ω_ij q_ij φ_ji ],     B = ½ Σ_j G_ij q_ijᵀ,  C = 2 Σ_j ω_ij q_ij d_ijᵀ,
//!
//! exact for every quadratic on any cloud where the matrix is regular — also where L_i does
//! not exist (a corner of the cloud), since A is kept. The result is linear in φ_ji, so it is a
//! stencil: with Kᵀ y = [0; e] the Laplacian weight is y·[G_ij; 2ω_ij q_ij].

use super::laplacian::{LaplacianStencil, fill_standard_row};
use super::small::inverse_with_condition;
use super::taylor::{hessian_len, quadratic};
use super::{CorrectionMatrices, GradientStencil, StencilInput};
use nalgebra::{DMatrix, DVector, SVector};
use rayon::prelude::*;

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

/// The coupled matrix of particle i, scaled to be dimensionless: the Hessian unknowns are
/// multiplied by h and the Hessian equations by h, so every block is O(1) and the condition
/// number measures the particle's neighbourhood, not the units.
fn coupled_matrix<const D: usize>(
    input: &StencilInput<D>,
    correction: &CorrectionMatrices<D>,
    i: usize,
) -> DMatrix<f64> {
    let nh = hessian_len(D);
    let h = input.kernel.h();
    let mut k = DMatrix::<f64>::zeros(D + nh, D + nh);
    for p in pairs(input, correction, i) {
        for r in 0..D {
            for c in 0..D {
                k[(r, c)] += p.g[r] * p.d[c];
            }
            for a in 0..nh {
                k[(r, D + a)] += 0.5 * p.g[r] * p.q[a] / h;
            }
        }
        for a in 0..nh {
            let wq = p.omega * p.q[a];
            for c in 0..D {
                k[(D + a, c)] += 2.0 * wq * p.d[c] * h;
            }
            for e in 0..nh {
                k[(D + a, D + e)] += wq * p.q[e];
            }
        }
    }
    k
}

/// The Laplacian selector e = [1, …, 1, 0, …] (the squares of the quadratic basis).
fn laplacian_selector(d: usize) -> DVector<f64> {
    DVector::from_fn(hessian_len(d), |a, _| if a < d { 1.0 } else { 0.0 })
}

/// The self-consistent 2nd-order gradient and full-inverse Laplacian (module docs): exact for
/// quadratic fields on any cloud. A particle whose (scaled) coupled matrix has a 1-norm
/// condition number above `max_condition` falls back to the corrected gradient and the standard
/// Laplacian.
pub fn second_order<const D: usize>(
    input: &StencilInput<D>,
    correction: &CorrectionMatrices<D>,
    max_condition: f64,
) -> SecondOrder<D> {
    let graph = input.graph;
    let nh = hessian_len(D);
    let h = input.kernel.h();
    // Right-hand sides of Kᵀ Y = E: column 0 selects the Laplacian, columns 1..=D the gradient,
    // in the scaled unknowns (Hessian unknowns are h·D, so the Laplacian is e·(h D)/h).
    let mut sel = DMatrix::<f64>::zeros(D + nh, 1 + D);
    for a in 0..D {
        sel[(D + a, 0)] = 1.0 / h;
        sel[(a, 1 + a)] = 1.0;
    }
    let mut both = vec![(0.0, SVector::<f64, D>::zeros()); graph.num_pairs()];
    let fallback = graph.par_fill_rows(&mut both, |i, row| {
        if !input.is_active(i) {
            return false;
        }
        let k = coupled_matrix(input, correction, i);
        let y = match inverse_with_condition(&k) {
            Some((inv, cond)) if cond <= max_condition => Some(inv.transpose() * &sel),
            _ => None,
        };
        match y {
            Some(y) => {
                for (w, p) in row.iter_mut().zip(pairs(input, correction, i)) {
                    // Scaled right-hand-side entries of this pair: [G; 2ω q h].
                    let weight = |col: usize| -> f64 {
                        let mut t = 0.0;
                        for r in 0..D {
                            t += y[(r, col)] * p.g[r];
                        }
                        for a in 0..nh {
                            t += y[(D + a, col)] * 2.0 * p.omega * p.q[a] * h;
                        }
                        t
                    };
                    *w = (weight(0), SVector::from_fn(|r, _| weight(1 + r)));
                }
                false
            }
            None => {
                let mut lap = vec![0.0; row.len()];
                fill_standard_row(input, i, &mut lap);
                for ((w, p), l) in row.iter_mut().zip(pairs(input, correction, i)).zip(lap) {
                    *w = (l, p.g);
                }
                true
            }
        }
    });
    let (lap, grad): (Vec<f64>, Vec<SVector<f64, D>>) = both.into_par_iter().unzip();
    SecondOrder {
        gradient: GradientStencil {
            weights: grad,
            fallback: fallback.clone(),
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
        if !input.is_active(i) {
            return false;
        }
        let (m, c, _) = assemble(input, correction, i);
        let cv = match inverse_with_condition(&m) {
            Some((inv, cond)) if cond <= max_condition => Some(inv * &e),
            _ => None,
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
