//! Layers of wall (dummy) particles around an axis-aligned box, so that fluid particles near
//! the wall have a full kernel support (Shao & Lo 2003; NOTES §1.6 option 1).

use nalgebra::SVector;

/// One wall particle: its position and the face of the box it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLayer<const D: usize> {
    /// Position of the wall particle.
    pub position: SVector<f64, D>,
    /// The face: `(axis, upper)`, e.g. `(1, true)` for the top wall in 2D. Edge and corner
    /// particles belong to the face of the highest axis they lie beyond.
    pub face: (usize, bool),
    /// Which layer, 0 next to the fluid.
    pub layer: usize,
    /// Outward unit normal of the box at the particle: ±e_k for a face, the normalised sum of
    /// the faces' normals at an edge or corner.
    pub normal: SVector<f64, D>,
}

/// Wall particles filling `layers` layers of spacing `dx` outside the box [lower, upper], on the
/// lattice `lower + (i + ½) dx` that also fills the box's interior (so wall and fluid particles
/// sit on one lattice), corners included.
pub fn box_walls<const D: usize>(
    lower: SVector<f64, D>,
    upper: SVector<f64, D>,
    dx: f64,
    layers: usize,
) -> Vec<WallLayer<D>> {
    let n: [i64; D] = std::array::from_fn(|k| ((upper[k] - lower[k]) / dx).round() as i64);
    let l = layers as i64;
    let side: [i64; D] = std::array::from_fn(|k| n[k] + 2 * l);
    let total: i64 = side.iter().product();
    let mut out = Vec::new();
    for flat in 0..total {
        let mut rest = flat;
        let mut idx = [0i64; D];
        for k in 0..D {
            idx[k] = rest % side[k] - l;
            rest /= side[k];
        }
        let outside: Vec<usize> = (0..D).filter(|&k| idx[k] < 0 || idx[k] >= n[k]).collect();
        let Some(&axis) = outside.last() else {
            continue;
        };
        let depth = outside
            .iter()
            .map(|&k| {
                if idx[k] < 0 {
                    -idx[k] - 1
                } else {
                    idx[k] - n[k]
                }
            })
            .max()
            .expect("outside on some axis") as usize;
        let mut normal = SVector::<f64, D>::zeros();
        for &k in &outside {
            normal[k] = if idx[k] < 0 { -1.0 } else { 1.0 };
        }
        out.push(WallLayer {
            position: SVector::from_fn(|k, _| lower[k] + (idx[k] as f64 + 0.5) * dx),
            face: (axis, idx[axis] >= n[axis]),
            layer: depth,
            normal: normal.normalize(),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_shell_has_the_right_count_and_faces() {
        let w = box_walls::<2>(SVector::zeros(), SVector::from([1.0, 1.0]), 0.1, 3);
        assert_eq!(w.len(), 16 * 16 - 10 * 10);
        let top = w.iter().filter(|p| p.face == (1, true)).count();
        assert_eq!(top, 16 * 3);
        assert!(w.iter().all(|p| p.layer < 3));
        assert!(w.iter().all(|p| {
            let x = p.position;
            !(x[0] > 0.0 && x[0] < 1.0 && x[1] > 0.0 && x[1] < 1.0)
        }));
    }
}
