//! Selectable operator models and the set of stencils a time step builds once and reuses.

use super::{
    Conditioning, CorrectionMatrices, GradientStencil, LaplacianStencil, StencilInput,
    correction_matrices, full_inverse_decoupled, gradient_corrected, gradient_standard,
    laplacian_cubic, laplacian_standard, second_order,
};
use crate::Result;
use crate::error::parse_name;

/// Which gradient to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GradientModel {
    /// [`gradient_standard`]: exact for constants.
    Standard,
    /// [`gradient_corrected`]: exact for linear fields.
    Corrected,
    /// The 2nd-order gradient of [`second_order`]: exact for quadratics.
    SecondOrder,
}

/// Which Laplacian to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LaplacianModel {
    /// [`laplacian_standard`] (Morris / Shao–Lo).
    Standard,
    /// The full-inverse 2nd-order Laplacian of [`second_order`], exact for quadratics.
    SecondOrder,
    /// The published full inverse with the 1st-order gradient, [`full_inverse_decoupled`].
    FullInverseDecoupled,
    /// [`laplacian_cubic`], exact for cubics; falls back to the 2nd-order Laplacian.
    Cubic,
}

impl GradientModel {
    /// Every model, simplest first.
    pub const ALL: [GradientModel; 3] = [
        GradientModel::Standard,
        GradientModel::Corrected,
        GradientModel::SecondOrder,
    ];

    /// The name used in case files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            GradientModel::Standard => "standard",
            GradientModel::Corrected => "corrected",
            GradientModel::SecondOrder => "2nd",
        }
    }

    /// Parses a name written by [`GradientModel::name`].
    pub fn from_name(name: &str) -> Result<Self> {
        parse_name("gradient operator", name, &Self::ALL, Self::name)
    }
}

impl LaplacianModel {
    /// Every model, simplest first.
    pub const ALL: [LaplacianModel; 4] = [
        LaplacianModel::Standard,
        LaplacianModel::FullInverseDecoupled,
        LaplacianModel::SecondOrder,
        LaplacianModel::Cubic,
    ];

    /// The name used in case files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            LaplacianModel::Standard => "standard",
            LaplacianModel::SecondOrder => "2nd",
            LaplacianModel::FullInverseDecoupled => "2nd_decoupled",
            LaplacianModel::Cubic => "cubic",
        }
    }

    /// Parses a name written by [`LaplacianModel::name`].
    pub fn from_name(name: &str) -> Result<Self> {
        parse_name("Laplacian operator", name, &Self::ALL, Self::name)
    }
}

/// The correction matrices, one gradient and one Laplacian, built together from one neighbour
/// graph so that the shared pieces (L_i, the second-order solve) are computed once.
#[derive(Debug, Clone)]
pub struct Operators<const D: usize> {
    /// L_i of every particle.
    pub correction: CorrectionMatrices<D>,
    /// The gradient stencil.
    pub gradient: GradientStencil<D>,
    /// The Laplacian stencil.
    pub laplacian: LaplacianStencil,
}

impl<const D: usize> Operators<D> {
    /// Builds the stencils of the chosen models.
    pub fn build(
        input: &StencilInput<D>,
        gradient: GradientModel,
        laplacian: LaplacianModel,
        limits: &Conditioning,
    ) -> Self {
        let correction = correction_matrices(input, limits.min_moment_singular_value);
        let needs_second =
            gradient == GradientModel::SecondOrder || laplacian == LaplacianModel::SecondOrder;
        let mut second = needs_second
            .then(|| second_order(input, &correction, limits.max_second_order_condition));
        let gradient = match gradient {
            GradientModel::Standard => gradient_standard(input),
            GradientModel::Corrected => match second.as_mut() {
                Some(s) => std::mem::replace(
                    &mut s.corrected_gradient,
                    GradientStencil {
                        weights: Vec::new(),
                        fallback: Vec::new(),
                    },
                ),
                None => gradient_corrected(input, &correction),
            },
            GradientModel::SecondOrder => second.as_ref().expect("built above").gradient.clone(),
        };
        let laplacian = match laplacian {
            LaplacianModel::Standard => laplacian_standard(input),
            LaplacianModel::SecondOrder => second.take().expect("built above").laplacian,
            LaplacianModel::FullInverseDecoupled => {
                full_inverse_decoupled(input, &correction, limits.max_second_order_condition)
            }
            LaplacianModel::Cubic => laplacian_cubic(
                input,
                limits.max_cubic_condition,
                &second.take().expect("built above").laplacian,
            ),
        };
        Operators {
            correction,
            gradient,
            laplacian,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_names_round_trip_and_unknown_names_list_the_choices() {
        for m in GradientModel::ALL {
            assert_eq!(GradientModel::from_name(m.name()).unwrap(), m);
        }
        for m in LaplacianModel::ALL {
            assert_eq!(LaplacianModel::from_name(m.name()).unwrap(), m);
        }
        let e = LaplacianModel::from_name("fourth").unwrap_err().to_string();
        assert!(e.contains("standard, 2nd_decoupled, 2nd, cubic"), "{e}");
    }
}
