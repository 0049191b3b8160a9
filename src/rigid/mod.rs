//! Rigid bodies resolved by particles, their contacts by the energy-tracking impulse (ETI)
//! method, and their coupling with the ISPH fluid (NOTES §4; DESIGN.md `rigid/`).

pub mod body;
pub mod coupled;
pub mod eti;
pub mod rings;
pub mod shapes;
pub mod system;

pub use body::{Motion, RigidBody, lift, lower};
pub use coupled::{CoupledReport, FluidBodies};
pub use eti::{Contact, ContactBody, EtiOptions, EtiReport, resolve};
pub use shapes::{BodyParticle, MassProperties, Shape, l_shape, polygon_area};
pub use system::{ContactLaw, ContactTable, Plane, RigidReport, RigidSystem};
