//! PNG plots of the solid benchmarks: plate tip trajectory, stress–strain curves of the block
//! tests, the Brazilian load curve and the disc coloured by the largest principal stress at the
//! first cut-off.

use super::SolidReport;
use crate::Result;
use crate::io::plot::{
    LinearPanel, Marker, ParticleField, Series, draw_linear, draw_particle_field,
};
use std::path::{Path, PathBuf};

const COLOURS: [(u8, u8, u8); 7] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
    (23, 190, 207),
    (127, 127, 127),
];

fn series(label: &str, points: &[(f64, f64)], k: usize) -> Series {
    Series {
        label: label.to_string(),
        points: points.to_vec(),
        color: COLOURS[k % COLOURS.len()],
        marker: Marker::Circle,
        dashed: false,
    }
}

/// Writes `solid_plate_tip.png`, `solid_stress_strain.png`, `solid_j2_tension_3d.png`,
/// `solid_brazilian_load.png` and
/// `solid_brazilian_disc.png` into `dir` and returns their paths.
pub fn plot_solid(report: &SolidReport, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|source| crate::Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut out = Vec::new();
    let path = dir.join("solid_plate_tip.png");
    draw_linear(
        &path,
        &[LinearPanel {
            title: "Oscillating plate: tip deflection".into(),
            x_label: "t (s)".into(),
            y_label: "tip y (m)".into(),
            series: vec![series(&report.plate_tip.label, &report.plate_tip.points, 0)],
        }],
        900,
        500,
    )?;
    out.push(path);
    let scale = |c: &super::Curve| -> Vec<(f64, f64)> {
        c.points.iter().map(|&(e, s)| (1e3 * e, 1e-3 * s)).collect()
    };
    let compression: Vec<Series> = report
        .stress_strain
        .iter()
        .filter(|c| c.label.contains("compression"))
        .enumerate()
        .map(|(k, c)| series(&c.label, &scale(c), k))
        .collect();
    let tension: Vec<Series> = report
        .stress_strain
        .iter()
        .filter(|c| c.label.contains("tension"))
        .enumerate()
        .map(|(k, c)| series(&c.label, &scale(c), k))
        .collect();
    let path = dir.join("solid_stress_strain.png");
    draw_linear(
        &path,
        &[
            LinearPanel {
                title: "Compression (Mohr–Coulomb)".into(),
                x_label: "axial strain (10⁻³)".into(),
                y_label: "axial stress (kPa)".into(),
                series: compression,
            },
            LinearPanel {
                title: "Tension (cut-off σ_t)".into(),
                x_label: "axial strain (10⁻³)".into(),
                y_label: "axial stress (kPa)".into(),
                series: tension,
            },
        ],
        1400,
        550,
    )?;
    out.push(path);
    if !report.j2_curve.points.is_empty() {
        let path = dir.join("solid_j2_tension_3d.png");
        draw_linear(
            &path,
            &[LinearPanel {
                title: "J2 uniaxial tension, 3D (plateau: σ_y = 250 MPa)".into(),
                x_label: "axial log strain (10⁻³)".into(),
                y_label: "axial stress (MPa)".into(),
                series: vec![series(
                    &report.j2_curve.label,
                    &report
                        .j2_curve
                        .points
                        .iter()
                        .map(|&(e, s)| (1e3 * e, 1e-6 * s))
                        .collect::<Vec<_>>(),
                    0,
                )],
            }],
            900,
            500,
        )?;
        out.push(path);
    }
    let path = dir.join("solid_brazilian_load.png");
    let load: Vec<(f64, f64)> = report
        .brazilian_curve
        .points
        .iter()
        .map(|&(d, s)| (d, 1e-6 * s))
        .collect();
    draw_linear(
        &path,
        &[LinearPanel {
            title: "Brazilian test".into(),
            x_label: "platen closure / D".into(),
            y_label: "2P/(πD) (MPa)".into(),
            series: vec![series("TLSPH", &load, 0)],
        }],
        900,
        500,
    )?;
    out.push(path);
    if !report.brazilian_disc.is_empty() {
        let path = dir.join("solid_brazilian_disc.png");
        let points: Vec<(f64, f64)> = report.brazilian_disc.iter().map(|p| p.0).collect();
        let value: Vec<f64> = report.brazilian_disc.iter().map(|p| p.1).collect();
        let vmax = value.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let (x0, x1) = points
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let size = (x1 - x0) / (report.brazilian_disc.len() as f64).sqrt() * 1.15;
        let o = report.brazilian_origin;
        let arrows = [((o.0, o.1 + 6.0 * size), (0.0, -5.0 * size))];
        draw_particle_field(
            &path,
            &ParticleField {
                title: "Brazilian disc at the first cut-off: largest principal stress (red > 0)",
                points: &points,
                value: &value,
                range: (-vmax, vmax),
                size,
                arrows: &arrows,
            },
            800,
        )?;
        out.push(path);
    }
    Ok(out)
}
