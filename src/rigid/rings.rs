//! Body-fitted particles of a disc: concentric rings whose outermost ring lies Δx/2 inside the
//! circle at every resolution, unlike the lattice points inside a circle, whose staircase
//! outline changes with Δx (a falling disc on the lattice sank 8 % faster at D/Δx = 25 than at
//! 20 and 50). The cylinder validation also uses them for the fluid round a fixed cylinder.

use nalgebra::SVector;

/// One particle of [`body_fitted_rings`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingParticle {
    /// Position relative to the disc's centre.
    pub offset: SVector<f64, 2>,
    /// Depth below the circle (positive: inside, a body or wall particle; negative: a fluid
    /// particle that far outside).
    pub depth: f64,
    /// The area of its share of the ring, 2π r Δx / n.
    pub volume: f64,
}

/// A disc of radius `radius` and the fluid around it as concentric rings of particles spaced
/// `dx` apart radially: inner rings at r = R − (k + ½)Δx down to a depth `inner_depth` (at
/// least one ring; where they reach the centre, what is left of the disc is one particle there)
/// and `fluid_rings` rings at r = R + (k + ½)Δx. Ring k holds n = round(2π r/Δx) particles (a
/// spacing along the ring within a few per cent of Δx), each with the area 2π r Δx/n of its
/// share of the annulus, so that the rings fill exactly the annulus R − K Δx ≤ r ≤ R + K_f Δx
/// and the surface is the circle r = R at every resolution. Successive rings are turned by half
/// a spacing against each other, so that no two sit on one ray (as in a hexagonal packing).
/// Every ring's particles lie at the angles `axis` + 2π (m + turn)/n, so that each ring is
/// mirror-symmetric about the line through the centre at the angle `axis` (π/2: the vertical,
/// the symmetry a body falling under gravity needs).
pub fn body_fitted_rings(
    radius: f64,
    dx: f64,
    inner_depth: f64,
    fluid_rings: usize,
    axis: f64,
) -> Vec<RingParticle> {
    use std::f64::consts::PI;
    let mut rings = Vec::new();
    let push_ring = |rings: &mut Vec<RingParticle>, r: f64, depth: f64, k: usize| {
        let n = ((2.0 * PI * r / dx).round() as usize).max(1);
        let volume = 2.0 * PI * r * dx / n as f64;
        let turn = if k % 2 == 1 { 0.5 } else { 0.0 };
        for m in 0..n {
            let angle = axis + 2.0 * PI * (m as f64 + turn) / n as f64;
            rings.push(RingParticle {
                offset: SVector::from([r * angle.cos(), r * angle.sin()]),
                depth,
                volume,
            });
        }
    };
    let mut k = 0;
    loop {
        let depth = (k as f64 + 0.5) * dx;
        let r = radius - depth;
        if k > 0 && depth > inner_depth + 1e-9 * dx {
            break;
        }
        if r < 0.5 * dx {
            // What is left of the disc, r < R − kΔx, as one particle at the centre.
            let rest = radius - k as f64 * dx;
            if rest > 0.25 * dx {
                rings.push(RingParticle {
                    offset: SVector::zeros(),
                    depth: radius,
                    volume: PI * rest * rest,
                });
            }
            break;
        }
        push_ring(&mut rings, r, depth, k);
        k += 1;
    }
    for k in 0..fluid_rings {
        let depth = -(k as f64 + 0.5) * dx;
        push_ring(&mut rings, radius - depth, depth, k + 1);
    }
    rings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_fitted_rings_fill_their_annuli_and_put_the_surface_on_the_circle() {
        use std::f64::consts::PI;
        for resolution in [5usize, 10, 13, 16] {
            let dx = 1.0 / resolution as f64;
            let (radius, depth, fluid) = (0.5, 3.5 * dx, 3);
            let rings = body_fitted_rings(radius, dx, depth, fluid, 0.0);
            // The wall rings fill R − K_w Δx ≤ r ≤ R (the whole disc where they reach the
            // centre), the fluid rings R ≤ r ≤ R + 3Δx: exactly, as areas.
            let wall: Vec<_> = rings.iter().filter(|r| r.depth > 0.0).collect();
            let wall_area: f64 = wall.iter().map(|r| r.volume).sum();
            let deepest = wall.iter().map(|r| r.depth).fold(0.0, f64::max);
            let inner = if deepest >= radius {
                0.0
            } else {
                radius - deepest - 0.5 * dx
            };
            let expected = PI * (radius * radius - inner * inner);
            assert!(
                (wall_area - expected).abs() < 1e-12,
                "D/Δx {resolution}: wall area {wall_area} vs {expected}"
            );
            let fluid_area: f64 = rings
                .iter()
                .filter(|r| r.depth < 0.0)
                .map(|r| r.volume)
                .sum();
            let outer = radius + fluid as f64 * dx;
            assert!((fluid_area - PI * (outer * outer - radius * radius)).abs() < 1e-12);
            for r in &rings {
                let dist = r.offset.norm();
                if r.depth > 0.0 {
                    assert!(dist < radius, "a wall particle outside the circle");
                    assert!((dist - (radius - r.depth)).abs() < 1e-12 || dist == 0.0);
                } else {
                    assert!((dist - (radius - r.depth)).abs() < 1e-12);
                }
                // Every particle's share of its ring is within 10 % of a lattice cell.
                if dist > 0.0 {
                    assert!(
                        (r.volume / (dx * dx) - 1.0).abs() < 0.1,
                        "volume {}",
                        r.volume
                    );
                }
            }
            // Nearest neighbours no closer than 0.8 Δx (no crowding between the rings).
            for (a, p) in rings.iter().enumerate() {
                for q in &rings[a + 1..] {
                    assert!((p.offset - q.offset).norm() > 0.8 * dx);
                }
            }
        }
    }
    #[test]
    fn rings_about_the_vertical_are_mirror_symmetric_about_it() {
        for resolution in [5usize, 10, 13, 16, 25] {
            let dx = 1.0 / resolution as f64;
            let rings = body_fitted_rings(0.5, dx, f64::INFINITY, 0, std::f64::consts::FRAC_PI_2);
            for p in &rings {
                let mirror = SVector::from([-p.offset[0], p.offset[1]]);
                assert!(
                    rings.iter().any(|q| (q.offset - mirror).norm() < 1e-12),
                    "D/Δx {resolution}: no mirror image of {:?}",
                    p.offset
                );
            }
        }
    }
}
