//! The catenary: messenger and contact wire, each a Fourier sine series over the whole length
//! (paper §2.2, eqs. 8–29), joined by tension-only droppers, held by support springs, with
//! dropper clamps and steady arms as point masses and Rayleigh damping (eq. 26).
pub mod layout;
pub mod limits;
pub mod series;
pub mod spec;
pub mod statics;

pub use layout::{Layout, WireId};
pub use spec::CatenarySpec;
pub use statics::{solve_static, StaticState};
pub mod dynamics;
pub mod elasticity;
pub mod fe;
pub mod integrator;
pub mod kernels;
pub mod load_law;
pub mod modes;
pub mod network;
pub mod model;
pub mod relaxation;
pub mod residual;
pub mod ritz;
pub mod screen;

pub use dynamics::Catenary;
pub use fe::{FeCatenary, FeModel};
pub use model::{CatenaryModel, CatenaryState, CheckCounts, CheckMode, Formulation, PenaltyContact, PointForce, StepProfile};
pub use modes::ModalModel;
