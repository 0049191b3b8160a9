//! Free-surface detection for the ISPH step (NOTES §1.5): which fluid particles sit on a free
//! surface, where the PPE row is replaced by the Dirichlet condition p = 0, and which sit next
//! to it, where shifting is restricted to the tangential direction (NOTES §3.3).

use crate::kernel::Kernel;
use crate::neighbours::NeighbourGraph;
use nalgebra::SVector;
use rayon::prelude::*;

/// The test that marks a fluid particle as a free-surface particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfaceCriterion {
    /// Kernel sum (number density) at the predicted positions below a fraction of full:
    /// Σ_j V_j W(x*_i − x*_j) < `threshold` (≈ 1 inside the fluid and next to walls, ≈ ½ on a
    /// flat surface). The density criterion ρ*_i < β ρ₀ of Shao & Lo (2003) (β = 0.99), PySPH
    /// (0.98) and MPS codes (0.97 on the number density; Koshizuka & Oka 1996), NOTES §1.5.
    KernelSum {
        /// The fraction β of a full support.
        threshold: f64,
    },
    /// Divergence of position below a threshold: ∇·r_i = −Σ_j V_j x_ij·∇_iW_ij < `threshold`
    /// (= D inside the fluid; Lee et al. 2008 and Lind et al. 2012 use 1.5 in 2D, 2.4–2.75 in
    /// 3D), NOTES §1.5.
    PositionDivergence {
        /// The threshold on ∇·r.
        threshold: f64,
    },
}

impl SurfaceCriterion {
    /// The criterion's name in case files: `kernel_sum` or `position_divergence`.
    pub fn name(&self) -> &'static str {
        match self {
            SurfaceCriterion::KernelSum { .. } => "kernel_sum",
            SurfaceCriterion::PositionDivergence { .. } => "position_divergence",
        }
    }

    /// The criterion's threshold.
    pub fn threshold(&self) -> f64 {
        match *self {
            SurfaceCriterion::KernelSum { threshold }
            | SurfaceCriterion::PositionDivergence { threshold } => threshold,
        }
    }
}

/// Free-surface treatment of the ISPH step: detection each step, p = 0 on the surface
/// particles (NOTES §1.5), tangential-only shifting on and next to the surface (NOTES §3.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSurface {
    /// How surface particles are detected.
    pub criterion: SurfaceCriterion,
    /// Also mark a particle the criterion finds inside as a surface particle when the region
    /// just beyond it along its outward normal holds no particle (the "umbrella" scan of
    /// Marrone et al. 2010, see [`scan_region_is_empty`]). The kernel sum counts clustered
    /// particles as filled space: a column of particles squeezed against a wall, one wide with
    /// air beside it, reaches a full kernel sum and lost its Dirichlet rows (their neighbours'
    /// PPE rows then took the pressure of a pocket, 10³ × hydrostatic, and shot the column up
    /// the wall in the granular collapses). Off by default.
    pub scan: bool,
    /// With the kernel-sum criterion, a lower threshold for the fluid particles that were
    /// inside the fluid in the last step with no surface particle in their support (and for
    /// every particle of the initial arrangement): such a particle becomes a surface particle
    /// when its kernel sum falls below this one, or when the scan (if on) finds the region
    /// beyond it empty. A hysteresis: water next to a
    /// body deep under the surface is a little sparse (its particles do not sit on the body's
    /// lattice), with kernel sums between 0.85 and 0.95, and at the plain threshold it blinked
    /// to p = 0, 0.12 m under the surface; the pressure rang each time it filled in again and
    /// launched a body resting on the floor (see `validate::rigid_fluid::SURFACE_KEEP_INSIDE`).
    /// A surface particle still needs the full threshold to become inside again, so the
    /// closing of the surface over an entering body is unchanged, and so is the surface band
    /// (a floating box's draft moved from +0.01 % to +3.6 % when the band's particles kept
    /// their flags by the lower threshold too). `None` (the default): one threshold for all.
    pub keep_inside: Option<f64>,
}

impl FreeSurface {
    /// The kernel-sum criterion with threshold 0.9 (a flat surface gives ≈ 0.5, a particle
    /// one spacing below it ≈ 0.8 for Wendland C2 at h = 1.5Δx, a full support ≈ 1).
    pub fn kernel_sum(threshold: f64) -> Self {
        FreeSurface {
            criterion: SurfaceCriterion::KernelSum { threshold },
            scan: false,
            keep_inside: None,
        }
    }

    /// The divergence-of-position criterion with the given threshold (1.5 in 2D, 2.4 in 3D).
    pub fn position_divergence(threshold: f64) -> Self {
        FreeSurface {
            criterion: SurfaceCriterion::PositionDivergence { threshold },
            scan: false,
            keep_inside: None,
        }
    }

    /// Checks the threshold is in its range: (0, 1) for the kernel sum, (0, D) for ∇·r; and
    /// [`FreeSurface::keep_inside`] in (0, threshold], with the kernel-sum criterion only.
    pub(crate) fn validate(&self, dim: usize) -> crate::Result<()> {
        if let Some(k) = self.keep_inside {
            let kernel_sum = matches!(self.criterion, SurfaceCriterion::KernelSum { .. });
            if !(kernel_sum && k.is_finite() && k > 0.0 && k <= self.criterion.threshold()) {
                return Err(crate::Error::invalid(
                    format!(
                        "free-surface keep-inside threshold {k} with the {} criterion",
                        self.criterion.name()
                    ),
                    "the kernel-sum criterion and a threshold in (0, its threshold]",
                ));
            }
        }
        let t = self.criterion.threshold();
        let hi = match self.criterion {
            SurfaceCriterion::KernelSum { .. } => 1.0,
            SurfaceCriterion::PositionDivergence { .. } => dim as f64,
        };
        if !(t.is_finite() && t > 0.0 && t < hi) {
            return Err(crate::Error::invalid(
                format!("free-surface {} threshold {t}", self.criterion.name()),
                format!("a threshold in (0, {hi})"),
            ));
        }
        Ok(())
    }
}

/// The free-surface flag of every particle (walls never): `kernel_sum[i]` = Σ_j V_j W_ij at the
/// predicted positions, the divergence of position from `graph` and `volume`. A fluid particle
/// with no fluid neighbour is a droplet and always a surface particle, whatever the criterion
/// says: in a concave corner of a wall or body the wall particles fill its support, and as an
/// inside particle its PPE row and those of the walls around it (which extrapolate its pressure
/// alone) formed an all-Neumann block of one particle whose pressure was set by the null-space
/// shift — 2.7 MPa in a step on a particle caught in the notch of the falling L at D/Δx = 20,
/// which threw the body off the floor. `previous` holds the last step's flags (empty before
/// the first step: every particle counts as inside), for [`FreeSurface::keep_inside`].
pub(crate) fn detect_surface<const D: usize>(
    fs: &FreeSurface,
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
    volume: &[f64],
    is_fluid: &[bool],
    kernel_sum: &[f64],
    previous: &[bool],
) -> Vec<bool> {
    (0..graph.len())
        .into_par_iter()
        .map(|i| {
            if !is_fluid[i] {
                return false;
            }
            let flagged = match fs.criterion {
                SurfaceCriterion::KernelSum { threshold } => {
                    // The lower threshold for a particle inside in the last step and away
                    // from its surface: neither it nor a neighbour was a surface particle
                    // (scanned only below the full threshold, where the two can differ).
                    let was_surface = |j: usize| previous.get(j).copied().unwrap_or(false);
                    let away_from_last_surface = || {
                        !was_surface(i)
                            && !graph
                                .neighbours_of(i)
                                .iter()
                                .any(|&j| was_surface(j as usize))
                    };
                    kernel_sum[i] < threshold
                        && match fs.keep_inside {
                            Some(low) if away_from_last_surface() => kernel_sum[i] < low,
                            _ => true,
                        }
                }
                SurfaceCriterion::PositionDivergence { threshold } => {
                    position_divergence(graph, kernel, volume, i) < threshold
                }
            };
            // A droplet (no fluid neighbour) is always on the surface; the test and the scan
            // run only for particles the criterion left inside.
            let droplet = || !graph.neighbours_of(i).iter().any(|&j| is_fluid[j as usize]);
            flagged || droplet() || (fs.scan && scan_region_is_empty(graph, kernel, volume, i))
        })
        .collect()
}

/// Marrone et al.'s (2010, J. Comput. Phys. 229, 3652, §2.2) scan of particle i: with the
/// outward normal n (see [`surface_normal`]; walls count as filled space) and the point
/// T = x_i + h n one smoothing length beyond the particle, no neighbour (fluid or wall) j lies in
/// the umbrella-shaped region: |x_j − T| < h for |x_j − x_i| ≥ √2 h, and
/// |n·(x_j − T)| + |(x_j − T)_t| < h (its part tangential to n) for |x_j − x_i| < √2 h. A
/// particle without a normal (a full, symmetric support, or an isolated one) is not marked here.
pub(crate) fn scan_region_is_empty<const D: usize>(
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
    volume: &[f64],
    i: usize,
) -> bool {
    let n = surface_normal(graph, kernel, volume, i);
    if n.norm_squared() == 0.0 || graph.neighbours_of(i).is_empty() {
        return false;
    }
    let h = kernel.h();
    let near = std::f64::consts::SQRT_2 * h;
    let tip = n * h;
    !graph.displacements_of(i).iter().any(|d| {
        let y = d - tip;
        if d.norm() >= near {
            y.norm() < h
        } else {
            let normal = n.dot(&y);
            normal.abs() + (y - n * normal).norm() < h
        }
    })
}

/// ∇·r_i = −Σ_j V_j x_ij·∇_iW_ij, x_ij = x_i − x_j (= D for a full, uniform support).
pub(crate) fn position_divergence<const D: usize>(
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
    volume: &[f64],
    i: usize,
) -> f64 {
    let mut div = 0.0;
    for (&j, d) in graph.neighbours_of(i).iter().zip(graph.displacements_of(i)) {
        // d = x_j − x_i, so x_ij = −d and ∇_iW_ij = kernel.gradient(x_ij).
        let xij = -d;
        div -= volume[j as usize] * xij.dot(&kernel.gradient(&xij, d.norm()));
    }
    div
}

/// The particles whose shift is made tangential: the surface particles and every fluid
/// particle with a surface particle within its kernel support.
pub(crate) fn surface_band<const D: usize>(
    graph: &NeighbourGraph<D>,
    is_fluid: &[bool],
    surface: &[bool],
) -> Vec<bool> {
    (0..graph.len())
        .into_par_iter()
        .map(|i| {
            is_fluid[i]
                && (surface[i] || graph.neighbours_of(i).iter().any(|&j| surface[j as usize]))
        })
        .collect()
}

/// The outward unit normal of the fluid at particle i, n_i = −∇C_i/|∇C_i| with
/// ∇C_i = Σ_j V_j ∇_iW_ij over fluid and wall neighbours (walls count as filled space, so the
/// normal is that of the free surface also at a wall); zero where ∇C_i vanishes.
pub(crate) fn surface_normal<const D: usize>(
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
    volume: &[f64],
    i: usize,
) -> SVector<f64, D> {
    let mut grad_c = SVector::<f64, D>::zeros();
    for (&j, d) in graph.neighbours_of(i).iter().zip(graph.displacements_of(i)) {
        grad_c += kernel.gradient(&(-d), d.norm()) * volume[j as usize];
    }
    let len = grad_c.norm();
    if len > 0.0 {
        -grad_c / len
    } else {
        SVector::zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::FreeSurface;

    /// `keep_inside` is a kernel-sum threshold no higher than the criterion's own.
    #[test]
    fn keep_inside_must_lie_under_the_kernel_sum_threshold() {
        let with = |fs: FreeSurface, k: f64| FreeSurface {
            keep_inside: Some(k),
            ..fs
        };
        for (k, valid) in [
            (0.75, true),
            (0.95, true),
            (0.99, false),
            (0.0, false),
            (f64::NAN, false),
        ] {
            let r = with(FreeSurface::kernel_sum(0.95), k).validate(2);
            assert_eq!(
                r.is_ok(),
                valid,
                "keep_inside {k} under threshold 0.95: {r:?}"
            );
        }
        let err = with(FreeSurface::position_divergence(1.5), 0.75)
            .validate(2)
            .unwrap_err()
            .to_string();
        assert!(err.contains("keep-inside"), "{err}");
    }
}
