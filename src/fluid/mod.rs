//! Incompressible flow: the stabilised ISPH projection step, particle shifting, time-step control.

mod isph;
mod ppe;
mod shifting;

pub use isph::{Isph, IsphOptions, PhaseTimes, StepReport};
pub use shifting::Shifting;
