//! Boundaries: wall (dummy) particle layers around a domain, with prescribed velocities, and
//! open (inflow/outflow) channel ends.

mod open;
mod walls;

pub use open::{Inflow, OpenChannel, Zone};
pub use walls::{WallLayer, box_walls};
