//! Stitch wires in the finite-element catenary (a third wire of string elements between the
//! messenger clamps, the hung droppers joined to it), checked against the static solution and
//! the static elasticity network, which carry the stitch wire independently (as a taut string
//! between the clamps, `statics.rs`, `network.rs`); and a coupled run on a stitched line, which
//! the modal model refuses.
use contactline::catenary::statics::elasticity::{elasticity_m, span_points};
use contactline::catenary::{solve_static, CatenarySpec, FeModel, Formulation, Layout, WireId};
use contactline::sim::scenario::CatenarySource;
use contactline::sim::{run, RunOptions, Scenario};
use std::sync::{Arc, OnceLock};

/// The stitched high-speed line in `data/` (12 × 64 m, 18 m stitch wires at 2.8 kN).
fn stitched() -> CatenarySpec {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/highspeed-stitched-c350-like.json");
    CatenarySpec::from_json_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn unstitched() -> CatenarySpec {
    let mut s = stitched();
    s.stitch_wire = None;
    s
}

fn fe(spec: &CatenarySpec) -> Arc<FeModel> {
    Arc::new(FeModel::new(spec).unwrap())
}

fn fe_stitched() -> Arc<FeModel> {
    static M: OnceLock<Arc<FeModel>> = OnceLock::new();
    M.get_or_init(|| fe(&stitched())).clone()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn fe_statics_of_a_stitched_line_match_the_static_solution() {
    let spec = stitched();
    let m = fe_stitched();
    let layout = Layout::new(&spec);
    let sine = solve_static(&layout);
    // the design rule holds the contact wire at its pre-sag: the same dropper forces as the
    // sine-series statics (two discretizations), and as the FE line without stitch wires
    let plain = fe(&unstitched());
    for (d, (a, b)) in m.statics.dropper_tension_n.iter().zip(&sine.dropper_tension_n).enumerate() {
        assert!(rel(*a, *b) < 2.5e-3, "dropper {d}: FE {a:.3} N, static solution {b:.3} N");
    }
    for (a, b) in m.statics.dropper_tension_n.iter().zip(&plain.statics.dropper_tension_n) {
        assert!(rel(*a, *b) < 1e-9, "stitched {a} N, plain {b} N");
    }
    // the stitched droppers' lengths follow the stitch wire's sag below the messenger
    let mut shortest: f64 = 0.0;
    for (i, d) in layout.droppers.iter().enumerate() {
        let (a, b) = (m.statics.dropper_length_m[i], sine.dropper_length_m[i]);
        assert!((a - b).abs() < 0.5e-3, "dropper {i}: FE {a:.5} m, static solution {b:.5} m");
        if d.stitch_support.is_some() {
            let drop = plain.statics.dropper_length_m[i] - a;
            assert!(drop > 0.0, "dropper {i} hangs from a stitch wire: shorter than without it");
            shortest = shortest.max(drop);
        }
    }
    assert!(shortest > 0.01, "the stitch wire sags {shortest} m below the messenger at its droppers");
    // the messenger supports carry the stitch wires too: the same forces as the static solution
    let sine_messenger: Vec<f64> = sine.supports.iter().filter(|s| s.x_m > 1.0 && s.x_m < layout.length_m - 1.0).map(|s| s.messenger_n).collect();
    for (a, b) in m.statics.messenger_support_n.iter().zip(&sine_messenger) {
        assert!(rel(*a, *b) < 5e-3, "messenger support: FE {a:.2} N, static solution {b:.2} N");
    }
    let (with, without): (f64, f64) = (m.statics.messenger_support_n.iter().sum(), plain.statics.messenger_support_n.iter().sum());
    let stitch_weight = 9.0 * (18.0 * 0.31 + 2.0 * 0.2) * contactline::catenary::line::spec::GRAVITY_M_PER_S2;
    assert!(with > without && rel(with - without, stitch_weight) < 0.2, "{with} − {without} N against {stitch_weight} N");
    // at a support the stitch wire hangs below the messenger, tied to it at the clamps
    let s = &layout.supports[6];
    let (a, b) = m.mesh.stitch_nodes[5];
    let sag = m.statics.height_m(&m.mesh, WireId::Messenger, s.x_m) - m.mesh.eval_stitch(&m.statics.shape, 5, s.x_m);
    assert!(sag > 0.01, "stitch wire {sag} m below the messenger at the support");
    for node in [a, b] {
        let x = m.mesh.x_m[node];
        assert_eq!(m.mesh.eval_stitch(&m.statics.shape, 5, x), m.statics.height_m(&m.mesh, WireId::Messenger, x));
    }
}

#[test]
fn fe_elasticity_of_a_stitched_line_matches_the_static_network_and_is_flatter() {
    // the FE line's own static tension-only uplift under 100 N against the sine-series network
    let spec = stitched();
    let m = fe_stitched();
    let plain_spec = unstitched();
    let plain = fe(&plain_spec);
    let layout = Layout::new(&spec);
    let central = layout.span_count().div_ceil(2);
    let xs = span_points(&layout, central, 2.0);
    let network = elasticity_m(&layout, &solve_static(&layout), &xs, 100.0);
    let plain_layout = Layout::new(&plain_spec);
    let network_plain = elasticity_m(&plain_layout, &solve_static(&plain_layout), &xs, 100.0);
    let mut worst: f64 = 0.0;
    let (mut ew, mut eo) = (Vec::new(), Vec::new());
    for (i, &x) in xs.iter().enumerate() {
        let (a, b) = (m.static_uplift_m(x, 100.0), plain.static_uplift_m(x, 100.0));
        assert!(rel(a, network[i]) < 2e-3, "x = {x}: FE {:.3} mm, network {:.3} mm", a * 1e3, network[i] * 1e3);
        assert!(rel(b, network_plain[i]) < 2e-3, "x = {x}, no stitch: FE {:.3} mm, network {:.3} mm", b * 1e3, network_plain[i] * 1e3);
        worst = worst.max(rel(a, network[i]));
        ew.push(a);
        eo.push(b);
    }
    let variation = |e: &[f64]| {
        let (lo, hi) = (e.iter().copied().fold(f64::INFINITY, f64::min), e.iter().copied().fold(0.0, f64::max));
        (hi - lo) / (hi + lo)
    };
    eprintln!(
        "FE elasticity, stitched: {:.2} mm at the support, variation {:.3} (without: {:.2} mm, {:.3}); worst difference to the network {:.3} %",
        ew[0] * 1e3,
        variation(&ew),
        eo[0] * 1e3,
        variation(&eo),
        worst * 100.0
    );
    assert!(ew[0] > 1.3 * eo[0], "softer at the support");
    assert!(variation(&ew) < 0.8 * variation(&eo), "{} vs {}", variation(&ew), variation(&eo));
}

fn on_line(spec: CatenarySpec, model: Formulation) -> Scenario {
    // a lumped pantograph at 300 km/h; statistics over spans 5–7, the run ends in span 8
    Scenario {
        pantograph: "benchmark-3mass".into(),
        catenary: Some(CatenarySource::Inline(Box::new(spec))),
        catenary_model: model,
        stats_spans: [5, 7],
        end_m: Some(470.0),
        ..Scenario::default()
    }
}

#[test]
fn a_stitched_line_runs_in_the_finite_element_model_and_is_refused_by_the_modal_one() {
    let e = run(&on_line(stitched(), Formulation::Modal), RunOptions::default()).err().unwrap().to_string();
    assert!(e.contains("stitch_wire") && e.contains("--catenary-model fe"), "{e}");
    let with = run(&on_line(stitched(), Formulation::Fe), RunOptions { model: Some(fe_stitched()), ..Default::default() }).unwrap();
    let without = run(&on_line(unstitched(), Formulation::Fe), RunOptions::default()).unwrap();
    eprintln!(
        "FE, 300 km/h, spans 5–7: stitched σ {:.2} N, F_min {:.1} N, uplift {:.1} mm; without stitch wires σ {:.2} N, F_min {:.1} N, uplift {:.1} mm",
        with.stats.std_n, with.stats.min_n, with.uplift_max_mm, without.stats.std_n, without.stats.min_n, without.uplift_max_mm
    );
    assert_eq!(with.catenary_model, Formulation::Fe);
    assert!(with.dofs > without.dofs);
    for r in [&with, &without] {
        assert!(rel(r.stats.mean_n, r.applied_mean_force_n) < 0.02, "mean {} N for {} N", r.stats.mean_n, r.applied_mean_force_n);
        assert!(r.stats.std_n > 1.0 && r.stats.std_n.is_finite());
    }
    // the softer support lets the pantograph rise more there
    assert!(with.uplift_max_mm > without.uplift_max_mm, "{} vs {} mm", with.uplift_max_mm, without.uplift_max_mm);
    assert_ne!(with.stats.std_n, without.stats.std_n);
}
