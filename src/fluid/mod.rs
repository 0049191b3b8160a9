//! Incompressible flow: the stabilised ISPH projection step, particle shifting, time-step control.

mod isph;

pub use isph::{Isph, IsphOptions, PhaseTimes, Shifting, StepReport};
