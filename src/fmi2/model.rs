//! The model trait: everything the FMI layer knows about a model.

use std::path::Path;

use super::variables::{Value, Values, Variable};

/// What the modelDescription says about the model besides its variables.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    /// `modelName` (FMI 2.0 §2.2.1), also the FMU's file name (`<model_name>.fmu`).
    pub model_name: &'static str,
    /// `description`
    pub description: &'static str,
    /// `version` of the FMU.
    pub version: &'static str,
    pub author: &'static str,
    pub license: &'static str,
    /// `<CoSimulation canHandleVariableCommunicationStepSize>` (FMI 2.0 §4.3.1): true when
    /// `fmi2DoStep` accepts a different `communicationStepSize` at every call. When false the
    /// layer refuses a step size different from the first one.
    pub can_handle_variable_communication_step_size: bool,
    /// `<DefaultExperiment>` (FMI 2.0 §2.2.5); `step_size` is the preferred communication step.
    pub default_experiment: DefaultExperiment,
}

impl ModelInfo {
    /// The project's FMUs: this crate's version, author and license; any communication step;
    /// a default experiment from 0 to `stop_time_s` at a 1 ms step.
    pub fn contactline(model_name: &'static str, description: &'static str, stop_time_s: f64) -> Self {
        ModelInfo {
            model_name,
            description,
            version: env!("CARGO_PKG_VERSION"),
            author: "contactline",
            license: "MIT OR Apache-2.0",
            can_handle_variable_communication_step_size: true,
            default_experiment: DefaultExperiment { start_time: Some(0.0), stop_time: Some(stop_time_s), tolerance: None, step_size: Some(1e-3) },
        }
    }
}

/// `<DefaultExperiment>` attributes; `None` omits one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// What a model gets at `fmi2Instantiate`.
#[derive(Clone, Copy, Debug)]
pub struct InstantiateContext<'a> {
    pub instance_name: &'a str,
    /// `fmuResourceLocation` decoded from its `file:` URI to a directory, if given.
    pub resource_dir: Option<&'a Path>,
}

/// A model the FMI 2.0 layer can export (see [`crate::export_fmi2!`]).
///
/// The layer owns the values of all variables ([`Values`]), the call-order state machine, the
/// value checks, logging and the FMU state; the model only says what its variables are and how
/// its physics advances. Calls come in this order (FMI 2.0 §4.2.4):
/// `instantiate` → (`check` for each set) → `initialize` (≥ 1×, in initialization mode) →
/// `do_step`* ; `save_state`/`load_state` at any time after instantiation.
/// `fmi2Reset` drops the model and calls `instantiate` again.
///
/// No method may rely on being called from one thread: instances move between threads (`Send`),
/// but the master never calls one instance concurrently (FMI 2.0 §2.1.5).
pub trait Fmi2Model: Send + Sized + 'static {
    /// `modelIdentifier` (FMI 2.0 §4.3.1): the shared library's name
    /// (`binaries/linux64/<MODEL_IDENTIFIER>.so`) and the C-function prefix (unused: this layer
    /// exports the plain `fmi2*` names, one FMU per library).
    const MODEL_IDENTIFIER: &'static str;

    /// Name, description, capabilities, default experiment.
    fn info() -> ModelInfo;

    /// A short user's guide for `documentation/index.html`: an HTML fragment (no `<html>` or
    /// `<body>`, headings from `<h2>`, no external assets) that the generated page puts between
    /// the header and the variable tables. Adapters keep it in `src/fmu/guide/<Name>.html`:
    /// `fn guide() -> &'static str { include_str!("guide/<Name>.html") }`. Default: none.
    fn guide() -> &'static str {
        ""
    }

    /// The variable table, THE single source of truth for the modelDescription, the value store
    /// and the set rules. The `guid` is a fingerprint of the generated XML, so any change here
    /// changes the GUID (and fails the test that compares with the committed XML).
    fn variables() -> Vec<Variable>;

    /// Creates the model (cheap: physics is built in [`Fmi2Model::initialize`] once the
    /// parameters are known).
    fn instantiate(ctx: &InstantiateContext<'_>) -> Result<Self, String>;

    /// Model-side validation of a value the master sets, after the layer checked type,
    /// finiteness and min/max (e.g. "a mass must be > 0"). The error message should say why;
    /// the layer adds the variable name and the value.
    fn check(&self, _var: &Variable, _value: &Value) -> Result<(), String> {
        Ok(())
    }

    /// Builds the physics from the current parameter and input values and writes the initial
    /// outputs into `values`. Called in initialization mode, before the first `fmi2Get*` that
    /// follows a change and at `fmi2ExitInitializationMode`; it may therefore run more than once
    /// and builds the physics from the values each time; what it keeps from one call to the next
    /// is an iteration over the master's exchanges of values (the equilibrium start of the
    /// Pantograph and Catenary FMUs), never a half-built model.
    fn initialize(&mut self, values: &mut Values) -> Result<(), String>;

    /// Advances from `t` to `t + h` with the inputs in `values`, then writes the outputs
    /// (FMI 2.0 §4.2.2 `fmi2DoStep`). Tunable parameters may have changed since the last step.
    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<(), String>;

    /// The model's internal state (everything not in `values`), bit-exact, e.g. via
    /// [`encode_f64s`]. Called at any time after instantiation, also before `initialize`.
    fn save_state(&self) -> Vec<u8>;

    /// Restores what `save_state` returned (possibly from another instance of the same FMU).
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String>;
}

/// Bit-exact little-endian encoding of a slice of `f64` (for [`Fmi2Model::save_state`]).
pub fn encode_f64s(xs: &[f64]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + 8 * xs.len());
    out.extend_from_slice(&(xs.len() as u64).to_le_bytes());
    for x in xs {
        out.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    out
}

/// Inverse of [`encode_f64s`]; refuses a wrong length.
pub fn decode_f64s(bytes: &[u8]) -> Result<Vec<f64>, String> {
    if bytes.len() < 8 {
        return Err(format!("model state of {} bytes is too short", bytes.len()));
    }
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap());
    let body = &bytes[8..];
    if (body.len() as u64) != n.saturating_mul(8) {
        return Err(format!("model state says {n} values but carries {} bytes", body.len()));
    }
    Ok(body.chunks_exact(8).map(|c| f64::from_bits(u64::from_le_bytes(c.try_into().unwrap()))).collect())
}
