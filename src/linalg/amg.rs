//! A smoothed-aggregation algebraic-multigrid V-cycle used as the preconditioner of BiCGSTAB
//! (Vaněk, Mandel & Brezina 1996): greedy aggregation of the strong-connection graph, the
//! piecewise-constant tentative prolongator smoothed by one damped-Jacobi step of the filtered
//! matrix, P = (I − ω D⁻¹ A_F) P̂, Galerkin coarse operators Pᵀ A P, and symmetric
//! Gauss–Seidel smoothing.
//!
//! Setup and cycle run sequentially or over fixed row chunks, so the result does not depend on
//! the thread count.

use super::CsrMatrix;
use super::sparse::{apply_by_columns, row_dot};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::{LinOp, Precond};
use faer::sparse::linalg::lu::{LuRef, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, MatRef, Par};
use nalgebra::{DMatrix, DVector};

/// Connections with |a_ij| ≥ θ · max_k |a_ik| are strong (they decide the aggregates).
const STRENGTH: f64 = 0.25;
/// Stop coarsening at this many unknowns and solve directly.
const COARSEST: usize = 200;
/// Damping of the Jacobi iteration on the coarsest level where its LU factorisation fails.
const OMEGA: f64 = 0.7;
/// Gauss–Seidel sweeps before (forward) and after (backward) the coarse correction.
const SWEEPS: usize = 1;
/// Prolongator smoothing ω = SMOOTHING / ρ(D⁻¹A_F), with ρ bounded by Gershgorin's theorem
/// (Vaněk et al. 1996 use 4/3 with the spectral radius itself).
const SMOOTHING: f64 = 4.0 / 3.0;
/// Largest number of levels.
const MAX_LEVELS: usize = 12;

#[derive(Debug, Clone)]
struct Level {
    a: CsrMatrix,
    inv_diag: Vec<f64>,
    /// The smoothed prolongator P (fine rows × coarse columns).
    p: CsrMatrix,
    /// Its transpose, the restriction.
    pt: CsrMatrix,
}

/// The multigrid hierarchy of one matrix.
#[derive(Debug, Clone)]
pub struct Amg {
    /// 1/a_ii: the hierarchy is built for D⁻¹A (unit diagonal), so that rows of different
    /// scale and sign (the PPE's fluid rows ~ −1/Δx², its wall rows ~ 1) aggregate alike.
    row_scale: Vec<f64>,
    levels: Vec<Level>,
    coarsest: CsrMatrix,
    coarse_solver: CoarseSolver,
    coarse_inv_diag: Vec<f64>,
}

/// The direct solver of the coarsest level.
#[derive(Debug, Clone)]
enum CoarseSolver {
    /// Dense LU with partial pivoting (nalgebra), up to `4 · COARSEST` unknowns.
    Dense(nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>),
    /// Sparse LU with a COLAMD fill-reducing ordering and partial pivoting (faer), for a
    /// coarsest level that stayed larger (aggregation stops where it no longer coarsens, or
    /// at `MAX_LEVELS`): a few damped-Jacobi sweeps there would leave the V-cycle without its
    /// smoothest modes. Sequential, so its result does not depend on the thread count.
    Sparse(Box<SparseLu>),
    /// Damped Jacobi sweeps, where a factorisation failed (a singular coarsest operator).
    Jacobi,
}

/// The symbolic and numeric parts of a faer sparse LU factorisation.
#[derive(Debug, Clone)]
struct SparseLu {
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
}

impl SparseLu {
    /// Factorises the square matrix given by its (row, column, value) entries.
    fn new(n: usize, entries: &[Triplet<usize, usize, f64>]) -> Option<SparseLu> {
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, entries).ok()?;
        let symbolic = factorize_symbolic_lu(a.symbolic(), Default::default()).ok()?;
        let mut numeric = NumericLu::new();
        let mut buf = MemBuffer::try_new(
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
        )
        .ok()?;
        symbolic
            .factorize_numeric_lu(
                &mut numeric,
                a.as_ref(),
                Par::Seq,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .ok()?;
        Some(SparseLu { symbolic, numeric })
    }

    /// Solves A z = r.
    fn solve(&self, r: &[f64], z: &mut [f64]) {
        z.copy_from_slice(r);
        let mut buf = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        let n = z.len();
        let rhs = MatMut::from_column_major_slice_mut(z, n, 1);
        lu.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut buf));
    }
}

/// The strong connections of every row: off-diagonal entries of the sign opposite to the
/// diagonal (the M-matrix part of a Laplacian) with |a_ij| ≥ θ max_k |a_ik| over those
/// (Ruge & Stüben 1987's strength measure).
fn strong_connections(a: &CsrMatrix) -> Vec<Vec<usize>> {
    (0..a.nrows())
        .map(|i| {
            let diag: f64 = a.row(i).filter(|&(c, _)| c == i).map(|(_, v)| v).sum();
            let sign = if diag < 0.0 { -1.0 } else { 1.0 };
            let max = a
                .row(i)
                .filter(|&(c, _)| c != i)
                .map(|(_, v)| -sign * v)
                .fold(0.0, f64::max);
            a.row(i)
                .filter(|&(c, v)| c != i && max > 0.0 && -sign * v >= STRENGTH * max)
                .map(|(c, _)| c)
                .collect()
        })
        .collect()
}

/// Marks an unknown that belongs to no aggregate (see [`aggregate`]).
const NO_AGGREGATE: u32 = u32::MAX;

/// Greedy aggregation of the strong-connection graph (deterministic, in index order).
///
/// Rows without any off-diagonal entry (`decoupled`: the Dirichlet rows of the outlet and the
/// free surface, wall particles beyond every fluid particle's support) are left out of the
/// coarse space ([`NO_AGGREGATE`], an empty row of the prolongator): the smoother solves such a
/// row exactly, and as singleton aggregates they were smoothed to 1 − ω ≈ 0 by the
/// prolongator smoothing, giving coarse diagonals of 10⁻³–10⁻⁷ on which Gauss–Seidel blew the
/// V-cycle up (|z| ≈ 10¹⁴ |r| on the PPE of a channel 40 D wide), and kept the coarsest
/// level from shrinking (a singleton on every level).
fn aggregate(strong: &[Vec<usize>], decoupled: &[bool]) -> (Vec<u32>, usize) {
    let n = strong.len();
    const NONE: u32 = u32::MAX - 1;
    let mut agg: Vec<u32> = decoupled
        .iter()
        .map(|&d| if d { NO_AGGREGATE } else { NONE })
        .collect();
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
            if let Some(&j) = strong[i]
                .iter()
                .find(|&&j| snapshot[j] != NONE && snapshot[j] != NO_AGGREGATE)
            {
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

/// Rows whose only entries lie on the diagonal.
fn decoupled_rows(a: &CsrMatrix) -> Vec<bool> {
    (0..a.nrows())
        .map(|i| a.row(i).all(|(c, v)| c == i || v == 0.0))
        .collect()
}

/// Accumulates sparse rows into a dense scratch row of `ncols` entries and emits them sorted:
/// the building block of the sparse products below.
struct RowAccumulator {
    value: Vec<f64>,
    used: Vec<bool>,
    touched: Vec<usize>,
}

impl RowAccumulator {
    fn new(ncols: usize) -> Self {
        RowAccumulator {
            value: vec![0.0; ncols],
            used: vec![false; ncols],
            touched: Vec::new(),
        }
    }

    fn add(&mut self, c: usize, v: f64) {
        if !self.used[c] {
            self.used[c] = true;
            self.touched.push(c);
        }
        self.value[c] += v;
    }

    /// Appends the accumulated row to `out` (columns ascending) and resets.
    fn flush_into(&mut self, out: &mut CsrMatrix) {
        self.touched.sort_unstable();
        out.push_row(self.touched.iter().map(|&c| (c, self.value[c])));
        self.reset();
    }

    /// Clears the touched entries for the next row.
    fn reset(&mut self) {
        for &c in &self.touched {
            self.value[c] = 0.0;
            self.used[c] = false;
        }
        self.touched.clear();
    }

    /// Like [`Self::flush_into`], but drops the entries below `drop` times the row's largest
    /// magnitude and rescales the kept ones to the row's original sum (prolongator truncation,
    /// which keeps constants interpolated exactly while thinning P and the coarse operators).
    fn flush_truncated_into(&mut self, out: &mut CsrMatrix, drop: f64) {
        let max = self
            .touched
            .iter()
            .map(|&c| self.value[c].abs())
            .fold(0.0, f64::max);
        let total: f64 = self.touched.iter().map(|&c| self.value[c]).sum();
        let kept: f64 = self
            .touched
            .iter()
            .filter(|&&c| self.value[c].abs() >= drop * max)
            .map(|&c| self.value[c])
            .sum();
        let scale = if kept != 0.0 { total / kept } else { 1.0 };
        self.touched.sort_unstable();
        let value = &self.value;
        out.push_row(
            self.touched
                .iter()
                .filter(|&&c| value[c].abs() >= drop * max)
                .map(|&c| (c, value[c] * scale)),
        );
        self.reset();
    }
}

/// Prolongator entries below this fraction of their row's largest are dropped. At 0.3 the
/// smoothed prolongator lost most of its smoothing next to the free surface's Dirichlet rows:
/// the dam break of `examples/dam_break_dualsphysics.toml` (CFL 0.4) took 12.5 BiCGSTAB
/// iterations per step, 7.2 at 0.05 (7.4 at 0.1, 11.2 at 0.2), and its pressure solve 35–45 %
/// less time; the cavity's 8.7 stayed 8.5, and the cylinder channel at D/Δx = 8 ran 20 % faster.
const TRUNCATION: f64 = 0.05;

/// Power iterations for the spectral-radius estimate of D⁻¹A.
const POWER_ITERATIONS: usize = 15;

/// An estimate of the spectral radius ρ(D⁻¹A) by power iteration from a fixed start vector
/// (deterministic), never above Gershgorin's bound max_i Σ_j |a_ij| / |a_ii|.
fn spectral_radius_estimate(a: &CsrMatrix, inv_diag: &[f64]) -> f64 {
    let n = a.nrows();
    let gershgorin = (0..n)
        .map(|i| a.row(i).map(|(_, v)| v.abs()).sum::<f64>() * inv_diag[i].abs())
        .fold(0.0, f64::max);
    let mut x: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i.wrapping_mul(2_654_435_761) % 1000) as f64) / 1000.0)
        .collect();
    let mut y = vec![0.0; n];
    let mut rho = 0.0;
    for _ in 0..POWER_ITERATIONS {
        a.mul_vec(&x, &mut y);
        let mut norm = 0.0;
        for (yi, d) in y.iter_mut().zip(inv_diag) {
            *yi *= d;
            norm += *yi * *yi;
        }
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm = norm.sqrt();
        if norm == 0.0 || xn == 0.0 {
            return gershgorin;
        }
        rho = norm / xn;
        for (xi, yi) in x.iter_mut().zip(&y) {
            *xi = yi / norm;
        }
    }
    rho.min(gershgorin)
}

/// The smoothed prolongator P = (I − ω D⁻¹ A) P̂ (Vaněk et al. 1996, Eq. 3.4): P̂ is the
/// piecewise-constant aggregate indicator and ω = 4/3 / ρ(D⁻¹A).
fn smoothed_prolongator(a: &CsrMatrix, inv_diag: &[f64], agg: &[u32], nc: usize) -> CsrMatrix {
    let rho = spectral_radius_estimate(a, inv_diag);
    let omega = if rho > 0.0 { SMOOTHING / rho } else { 0.0 };
    let mut p = CsrMatrix::with_columns(nc);
    let mut acc = RowAccumulator::new(nc);
    for (i, &d) in inv_diag.iter().enumerate() {
        if agg[i] == NO_AGGREGATE {
            p.push_row([]);
            continue;
        }
        acc.add(agg[i] as usize, 1.0);
        for (c, v) in a.row(i) {
            if agg[c] != NO_AGGREGATE {
                acc.add(agg[c] as usize, -omega * d * v);
            }
        }
        acc.flush_truncated_into(&mut p, TRUNCATION);
    }
    p
}

/// The transpose of a CSR matrix (rows of the result in ascending column order).
fn transpose(a: &CsrMatrix) -> CsrMatrix {
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); a.ncols()];
    for (r, c, v) in a.triplets() {
        rows[c].push((r, v));
    }
    let mut t = CsrMatrix::with_columns(a.nrows());
    for row in rows {
        t.push_row(row);
    }
    t
}

/// The Galerkin coarse operator Pᵀ A P.
fn galerkin(a: &CsrMatrix, p: &CsrMatrix, pt: &CsrMatrix) -> CsrMatrix {
    let nc = p.ncols();
    // A P, row by row.
    let mut ap = CsrMatrix::with_columns(nc);
    let mut acc = RowAccumulator::new(nc);
    for i in 0..a.nrows() {
        for (j, v) in a.row(i) {
            for (g, w) in p.row(j) {
                acc.add(g, v * w);
            }
        }
        acc.flush_into(&mut ap);
    }
    // Pᵀ (A P): row g gathers the rows of A P where column g of P is non-zero.
    let mut out = CsrMatrix::with_columns(nc);
    for g in 0..nc {
        for (i, w) in pt.row(g) {
            for (h, v) in ap.row(i) {
                acc.add(h, w * v);
            }
        }
        acc.flush_into(&mut out);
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
        let row_scale = inverse_diagonal(a)
            .into_iter()
            .map(|d| if d == 0.0 { 1.0 } else { d })
            .collect::<Vec<_>>();
        let mut current = a.clone();
        current.scale_rows(&row_scale);
        while current.nrows() > COARSEST && levels.len() < MAX_LEVELS {
            let strong = strong_connections(&current);
            let (aggregate, n_coarse) = aggregate(&strong, &decoupled_rows(&current));
            if n_coarse == 0 || n_coarse * 10 > current.nrows() * 9 {
                break; // no real coarsening any more
            }
            let inv_diag = inverse_diagonal(&current);
            let p = smoothed_prolongator(&current, &inv_diag, &aggregate, n_coarse);
            // The fine level smooths with its own diagonal; the Galerkin levels below it
            // with the diagonal guarded against rows it does not dominate.
            let inv_diag = if levels.is_empty() {
                inv_diag
            } else {
                guarded_inverse_diagonal(&current)
            };
            let pt = transpose(&p);
            let coarse = galerkin(&current, &p, &pt);
            levels.push(Level {
                inv_diag,
                a: current,
                p,
                pt,
            });
            current = coarse;
        }
        let n = current.nrows();
        // The coarsest system keeps the fine operator's near null space (an enclosed flow's
        // constant pressure): a small diagonal shift makes the direct solve regular, which is
        // harmless in a preconditioner.
        let diagonal = current.diagonal();
        let mean_diag = diagonal.iter().map(|d| d.abs()).sum::<f64>() / n.max(1) as f64;
        let shift: Vec<f64> = diagonal
            .iter()
            .map(|&d| if d < 0.0 { -1e-6 } else { 1e-6 } * mean_diag)
            .collect();
        let coarse_solver = if n <= 4 * COARSEST {
            let mut dense = DMatrix::<f64>::zeros(n, n);
            for (r, c, v) in current.triplets() {
                dense[(r, c)] += v;
            }
            for (i, s) in shift.iter().enumerate() {
                dense[(i, i)] += s;
            }
            CoarseSolver::Dense(dense.lu())
        } else {
            let entries: Vec<Triplet<usize, usize, f64>> = current
                .triplets()
                .map(|(r, c, v)| Triplet::new(r, c, v))
                .chain(
                    shift
                        .iter()
                        .enumerate()
                        .map(|(i, &s)| Triplet::new(i, i, s)),
                )
                .collect();
            SparseLu::new(n, &entries).map_or(CoarseSolver::Jacobi, |lu| {
                CoarseSolver::Sparse(Box::new(lu))
            })
        };
        Amg {
            row_scale,
            coarse_inv_diag: inverse_diagonal(&current),
            coarsest: current,
            levels,
            coarse_solver,
        }
    }

    /// Puts the matrix `a` (same size, same unknowns, a slightly different operator: the next
    /// time step's) on the finest level, keeping the coarse levels and prolongators: a V-cycle
    /// with exact smoothing and residuals on `a` and a coarse correction from the older matrix.
    pub fn refresh_finest(&mut self, a: &CsrMatrix) -> bool {
        let Some(first) = self.levels.first_mut() else {
            return false;
        };
        if a.nrows() != first.a.nrows() {
            return false;
        }
        self.row_scale = inverse_diagonal(a)
            .into_iter()
            .map(|d| if d == 0.0 { 1.0 } else { d })
            .collect();
        first.a = a.clone();
        first.a.scale_rows(&self.row_scale);
        first.inv_diag = inverse_diagonal(&first.a);
        true
    }

    /// Number of levels including the coarsest.
    pub fn levels(&self) -> usize {
        self.levels.len() + 1
    }

    /// z ≈ A⁻¹ r by one V-cycle from z = 0.
    pub fn v_cycle(&self, r: &[f64], z: &mut [f64]) {
        let scaled: Vec<f64> = r.iter().zip(&self.row_scale).map(|(a, b)| a * b).collect();
        self.cycle(0, &scaled, z);
    }

    fn cycle(&self, level: usize, r: &[f64], z: &mut [f64]) {
        if level == self.levels.len() {
            match &self.coarse_solver {
                CoarseSolver::Dense(lu) => match lu.solve(&DVector::from_column_slice(r)) {
                    Some(s) => z.copy_from_slice(s.as_slice()),
                    None => jacobi(&self.coarsest, &self.coarse_inv_diag, r, z, 20, true),
                },
                CoarseSolver::Sparse(lu) => lu.solve(r, z),
                CoarseSolver::Jacobi => {
                    jacobi(&self.coarsest, &self.coarse_inv_diag, r, z, 20, true)
                }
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
        for (a, ri) in az.iter_mut().zip(r) {
            *a = ri - *a;
        }
        let nc = l.p.ncols();
        let mut rc = vec![0.0; nc];
        l.pt.mul_vec(&az, &mut rc);
        let mut zc = vec![0.0; nc];
        self.cycle(level + 1, &rc, &mut zc);
        let mut pz = vec![0.0; n];
        l.p.mul_vec(&zc, &mut pz);
        for (zi, c) in z.iter_mut().zip(&pz) {
            *zi += c;
        }
        for _ in 0..SWEEPS {
            gauss_seidel(&l.a, &l.inv_diag, r, z, true);
        }
    }
}

/// 1/d_i for the Gauss–Seidel sweeps of a coarse level: d_i = a_ii where the row's diagonal
/// dominates it, else sign(a_ii) Σ_{j≠i} |a_ij| (the ℓ1 diagonal of Baker, Falgout, Kolev &
/// Yang 2011, applied only where needed). The Galerkin operators Pᵀ A P of the non-symmetric
/// PPE (Neumann wall and inlet rows) have rows whose off-diagonal entries outweigh the diagonal;
/// a sweep with the plain diagonal multiplies the update along the ordering by those ratios,
/// and on the PPE of a channel 40 D wide one sweep turned |r| = 0.48 into |z| = 4.6·10⁸.
/// With the guard |z_i| ≤ |r_i|/|d_i| + max over the unknowns it couples to: growth along the
/// ordering is at most linear, never geometric.
fn guarded_inverse_diagonal(a: &CsrMatrix) -> Vec<f64> {
    (0..a.nrows())
        .map(|i| {
            let (mut diag, mut off) = (0.0, 0.0);
            for (c, v) in a.row(i) {
                if c == i {
                    diag += v;
                } else {
                    off += v.abs();
                }
            }
            let d = if off > diag.abs() {
                diag.signum() * off
            } else {
                diag
            };
            if d == 0.0 { 0.0 } else { 1.0 / d }
        })
        .collect()
}

/// One Gauss–Seidel sweep on A z = r, forward or backward (sequential, so deterministic).
fn gauss_seidel(a: &CsrMatrix, inv_diag: &[f64], r: &[f64], z: &mut [f64], backward: bool) {
    let n = a.nrows();
    let (row_ptr, col_idx, values) = a.raw();
    let mut step = |i: usize| {
        let span = row_ptr[i]..row_ptr[i + 1];
        let s = r[i] - row_dot(&col_idx[span.clone()], &values[span], z);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The PPE of a channel in miniature: the 5-point Laplacian on an m × m grid (Dirichlet
    /// outside), whose last `outlet` columns are Dirichlet rows p = b (identity rows, no
    /// off-diagonal entries) that the interior rows next to them still reference.
    fn channel(m: usize, outlet: usize) -> (CsrMatrix, Vec<bool>) {
        let n = m * m;
        let mut a = CsrMatrix::with_columns(n);
        let mut dirichlet = vec![false; n];
        for j in 0..m {
            for i in 0..m {
                let k = j * m + i;
                if i + outlet >= m {
                    dirichlet[k] = true;
                    a.push_row([(k, 1.0)]);
                    continue;
                }
                let mut row = vec![(k, -4.0)];
                if i > 0 {
                    row.push((k - 1, 1.0));
                }
                row.push((k + 1, 1.0));
                if j > 0 {
                    row.push((k - m, 1.0));
                }
                if j + 1 < m {
                    row.push((k + m, 1.0));
                }
                a.push_row(row);
            }
        }
        (a, dirichlet)
    }

    fn norm(v: &[f64]) -> f64 {
        v.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    #[test]
    fn dirichlet_rows_stay_out_of_the_coarse_space() {
        let (a, dirichlet) = channel(48, 3);
        assert_eq!(decoupled_rows(&a), dirichlet);
        let amg = Amg::new(&a);
        let first = &amg.levels[0];
        for (k, &d) in dirichlet.iter().enumerate() {
            if d {
                assert_eq!(
                    first.p.row(k).count(),
                    0,
                    "Dirichlet row {k} in the coarse space"
                );
            } else {
                assert!(
                    first.p.row(k).count() > 0,
                    "row {k} left out of the coarse space"
                );
            }
        }
        // Every coarse unknown carries energy: no near-zero diagonal for Gauss–Seidel to
        // divide by (the singletons of the Dirichlet rows had (1 − ω)² ≈ 10⁻³ and less).
        for level in amg.levels.iter().skip(1) {
            let smallest = level
                .a
                .diagonal()
                .iter()
                .map(|d| d.abs())
                .fold(f64::MAX, f64::min);
            assert!(smallest > 0.05, "coarse diagonal {smallest:e}");
        }
        // One V-cycle reduces the error of the whole system, Dirichlet rows included.
        let exact: Vec<f64> = (0..a.nrows()).map(|k| ((k as f64) * 0.37).sin()).collect();
        let mut b = vec![0.0; a.nrows()];
        a.mul_vec(&exact, &mut b);
        let mut z = vec![0.0; a.nrows()];
        amg.v_cycle(&b, &mut z);
        let mut az = vec![0.0; a.nrows()];
        a.mul_vec(&z, &mut az);
        let r: Vec<f64> = az.iter().zip(&b).map(|(p, q)| p - q).collect();
        assert!(
            norm(&r) < 0.5 * norm(&b),
            "V-cycle residual {:e}",
            norm(&r) / norm(&b)
        );
    }

    #[test]
    fn guarded_diagonal_keeps_a_sweep_bounded_on_rows_the_diagonal_does_not_dominate() {
        // Rows 1·z_i − 3·z_{i−1}: forward Gauss–Seidel with the plain diagonal multiplies the
        // update by 3 per row; with the guard (d_i = 3) it grows at most linearly.
        let n = 60;
        let mut a = CsrMatrix::with_columns(n);
        for i in 0..n {
            if i == 0 {
                a.push_row([(0, 1.0)]);
            } else {
                a.push_row([(i - 1, -3.0), (i, 1.0)]);
            }
        }
        let r = vec![1.0; n];
        let sweep = |inv_diag: &[f64]| {
            let mut z = vec![0.0; n];
            gauss_seidel(&a, inv_diag, &r, &mut z, false);
            z.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
        };
        assert!(sweep(&inverse_diagonal(&a)) > 1e20);
        let guarded = guarded_inverse_diagonal(&a);
        assert_eq!(guarded[0], 1.0, "a dominant row keeps its diagonal");
        // |z_i| ≤ |r_i|/d_i + max_{j<i} |z_j|: at most linear growth along the ordering.
        assert!(sweep(&guarded) <= 1.0 + (n - 1) as f64 / 3.0 + 1e-9);
    }

    #[test]
    fn sparse_lu_solves_a_coarsest_level_too_large_for_dense_lu() {
        let (a, _) = channel(40, 2);
        assert!(a.nrows() > 4 * COARSEST);
        let entries: Vec<Triplet<usize, usize, f64>> = a
            .triplets()
            .map(|(r, c, v)| Triplet::new(r, c, v))
            .collect();
        let lu = SparseLu::new(a.nrows(), &entries).expect("a regular matrix factorises");
        let exact: Vec<f64> = (0..a.nrows()).map(|k| ((k as f64) * 0.11).cos()).collect();
        let mut b = vec![0.0; a.nrows()];
        a.mul_vec(&exact, &mut b);
        let mut x = vec![0.0; a.nrows()];
        lu.solve(&b, &mut x);
        let err = x
            .iter()
            .zip(&exact)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-10, "sparse LU error {err:e}");
    }
}
