//! ryushi (粒子): particle methods for the multiphysics of natural disasters.
//!
//! Data flows one way: scene (particles) → [`neighbours`] (the neighbour graph) →
//! [`operators`] (stencils on that graph) → physics → outputs. See `docs/` and the
//! repository's `DESIGN.md` for the architecture.

#![warn(missing_docs)]

pub mod boundary;
pub mod case;
pub mod error;
pub mod fluid;
pub mod io;
pub mod kernel;
pub mod linalg;
pub mod neighbours;
pub mod operators;
pub mod rigid;
pub mod run;
pub mod scene;
pub mod solid;
pub mod validate;

pub use error::{Error, Result};
