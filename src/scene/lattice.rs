//! Particles on a Cartesian lattice, and reproducible random disorder of a particle cloud.

use nalgebra::SVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Lattice points `lower + spacing · (i₀, …, i_{D−1})` for every integer index with
/// `0 ≤ i_k ≤ counts[k] − 1`, ordered with axis 0 fastest.
pub fn lattice_points<const D: usize>(
    lower: SVector<f64, D>,
    spacing: f64,
    counts: [usize; D],
) -> Vec<SVector<f64, D>> {
    let total: usize = counts.iter().product();
    let mut out = Vec::with_capacity(total);
    for flat in 0..total {
        let mut rest = flat;
        let mut x = lower;
        for k in 0..D {
            x[k] += spacing * (rest % counts[k]) as f64;
            rest /= counts[k];
        }
        out.push(x);
    }
    out
}

/// Moves every coordinate of every point by an independent uniform random amount in
/// [−amplitude, amplitude], from a ChaCha8 stream seeded with `seed` (the same seed gives
/// the same cloud on every machine and thread count).
pub fn perturb_points<const D: usize>(points: &mut [SVector<f64, D>], amplitude: f64, seed: u64) {
    if amplitude == 0.0 {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for x in points.iter_mut() {
        for k in 0..D {
            x[k] += amplitude * rng.random_range(-1.0..=1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_has_the_requested_counts_and_spacing() {
        let p = lattice_points::<2>(SVector::from([1.0, -1.0]), 0.5, [3, 2]);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], SVector::from([1.0, -1.0]));
        assert_eq!(p[2], SVector::from([2.0, -1.0]));
        assert_eq!(p[5], SVector::from([2.0, -0.5]));
    }

    #[test]
    fn perturbation_is_bounded_and_reproducible() {
        let base = lattice_points::<3>(SVector::zeros(), 1.0, [4, 4, 4]);
        let mut a = base.clone();
        let mut b = base.clone();
        perturb_points(&mut a, 0.2, 7);
        perturb_points(&mut b, 0.2, 7);
        assert_eq!(a, b);
        for (x, y) in a.iter().zip(&base) {
            assert!((x - y).amax() <= 0.2);
        }
        assert_ne!(a, base);
    }
}
