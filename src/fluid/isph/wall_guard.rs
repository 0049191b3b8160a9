//! The wall guard: a fluid particle that the step would bring closer to a wall particle than a
//! fraction of its spacing is put back to that distance along the pair's line, and loses its
//! velocity towards the wall particle (relative to the wall's). It is the particle collision
//! model of MPS (Koshizuka & Oka 1996; Lee et al. 2011, *Comput. Methods Appl. Mech. Engrg.*
//! 200, §2.4) between a fluid and a wall particle, with no restitution. With incompressible
//! pressures a fluid particle that reached the wall's rows at an impact is not pushed out again
//! (inside a wall it sees only walls, whose pressures come from the fluid above it): the guard
//! keeps it from crossing. It acts on pairs closer than the lattice's ever are (a fluid
//! particle on a wall sits a spacing from the first row), so flows that do not hit walls hard
//! are unchanged to the bit.

use crate::neighbours::NeighbourGraph;
use nalgebra::SVector;
use rayon::prelude::*;

/// Applies the guard to the step's displacements `step` (x_i → x_i + step_i) and new
/// velocities `velocity` of the fluid particles (`is_fluid`), against the wall particles of
/// `graph` (displacements from the step's start; walls do not move within it), whose
/// velocities are `wall_velocity`. A fluid particle's spacing is V_i^{1/D}; the guard distance
/// `fraction` of it. Returns how many fluid particles it moved.
pub(super) fn guard_walls<const D: usize>(
    graph: &NeighbourGraph<D>,
    is_fluid: &[bool],
    volume: &[f64],
    wall_velocity: &[SVector<f64, D>],
    fraction: f64,
    step: &mut [SVector<f64, D>],
    velocity: &mut [SVector<f64, D>],
) -> usize {
    let corrected: Vec<Option<(SVector<f64, D>, SVector<f64, D>)>> = (0..graph.len())
        .into_par_iter()
        .map(|i| {
            if !is_fluid[i] {
                return None;
            }
            let r_min = fraction * volume[i].powf(1.0 / D as f64);
            let (mut dx, mut u) = (step[i], velocity[i]);
            let mut touched = false;
            for (&j, d) in graph.neighbours_of(i).iter().zip(graph.displacements_of(i)) {
                let j = j as usize;
                if is_fluid[j] {
                    continue;
                }
                // From the wall particle to where the fluid particle would go.
                let e = dx - d;
                let r = e.norm();
                if r >= r_min || r == 0.0 {
                    continue;
                }
                let n = e / r;
                dx += n * (r_min - r);
                let approach = (u - wall_velocity[j]).dot(&n);
                if approach < 0.0 {
                    u -= n * approach;
                }
                touched = true;
            }
            touched.then_some((dx, u))
        })
        .collect();
    let mut moved = 0;
    for (i, c) in corrected.into_iter().enumerate() {
        if let Some((dx, u)) = c {
            step[i] = dx;
            velocity[i] = u;
            moved += 1;
        }
    }
    moved
}
