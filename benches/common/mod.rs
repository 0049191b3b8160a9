//! Shared set-up for the benchmarks: a disordered 2D lattice with h = 1.5Δx (Wendland C2,
//! support radius 3Δx, about 28 neighbours per particle), the set-up of the operator study.

use nalgebra::SVector;
use ryushi::kernel::{Kernel, KernelKind};
use ryushi::scene::{lattice_points, perturb_points};

/// `side`² particles at spacing 1/side with 20 % disorder, and the kernel.
pub fn cloud(side: usize) -> (Vec<SVector<f64, 2>>, Kernel) {
    let dx = 1.0 / side as f64;
    let mut x = lattice_points::<2>(SVector::zeros(), dx, [side, side]);
    perturb_points(&mut x, 0.2 * dx, 1);
    let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2).expect("valid kernel");
    (x, kernel)
}
