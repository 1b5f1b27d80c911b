//! The fast formulation: the sine series reduced to its modes below the cut-off, with the
//! residual flexibility of the rest and the slack droppers as an active set.
//! - [`model`]: what is built once (Ritz basis, modes, grid tables, residual flexibility);
//! - [`stepping`]: one line in time ([`Catenary`]);
//! - [`ritz`], [`residual`], [`integrator`]: the basis, the dropped modes' static flexibility,
//!   the exact modal step;
//! - [`screen`], [`kernels`]: the screened dropper checks and the vector kernels;
//! - [`budget`]: the memory the build needs, estimated before building.
pub mod budget;
pub mod integrator;
pub mod kernels;
pub mod model;
pub mod residual;
pub mod ritz;
pub mod screen;
pub mod stepping;

pub use model::ModalModel;
pub use stepping::Catenary;
