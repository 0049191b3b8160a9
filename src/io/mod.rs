//! Outputs: PNG plots (and, in later issues, VTK/PVD particle files, CSV series, checkpoints).

pub mod plot;
