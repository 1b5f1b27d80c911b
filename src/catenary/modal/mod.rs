//! The fast formulation: the sine series reduced to its modes below the cut-off, with the
//! residual flexibility of the rest and the slack droppers as an active set.
//! - [`model`]: what is built once (Ritz basis, modes, grid tables, residual flexibility);
//! - [`stepping`]: one line in time ([`Catenary`]);
//! - [`active_set`]: the step's unknown loads (contacts, slack droppers) and their joint solve;
//! - [`ritz`], [`residual`], [`integrator`]: the basis, the dropped modes' static flexibility,
//!   the exact modal step;
//! - [`screen`], [`kernels`], [`simd`]: the screened dropper checks, the vector kernels and
//!   their one dispatch by instruction set;
//! - [`budget`]: the memory the build needs, estimated before building;
//! - [`diagnostics`]: the dropper-check mode, counts and step profile, which only this
//!   formulation has.
pub mod active_set;
pub mod budget;
pub mod diagnostics;
pub mod integrator;
pub mod kernels;
pub mod model;
pub mod residual;
pub mod ritz;
pub mod screen;
pub mod simd;
pub mod stepping;

pub use model::ModalModel;
pub use stepping::Catenary;
pub use diagnostics::{CheckCounts, CheckMode, StepProfile};

use crate::catenary::model::CatenaryState;

/// The modal catenary behind a state, if it is one (for its [`diagnostics`]).
pub fn as_modal(state: &dyn CatenaryState) -> Option<&Catenary> {
    state.as_any().downcast_ref::<Catenary>()
}

/// [`as_modal`], mutable.
pub fn as_modal_mut(state: &mut dyn CatenaryState) -> Option<&mut Catenary> {
    state.as_any_mut().downcast_mut::<Catenary>()
}
