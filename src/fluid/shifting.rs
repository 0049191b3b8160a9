//! Fickian particle shifting (Lind, Xu, Stansby & Rogers 2012; NOTES §3.2), which keeps the
//! particle distribution regular in a Lagrangian flow.

use crate::kernel::Kernel;
use crate::neighbours::NeighbourGraph;
use nalgebra::SVector;
use rayon::prelude::*;

/// Fickian particle shifting δr = −C h² ∇C_i, |δr| ≤ cap · h (Lind et al. 2012; lecture
/// defaults C = 0.2, cap 0.2, NOTES §3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifting {
    /// The coefficient C.
    pub coefficient: f64,
    /// Largest shift per step, in units of h.
    pub cap: f64,
}

impl Default for Shifting {
    fn default() -> Self {
        Shifting {
            coefficient: 0.2,
            cap: 0.2,
        }
    }
}

/// Fickian shift of the fluid particles, δr_i = −C h² ∇C_i with ∇C_i = Σ_j V_j ∇_iW_ij evaluated
/// at the moved positions (pairs of this step, displacements updated by the motion), each
/// shift capped at cap·h (Lind et al. 2012, Eq. 12; NOTES §3.2). With `tangential` = (band,
/// normals), the shift of a particle in the band is first projected on the tangent plane,
/// δr ← (I − n⊗n) δr (Lind et al. 2012 §3.3; Khayyer, Gotoh & Shimizu 2017; NOTES §3.3), so
/// that shifting does not move particles across the free surface.
pub(crate) fn fickian_shift<const D: usize>(
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
    volume: &[f64],
    is_fluid: &[bool],
    moved: &[SVector<f64, D>],
    s: Shifting,
    tangential: Option<(&[bool], &[SVector<f64, D>])>,
) -> Vec<SVector<f64, D>> {
    let h = kernel.h();
    let cap = s.cap * h;
    (0..graph.len())
        .into_par_iter()
        .map(|i| {
            if !is_fluid[i] {
                return SVector::zeros();
            }
            let mut grad_c = SVector::<f64, D>::zeros();
            for (&j, d) in graph.neighbours_of(i).iter().zip(graph.displacements_of(i)) {
                let dn = d + moved[j as usize] - moved[i];
                grad_c += kernel.gradient(&(-dn), dn.norm()) * volume[j as usize];
            }
            let mut dr = grad_c * (-s.coefficient * h * h);
            if let Some((band, normal)) = tangential {
                if band[i] {
                    let n = normal[i];
                    dr -= n * n.dot(&dr);
                }
            }
            let len = dr.norm();
            if len > cap {
                dr *= cap / len;
            }
            dr
        })
        .collect()
}
