//! Right-preconditioned BiCGSTAB (van der Vorst 1992; Jacobi or smoothed-aggregation AMG) for
//! the non-symmetric pressure Poisson system, via faer's `matrix_free::bicgstab` run sequentially over our parallel CSR product, so
//! that the iterates are bitwise the same for any thread count.

use super::{Amg, CsrMatrix};
use crate::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::matrix_free::bicgstab::{BicgError, BicgParams, bicgstab, bicgstab_scratch};
use faer::matrix_free::{IdentityPrecond, InitialGuessStatus, Precond};
use faer::{Col, Mat, Par};

/// Preconditioner of the Krylov solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preconditioner {
    /// The inverse diagonal.
    Jacobi,
    /// One smoothed-aggregation AMG V-cycle ([`super::Amg`]).
    Amg,
}

/// Stopping rule and preconditioner of the Krylov solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovOptions {
    /// The preconditioner.
    pub preconditioner: Preconditioner,
    /// Stop when ‖b − A x‖₂ ≤ `relative_tolerance` · ‖b‖₂.
    pub relative_tolerance: f64,
    /// Give up (an error) after this many iterations.
    pub max_iterations: usize,
    /// A caller that keeps one AMG hierarchy over a sequence of slowly changing matrices (the
    /// PPE of successive time steps) rebuilds it every this many solves and in between only
    /// puts the new matrix on its finest level ([`super::Amg::refresh_finest`]); 1 rebuilds
    /// every time.
    pub amg_rebuild_interval: usize,
}

impl Default for KrylovOptions {
    fn default() -> Self {
        KrylovOptions {
            preconditioner: Preconditioner::Amg,
            relative_tolerance: 1e-8,
            max_iterations: 2000,
            amg_rebuild_interval: 10,
        }
    }
}

/// How a solve went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveInfo {
    /// BiCGSTAB iterations.
    pub iterations: usize,
    /// ‖b − A x‖₂ / ‖b‖₂ at the end.
    pub relative_residual: f64,
}

/// Solves A x = b with BiCGSTAB preconditioned by the inverse diagonal of A (Jacobi) or an
/// aggregation-AMG V-cycle,
/// starting from the `x` passed in (warm start) and overwriting it with the solution.
///
/// Errors when a diagonal entry is zero or not finite, or when the residual has not reached the
/// tolerance within the iteration limit (the error names both).
pub fn solve_bicgstab(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    options: &KrylovOptions,
) -> Result<SolveInfo> {
    check_system(a, b, x)?;
    let diag = a.diagonal();
    match options.preconditioner {
        Preconditioner::Jacobi => {
            let inv_diag: Col<f64> = Col::from_fn(a.nrows(), |i| 1.0 / diag[i]);
            run_bicgstab(a, b, x, options, inv_diag.as_diagonal())
        }
        Preconditioner::Amg => run_bicgstab(a, b, x, options, &Amg::new(a)),
    }
}

/// [`solve_bicgstab`] with an AMG hierarchy the caller keeps (built for `a` or for a nearby
/// matrix of the same size, see [`KrylovOptions::amg_rebuild_interval`]); `options.preconditioner`
/// is not consulted.
pub fn solve_bicgstab_amg(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    options: &KrylovOptions,
    amg: &Amg,
) -> Result<SolveInfo> {
    check_system(a, b, x)?;
    run_bicgstab(a, b, x, options, amg)
}

/// Sizes match and the diagonal is non-zero and finite.
fn check_system(a: &CsrMatrix, b: &[f64], x: &[f64]) -> Result<()> {
    let n = a.nrows();
    if a.ncols() != n || b.len() != n || x.len() != n {
        return Err(Error::invalid(
            format!(
                "{}×{} system with {} right-hand side and {} unknown entries",
                n,
                a.ncols(),
                b.len(),
                x.len()
            ),
            "a square matrix with matching vectors",
        ));
    }
    let diag = a.diagonal();
    if let Some(i) = diag.iter().position(|d| !(d.is_finite() && *d != 0.0)) {
        return Err(Error::invalid(
            format!("diagonal entry {i} of the matrix = {}", diag[i]),
            "a non-zero finite diagonal (the preconditioners divide by it)",
        ));
    }
    Ok(())
}

fn run_bicgstab(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    options: &KrylovOptions,
    precond: impl Precond<f64> + Copy,
) -> Result<SolveInfo> {
    let n = a.nrows();
    let rhs = Mat::from_fn(n, 1, |i, _| b[i]);
    let mut sol = Mat::from_fn(n, 1, |i, _| x[i]);
    let params = BicgParams {
        // faer 0.24.4: `Zero` leaves the residual uninitialised (DEPENDENCIES.md); always pass
        // `MaybeNonZero`, which computes r = b − A x from the warm start.
        initial_guess: InitialGuessStatus::MaybeNonZero,
        abs_tolerance: 0.0,
        rel_tolerance: options.relative_tolerance,
        max_iters: options.max_iterations,
        ..Default::default()
    };
    // Right preconditioning (faer's second preconditioner argument): the iteration minimises
    // the true residual and needs about half the iterations of the left-preconditioned form
    // here (9 vs 20 on a cavity PPE).
    let identity = IdentityPrecond { dim: n };
    let mut buf = MemBuffer::new(bicgstab_scratch(identity, precond, a, 1, Par::Seq));
    let result = bicgstab(
        sol.as_mut(),
        identity,
        precond,
        a,
        rhs.as_ref(),
        params,
        |_| {},
        Par::Seq,
        MemStack::new(&mut buf),
    );
    match result {
        Ok(info) => {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = sol[(i, 0)];
            }
            Ok(SolveInfo {
                iterations: info.iter_count,
                relative_residual: info.rel_residual,
            })
        }
        Err(BicgError::NoConvergence { rel_residual, .. }) => Err(Error::NoConvergence {
            iterations: options.max_iterations,
            relative_residual: rel_residual,
            tolerance: options.relative_tolerance,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 5-point Laplacian on an m × m grid with Dirichlet boundaries, plus `skew` times a
    /// central-difference advection term (non-symmetric when skew ≠ 0).
    fn poisson(m: usize, skew: f64) -> CsrMatrix {
        let n = m * m;
        let mut a = CsrMatrix::with_columns(n);
        for j in 0..m {
            for i in 0..m {
                let k = j * m + i;
                let mut row = vec![(k, 4.0)];
                if i > 0 {
                    row.push((k - 1, -1.0 - skew));
                }
                if i + 1 < m {
                    row.push((k + 1, -1.0 + skew));
                }
                if j > 0 {
                    row.push((k - m, -1.0));
                }
                if j + 1 < m {
                    row.push((k + m, -1.0));
                }
                a.push_row(row);
            }
        }
        a
    }

    #[test]
    fn bicgstab_solves_symmetric_and_nonsymmetric_systems_to_the_tolerance() {
        for skew in [0.0, 0.4] {
            let a = poisson(30, skew);
            let exact: Vec<f64> = (0..a.nrows()).map(|k| ((k as f64) * 0.37).sin()).collect();
            let mut b = vec![0.0; a.nrows()];
            a.mul_vec(&exact, &mut b);
            let mut x = vec![0.0; a.nrows()];
            let opts = KrylovOptions {
                relative_tolerance: 1e-10,
                max_iterations: 1000,
                ..Default::default()
            };
            let info = solve_bicgstab(&a, &b, &mut x, &opts).unwrap();
            let mut r = vec![0.0; a.nrows()];
            a.mul_vec(&x, &mut r);
            let res: f64 = r
                .iter()
                .zip(&b)
                .map(|(p, q)| (p - q).powi(2))
                .sum::<f64>()
                .sqrt();
            let bn: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(res <= 1e-10 * bn * 1.01, "skew {skew}: residual {res:e}");
            assert!(info.relative_residual <= 1e-10);
            let err = x
                .iter()
                .zip(&exact)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-7, "skew {skew}: error {err:e}");
        }
    }

    #[test]
    fn amg_preconditioning_needs_a_quarter_of_the_jacobi_iterations_or_fewer() {
        let iterations = |m: usize, pc: Preconditioner| {
            let a = poisson(m, 0.2);
            let exact: Vec<f64> = (0..a.nrows()).map(|k| ((k as f64) * 0.011).sin()).collect();
            let mut b = vec![0.0; a.nrows()];
            a.mul_vec(&exact, &mut b);
            let mut x = vec![0.0; a.nrows()];
            let opts = KrylovOptions {
                relative_tolerance: 1e-8,
                max_iterations: 5000,
                preconditioner: pc,
                ..Default::default()
            };
            solve_bicgstab(&a, &b, &mut x, &opts).unwrap().iterations
        };
        let (j50, j100) = (
            iterations(50, Preconditioner::Jacobi),
            iterations(100, Preconditioner::Jacobi),
        );
        let (a50, a100) = (
            iterations(50, Preconditioner::Amg),
            iterations(100, Preconditioner::Amg),
        );
        // One V-cycle per iteration cuts the iterations several-fold at both sizes (plain
        // aggregation is not fully scalable: both counts still grow with the grid).
        assert!(a50 * 4 < j50, "AMG {a50} vs Jacobi {j50} iterations at 50²");
        assert!(
            a100 * 4 < j100,
            "AMG {a100} vs Jacobi {j100} iterations at 100²"
        );
    }

    #[test]
    fn warm_start_from_the_solution_needs_no_iterations() {
        let a = poisson(20, 0.1);
        let exact: Vec<f64> = (0..a.nrows()).map(|k| (k % 7) as f64).collect();
        let mut b = vec![0.0; a.nrows()];
        a.mul_vec(&exact, &mut b);
        let mut x = exact.clone();
        let info = solve_bicgstab(&a, &b, &mut x, &KrylovOptions::default()).unwrap();
        assert_eq!(info.iterations, 0);
    }

    #[test]
    fn non_convergence_is_an_error_naming_the_residual_and_iterations() {
        let a = poisson(40, 0.0);
        let b = vec![1.0; a.nrows()];
        let mut x = vec![0.0; a.nrows()];
        let opts = KrylovOptions {
            relative_tolerance: 1e-12,
            max_iterations: 3,
            preconditioner: Preconditioner::Jacobi,
            ..Default::default()
        };
        let e = solve_bicgstab(&a, &b, &mut x, &opts).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, Error::NoConvergence { iterations: 3, .. }),
            "{msg}"
        );
        assert!(msg.contains("3 iterations"), "{msg}");
    }

    #[test]
    fn zero_diagonal_is_reported() {
        let mut a = CsrMatrix::with_columns(2);
        a.push_row([(1, 1.0)]);
        a.push_row([(0, 1.0), (1, 1.0)]);
        let mut x = vec![0.0; 2];
        assert!(solve_bicgstab(&a, &[1.0, 1.0], &mut x, &KrylovOptions::default()).is_err());
    }

    #[test]
    fn solve_is_bitwise_the_same_for_one_and_two_threads() {
        let a = poisson(60, 0.3);
        let b: Vec<f64> = (0..a.nrows())
            .map(|k| ((k * 13 % 17) as f64).cos())
            .collect();
        let run = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| {
                    let mut x = vec![0.0; a.nrows()];
                    solve_bicgstab(&a, &b, &mut x, &KrylovOptions::default()).unwrap();
                    x
                })
        };
        assert_eq!(run(1), run(2));
    }
}
