//! Outputs: ParaView particle files (`.vtp` + `.pvd`), `series.csv`, `bodies.csv`, checkpoints, atomic writes, PNG plots.

pub mod atomic;
pub mod base64;
pub mod bodies;
pub mod checkpoint;
pub mod plot;
pub mod render;
pub mod series;
pub mod solid_vtk;
pub mod vtk;
