//! The operator accuracy study: RMSE of every gradient and Laplacian model on a smooth function
//! (Franke's function in 2D, sin 2x cos 3y eᶻ in 3D) against its exact derivatives, on ordered
//! and disordered clouds, with full and truncated kernel support, over a range of spacings —
//! the verification of Asai et al. (CMAME 2023) and NOTES §2.7.

use super::functions::{Franke, SinCosExp, TestFunction};
use crate::kernel::{Kernel, KernelKind};
use crate::neighbours::NeighbourSearch;
use crate::operators::{
    Conditioning, StencilInput, correction_matrices, full_inverse_decoupled, gradient_corrected,
    gradient_standard, laplacian_cubic, laplacian_standard, number_density_volumes, second_order,
};
use crate::scene::{lattice_points, perturb_points};
use crate::{Error, Result};
use nalgebra::SVector;
use serde::Serialize;
use std::time::Instant;

/// Operator names as reported, in table order.
pub const OPERATORS: [&str; 7] = [
    "gradient_standard",
    "gradient_corrected",
    "gradient_2nd",
    "laplacian_standard",
    "laplacian_2nd_decoupled",
    "laplacian_2nd",
    "laplacian_cubic",
];

/// Which particles the error is measured on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Support {
    /// The cloud extends a support radius beyond [0, 1]^D; error on particles inside [0, 1]^D,
    /// all of which have a full kernel support.
    Full,
    /// The cloud is exactly [0, 1]^D; error on the particles within one support radius of its
    /// edge, whose support is cut ("particle deficiency").
    Truncated,
}

impl Support {
    /// Lower-case name as in the JSON output.
    pub fn name(self) -> &'static str {
        match self {
            Support::Full => "full",
            Support::Truncated => "truncated",
        }
    }
}

/// What to run.
#[derive(Debug, Clone)]
pub struct StudyConfig {
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// h/Δx in 2D.
    pub h_over_dx_2d: f64,
    /// h/Δx in 3D.
    pub h_over_dx_3d: f64,
    /// Particles per unit length in 2D (Δx = 1/n), coarsest first.
    pub n_2d: Vec<usize>,
    /// Particles per unit length in 3D, coarsest first.
    pub n_3d: Vec<usize>,
    /// Disorder amplitudes ε (each coordinate moved by U(−ε, ε)·Δx) in 2D.
    pub disorders_2d: Vec<f64>,
    /// Disorder amplitudes in 3D.
    pub disorders_3d: Vec<f64>,
    /// Supports measured in 3D (2D always measures both).
    pub supports_3d: Vec<Support>,
    /// Seed of the disorder.
    pub seed: u64,
    /// Fallback limits of the corrected operators.
    pub conditioning: Conditioning,
}

impl Default for StudyConfig {
    fn default() -> Self {
        StudyConfig {
            kernel: KernelKind::WendlandC2,
            h_over_dx_2d: 1.5,
            h_over_dx_3d: 1.3,
            n_2d: vec![20, 40, 80, 160, 320],
            n_3d: vec![10, 20, 40],
            disorders_2d: vec![0.0, 0.1, 0.2],
            disorders_3d: vec![0.0, 0.2],
            supports_3d: vec![Support::Full, Support::Truncated],
            seed: 2023,
            conditioning: Conditioning::default(),
        }
    }
}

impl StudyConfig {
    /// Rejects settings that cannot give a convergence order.
    pub fn validate(&self) -> Result<()> {
        self.conditioning.validate()?;
        for (name, n) in [("2D spacings", &self.n_2d), ("3D spacings", &self.n_3d)] {
            if n.len() < 2 || n.windows(2).any(|w| w[1] <= w[0]) || n[0] < 4 {
                return Err(Error::invalid(
                    format!("{name} {n:?}"),
                    "at least two increasing particle counts per unit length, each ≥ 4",
                ));
            }
        }
        for (name, h) in [("2D", self.h_over_dx_2d), ("3D", self.h_over_dx_3d)] {
            if !(h.is_finite() && (0.8..=4.0).contains(&h)) {
                return Err(Error::invalid(
                    format!("{name} h/Δx = {h}"),
                    "a value in [0.8, 4]",
                ));
            }
        }
        for &e in self.disorders_2d.iter().chain(&self.disorders_3d) {
            if !(e.is_finite() && (0.0..=0.45).contains(&e)) {
                return Err(Error::invalid(
                    format!("disorder {e}"),
                    "a fraction of Δx in [0, 0.45]",
                ));
            }
        }
        Ok(())
    }
}

/// The error of one operator for one (dimension, disorder, support) over all spacings.
#[derive(Debug, Clone, Serialize)]
pub struct OperatorResult {
    /// 2 or 3.
    pub dimension: usize,
    /// One of [`OPERATORS`].
    pub operator: String,
    /// Disorder ε as a fraction of Δx.
    pub disorder: f64,
    /// Which particles were measured.
    pub support: Support,
    /// The test function.
    pub function: String,
    /// Particle spacings Δx, coarsest first.
    pub spacing: Vec<f64>,
    /// RMSE of the operator against the exact derivative: sqrt(mean |error|²) over the
    /// measured particles (vector norm for gradients).
    pub rmse: Vec<f64>,
    /// RMSE divided by the RMS of the exact derivative over the same particles.
    pub relative_rmse: Vec<f64>,
    /// Observed order between consecutive spacings.
    pub orders: Vec<f64>,
    /// Observed order between the two finest spacings.
    pub order: f64,
    /// Measured particles that fell back to a simpler operator, per spacing.
    pub fallbacks: Vec<usize>,
    /// Number of measured particles per spacing.
    pub measured: Vec<usize>,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    /// Always `"operators"`.
    pub benchmark: &'static str,
    /// Kernel name.
    pub kernel: &'static str,
    /// h/Δx in 2D.
    pub h_over_dx_2d: f64,
    /// h/Δx in 3D.
    pub h_over_dx_3d: f64,
    /// Particle volumes used.
    pub volumes: &'static str,
    /// Seed of the disorder.
    pub seed: u64,
    /// One entry per (dimension, operator, disorder, support).
    pub results: Vec<OperatorResult>,
    /// Wall-clock time of the study in seconds.
    pub wall_s: f64,
}

/// Errors of every operator at one resolution.
struct Sample {
    sq_err: [f64; 7],
    sq_ref: [f64; 7],
    fallbacks: [usize; 7],
    measured: usize,
}

/// Builds one cloud and measures every operator on it.
fn sample<const D: usize, F: TestFunction<D>>(
    f: &F,
    cfg: &StudyConfig,
    hdx: f64,
    n: usize,
    disorder: f64,
    support: Support,
) -> Result<(Sample, usize)> {
    let dx = 1.0 / n as f64;
    let kernel = Kernel::new(cfg.kernel, hdx * dx, D)?;
    let radius = kernel.support_radius();
    let pad = match support {
        Support::Full => (radius / dx).ceil() as usize + 1,
        Support::Truncated => 0,
    };
    let lower = SVector::<f64, D>::repeat(-(pad as f64) * dx);
    let m = n + 1 + 2 * pad;
    let mut x = lattice_points::<D>(lower, dx, [m; D]);
    // Which lattice sites are measured, decided before the disorder moves them.
    let measured: Vec<usize> = (0..x.len())
        .filter(|&p| {
            let mut rest = p;
            let mut inside = true;
            let mut edge = false;
            for _ in 0..D {
                let i = rest % m;
                rest /= m;
                let k = i as i64 - pad as i64;
                inside &= k >= 0 && k <= n as i64;
                let from_edge = k.min(n as i64 - k) as f64 * dx;
                edge |= from_edge < radius;
            }
            match support {
                Support::Full => inside,
                Support::Truncated => inside && edge,
            }
        })
        .collect();
    perturb_points(&mut x, disorder * dx, cfg.seed ^ (n as u64) << 8);
    let graph = NeighbourSearch::new(radius)?.build(&x)?;
    let volume = number_density_volumes(&graph, &kernel);
    let input = StencilInput::new(&graph, &kernel, &volume)?;
    let lim = &cfg.conditioning;
    let phi: Vec<f64> = x.iter().map(|p| f.value(p)).collect();

    let corr = correction_matrices(&input, lim.min_moment_singular_value);
    let so = second_order(&input, &corr, lim.max_second_order_condition);
    let grads = [
        gradient_standard(&input),
        gradient_corrected(&input, &corr),
        so.gradient,
    ];
    let cubic = laplacian_cubic(&input, lim.max_cubic_condition, &so.laplacian);
    let laps = [
        laplacian_standard(&input),
        full_inverse_decoupled(&input, &corr, lim.max_second_order_condition),
        so.laplacian,
        cubic,
    ];
    let mut s = Sample {
        sq_err: [0.0; 7],
        sq_ref: [0.0; 7],
        fallbacks: [0; 7],
        measured: measured.len(),
    };
    for (k, g) in grads.iter().enumerate() {
        let got = g.apply(&graph, &phi);
        for &p in &measured {
            let exact = f.gradient(&x[p]);
            s.sq_err[k] += (got[p] - exact).norm_squared();
            s.sq_ref[k] += exact.norm_squared();
            s.fallbacks[k] += g.fallback[p] as usize;
        }
    }
    for (k, l) in laps.iter().enumerate() {
        let got = l.apply(&graph, &phi);
        for &p in &measured {
            let exact = f.laplacian(&x[p]);
            s.sq_err[3 + k] += (got[p] - exact).powi(2);
            s.sq_ref[3 + k] += exact * exact;
            s.fallbacks[3 + k] += l.fallback[p] as usize;
        }
    }
    Ok((s, x.len()))
}

/// Runs the study for one dimension, reporting progress lines through `log`.
fn run_dimension<const D: usize, F: TestFunction<D>>(
    f: &F,
    cfg: &StudyConfig,
    hdx: f64,
    ns: &[usize],
    disorders: &[f64],
    supports: &[Support],
    log: &mut dyn FnMut(String),
) -> Result<Vec<OperatorResult>> {
    let mut out = Vec::new();
    for &support in supports {
        for &disorder in disorders {
            let mut samples = Vec::new();
            for &n in ns {
                let t = Instant::now();
                let (s, total) = sample::<D, F>(f, cfg, hdx, n, disorder, support)?;
                log(format!(
                    "{D}D {:<9} disorder {disorder:.2} Δx = 1/{n:<4} {total:>8} particles, {:>7} measured, {:.2} s",
                    support.name(),
                    s.measured,
                    t.elapsed().as_secs_f64()
                ));
                samples.push(s);
            }
            for (k, name) in OPERATORS.iter().enumerate() {
                let spacing: Vec<f64> = ns.iter().map(|&n| 1.0 / n as f64).collect();
                let rmse: Vec<f64> = samples
                    .iter()
                    .map(|s| (s.sq_err[k] / s.measured as f64).sqrt())
                    .collect();
                let relative_rmse = samples
                    .iter()
                    .map(|s| (s.sq_err[k] / s.sq_ref[k]).sqrt())
                    .collect();
                let orders: Vec<f64> = (1..ns.len())
                    .map(|i| (rmse[i - 1] / rmse[i]).ln() / (spacing[i - 1] / spacing[i]).ln())
                    .collect();
                out.push(OperatorResult {
                    dimension: D,
                    operator: name.to_string(),
                    disorder,
                    support,
                    function: f.name().to_string(),
                    order: *orders.last().expect("at least two spacings"),
                    orders,
                    spacing,
                    rmse,
                    relative_rmse,
                    fallbacks: samples.iter().map(|s| s.fallbacks[k]).collect(),
                    measured: samples.iter().map(|s| s.measured).collect(),
                });
            }
        }
    }
    Ok(out)
}

/// Runs the whole study: 2D (full and truncated support) and 3D.
pub fn run_study(cfg: &StudyConfig, log: &mut dyn FnMut(String)) -> Result<Study> {
    cfg.validate()?;
    let start = Instant::now();
    let mut results = run_dimension::<2, _>(
        &Franke,
        cfg,
        cfg.h_over_dx_2d,
        &cfg.n_2d,
        &cfg.disorders_2d,
        &[Support::Full, Support::Truncated],
        log,
    )?;
    results.extend(run_dimension::<3, _>(
        &SinCosExp,
        cfg,
        cfg.h_over_dx_3d,
        &cfg.n_3d,
        &cfg.disorders_3d,
        &cfg.supports_3d,
        log,
    )?);
    Ok(Study {
        benchmark: "operators",
        kernel: cfg.kernel.name(),
        h_over_dx_2d: cfg.h_over_dx_2d,
        h_over_dx_3d: cfg.h_over_dx_3d,
        volumes: "V_i = 1 / sum_j W_ij",
        seed: cfg.seed,
        results,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The study as a plain-text table: one block per (dimension, support), one row per
/// (operator, disorder), RMSE per spacing, then the order between the two finest spacings and
/// the number of measured particles that fell back at the finest spacing.
pub fn table(study: &Study) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let mut blocks: Vec<(usize, Support)> = Vec::new();
    for r in &study.results {
        if !blocks.contains(&(r.dimension, r.support)) {
            blocks.push((r.dimension, r.support));
        }
    }
    for (dim, support) in blocks {
        let rows: Vec<&OperatorResult> = study
            .results
            .iter()
            .filter(|r| r.dimension == dim && r.support == support)
            .collect();
        let first = rows[0];
        let hdx = if dim == 2 {
            study.h_over_dx_2d
        } else {
            study.h_over_dx_3d
        };
        let _ = writeln!(
            s,
            "\n{dim}D, {} support — {}, kernel {}, h = {hdx}·Δx; RMSE of the derivative",
            support.name(),
            first.function,
            study.kernel
        );
        let _ = write!(s, "{:<25} {:>8}", "operator", "disorder");
        for dx in &first.spacing {
            let _ = write!(s, " {:>10}", format!("Δx=1/{}", (1.0 / dx).round()));
        }
        let _ = writeln!(s, " {:>7} {:>10}", "order", "fallbacks");
        for name in OPERATORS {
            for r in rows.iter().filter(|r| r.operator == name) {
                let _ = write!(s, "{:<25} {:>8.2}", r.operator, r.disorder);
                for e in &r.rmse {
                    let _ = write!(s, " {e:>10.3e}");
                }
                let _ = writeln!(
                    s,
                    " {:>7.2} {:>10}",
                    r.order,
                    format!(
                        "{}/{}",
                        r.fallbacks.last().unwrap_or(&0),
                        r.measured.last().unwrap_or(&0)
                    )
                );
            }
        }
    }
    s
}

/// Colour of each operator's lines in the plots (index as [`OPERATORS`]).
const COLORS: [(u8, u8, u8); 7] = [
    (90, 90, 90),
    (31, 119, 180),
    (214, 39, 40),
    (90, 90, 90),
    (255, 127, 14),
    (214, 39, 40),
    (44, 160, 44),
];

/// Draws one PNG per (dimension, support): gradients on the left, Laplacians on the right,
/// RMSE against Δx on log–log axes, one line per operator and disorder, with reference slopes
/// 1 and 2. Returns the files written.
pub fn plot_study(study: &Study, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
    use crate::io::plot::{LogLogPanel, Marker, Series, draw_loglog};
    let mut blocks: Vec<(usize, Support)> = Vec::new();
    for r in &study.results {
        if !blocks.contains(&(r.dimension, r.support)) {
            blocks.push((r.dimension, r.support));
        }
    }
    let mut written = Vec::new();
    for (dim, support) in blocks {
        let mut panels = Vec::new();
        for (kind, title) in [("gradient", "gradient"), ("laplacian", "Laplacian")] {
            let mut series = Vec::new();
            let mut disorders: Vec<f64> = Vec::new();
            for r in study
                .results
                .iter()
                .filter(|r| r.dimension == dim && r.support == support)
            {
                if !disorders.contains(&r.disorder) {
                    disorders.push(r.disorder);
                }
            }
            for (k, name) in OPERATORS.iter().enumerate() {
                if !name.starts_with(kind) {
                    continue;
                }
                for r in study
                    .results
                    .iter()
                    .filter(|r| r.dimension == dim && r.support == support && r.operator == *name)
                {
                    let di = disorders.iter().position(|&d| d == r.disorder).unwrap_or(0);
                    series.push(Series {
                        label: format!(
                            "{} ε={:.1} (order {:.2})",
                            name.trim_start_matches(kind).trim_start_matches('_'),
                            r.disorder,
                            r.order
                        ),
                        points: r
                            .spacing
                            .iter()
                            .copied()
                            .zip(r.rmse.iter().copied())
                            .collect(),
                        color: COLORS[k],
                        marker: [Marker::Circle, Marker::Triangle, Marker::Square][di.min(2)],
                        dashed: di > 0,
                    });
                }
            }
            let function = study
                .results
                .iter()
                .find(|r| r.dimension == dim)
                .map(|r| r.function.clone())
                .unwrap_or_default();
            panels.push(LogLogPanel {
                title: format!("{dim}D {title}, {} support — {function}", support.name()),
                x_label: "particle spacing Δx".into(),
                y_label: "RMSE".into(),
                series,
                reference_slopes: vec![1.0, 2.0],
            });
        }
        let path = dir.join(format!("convergence_{dim}d_{}.png", support.name()));
        draw_loglog(&path, &panels, 1600, 800)?;
        written.push(path);
    }
    Ok(written)
}
