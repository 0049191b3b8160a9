//! Smooth test functions with closed-form gradient and Laplacian, for operator accuracy studies.

use nalgebra::SVector;

/// A scalar field with its exact gradient and Laplacian.
pub trait TestFunction<const D: usize>: Sync {
    /// A short description for tables and plots.
    fn name(&self) -> &'static str;
    /// φ(x).
    fn value(&self, x: &SVector<f64, D>) -> f64;
    /// ∇φ(x).
    fn gradient(&self, x: &SVector<f64, D>) -> SVector<f64, D>;
    /// ∇²φ(x).
    fn laplacian(&self, x: &SVector<f64, D>) -> f64;
}

/// Franke's function #1 on [0, 1]² (Franke 1979, NPS-53-79-003; Math. Comp. 38 (1982) 181),
/// with the gradient and Laplacian of `reference/franke_function.md` (checked with sympy there).
#[derive(Debug, Clone, Copy, Default)]
pub struct Franke;

impl Franke {
    /// The four terms T1..T4 (T4 with its minus sign).
    fn terms(x: f64, y: f64) -> [f64; 4] {
        let (a, b) = (9.0 * x, 9.0 * y);
        [
            0.75 * (-((a - 2.0).powi(2) + (b - 2.0).powi(2)) / 4.0).exp(),
            0.75 * (-(a + 1.0).powi(2) / 49.0 - (b + 1.0) / 10.0).exp(),
            0.5 * (-((a - 7.0).powi(2) + (b - 3.0).powi(2)) / 4.0).exp(),
            -0.2 * (-(a - 4.0).powi(2) - (b - 7.0).powi(2)).exp(),
        ]
    }
}

impl TestFunction<2> for Franke {
    fn name(&self) -> &'static str {
        "Franke's function"
    }

    fn value(&self, p: &SVector<f64, 2>) -> f64 {
        Franke::terms(p[0], p[1]).iter().sum()
    }

    fn gradient(&self, p: &SVector<f64, 2>) -> SVector<f64, 2> {
        let [t1, t2, t3, t4] = Franke::terms(p[0], p[1]);
        let (a, b) = (9.0 * p[0], 9.0 * p[1]);
        SVector::from([
            -4.5 * (a - 2.0) * t1
                - (18.0 / 49.0) * (a + 1.0) * t2
                - 4.5 * (a - 7.0) * t3
                - 18.0 * (a - 4.0) * t4,
            -4.5 * (b - 2.0) * t1 - 0.9 * t2 - 4.5 * (b - 3.0) * t3 - 18.0 * (b - 7.0) * t4,
        ])
    }

    fn laplacian(&self, p: &SVector<f64, 2>) -> f64 {
        let [t1, t2, t3, t4] = Franke::terms(p[0], p[1]);
        let (a, b) = (9.0 * p[0], 9.0 * p[1]);
        t1 * (81.0 / 4.0 * ((a - 2.0).powi(2) + (b - 2.0).powi(2)) - 81.0)
            + t2 * (324.0 / 2401.0 * (a + 1.0).powi(2) - 162.0 / 49.0 + 0.81)
            + t3 * (81.0 / 4.0 * ((a - 7.0).powi(2) + (b - 3.0).powi(2)) - 81.0)
            + t4 * (324.0 * ((a - 4.0).powi(2) + (b - 7.0).powi(2)) - 324.0)
    }
}

/// φ = sin(2x) cos(3y) eᶻ on [0, 1]³ (the 3D check of NOTES §2.4): ∇²φ = (−4 − 9 + 1) φ.
#[derive(Debug, Clone, Copy, Default)]
pub struct SinCosExp;

impl TestFunction<3> for SinCosExp {
    fn name(&self) -> &'static str {
        "sin(2x)·cos(3y)·exp(z)"
    }

    fn value(&self, p: &SVector<f64, 3>) -> f64 {
        (2.0 * p[0]).sin() * (3.0 * p[1]).cos() * p[2].exp()
    }

    fn gradient(&self, p: &SVector<f64, 3>) -> SVector<f64, 3> {
        let (s, c) = (2.0 * p[0]).sin_cos();
        let (s3, c3) = (3.0 * p[1]).sin_cos();
        let e = p[2].exp();
        SVector::from([2.0 * c * c3 * e, -3.0 * s * s3 * e, s * c3 * e])
    }

    fn laplacian(&self, p: &SVector<f64, 3>) -> f64 {
        -12.0 * self.value(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn franke_matches_the_sympy_reference_values() {
        // reference/franke_function.md, "point, F, dF/dx, dF/dy, Laplacian (sympy, 15 digits)".
        let table = [
            (
                0.0,
                0.0,
                7.664205912849e-01,
                6.692651914390e-01,
                3.150895771786e-01,
                6.651901936111e+00,
            ),
            (
                0.5,
                0.5,
                3.257620892807e-01,
                -1.677515604829e-01,
                -9.973893315760e-01,
                1.094796754295e+01,
            ),
            (
                2.0 / 9.0,
                2.0 / 9.0,
                1.213137579521e+00,
                -4.926543996099e-01,
                -4.127645357525e-01,
                -6.100771581081e+01,
            ),
            (
                0.25,
                0.75,
                2.724132516081e-01,
                -6.111500721660e-01,
                -3.471462798888e-01,
                -5.324696119581e+00,
            ),
            (
                1.0,
                1.0,
                3.586959238610e-02,
                -1.318867621129e-01,
                -3.287510275460e-02,
                4.108015664365e-01,
            ),
            (
                4.0 / 9.0,
                7.0 / 9.0,
                3.821605373935e-03,
                -3.633781581598e-01,
                -2.114496528005e-01,
                6.565764054944e+01,
            ),
        ];
        for (x, y, f, fx, fy, lap) in table {
            let p = SVector::from([x, y]);
            let g = Franke.gradient(&p);
            assert!((Franke.value(&p) - f).abs() < 1e-11, "F at ({x},{y})");
            assert!((g[0] - fx).abs() < 1e-11, "Fx at ({x},{y})");
            assert!((g[1] - fy).abs() < 1e-11, "Fy at ({x},{y})");
            assert!(
                (Franke.laplacian(&p) - lap).abs() < 1e-9,
                "lap at ({x},{y})"
            );
        }
    }

    #[test]
    fn sin_cos_exp_derivatives_match_finite_differences() {
        let p = SVector::from([0.3, 0.6, 0.2]);
        let e = 1e-4;
        let mut lap = 0.0;
        for k in 0..3 {
            let mut a = p;
            let mut b = p;
            a[k] += e;
            b[k] -= e;
            let fd = (SinCosExp.value(&a) - SinCosExp.value(&b)) / (2.0 * e);
            assert!((fd - SinCosExp.gradient(&p)[k]).abs() < 1e-7);
            lap +=
                (SinCosExp.value(&a) - 2.0 * SinCosExp.value(&p) + SinCosExp.value(&b)) / (e * e);
        }
        assert!((lap - SinCosExp.laplacian(&p)).abs() < 1e-5);
    }
}
