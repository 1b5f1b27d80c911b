//! Static state of the benchmark catenary: the paper's Table 2, symmetry, force balance, the
//! two static methods, convergence in the number of sine terms.
use contactline::catenary::{statics::relaxation, solve_static, CatenarySpec, Layout};

const OSCAR: [f64; 5] = [167.90, 50.67, 55.47, 47.52, 55.39];

fn central_span(layout: &Layout, forces: &[f64]) -> Vec<f64> {
    let mid = layout.span_count().div_ceil(2);
    layout.droppers.iter().zip(forces).filter(|(d, _)| d.span == mid).map(|(_, f)| *f).collect()
}

#[test]
fn table2_dropper_forces_against_oscar() {
    let layout = Layout::new(&CatenarySpec::benchmark());
    let f = central_span(&layout, &solve_static(&layout).dropper_tension_n);
    for (i, o) in OSCAR.iter().enumerate() {
        let err = (f[i] - o).abs() / o * 100.0;
        assert!(err <= 3.6, "D{} = {:.2} N vs OSCAR {o} N: {err:.2} %", i + 1, f[i]);
    }
    for j in 0..4 {
        let asym = (f[j] - f[8 - j]).abs() / f[j] * 100.0;
        assert!(asym <= 0.5, "D{} vs D{}: {asym:.3} %", j + 1, 9 - j);
    }
}

#[test]
fn support_forces_balance_the_weight() {
    let layout = Layout::new(&CatenarySpec::benchmark());
    let s = solve_static(&layout);
    let w = layout.total_weight_n();
    let rel = (s.total_support_force_n() - w).abs() / w;
    assert!(rel < 1e-6, "supports {} N vs weight {w} N: {rel:e}", s.total_support_force_n());
}

#[test]
fn force_balance_holds_with_anchors_beyond_the_end_supports() {
    let mut spec = CatenarySpec::benchmark();
    spec.extra_length_m = 12.0;
    let layout = Layout::new(&spec);
    let s = solve_static(&layout);
    let w = layout.total_weight_n();
    assert!((s.total_support_force_n() - w).abs() / w < 1e-6);
    assert!(s.anchor_reactions_n.iter().flatten().all(|r| r.abs() > 0.0));
}

#[test]
fn prescribed_presag_is_met_by_the_static_state() {
    let layout = Layout::new(&CatenarySpec::benchmark());
    let s = solve_static(&layout);
    for d in &layout.droppers {
        let y = s.height_m(&layout, contactline::catenary::WireId::Contact, d.x_m);
        assert!((y + d.presag_m).abs() < 1e-9, "dropper {}/{}: {y} vs -{}", d.span, d.index, d.presag_m);
    }
}

#[test]
fn dynamic_relaxation_agrees_with_the_direct_solution() {
    let layout = Layout::new(&CatenarySpec::benchmark());
    let direct = solve_static(&layout);
    let relaxed = relaxation::relax(&layout);
    for (i, (a, b)) in direct.dropper_tension_n.iter().zip(&relaxed.dropper_tension_n).enumerate() {
        assert!((a - b).abs() / a < 1e-3, "dropper {i}: direct {a} N, relaxed {b} N");
    }
    for (i, (a, b)) in direct.dropper_length_m.iter().zip(&relaxed.dropper_length_m).enumerate() {
        assert!((a - b).abs() < 1e-4, "dropper {i}: direct {a} m, relaxed {b} m");
    }
}

#[test]
fn doubling_the_sine_terms_changes_no_dropper_force_by_half_a_percent() {
    let spec = CatenarySpec::benchmark();
    let mut fine = spec.clone();
    fine.discretization.sine_terms_per_wire *= 2;
    let a = solve_static(&Layout::new(&spec)).dropper_tension_n;
    let b = solve_static(&Layout::new(&fine)).dropper_tension_n;
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!((x - y).abs() / y < 5e-3, "dropper {i}: {x} N with {} terms, {y} N with twice", spec.discretization.sine_terms_per_wire);
    }
}

#[test]
fn the_shipped_json_is_the_built_in_benchmark() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/benchmark-catenary.json");
    if std::env::var_os("CONTACTLINE_WRITE_DATA").is_some() {
        std::fs::write(path, serde_json::to_string_pretty(&CatenarySpec::benchmark()).unwrap() + "\n").unwrap();
    }
    let text = std::fs::read_to_string(path).unwrap();
    assert_eq!(CatenarySpec::from_json_str(&text).unwrap(), CatenarySpec::benchmark());
}

#[test]
fn bad_descriptions_are_refused_naming_the_field() {
    let good = serde_json::to_value(CatenarySpec::benchmark()).unwrap();
    let cases: [(&str, serde_json::Value, &str); 5] = [
        ("/contact_wire/tension_n", serde_json::json!(-1.0), "contact_wire.tension_n"),
        ("/messenger/mass_per_length_kg_per_m", serde_json::json!(0.0), "messenger.mass_per_length_kg_per_m"),
        ("/droppers/positions_m", serde_json::json!([4.5, 60.0]), "droppers"),
        ("/droppers/presag_m", serde_json::json!([0.0]), "droppers.presag_m"),
        ("/discretization/sine_terms_per_wire", serde_json::json!(100), "discretization.sine_terms_per_wire"),
    ];
    for (ptr, v, field) in cases {
        let mut j = good.clone();
        *j.pointer_mut(ptr).unwrap() = v;
        let e = CatenarySpec::from_json_str(&j.to_string()).unwrap_err().to_string();
        assert!(e.contains(field), "{ptr}: {e}");
    }
    let mut j = good.clone();
    j["spans"]["colour"] = serde_json::json!("red");
    let e = CatenarySpec::from_json_str(&j.to_string()).unwrap_err().to_string();
    assert!(e.contains("colour"), "{e}");
}
