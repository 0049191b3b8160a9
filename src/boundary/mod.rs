//! Boundaries: wall (dummy) particle layers around a domain, with prescribed velocities.

mod walls;

pub use walls::{WallLayer, box_walls};
