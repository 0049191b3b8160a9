//! `ryushi render`: PNG frames of a run for a quick look without ParaView — the particles of
//! each `.vtp` frame in the x–y plane (a projection in 3D), fluid coloured by a field on one
//! scale for the whole run, walls grey, with a colour bar and the time stamp.

use super::plot::register_font;
use super::vtk::{Frame, read_pvd, read_vtp};
use crate::{Error, Result};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A field that can colour the particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RenderField {
    /// Speed |u| (m/s).
    Velocity,
    /// Pressure (Pa).
    Pressure,
    /// Density (kg/m³).
    Density,
    /// The fluid material's index (which fluid: water or the failed soil after a phase change).
    Material,
}

impl RenderField {
    /// Every field.
    pub const ALL: [RenderField; 4] = [
        RenderField::Velocity,
        RenderField::Pressure,
        RenderField::Density,
        RenderField::Material,
    ];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            RenderField::Velocity => "velocity",
            RenderField::Pressure => "pressure",
            RenderField::Density => "density",
            RenderField::Material => "material",
        }
    }

    /// Parses [`RenderField::name`].
    pub fn from_name(name: &str) -> Result<Self> {
        crate::error::parse_name("--field", name, &Self::ALL, Self::name)
    }

    fn label(self) -> &'static str {
        match self {
            RenderField::Velocity => "|u| (m/s)",
            RenderField::Pressure => "p (Pa)",
            RenderField::Density => "ρ (kg/m³)",
            RenderField::Material => "fluid material",
        }
    }

    fn values(self, f: &Frame) -> Vec<f64> {
        match self {
            RenderField::Velocity => f
                .velocity
                .iter()
                .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt())
                .collect(),
            RenderField::Pressure => f.pressure.clone(),
            RenderField::Density => f.density.clone(),
            RenderField::Material => f.material.iter().map(|&m| f64::from(m)).collect(),
        }
    }
}

/// The `.pvd` of a run folder (the only one there).
pub fn find_pvd(dir: &Path) -> Result<PathBuf> {
    let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut pvds: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "pvd"))
        .collect();
    pvds.sort();
    match pvds.len() {
        1 => Ok(pvds.remove(0)),
        0 => Err(Error::invalid(
            format!("{}: no .pvd file", dir.display()),
            "the output folder of a `ryushi run`",
        )),
        _ => Err(Error::invalid(
            format!("{}: several .pvd files", dir.display()),
            "a folder with one run's output",
        )),
    }
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Draws one frame into `path`.
fn draw_frame(
    path: &Path,
    frame: &Frame,
    field: RenderField,
    range: (f64, f64),
    bounds: ([f64; 2], [f64; 2]),
    size: f64,
) -> Result<()> {
    register_font();
    let (w, h) = (900u32, 760u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
    let (main, bar) = root.split_horizontally(w - 130);
    let title = format!("{}, t = {:.4} s", field.label(), frame.time);
    let mut chart = ChartBuilder::on(&main)
        .caption(&title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(bounds.0[0]..bounds.1[0], bounds.0[1]..bounds.1[1])
        .map_err(|e| plot_error(path, e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| plot_error(path, e))?;
    let values = field.values(frame);
    let span = (range.1 - range.0).max(1e-300);
    let half = size / 2.0;
    chart
        .draw_series((0..frame.points.len()).map(|i| {
            let (x, y) = (frame.points[i][0], frame.points[i][1]);
            let c = if frame.is_fluid(i) {
                super::plot::diverging_colour((values[i] - range.0) / span)
            } else {
                RGBColor(150, 150, 150)
            };
            Rectangle::new([(x - half, y - half), (x + half, y + half)], c.filled())
        }))
        .map_err(|e| plot_error(path, e))?;
    // Colour bar: a vertical strip with the range's ends and middle labelled.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(45)
        .margin_right(70)
        .y_label_area_size(0)
        .build_cartesian_2d(0.0..1.0, range.0..range.0 + span)
        .map_err(|e| plot_error(path, e))?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let a = range.0 + span * k as f64 / steps as f64;
        let b = range.0 + span * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            super::plot::diverging_colour((k as f64 + 0.5) / steps as f64).filled(),
        )
    }))
    .map_err(|e| plot_error(path, e))?;
    let style = ("sans-serif", 13).into_font();
    // backend_coord is in image pixels; drawing on `bar` is relative to its corner.
    let (bx, by) = bar.get_base_pixel();
    for k in 0..=4 {
        let v = range.0 + span * k as f64 / 4.0;
        let (px, py) = cb.backend_coord(&(1.0, v));
        bar.draw(&Text::new(
            format!("{v:.3e}"),
            (px - bx + 4, py - by - 7),
            style.clone(),
        ))
        .map_err(|e| plot_error(path, e))?;
    }
    bar.draw(&Text::new(
        field.label(),
        (5, 20),
        ("sans-serif", 14).into_font(),
    ))
    .map_err(|e| plot_error(path, e))?;
    root.present().map_err(|e| plot_error(path, e))
}

/// Renders every frame of the run in `dir` into `out` (`frame_NNNNN.png`), colouring the fluid
/// by `field` on the range of the whole run. Returns the files written.
pub fn render_run(dir: &Path, field: RenderField, out: &Path) -> Result<Vec<PathBuf>> {
    let pvd = find_pvd(dir)?;
    let list = read_pvd(&pvd)?;
    if list.is_empty() {
        return Err(Error::invalid(
            format!("{}: no frames", pvd.display()),
            "a .pvd listing at least one frame",
        ));
    }
    let mut frames = Vec::with_capacity(list.len());
    for (_, f) in &list {
        frames.push(read_vtp(&dir.join(f))?);
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut bmin, mut bmax) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for f in &frames {
        for (i, v) in field.values(f).into_iter().enumerate() {
            if f.is_fluid(i) && v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        for p in &f.points {
            for k in 0..2 {
                bmin[k] = bmin[k].min(p[k]);
                bmax[k] = bmax[k].max(p[k]);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (0.0, 1.0);
    }
    if hi <= lo {
        hi = lo + lo.abs().max(1.0) * 1e-6;
    }
    // Square side: the lattice spacing, from the first particle's volume m/ρ in 2D.
    let f0 = &frames[0];
    let planar = f0.points.iter().all(|p| p[2] == 0.0);
    let extent = (bmax[0] - bmin[0]).max(bmax[1] - bmin[1]).max(1e-300);
    let size = (extent / (f0.points.len() as f64).sqrt()).min(extent / 20.0);
    let size = if planar { size } else { size * 0.7 };
    let pad = size;
    let bounds = (
        [bmin[0] - pad, bmin[1] - pad],
        [bmax[0] + pad, bmax[1] + pad],
    );
    std::fs::create_dir_all(out).map_err(|source| Error::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let mut files = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        let path = out.join(format!("frame_{k:05}.png"));
        draw_frame(&path, f, field, (lo, hi), bounds, size)?;
        files.push(path);
    }
    Ok(files)
}
