//! Fickian particle shifting (Lind, Xu, Stansby & Rogers 2012; NOTES §3.2), which keeps the
//! particle distribution regular in a Lagrangian flow.

use crate::kernel::Kernel;
use crate::neighbours::NeighbourGraph;
use nalgebra::SVector;
use rayon::prelude::*;

/// Fickian particle shifting δr = −D_i ∇C_i, |δr| ≤ cap · h, with the diffusion coefficient of
/// `form`: D = C h² per step (Lind et al. 2012; lecture defaults C = 0.2, cap 0.2, NOTES §3.2)
/// or D_i = C h |u_i| Δt (Skillen et al. 2013, Eq. 13), and Lind et al.'s anti-clumping weight
/// 1 + R (W_ij/W(Δp))⁴ on each pair of ∇C_i when `anti_clumping` R > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifting {
    /// The coefficient C.
    pub coefficient: f64,
    /// Largest shift per step, in units of h.
    pub cap: f64,
    /// R of the anti-clumping weight 1 + R (W_ij/W(Δp))ⁿ, n = 4, of ∇C_i (Lind et al. 2012
    /// Eq. 11, after Monaghan's 2000 tensile correction; R = 0.2 in their runs): it strengthens
    /// the repulsion of pairs closer than the spacing Δp, which the plain ∇W of a Wendland
    /// kernel, vanishing at r → 0, barely separates. Δp of particle i is V_i^{1/D}. 0 (the
    /// default): off. In the dam break (20 across) R = 0.2 kept the interior free of pairs
    /// closer than Δx/2 (0.4 % of the particles at t = 0.3 s, 12 % without), but in the surface
    /// band it broke the run-up jet into spray that filled the tank; docs/isph.md.
    pub anti_clumping: f64,
    /// How the diffusion coefficient D of δr = −D ∇C scales.
    pub form: ShiftingForm,
}

/// The diffusion coefficient of the Fickian shift δr_i = −D_i ∇C_i.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShiftingForm {
    /// D = C h², the same every step (Lind et al. 2012, Eq. 12): a particle next to a
    /// concentration gradient moves by the same distance per step however slowly the fluid
    /// moves — at rest too, where it creeps by C h² |∇C| per step.
    #[default]
    PerStep,
    /// D_i = C h |u_i| Δt, the distance the particle travels in the step times C h (Skillen,
    /// Lind, Stansby & Rogers 2013, Comput. Methods Appl. Mech. Engrg. 265, 163, Eq. 13; the
    /// form of DualSPHysics, whose default C is 2): the shift is a fixed fraction of the
    /// particle's own motion, and vanishes where the fluid comes to rest.
    Velocity,
}

impl Default for Shifting {
    fn default() -> Self {
        Shifting {
            coefficient: 0.2,
            cap: 0.2,
            anti_clumping: 0.0,
            form: ShiftingForm::PerStep,
        }
    }
}

/// Fickian shift of the fluid particles, δr_i = −D_i ∇C_i (D_i = C h² or C h |δx_i| by
/// [`ShiftingForm`], δx_i = `moved`[i] the step's motion u_i Δt) with ∇C_i = Σ_j V_j ∇_iW_ij
/// evaluated at the moved positions (pairs of this step, displacements updated by the motion), each
/// shift capped at cap·h (Lind et al. 2012, Eq. 12; NOTES §3.2). With `tangential` = (band,
/// normals), the shift of a particle in the band is first projected on the tangent plane,
/// δr ← (I − n⊗n) δr (Lind et al. 2012 §3.3; Khayyer, Gotoh & Shimizu 2017; NOTES §3.3), so
/// that shifting does not move particles across the free surface.
pub(crate) fn fickian_shift<const D: usize>(
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
    volume: &[f64],
    is_fluid: &[bool],
    moved: &[SVector<f64, D>],
    s: Shifting,
    tangential: Option<(&[bool], &[SVector<f64, D>])>,
) -> Vec<SVector<f64, D>> {
    let h = kernel.h();
    let cap = s.cap * h;
    (0..graph.len())
        .into_par_iter()
        .map(|i| {
            if !is_fluid[i] {
                return SVector::zeros();
            }
            let mut grad_c = SVector::<f64, D>::zeros();
            // W(Δp) at the particle's own spacing, for the anti-clumping weight.
            let w_spacing = if s.anti_clumping > 0.0 {
                kernel.w(volume[i].powf(1.0 / D as f64))
            } else {
                0.0
            };
            for (&j, d) in graph.neighbours_of(i).iter().zip(graph.displacements_of(i)) {
                let dn = d + moved[j as usize] - moved[i];
                let r = dn.norm();
                let mut weight = volume[j as usize];
                if w_spacing > 0.0 {
                    weight *= 1.0 + s.anti_clumping * (kernel.w(r) / w_spacing).powi(4);
                }
                grad_c += kernel.gradient(&(-dn), r) * weight;
            }
            let diffusion = match s.form {
                ShiftingForm::PerStep => s.coefficient * h * h,
                ShiftingForm::Velocity => s.coefficient * h * moved[i].norm(),
            };
            let mut dr = grad_c * (-diffusion);
            if let Some((band, normal)) = tangential {
                if band[i] {
                    let n = normal[i];
                    dr -= n * n.dot(&dr);
                }
            }
            let len = dr.norm();
            if len > cap {
                dr *= cap / len;
            }
            dr
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::neighbours::NeighbourSearch;
    use crate::scene::lattice_points;

    /// The neighbour graph of `x` for `kernel`, and the volumes (dx²) and fluid flags of its
    /// particles, as `fickian_shift` takes them.
    fn fluid_at(
        x: &[SVector<f64, 2>],
        kernel: &Kernel,
        dx: f64,
    ) -> (NeighbourGraph<2>, Vec<f64>, Vec<bool>) {
        let graph = NeighbourSearch::new(kernel.support_radius())
            .unwrap()
            .build(x)
            .unwrap();
        (graph, vec![dx * dx; x.len()], vec![true; x.len()])
    }

    /// A lattice with one pair squeezed to 0.3 Δx in its middle: the shift pushes the pair
    /// apart, and Lind et al.'s anti-clumping weight (R = 0.2) pushes it apart harder — the
    /// plain ∇W of the Wendland kernel is small at 0.3 Δx (it vanishes at r → 0).
    #[test]
    fn anti_clumping_separates_a_close_pair_harder() {
        let dx = 0.01;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).unwrap();
        let mut x: Vec<SVector<f64, 2>> =
            lattice_points::<2>(SVector::from([0.5 * dx, 0.5 * dx]), dx, [11, 11]);
        // Particles 60 (5, 5) and 61 (6, 5) in lattice order: move 61 to 0.3 Δx right of 60.
        let (a, b) = (5 * 11 + 5, 5 * 11 + 6);
        assert!((x[b][0] - x[a][0] - dx).abs() < 1e-12 && x[b][1] == x[a][1]);
        x[b][0] = x[a][0] + 0.3 * dx;
        let (graph, volume, fluid) = fluid_at(&x, &kernel, dx);
        let moved = vec![SVector::zeros(); x.len()];
        let separation = |r: f64| {
            let s = Shifting {
                coefficient: 0.2,
                cap: 1.0,
                anti_clumping: r,
                ..Shifting::default()
            };
            let dr = fickian_shift(&graph, &kernel, &volume, &fluid, &moved, s, None);
            // Opening of the pair along x, and no motion across it (symmetry).
            assert!(dr[a][1].abs() < 1e-15 && dr[b][1].abs() < 1e-15);
            dr[b][0] - dr[a][0]
        };
        let (plain, weighted) = (separation(0.0), separation(0.2));
        assert!(plain > 0.0, "the plain shift closes the pair: {plain}");
        // The pair's own term carries 1 + R (W(0.3 Δx)/W(Δx))⁴ ≈ 4 (h = 1.5 Δx) and its nearest
        // lattice neighbours' terms, which close it, little more than 1 + R: the opening grows
        // several-fold (measured 6.0 ×).
        assert!(
            weighted > 3.0 * plain,
            "anti-clumping opens the pair by {weighted}, plain {plain}"
        );
    }

    /// The velocity-scaled form (Skillen et al. 2013) shifts a particle at rest by nothing and,
    /// for a uniform motion δx, by |δx|/h times the per-step form's shift.
    #[test]
    fn the_velocity_form_scales_with_the_motion_and_vanishes_at_rest() {
        let dx = 0.01;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).unwrap();
        // A lattice's edge: ∇C ≠ 0 there, so the per-step form moves the edge particles.
        let x: Vec<SVector<f64, 2>> =
            lattice_points::<2>(SVector::from([0.5 * dx, 0.5 * dx]), dx, [8, 8]);
        let (graph, volume, fluid) = fluid_at(&x, &kernel, dx);
        let n = x.len();
        let per_step = Shifting {
            cap: 10.0,
            ..Shifting::default()
        };
        let velocity = Shifting {
            form: ShiftingForm::Velocity,
            ..per_step
        };
        let still = vec![SVector::zeros(); n];
        let reference = fickian_shift(&graph, &kernel, &volume, &fluid, &still, per_step, None);
        assert!(reference.iter().any(|d| d.norm() > 1e-3 * dx));
        let at_rest = fickian_shift(&graph, &kernel, &volume, &fluid, &still, velocity, None);
        assert!(at_rest.iter().all(|d| d.norm() == 0.0));
        // A uniform motion leaves the relative positions, so ∇C, as they were.
        let motion = SVector::from([0.3 * dx, -0.4 * dx]);
        let moving = vec![motion; n];
        let shifted = fickian_shift(&graph, &kernel, &volume, &fluid, &moving, velocity, None);
        let ratio = motion.norm() / kernel.h();
        for (a, b) in shifted.iter().zip(&reference) {
            assert!(
                (a - b * ratio).norm() <= 1e-12 * dx,
                "{a} against {}",
                b * ratio
            );
        }
    }
}
