//! The neighbour graph in compressed-sparse-row form.

use nalgebra::SVector;
use rayon::prelude::*;
use std::ops::Range;

/// Particles per parallel work item in [`NeighbourGraph::par_fill_rows`]; fixed so that the
/// split of work never depends on the thread count.
const ROW_CHUNK: usize = 128;

/// For every particle i, the particles j ≠ i with |x_j − x_i| < R (minimum image across
/// periodic axes), stored as compressed sparse rows: the pairs of particle i occupy
/// `offsets[i]..offsets[i + 1]` of `neighbours` and `displacements`.
///
/// Pair-indexed data of operators (stencil weights) uses the same layout, so pair `k` of
/// this graph is entry `k` of every stencil built on it.
#[derive(Debug, Clone, PartialEq)]
pub struct NeighbourGraph<const D: usize> {
    pub(crate) radius: f64,
    pub(crate) offsets: Vec<usize>,
    pub(crate) neighbours: Vec<u32>,
    pub(crate) displacements: Vec<SVector<f64, D>>,
}

impl<const D: usize> NeighbourGraph<D> {
    /// Assembles a graph from per-particle rows (mainly for tests and for reference graphs).
    pub fn from_rows(radius: f64, rows: Vec<Vec<(u32, SVector<f64, D>)>>) -> Self {
        let mut offsets = Vec::with_capacity(rows.len() + 1);
        offsets.push(0);
        let mut neighbours = Vec::new();
        let mut displacements = Vec::new();
        for row in rows {
            for (j, d) in row {
                neighbours.push(j);
                displacements.push(d);
            }
            offsets.push(neighbours.len());
        }
        NeighbourGraph {
            radius,
            offsets,
            neighbours,
            displacements,
        }
    }

    /// The search radius R the graph was built with.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Number of particles (rows).
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Whether the graph has no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of (directed) pairs.
    pub fn num_pairs(&self) -> usize {
        self.neighbours.len()
    }

    /// Row offsets: pairs of particle i are `offsets()[i]..offsets()[i + 1]`.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// The range of pair indices belonging to particle i.
    #[inline]
    pub fn pair_range(&self, i: usize) -> Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// Neighbour indices j of particle i.
    #[inline]
    pub fn neighbours_of(&self, i: usize) -> &[u32] {
        &self.neighbours[self.pair_range(i)]
    }

    /// Displacements d_ij = x_j − x_i (minimum image) of particle i's neighbours.
    #[inline]
    pub fn displacements_of(&self, i: usize) -> &[SVector<f64, D>] {
        &self.displacements[self.pair_range(i)]
    }

    /// All neighbour indices, pair-indexed.
    pub fn neighbours(&self) -> &[u32] {
        &self.neighbours
    }

    /// All displacements d_ij = x_j − x_i, pair-indexed.
    pub fn displacements(&self) -> &[SVector<f64, D>] {
        &self.displacements
    }

    /// Number of neighbours of each particle.
    pub fn counts(&self) -> Vec<usize> {
        self.offsets.windows(2).map(|w| w[1] - w[0]).collect()
    }

    /// The same graph with each row's pairs sorted by neighbour index (for comparisons).
    pub fn sorted_rows(&self) -> Self {
        let rows = (0..self.len())
            .map(|i| {
                let mut row: Vec<_> = self
                    .neighbours_of(i)
                    .iter()
                    .copied()
                    .zip(self.displacements_of(i).iter().copied())
                    .collect();
                row.sort_by_key(|&(j, _)| j);
                row
            })
            .collect();
        NeighbourGraph::from_rows(self.radius, rows)
    }

    /// Maps every particle i to `f(i, neighbours, row_data)` in parallel, where `neighbours`
    /// are particle i's neighbour indices and `row_data` its slice of the pair-indexed array
    /// `pair_data` (stencil weights, say). Results come back in particle order.
    pub fn par_map_rows<W, R, F>(&self, pair_data: &[W], f: F) -> Vec<R>
    where
        W: Sync,
        R: Send,
        F: Fn(usize, &[u32], &[W]) -> R + Sync,
    {
        assert_eq!(pair_data.len(), self.num_pairs(), "one entry per pair");
        (0..self.len())
            .into_par_iter()
            .map(|i| {
                let r = self.pair_range(i);
                f(i, &self.neighbours[r.clone()], &pair_data[r])
            })
            .collect()
    }

    /// Runs `f(i, row)` for every particle i in parallel, where `row` is particle i's slice
    /// of the pair-indexed array `out` (`out.len()` must equal [`Self::num_pairs`]), and
    /// returns the per-particle results in particle order. Each call writes only its own
    /// particle's entries, so the outcome does not depend on the thread count.
    pub fn par_fill_rows<T, R, F>(&self, out: &mut [T], f: F) -> Vec<R>
    where
        T: Send,
        R: Send,
        F: Fn(usize, &mut [T]) -> R + Sync,
    {
        assert_eq!(out.len(), self.num_pairs(), "one entry per pair");
        let n = self.len();
        let mut pieces = Vec::with_capacity(n.div_ceil(ROW_CHUNK));
        let mut rest = out;
        for start in (0..n).step_by(ROW_CHUNK) {
            let end = (start + ROW_CHUNK).min(n);
            let (head, tail) = rest.split_at_mut(self.offsets[end] - self.offsets[start]);
            pieces.push((start, end, head));
            rest = tail;
        }
        pieces
            .into_par_iter()
            .flat_map_iter(|(start, end, piece)| {
                let base = self.offsets[start];
                let mut results = Vec::with_capacity(end - start);
                for i in start..end {
                    let row = &mut piece[self.offsets[i] - base..self.offsets[i + 1] - base];
                    results.push(f(i, row));
                }
                results
            })
            .collect()
    }
}
