//! Uniform-grid cell list: particles are counting-sorted by cell, then each particle scans
//! the 3^D cells around its own, in parallel, to build the CSR [`NeighbourGraph`].

use super::NeighbourGraph;
use crate::{Error, Result};
use nalgebra::SVector;
use rayon::prelude::*;

/// Particles per parallel work item. Fixed, so the work split (and with it every result)
/// is the same whatever the number of threads.
const CHUNK: usize = 256;

/// Most cells allowed per particle before cells are enlarged (keeps memory O(N) for sparse
/// or widely spread sets; larger cells are still correct, only slower).
const MAX_CELLS_PER_PARTICLE: usize = 4;

/// A neighbour search with a fixed radius, optionally periodic along some axes.
#[derive(Debug, Clone, PartialEq)]
pub struct NeighbourSearch<const D: usize> {
    radius: f64,
    periodic: [Option<(f64, f64)>; D],
}

/// The cell grid of one build: origin, cell size and count per axis.
struct Grid<const D: usize> {
    lower: SVector<f64, D>,
    cell: SVector<f64, D>,
    counts: [usize; D],
    strides: [usize; D],
}

impl<const D: usize> Grid<D> {
    #[inline]
    fn cell_coords(&self, x: &SVector<f64, D>) -> [usize; D] {
        let mut c = [0usize; D];
        for k in 0..D {
            let t = ((x[k] - self.lower[k]) / self.cell[k]).floor();
            c[k] = (t.max(0.0) as usize).min(self.counts[k] - 1);
        }
        c
    }

    #[inline]
    fn linear(&self, c: &[usize; D]) -> usize {
        (0..D).map(|k| c[k] * self.strides[k]).sum()
    }

    fn total(&self) -> usize {
        self.counts.iter().product()
    }
}

impl<const D: usize> NeighbourSearch<D> {
    /// A search for pairs closer than `radius` (strictly), with no periodic axis.
    pub fn new(radius: f64) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(Error::invalid(
                format!("neighbour search radius {radius}"),
                "a positive finite length",
            ));
        }
        Ok(NeighbourSearch {
            radius,
            periodic: [None; D],
        })
    }

    /// Makes `axis` periodic over [lower, upper): particles must lie in that interval and
    /// see the images of the others shifted by ±(upper − lower). The period must be at least
    /// three search radii, so that no pair is counted twice.
    pub fn periodic(mut self, axis: usize, lower: f64, upper: f64) -> Result<Self> {
        if axis >= D {
            return Err(Error::invalid(
                format!("periodic axis {axis}"),
                format!("an axis below the dimension {D}"),
            ));
        }
        let length = upper - lower;
        if !(lower.is_finite() && upper.is_finite() && length >= 3.0 * self.radius) {
            return Err(Error::invalid(
                format!("periodic interval [{lower}, {upper}) on axis {axis}"),
                format!(
                    "finite bounds at least 3 × the search radius ({}) apart",
                    3.0 * self.radius
                ),
            ));
        }
        self.periodic[axis] = Some((lower, upper));
        Ok(self)
    }

    /// The search radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Period length of each axis, `None` for a non-periodic one.
    pub fn periods(&self) -> [Option<f64>; D] {
        self.periodic.map(|p| p.map(|(a, b)| b - a))
    }

    /// Moves each position into the interval [lower, upper) of every periodic axis by whole
    /// periods (non-finite coordinates are left for [`NeighbourSearch::build`] to report).
    pub fn wrap_positions(&self, positions: &mut [SVector<f64, D>]) {
        for (k, range) in self.periodic.iter().enumerate() {
            if let Some((lower, upper)) = *range {
                let period = upper - lower;
                for x in positions.iter_mut() {
                    if x[k].is_finite() && !(lower..upper).contains(&x[k]) {
                        x[k] = lower + (x[k] - lower).rem_euclid(period);
                        if x[k] >= upper {
                            x[k] = lower;
                        }
                    }
                }
            }
        }
    }

    /// Builds the neighbour graph of `positions`.
    ///
    /// Errors on a non-finite position, or one outside the interval of a periodic axis.
    pub fn build(&self, positions: &[SVector<f64, D>]) -> Result<NeighbourGraph<D>> {
        let mut graph = NeighbourGraph::from_rows(self.radius, Vec::new());
        self.rebuild(positions, &mut graph)?;
        Ok(graph)
    }

    /// Rebuilds `graph` for `positions` in place, reusing its CSR arrays (what a time step
    /// does).
    ///
    /// One parallel pass over fixed chunks of particles scans each chunk's neighbours into a
    /// buffer of its own; the buffers are concatenated in chunk order. Errors as [`Self::build`]; on an
    /// error `graph` is left empty.
    pub fn rebuild(
        &self,
        positions: &[SVector<f64, D>],
        graph: &mut NeighbourGraph<D>,
    ) -> Result<()> {
        let n = positions.len();
        graph.radius = self.radius;
        graph.offsets.clear();
        graph.offsets.push(0);
        graph.neighbours.clear();
        graph.displacements.clear();
        if n > u32::MAX as usize {
            return Err(Error::invalid(
                format!("{n} particles"),
                "at most 2^32 − 1 particles",
            ));
        }
        if let Some(i) = positions
            .par_iter()
            .position_first(|x| x.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::NonFinite {
                quantity: "position",
                particle: i,
            });
        }
        if n == 0 {
            return Ok(());
        }
        let grid = self.grid(positions)?;
        let cells = CellIndex::new(&grid, positions);
        let scanner = Scanner {
            grid: &grid,
            cells: &cells,
            positions,
            periods: self.periods(),
            r2: self.radius * self.radius,
            stencil: stencil::<D>(),
        };

        // One parallel pass: each chunk of particles scans its neighbours into its own
        // buffers (rows in particle order, each row in scan order); the chunks are then copied
        // one after the other into the CSR arrays, so the graph does not depend on the thread
        // count or schedule.
        let chunks: Vec<ChunkRows<D>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let (start, end) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
                let mut counts = Vec::with_capacity(end - start);
                let mut nb = Vec::with_capacity((end - start) * 32);
                let mut d = Vec::with_capacity((end - start) * 32);
                for i in start..end {
                    let before = nb.len();
                    scanner.for_each_neighbour(i, |j, dij| {
                        nb.push(j);
                        d.push(dij);
                    });
                    counts.push(nb.len() - before);
                }
                (counts, nb, d)
            })
            .collect();
        graph.offsets.reserve(n);
        for (counts, nb, d) in &chunks {
            for &k in counts {
                let last = *graph.offsets.last().expect("starts with 0");
                graph.offsets.push(last + k);
            }
            graph.neighbours.extend_from_slice(nb);
            graph.displacements.extend_from_slice(d);
        }
        Ok(())
    }

    /// The cell grid: periodic axes split their interval into ⌊L/R⌋ cells; other axes cover
    /// the particles' bounding box with cells of size R, enlarged if that would make more
    /// than [`MAX_CELLS_PER_PARTICLE`] cells per particle.
    fn grid(&self, positions: &[SVector<f64, D>]) -> Result<Grid<D>> {
        let (lo, hi) = positions
            .par_iter()
            .fold(
                || {
                    (
                        SVector::<f64, D>::repeat(f64::INFINITY),
                        SVector::<f64, D>::repeat(f64::NEG_INFINITY),
                    )
                },
                |(lo, hi), x| (lo.inf(x), hi.sup(x)),
            )
            .reduce(
                || {
                    (
                        SVector::repeat(f64::INFINITY),
                        SVector::repeat(f64::NEG_INFINITY),
                    )
                },
                |a, b| (a.0.inf(&b.0), a.1.sup(&b.1)),
            );
        let mut lower = SVector::<f64, D>::zeros();
        let mut cell = SVector::<f64, D>::repeat(self.radius);
        let mut counts = [1usize; D];
        for k in 0..D {
            match self.periodic[k] {
                Some((a, b)) => {
                    if lo[k] < a || hi[k] >= b {
                        let i = positions
                            .iter()
                            .position(|x| x[k] < a || x[k] >= b)
                            .expect("a particle is outside");
                        return Err(Error::invalid(
                            format!(
                                "position of particle {i} on periodic axis {k}: {}",
                                positions[i][k]
                            ),
                            format!("a coordinate in [{a}, {b})"),
                        ));
                    }
                    counts[k] = ((b - a) / self.radius).floor() as usize;
                    cell[k] = (b - a) / counts[k] as f64;
                    lower[k] = a;
                }
                None => {
                    lower[k] = lo[k];
                    counts[k] = ((hi[k] - lo[k]) / self.radius).floor() as usize + 1;
                }
            }
        }
        let limit = (MAX_CELLS_PER_PARTICLE * positions.len()).max(1 << 12);
        let free: Vec<usize> = (0..D).filter(|&k| self.periodic[k].is_none()).collect();
        let total = |c: &[usize; D]| c.iter().fold(1usize, |a, &b| a.saturating_mul(b));
        while total(&counts) > limit && free.iter().any(|&k| counts[k] > 1) {
            for &k in &free {
                cell[k] *= 2.0;
                counts[k] = ((hi[k] - lo[k]) / cell[k]).floor() as usize + 1;
            }
        }
        let mut strides = [1usize; D];
        for k in 1..D {
            strides[k] = strides[k - 1] * counts[k - 1];
        }
        Ok(Grid {
            lower,
            cell,
            counts,
            strides,
        })
    }
}

/// Particle indices counting-sorted by linear cell index, with their positions in that order.
struct CellIndex<const D: usize> {
    /// Pairs of cell c are `sorted[cell_start[c]..cell_start[c + 1]]`.
    cell_start: Vec<usize>,
    sorted: Vec<u32>,
    sorted_pos: Vec<SVector<f64, D>>,
}

impl<const D: usize> CellIndex<D> {
    fn new(grid: &Grid<D>, positions: &[SVector<f64, D>]) -> Self {
        let cell_of: Vec<u32> = positions
            .par_iter()
            .map(|x| grid.linear(&grid.cell_coords(x)) as u32)
            .collect();
        let ncells = grid.total();
        let mut cell_start = vec![0usize; ncells + 1];
        for &c in &cell_of {
            cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncells {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut sorted = vec![0u32; positions.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            sorted[fill[c as usize]] = i as u32;
            fill[c as usize] += 1;
        }
        let sorted_pos = sorted.par_iter().map(|&i| positions[i as usize]).collect();
        CellIndex {
            cell_start,
            sorted,
            sorted_pos,
        }
    }
}

/// One chunk's rows from the scan: neighbour counts, neighbour indices, displacements.
type ChunkRows<const D: usize> = (Vec<usize>, Vec<u32>, Vec<SVector<f64, D>>);

/// Offsets of the 3^(D−1) rows of cells around a cell: per-axis steps in {−1, 0, 1} along
/// axes 1..D, with axis 0 (scanned as a run) left at 0.
fn stencil<const D: usize>() -> Vec<[i64; D]> {
    (0..3usize.pow(D as u32 - 1))
        .map(|m| {
            let mut o = [0i64; D];
            let mut rest = m;
            for ok in o.iter_mut().skip(1) {
                *ok = (rest % 3) as i64 - 1;
                rest /= 3;
            }
            o
        })
        .collect()
}

/// Everything the per-particle scan reads.
struct Scanner<'a, const D: usize> {
    grid: &'a Grid<D>,
    cells: &'a CellIndex<D>,
    positions: &'a [SVector<f64, D>],
    periods: [Option<f64>; D],
    r2: f64,
    stencil: Vec<[i64; D]>,
}

impl<const D: usize> Scanner<'_, D> {
    /// Calls `visit(j, d_ij)` for every neighbour j ≠ i of particle i, with d_ij = x_j − x_i
    /// shifted by ±L across periodic axes, in a fixed order (cells of the stencil, then the
    /// cell's particles in sorted order).
    #[inline]
    fn for_each_neighbour(&self, i: usize, mut visit: impl FnMut(u32, SVector<f64, D>)) {
        let xi = self.positions[i];
        let ci = self.grid.cell_coords(&xi);
        // Along axis 0 (stride 1) the cells c₀−1..=c₀+1 of a row are consecutive, so their
        // particles are one contiguous run of the sorted arrays; a periodic wrap adds one cell.
        let n0 = self.grid.counts[0] as i64;
        let (lo, hi) = (ci[0] as i64 - 1, ci[0] as i64 + 1);
        let mut runs: [(usize, usize, f64); 2] = [(0, 0, 0.0); 2];
        let mut nruns = 1;
        runs[0] = (lo.max(0) as usize, hi.min(n0 - 1) as usize, 0.0);
        if let Some(l) = self.periods[0] {
            if lo < 0 {
                runs[1] = ((n0 - 1) as usize, (n0 - 1) as usize, -l);
                nruns = 2;
            } else if hi >= n0 {
                runs[1] = (0, 0, l);
                nruns = 2;
            }
        }
        'rows: for o in &self.stencil {
            let mut cj = [0usize; D];
            let mut shift = [0.0f64; D];
            for k in 1..D {
                let c = ci[k] as i64 + o[k];
                let m = self.grid.counts[k] as i64;
                if c < 0 || c >= m {
                    match self.periods[k] {
                        Some(l) => {
                            // A cell below 0 is the top cell's image at x_j − L;
                            // one above the top is the bottom cell's at x_j + L.
                            shift[k] = if c < 0 { -l } else { l };
                            cj[k] = c.rem_euclid(m) as usize;
                        }
                        None => continue 'rows,
                    }
                } else {
                    cj[k] = c as usize;
                }
            }
            for &(first, last, shift0) in &runs[..nruns] {
                shift[0] = shift0;
                let shifted = shift.iter().any(|&v| v != 0.0);
                cj[0] = first;
                let start = self.cells.cell_start[self.grid.linear(&cj)];
                cj[0] = last;
                let end = self.cells.cell_start[self.grid.linear(&cj) + 1];
                for (&j, xj) in self.cells.sorted[start..end]
                    .iter()
                    .zip(&self.cells.sorted_pos[start..end])
                {
                    if j as usize == i {
                        continue;
                    }
                    let mut d = xj - xi;
                    if shifted {
                        for k in 0..D {
                            d[k] += shift[k];
                        }
                    }
                    if d.norm_squared() < self.r2 {
                        visit(j, d);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::brute_force_graph;
    use super::*;
    use crate::scene::{lattice_points, perturb_points};
    use proptest::prelude::*;

    fn cloud<const D: usize>(coords: &[f64], scale: f64) -> Vec<SVector<f64, D>> {
        coords
            .chunks_exact(D)
            .map(|c| SVector::<f64, D>::from_fn(|k, _| c[k] * scale))
            .collect()
    }

    fn check<const D: usize>(x: &[SVector<f64, D>], search: &NeighbourSearch<D>) {
        let fast = search.build(x).unwrap().sorted_rows();
        let slow = brute_force_graph(x, search.radius(), search.periods());
        assert_eq!(fast, slow);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn random_2d_cloud_matches_brute_force(
            coords in prop::collection::vec(0.0f64..1.0, 2..600),
            radius in 0.02f64..0.3,
        ) {
            let x = cloud::<2>(&coords, 1.0);
            check(&x, &NeighbourSearch::new(radius).unwrap());
        }

        #[test]
        fn random_3d_cloud_matches_brute_force(
            coords in prop::collection::vec(-1.0f64..1.0, 3..900),
            radius in 0.05f64..0.6,
        ) {
            let x = cloud::<3>(&coords, 1.0);
            check(&x, &NeighbourSearch::new(radius).unwrap());
        }

        #[test]
        fn periodic_2d_cloud_matches_minimum_image_brute_force(
            coords in prop::collection::vec(0.0f64..1.0, 2..600),
            radius in 0.02f64..0.33,
            axes in 1usize..4,
        ) {
            let x = cloud::<2>(&coords, 1.0);
            let mut s = NeighbourSearch::new(radius).unwrap();
            for k in 0..2 {
                if axes & (1 << k) != 0 {
                    s = s.periodic(k, 0.0, 1.0).unwrap();
                }
            }
            check(&x, &s);
        }

        #[test]
        fn periodic_3d_cloud_matches_minimum_image_brute_force(
            coords in prop::collection::vec(0.0f64..1.0, 3..900),
            radius in 0.05f64..0.33,
            axes in 1usize..8,
        ) {
            let x: Vec<SVector<f64, 3>> = cloud::<3>(&coords, 1.0)
                .into_iter()
                .map(|p| SVector::from([p[0] * 2.0, p[1], p[2]]))
                .collect();
            let mut s = NeighbourSearch::new(radius).unwrap();
            let upper = [2.0, 1.0, 1.0];
            for (k, &u) in upper.iter().enumerate() {
                if axes & (1 << k) != 0 {
                    s = s.periodic(k, 0.0, u).unwrap();
                }
            }
            check(&x, &s);
        }

        #[test]
        fn periodic_disordered_lattice_matches_minimum_image_brute_force(
            seed in 0u64..1000,
            disorder in 0.0f64..0.4,
            hdx in 1.0f64..3.5,
            axes in 1usize..4,
        ) {
            // A 20 × 17 lattice filling [0, 1) × [0, 0.85) exactly, wrapped back into the box.
            let dx = 0.05;
            let mut x = lattice_points::<2>(SVector::from([0.0, 0.0]), dx, [20, 17]);
            perturb_points(&mut x, disorder * dx, seed);
            let upper = [1.0, 0.85];
            let mut s = NeighbourSearch::new(hdx * dx).unwrap();
            for (k, &u) in upper.iter().enumerate() {
                if axes & (1 << k) != 0 {
                    s = s.periodic(k, 0.0, u).unwrap();
                    for p in x.iter_mut() {
                        p[k] = p[k].rem_euclid(u);
                        if p[k] >= u {
                            p[k] = 0.0;
                        }
                    }
                }
            }
            check(&x, &s);
        }

        #[test]
        fn disordered_lattice_matches_brute_force(
            seed in 0u64..1000,
            disorder in 0.0f64..0.4,
            hdx in 1.0f64..3.5,
        ) {
            let dx = 0.05;
            let mut x = lattice_points::<2>(SVector::from([0.0, 0.0]), dx, [20, 17]);
            perturb_points(&mut x, disorder * dx, seed);
            check(&x, &NeighbourSearch::new(hdx * dx).unwrap());
        }
    }

    #[test]
    fn periodic_lattice_gives_every_particle_the_same_neighbour_count() {
        let dx = 0.1;
        let x = lattice_points::<3>(SVector::from([0.05, 0.05, 0.05]), dx, [10, 10, 10]);
        let s = NeighbourSearch::new(2.1 * dx)
            .unwrap()
            .periodic(0, 0.0, 1.0)
            .unwrap()
            .periodic(1, 0.0, 1.0)
            .unwrap()
            .periodic(2, 0.0, 1.0)
            .unwrap();
        let g = s.build(&x).unwrap();
        // Lattice points within 2.1 spacings of the origin in 3D, the origin excluded:
        // 6 at distance 1, 12 at √2, 8 at √3 and 6 at 2.
        let counts = g.counts();
        assert!(counts.iter().all(|&c| c == 32), "{:?}", &counts[..5]);
        check(&x, &s);
    }

    #[test]
    fn wrap_across_the_boundary_gives_the_short_displacement() {
        let x = vec![SVector::from([0.01, 0.5]), SVector::from([0.99, 0.5])];
        let s = NeighbourSearch::new(0.1)
            .unwrap()
            .periodic(0, 0.0, 1.0)
            .unwrap();
        let g = s.build(&x).unwrap();
        assert_eq!(g.neighbours_of(0), &[1]);
        assert!((g.displacements_of(0)[0][0] + 0.02).abs() < 1e-12);
        assert!((g.displacements_of(1)[0][0] - 0.02).abs() < 1e-12);
    }

    #[test]
    fn result_does_not_depend_on_the_thread_count() {
        let mut x = lattice_points::<2>(SVector::zeros(), 0.01, [150, 150]);
        perturb_points(&mut x, 0.003, 3);
        let s = NeighbourSearch::new(0.03).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| s.build(&x).unwrap());
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| s.build(&x).unwrap());
        assert_eq!(one, two);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        assert!(NeighbourSearch::<2>::new(0.0).is_err());
        assert!(
            NeighbourSearch::<2>::new(1.0)
                .unwrap()
                .periodic(2, 0.0, 5.0)
                .is_err()
        );
        assert!(
            NeighbourSearch::<2>::new(1.0)
                .unwrap()
                .periodic(0, 0.0, 2.0)
                .is_err()
        );
        let s = NeighbourSearch::<2>::new(0.1).unwrap();
        let bad = vec![SVector::from([0.0, 0.0]), SVector::from([f64::NAN, 0.0])];
        assert!(matches!(
            s.build(&bad),
            Err(Error::NonFinite { particle: 1, .. })
        ));
        let p = s.periodic(0, 0.0, 1.0).unwrap();
        assert!(p.build(&[SVector::from([1.5, 0.0])]).is_err());
        assert_eq!(p.build(&[]).unwrap().len(), 0);
    }

    #[test]
    fn rebuild_reuses_the_graph_and_matches_a_fresh_build() {
        let mut x = lattice_points::<2>(SVector::zeros(), 0.02, [40, 40]);
        let s = NeighbourSearch::new(0.05).unwrap();
        let mut g = s.build(&x).unwrap();
        perturb_points(&mut x, 0.006, 9);
        s.rebuild(&x, &mut g).unwrap();
        assert_eq!(g, s.build(&x).unwrap());
        x.truncate(100);
        s.rebuild(&x, &mut g).unwrap();
        assert_eq!(g, s.build(&x).unwrap());
    }

    #[test]
    fn far_apart_particles_do_not_blow_up_the_cell_count() {
        let x = vec![SVector::from([0.0, 0.0]), SVector::from([1e9, 1e9])];
        let g = NeighbourSearch::new(1e-3).unwrap().build(&x).unwrap();
        assert_eq!(g.num_pairs(), 0);
    }
}
