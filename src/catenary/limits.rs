//! Limits of what a catenary description may ask for, checked before anything is allocated.
//!
//! Two kinds of check, both run by [`super::CatenarySpec::validate`] (so the CLI, the scenario
//! reader and the Catenary FMU share them):
//! - [`check_structure`] (first): hard caps on the counts that size the work (spans, droppers
//!   per span, sine terms), so that no later arithmetic overflows and no huge vector is even
//!   attempted;
//! - [`check_budget`] (last): the range of each physical value the model is built for
//!   ([`RANGES`]) and the line's length; then the cut-off must leave the series enough terms above it for the
//!   attachment functions, and the estimated peak memory of building the modal model
//!   ([`estimate`]: sine tables, Ritz basis size² for the eigenproblem, the grid tables) must fit
//!   the memory budget ([`crate::limits::memory_budget_bytes`]).
//!
//! Every refusal is a [`SpecError`] naming the field, its value and the limit.
use super::modes::{GRID_SPACING_M, LOW_TERMS_PER_CUTOFF_TERM};
use super::residual::{DROPPER_REACH_M, PAIR_REACH_M};
use super::spec::{CatenarySpec, SpecError, Spans};

/// The per-span values of a list-form description, each with its field and the [`RANGES`] key
/// whose range applies to it.
fn site_values(spec: &CatenarySpec) -> Vec<(String, &'static str, f64)> {
    let mut out = Vec::new();
    for (i, c) in spec.wire_changes.iter().enumerate() {
        let wire = match c.wire {
            super::spec::WireName::Messenger => "messenger",
            super::spec::WireName::ContactWire => "contact_wire",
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

/// Estimated sizes of the modal model a description builds (before building it).
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Loaded points (droppers and interior supports).
    pub points: usize,
    /// Low sine terms kept per wire (messenger, contact wire), before clamping to the series.
    pub low_terms: [f64; 2],
    /// Size of the Ritz basis, the order of the dense eigenproblem.
    pub basis: f64,
    /// Samples of the mode-shape grid along the line.
    pub grid: f64,
    /// Peak bytes of the sine tables (points × terms: statics, attachment functions, network).
    pub sine_bytes: f64,
    /// Peak bytes of the dense eigenproblem (mass, stiffness, factor, eigenvectors: basis²).
    pub eigen_bytes: f64,
    /// Bytes of the grid tables (mode shapes, residual flexibilities).
    pub grid_bytes: f64,
}

impl Estimate {
    pub fn total_bytes(&self) -> f64 {
        self.sine_bytes + self.eigen_bytes + self.grid_bytes
    }
}

/// Low sine terms per wire for the cut-off, as [`super::ModalModel::new`] computes them
/// (unclamped, in f64 so that no cast overflows).
pub fn low_terms(spec: &CatenarySpec) -> [f64; 2] {
    let l = spec.total_length_m();
    let f = spec.discretization.modal_cutoff_hz;
    [&spec.messenger, &spec.contact_wire].map(|w| {
        let c = (w.tension_n / w.mass_per_length_kg_per_m).sqrt();
        (LOW_TERMS_PER_CUTOFF_TERM * 2.0 * l * f / c).ceil().max(1.0)
    })
}

/// Upper estimate of the memory [`super::ModalModel::new`] needs at its peak. All in f64 (8-byte
/// values), summing the large transient and kept arrays; measured against the benchmark it is
/// about 1.5× the real peak resident memory (335 MB estimated, 230 MB measured), so it errs on
/// the safe side. Call only after [`check_structure`].
pub fn estimate(spec: &CatenarySpec) -> Estimate {
    let n0 = spec.discretization.sine_terms_per_wire as f64;
    let nd = spec.dropper_data().len() as f64;
    let n = spec.spans.count();
    let interior = if spec.extra_length_m > 0.0 { n + 1 } else { n.saturating_sub(1) };
    let ns = interior as f64;
    let p = nd + ns;
    let nu = nd + 2.0 * ns;
    let lt = low_terms(spec);
    let nc = lt.map(|x| x.min(n0));
    let basis = nc[0] + nc[1] + 2.0 * p;
    let l = spec.total_length_m();
    let grid = (l / GRID_SPACING_M).round() + 1.0;
    let threads = rayon::current_num_threads().max(1) as f64;
    let chunk = 256.0;
    let offsets = (PAIR_REACH_M / GRID_SPACING_M).ceil() + 1.0;
    let reach = (2.0 * DROPPER_REACH_M / GRID_SPACING_M).ceil() + 1.0;
    let f = 8.0;
    // statics, network, attachment tails and their weighted copies: 4 tables of points × terms;
    // per thread, the sines of a chunk of grid points (and the reach beyond it) × terms.
    let sine_bytes = f * (4.0 * p * n0 + threads * (2.0 * chunk + offsets + p) * n0);
    // assembled mass and stiffness, the factor, the reduced matrix and its symmetric copy, the
    // eigenvectors and the shapes: 8 dense basis × basis matrices at the peak.
    let eigen_bytes = f * 8.0 * basis * basis;
    // mode shapes on the grid (and their copy while concatenated), g(x) and H g(x) on the grid,
    // pair and dropper residual tables, the network matrices.
    let grid_bytes = f
        * (2.0 * grid * basis
            + 2.0 * grid * (p + nu)
            + 2.0 * grid * offsets
            + nd * reach.min(grid)
            + nd * nd
            + 3.0 * nu * nu
            + threads * 2.0 * chunk * basis);
    Estimate { points: p as usize, low_terms: lt, basis, grid, sine_bytes, eigen_bytes, grid_bytes }
}

/// Extra sine terms above the low terms that the attachment functions need: two per loaded
/// point (at exactly one per point the reduced mass matrix was found singular).
pub const TAIL_TERMS_PER_POINT: usize = 2;

fn gib(b: f64) -> String {
    if b >= 1024.0 * 1024.0 * 1024.0 {
        format!("{:.1} GiB", b / (1024.0 * 1024.0 * 1024.0))
    } else {
        format!("{:.0} MiB", b / (1024.0 * 1024.0))
    }
}

/// The cut-off against the series' resolution, and the estimated memory against the budget.
pub fn check_budget(spec: &CatenarySpec) -> Result<(), SpecError> {
    check_ranges(spec)?;
    let e = estimate(spec);
    let n0 = spec.discretization.sine_terms_per_wire;
    let cutoff = spec.discretization.modal_cutoff_hz;
    let tail = TAIL_TERMS_PER_POINT * e.points;
    // The cut-off: both wires need their low terms plus the attachment functions' tail terms.
    let worst = e.low_terms[0].max(e.low_terms[1]);
    // (without loaded points there are no attachment functions: the low terms are simply
    // clamped to the series, as a bare wire needs)
    if e.points > 0 && worst + tail as f64 > n0 as f64 {
        // the largest cut-off these terms allow (the low-term count scales with the cut-off)
        let max_hz = cutoff * (n0 as f64 - tail as f64).max(0.0) / worst;
        let need = worst as u64 + tail as u64;
        return Err(err(
            "discretization.modal_cutoff_hz",
            format!(
                "{cutoff} Hz needs {worst} low sine terms per wire plus {tail} for the {} loaded points, {need} in all, but sine_terms_per_wire is {n0}: use a cut-off of at most {max_hz:.1} Hz, or at least {need} sine terms",
                e.points
            ),
        ));
    }
    let budget = crate::limits::memory_budget_bytes() as f64;
    let total = e.total_bytes();
    if total > budget {
        let parts = [
            ("discretization.sine_terms_per_wire", e.sine_bytes, format!("{n0} terms: sine tables of {} points × {n0} terms, {}", e.points, gib(e.sine_bytes))),
            ("discretization.modal_cutoff_hz", e.eigen_bytes, format!("{cutoff} Hz: a Ritz basis of {} functions, its eigenproblem {}", e.basis, gib(e.eigen_bytes))),
            (if matches!(spec.spans, Spans::List(_)) { "spans" } else { "spans.count" }, e.grid_bytes, format!("{} spans: a {} m line, grid tables {}", spec.spans.count(), crate::limits::short(spec.total_length_m()), gib(e.grid_bytes))),
        ];
        let (field, _, _) = parts.iter().max_by(|a, b| a.1.total_cmp(&b.1)).expect("three parts");
        let detail: Vec<&str> = parts.iter().map(|p| p.2.as_str()).collect();
        return Err(err(
            field,
            format!(
                "building this catenary's modal model would need about {} ({}), over the memory budget of {} ({} to change it)",
                gib(total),
                detail.join("; "),
                gib(budget),
                crate::limits::MEMORY_BUDGET_ENV
            ),
        ));
    }
    Ok(())
}

/// The field most likely to blame for a messenger that sags too far, and the rough sag it
/// gives: (field, text). The sag of a messenger carrying both wires' weight over the longest
/// span is about (ρ_M + ρ_C)·g·L²/(8·T_M); each ingredient is compared with the benchmark's
/// ([`CatenarySpec::benchmark`]) by how much it raises that sag, and the largest factor is
/// named (the message lists them all).
fn sag_cause(spec: &CatenarySpec) -> (String, String) {
    use crate::limits::{short, short4};
    let r = CatenarySpec::benchmark();
    let (rm, rc, tm, h) = (spec.messenger.mass_per_length_kg_per_m, spec.contact_wire.mass_per_length_kg_per_m, spec.messenger.tension_n, spec.encumbrance_m);
    let (rm0, rc0, tm0, l0, h0) = (r.messenger.mass_per_length_kg_per_m, r.contact_wire.mass_per_length_kg_per_m, r.messenger.tension_n, r.spans.length_m(0), r.encumbrance_m);
    let (mut longest, mut l) = (0, 0.0);
    for i in 0..spec.spans.count() {
        if spec.spans.length_m(i) > l {
            (longest, l) = (i, spec.spans.length_m(i));
        }
    }
    let span_field = if matches!(spec.spans, Spans::List(_)) { format!("spans[{longest}].length_m") } else { "spans.length_m".to_string() };
    let factors = [
        ("messenger.mass_per_length_kg_per_m".to_string(), (rm + rc0) / (rm0 + rc0)),
        ("contact_wire.mass_per_length_kg_per_m".to_string(), (rm0 + rc) / (rm0 + rc0)),
        ("messenger.tension_n".to_string(), tm0 / tm),
        (span_field.clone(), (l / l0).powi(2)),
        ("encumbrance_m".to_string(), h0 / h),
    ];
    let field = factors.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map_or("encumbrance_m".to_string(), |f| f.0.clone());
    let sag = (rm + rc) * super::spec::GRAVITY_M_PER_S2 * l * l / (8.0 * tm);
    let text = format!(
        "the messenger sags about {} m in a {} m span, (ρ_M + ρ_C)·g·L²/(8·T_M) with messenger.mass_per_length_kg_per_m {} kg/m, contact_wire.mass_per_length_kg_per_m {} kg/m, {span_field} {} m, messenger.tension_n {} N, against encumbrance_m {} m",
        short4(sag),
        short(l),
        short(rm),
        short(rc),
        short(l),
        short(tm),
        short(h)
    );
    (field, text)
}

/// A static state that could not be solved or is not physical (`what`), as an error naming
/// the field most likely to blame (the finite-element statics' refusals).
pub fn static_state_error(spec: &CatenarySpec, what: &str) -> SpecError {
    let (field, cause) = sag_cause(spec);
    err(&field, format!("the static state does not settle: {what}; {cause}"))
}

/// Solves the sine-series static state of `spec` and checks that it is physical
/// ([`check_static_state`]); run last by [`CatenarySpec::validate`], so that no model is built
/// on a line whose static state does not exist. Lines the sine-series statics cannot carry
/// ([`CatenarySpec::check_series_statics`]) are left to the finite-element statics, which
/// refuse a dropper that is not positive in length themselves.
pub fn check_statics(spec: &CatenarySpec) -> Result<(), SpecError> {
    if spec.check_series_statics().is_err() {
        return Ok(());
    }
    let layout = super::Layout::new(spec);
    let statics = super::statics::try_solve_static(&layout).map_err(|e| {
        let (field, cause) = sag_cause(spec);
        err(&field, format!("the static state does not settle ({e}); {cause}"))
    })?;
    check_static_state(spec, &layout, &statics)
}

/// A static state that can hang: finite, a static state the tension-only droppers settle in
/// (a dropper the design rule asks to push goes slack: the network must find the state the
/// line then hangs in, [`super::network::Network::try_solve_tension_only`]), every dropper
/// of positive length (the messenger above the contact wire), and neither wire sagging more
/// than the encumbrance below the supports' level in a span with droppers (sampled midway
/// between neighbouring loaded points, where a taut wire under its weight sags most; a span
/// without droppers holds two bare wires, with no encumbrance between them). Each
/// refusal names the field most likely to blame and the values behind it.
pub fn check_static_state(spec: &CatenarySpec, layout: &super::Layout, st: &super::StaticState) -> Result<(), SpecError> {
    use super::WireId;
    use crate::limits::{short, short4};
    let finite = st.dropper_tension_n.iter().chain(&st.dropper_length_m).chain(&st.dropper_stiffness_n_per_m).chain(st.coefficients.iter().flatten()).all(|v| v.is_finite());
    if !finite {
        let (field, cause) = sag_cause(spec);
        return Err(err(&field, format!("the static state does not settle (a dropper force, length or wire coefficient is not finite); {cause}")));
    }
    let data = spec.dropper_data();
    let name = |k: usize| {
        let d = &layout.droppers[k];
        format!("dropper {} of span {} (x = {} m)", d.index, d.span, short(d.x_m))
    };
    // the shortest dropper
    let shortest = (0..layout.droppers.len()).min_by(|&a, &b| st.dropper_length_m[a].total_cmp(&st.dropper_length_m[b]));
    if let Some(k) = shortest.filter(|&k| st.dropper_length_m[k] <= 0.0) {
        let stitch = layout.droppers[k].stitch_support.and_then(|s| spec.support_data().get(s).and_then(|d| d.stitch_field.clone()));
        let (mut field, cause) = sag_cause(spec);
        let mut why = cause;
        if let Some(f) = stitch {
            field = f.clone();
            why = format!("it hangs from the stitch wire `{f}`, which sags too far with the droppers on it (raise its tension_n or shorten it); {why}");
        }
        return Err(err(
            &field,
            format!(
                "dropper lengths must be positive after the statics, but {} would be {} m long (the messenger below the contact wire there); {why}: lighten the wires, raise messenger.tension_n, shorten the spans or raise encumbrance_m",
                name(k),
                short4(st.dropper_length_m[k])
            ),
        ));
    }
    // sag between the loaded points, between the end supports
    let h = spec.encumbrance_m;
    for span in &layout.spans {
        let (a, b) = (span.x_start_m, span.x_start_m + span.length_m);
        let mut xs: Vec<f64> = vec![a, b];
        xs.extend(layout.droppers.iter().filter(|d| d.x_m > a && d.x_m < b).map(|d| d.x_m));
        if xs.len() == 2 {
            // no dropper: two bare wires (a trolley wire, a test line), no encumbrance between them
            continue;
        }
        xs.sort_by(f64::total_cmp);
        for w in xs.windows(2) {
            let x = 0.5 * (w[0] + w[1]);
            for (wire, label) in [(WireId::Messenger, "messenger"), (WireId::Contact, "contact wire")] {
                let y = st.height_m(layout, wire, x);
                if y < -h {
                    let (field, cause) = if wire == WireId::Contact {
                        let field = if matches!(spec.spans, Spans::List(_)) { format!("spans[{}].droppers", span.number - 1) } else { "droppers.positions_m".to_string() };
                        (
                            field,
                            format!(
                                "{} m between loaded points at {} m and {} m (contact_wire.mass_per_length_kg_per_m {} kg/m, contact_wire.tension_n {} N): place droppers closer together",
                                short4(w[1] - w[0]),
                                short4(w[0]),
                                short4(w[1]),
                                short(spec.contact_wire.mass_per_length_kg_per_m),
                                short(spec.contact_wire.tension_n)
                            ),
                        )
                    } else {
                        sag_cause(spec)
                    };
                    return Err(err(
                        &field,
                        format!(
                            "the sag must lie within the encumbrance, but the {label} hangs {} m below the supports at x = {} m in span {}, more than encumbrance_m {} m; {cause}",
                            short4(-y),
                            short4(x),
                            span.number,
                            short(h)
                        ),
                    ));
                }
            }
        }
    }
    // a dropper in compression: the tension-only line cannot hang so, the dropper goes slack
    // and the line hangs differently; the network must find that state (it may, e.g. with a
    // Monte Carlo dropper-length tolerance)
    if let Some(k) = (0..layout.droppers.len()).find(|&k| st.dropper_tension_n[k] <= 0.0) {
        let net = super::network::Network::new(layout, st);
        if let Err(e) = net.try_solve_tension_only(&nalgebra::DVector::zeros(net.unknowns())) {
            let field = data.get(k).map_or("droppers.presag_m".to_string(), |d| d.presag_field.clone());
            return Err(err(
                &field,
                format!(
                    "pre-sag {} m: the static state does not settle ({e}): {} would have to push with {} N to hold the contact wire at this pre-sag, but droppers carry tension only; bring the pre-sag closer to its neighbours' (or the droppers closer together)",
                    short(layout.droppers[k].presag_m),
                    name(k),
                    short4(-st.dropper_tension_n[k])
                ),
            ));
        }
    }
    Ok(())
}
