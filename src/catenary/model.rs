//! One interface for every formulation of the catenary's dynamics.
//!
//! The modal sine-series model ([`crate::catenary::ModalModel`], the default) and the finite-element model
//! (the independent check) both implement [`CatenaryModel`] (what is built once from a
//! [`crate::catenary::CatenarySpec`] and shared) and [`CatenaryState`] (one line in time, with explicit
//! state). The coupled run, the Catenary FMU and `contactline compare` use only these traits, so
//! neither formulation knows about the other.
use crate::catenary::line::layout::Layout;
use std::sync::Arc;

/// A force on the contact wire at x (up positive), N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointForce {
    pub x_m: f64,
    pub force_n: f64,
}

/// A collector strip pressing on the contact wire through a penalty spring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PenaltyContact {
    /// Position of the strip along the line at the end of the step, m.
    pub x_m: f64,
    /// Height of the strip's contact surface at the end of the step, relative to the support
    /// level of the contact wire, m.
    pub z_m: f64,
    /// Contact stiffness, N/m.
    pub stiffness_n_per_m: f64,
}

/// Which formulation of the catenary's dynamics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// Sine series per wire (paper eqs. 8–29) reduced to its modes below the cut-off, with the
    /// residual flexibility of the rest: the paper's formulation (two uniform wires).
    Modal,
    /// Finite elements: both wires as tensioned Hermite beams, Newmark in time.
    Fe,
    /// The finite elements reduced to their modes below the cut-off (component modes per span),
    /// stepped like `Modal` ([`crate::catenary::fe_modal`]): every line the finite elements
    /// carry, the default.
    #[default]
    #[serde(rename = "fe-modal")]
    FeModal,
    /// The finite elements in their component modes (one Craig–Bampton component per span),
    /// stepped like `Fe` ([`crate::catenary::components`]): build and step linear in the length.
    #[serde(rename = "fe-components")]
    FeComponents,
}

impl Formulation {
    /// Every formulation, in the order of [`Formulation::code`].
    pub const ALL: [Formulation; 4] = [Formulation::Modal, Formulation::Fe, Formulation::FeModal, Formulation::FeComponents];

    /// The formulation's number in saved states (its position in [`Formulation::ALL`]).
    pub fn code(self) -> f64 {
        Self::ALL.iter().position(|&f| f == self).expect("listed") as f64
    }

    /// The formulation of a saved state's number.
    pub fn from_code(c: f64) -> Option<Self> {
        Self::ALL.iter().enumerate().find(|(i, _)| *i as f64 == c).map(|(_, &f)| f)
    }

    pub fn name(self) -> &'static str {
        match self {
            Formulation::Modal => "modal",
            Formulation::Fe => "fe",
            Formulation::FeModal => "fe-modal",
            Formulation::FeComponents => "fe-components",
        }
    }
}

impl std::str::FromStr for Formulation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "modal" => Ok(Formulation::Modal),
            "fe" => Ok(Formulation::Fe),
            "fe-modal" => Ok(Formulation::FeModal),
            "fe-components" => Ok(Formulation::FeComponents),
            _ => Err(format!("unknown catenary model `{s}` (known: modal, fe, fe-modal, fe-components)")),
        }
    }
}

/// A catenary built from its description: everything that does not change while it runs.
pub trait CatenaryModel: Send + Sync {
    fn formulation(&self) -> Formulation;
    /// The line's geometry and data (its `spec` is the description it was built from).
    fn layout(&self) -> &Layout;
    /// Degrees of freedom stepped in time (kept modes, or free nodal unknowns).
    fn dofs(&self) -> usize;
    /// Positions of the interior supports (steady arms), m; [`CatenaryState::support_uplift_at_m`]
    /// counts in this order.
    fn support_x_m(&self) -> &[f64];
    /// Static contact-wire height at x relative to the support level, m.
    fn static_height_m(&self, x_m: f64) -> f64;
    /// Mean height of the contact wire over a central span under a static upward force
    /// `uplift_n` moving along it (tension-only droppers), m: the working height a pantograph
    /// pressing with that force settles about.
    fn loaded_mean_height_m(&self, uplift_n: f64) -> f64;
    /// Speed of transverse waves on the contact wire, √(T/ρ), m/s.
    fn contact_wave_speed_m_per_s(&self) -> f64 {
        let w = &self.layout().spec.contact_wire;
        (w.tension_n / w.mass_per_length_kg_per_m).sqrt()
    }
    /// The line at rest in its static state.
    fn start(self: Arc<Self>) -> Box<dyn CatenaryState>;
}

/// One catenary in time.
pub trait CatenaryState: Send {
    /// Advance by dt with penalty contacts (solved implicitly, with the tension-only droppers as
    /// an active set) and given point forces. Returns the contact forces, N (≥ 0, pressing the
    /// wire up), one per contact.
    fn step_with_contacts(&mut self, dt: f64, forces: &[PointForce], contacts: &[PenaltyContact]) -> &[f64];
    /// Put the line into static equilibrium under `forces` (tension-only droppers), moving with
    /// them along the line at `speed_m_per_s`: the displacements of the static equilibrium, the
    /// velocities with which that equilibrium follows the forces (zero at zero speed). The
    /// forces count as the last step's contact forces, in order, so a run that starts here with
    /// one contact per force starts without an impulse.
    fn settle(&mut self, forces: &[PointForce], speed_m_per_s: f64);
    /// Contact-wire height at x relative to the support level, m.
    fn height_m(&self, x_m: f64) -> f64;
    /// Uplift of the contact wire at interior support `s` (index into
    /// [`CatenaryModel::support_x_m`]), m.
    fn support_uplift_at_m(&self, s: usize) -> f64;
    /// Uplift at every interior support into `out` (one per support, in order), m: the same
    /// values as [`CatenaryState::support_uplift_at_m`] for each.
    fn support_uplifts_into(&self, out: &mut [f64]) {
        for (s, o) in out.iter_mut().enumerate() {
            *o = self.support_uplift_at_m(s);
        }
    }
    /// `max` raised to the largest [`CatenaryState::support_uplift_at_m`] over `supports`, in
    /// their order (what `supports.iter().fold(max, |m, &s| m.max(uplift(s)))` gives, bit for
    /// bit). A formulation may skip supports it can prove lie strictly below the running maximum,
    /// which leaves the result unchanged.
    fn support_uplift_max(&mut self, supports: &[usize], max: f64) -> f64 {
        supports.iter().fold(max, |m, &s| m.max(self.support_uplift_at_m(s)))
    }
    /// Contact forces of the last step, N.
    fn contact_forces_n(&self) -> &[f64];
    /// Wire heights under the contacts at the end of the last step, m.
    fn contact_heights_m(&self) -> &[f64];
    /// Contact wires a contact can meet (two side by side at an overlap of tension sections:
    /// [`crate::catenary::sections`]); one for a single section.
    fn contact_wires(&self) -> usize {
        1
    }
    /// Each wire's share of the last step's contact forces, N: contact i on wire j at
    /// [i × [`CatenaryState::contact_wires`] + j] (they sum to [`CatenaryState::contact_forces_n`]).
    fn wire_contact_forces_n(&self) -> &[f64] {
        self.contact_forces_n()
    }
    /// Droppers slack at the end of the last step.
    fn slack_droppers(&self) -> usize;
    /// Droppers carry no compression (true, the default) or are linear springs (false).
    fn set_tension_only(&mut self, on: bool);
    /// How the dropper checks are decided: screened by a proven bound where the formulation has
    /// one (the default), or computed in full; the results are the same bits either way.
    fn set_check_mode(&mut self, _mode: crate::catenary::CheckMode) {}
    /// The formulation's own type, for what only it has (the modal model's dropper-check mode,
    /// counts and step profile: [`crate::catenary::modal::as_modal_mut`]).
    fn as_any(&self) -> &dyn std::any::Any;
    fn as_any_mut(&mut self) -> &mut dyn std::any::Any;
    /// The complete state, flat; [`CatenaryState::restore`] reproduces the next step bit for bit.
    fn state(&self) -> Vec<f64>;
    fn restore(&mut self, s: &[f64]) -> Result<(), String>;
    fn clone_box(&self) -> Box<dyn CatenaryState>;
}

impl Clone for Box<dyn CatenaryState> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// A value per force, computed once and remembered (keyed by the force's bits): the same value
/// whichever caller asks first, shared by every run of a model.
#[derive(Debug, Default)]
pub struct PerForce(std::sync::Mutex<std::collections::BTreeMap<u64, f64>>);

impl PerForce {
    /// The value for `force_n`, computing it with `f` the first time.
    pub fn get_or_compute(&self, force_n: f64, f: impl FnOnce() -> f64) -> f64 {
        let key = force_n.to_bits();
        if let Some(v) = self.0.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return *v;
        }
        let v = f();
        self.0.lock().unwrap_or_else(|e| e.into_inner()).insert(key, v);
        v
    }
}
