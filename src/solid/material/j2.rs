//! Von Mises (J2) plasticity with linear isotropic hardening: the radial return (Simo 1992,
//! Box 1; de Souza Neto, Perić & Owen 2008, Box 7.4) in principal Kirchhoff stresses.

use super::{Elastic, MaterialState, YieldMode};
use crate::{Error, Result};
use nalgebra::Vector3;

/// A von Mises material for metals: yield when q = sqrt(3 J₂(σ)) reaches σ_y + H ε̄ᵖ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct J2 {
    /// Elastic constants and density.
    pub elastic: Elastic,
    /// Initial yield stress σ_y (Pa, > 0).
    pub yield_stress: f64,
    /// Linear isotropic hardening modulus H (Pa, ≥ 0).
    pub hardening: f64,
}

impl J2 {
    /// Checks σ_y > 0 and H ≥ 0.
    pub fn validate(&self) -> Result<()> {
        if !(self.yield_stress.is_finite() && self.yield_stress > 0.0) {
            return Err(Error::invalid(
                format!("yield stress {}", self.yield_stress),
                "a positive yield stress (Pa)",
            ));
        }
        if !(self.hardening.is_finite() && self.hardening >= 0.0) {
            return Err(Error::invalid(
                format!("hardening modulus {}", self.hardening),
                "a modulus ≥ 0 (Pa)",
            ));
        }
        Ok(())
    }

    /// Radial return: with the trial q = sqrt(3/2 s:s) and f = q − J (σ_y + H ε̄ᵖ) > 0,
    /// Δγ = f / (3G + J H) and s ← s (1 − 3G Δγ / q) (de Souza Neto et al. 2008, Eq. 7.93,
    /// written in Kirchhoff stress τ = J σ).
    pub(super) fn return_map(&self, tau: &mut Vector3<f64>, j: f64, state: &mut MaterialState) {
        state.mode = YieldMode::Elastic;
        let mean = tau.sum() / 3.0;
        let dev = tau.map(|t| t - mean);
        let q = (1.5 * dev.norm_squared()).sqrt();
        let yield_now = j * (self.yield_stress + self.hardening * state.plastic_strain);
        let f = q - yield_now;
        if f <= 1e-12 * yield_now {
            return;
        }
        let g = self.elastic.shear();
        let dgamma = f / (3.0 * g + j * self.hardening);
        *tau = dev * (1.0 - 3.0 * g * dgamma / q) + nalgebra::Vector3::repeat(mean);
        state.mode = YieldMode::Shear;
    }
}
