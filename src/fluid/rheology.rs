//! Constitutive laws of the fluid phase (NOTES §5.5): the apparent (dynamic) viscosity
//! μ_app(γ̇, p) of generalised Newtonian fluids, with the shear rate γ̇ = √(2 D:D),
//! D = ½(∇u + ∇uᵀ).
//!
//! Viscoplastic laws have an infinite viscosity below their yield stress; they are regularised
//! either after Papanastasiou (1987, J. Rheol. 31, 385, Eq. 5), τ_y (1 − e^{−m γ̇})/γ̇, or by a
//! bi-viscous law (O'Donovan & Tanner 1984, J. Non-Newt. Fluid Mech. 15, 75), the plastic law
//! above the yield stress and a large constant viscosity below it. Every law's μ_app is then
//! capped at [`ViscosityModel::max_viscosity`].

use crate::{Error, Result};

/// How a yield stress is regularised (the unyielded material becomes a very viscous fluid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Regularisation {
    /// Papanastasiou (1987): τ_y (1 − e^{−m γ̇})/γ̇, which tends to τ_y m as γ̇ → 0. The growth
    /// exponent m is in seconds; the plug deforms at a rate ≈ τ/(τ_y m).
    Papanastasiou {
        /// Growth exponent m (s), > 0.
        exponent: f64,
    },
    /// Bi-viscous: τ_y/γ̇ above the critical shear rate γ̇_c = τ_y/μ_y, μ_y below it.
    BiViscous {
        /// The viscosity of the unyielded material μ_y (Pa·s), > 0.
        yield_viscosity: f64,
    },
}

impl Regularisation {
    /// The regularised yield-stress part of the apparent viscosity, τ_y/γ̇ in the limit.
    pub fn yield_viscosity(&self, yield_stress: f64, shear_rate: f64) -> f64 {
        if yield_stress <= 0.0 {
            return 0.0;
        }
        match *self {
            Regularisation::Papanastasiou { exponent } => {
                let x = exponent * shear_rate;
                // (1 − e^{−x})/γ̇ = m (1 − e^{−x})/x, → m as x → 0.
                let f = if x < 1e-8 {
                    1.0 - 0.5 * x
                } else {
                    -(-x).exp_m1() / x
                };
                yield_stress * exponent * f
            }
            Regularisation::BiViscous { yield_viscosity } => {
                if shear_rate * yield_viscosity <= yield_stress {
                    yield_viscosity
                } else {
                    yield_stress / shear_rate
                }
            }
        }
    }

    fn validate(&self, key: &str) -> Result<()> {
        let (name, v) = match *self {
            Regularisation::Papanastasiou { exponent } => ("exponent", exponent),
            Regularisation::BiViscous { yield_viscosity } => ("yield_viscosity", yield_viscosity),
        };
        positive(&format!("{key}.{name}"), v)
    }
}

/// A fluid's constitutive law. Stresses in Pa, viscosities dynamic (Pa·s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rheology {
    /// τ = μ γ̇.
    Newtonian {
        /// Dynamic viscosity μ (Pa·s), ≥ 0.
        viscosity: f64,
    },
    /// Bingham plastic: τ = τ_y + μ_p γ̇ above the yield stress, rigid below.
    Bingham {
        /// Plastic viscosity μ_p (Pa·s), ≥ 0.
        plastic_viscosity: f64,
        /// Yield stress τ_y (Pa), ≥ 0.
        yield_stress: f64,
        /// How the rigid part is regularised.
        regularisation: Regularisation,
    },
    /// Herschel–Bulkley (1926): τ = τ_y + K γ̇ⁿ above the yield stress, rigid below;
    /// μ_app = K γ̇ⁿ⁻¹ + τ_y/γ̇ (regularised).
    HerschelBulkley {
        /// Consistency K (Pa·sⁿ), > 0.
        consistency: f64,
        /// Flow index n (> 0; < 1 shear-thinning, > 1 shear-thickening).
        index: f64,
        /// Yield stress τ_y (Pa), ≥ 0.
        yield_stress: f64,
        /// How the rigid part is regularised.
        regularisation: Regularisation,
    },
    /// A frictional (Mohr–Coulomb / Drucker–Prager) viscoplastic fluid for flowing soil: a
    /// Bingham law whose yield stress grows with the pressure, τ_y = c + max(p, 0) tan φ.
    MohrCoulomb {
        /// Cohesion c (Pa), ≥ 0.
        cohesion: f64,
        /// Friction angle φ (radians), in [0, π/2).
        friction_angle: f64,
        /// Viscosity of the yielded material μ_p (Pa·s), ≥ 0.
        plastic_viscosity: f64,
        /// How the rigid part is regularised.
        regularisation: Regularisation,
    },
    /// μ(I) rheology of dense granular flow (Jop, Forterre & Pouliquen 2006, Nature 441, 727,
    /// Eqs. 2–3): τ = μ(I) p, μ(I) = μ_s + (μ₂ − μ_s)/(I₀/I + 1), I = γ̇ d/√(p/ρ_s);
    /// μ_app = μ(I) max(p, 0)/γ̇, with μ_s's part regularised.
    MuI {
        /// Static friction coefficient μ_s = tan θ₁.
        static_friction: f64,
        /// Limiting friction coefficient μ₂ = tan θ₂ ≥ μ_s.
        limit_friction: f64,
        /// Inertial-number constant I₀ > 0.
        inertial_constant: f64,
        /// Grain diameter d (m), > 0.
        grain_diameter: f64,
        /// Grain (solid) density ρ_s (kg/m³), > 0.
        grain_density: f64,
        /// How the static part is regularised.
        regularisation: Regularisation,
    },
}

/// A constitutive law with the cap of its apparent viscosity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscosityModel {
    /// The constitutive law.
    pub rheology: Rheology,
    /// Upper bound of μ_app (Pa·s), > 0 (the time-step limit of an explicit viscous term and
    /// the conditioning of an implicit one depend on it).
    pub max_viscosity: f64,
}

impl ViscosityModel {
    /// Whether the apparent viscosity depends on the pressure (a friction law: Mohr–Coulomb's
    /// yield stress c + p tan φ, μ(I)'s μ(I) p).
    pub fn depends_on_pressure(&self) -> bool {
        matches!(
            self.rheology,
            Rheology::MohrCoulomb { .. } | Rheology::MuI { .. }
        )
    }

    /// A Newtonian fluid of dynamic viscosity μ.
    pub fn newtonian(viscosity: f64) -> Self {
        ViscosityModel {
            rheology: Rheology::Newtonian { viscosity },
            max_viscosity: f64::INFINITY,
        }
    }

    /// The apparent dynamic viscosity μ_app (Pa·s) at shear rate γ̇ (1/s) and pressure p (Pa),
    /// capped at `max_viscosity`.
    pub fn apparent_viscosity(&self, shear_rate: f64, pressure: f64) -> f64 {
        let g = shear_rate.max(0.0);
        let mu = match self.rheology {
            Rheology::Newtonian { viscosity } => viscosity,
            Rheology::Bingham {
                plastic_viscosity,
                yield_stress,
                regularisation,
            } => plastic_viscosity + regularisation.yield_viscosity(yield_stress, g),
            Rheology::HerschelBulkley {
                consistency,
                index,
                yield_stress,
                regularisation,
            } => {
                let power = if g > 0.0 {
                    consistency * g.powf(index - 1.0)
                } else if index >= 1.0 {
                    if index == 1.0 { consistency } else { 0.0 }
                } else {
                    f64::INFINITY
                };
                power + regularisation.yield_viscosity(yield_stress, g)
            }
            Rheology::MohrCoulomb {
                cohesion,
                friction_angle,
                plastic_viscosity,
                regularisation,
            } => {
                let tau_y = cohesion + pressure.max(0.0) * friction_angle.tan();
                plastic_viscosity + regularisation.yield_viscosity(tau_y, g)
            }
            Rheology::MuI {
                static_friction,
                limit_friction,
                inertial_constant,
                grain_diameter,
                grain_density,
                regularisation,
            } => {
                let p = pressure.max(0.0);
                if p == 0.0 {
                    0.0
                } else {
                    let inertial = g * grain_diameter / (p / grain_density).sqrt();
                    // (μ₂ − μ_s) I/(I₀ + I) p/γ̇ = (μ₂ − μ_s) p d/√(p/ρ_s)/(I₀ + I): finite at γ̇ = 0.
                    let dynamic = (limit_friction - static_friction) * p * grain_diameter
                        / (p / grain_density).sqrt()
                        / (inertial_constant + inertial);
                    dynamic + regularisation.yield_viscosity(static_friction * p, g)
                }
            }
        };
        mu.min(self.max_viscosity)
    }

    /// Checks the parameters; `key` names the model in the error (a case-file key).
    pub fn validate(&self, key: &str) -> Result<()> {
        if self.max_viscosity.is_nan() || self.max_viscosity <= 0.0 {
            return Err(Error::invalid(
                format!("{key}.max_viscosity = {}", self.max_viscosity),
                "a viscosity cap > 0 (Pa·s)",
            ));
        }
        match self.rheology {
            Rheology::Newtonian { viscosity } => {
                non_negative(&format!("{key}.viscosity"), viscosity)
            }
            Rheology::Bingham {
                plastic_viscosity,
                yield_stress,
                regularisation,
            } => {
                non_negative(&format!("{key}.plastic_viscosity"), plastic_viscosity)?;
                non_negative(&format!("{key}.yield_stress"), yield_stress)?;
                regularisation.validate(key)
            }
            Rheology::HerschelBulkley {
                consistency,
                index,
                yield_stress,
                regularisation,
            } => {
                positive(&format!("{key}.consistency"), consistency)?;
                positive(&format!("{key}.index"), index)?;
                non_negative(&format!("{key}.yield_stress"), yield_stress)?;
                if index < 1.0 && !self.max_viscosity.is_finite() {
                    return Err(Error::invalid(
                        format!("{key}.max_viscosity (none, with index {index} < 1)"),
                        "a finite viscosity cap: a shear-thinning law's viscosity is infinite at rest",
                    ));
                }
                regularisation.validate(key)
            }
            Rheology::MohrCoulomb {
                cohesion,
                friction_angle,
                plastic_viscosity,
                regularisation,
            } => {
                non_negative(&format!("{key}.cohesion"), cohesion)?;
                non_negative(&format!("{key}.plastic_viscosity"), plastic_viscosity)?;
                if !(0.0..std::f64::consts::FRAC_PI_2).contains(&friction_angle) {
                    return Err(Error::invalid(
                        format!("{key}.friction_angle = {friction_angle} rad"),
                        "a friction angle in [0, π/2)",
                    ));
                }
                regularisation.validate(key)
            }
            Rheology::MuI {
                static_friction,
                limit_friction,
                inertial_constant,
                grain_diameter,
                grain_density,
                regularisation,
            } => {
                non_negative(&format!("{key}.static_friction"), static_friction)?;
                if limit_friction.is_nan() || limit_friction < static_friction {
                    return Err(Error::invalid(
                        format!("{key}.limit_friction = {limit_friction}"),
                        format!("a friction coefficient ≥ static_friction = {static_friction}"),
                    ));
                }
                positive(&format!("{key}.inertial_constant"), inertial_constant)?;
                positive(&format!("{key}.grain_diameter"), grain_diameter)?;
                positive(&format!("{key}.grain_density"), grain_density)?;
                regularisation.validate(key)
            }
        }
    }
}

fn positive(key: &str, v: f64) -> Result<()> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(format!("{key} = {v}"), "a finite value > 0"))
    }
}

fn non_negative(key: &str, v: f64) -> Result<()> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(format!("{key} = {v}"), "a finite value ≥ 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPA: Regularisation = Regularisation::Papanastasiou { exponent: 1000.0 };

    #[test]
    fn bingham_stress_tends_to_yield_plus_plastic() {
        let m = ViscosityModel {
            rheology: Rheology::Bingham {
                plastic_viscosity: 0.1,
                yield_stress: 2.0,
                regularisation: PAPA,
            },
            max_viscosity: 1e6,
        };
        // Well above 1/m, τ = μ_app γ̇ = τ_y + μ_p γ̇ to e^{−mγ̇}.
        for g in [0.1, 1.0, 10.0] {
            let tau = m.apparent_viscosity(g, 0.0) * g;
            assert!(
                (tau - (2.0 + 0.1 * g)).abs() < 1e-12 * tau.max(1.0) + 2.0 * (-1000.0 * g).exp()
            );
        }
        // At rest: μ_p + τ_y m.
        assert!((m.apparent_viscosity(0.0, 0.0) - (0.1 + 2000.0)).abs() < 1e-9);
    }

    #[test]
    fn herschel_bulkley_power_law_and_cap() {
        let m = ViscosityModel {
            rheology: Rheology::HerschelBulkley {
                consistency: 0.5,
                index: 0.5,
                yield_stress: 0.0,
                regularisation: PAPA,
            },
            max_viscosity: 100.0,
        };
        let g: f64 = 4.0;
        assert!((m.apparent_viscosity(g, 0.0) - 0.5 * g.powf(-0.5)).abs() < 1e-14);
        assert_eq!(m.apparent_viscosity(0.0, 0.0), 100.0);
        assert_eq!(m.apparent_viscosity(1e-12, 0.0), 100.0);
    }

    #[test]
    fn mohr_coulomb_yield_grows_with_pressure() {
        let m = ViscosityModel {
            rheology: Rheology::MohrCoulomb {
                cohesion: 1.0,
                friction_angle: std::f64::consts::FRAC_PI_4,
                plastic_viscosity: 0.0,
                regularisation: Regularisation::BiViscous {
                    yield_viscosity: 1e4,
                },
            },
            max_viscosity: 1e9,
        };
        // τ_y = 1 + p tan 45° = 1 + p; above γ̇_c the stress is τ_y exactly.
        for p in [0.0, 3.0, 10.0] {
            assert!((m.apparent_viscosity(5.0, p) * 5.0 - (1.0 + p)).abs() < 1e-12);
        }
        // Tension does not lower the yield stress below the cohesion.
        assert!((m.apparent_viscosity(5.0, -7.0) * 5.0 - 1.0).abs() < 1e-12);
        assert_eq!(m.apparent_viscosity(1e-6, 0.0), 1e4);
    }

    #[test]
    fn mu_i_friction_law() {
        let (ms, m2, i0, d, rs) = (0.38, 0.64, 0.279, 1e-3, 2500.0);
        let m = ViscosityModel {
            rheology: Rheology::MuI {
                static_friction: ms,
                limit_friction: m2,
                inertial_constant: i0,
                grain_diameter: d,
                grain_density: rs,
                regularisation: PAPA,
            },
            max_viscosity: 1e9,
        };
        let (g, p) = (20.0, 500.0);
        let i = g * d / (p / rs).sqrt();
        let mu_i = ms + (m2 - ms) / (i0 / i + 1.0);
        let tau = m.apparent_viscosity(g, p) * g;
        assert!((tau - mu_i * p).abs() < 1e-9 * tau);
    }

    #[test]
    fn bad_parameters_name_the_key() {
        let m = ViscosityModel {
            rheology: Rheology::Bingham {
                plastic_viscosity: 0.1,
                yield_stress: -1.0,
                regularisation: PAPA,
            },
            max_viscosity: 1.0,
        };
        let e = m.validate("materials.mud").unwrap_err().to_string();
        assert!(e.contains("materials.mud.yield_stress"), "{e}");
    }
}
