//! An aggregation algebraic-multigrid V-cycle used as the preconditioner of BiCGSTAB
//! (plain aggregation with piecewise-constant prolongation and Galerkin coarse operators,
//! Vaněk, Mandel & Brezina 1996 without the prolongator smoothing; symmetric Gauss–Seidel
//! smoothing and an over-corrected coarse correction).
//!
//! Setup and cycle run sequentially or over fixed row chunks, so the result does not depend on
//! the thread count.

use super::CsrMatrix;
use super::sparse::apply_by_columns;
use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::{LinOp, Precond};
use faer::{MatMut, MatRef, Par};
use nalgebra::{DMatrix, DVector};

/// Connections with |a_ij| ≥ θ · max_k |a_ik| are strong (they decide the aggregates).
const STRENGTH: f64 = 0.25;
/// Stop coarsening at this many unknowns and solve directly.
const COARSEST: usize = 200;
/// Damping of the Jacobi smoother.
const OMEGA: f64 = 0.7;
/// Gauss–Seidel sweeps before (forward) and after (backward) the coarse correction.
const SWEEPS: usize = 1;
/// Scaling of the piecewise-constant coarse correction, which underestimates smooth errors
/// (Blaheta 1986; Vaněk et al. 1996 discuss over-correction for plain aggregation).
const OVER_CORRECTION: f64 = 1.8;
/// Largest number of levels.
const MAX_LEVELS: usize = 12;

#[derive(Debug, Clone)]
struct Level {
    a: CsrMatrix,
    inv_diag: Vec<f64>,
    /// Aggregate (coarse unknown) of every fine unknown of this level.
    aggregate: Vec<u32>,
    n_coarse: usize,
}

/// The multigrid hierarchy of one matrix.
#[derive(Debug, Clone)]
pub struct Amg {
    levels: Vec<Level>,
    coarsest: CsrMatrix,
    coarse_lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
    coarse_inv_diag: Vec<f64>,
}

/// Greedy aggregation of the strong-connection graph (deterministic, in index order).
fn aggregate(a: &CsrMatrix) -> (Vec<u32>, usize) {
    let n = a.nrows();
    const NONE: u32 = u32::MAX;
    let strong: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            let max = a
                .row(i)
                .filter(|&(c, _)| c != i)
                .map(|(_, v)| v.abs())
                .fold(0.0, f64::max);
            a.row(i)
                .filter(|&(c, v)| c != i && max > 0.0 && v.abs() >= STRENGTH * max)
                .map(|(c, _)| c)
                .collect()
        })
        .collect();
    let mut agg = vec![NONE; n];
    let mut count = 0u32;
    // Pass 1: a node whose strong neighbours are all free seeds an aggregate with them.
    for i in 0..n {
        if agg[i] == NONE && strong[i].iter().all(|&j| agg[j] == NONE) {
            agg[i] = count;
            for &j in &strong[i] {
                agg[j] = count;
            }
            count += 1;
        }
    }
    // Pass 2: free nodes join the aggregate of a strong neighbour.
    let snapshot = agg.clone();
    for i in 0..n {
        if agg[i] == NONE {
            if let Some(&j) = strong[i].iter().find(|&&j| snapshot[j] != NONE) {
                agg[i] = snapshot[j];
            }
        }
    }
    // Pass 3: what is left becomes singletons.
    for a in agg.iter_mut() {
        if *a == NONE {
            *a = count;
            count += 1;
        }
    }
    (agg, count as usize)
}

/// Galerkin coarse operator Pᵀ A P for piecewise-constant P.
fn coarsen(a: &CsrMatrix, agg: &[u32], nc: usize) -> CsrMatrix {
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); nc];
    for (i, &g) in agg.iter().enumerate() {
        members[g as usize].push(i);
    }
    let mut out = CsrMatrix::with_columns(nc);
    let mut acc = vec![0.0; nc];
    let mut touched: Vec<usize> = Vec::new();
    for rows in &members {
        for &i in rows {
            for (c, v) in a.row(i) {
                let g = agg[c] as usize;
                if acc[g] == 0.0 && !touched.contains(&g) {
                    touched.push(g);
                }
                acc[g] += v;
            }
        }
        touched.sort_unstable();
        out.push_row(touched.iter().map(|&g| (g, acc[g])));
        for &g in &touched {
            acc[g] = 0.0;
        }
        touched.clear();
    }
    out
}

fn inverse_diagonal(a: &CsrMatrix) -> Vec<f64> {
    a.diagonal()
        .into_iter()
        .map(|d| {
            if d != 0.0 && d.is_finite() {
                1.0 / d
            } else {
                0.0
            }
        })
        .collect()
}

impl Amg {
    /// Builds the hierarchy for `a`.
    pub fn new(a: &CsrMatrix) -> Amg {
        let mut levels = Vec::new();
        let mut current = a.clone();
        while current.nrows() > COARSEST && levels.len() < MAX_LEVELS {
            let (aggregate, n_coarse) = aggregate(&current);
            if n_coarse * 10 > current.nrows() * 9 {
                break; // no real coarsening any more
            }
            let coarse = coarsen(&current, &aggregate, n_coarse);
            levels.push(Level {
                inv_diag: inverse_diagonal(&current),
                a: current,
                aggregate,
                n_coarse,
            });
            current = coarse;
        }
        let n = current.nrows();
        // The coarsest system keeps the fine operator's near null space (an enclosed flow's
        // constant pressure): a small diagonal shift makes the direct solve regular, which is
        // harmless in a preconditioner.
        let mut dense = DMatrix::<f64>::zeros(n, n);
        for (r, c, v) in current.triplets() {
            dense[(r, c)] += v;
        }
        let mean_diag = (0..n).map(|i| dense[(i, i)].abs()).sum::<f64>() / n.max(1) as f64;
        for i in 0..n {
            let s = if dense[(i, i)] < 0.0 { -1.0 } else { 1.0 };
            dense[(i, i)] += s * 1e-6 * mean_diag;
        }
        let coarse_lu = (n <= 4 * COARSEST).then(|| dense.lu());
        Amg {
            coarse_inv_diag: inverse_diagonal(&current),
            coarsest: current,
            levels,
            coarse_lu,
        }
    }

    /// Number of levels including the coarsest.
    pub fn levels(&self) -> usize {
        self.levels.len() + 1
    }

    /// z ≈ A⁻¹ r by one V-cycle from z = 0.
    pub fn v_cycle(&self, r: &[f64], z: &mut [f64]) {
        self.cycle(0, r, z);
    }

    fn cycle(&self, level: usize, r: &[f64], z: &mut [f64]) {
        if level == self.levels.len() {
            match &self.coarse_lu {
                Some(lu) => {
                    let sol = lu.solve(&DVector::from_column_slice(r));
                    match sol {
                        Some(s) => z.copy_from_slice(s.as_slice()),
                        None => jacobi(&self.coarsest, &self.coarse_inv_diag, r, z, 20, true),
                    }
                }
                None => jacobi(&self.coarsest, &self.coarse_inv_diag, r, z, 20, true),
            }
            return;
        }
        let l = &self.levels[level];
        let n = l.a.nrows();
        z.iter_mut().for_each(|v| *v = 0.0);
        for _ in 0..SWEEPS {
            gauss_seidel(&l.a, &l.inv_diag, r, z, false);
        }
        // Restrict the residual: r_c = Pᵀ (r − A z).
        let mut az = vec![0.0; n];
        l.a.mul_vec(z, &mut az);
        let mut rc = vec![0.0; l.n_coarse];
        for i in 0..n {
            rc[l.aggregate[i] as usize] += r[i] - az[i];
        }
        let mut zc = vec![0.0; l.n_coarse];
        self.cycle(level + 1, &rc, &mut zc);
        for i in 0..n {
            z[i] += OVER_CORRECTION * zc[l.aggregate[i] as usize];
        }
        for _ in 0..SWEEPS {
            gauss_seidel(&l.a, &l.inv_diag, r, z, true);
        }
    }
}

/// One Gauss–Seidel sweep on A z = r, forward or backward (sequential, so deterministic).
fn gauss_seidel(a: &CsrMatrix, inv_diag: &[f64], r: &[f64], z: &mut [f64], backward: bool) {
    let n = a.nrows();
    let mut step = |i: usize| {
        let mut s = r[i];
        for (c, v) in a.row(i) {
            s -= v * z[c];
        }
        z[i] += s * inv_diag[i];
    };
    if backward {
        (0..n).rev().for_each(&mut step);
    } else {
        (0..n).for_each(&mut step);
    }
}

/// `sweeps` damped-Jacobi sweeps on A z = r; `from_zero` starts from z = 0.
fn jacobi(
    a: &CsrMatrix,
    inv_diag: &[f64],
    r: &[f64],
    z: &mut [f64],
    sweeps: usize,
    from_zero: bool,
) {
    let n = a.nrows();
    let mut az = vec![0.0; n];
    for s in 0..sweeps {
        if s == 0 && from_zero {
            for i in 0..n {
                z[i] = OMEGA * inv_diag[i] * r[i];
            }
            continue;
        }
        a.mul_vec(z, &mut az);
        for i in 0..n {
            z[i] += OMEGA * inv_diag[i] * (r[i] - az[i]);
        }
    }
}

impl LinOp<f64> for Amg {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }

    fn nrows(&self) -> usize {
        self.levels
            .first()
            .map_or(self.coarsest.nrows(), |l| l.a.nrows())
    }

    fn ncols(&self) -> usize {
        LinOp::nrows(self)
    }

    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _stack: &mut MemStack) {
        apply_by_columns(out, rhs, LinOp::nrows(self), |r, z| self.v_cycle(r, z));
    }

    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        self.apply(out, rhs, par, stack)
    }
}

impl Precond<f64> for Amg {}
