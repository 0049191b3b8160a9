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

use super::laplacian::{LaplacianStencil, fill_standard_row, standard_weight};
use super::small::inverse_with_condition;
use super::taylor::{hessian_len, quadratic};
use super::{CorrectionMatrices, GradientStencil, StencilInput};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// The 2nd-order gradient and Laplacian of one build.
#[derive(Debug, Clone)]
pub struct SecondOrder<const D: usize> {
    /// 2nd-order gradient (exact for quadratics); falls back to the corrected gradient.
    pub gradient: GradientStencil<D>,
    /// 2nd-order Laplacian (exact for quadratics); falls back to the standard Laplacian.
    pub laplacian: LaplacianStencil,
    /// The corrected (1st-order) gradient V_j L_i ∇_iW_ij, computed on the way.
    pub corrected_gradient: GradientStencil<D>,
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

/// ‖A‖₁ of a fixed-size matrix: the largest absolute column sum.
fn norm1<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The pair vector u_ij = [G_ij; 2 ω_ij q_ij h] of the scaled coupled system (module docs,
/// q_ij = [`quadratic`] of d_ij,
/// ω_ij = (d_ij·G_ij)/r⁴): one rank-one term of K and the pair's right-hand side; its first D
/// entries are G_ij, the other D(D+1)/2 the Hessian equations' weights.
#[inline]
fn pair_rhs<const D: usize, const N: usize>(
    g: &SVector<f64, D>,
    d: &SVector<f64, D>,
    q: &[f64; 6],
    h: f64,
) -> SVector<f64, N> {
    let r2 = d.norm_squared();
    let two_omega_h = 2.0 * d.dot(g) / (r2 * r2) * h;
    SVector::<f64, N>::from_fn(|a, _| if a < D { g[a] } else { two_omega_h * q[a - D] })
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
    match D {
        2 => second_order_sized::<D, 5>(input, correction, max_condition),
        3 => second_order_sized::<D, 9>(input, correction, max_condition),
        _ => unreachable!("kernels exist for D = 2 and 3 only"),
    }
}

/// [`second_order`] with the coupled system's size N = D + D(D+1)/2 as a constant, so that the
/// per-particle matrix lives on the stack. The corrected kernel gradient G_ij is evaluated once
/// per pair (it is the corrected-gradient stencil, returned too) and reused by both passes.
fn second_order_sized<const D: usize, const N: usize>(
    input: &StencilInput<D>,
    correction: &CorrectionMatrices<D>,
    max_condition: f64,
) -> SecondOrder<D> {
    let graph = input.graph;
    let nh = hessian_len(D);
    assert_eq!(N, D + nh, "coupled system size");
    let h = input.kernel.h();
    let half_inv_h = 0.5 / h;
    // (Laplacian weight, 2nd-order gradient weight, corrected gradient weight G_ij) per pair.
    type Weights<const D: usize> = (f64, SVector<f64, D>, SVector<f64, D>);
    let mut all: Vec<Weights<D>> =
        vec![(0.0, SVector::zeros(), SVector::zeros()); graph.num_pairs()];
    let fallback = graph.par_fill_rows(&mut all, |i, row| {
        if !input.is_active(i) {
            return false;
        }
        let l = correction.matrix[i];
        let nbrs = graph.neighbours_of(i);
        let disp = graph.displacements_of(i);
        // Pass 1: G_ij, and the scaled coupled matrix K (module docs; Hessian unknowns and
        // equations scaled by h) as a sum of rank-one terms K = Σ_j u_ij v_ijᵀ with
        // u_ij = [G_ij; 2 ω_ij q_ij h] (also the pair's right-hand side below) and
        // v_ij = [d_ij; q_ij/(2h)]: the blocks A = Σ G dᵀ, B = ½ Σ G qᵀ/h, C = 2 Σ ω q dᵀ h and
        // M = Σ ω q qᵀ of the module docs, entry for entry.
        let mut k = SMatrix::<f64, N, N>::zeros();
        for ((w, &j), d) in row.iter_mut().zip(nbrs).zip(disp) {
            let r = d.norm();
            let g = l * input.kernel.gradient(&(-d), r) * input.volume[j as usize];
            w.2 = g;
            let q = quadratic(d);
            let u = pair_rhs::<D, N>(&g, d, &q, h);
            let v =
                SVector::<f64, N>::from_fn(|a, _| if a < D { d[a] } else { q[a - D] * half_inv_h });
            k.ger(1.0, &u, &v, 1.0);
        }
        let inverse = if k.iter().all(|v| v.is_finite()) {
            k.try_inverse().filter(|inv| {
                let cond = norm1(&k) * norm1(inv);
                cond.is_finite() && cond <= max_condition
            })
        } else {
            None
        };
        match inverse {
            Some(inv) => {
                // Rows of K⁻¹ selected by the Laplacian (scaled Hessian unknowns, ÷ h) and the
                // gradient: the weight of pair j is that row · u_ij = [G_ij; 2 ω_ij q_ij h].
                // Row 0: the Laplacian; rows 1..=D: the gradient (row 3 stays zero in 2D).
                let mut select = SMatrix::<f64, 4, N>::zeros();
                for c in 0..N {
                    for a in 0..D {
                        select[(0, c)] += inv[(D + a, c)] / h;
                        select[(1 + a, c)] = inv[(a, c)];
                    }
                }
                for (w, d) in row.iter_mut().zip(disp) {
                    let y = select * pair_rhs::<D, N>(&w.2, d, &quadratic(d), h);
                    w.0 = y[0];
                    w.1 = SVector::from_fn(|a, _| y[1 + a]);
                }
                false
            }
            None => {
                for (w, (&j, d)) in row.iter_mut().zip(nbrs.iter().zip(disp)) {
                    w.0 = standard_weight(input.kernel, input.volume[j as usize], d.norm());
                    w.1 = w.2;
                }
                true
            }
        }
    });
    let mut lap = Vec::with_capacity(all.len());
    let mut grad = Vec::with_capacity(all.len());
    let mut corrected = Vec::with_capacity(all.len());
    for (l, g, c) in all {
        lap.push(l);
        grad.push(g);
        corrected.push(c);
    }
    SecondOrder {
        gradient: GradientStencil {
            weights: grad,
            fallback: fallback.clone(),
        },
        laplacian: LaplacianStencil {
            weights: lap,
            fallback,
        },
        corrected_gradient: GradientStencil {
            weights: corrected,
            fallback: correction.fallback.clone(),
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
