//! The catenary: messenger and contact wire, each a Fourier sine series over the whole length
//! (paper §2.2, eqs. 8–29), joined by tension-only droppers, held by support springs, with
//! dropper clamps and steady arms as point masses and Rayleigh damping (eq. 26).
//!
//! One room per concern:
//! - [`line`]: the line's description (JSON), its layout and limits; it knows no solver;
//! - [`statics`]: the static state in the sine series (paper §3), the spring network of the
//!   tension-only droppers, the relaxation and the elasticity;
//! - [`modal`] and [`fe`]: the two formulations of the dynamics, named by the same roles
//!   (`model`: built once; `stepping`: one line in time; `active_set`: the slack droppers);
//! - [`model`]: the trait both implement, which the coupled run, the FMUs and `compare` use;
//! - [`sections`]: a line of tension sections, each built by any formulation, side by side;
//! - [`load_law`]: the one law of a contact or a dropper, shared by both active sets.
pub mod bytes;
pub mod components;
pub mod fe;
pub mod fe_modal;
pub mod line;
pub mod load_law;
pub mod modal;
pub mod model;
pub mod sections;
pub mod statics;

pub use fe::{FeCatenary, FeModel};
pub use line::layout::{Layout, WireId};
pub use line::spec::CatenarySpec;
pub use modal::{Catenary, CheckCounts, CheckMode, ModalModel, StepProfile};
pub use model::{CatenaryModel, CatenaryState, Formulation, PenaltyContact, PointForce};
pub use statics::{solve_static, StaticState};
