//! Polynomial exactness of every operator on disordered particle clouds, in 2D and 3D:
//! the corrected gradient on linear fields, the 2nd-order gradient and Laplacian on quadratics,
//! the cubic Laplacian on cubics — to round-off, at every particle that did not fall back.

use nalgebra::SVector;
use proptest::prelude::*;
use ryushi::kernel::{Kernel, KernelKind};
use ryushi::neighbours::{NeighbourGraph, NeighbourSearch};
use ryushi::operators::{
    Conditioning, StencilInput, correction_matrices, full_inverse_decoupled, gradient_corrected,
    laplacian_cubic, laplacian_standard, number_density_volumes, second_order,
};
use ryushi::scene::{lattice_points, perturb_points};

struct Cloud<const D: usize> {
    x: Vec<SVector<f64, D>>,
    graph: NeighbourGraph<D>,
    kernel: Kernel,
    volume: Vec<f64>,
}

fn cloud<const D: usize>(
    n: usize,
    disorder: f64,
    hdx: f64,
    kind: KernelKind,
    seed: u64,
) -> Cloud<D> {
    let dx = 1.0 / n as f64;
    // Offset from the origin so that exactness is not helped by small coordinates.
    let mut x = lattice_points::<D>(SVector::repeat(0.3), dx, [n + 1; D]);
    perturb_points(&mut x, disorder * dx, seed);
    let kernel = Kernel::new(kind, hdx * dx, D).unwrap();
    let graph = NeighbourSearch::new(kernel.support_radius())
        .unwrap()
        .build(&x)
        .unwrap();
    let volume = number_density_volumes(&graph, &kernel);
    Cloud {
        x,
        graph,
        kernel,
        volume,
    }
}

/// Particles whose support lies inside the cloud (at least one support radius from its edge).
fn interior<const D: usize>(c: &Cloud<D>, n: usize) -> Vec<usize> {
    let lo = 0.3 + c.kernel.support_radius() * 1.2;
    let hi = 0.3 + 1.0 - c.kernel.support_radius() * 1.2;
    let _ = n;
    (0..c.x.len())
        .filter(|&i| c.x[i].iter().all(|&v| v > lo && v < hi))
        .collect()
}

/// A polynomial of degree ≤ 3 with its gradient and Laplacian.
struct Poly<const D: usize> {
    c0: f64,
    c1: [f64; 3],
    c2: [[f64; 3]; 3],
    c3: [[[f64; 3]; 3]; 3],
}

impl<const D: usize> Poly<D> {
    fn new(coef: &[f64], degree: usize) -> Self {
        let mut it = coef.iter().copied().cycle();
        let mut p = Poly {
            c0: it.next().unwrap(),
            c1: [0.0; 3],
            c2: [[0.0; 3]; 3],
            c3: [[[0.0; 3]; 3]; 3],
        };
        for a in 0..D {
            p.c1[a] = it.next().unwrap();
            for b in 0..D {
                if degree >= 2 {
                    p.c2[a][b] = it.next().unwrap();
                }
                for c in 0..D {
                    if degree >= 3 {
                        p.c3[a][b][c] = it.next().unwrap();
                    }
                }
            }
        }
        p
    }
    fn value(&self, x: &SVector<f64, D>) -> f64 {
        let mut v = self.c0;
        for a in 0..D {
            v += self.c1[a] * x[a];
            for b in 0..D {
                v += self.c2[a][b] * x[a] * x[b];
                for c in 0..D {
                    v += self.c3[a][b][c] * x[a] * x[b] * x[c];
                }
            }
        }
        v
    }
    fn gradient(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        SVector::from_fn(|k, _| {
            let mut g = self.c1[k];
            for a in 0..D {
                g += (self.c2[k][a] + self.c2[a][k]) * x[a];
                for b in 0..D {
                    g += (self.c3[k][a][b] + self.c3[a][k][b] + self.c3[a][b][k]) * x[a] * x[b];
                }
            }
            g
        })
    }
    fn laplacian(&self, x: &SVector<f64, D>) -> f64 {
        let mut l = 0.0;
        for k in 0..D {
            l += 2.0 * self.c2[k][k];
            for a in 0..D {
                // ∂²/∂x_k² of c_abc x_a x_b x_c summed over all index placements.
                let t = self.c3[k][k][a] + self.c3[k][a][k] + self.c3[a][k][k];
                l += 2.0 * t * x[a];
            }
        }
        l
    }
}

const TOL: f64 = 1e-8;

/// Asserts |error(i)| < TOL · scale at every measured particle that did not fall back, and
/// that at most a tenth of them fell back.
fn check(name: &str, ids: &[usize], fallback: &[bool], scale: f64, error: impl Fn(usize) -> f64) {
    let used: Vec<usize> = ids.iter().copied().filter(|&i| !fallback[i]).collect();
    for &i in &used {
        let err = error(i);
        assert!(
            err < TOL * scale,
            "{name}: particle {i}: error {err:e} (scale {scale:e})"
        );
    }
    assert!(
        used.len() * 10 >= ids.len() * 9,
        "{name}: too many fallbacks"
    );
}

fn check_gradient<const D: usize>(
    name: &str,
    c: &Cloud<D>,
    ids: &[usize],
    fallback: &[bool],
    got: &[SVector<f64, D>],
    p: &Poly<D>,
) {
    let scale = ids
        .iter()
        .map(|&i| p.gradient(&c.x[i]).norm())
        .fold(1.0, f64::max);
    check(name, ids, fallback, scale, |i| {
        (got[i] - p.gradient(&c.x[i])).norm()
    });
}

fn check_laplacian<const D: usize>(
    name: &str,
    c: &Cloud<D>,
    ids: &[usize],
    fallback: &[bool],
    got: &[f64],
    p: &Poly<D>,
) {
    let scale = ids
        .iter()
        .map(|&i| p.laplacian(&c.x[i]).abs())
        .fold(1.0, f64::max);
    check(name, ids, fallback, scale, |i| {
        (got[i] - p.laplacian(&c.x[i])).abs()
    });
}

fn exactness<const D: usize>(
    n: usize,
    disorder: f64,
    hdx: f64,
    kind: KernelKind,
    seed: u64,
    coef: &[f64],
) {
    let c = cloud::<D>(n, disorder, hdx, kind, seed);
    let ids = interior(&c, n);
    assert!(!ids.is_empty());
    let input = StencilInput::new(&c.graph, &c.kernel, &c.volume).unwrap();
    let limits = Conditioning::default();
    let corr = correction_matrices(&input, limits.min_moment_singular_value);

    let linear = Poly::<D>::new(coef, 1);
    let phi: Vec<f64> = c.x.iter().map(|x| linear.value(x)).collect();
    let gc = gradient_corrected(&input, &corr);
    check_gradient(
        "gradient_corrected",
        &c,
        &ids,
        &gc.fallback,
        &gc.apply(&c.graph, &phi),
        &linear,
    );

    let quad = Poly::<D>::new(coef, 2);
    let phi: Vec<f64> = c.x.iter().map(|x| quad.value(x)).collect();
    let so = second_order(&input, &corr, limits.max_second_order_condition);
    check_gradient(
        "gradient_2nd",
        &c,
        &ids,
        &so.gradient.fallback,
        &so.gradient.apply(&c.graph, &phi),
        &quad,
    );
    check_laplacian(
        "laplacian_2nd",
        &c,
        &ids,
        &so.laplacian.fallback,
        &so.laplacian.apply(&c.graph, &phi),
        &quad,
    );

    let cubic = Poly::<D>::new(coef, 3);
    let phi: Vec<f64> = c.x.iter().map(|x| cubic.value(x)).collect();
    let lc = laplacian_cubic(
        &input,
        limits.max_cubic_condition,
        &laplacian_standard(&input),
    );
    check_laplacian(
        "laplacian_cubic",
        &c,
        &ids,
        &lc.fallback,
        &lc.apply(&c.graph, &phi),
        &cubic,
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn operators_are_exact_for_polynomials_of_their_order_on_disordered_2d_clouds(
        seed in 0u64..10_000,
        disorder in 0.0f64..0.3,
        hdx in 1.3f64..2.0,
        coef in prop::collection::vec(-2.0f64..2.0, 8),
    ) {
        exactness::<2>(16, disorder, hdx, KernelKind::WendlandC2, seed, &coef);
    }

    #[test]
    fn operators_are_exact_for_polynomials_of_their_order_on_disordered_3d_clouds(
        seed in 0u64..10_000,
        disorder in 0.0f64..0.3,
        coef in prop::collection::vec(-2.0f64..2.0, 11),
    ) {
        exactness::<3>(9, disorder, 1.3, KernelKind::WendlandC2, seed, &coef);
    }
}

#[test]
fn exactness_holds_for_every_kernel() {
    let coef = [0.5, -1.0, 0.25, 1.5, -0.75, 2.0, 0.1, -0.3];
    for kind in KernelKind::ALL {
        let hdx = if kind == KernelKind::QuinticSpline {
            1.1
        } else {
            1.5
        };
        exactness::<2>(14, 0.2, hdx, kind, 42, &coef);
    }
}

#[test]
fn published_full_inverse_is_exact_for_quadratics_on_a_lattice_but_not_on_a_disordered_cloud() {
    let coef = [0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 3.0];
    let quad = Poly::<2>::new(&coef, 2); // φ = x² + 2xy + 3y²: ∇²φ = 8
    assert_eq!(quad.laplacian(&SVector::zeros()), 8.0);
    let mut worst = [0.0f64; 2];
    for (k, disorder) in [0.0, 0.2].into_iter().enumerate() {
        let c = cloud::<2>(16, disorder, 1.5, KernelKind::WendlandC2, 11);
        let ids = interior(&c, 16);
        let input = StencilInput::new(&c.graph, &c.kernel, &c.volume).unwrap();
        let corr = correction_matrices(&input, 0.3);
        let fi = full_inverse_decoupled(&input, &corr, 1e3);
        let phi: Vec<f64> = c.x.iter().map(|x| quad.value(x)).collect();
        let lap = fi.apply(&c.graph, &phi);
        worst[k] = ids
            .iter()
            .map(|&i| (lap[i] - 8.0).abs())
            .fold(0.0, f64::max);
    }
    assert!(worst[0] < 1e-9, "lattice: {:e}", worst[0]);
    // NOTES §2.4: an O(ε²)·|H| floor, about 1e-1 at 20 % disorder.
    assert!(worst[1] > 1e-3, "disordered: {:e}", worst[1]);
}

#[test]
fn stencils_do_not_depend_on_the_thread_count() {
    let build = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let c = cloud::<2>(40, 0.2, 1.5, KernelKind::WendlandC2, 5);
                let input = StencilInput::new(&c.graph, &c.kernel, &c.volume).unwrap();
                let corr = correction_matrices(&input, 0.3);
                let so = second_order(&input, &corr, 1e5);
                let cubic = laplacian_cubic(&input, 1e8, &so.laplacian);
                let phi: Vec<f64> = c.x.iter().map(|x| (3.0 * x[0]).sin() * x[1]).collect();
                let applied = cubic.apply(&c.graph, &phi);
                (
                    c.volume,
                    so.gradient.weights,
                    so.laplacian.weights,
                    cubic.weights,
                    applied,
                )
            })
    };
    assert_eq!(build(1), build(2));
}
