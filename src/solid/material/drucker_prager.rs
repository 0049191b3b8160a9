//! Drucker–Prager plasticity matched to Mohr–Coulomb, with non-associated flow and a Rankine
//! tension cut-off, as a return mapping in principal Kirchhoff stresses (NOTES §5.3; de Souza
//! Neto, Perić & Owen 2008, §8.3.3 for the cone and apex returns; Bui et al. 2008 for the
//! plane-strain matching).

use super::{Elastic, MaterialState, YieldMode};
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// How the Drucker–Prager cone f = sqrt(J₂) + α I₁ − k is fitted to Mohr–Coulomb (c, φ).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DpMatching {
    /// Plane strain (Bui et al. 2008, IJNAMG 32:1537, Eq. 29): α = tan φ / sqrt(9 + 12 tan²φ),
    /// k = 3c / sqrt(9 + 12 tan²φ). With associated flow (ψ = φ) the plane-strain limit state,
    /// where the out-of-plane plastic strain rate vanishes, lies exactly on Mohr–Coulomb's
    /// in-plane criterion (σ₁ − σ₃)/2 = c cos φ − (σ₁ + σ₃)/2 sin φ (docs/solids.md derives it).
    #[default]
    PlaneStrain,
    /// The outer cone through Mohr–Coulomb's compressive meridian (de Souza Neto et al. 2008,
    /// Eq. 6.121): α = 2 sin φ / (√3 (3 − sin φ)), k = 6 c cos φ / (√3 (3 − sin φ)); exact in 3D
    /// triaxial compression (σ₂ = σ₃), e.g. a uniaxial compression test.
    CompressionCone,
}

/// A Mohr–Coulomb material (cohesion c, friction angle φ, dilatancy angle ψ, tension cut-off
/// σ_t) on Hencky elasticity, integrated as a Drucker–Prager cone ([`DpMatching`]) plus a
/// Rankine cap σ_A ≤ σ_t on each principal Cauchy stress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MohrCoulomb {
    /// Elastic constants and density.
    pub elastic: Elastic,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Friction angle φ (radians, 0 ≤ φ < π/2).
    pub friction_angle: f64,
    /// Dilatancy angle ψ (radians, 0 ≤ ψ ≤ φ); ψ = φ is associated flow.
    pub dilatancy_angle: f64,
    /// Tension cut-off σ_t (Pa, ≥ 0; `f64::INFINITY` for none): no principal Cauchy stress
    /// exceeds it.
    pub tension_cutoff: f64,
    /// Whether a particle that reaches the cut-off loses its tensile strength (σ_t → 0 there:
    /// a smeared crack), as in a brittle Brazilian or tension test. If false the cut-off is
    /// perfectly plastic.
    pub brittle: bool,
    /// How the cone is fitted to Mohr–Coulomb.
    pub matching: DpMatching,
}

impl MohrCoulomb {
    /// Checks c ≥ 0, 0 ≤ ψ ≤ φ < 90°, σ_t ≥ 0, and that the cone has a strength (k > 0 or
    /// φ > 0).
    pub fn validate(&self) -> Result<()> {
        if !(self.cohesion.is_finite() && self.cohesion >= 0.0) {
            return Err(Error::invalid(
                format!("cohesion {}", self.cohesion),
                "a cohesion ≥ 0 (Pa)",
            ));
        }
        let right = std::f64::consts::FRAC_PI_2;
        if !(self.friction_angle >= 0.0 && self.friction_angle < right) {
            return Err(Error::invalid(
                format!("friction angle {} rad", self.friction_angle),
                "an angle in [0, π/2) radians",
            ));
        }
        if !(self.dilatancy_angle >= 0.0 && self.dilatancy_angle <= self.friction_angle) {
            return Err(Error::invalid(
                format!("dilatancy angle {} rad", self.dilatancy_angle),
                "an angle in [0, φ] radians",
            ));
        }
        if self.tension_cutoff.is_nan() || self.tension_cutoff < 0.0 {
            return Err(Error::invalid(
                format!("tension cut-off {}", self.tension_cutoff),
                "a tensile strength ≥ 0 (Pa; infinity for none)",
            ));
        }
        if self.cohesion == 0.0 && self.friction_angle == 0.0 {
            return Err(Error::invalid(
                "cohesion 0 with friction angle 0",
                "a positive cohesion or friction angle",
            ));
        }
        Ok(())
    }

    /// The cone's slope α_φ, intercept k and the flow potential's slope α_ψ (Pa for k).
    pub fn cone(&self) -> (f64, f64, f64) {
        let slope = |angle: f64| match self.matching {
            DpMatching::PlaneStrain => angle.tan() / (9.0 + 12.0 * angle.tan().powi(2)).sqrt(),
            DpMatching::CompressionCone => {
                2.0 * angle.sin() / (3.0f64.sqrt() * (3.0 - angle.sin()))
            }
        };
        let phi = self.friction_angle;
        let k = match self.matching {
            DpMatching::PlaneStrain => {
                3.0 * self.cohesion / (9.0 + 12.0 * phi.tan().powi(2)).sqrt()
            }
            DpMatching::CompressionCone => {
                6.0 * self.cohesion * phi.cos() / (3.0f64.sqrt() * (3.0 - phi.sin()))
            }
        };
        (slope(phi), k, slope(self.dilatancy_angle))
    }

    /// Mohr–Coulomb's unconfined compressive strength 2c cos φ / (1 − sin φ).
    pub fn unconfined_strength(&self) -> f64 {
        let phi = self.friction_angle;
        2.0 * self.cohesion * phi.cos() / (1.0 - phi.sin())
    }

    /// Mohr–Coulomb's peak axial compressive stress under a confining pressure σ₃ (> 0 in
    /// compression): σ₃ (1 + sin φ)/(1 − sin φ) + 2c cos φ/(1 − sin φ).
    pub fn confined_strength(&self, confining: f64) -> f64 {
        let s = self.friction_angle.sin();
        confining * (1.0 + s) / (1.0 - s) + self.unconfined_strength()
    }

    /// Return mapping of the principal Kirchhoff stresses `tau` (J = det F): the cone return
    /// (closed form, NOTES §5.3 step 4), then the tension cut-off, repeated while the cut-off
    /// return leaves the state outside the cone (at most three passes).
    pub(super) fn return_map(&self, tau: &mut Vector3<f64>, j: f64, state: &mut MaterialState) {
        state.mode = YieldMode::Elastic;
        let cap = if self.brittle && state.cracked {
            0.0
        } else {
            self.tension_cutoff * j
        };
        for _ in 0..3 {
            self.cone_return(tau, j, state);
            if !self.tension_return(tau, cap, state) {
                break;
            }
        }
    }

    /// Return to the cone f(τ) = sqrt(J₂) + α I₁ − J k = 0 along the plastic potential
    /// g = sqrt(J₂) + α_ψ I₁: Δγ = f/(G + 9 K α α_ψ), s ← s (1 − G Δγ / sqrt(J₂)),
    /// I₁ ← I₁ − 9 K α_ψ Δγ; to the apex I₁ = J k / α where the deviator would change sign
    /// (de Souza Neto et al. 2008, Boxes 8.9–8.10).
    fn cone_return(&self, tau: &mut Vector3<f64>, j: f64, state: &mut MaterialState) -> bool {
        let (a, k, a_psi) = self.cone();
        let kj = k * j;
        let i1 = tau.sum();
        let dev = tau.map(|t| t - i1 / 3.0);
        let q = (0.5 * dev.norm_squared()).sqrt();
        let f = q + a * i1 - kj;
        if f <= 1e-12 * kj.max(q) {
            return false;
        }
        let (g, bulk) = (self.elastic.shear(), self.elastic.bulk());
        let dgamma = f / (g + 9.0 * bulk * a * a_psi);
        if q - g * dgamma >= 0.0 {
            let scale = 1.0 - g * dgamma / q;
            let i1_new = i1 - 9.0 * bulk * a_psi * dgamma;
            *tau = dev * scale + Vector3::repeat(i1_new / 3.0);
            state.mode = YieldMode::Shear;
        } else {
            let i1_apex = if a > 0.0 { kj / a } else { i1 };
            *tau = Vector3::repeat(i1_apex / 3.0);
            state.mode = YieldMode::Apex;
        }
        true
    }

    /// Rankine cut-off τ_A ≤ cap (cap = J σ_t): associated return with an active set of
    /// principal directions, solving Σ_{B active} D_AB Δ_B = τ_A − cap with
    /// D_AB = λ + 2G δ_AB (Koiter's multi-surface rule; de Souza Neto et al. 2008, §8.2).
    fn tension_return(&self, tau: &mut Vector3<f64>, cap: f64, state: &mut MaterialState) -> bool {
        if cap.is_infinite() {
            return false;
        }
        let tol = 1e-12 * cap.abs().max(tau.amax());
        let mut active = [false; 3];
        for (a, t) in active.iter_mut().zip(tau.iter()) {
            *a = *t > cap + tol;
        }
        if !active.iter().any(|&a| a) {
            return false;
        }
        let (lame, g) = (self.elastic.lame(), self.elastic.shear());
        let d = |a: usize, b: usize| lame + if a == b { 2.0 * g } else { 0.0 };
        let start = *tau;
        for _ in 0..4 {
            let mut m = Matrix3::<f64>::identity();
            let mut rhs = Vector3::zeros();
            for a in 0..3 {
                if active[a] {
                    for b in 0..3 {
                        m[(a, b)] = if active[b] { d(a, b) } else { 0.0 };
                    }
                    rhs[a] = start[a] - cap;
                }
            }
            let delta = m.lu().solve(&rhs).unwrap_or_else(Vector3::zeros);
            let mut t = start;
            for a in 0..3 {
                for b in 0..3 {
                    t[a] -= d(a, b) * delta[b];
                }
            }
            *tau = t;
            let mut changed = false;
            for a in 0..3 {
                if !active[a] && t[a] > cap + tol {
                    active[a] = true;
                    changed = true;
                } else if active[a] && delta[a] < 0.0 {
                    active[a] = false;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        state.mode = YieldMode::Tension;
        state.cracked = true;
        true
    }
}
