//! Sparse linear algebra for the implicit steps: a CSR matrix assembled from operator stencils,
//! and a preconditioned BiCGSTAB solve (faer's `matrix_free::bicgstab`).

mod amg;
mod krylov;
mod sparse;

pub use amg::Amg;
pub use krylov::{KrylovOptions, Preconditioner, SolveInfo, solve_bicgstab, solve_bicgstab_amg};
pub use sparse::CsrMatrix;
