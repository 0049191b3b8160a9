//! Geometry of the case shapes: which points a shape contains, its bounding box, and the
//! lattice points that fill it.

use super::model::ShapeSpec;

/// The particle lattice: points origin + (i + ½)Δx for integer vectors i.
#[derive(Debug, Clone)]
pub struct Lattice {
    /// Lattice origin (m).
    pub origin: Vec<f64>,
    /// Spacing Δx (m).
    pub spacing: f64,
    /// Wall layers of a `box_shell` that does not say (enough for a full kernel support).
    pub default_layers: usize,
}

/// Most lattice points a case may make (guards memory against a mistyped spacing).
pub const MAX_LATTICE_POINTS: f64 = 5e7;

impl Lattice {
    /// The position of lattice index `i`.
    pub fn point(&self, i: &[i64]) -> Vec<f64> {
        i.iter()
            .zip(&self.origin)
            .map(|(&k, o)| o + (k as f64 + 0.5) * self.spacing)
            .collect()
    }

    /// The index of the lattice point nearest to `x` (the inverse of [`Lattice::point`]).
    pub fn cell_of(&self, x: &[f64]) -> Vec<i64> {
        x.iter()
            .zip(&self.origin)
            .map(|(&v, o)| ((v - o) / self.spacing - 0.5).round() as i64)
            .collect()
    }

    /// The index range [first, last] of lattice points with coordinate in [lo, hi] on an axis.
    fn range(&self, axis: usize, lo: f64, hi: f64) -> (i64, i64) {
        let o = self.origin[axis];
        (
            ((lo - o) / self.spacing - 0.5).ceil() as i64,
            ((hi - o) / self.spacing - 0.5).floor() as i64,
        )
    }

    /// Number of lattice points in the box [lo, hi].
    pub fn count_in(&self, lo: &[f64], hi: &[f64]) -> f64 {
        (0..lo.len())
            .map(|k| {
                let (a, b) = self.range(k, lo[k], hi[k]);
                (b - a + 1).max(0) as f64
            })
            .product()
    }

    /// Lattice indices of the points of `shape`, axis 0 fastest.
    pub fn fill(&self, shape: &ShapeSpec) -> Vec<Vec<i64>> {
        let (lo, hi) = bounding_box(shape, self);
        let dim = lo.len();
        let ranges: Vec<(i64, i64)> = (0..dim).map(|k| self.range(k, lo[k], hi[k])).collect();
        if ranges.iter().any(|(a, b)| b < a) {
            return Vec::new();
        }
        let mut out = Vec::new();
        let mut idx: Vec<i64> = ranges.iter().map(|r| r.0).collect();
        loop {
            if contains(shape, &self.point(&idx), self) {
                out.push(idx.clone());
            }
            let mut k = 0;
            loop {
                if k == dim {
                    return out;
                }
                idx[k] += 1;
                if idx[k] <= ranges[k].1 {
                    break;
                }
                idx[k] = ranges[k].0;
                k += 1;
            }
        }
    }
}

/// Layers of a box shell on `lattice`.
pub fn shell_layers(layers: Option<usize>, lattice: &Lattice) -> usize {
    layers.unwrap_or(lattice.default_layers)
}

/// An axis-aligned box that contains `shape`.
pub fn bounding_box(shape: &ShapeSpec, lattice: &Lattice) -> (Vec<f64>, Vec<f64>) {
    match shape {
        ShapeSpec::Box { lower, upper } => (lower.clone(), upper.clone()),
        ShapeSpec::Ball { center, radius } => (
            center.iter().map(|c| c - radius).collect(),
            center.iter().map(|c| c + radius).collect(),
        ),
        ShapeSpec::Polygon { vertices } => {
            let mut lo = vec![f64::INFINITY; 2];
            let mut hi = vec![f64::NEG_INFINITY; 2];
            for v in vertices {
                for k in 0..2 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            (lo, hi)
        }
        ShapeSpec::BoxShell {
            lower,
            upper,
            layers,
            ..
        } => {
            let t = shell_layers(*layers, lattice) as f64 * lattice.spacing;
            (
                lower.iter().map(|v| v - t).collect(),
                upper.iter().map(|v| v + t).collect(),
            )
        }
        ShapeSpec::Union(parts) => {
            let boxes: Vec<_> = parts.iter().map(|p| bounding_box(p, lattice)).collect();
            let dim = boxes[0].0.len();
            (
                (0..dim)
                    .map(|k| boxes.iter().map(|b| b.0[k]).fold(f64::INFINITY, f64::min))
                    .collect(),
                (0..dim)
                    .map(|k| {
                        boxes
                            .iter()
                            .map(|b| b.1[k])
                            .fold(f64::NEG_INFINITY, f64::max)
                    })
                    .collect(),
            )
        }
        ShapeSpec::Difference(parts) => bounding_box(&parts[0], lattice),
    }
}

/// Whether `x` is inside `shape` (boxes and balls open, polygons by the even–odd rule).
pub fn contains(shape: &ShapeSpec, x: &[f64], lattice: &Lattice) -> bool {
    let inside_box = |lo: &[f64], hi: &[f64]| {
        x.iter()
            .zip(lo.iter().zip(hi))
            .all(|(v, (a, b))| v > a && v < b)
    };
    match shape {
        ShapeSpec::Box { lower, upper } => inside_box(lower, upper),
        ShapeSpec::Ball { center, radius } => {
            x.iter()
                .zip(center)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                < radius * radius
        }
        ShapeSpec::Polygon { vertices } => {
            // Even–odd rule: count crossings of the ray from x towards +x.
            let mut inside = false;
            let n = vertices.len();
            for i in 0..n {
                let (a, b) = (vertices[i], vertices[(i + n - 1) % n]);
                if (a[1] > x[1]) != (b[1] > x[1]) {
                    let t = (x[1] - a[1]) / (b[1] - a[1]);
                    if x[0] < a[0] + t * (b[0] - a[0]) {
                        inside = !inside;
                    }
                }
            }
            inside
        }
        ShapeSpec::BoxShell {
            lower,
            upper,
            layers,
            open,
        } => {
            let t = shell_layers(*layers, lattice) as f64 * lattice.spacing;
            let outer_lo: Vec<f64> = lower.iter().map(|v| v - t).collect();
            let outer_hi: Vec<f64> = upper.iter().map(|v| v + t).collect();
            if !inside_box(&outer_lo, &outer_hi) {
                return false;
            }
            let beyond: Vec<usize> = (0..x.len())
                .filter(|&k| x[k] <= lower[k] || x[k] >= upper[k])
                .collect();
            match (beyond.as_slice(), open) {
                ([], _) => false,
                // Straight across the open face: left empty.
                ([k], Some((axis, up))) if k == axis => {
                    if *up {
                        x[*k] < upper[*k]
                    } else {
                        x[*k] > lower[*k]
                    }
                }
                _ => true,
            }
        }
        ShapeSpec::Union(parts) => parts.iter().any(|p| contains(p, x, lattice)),
        ShapeSpec::Difference(parts) => {
            contains(&parts[0], x, lattice) && !parts[1..].iter().any(|p| contains(p, x, lattice))
        }
    }
}

/// The outward wall normal of a box shell at `x` (the normalised sum of the normals of the
/// faces `x` lies beyond, as [`crate::boundary::box_walls`]); `None` for other shapes.
pub fn shell_normal(shape: &ShapeSpec, x: &[f64]) -> Option<Vec<f64>> {
    let ShapeSpec::BoxShell { lower, upper, .. } = shape else {
        return None;
    };
    let mut n: Vec<f64> = (0..x.len())
        .map(|k| {
            if x[k] <= lower[k] {
                -1.0
            } else if x[k] >= upper[k] {
                1.0
            } else {
                0.0
            }
        })
        .collect();
    let len = n.iter().map(|v| v * v).sum::<f64>().sqrt();
    if len == 0.0 {
        return None;
    }
    n.iter_mut().for_each(|v| *v /= len);
    Some(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(dx: f64) -> Lattice {
        Lattice {
            origin: vec![0.0, 0.0],
            spacing: dx,
            default_layers: 3,
        }
    }

    #[test]
    fn a_box_fills_its_lattice_points() {
        let l = lattice(0.1);
        let b = ShapeSpec::Box {
            lower: vec![0.0, 0.0],
            upper: vec![1.0, 0.5],
        };
        assert_eq!(l.fill(&b).len(), 10 * 5);
    }

    #[test]
    fn a_closed_shell_matches_box_walls_and_an_open_top_drops_the_lid() {
        let l = lattice(0.1);
        let closed = ShapeSpec::BoxShell {
            lower: vec![0.0, 0.0],
            upper: vec![1.0, 1.0],
            layers: None,
            open: None,
        };
        let walls = crate::boundary::box_walls::<2>(
            nalgebra::SVector::zeros(),
            nalgebra::SVector::from([1.0, 1.0]),
            0.1,
            3,
        );
        assert_eq!(l.fill(&closed).len(), walls.len());
        let open = ShapeSpec::BoxShell {
            lower: vec![0.0, 0.0],
            upper: vec![1.0, 1.0],
            layers: None,
            open: Some((1, true)),
        };
        assert_eq!(l.fill(&open).len(), walls.len() - 10 * 3);
    }

    #[test]
    fn a_difference_of_boxes_is_their_shell_and_a_union_adds_up() {
        let l = lattice(0.1);
        let outer = ShapeSpec::Box {
            lower: vec![-0.3, -0.3],
            upper: vec![1.3, 1.3],
        };
        let inner = ShapeSpec::Box {
            lower: vec![0.0, 0.0],
            upper: vec![1.0, 1.0],
        };
        let diff = ShapeSpec::Difference(vec![outer.clone(), inner.clone()]);
        assert_eq!(l.fill(&diff).len(), 16 * 16 - 10 * 10);
        let union = ShapeSpec::Union(vec![diff, inner]);
        assert_eq!(l.fill(&union).len(), l.fill(&outer).len());
    }

    #[test]
    fn a_square_polygon_fills_like_a_box_and_a_disc_has_about_its_area() {
        let l = lattice(0.05);
        let square = ShapeSpec::Polygon {
            vertices: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        };
        assert_eq!(l.fill(&square).len(), 400);
        let disc = ShapeSpec::Ball {
            center: vec![0.5, 0.5],
            radius: 0.4,
        };
        let area = l.fill(&disc).len() as f64 * 0.05 * 0.05;
        assert!((area - std::f64::consts::PI * 0.16).abs() < 0.02, "{area}");
    }
}
