//! Outputs: ParaView particle files (`.vtp` + `.pvd`), checkpoints, atomic writes, PNG plots.

pub mod atomic;
pub mod base64;
pub mod checkpoint;
pub mod plot;
pub mod render;
pub mod series;
pub mod solid_vtk;
pub mod vtk;
