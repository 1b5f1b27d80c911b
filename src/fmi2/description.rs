//! modelDescription.xml from the variable table (FMI 2.0 §2.2, §4.3.1), the GUID, and the
//! FMU's documentation page.
//!
//! The XML is built as a typed model and written with `hard-xml`. Elements that the `fmi-schema`
//! crate (0.8) models correctly for FMI 2.0 are taken from it: `<CoSimulation>`,
//! `<UnitDefinitions>`/`<Unit>`/`<BaseUnit>`, `<LogCategories>`, `<DefaultExperiment>`, and the
//! causality/variability/initial attribute types. Its `<ScalarVariable>`, root element and
//! `<ModelStructure>` cannot express this project's FMUs, so those are typed here:
//! - its `<Real>` has no `unit`, `min`, `max` attributes, its `<String>` no `start` (FMI 2.0
//!   requires a start for String parameters);
//! - its root writes `<LogCategories>` before `<UnitDefinitions>`, against the XSD order;
//! - its `<Unknown>` cannot write `dependencies=""` (no direct feedthrough).
//!
//! A test parses the generated XML back with `fmi_schema::fmi2::Fmi2ModelDescription`.

use fmi_schema::fmi2 as fs;
use hard_xml::XmlWrite;

use super::instance::LOG_CATEGORIES;
use super::model::Fmi2Model;
use super::state::fnv1a64;
use super::variables::{Causality, Initial, Table, Unit, Value, Variability, Variable};

#[derive(XmlWrite)]
#[xml(tag = "fmiModelDescription")]
struct ModelDescriptionXml {
    #[xml(attr = "fmiVersion")]
    fmi_version: String,
    #[xml(attr = "modelName")]
    model_name: String,
    #[xml(attr = "guid")]
    guid: String,
    #[xml(attr = "description")]
    description: Option<String>,
    #[xml(attr = "author")]
    author: Option<String>,
    #[xml(attr = "version")]
    version: Option<String>,
    #[xml(attr = "license")]
    license: Option<String>,
    #[xml(attr = "generationTool")]
    generation_tool: Option<String>,
    #[xml(attr = "variableNamingConvention")]
    variable_naming_convention: Option<String>,
    #[xml(child = "CoSimulation")]
    co_simulation: fs::CoSimulation,
    #[xml(child = "UnitDefinitions")]
    unit_definitions: Option<fs::UnitDefinitions>,
    #[xml(child = "LogCategories")]
    log_categories: fs::LogCategories,
    #[xml(child = "DefaultExperiment")]
    default_experiment: Option<fs::DefaultExperiment>,
    #[xml(child = "ModelVariables")]
    model_variables: ModelVariablesXml,
    #[xml(child = "ModelStructure")]
    model_structure: ModelStructureXml,
}

#[derive(XmlWrite)]
#[xml(tag = "ModelVariables")]
struct ModelVariablesXml {
    #[xml(child = "ScalarVariable")]
    variables: Vec<ScalarVariableXml>,
}

#[derive(XmlWrite)]
#[xml(tag = "ScalarVariable")]
struct ScalarVariableXml {
    #[xml(attr = "name")]
    name: String,
    #[xml(attr = "valueReference")]
    value_reference: u32,
    #[xml(attr = "description")]
    description: Option<String>,
    #[xml(attr = "causality")]
    causality: Option<fs::Causality>,
    #[xml(attr = "variability")]
    variability: Option<fs::Variability>,
    #[xml(attr = "initial")]
    initial: Option<fs::Initial>,
    #[xml(child = "Real", child = "Integer", child = "Boolean", child = "String")]
    elem: TypeXml,
}

#[derive(XmlWrite)]
enum TypeXml {
    #[xml(tag = "Real")]
    Real(RealXml),
    #[xml(tag = "Integer")]
    Integer(IntegerXml),
    #[xml(tag = "Boolean")]
    Boolean(BooleanXml),
    #[xml(tag = "String")]
    String(StringXml),
}

#[derive(XmlWrite)]
#[xml(tag = "Real")]
struct RealXml {
    #[xml(attr = "quantity")]
    quantity: Option<String>,
    #[xml(attr = "unit")]
    unit: Option<String>,
    #[xml(attr = "min")]
    min: Option<f64>,
    #[xml(attr = "max")]
    max: Option<f64>,
    #[xml(attr = "start")]
    start: Option<f64>,
}
#[derive(XmlWrite)]
#[xml(tag = "Integer")]
struct IntegerXml {
    #[xml(attr = "min")]
    min: Option<i32>,
    #[xml(attr = "max")]
    max: Option<i32>,
    #[xml(attr = "start")]
    start: Option<i32>,
}
#[derive(XmlWrite)]
#[xml(tag = "Boolean")]
struct BooleanXml {
    #[xml(attr = "start")]
    start: Option<bool>,
}
#[derive(XmlWrite)]
#[xml(tag = "String")]
struct StringXml {
    #[xml(attr = "start")]
    start: Option<String>,
}

#[derive(XmlWrite)]
#[xml(tag = "ModelStructure")]
struct ModelStructureXml {
    #[xml(child = "Outputs")]
    outputs: Option<OutputsXml>,
    #[xml(child = "InitialUnknowns")]
    initial_unknowns: Option<InitialUnknownsXml>,
}
#[derive(XmlWrite)]
#[xml(tag = "Outputs")]
struct OutputsXml {
    #[xml(child = "Unknown")]
    unknowns: Vec<UnknownXml>,
}
#[derive(XmlWrite)]
#[xml(tag = "InitialUnknowns")]
struct InitialUnknownsXml {
    #[xml(child = "Unknown")]
    unknowns: Vec<UnknownXml>,
}
#[derive(XmlWrite)]
#[xml(tag = "Unknown")]
struct UnknownXml {
    #[xml(attr = "index")]
    index: u32,
    #[xml(attr = "dependencies")]
    dependencies: Option<String>,
}

fn causality(c: Causality) -> fs::Causality {
    match c {
        Causality::Parameter => fs::Causality::Parameter,
        Causality::CalculatedParameter => fs::Causality::CalculatedParameter,
        Causality::Input => fs::Causality::Input,
        Causality::Output => fs::Causality::Output,
        Causality::Local => fs::Causality::Local,
    }
}
fn variability(v: Variability) -> fs::Variability {
    match v {
        Variability::Constant => fs::Variability::Constant,
        Variability::Fixed => fs::Variability::Fixed,
        Variability::Tunable => fs::Variability::Tunable,
        Variability::Discrete => fs::Variability::Discrete,
        Variability::Continuous => fs::Variability::Continuous,
    }
}
fn initial(i: Initial) -> fs::Initial {
    match i {
        Initial::Exact => fs::Initial::Exact,
        Initial::Approx => fs::Initial::Approx,
        Initial::Calculated => fs::Initial::Calculated,
    }
}

fn unit_xml(u: Unit) -> fs::Fmi2Unit {
    let b = u.base();
    let nz = |x: i32| (x != 0).then_some(x);
    fs::Fmi2Unit {
        name: u.name().to_owned(),
        base_unit: Some(fs::BaseUnit {
            kg: nz(b.kg),
            m: nz(b.m),
            s: nz(b.s),
            rad: nz(b.rad),
            factor: (b.factor != 1.0).then_some(b.factor),
            ..Default::default()
        }),
        display_unit: Vec::new(),
    }
}

fn build<M: Fmi2Model>(table: &Table, guid: &str) -> ModelDescriptionXml {
    let info = M::info();
    let mut units: Vec<Unit> = table.variables.iter().filter_map(|v| v.unit).collect();
    units.sort();
    units.dedup();
    let variables = table
        .variables
        .iter()
        .map(|v| {
            // FMI 2.0 §2.2.7: a start value for initial exact/approx, inputs and constants;
            // none for initial="calculated".
            let start = v.has_start();
            let elem = match &v.start {
                Value::Real(x) => TypeXml::Real(RealXml {
                    // the quantity follows from the unit (Unit::quantity), one place for all FMUs
                    quantity: v.unit.map(|u| u.quantity().to_owned()),
                    unit: v.unit.map(|u| u.name().to_owned()),
                    min: v.min,
                    max: v.max,
                    start: start.then_some(*x),
                }),
                Value::Integer(x) => TypeXml::Integer(IntegerXml {
                    min: v.min.map(|m| m as i32),
                    max: v.max.map(|m| m as i32),
                    start: start.then_some(*x),
                }),
                Value::Boolean(x) => TypeXml::Boolean(BooleanXml { start: start.then_some(*x) }),
                Value::String(x) => TypeXml::String(StringXml { start: start.then(|| x.clone()) }),
            };
            ScalarVariableXml {
                name: v.name.clone(),
                value_reference: v.vr,
                description: (!v.description.is_empty()).then(|| v.description.clone()),
                causality: Some(causality(v.causality)),
                variability: Some(variability(v.variability)),
                initial: v.initial.map(initial),
                elem,
            }
        })
        .collect();
    // FMI 2.0 §2.2.8: <Outputs> lists every output (1-based index into ModelVariables, in
    // ascending order). In Co-Simulation the outputs change only in fmi2DoStep, never when an
    // input is set, so they have no direct feedthrough: dependencies="" (an empty list; an
    // absent attribute would mean "depends on all inputs" and create false algebraic loops).
    let outputs: Vec<UnknownXml> = table
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| UnknownXml { index: i as u32 + 1, dependencies: Some(String::new()) })
        .collect();
    // <InitialUnknowns> (§2.2.8): outputs with initial approx/calculated and calculated
    // parameters, which the FMU computes in initialization mode; dependencies omitted (they
    // may depend on every parameter and input).
    let initial_unknowns: Vec<UnknownXml> = table
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| UnknownXml { index: i as u32 + 1, dependencies: None })
        .collect();
    let de = info.default_experiment;
    let has_de = de.start_time.is_some() || de.stop_time.is_some() || de.tolerance.is_some() || de.step_size.is_some();
    ModelDescriptionXml {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: guid.into(),
        description: Some(info.description.into()),
        author: (!info.author.is_empty()).then(|| info.author.into()),
        version: Some(info.version.into()),
        license: (!info.license.is_empty()).then(|| info.license.into()),
        generation_tool: Some(format!("contactline {} (fmi2 layer)", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: Some("flat".into()),
        co_simulation: fs::CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER.into(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(info.can_handle_variable_communication_step_size),
            can_interpolate_inputs: Some(false),
            max_output_derivative_order: Some(0),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
            source_files: None,
        },
        unit_definitions: (!units.is_empty()).then(|| fs::UnitDefinitions { units: units.into_iter().map(unit_xml).collect() }),
        log_categories: fs::LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| fs::Category { name: (*n).into(), description: Some((*d).into()) })
                .collect(),
        },
        default_experiment: has_de.then_some(fs::DefaultExperiment {
            start_time: de.start_time,
            stop_time: de.stop_time,
            tolerance: de.tolerance,
            step_size: de.step_size,
        }),
        model_variables: ModelVariablesXml { variables },
        model_structure: ModelStructureXml {
            outputs: (!outputs.is_empty()).then_some(OutputsXml { unknowns: outputs }),
            initial_unknowns: (!initial_unknowns.is_empty()).then_some(InitialUnknownsXml { unknowns: initial_unknowns }),
        },
    }
}

/// Re-indents the single-line output of hard-xml (one element per line, two spaces per level)
/// so that the committed files diff well. Works on xmlparser tokens; attribute values are
/// copied as written (already escaped).
fn pretty(xml: &str) -> Result<String, String> {
    use hard_xml::xmlparser::{self, ElementEnd, Token};
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let mut depth = 0usize;
    let mut just_opened = false;
    for tok in xmlparser::Tokenizer::from(xml) {
        match tok.map_err(|e| e.to_string())? {
            Token::ElementStart { local, .. } => {
                out.push('\n');
                out.push_str(&"  ".repeat(depth));
                out.push('<');
                out.push_str(local.as_str());
            }
            Token::Attribute { local, value, .. } => {
                out.push_str(&format!(" {}=\"{}\"", local.as_str(), value.as_str()));
            }
            Token::ElementEnd { end, .. } => match end {
                ElementEnd::Open => {
                    out.push('>');
                    depth += 1;
                    just_opened = true;
                    continue;
                }
                ElementEnd::Empty => out.push_str("/>"),
                ElementEnd::Close(_, local) => {
                    depth = depth.saturating_sub(1);
                    if !just_opened {
                        out.push('\n');
                        out.push_str(&"  ".repeat(depth));
                    }
                    out.push_str(&format!("</{}>", local.as_str()));
                }
            },
            Token::Text { text } if text.as_str().trim().is_empty() => continue,
            Token::Text { text } => out.push_str(text.as_str()),
            Token::Declaration { .. } | Token::Comment { .. } => continue,
            other => return Err(format!("unexpected XML token {other:?}")),
        }
        just_opened = false;
    }
    out.push('\n');
    Ok(out)
}

fn render<M: Fmi2Model>(table: &Table, guid: &str) -> Result<String, String> {
    let xml = build::<M>(table, guid).to_string().map_err(|e| e.to_string())?;
    pretty(&xml)
}

/// The modelDescription.xml text and the GUID of model `M`.
///
/// The GUID is a fingerprint of the XML itself (FMI 2.0 §2.2.1: "fingerprint of xml-file
/// content"): two FNV-1a 64 hashes of the document rendered with an empty guid, written as
/// `{8-4-4-4-12}` hex. Any change of the variable table or the capabilities changes it.
pub fn generate<M: Fmi2Model>() -> Result<(String, String), String> {
    let table = Table::new(M::variables())?;
    let blank = render::<M>(&table, "")?;
    let h1 = fnv1a64(blank.as_bytes());
    let mut seeded = h1.to_le_bytes().to_vec();
    seeded.extend_from_slice(blank.as_bytes());
    let h2 = fnv1a64(&seeded);
    let x = ((h1 as u128) << 64) | h2 as u128;
    let guid = format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        (x >> 96) as u32,
        (x >> 80) as u16,
        (x >> 64) as u16,
        (x >> 48) as u16,
        x & 0xffff_ffff_ffff
    );
    Ok((render::<M>(&table, &guid)?, guid))
}

/// The modelDescription.xml of `M`. Panics if the variable table breaks an FMI rule (the
/// message says which): a build-time error of the adapter.
pub fn model_description_xml<M: Fmi2Model>() -> String {
    match generate::<M>() {
        Ok((xml, _)) => xml,
        Err(e) => panic!("{}: {e}", M::MODEL_IDENTIFIER),
    }
}

/// The GUID of `M` (see [`generate`]).
pub fn guid<M: Fmi2Model>() -> String {
    match generate::<M>() {
        Ok((_, g)) => g,
        Err(e) => panic!("{}: {e}", M::MODEL_IDENTIFIER),
    }
}

fn esc(s: &str) -> String {
    hard_xml::utils::xml_escape(s).into_owned()
}

/// The model's variable table; a table the rules reject is a defect of the adapter, caught by
/// the model-description test, so the generators panic on it.
fn checked_table<M: Fmi2Model>() -> Table {
    match Table::new(M::variables()) {
        Ok(t) => t,
        Err(e) => panic!("{}: {e}", M::MODEL_IDENTIFIER),
    }
}

/// The variables by causality, in the order the generated pages list them (groups without a
/// variable left out): parameters (calculated ones included), inputs, outputs, locals.
fn variable_groups(table: &Table) -> Vec<(&'static str, Vec<&Variable>)> {
    [
        ("Parameters", &[Causality::Parameter, Causality::CalculatedParameter][..]),
        ("Inputs", &[Causality::Input][..]),
        ("Outputs", &[Causality::Output][..]),
        ("Locals", &[Causality::Local][..]),
    ]
    .into_iter()
    .map(|(title, pick)| (title, table.variables.iter().filter(|v| pick.contains(&v.causality)).collect::<Vec<_>>()))
    .filter(|(_, vars)| !vars.is_empty())
    .collect()
}

/// `documentation/index.html` (FMI 2.0 §2.3): the model's guide ([`Fmi2Model::guide`]), then
/// the variables (tables generated from the variable table) and the capabilities.
pub fn documentation_html<M: Fmi2Model>() -> String {
    let info = M::info();
    let table = checked_table::<M>();
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{} — FMI 2.0 Co-Simulation FMU</title>\n", esc(info.model_name)));
    h.push_str("<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}table{border-collapse:collapse}td,th{border:1px solid #aaa;padding:.2em .5em;text-align:left}pre{background:#f4f4f4;padding:.5em;overflow-x:auto}</style>\n</head>\n<body>\n");
    h.push_str(&format!("<h1>{}</h1>\n<p>{}</p>\n", esc(info.model_name), esc(info.description)));
    h.push_str(&format!(
        "<p>FMI 2.0 Co-Simulation, modelIdentifier <code>{}</code>, version {}, GUID <code>{}</code>. \
         Generated by contactline.</p>\n",
        esc(M::MODEL_IDENTIFIER),
        esc(info.version),
        esc(&guid::<M>())
    ));
    // The adapter's guide (Fmi2Model::guide), above the tables generated from the variables.
    let guide = M::guide().trim();
    if !guide.is_empty() {
        h.push_str(guide);
        h.push('\n');
    }
    h.push_str("<h2>Variables</h2>\n<p>Generated from the variable table. In modelDescription.xml every Real with a unit also carries its <code>quantity</code>.</p>\n");
    for (title, vars) in variable_groups(&table) {
        h.push_str(&format!("<h3>{title}</h3>\n<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>unit</th><th>variability</th><th>start</th><th>description</th></tr>\n"));
        for v in vars {
            h.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                esc(&v.name),
                v.vr,
                v.ty().name(),
                v.unit.map(|u| u.name()).unwrap_or(""),
                variability(v.variability),
                if v.has_start() { esc(&v.start.to_string()) } else { "(calculated)".into() },
                esc(&v.description)
            ));
        }
        h.push_str("</table>\n");
    }
    h.push_str(
        "<h2>Capabilities</h2>\n<p>Get/set and serialize FMU state: yes. Variable communication step size: ",
    );
    h.push_str(if info.can_handle_variable_communication_step_size { "yes" } else { "no" });
    h.push_str(". Input interpolation, output derivatives, directional derivatives, asynchronous steps: no.</p>\n");
    let de = info.default_experiment;
    if let (Some(t0), Some(t1)) = (de.start_time, de.stop_time) {
        h.push_str(&format!("<p>Default experiment: {t0} s to {t1} s"));
        if let Some(dt) = de.step_size {
            h.push_str(&format!(", communication step {dt} s"));
        }
        h.push_str(".</p>\n");
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// The variables of a model as Markdown tables (for `docs/fmu-variables.md`, generated like the
/// model description and checked by a test): one table per causality.
pub fn variables_markdown<M: Fmi2Model>() -> String {
    let info = M::info();
    let table = checked_table::<M>();
    let cell = |s: &str| s.replace('|', "\\|").replace('\n', " ");
    let mut m = format!("## {}\n\n{}\n", info.model_name, cell(info.description));
    for (title, vars) in variable_groups(&table) {
        m.push_str(&format!("\n### {title}\n\n| name | vr | type | unit | variability | start | description |\n| --- | ---: | --- | --- | --- | --- | --- |\n"));
        for v in vars {
            m.push_str(&format!(
                "| `{}` | {} | {} | {} | {} | {} | {} |\n",
                v.name,
                v.vr,
                v.ty().name(),
                v.unit.map(|u| u.name()).unwrap_or(""),
                variability(v.variability),
                if v.has_start() { cell(&v.start.to_string()) } else { "(calculated)".into() },
                cell(&v.description)
            ));
        }
    }
    m
}
