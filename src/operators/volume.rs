//! Particle volumes from the kernel-weighted number density.

use crate::kernel::Kernel;
use crate::neighbours::NeighbourGraph;
use rayon::prelude::*;

/// V_i = 1 / Σ_j W(|x_ij|, h), the sum including j = i (the Shepard number-density volume,
/// e.g. Español & Revenga 2003). On a lattice of spacing Δx with full support it is ≈ Δx^D.
pub fn number_density_volumes<const D: usize>(
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
) -> Vec<f64> {
    (0..graph.len())
        .into_par_iter()
        .map(|i| {
            let sum: f64 = kernel.w(0.0)
                + graph
                    .displacements_of(i)
                    .iter()
                    .map(|d| kernel.w(d.norm()))
                    .sum::<f64>();
            1.0 / sum
        })
        .collect()
}
