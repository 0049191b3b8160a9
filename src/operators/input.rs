//! What every stencil builder reads: the graph, the kernel, the particle volumes, and the
//! conditioning limits that decide when a particle falls back to a simpler operator.

use crate::kernel::Kernel;
use crate::neighbours::NeighbourGraph;
use crate::{Error, Result};

/// The inputs shared by all stencil builders.
#[derive(Debug, Clone, Copy)]
pub struct StencilInput<'a, const D: usize> {
    /// Neighbour graph; its radius must be at least the kernel's support radius.
    pub graph: &'a NeighbourGraph<D>,
    /// Smoothing kernel.
    pub kernel: &'a Kernel,
    /// Particle volumes V_j, one per particle.
    pub volume: &'a [f64],
    /// Which particles need their own rows; `None` for all. Rows of inactive particles are left
    /// zero (their particles still serve as neighbours of active ones), e.g. the wall particles
    /// of a fluid step, whose rows no equation uses.
    pub active: Option<&'a [bool]>,
}

impl<'a, const D: usize> StencilInput<'a, D> {
    /// Checks that the pieces fit together and returns the input.
    pub fn new(
        graph: &'a NeighbourGraph<D>,
        kernel: &'a Kernel,
        volume: &'a [f64],
    ) -> Result<Self> {
        if volume.len() != graph.len() {
            return Err(Error::invalid(
                format!(
                    "{} particle volumes for {} particles",
                    volume.len(),
                    graph.len()
                ),
                "one volume per particle",
            ));
        }
        if graph.radius() < kernel.support_radius() * (1.0 - 1e-12) {
            return Err(Error::invalid(
                format!(
                    "neighbour radius {} below the kernel support {}",
                    graph.radius(),
                    kernel.support_radius()
                ),
                "a neighbour graph built with radius ≥ the kernel's support radius",
            ));
        }
        if let Some(i) = volume.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::invalid(
                format!("volume of particle {i} = {}", volume[i]),
                "a positive finite volume",
            ));
        }
        Ok(StencilInput {
            graph,
            kernel,
            volume,
            active: None,
        })
    }

    /// Restricts the rows built to the particles with `active[i]` (one flag per particle).
    pub fn with_active(mut self, active: &'a [bool]) -> Result<Self> {
        if active.len() != self.graph.len() {
            return Err(Error::invalid(
                format!(
                    "{} row flags for {} particles",
                    active.len(),
                    self.graph.len()
                ),
                "one flag per particle",
            ));
        }
        self.active = Some(active);
        Ok(self)
    }

    /// Whether particle i's row is built.
    #[inline]
    pub fn is_active(&self, i: usize) -> bool {
        self.active.is_none_or(|a| a[i])
    }
}

/// Limits past which a particle's correction matrix counts as ill-conditioned and the
/// particle falls back to the simpler operator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditioning {
    /// Smallest singular value allowed for the moment matrix L_i⁻¹ = Σ_j V_j ∇W_ij ⊗ x_ji
    /// (1 for a full support; about 0.5 at a flat edge, 0.1 in a right-angled corner).
    /// Default 0.3, after Asai-lab practice (NOTES §2.5).
    pub min_moment_singular_value: f64,
    /// Largest 1-norm condition number allowed for the second-order system, made dimensionless with
    /// h (≈ 10 for a full support, 10²–10⁴ at a cloud's edge or corner). Default 10⁵: on
    /// Franke's function at a truncated support (Δx = 1/320, 20 % disorder) a limit of 10³
    /// sends 33 edge particles to the standard Laplacian, whose error there is ~400, and
    /// raises the edge RMSE from 0.27 to 3.6 (NOTES §2.5 suggests 10³ for the 3×3 matrix).
    pub max_second_order_condition: f64,
    /// Largest 1-norm condition number allowed for the cubic least-squares normal matrix, with
    /// offsets scaled by the support radius. Default 10⁸.
    pub max_cubic_condition: f64,
}

impl Conditioning {
    /// Rejects limits that are not numbers in their range.
    pub fn validate(&self) -> Result<()> {
        if !(self.min_moment_singular_value.is_finite() && self.min_moment_singular_value >= 0.0) {
            return Err(Error::invalid(
                format!("moment-matrix limit {}", self.min_moment_singular_value),
                "a finite smallest singular value ≥ 0",
            ));
        }
        for (name, v) in [
            ("2nd-order", self.max_second_order_condition),
            ("cubic", self.max_cubic_condition),
        ] {
            if v.is_nan() || v < 1.0 {
                return Err(Error::invalid(
                    format!("{name} condition-number limit {v}"),
                    "a condition number ≥ 1 (∞ allowed)",
                ));
            }
        }
        Ok(())
    }
}

impl Default for Conditioning {
    fn default() -> Self {
        Conditioning {
            min_moment_singular_value: 0.3,
            max_second_order_condition: 1e5,
            max_cubic_condition: 1e8,
        }
    }
}
