//! Incompressible flow: the stabilised ISPH projection step, particle shifting, time-step control.

mod free_surface;
mod isph;
mod ppe;
pub mod rheology;
mod shifting;
mod state;

pub use free_surface::{FreeSurface, SurfaceCriterion};
pub use isph::{
    BandCompletion, FREE_SURFACE_WALL_GUARD, FluidCollision, Isph, IsphOptions, OpenFlowCounts,
    PhaseTimes, PositionUpdate, StepReport, ViscousForm, ViscousSolve, ViscousStencil,
    WallPressure,
};
pub use shifting::{Shifting, ShiftingForm};
pub use state::IsphState;
