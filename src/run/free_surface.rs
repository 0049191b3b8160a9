//! Start-up test for a free surface: a fluid particle whose kernel support is not filled by
//! fluid and wall particles, Σ_j V_j W_ij < threshold (≈ 1 inside a fluid or next to walls,
//! ≈ 0.5 on a flat free surface), sits on a free surface, which the ISPH solver does not
//! treat yet (no p = 0 condition until issue 5).

use crate::fluid::Isph;
use crate::scene::ParticleKind;

/// The fluid particle with the least-filled support, if that fill is below `threshold`:
/// (particle index, Σ_j V_j W_ij).
pub fn free_surface_particle<const D: usize>(
    sim: &Isph<D>,
    threshold: f64,
) -> Option<(usize, f64)> {
    let p = &sim.particles;
    let g = sim.graph();
    let k = sim.kernel();
    let rho0 = sim.options().density;
    let mut worst: Option<(usize, f64)> = None;
    for i in (0..p.len()).filter(|&i| p.kind[i] == ParticleKind::Fluid) {
        let fill = p.mass[i] / rho0 * k.w(0.0)
            + g.neighbours_of(i)
                .iter()
                .zip(g.displacements_of(i))
                .map(|(&j, d)| p.mass[j as usize] / rho0 * k.w(d.norm()))
                .sum::<f64>();
        if worst.is_none_or(|(_, f)| fill < f) {
            worst = Some((i, fill));
        }
    }
    worst.filter(|&(_, f)| f < threshold)
}
