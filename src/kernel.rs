//! Smoothing kernels W(r, h) and their radial derivative dW/dr, normalised so that
//! ∫ W dV = 1 in 2D and 3D.
//!
//! Each kernel is written as W(r, h) = σ_D / h^D · f(q) with q = r / h, a compact shape
//! function f and a normalisation σ_D fixed by the unit-integral condition:
//!
//! | kernel | f(q) | support | σ₂ | σ₃ | source |
//! |---|---|---|---|---|---|
//! | cubic spline | 1 − 1.5q² + 0.75q³ (q<1), 0.25(2−q)³ (q<2) | 2h | 10/(7π) | 1/π | Monaghan & Lattanzio (1985) |
//! | quintic spline | (3−q)⁵ − 6(2−q)⁵ + 15(1−q)⁵ (terms where positive) | 3h | 7/(478π) | 1/(120π) | Morris, Fox & Zhu (1997) |
//! | Wendland C2 | (1 − q/2)⁴ (2q + 1) | 2h | 7/(4π) | 21/(16π) | Wendland (1995); Dehnen & Aly (2012) |
//! | Wendland C4 | (1 − q/2)⁶ (35q²/12 + 3q + 1) | 2h | 9/(4π) | 495/(256π) | Wendland (1995); Dehnen & Aly (2012) |

use crate::{Error, Result};
use nalgebra::SVector;
use std::f64::consts::PI;

/// Which smoothing kernel to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum KernelKind {
    /// M4 cubic B-spline (Monaghan & Lattanzio 1985), support 2h.
    CubicSpline,
    /// M6 quintic B-spline (Morris, Fox & Zhu 1997), support 3h.
    QuinticSpline,
    /// Wendland C2 (Wendland 1995), support 2h.
    WendlandC2,
    /// Wendland C4 (Wendland 1995), support 2h.
    WendlandC4,
}

impl KernelKind {
    /// Every kernel, in the order they are listed to users.
    pub const ALL: [KernelKind; 4] = [
        KernelKind::CubicSpline,
        KernelKind::QuinticSpline,
        KernelKind::WendlandC2,
        KernelKind::WendlandC4,
    ];

    /// The name used in case files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::CubicSpline => "cubic_spline",
            KernelKind::QuinticSpline => "quintic_spline",
            KernelKind::WendlandC2 => "wendland_c2",
            KernelKind::WendlandC4 => "wendland_c4",
        }
    }

    /// Parses a kernel name as written by [`KernelKind::name`].
    pub fn from_name(name: &str) -> Result<Self> {
        crate::error::parse_name("kernel", name, &KernelKind::ALL, KernelKind::name)
    }

    /// Support radius in units of h: W(r) = 0 for r ≥ support_factor · h.
    pub fn support_factor(self) -> f64 {
        match self {
            KernelKind::QuinticSpline => 3.0,
            _ => 2.0,
        }
    }

    /// Normalisation σ_D (see the module table); `None` for a dimension other than 2 or 3.
    fn sigma(self, dim: usize) -> Option<f64> {
        let s = match (self, dim) {
            (KernelKind::CubicSpline, 2) => 10.0 / (7.0 * PI),
            (KernelKind::CubicSpline, 3) => 1.0 / PI,
            (KernelKind::QuinticSpline, 2) => 7.0 / (478.0 * PI),
            (KernelKind::QuinticSpline, 3) => 1.0 / (120.0 * PI),
            (KernelKind::WendlandC2, 2) => 7.0 / (4.0 * PI),
            (KernelKind::WendlandC2, 3) => 21.0 / (16.0 * PI),
            (KernelKind::WendlandC4, 2) => 9.0 / (4.0 * PI),
            (KernelKind::WendlandC4, 3) => 495.0 / (256.0 * PI),
            _ => return None,
        };
        Some(s)
    }

    /// Shape function f(q) (module table).
    #[inline]
    fn shape(self, q: f64) -> f64 {
        match self {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    1.0 - 1.5 * q * q + 0.75 * q * q * q
                } else if q < 2.0 {
                    0.25 * (2.0 - q).powi(3)
                } else {
                    0.0
                }
            }
            KernelKind::QuinticSpline => {
                let t = |a: f64| if q < a { (a - q).powi(5) } else { 0.0 };
                t(3.0) - 6.0 * t(2.0) + 15.0 * t(1.0)
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    (1.0 - 0.5 * q).powi(4) * (2.0 * q + 1.0)
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC4 => {
                if q < 2.0 {
                    (1.0 - 0.5 * q).powi(6) * (35.0 / 12.0 * q * q + 3.0 * q + 1.0)
                } else {
                    0.0
                }
            }
        }
    }

    /// Derivative of the shape function, df/dq.
    #[inline]
    fn shape_derivative(self, q: f64) -> f64 {
        match self {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    -3.0 * q + 2.25 * q * q
                } else if q < 2.0 {
                    -0.75 * (2.0 - q).powi(2)
                } else {
                    0.0
                }
            }
            KernelKind::QuinticSpline => {
                let t = |a: f64| if q < a { (a - q).powi(4) } else { 0.0 };
                -5.0 * (t(3.0) - 6.0 * t(2.0) + 15.0 * t(1.0))
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    -5.0 * q * (1.0 - 0.5 * q).powi(3)
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC4 => {
                if q < 2.0 {
                    -(14.0 / 3.0) * q * (1.0 + 2.5 * q) * (1.0 - 0.5 * q).powi(5)
                } else {
                    0.0
                }
            }
        }
    }
}

/// A kernel of a given kind and smoothing length, normalised for one dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kernel {
    kind: KernelKind,
    h: f64,
    inv_h: f64,
    /// σ_D / h^D.
    norm: f64,
    support: f64,
}

impl Kernel {
    /// A kernel of `kind` with smoothing length `h` for `dim` spatial dimensions.
    ///
    /// Errors when `h` is not a positive finite number or `dim` is not 2 or 3.
    pub fn new(kind: KernelKind, h: f64, dim: usize) -> Result<Self> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::invalid(
                format!("smoothing length h = {h}"),
                "a positive finite length",
            ));
        }
        let sigma = kind
            .sigma(dim)
            .ok_or_else(|| Error::invalid(format!("dimension {dim}"), "2 or 3"))?;
        Ok(Kernel {
            kind,
            h,
            inv_h: 1.0 / h,
            norm: sigma / h.powi(dim as i32),
            support: kind.support_factor() * h,
        })
    }

    /// The kernel's kind.
    pub fn kind(&self) -> KernelKind {
        self.kind
    }

    /// The smoothing length h.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The support radius: W(r) = 0 for r ≥ this.
    pub fn support_radius(&self) -> f64 {
        self.support
    }

    /// W(r, h).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        self.norm * self.kind.shape(r * self.inv_h)
    }

    /// dW/dr at distance r (≤ 0 for every kernel here).
    #[inline]
    pub fn dw_dr(&self, r: f64) -> f64 {
        self.norm * self.inv_h * self.kind.shape_derivative(r * self.inv_h)
    }

    /// ∇W evaluated at the point `x` (with `r = |x|` given): dW/dr · x / r, zero at x = 0.
    ///
    /// With `x = x_i − x_j` this is ∇_i W_ij, the gradient with respect to particle i.
    #[inline]
    pub fn gradient<const D: usize>(&self, x: &SVector<f64, D>, r: f64) -> SVector<f64, D> {
        if r > 0.0 {
            x * (self.dw_dr(r) / r)
        } else {
            SVector::zeros()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Midpoint-rule integral of `f(x)` over the cube [−R, R]^D with `n` cells a side.
    fn cube_integral<const D: usize>(
        radius: f64,
        n: usize,
        f: impl Fn(&SVector<f64, D>) -> SVector<f64, 4>,
    ) -> SVector<f64, 4> {
        let cell = 2.0 * radius / n as f64;
        let total = n.pow(D as u32);
        let mut sum = SVector::<f64, 4>::zeros();
        for idx in 0..total {
            let mut rest = idx;
            let mut x = SVector::<f64, D>::zeros();
            for k in 0..D {
                x[k] = -radius + (rest % n) as f64 * cell + 0.5 * cell;
                rest /= n;
            }
            sum += f(&x);
        }
        sum * cell.powi(D as i32)
    }

    fn check_moments<const D: usize>(kind: KernelKind, n: usize) {
        let h = 0.7;
        let k = Kernel::new(kind, h, D).unwrap();
        let r = k.support_radius();
        // [∫W, ∫∇W_0, −∫x_0 ∂W/∂x_0, −∫x_1 ∂W/∂x_0]: 1, 0, 1, 0 for a normalised kernel.
        let m = cube_integral::<D>(r, n, |x| {
            let g = k.gradient(x, x.norm());
            SVector::<f64, 4>::new(k.w(x.norm()), g[0], -x[0] * g[0], -x[1] * g[0])
        });
        assert!((m[0] - 1.0).abs() < 1e-5, "{kind:?} D={D}: ∫W = {}", m[0]);
        assert!(m[1].abs() < 1e-9, "{kind:?} D={D}: ∫∇W = {}", m[1]);
        assert!(
            (m[2] - 1.0).abs() < 1e-4,
            "{kind:?} D={D}: −∫x∂W = {}",
            m[2]
        );
        assert!(m[3].abs() < 1e-9, "{kind:?} D={D}: −∫y∂xW = {}", m[3]);
    }

    #[test]
    fn every_kernel_integrates_to_one_in_2d() {
        for kind in KernelKind::ALL {
            check_moments::<2>(kind, 600);
        }
    }

    #[test]
    fn every_kernel_integrates_to_one_in_3d() {
        for kind in KernelKind::ALL {
            check_moments::<3>(kind, 120);
        }
    }

    #[test]
    fn gradient_is_antisymmetric_in_2d_and_3d() {
        for kind in KernelKind::ALL {
            let k2 = Kernel::new(kind, 0.3, 2).unwrap();
            let k3 = Kernel::new(kind, 0.3, 3).unwrap();
            for s in [0.05, 0.2, 0.41, 0.55] {
                let x2 = SVector::<f64, 2>::new(0.6 * s, -0.8 * s);
                let x3 = SVector::<f64, 3>::new(0.48 * s, -0.6 * s, 0.64 * s);
                let g2 = k2.gradient(&x2, x2.norm()) + k2.gradient(&(-x2), x2.norm());
                let g3 = k3.gradient(&x3, x3.norm()) + k3.gradient(&(-x3), x3.norm());
                assert_eq!(g2.norm(), 0.0);
                assert_eq!(g3.norm(), 0.0);
                // ∇W points towards the centre (W decreases outward).
                assert!(k2.gradient(&x2, x2.norm()).dot(&x2) <= 0.0);
            }
        }
    }

    #[test]
    fn derivative_matches_central_difference_and_support_is_compact() {
        for kind in KernelKind::ALL {
            let k = Kernel::new(kind, 0.5, 2).unwrap();
            let rmax = k.support_radius();
            for i in 1..60 {
                let r = rmax * i as f64 / 60.0;
                let e = 1e-6;
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                assert!(
                    (fd - k.dw_dr(r)).abs() < 1e-6 * k.w(0.0) / k.h(),
                    "{kind:?} r={r}"
                );
                assert!(k.w(r) >= 0.0);
            }
            assert_eq!(k.w(rmax), 0.0);
            assert_eq!(k.w(1.5 * rmax), 0.0);
            assert_eq!(k.dw_dr(rmax * 1.01), 0.0);
        }
    }

    #[test]
    fn bad_smoothing_length_or_dimension_is_an_error() {
        assert!(Kernel::new(KernelKind::WendlandC2, 0.0, 2).is_err());
        assert!(Kernel::new(KernelKind::WendlandC2, f64::NAN, 2).is_err());
        assert!(Kernel::new(KernelKind::WendlandC2, 1.0, 4).is_err());
        assert!(KernelKind::from_name("gaussian").is_err());
        assert_eq!(
            KernelKind::from_name("wendland_c4").unwrap(),
            KernelKind::WendlandC4
        );
    }
}
