//! The pressure force's response to the velocity of the wall particles: the linearisation of
//! the last step's projection with respect to the wall velocity U_w, from which a coupled rigid
//! body gets its added mass.
//!
//! The velocity of a wall particle enters the pressure Poisson system only through its row's
//! Neumann condition ∂p/∂n = (ρ₀/Δt)(u* − U_w)·n (`fluid/ppe.rs`), so a change δU_w of the
//! wall velocities changes the right-hand side by
//! δb_w = −ρ₀ Σ_f ŵ_wf ((δU_w·n)/Δt) ((x_w − x_f)·n) on the wall rows (ŵ the Shepard-normalised
//! kernel over w's fluid neighbours f) and nowhere else, and the pressure by δp = A⁻¹ δb with
//! the step's matrix A. The force on a body's particle a is the pair sum
//! f_a = Σ_i V_i V_a (p_i + p_a) ∇_i W_ia, so its change is the same sum over δp. The body's
//! predicted positions also enter ρ* (the α term of the right-hand side); with α = 0.01 that
//! part is two orders smaller and is left out. With the pairwise wall pressure the body's force
//! also sees U_w directly, through each fluid neighbour's extrapolation
//! p_i + (ρ₀/Δt)((u*_i − Ū_i)·n̄_i)((x_a − x_i)·n̄_i) (`Isph::body_particle_forces`); that term is
//! left out too (with it the falling cylinder's trajectory at D/Δx = 10 did not change).
//!
//! For a rigid velocity field δU (a unit translation or rotation of one body) the change of the
//! body's force and torque is −C δU with C ∝ 1/Δt, and M_a = C Δt is the body's added-mass
//! matrix as the discrete scheme sees it: the fluid's reaction to the body's acceleration
//! a = δU/Δt over one step. Far from walls it is the potential-flow added mass (ρ π R² for a
//! circle in 2D; `tests/added_mass.rs`); in the water film under a body landing on a wall it
//! grows like 1/gap (the squeeze film, ρ L³/(12 h) per unit depth for a flat face of length L
//! at gap h), far above the body's own mass.

use super::Isph;
use crate::fluid::ppe::wall_row_average;
use crate::kernel::Kernel;
use crate::linalg::{KrylovOptions, Preconditioner, solve_bicgstab, solve_bicgstab_amg};
use crate::neighbours::NeighbourGraph;
use crate::scene::{NO_BODY, ParticleKind};
use crate::{Error, Result};
use nalgebra::SVector;
use rayon::prelude::*;

/// The relative tolerance of the response solves: the added mass is wanted to a per cent, not
/// to the projection's 10⁻⁸.
const RESPONSE_TOLERANCE: f64 = 1e-3;

impl<const D: usize> Isph<D> {
    /// The change of the fluid's pressure force on each body particle (wall particles with a
    /// body id; zero elsewhere) if the wall velocities of the last step had been larger by
    /// `du` (one entry per particle; only wall entries are read), with `dt` the last step's
    /// time step: the linear response δf = −C δU of the module notes, from one solve with the
    /// last step's PPE matrix and preconditioner. Must be called after a step and before
    /// particles are added or removed (the matrix and the neighbour graph are the step's).
    pub fn wall_velocity_response(
        &self,
        du: &[SVector<f64, D>],
        dt: f64,
    ) -> Result<Vec<SVector<f64, D>>> {
        let p = &self.particles;
        let n = p.len();
        let graph = &self.graph;
        if du.len() != n || graph.len() != n || self.matrix.nrows() != n || self.steps == 0 {
            return Err(Error::invalid(
                format!(
                    "a wall-velocity response for {} velocities, {} particles, a graph of {} and a PPE of {} rows after {} steps",
                    du.len(),
                    n,
                    graph.len(),
                    self.matrix.nrows(),
                    self.steps
                ),
                "one velocity per particle, after a step that left the particles as they were",
            ));
        }
        if dt <= 0.0 || !dt.is_finite() {
            return Err(Error::invalid(
                format!("the time step {dt} of a wall-velocity response"),
                "the last step's time step (> 0)",
            ));
        }
        let rest = super::rest_densities(p, &self.options);
        let is_fluid: Vec<bool> = p.kind.iter().map(|k| *k == ParticleKind::Fluid).collect();
        let kernel = &self.kernel;
        let rhs: Vec<f64> = (0..n)
            .into_par_iter()
            .map(|i| {
                let nw = self.wall_normal[i];
                if is_fluid[i] || nw.norm_squared() == 0.0 || du[i].norm_squared() == 0.0 {
                    return 0.0;
                }
                wall_row_average(graph, kernel, &is_fluid, &rest, i, |_, d| {
                    (-du[i].dot(&nw) / dt) * (-d).dot(&nw)
                })
            })
            .collect();
        let mut dp = vec![0.0; n];
        if rhs.iter().any(|&b| b != 0.0) {
            let krylov = KrylovOptions {
                relative_tolerance: RESPONSE_TOLERANCE,
                ..self.options.krylov
            };
            let amg_solve = match (&self.amg, krylov.preconditioner) {
                (Some((amg, _, _)), Preconditioner::Amg) => Some(solve_bicgstab_amg(
                    &self.matrix,
                    &rhs,
                    &mut dp,
                    &krylov,
                    amg,
                )),
                _ => None,
            };
            // BiCGSTAB–AMG made no progress at all (relative residual 1 after 2 000
            // iterations) on one such right-hand side in the dam break carrying bodies, as a
            // body entered the water: then, and without a hierarchy, Jacobi.
            if !matches!(amg_solve, Some(Ok(_))) {
                dp.iter_mut().for_each(|x| *x = 0.0);
                let jacobi = KrylovOptions {
                    preconditioner: Preconditioner::Jacobi,
                    ..krylov
                };
                solve_bicgstab(&self.matrix, &rhs, &mut dp, &jacobi)?;
            }
        }
        let volume: Vec<f64> = p.mass.iter().zip(&rest).map(|(m, r)| m / r).collect();
        Ok((0..n)
            .into_par_iter()
            .map(|a| {
                if is_fluid[a] || p.body[a] == NO_BODY {
                    SVector::zeros()
                } else {
                    pressure_pair_force(graph, kernel, &is_fluid, &volume, &dp, a, |_, _| dp[a])
                }
            })
            .collect())
    }
}

/// The pressure part of the fluid's pair force on wall particle `a`,
/// f_a = Σ_i V_i V_a (p_i + p_a⁽ⁱ⁾) ∇_i W_ia over its fluid neighbours i (the force the
/// symmetric pressure term of the momentum equation puts on the wall particle, so that the
/// fluid's and the body's momenta balance), with p_a⁽ⁱ⁾ = `seen(i, x_a − x_i)` the wall
/// particle's pressure as fluid neighbour i sees it: p_a itself, or with the pairwise wall
/// pressure of the corrector ([`super::WallPressure::Pairwise`]) the pressure that i's own
/// Neumann condition put on it.
pub(super) fn pressure_pair_force<const D: usize>(
    graph: &NeighbourGraph<D>,
    kernel: &Kernel,
    is_fluid: &[bool],
    volume: &[f64],
    pressure: &[f64],
    a: usize,
    seen: impl Fn(usize, &SVector<f64, D>) -> f64,
) -> SVector<f64, D> {
    let mut f = SVector::<f64, D>::zeros();
    for (&i, d) in graph.neighbours_of(a).iter().zip(graph.displacements_of(a)) {
        let i = i as usize;
        // d = x_i − x_a; ∇_i W_ia = W'(r) (x_i − x_a)/r.
        let r = d.norm();
        if is_fluid[i] && r > 0.0 {
            f += kernel.gradient(d, r) * (volume[i] * volume[a] * (pressure[i] + seen(i, &-d)));
        }
    }
    f
}
