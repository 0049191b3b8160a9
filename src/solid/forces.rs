//! Pair forces of total-Lagrangian SPH: the momentum balance in the reference configuration with
//! the first Piola–Kirchhoff stress (NOTES §5.1), and the hourglass (zero-energy-mode) control of
//! Ganzenmüller (2015) (NOTES §5.2).

use super::Reference;
use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;

/// The force particle i receives from its reference neighbour j = pair `k` of row i:
///
/// t_ij = V⁰_i P_i g_ij − V⁰_j P_j g_ji
///        − ½ α_HG E V⁰_i V⁰_j W⁰_ij (δ_ij + δ_ji) / |X_ij|² · x_ij / |x_ij|
///
/// (see [`pair_forces`]); antisymmetric, t_ji = −t_ij.
#[allow(clippy::too_many_arguments)]
pub fn pair_term<const D: usize>(
    reference: &Reference<D>,
    position: &[SVector<f64, D>],
    p: &[SMatrix<f64, D, D>],
    f: &[SMatrix<f64, D, D>],
    alpha: f64,
    young: f64,
    i: usize,
    k: usize,
) -> SVector<f64, D> {
    let g = &reference.graph;
    let v = &reference.volume;
    let j = g.neighbours()[k] as usize;
    let gw = &reference.gradient_weight;
    let mut t = p[i] * (gw[k] * v[i]) - p[j] * (gw[reference.reverse[k]] * v[j]);
    if alpha > 0.0 {
        let big_x = g.displacements()[k];
        let x = position[j] - position[i];
        let r = x.norm();
        if r > 0.0 {
            let unit = x / r;
            let delta_ij = (f[i] * big_x - x).dot(&unit);
            let delta_ji = (f[j] * big_x - x).dot(&unit);
            let w = reference.kernel_value[k] * (v[i] * v[j]) / big_x.norm_squared();
            t -= unit * (w * (delta_ij + delta_ji) * (0.5 * alpha * young));
        }
    }
    t
}

/// Internal plus hourglass force on every particle, summed over its reference neighbours:
///
/// f_i = Σ_j (V⁰_i P_i g_ij − V⁰_j P_j g_ji)
///       − ½ α_HG E Σ_j V⁰_i V⁰_j W⁰_ij (δ_ij + δ_ji) / |X_ij|² · x_ij / |x_ij|
///
/// The first sum is minus the derivative of the discrete strain energy Σ_i V⁰_i Ψ(F_i) with
/// F_i = Σ_j (x_j − x_i) ⊗ g_ij ([`super::material_gradient`]); for the corrected gradient
/// g_ij = V⁰_j L⁰_i ∇₀W_ij it is V⁰_i Σ_j V⁰_j (P_i L⁰_i + P_j L⁰_j) ∇₀W_ij, the ρ₀ V⁰_i a_i of
/// NOTES §5.1. Each pair's term is antisymmetric in (i, j), so linear momentum is conserved to
/// round-off. The second is
/// Ganzenmüller's hourglass force (CMAME 286 (2015) 87–106, Eqs. 21–24): with
/// X_ij = X_j − X_i, x_ij = x_j − x_i, the error of the pair's predicted separation
/// δ_ij = (F_i X_ij − x_ij)·x_ij/|x_ij| (and δ_ji with F_j) is penalised along x_ij; it is
/// zero for a homogeneous deformation, central and antisymmetric (momentum and angular
/// momentum conserved).
///
/// `p[i]` = P_i; `f[i]` = F_i; `alpha` = α_HG; `young` = E.
pub fn pair_forces<const D: usize>(
    reference: &Reference<D>,
    position: &[SVector<f64, D>],
    p: &[SMatrix<f64, D, D>],
    f: &[SMatrix<f64, D, D>],
    alpha: f64,
    young: f64,
) -> Vec<SVector<f64, D>> {
    pair_forces_rows(reference, position, p, f, alpha, young, reference.len())
}

/// [`pair_forces`] on the first `rows` particles only (a body's real particles, without the
/// mirror particles of its symmetry platens, whose forces are never used).
pub fn pair_forces_rows<const D: usize>(
    reference: &Reference<D>,
    position: &[SVector<f64, D>],
    p: &[SMatrix<f64, D, D>],
    f: &[SMatrix<f64, D, D>],
    alpha: f64,
    young: f64,
    rows: usize,
) -> Vec<SVector<f64, D>> {
    let g = &reference.graph;
    (0..rows.min(g.len()))
        .into_par_iter()
        .map(|i| {
            g.pair_range(i).fold(SVector::<f64, D>::zeros(), |acc, k| {
                acc + pair_term(reference, position, p, f, alpha, young, i, k)
            })
        })
        .collect()
}
