//! Constitutive models of a solid: each maps the deformation gradient F (3 × 3; plane strain
//! embeds a 2D F with F_zz = 1) and the particle's history to the Kirchhoff stress τ = J σ.
//!
//! | model | elasticity | plasticity | source |
//! |---|---|---|---|
//! | [`SolidMaterial::NeoHookean`] | compressible Neo-Hookean | — | Bonet & Wood (2008), Eq. 6.28 |
//! | [`SolidMaterial::MohrCoulomb`] | Hencky (logarithmic strain) | Drucker–Prager matched to Mohr–Coulomb, non-associated, with a Rankine tension cut-off | Simo (1992); de Souza Neto et al. (2008) §14; Bui et al. (2008) |
//! | [`SolidMaterial::J2`] | Hencky | von Mises, linear isotropic hardening | Simo (1992); de Souza Neto et al. (2008) §14.3 |
//!
//! Stresses are positive in tension. Yield functions are written in Cauchy stress σ = τ/J
//! (J fixed during a return), so strengths are the true-stress values of the closed forms.

mod drucker_prager;
mod hencky;
mod j2;
mod neo_hookean;

pub use drucker_prager::{DpMatching, MohrCoulomb};
pub use j2::J2;

use crate::{Error, Result};
use nalgebra::Matrix3;

/// Isotropic linear elastic constants and the density: what every solid material has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    /// Reference density ρ₀ (kg/m³).
    pub density: f64,
    /// Young's modulus E (Pa).
    pub young: f64,
    /// Poisson's ratio ν (−1 < ν < 0.5).
    pub poisson: f64,
}

impl Elastic {
    /// Checks the constants are physical: ρ₀ > 0, E > 0, −1 < ν < 0.5.
    pub fn validate(&self) -> Result<()> {
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(Error::invalid(
                format!("solid density {}", self.density),
                "a positive density (kg/m³)",
            ));
        }
        if !(self.young.is_finite() && self.young > 0.0) {
            return Err(Error::invalid(
                format!("Young's modulus {}", self.young),
                "a positive modulus (Pa)",
            ));
        }
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(Error::invalid(
                format!("Poisson's ratio {}", self.poisson),
                "a ratio in (−1, 0.5)",
            ));
        }
        Ok(())
    }

    /// Shear modulus G = μ = E / (2(1 + ν)).
    pub fn shear(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }

    /// Bulk modulus K = E / (3(1 − 2ν)).
    pub fn bulk(&self) -> f64 {
        self.young / (3.0 * (1.0 - 2.0 * self.poisson))
    }

    /// Lamé's first parameter λ = K − 2G/3.
    pub fn lame(&self) -> f64 {
        self.bulk() - 2.0 * self.shear() / 3.0
    }

    /// P-wave speed c_p = sqrt((K + 4G/3)/ρ₀), the fastest signal in the linear solid; the
    /// explicit time step is limited by it.
    pub fn p_wave_speed(&self) -> f64 {
        ((self.bulk() + 4.0 * self.shear() / 3.0) / self.density).sqrt()
    }

    /// Bulk sound speed c₀ = sqrt(K/ρ₀) (the c₀ of the Gray–Monaghan–Swift plate's initial
    /// velocity, solid_benchmarks.md §4).
    pub fn bulk_sound_speed(&self) -> f64 {
        (self.bulk() / self.density).sqrt()
    }
}

/// A solid's constitutive model with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolidMaterial {
    /// Compressible Neo-Hookean hyperelasticity, τ = μ(b − I) + λ ln J I (Bonet & Wood 2008,
    /// Eq. 6.28), b = F Fᵀ.
    NeoHookean(Elastic),
    /// Hencky elasticity with Drucker–Prager plasticity matched to Mohr–Coulomb and a tension
    /// cut-off ([`MohrCoulomb`]).
    MohrCoulomb(MohrCoulomb),
    /// Hencky elasticity with von Mises (J2) plasticity ([`J2`]).
    J2(J2),
}

/// What the return mapping did at a particle in its latest update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum YieldMode {
    /// Elastic.
    #[default]
    Elastic = 0,
    /// Returned to the shear (Drucker–Prager or von Mises) surface.
    Shear = 1,
    /// Returned to the Drucker–Prager apex.
    Apex = 2,
    /// Returned to the tension cut-off.
    Tension = 3,
}

/// The history a material keeps at one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaterialState {
    /// Inverse plastic right Cauchy–Green tensor C_p⁻¹ = F_p⁻¹ F_p⁻ᵀ (identity when virgin), so that
    /// the elastic trial left Cauchy–Green tensor is bᵉ_tr = F C_p⁻¹ Fᵀ (Simo 1992, Eq. 3.7).
    pub plastic_inverse: Matrix3<f64>,
    /// Accumulated equivalent plastic strain ε̄ᵖ = Σ sqrt(2/3) |Δεᵖ|.
    pub plastic_strain: f64,
    /// Whether the tension cut-off has been reached (the particle is cracked: with a brittle
    /// cut-off it has no tensile strength left).
    pub cracked: bool,
    /// The largest principal Cauchy stress of the latest elastic trial state (Pa): the quantity
    /// the tension cut-off compares with σ_t.
    pub trial_max_principal: f64,
    /// What the latest return mapping did.
    pub mode: YieldMode,
}

impl Default for MaterialState {
    fn default() -> Self {
        MaterialState {
            plastic_inverse: Matrix3::identity(),
            plastic_strain: 0.0,
            cracked: false,
            trial_max_principal: 0.0,
            mode: YieldMode::Elastic,
        }
    }
}

impl SolidMaterial {
    /// The elastic constants and density.
    pub fn elastic(&self) -> &Elastic {
        match self {
            SolidMaterial::NeoHookean(e) => e,
            SolidMaterial::MohrCoulomb(m) => &m.elastic,
            SolidMaterial::J2(m) => &m.elastic,
        }
    }

    /// Checks every parameter is in its physical range.
    pub fn validate(&self) -> Result<()> {
        self.elastic().validate()?;
        match self {
            SolidMaterial::NeoHookean(_) => Ok(()),
            SolidMaterial::MohrCoulomb(m) => m.validate(),
            SolidMaterial::J2(m) => m.validate(),
        }
    }

    /// Updates `state` for the deformation gradient `f` (3 × 3, det F > 0) and returns the
    /// Kirchhoff stress τ = J σ. The caller checks det F > 0 first.
    pub fn update(&self, f: &Matrix3<f64>, state: &mut MaterialState) -> Matrix3<f64> {
        match self {
            SolidMaterial::NeoHookean(e) => neo_hookean::kirchhoff(e, f, state),
            SolidMaterial::MohrCoulomb(m) => {
                hencky::update(&m.elastic, f, state, |tau, j, st| m.return_map(tau, j, st))
            }
            SolidMaterial::J2(m) => {
                hencky::update(&m.elastic, f, state, |tau, j, st| m.return_map(tau, j, st))
            }
        }
    }
}
