//! The O(N²) reference neighbour search that the cell list is tested against.

use super::NeighbourGraph;
use nalgebra::SVector;

/// Every pair (i, j ≠ i) with |d_ij| < `radius`, where d_ij = x_j − x_i, shifted by ±L
/// along each periodic axis `periodic[k] = Some(L)` to its minimum image. Rows are in
/// increasing j. O(N²): for tests and small sets only.
pub fn brute_force_graph<const D: usize>(
    positions: &[SVector<f64, D>],
    radius: f64,
    periodic: [Option<f64>; D],
) -> NeighbourGraph<D> {
    let r2 = radius * radius;
    let rows = positions
        .iter()
        .enumerate()
        .map(|(i, xi)| {
            let mut row = Vec::new();
            for (j, xj) in positions.iter().enumerate() {
                if i == j {
                    continue;
                }
                let mut d = xj - xi;
                for k in 0..D {
                    if let Some(l) = periodic[k] {
                        // The same floating-point operations as the cell list: (x_j − x_i) ± L.
                        let best = [-l, 0.0, l]
                            .into_iter()
                            .map(|s| d[k] + s)
                            .min_by(|a, b| a.abs().total_cmp(&b.abs()))
                            .expect("three candidates");
                        d[k] = best;
                    }
                }
                if d.norm_squared() < r2 {
                    row.push((j as u32, d));
                }
            }
            row
        })
        .collect();
    NeighbourGraph::from_rows(radius, rows)
}
