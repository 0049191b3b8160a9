//! The reference configuration of a total-Lagrangian solid: reference positions X and volumes
//! V⁰, the neighbour graph fixed at t = 0, kernel values W⁰_ij and gradients ∇₀W_ij, and the
//! corrected-gradient matrices L⁰_i (Bonet & Kulasegaram 2000; NOTES §5.1).

use crate::kernel::Kernel;
use crate::neighbours::{NeighbourGraph, NeighbourSearch};
use crate::operators::{StencilInput, correction_matrices, gradient_corrected, second_order};
use crate::{Error, Result};
use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;

/// Smallest singular value accepted for a reference moment matrix Σ_j V⁰_j ∇₀W_ij ⊗ X_ij.
///
/// Unlike the fluid operators, a solid never falls back to L = I: with L = I the deformation
/// gradient of the undeformed body is not the identity at a free surface, which would load an
/// unstressed body. A particle whose moment matrix is this close to singular has (nearly) all its
/// neighbours on a line or plane and is rejected as bad input.
const MIN_MOMENT_SINGULAR_VALUE: f64 = 1e-6;

/// Largest scaled condition number of a particle's 2nd-order gradient system before it uses the
/// corrected gradient (the fluid operators' default, [`crate::operators::Conditioning`]).
const SECOND_ORDER_CONDITION: f64 = 1e3;

/// Which reference gradient the deformation gradient is built with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolidGradient {
    /// Kernel-gradient correction, g_ij = V⁰_j L⁰_i ∇₀W_ij (Bonet & Lok 1999): F exact for
    /// homogeneous deformations; at a free surface the one-sided support makes the strain of a
    /// bending (bilinear) field first-order accurate only.
    Corrected,
    /// The self-consistent 2nd-order gradient of [`crate::operators::second_order`] (exact for
    /// quadratic displacement fields on any cloud, also at a free surface), with the corrected
    /// gradient where its system is ill-conditioned.
    #[default]
    SecondOrder,
}

/// Reference (t = 0) data of a total-Lagrangian SPH body; never changes during a run.
#[derive(Debug, Clone)]
pub struct Reference<const D: usize> {
    /// Reference positions X_i.
    pub position: Vec<SVector<f64, D>>,
    /// Reference volumes V⁰_i (m² per metre of depth in 2D, m³ in 3D).
    pub volume: Vec<f64>,
    /// Neighbours within the kernel support in the reference configuration; pair k's
    /// displacement is X_ij = X_j − X_i.
    pub graph: NeighbourGraph<D>,
    /// W⁰_ij = W(|X_ij|), pair-indexed.
    pub kernel_value: Vec<f64>,
    /// ∇₀W_ij, the kernel gradient with respect to X_i, pair-indexed.
    pub kernel_gradient: Vec<SVector<f64, D>>,
    /// L⁰_i = [Σ_j V⁰_j ∇₀W_ij ⊗ X_ij]⁻¹, one per particle (NOTES §5.1).
    pub correction: Vec<SMatrix<f64, D, D>>,
    /// Gradient weights g_ij in the reference configuration, pair-indexed: ∇₀φ_i =
    /// Σ_j g_ij (φ_j − φ_i) ([`SolidGradient`]).
    pub gradient_weight: Vec<SVector<f64, D>>,
    /// For pair k = (i, j), the index of the pair (j, i) in row j.
    pub reverse: Vec<usize>,
    /// The kernel the reference data were built with.
    pub kernel: Kernel,
}

impl<const D: usize> Reference<D> {
    /// Builds the reference data of particles at `position` with volumes `volume`.
    ///
    /// Errors when the lengths differ, a volume or position is not finite and positive, or a
    /// particle's moment matrix is singular (too few neighbours, or all on a line or plane).
    pub fn new(
        position: Vec<SVector<f64, D>>,
        volume: Vec<f64>,
        kernel: Kernel,
        gradient: SolidGradient,
    ) -> Result<Self> {
        if position.len() != volume.len() {
            return Err(Error::invalid(
                format!(
                    "{} volumes for {} solid particles",
                    volume.len(),
                    position.len()
                ),
                "one volume per particle",
            ));
        }
        if position.is_empty() {
            return Err(Error::invalid(
                "a solid with no particles",
                "at least one particle",
            ));
        }
        let graph = NeighbourSearch::<D>::new(kernel.support_radius())?.build(&position)?;
        let input = StencilInput::new(&graph, &kernel, &volume)?;
        let corr = correction_matrices(&input, MIN_MOMENT_SINGULAR_VALUE);
        if let Some(i) = corr.fallback.iter().position(|&f| f) {
            return Err(Error::invalid(
                format!(
                    "solid particle {i} at {:?}: its {} neighbours give a singular moment matrix",
                    position[i].as_slice(),
                    graph.neighbours_of(i).len()
                ),
                "every solid particle with neighbours spanning all D directions (h/Δx ≥ 1.2)",
            ));
        }
        let (kernel_value, kernel_gradient): (Vec<f64>, Vec<SVector<f64, D>>) = graph
            .displacements()
            .par_iter()
            .map(|d| {
                let r = d.norm();
                (kernel.w(r), kernel.gradient(&(-d), r))
            })
            .unzip();
        let gradient_weight = match gradient {
            SolidGradient::Corrected => gradient_corrected(&input, &corr).weights,
            SolidGradient::SecondOrder => {
                second_order(&input, &corr, SECOND_ORDER_CONDITION)
                    .gradient
                    .weights
            }
        };
        let reverse = (0..graph.len())
            .into_par_iter()
            .flat_map_iter(|i| {
                let g = &graph;
                g.neighbours_of(i).iter().map(move |&j| {
                    let j = j as usize;
                    let pos = g
                        .neighbours_of(j)
                        .iter()
                        .position(|&m| m as usize == i)
                        .expect("a fixed-radius neighbour relation is symmetric");
                    g.pair_range(j).start + pos
                })
            })
            .collect();
        Ok(Reference {
            gradient_weight,
            reverse,
            position,
            volume,
            graph,
            kernel_value,
            kernel_gradient,
            correction: corr.matrix,
            kernel,
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether the body has no particles (never true for a built reference).
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}
