//! FMU adapters: one small file per FMU — its variable table and the mapping from values to
//! physics. Each is exported by its cdylib crate under `fmu-build/` with
//! [`crate::export_fmi2!`], and packaged by `cargo run --release -p fmu-build`.
//!
//! | FMU | adapter | cdylib crate |
//! | --- | --- | --- |
//! | Pantograph | [`pantograph::Pantograph`] | `fmu-build/pantograph-fmu` |
//! | Catenary | [`catenary::Catenary`] | `fmu-build/catenary-fmu` |
//! | ContactLine (catenary, pantographs and contacts coupled) | [`contact_line::ContactLine`] | `fmu-build/contact-line-fmu` |
//! | TrainBody | [`train_body::TrainBody`] | `fmu-build/train-body-fmu` |
//! | Oscillator (test FMU of the layer) | [`crate::fmu::oscillator::Oscillator`] | `fmu-build/oscillator-fmu` |
//!
//! Each adapter maps its values to the physics in two functions, `build` (parameters → model,
//! at initialization) and `step` (inputs → one communication step → outputs).

pub mod catenary;
pub mod contact_line;
pub mod limits;
pub mod models;
pub mod oscillator;
pub mod pantograph;
pub mod system;
pub mod train_body;

/// Names of the FMUs that `fmu-build` packages, with their generators (model name, model
/// identifier, cdylib package, modelDescription, documentation page).
pub struct FmuSpec {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub package: &'static str,
    pub model_description: fn() -> String,
    pub documentation: fn() -> String,
    /// The variables as Markdown tables (`docs/fmu-variables.md`).
    pub variables_markdown: fn() -> String,
}

fn spec<M: crate::fmi2::Fmi2Model>(package: &'static str) -> FmuSpec {
    FmuSpec {
        model_name: M::info().model_name,
        model_identifier: M::MODEL_IDENTIFIER,
        package,
        model_description: crate::fmi2::model_description_xml::<M>,
        documentation: crate::fmi2::documentation_html::<M>,
        variables_markdown: crate::fmi2::variables_markdown::<M>,
    }
}

/// All FMUs of the project, in packaging order.
pub fn all() -> Vec<FmuSpec> {
    vec![
        spec::<pantograph::Pantograph>("pantograph-fmu"),
        spec::<catenary::Catenary>("catenary-fmu"),
        spec::<train_body::TrainBody>("train-body-fmu"),
        spec::<contact_line::ContactLine>("contact-line-fmu"),
        spec::<crate::fmu::oscillator::Oscillator>("oscillator-fmu"),
    ]
}

/// `docs/fmu-variables.md`: every variable of every FMU, from the variable tables that also
/// generate the model descriptions (written with them by `fmu-build --write-model-descriptions`;
/// a test fails when the committed page is stale).
pub fn variables_reference() -> String {
    let mut doc = String::from(
        "# FMU variables\n\nEvery variable of every FMU, generated from the variable tables that also generate the \
         `modelDescription.xml` files: `cargo run -p fmu-build -- --write-model-descriptions` rewrites this page \
         with them. How to connect the FMUs, their start and step rules: [fmus.md](fmus.md).\n",
    );
    for f in all() {
        doc.push('\n');
        doc.push_str(&(f.variables_markdown)());
    }
    doc
}
