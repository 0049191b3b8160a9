//! Probe values: Shepard-interpolated fluid quantities at fixed points,
//! φ(x) = Σ_f V_f W(x − x_f) φ_f / Σ_f V_f W(x − x_f) over the fluid particles within one
//! kernel support (NaN where none is that near).

use crate::case::{ProbeQuantity, ProbeSpec};
use crate::kernel::Kernel;
use crate::scene::{ParticleKind, Particles};

/// CSV column names of the probes: `NAME_p` for pressure, `NAME_u`, `NAME_v`, `NAME_w` for
/// velocity components.
pub fn probe_columns(probes: &[ProbeSpec], dim: usize) -> Vec<String> {
    let mut cols = Vec::new();
    for p in probes {
        match p.quantity {
            ProbeQuantity::Pressure => cols.push(format!("{}_p", p.name)),
            ProbeQuantity::Velocity => {
                for c in ["u", "v", "w"].iter().take(dim) {
                    cols.push(format!("{}_{c}", p.name));
                }
            }
        }
    }
    cols
}

/// The probe values, in [`probe_columns`] order: Shepard averages over the fluid particles
/// within a kernel support, each weighted by W V_i with V_i = m_i/`density[i]` (the particles'
/// reference densities). A fixed sequential sum: the same for any thread count.
pub fn sample_probes<const D: usize>(
    probes: &[ProbeSpec],
    particles: &Particles<D>,
    kernel: &Kernel,
    density: &[f64],
) -> Vec<f64> {
    let r = kernel.support_radius();
    let mut out = Vec::new();
    for p in probes {
        let x0: nalgebra::SVector<f64, D> = nalgebra::SVector::from_fn(|k, _| p.point[k]);
        let (mut sw, mut sp, mut su) = (0.0, 0.0, nalgebra::SVector::<f64, D>::zeros());
        for (i, rho) in density.iter().enumerate() {
            if particles.kind[i] != ParticleKind::Fluid {
                continue;
            }
            let d = (particles.position[i] - x0).norm();
            if d >= r {
                continue;
            }
            let w = kernel.w(d) * particles.mass[i] / rho;
            sw += w;
            sp += w * particles.pressure[i];
            su += particles.velocity[i] * w;
        }
        let ok = sw > 0.0;
        match p.quantity {
            ProbeQuantity::Pressure => out.push(if ok { sp / sw } else { f64::NAN }),
            ProbeQuantity::Velocity => {
                for k in 0..D {
                    out.push(if ok { su[k] / sw } else { f64::NAN });
                }
            }
        }
    }
    out
}
