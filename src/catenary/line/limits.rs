//! Limits of what a catenary description may ask for, checked by
//! [`CatenarySpec::validate`] before anything is allocated (so the CLI, the scenario reader and
//! the FMUs share them):
//! - [`check_structure`] (first): hard caps on the counts that size the work (spans, droppers
//!   per span, sine terms), so that no later arithmetic overflows and no huge vector is even
//!   attempted;
//! - [`check_ranges`] (last): the range of each physical value the model is built for
//!   ([`RANGES`]) and the line's length.
//!
//! What building a formulation costs is that formulation's own check (the modal model's memory
//! estimate: `catenary::modal::budget`). Every refusal is a [`SpecError`] naming the field, its
//! value and the limit.
use crate::catenary::line::spec::{CatenarySpec, SpecError, Spans};

/// The per-span values of a list-form description, each with its field and the [`RANGES`] key
/// whose range applies to it.
fn site_values(spec: &CatenarySpec) -> Vec<(String, &'static str, f64)> {
    let mut out = Vec::new();
    for (i, c) in spec.wire_changes.iter().enumerate() {
        let wire = match c.wire {
            crate::catenary::line::spec::WireName::Messenger => "messenger",
            crate::catenary::line::spec::WireName::ContactWire => "contact_wire",
        };
        for (k, v) in [("tension_n", c.tension_n), ("mass_per_length_kg_per_m", c.mass_per_length_kg_per_m), ("bending_stiffness_n_m2", c.bending_stiffness_n_m2)] {
            if let Some(v) = v {
                // the same range as the wire's own value
                let range_key = RANGES.iter().find(|r| r.0.strip_prefix(wire).and_then(|r| r.strip_prefix('.')) == Some(k)).map_or("", |r| r.0);
                out.push((format!("wire_changes[{i}].{k}"), range_key, v));
            }
        }
    }
    let Spans::List(list) = &spec.spans else { return out };
    for (i, sp) in list.iter().enumerate() {
        out.push((format!("spans[{i}].length_m"), "spans.length_m", sp.length_m));
        for (j, d) in sp.droppers.iter().flatten().enumerate() {
            for (k, key, v) in [
                ("axial_stiffness_ea_n", "droppers.axial_stiffness_ea_n", d.axial_stiffness_ea_n),
                ("mass_per_length_kg_per_m", "droppers.mass_per_length_kg_per_m", d.mass_per_length_kg_per_m),
                ("messenger_clamp_mass_kg", "droppers.messenger_clamp_mass_kg", d.messenger_clamp_mass_kg),
                ("contact_clamp_mass_kg", "droppers.contact_clamp_mass_kg", d.contact_clamp_mass_kg),
            ] {
                if let Some(v) = v {
                    out.push((format!("spans[{i}].droppers[{j}].{k}"), key, v));
                }
            }
        }
        for (name, o) in [("support", &sp.support), ("end_support", &sp.end_support)] {
            let Some(o) = o else { continue };
            for (k, key, v) in [
                ("messenger_stiffness_n_per_m", "supports.messenger_stiffness_n_per_m", o.messenger_stiffness_n_per_m),
                ("steady_arm_stiffness_n_per_m", "supports.steady_arm_stiffness_n_per_m", o.steady_arm_stiffness_n_per_m),
                ("steady_arm_mass_kg", "supports.steady_arm_mass_kg", o.steady_arm_mass_kg),
            ] {
                if let Some(v) = v {
                    out.push((format!("spans[{i}].{name}.{k}"), key, v));
                }
            }
        }
    }
    out
}

fn range_of(key: &str) -> (f64, f64) {
    RANGES.iter().find(|r| r.0 == key).map_or((f64::NEG_INFINITY, f64::INFINITY), |r| (r.1, r.2))
}

/// Most spans in one line.
pub const MAX_SPANS: usize = 2_000;
/// Most droppers in one span.
pub const MAX_DROPPERS_PER_SPAN: usize = 100;
/// Most sine terms per wire (the memory budget usually refuses far fewer).
pub const MAX_SINE_TERMS: usize = 10_000_000;
/// Longest line (spans plus the extra length at both ends), m.
pub const MAX_LINE_LENGTH_M: f64 = 100_000.0;

/// Range each physical value must lie in: (field, lowest, highest). Zero is allowed where the
/// lowest is 0; the ranges are orders of magnitude around railway values, wide enough for any
/// real catenary, narrow enough that no intermediate overflows or underflows.
pub const RANGES: &[(&str, f64, f64)] = &[
    ("spans.length_m", 1.0, 1_000.0),
    ("extra_length_m", 0.0, 1_000.0),
    ("encumbrance_m", 0.01, 20.0),
    ("messenger.tension_n", 1.0, 1.0e7),
    ("messenger.mass_per_length_kg_per_m", 1.0e-3, 1.0e3),
    ("messenger.bending_stiffness_n_m2", 0.0, 1.0e7),
    ("contact_wire.tension_n", 1.0, 1.0e7),
    ("contact_wire.mass_per_length_kg_per_m", 1.0e-3, 1.0e3),
    ("contact_wire.bending_stiffness_n_m2", 0.0, 1.0e7),
    ("droppers.axial_stiffness_ea_n", 1.0, 1.0e10),
    ("droppers.mass_per_length_kg_per_m", 0.0, 1.0e2),
    ("droppers.messenger_clamp_mass_kg", 0.0, 1.0e3),
    ("droppers.contact_clamp_mass_kg", 0.0, 1.0e3),
    ("supports.messenger_stiffness_n_per_m", 0.0, 1.0e10),
    ("supports.steady_arm_stiffness_n_per_m", 0.0, 1.0e10),
    ("supports.steady_arm_mass_kg", 0.0, 1.0e3),
    ("damping.rayleigh_alpha_per_s", 0.0, 1.0e3),
    ("damping.rayleigh_beta_s", 0.0, 1.0),
    ("discretization.modal_cutoff_hz", 0.1, 1.0e4),
    ("discretization.fe_modal_cutoff_hz", 0.1, 1.0e4),
];

fn err(field: &str, message: String) -> SpecError {
    SpecError { field: field.to_string(), message }
}

fn value_of(spec: &CatenarySpec, field: &str) -> f64 {
    let s = spec;
    match field {
        // the list form's span lengths are checked one by one ([`site_values`])
        "spans.length_m" => match &s.spans {
            Spans::Uniform(u) => u.length_m,
            Spans::List(_) => f64::NAN,
        },
        "extra_length_m" => s.extra_length_m,
        "encumbrance_m" => s.encumbrance_m,
        "messenger.tension_n" => s.messenger.tension_n,
        "messenger.mass_per_length_kg_per_m" => s.messenger.mass_per_length_kg_per_m,
        "messenger.bending_stiffness_n_m2" => s.messenger.bending_stiffness_n_m2,
        "contact_wire.tension_n" => s.contact_wire.tension_n,
        "contact_wire.mass_per_length_kg_per_m" => s.contact_wire.mass_per_length_kg_per_m,
        "contact_wire.bending_stiffness_n_m2" => s.contact_wire.bending_stiffness_n_m2,
        "droppers.axial_stiffness_ea_n" => s.droppers.axial_stiffness_ea_n,
        "droppers.mass_per_length_kg_per_m" => s.droppers.mass_per_length_kg_per_m,
        "droppers.messenger_clamp_mass_kg" => s.droppers.messenger_clamp_mass_kg,
        "droppers.contact_clamp_mass_kg" => s.droppers.contact_clamp_mass_kg,
        "supports.messenger_stiffness_n_per_m" => s.supports.messenger_stiffness_n_per_m,
        "supports.steady_arm_stiffness_n_per_m" => s.supports.steady_arm_stiffness_n_per_m,
        "supports.steady_arm_mass_kg" => s.supports.steady_arm_mass_kg,
        "damping.rayleigh_alpha_per_s" => s.damping.rayleigh_alpha_per_s,
        "damping.rayleigh_beta_s" => s.damping.rayleigh_beta_s,
        "discretization.modal_cutoff_hz" => s.discretization.modal_cutoff_hz,
        "discretization.fe_modal_cutoff_hz" => s.discretization.fe_modal_cutoff_hz,
        _ => f64::NAN,
    }
}

/// Hard caps on the counts that size the work; run before anything else.
pub fn check_structure(spec: &CatenarySpec) -> Result<(), SpecError> {
    let n = spec.spans.count();
    if n > MAX_SPANS {
        let field = if matches!(spec.spans, Spans::List(_)) { "spans" } else { "spans.count" };
        return Err(err(field, format!("{n} spans is more than the limit of {MAX_SPANS}")));
    }
    let d = spec.droppers.positions_m.len();
    if d > MAX_DROPPERS_PER_SPAN {
        return Err(err("droppers.positions_m", format!("{d} droppers per span is more than the limit of {MAX_DROPPERS_PER_SPAN}")));
    }
    if let Spans::List(list) = &spec.spans {
        for (i, sp) in list.iter().enumerate() {
            let d = sp.droppers.as_ref().map_or(0, Vec::len);
            if d > MAX_DROPPERS_PER_SPAN {
                return Err(err(&format!("spans[{i}].droppers"), format!("{d} droppers in one span is more than the limit of {MAX_DROPPERS_PER_SPAN}")));
            }
        }
    }
    let t = spec.discretization.sine_terms_per_wire;
    if t == 0 {
        return Err(err("discretization.sine_terms_per_wire", "must be at least 1, got 0".into()));
    }
    if t > MAX_SINE_TERMS {
        return Err(err("discretization.sine_terms_per_wire", format!("{t} terms is more than the limit of {MAX_SINE_TERMS}")));
    }
    // upper bounds first (a 1e300 m span would otherwise be reported as too few sine terms);
    // values that are not positive are left to the checks of `validate`, with their messages
    for &(field, _, hi) in RANGES {
        let v = value_of(spec, field);
        if v.is_finite() && v > hi {
            return Err(err(field, format!("{} is above the largest value the model is built for, {hi}", crate::limits::short(v))));
        }
    }
    for (field, key, v) in site_values(spec) {
        let (_, hi) = range_of(key);
        if v.is_finite() && v > hi {
            return Err(err(&field, format!("{} is above the largest value the model is built for, {hi}", crate::limits::short(v))));
        }
    }
    Ok(())
}

/// The range of every physical value, and the line's length.
pub fn check_ranges(spec: &CatenarySpec) -> Result<(), SpecError> {
    let n = spec.spans.count();
    let list = matches!(spec.spans, Spans::List(_));
    for &(field, lo, hi) in RANGES {
        if list && field == "spans.length_m" {
            continue;
        }
        let v = value_of(spec, field);
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(err(field, format!("{} is outside the range the model is built for, [{lo}, {hi}]", crate::limits::short(v))));
        }
    }
    for (field, key, v) in site_values(spec) {
        let (lo, hi) = range_of(key);
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(err(&field, format!("{} is outside the range the model is built for, [{lo}, {hi}]", crate::limits::short(v))));
        }
    }
    let l = spec.total_length_m();
    if !(l.is_finite() && l <= MAX_LINE_LENGTH_M) {
        let field = if list { "spans" } else { "spans.count" };
        return Err(err(field, format!("{n} spans make a {l} m line, longer than the limit of {MAX_LINE_LENGTH_M} m")));
    }
    Ok(())
}

