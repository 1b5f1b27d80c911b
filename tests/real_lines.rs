//! Real lines: the per-span description (same bits as the uniform shorthand when it repeats the
//! benchmark's span), errors naming the span and field, what the sine series refuses (stitch
//! wires, a change of bending stiffness; the other wire changes: `tests/wire_changes.rs`), and per-site data reaching the model. (The finite-element model's stitch
//! wires: `tests/stitch_fe.rs`.)
use contactline::catenary::line::spec::{SpanSpec, Spans, StitchWire, SupportSpec, WireChange, WireName};
use contactline::catenary::{solve_static, CatenaryModel, CatenarySpec, Layout, ModalModel};
use contactline::sim::{run, RunOptions, Scenario};
use std::sync::Arc;

fn short_run(model: Arc<dyn CatenaryModel>) -> contactline::sim::RunResult {
    let s = Scenario { pantograph: "benchmark-3mass".into(), stats_spans: [2, 3], end_m: Some(170.0), ..Scenario::default() };
    run(&s, RunOptions { model: Some(model), ..Default::default() }).unwrap()
}

#[test]
fn a_span_list_repeating_the_benchmark_gives_the_same_bits() {
    let uniform = CatenarySpec::benchmark();
    let list = uniform.to_span_list();
    assert!(matches!(list.spans, Spans::List(ref l) if l.len() == 10));
    // through JSON, as a user would write it
    let text = serde_json::to_string_pretty(&list).unwrap();
    let list = CatenarySpec::from_json_str(&text).unwrap();

    let (la, lb) = (Layout::new(&uniform), Layout::new(&list));
    let (sa, sb) = (solve_static(&la), solve_static(&lb));
    assert_eq!(sa.dropper_tension_n, sb.dropper_tension_n);
    assert_eq!(sa.dropper_length_m, sb.dropper_length_m);
    assert_eq!(sa.coefficients, sb.coefficients);
    assert_eq!(sa.supports, sb.supports);

    let ma: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&uniform).unwrap());
    let mb: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&list).unwrap());
    assert_eq!(ma.dofs(), mb.dofs());
    let (ra, rb) = (short_run(ma), short_run(mb));
    assert_eq!(ra.series.total_force_n, rb.series.total_force_n);
    assert_eq!(ra.stats, rb.stats);
}

#[test]
fn the_shipped_benchmark_file_loads_unchanged() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/benchmark-catenary.json");
    let spec = CatenarySpec::from_json_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(spec, CatenarySpec::benchmark());
}

#[test]
fn every_shipped_line_description_loads() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/data");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            let text = std::fs::read_to_string(&p).unwrap();
            CatenarySpec::from_json_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            n += 1;
        }
    }
    assert!(n >= 3, "{n} line descriptions in data/");
}

fn list_json(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v = serde_json::to_value(CatenarySpec::benchmark().to_span_list()).unwrap();
    edit(&mut v);
    v.to_string()
}

#[test]
fn errors_name_the_span_and_the_field() {
    // a bad value: validation
    let e = CatenarySpec::from_json_str(&list_json(|v| v["spans"][3]["droppers"][2]["presag_m"] = 5.0.into())).unwrap_err();
    assert_eq!(e.field, "spans[3].droppers[2].presag_m", "{e}");
    let e = CatenarySpec::from_json_str(&list_json(|v| v["spans"][4]["droppers"][8]["x_m"] = 70.0.into())).unwrap_err();
    assert_eq!(e.field, "spans[4].droppers[8].x_m", "{e}");
    assert!(e.message.contains("spans[4]"), "{e}");
    let e = CatenarySpec::from_json_str(&list_json(|v| v["spans"][2]["support"]["steady_arm_mass_kg"] = (-1.0).into())).unwrap_err();
    assert_eq!(e.field, "spans[2].support.steady_arm_mass_kg", "{e}");
    let e = CatenarySpec::from_json_str(&list_json(|v| v["spans"][1]["length_m"] = 0.0.into())).unwrap_err();
    assert_eq!(e.field, "spans[1].length_m", "{e}");
    // a bad type or an unknown key: the parser, with the path
    let e = CatenarySpec::from_json_str(&list_json(|v| v["spans"][3]["droppers"][2]["presag_m"] = "deep".into())).unwrap_err();
    assert_eq!(e.field, "spans[3].droppers[2].presag_m", "{e}");
    let e = CatenarySpec::from_json_str(&list_json(|v| v["spans"][6]["droppers"][0]["presag_mm"] = 1.0.into())).unwrap_err();
    assert!(e.field.starts_with("spans[6].droppers[0]") && e.message.contains("presag_mm"), "{e}");
    // both or neither of pre-sag and design height
    let e = CatenarySpec::from_json_str(&list_json(|v| {
        v["spans"][0]["droppers"][1].as_object_mut().unwrap().remove("presag_m");
    }))
    .unwrap_err();
    assert_eq!(e.field, "spans[0].droppers[1].presag_m", "{e}");
}

#[test]
fn design_heights_give_the_same_line_as_presags() {
    let a = CatenarySpec::benchmark().to_span_list();
    let mut b = a.clone();
    b.contact_wire_height_m = Some(5.3);
    if let Spans::List(l) = &mut b.spans {
        for sp in l {
            for d in sp.droppers.as_mut().unwrap() {
                d.design_height_m = Some(5.3 - d.presag_m.take().unwrap());
            }
        }
    }
    b.validate().unwrap();
    a.validate().unwrap();
    let (la, lb) = (Layout::new(&a), Layout::new(&b));
    for (da, db) in la.droppers.iter().zip(&lb.droppers) {
        assert!((da.presag_m - db.presag_m).abs() < 1e-12);
    }
}

#[test]
fn per_span_data_reach_the_statics() {
    // a stiffer steady arm at support 6 (start of span 6) carries more of the contact wire's
    // weight there; the other supports are the benchmark's
    let mut spec = CatenarySpec::benchmark().to_span_list();
    if let Spans::List(l) = &mut spec.spans {
        l[5].support.as_mut().unwrap().steady_arm_stiffness_n_per_m = Some(2.0e4);
        l[5].support.as_mut().unwrap().steady_arm_mass_kg = Some(3.0);
        // and a heavier dropper in span 3
        l[2].droppers.as_mut().unwrap()[4].mass_per_length_kg_per_m = Some(0.5);
    }
    spec.validate().unwrap();
    let layout = Layout::new(&spec);
    assert_eq!(layout.supports[5].steady_arm_stiffness_n_per_m, 2.0e4);
    assert_eq!(layout.supports[4].steady_arm_stiffness_n_per_m, 2673.58);
    let base = Layout::new(&CatenarySpec::benchmark());
    let w = layout.total_weight_n() - base.total_weight_n();
    let expect = 9.81 * (2.0 + (0.5 - 0.117) * (1.2 - 0.055));
    assert!((w - expect).abs() < 1e-9, "{w} vs {expect}");
    let s = solve_static(&layout);
    let rel = (s.total_support_force_n() - layout.total_weight_n()).abs() / layout.total_weight_n();
    assert!(rel < 1e-6, "{rel}");
    // the stiffness matters in the network (elasticity at that support falls)
    let up = |l: &Layout| {
        let st = solve_static(l);
        contactline::catenary::statics::elasticity::elasticity_m(l, &st, &[l.supports[5].x_m], 100.0)[0]
    };
    assert!(up(&layout) < 0.8 * up(&base), "{} vs {}", up(&layout), up(&base));
    // the uniform accessor refuses to guess; the per-site one answers
    assert!(std::panic::catch_unwind(|| layout.support_stiffness_n_per_m(contactline::catenary::WireId::Contact)).is_err());
    assert_eq!(base.support_stiffness_n_per_m(contactline::catenary::WireId::Contact), 2673.58);
}

#[test]
fn uneven_spans_run() {
    let mut spec = CatenarySpec::benchmark().to_span_list();
    if let Spans::List(l) = &mut spec.spans {
        // span 5 shortened to 50 m: its droppers squeezed proportionally
        let sp: &mut SpanSpec = &mut l[4];
        sp.length_m = 50.0;
        for d in sp.droppers.as_mut().unwrap() {
            d.x_m *= 50.0 / 55.0;
        }
    }
    spec.validate().unwrap();
    let layout = Layout::new(&spec);
    assert_eq!(layout.span_start_m(6), 270.0);
    assert_eq!(layout.length_m, 545.0);
    let s = Scenario { pantograph: "benchmark-3mass".into(), stats_window_m: Some([200.0, 300.0]), end_m: Some(320.0), ..Scenario::default() };
    let m: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&spec).unwrap());
    let r = run(&s, RunOptions { model: Some(m), ..Default::default() }).unwrap();
    assert!(r.stats.mean_n > 100.0 && r.stats.std_n > 0.0, "{:?}", r.stats);
}

#[test]
fn the_sine_series_refuses_a_stitch_wire_naming_the_field() {
    let mut spec = CatenarySpec::benchmark();
    spec.stitch_wire = Some(StitchWire { length_m: 18.0, tension_n: 3500.0, mass_per_length_kg_per_m: 0.31, clamp_mass_kg: 0.2 });
    spec.validate().unwrap(); // a valid description…
    let e = ModalModel::new(&spec).err().unwrap(); // …that the modal model cannot carry
    assert_eq!(e.field, "stitch_wire");
    assert!(e.message.contains("third") && e.message.contains("contactline static"), "{e}");
    let layout = Layout::new(&spec);
    // the first and last dropper of every span hang from the stitch wires of the interior supports
    let hung: Vec<(usize, usize)> = layout.droppers.iter().filter(|d| d.stitch_support.is_some()).map(|d| (d.span, d.index)).collect();
    assert_eq!(hung.len(), 18, "{hung:?}");
    assert!(!hung.contains(&(1, 1)) && hung.contains(&(1, 9)) && hung.contains(&(2, 1)));

    let mut spec = CatenarySpec::benchmark().to_span_list();
    if let Spans::List(l) = &mut spec.spans {
        l[3].support = Some(SupportSpec {
            stitch_wire: Some(StitchWire { length_m: 18.0, tension_n: 3500.0, mass_per_length_kg_per_m: 0.31, clamp_mass_kg: 0.0 }),
            ..SupportSpec::default()
        });
    }
    let e = ModalModel::new(&spec).err().unwrap();
    assert_eq!(e.field, "spans[3].support.stitch_wire", "{e}");
    // a stitch wire too short to carry a dropper is an error of the description
    if let Spans::List(l) = &mut spec.spans {
        l[3].support.as_mut().unwrap().stitch_wire.as_mut().unwrap().length_m = 6.0;
    }
    assert_eq!(spec.validate().unwrap_err().field, "spans[3].support.stitch_wire.length_m");
}

#[test]
fn the_sine_series_refuses_a_change_of_bending_stiffness() {
    let mut spec = CatenarySpec::benchmark();
    let change = |mass: f64, ei: f64| WireChange {
        x_m: 220.0,
        wire: WireName::ContactWire,
        tension_n: Some(22_000.0),
        mass_per_length_kg_per_m: Some(mass),
        bending_stiffness_n_m2: Some(ei),
        notes: None,
    };
    spec.wire_changes = vec![change(1.35, 195.0)]; // the same data: no change, carried exactly
    spec.check_modal().unwrap_or_else(|e| panic!("{e}"));
    spec.wire_changes = vec![change(1.08, 195.0)]; // a density change it carries (tests/wire_changes.rs)
    spec.check_modal().unwrap_or_else(|e| panic!("{e}"));
    spec.wire_changes = vec![change(1.08, 124.8)];
    spec.validate().unwrap();
    let e = ModalModel::new(&spec).err().unwrap();
    assert_eq!(e.field, "wire_changes[0].bending_stiffness_n_m2");
    assert!(e.message.contains("220") && e.message.contains("--catenary-model fe"), "{e}");
}

fn stitched_line() -> CatenarySpec {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/highspeed-stitched-c350-like.json");
    CatenarySpec::from_json_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn elasticity_of(spec: &CatenarySpec, xs: &[f64], force_n: f64) -> Vec<f64> {
    let l = Layout::new(spec);
    let s = solve_static(&l);
    contactline::catenary::statics::elasticity::elasticity_m(&l, &s, xs, force_n)
}

#[test]
fn a_stitch_wire_flattens_the_elasticity() {
    let with = stitched_line();
    let mut without = with.clone();
    without.stitch_wire = None;
    let (lw, lo) = (Layout::new(&with), Layout::new(&without));
    let (sw, so) = (solve_static(&lw), solve_static(&lo));
    // the design rule holds the contact wire at its pre-sag either way: the same dropper forces
    assert_eq!(sw.dropper_tension_n, so.dropper_tension_n);
    // the supports carry the weight, stitch wires and their clamps included
    let w = lw.total_weight_n();
    assert!((sw.total_support_force_n() - w).abs() / w < 1e-9, "{} vs {w}", sw.total_support_force_n());
    assert!(w > lo.total_weight_n());
    // stitched droppers are longer: the stitch wire hangs below the messenger between its clamps
    let stitched: Vec<usize> = (0..lw.droppers.len()).filter(|&i| lw.droppers[i].stitch_support.is_some()).collect();
    assert!(!stitched.is_empty());
    for &i in &stitched {
        assert!(sw.dropper_length_m[i] < so.dropper_length_m[i] + 1e-12, "the stitch sags: a shorter dropper");
    }
    // elasticity across the central span: softer at the support, less variation
    let central = lw.span_count().div_ceil(2);
    let xs = contactline::catenary::statics::elasticity::span_points(&lw, central, 0.5);
    let (ew, eo) = (elasticity_of(&with, &xs, 100.0), elasticity_of(&without, &xs, 100.0));
    let variation = |e: &[f64]| {
        let (lo, hi) = (e.iter().copied().fold(f64::INFINITY, f64::min), e.iter().copied().fold(0.0, f64::max));
        (hi - lo) / (hi + lo)
    };
    assert!(ew[0] > 1.3 * eo[0], "at the support: {} vs {} mm", ew[0] * 1e3, eo[0] * 1e3);
    assert!(variation(&ew) < 0.8 * variation(&eo), "{} vs {}", variation(&ew), variation(&eo));
}

#[test]
fn a_soft_stitch_wire_is_a_line_without_its_droppers() {
    // Independent check of the stitch wire in the static network: with almost no tension the
    // stitch wire gives way, so under a small force the droppers hung from it carry nothing
    // more — the line is elastically the same as one without them.
    let mut soft = stitched_line();
    soft.stitch_wire.as_mut().unwrap().tension_n = 1.0e-3;
    soft.stitch_wire.as_mut().unwrap().mass_per_length_kg_per_m = 1.0e-9;
    soft.stitch_wire.as_mut().unwrap().clamp_mass_kg = 0.0;
    let layout = Layout::new(&soft);
    let mut none = soft.to_span_list();
    none.stitch_wire = None;
    if let Spans::List(l) = &mut none.spans {
        let n = l.len();
        for (i, sp) in l.iter_mut().enumerate() {
            let ds = sp.droppers.as_mut().unwrap();
            if i + 1 < n {
                ds.pop(); // hung from the stitch wire of the support at the end of the span
            }
            if i > 0 {
                ds.remove(0); // … and of the support at its start
            }
            sp.support.as_mut().unwrap().stitch_wire = None;
            sp.support.as_mut().unwrap().no_stitch_wire = false;
            if let Some(e) = sp.end_support.as_mut() {
                e.no_stitch_wire = false;
            }
        }
    }
    none.validate().unwrap();
    assert_eq!(Layout::new(&none).droppers.len() + layout.droppers.iter().filter(|d| d.stitch_support.is_some()).count(), layout.droppers.len());
    let central = layout.span_count().div_ceil(2);
    let xs = contactline::catenary::statics::elasticity::span_points(&layout, central, 4.0);
    let (a, b) = (elasticity_of(&soft, &xs, 1.0), elasticity_of(&none, &xs, 1.0));
    for (x, (ua, ub)) in xs.iter().zip(a.iter().zip(&b)) {
        assert!((ua - ub).abs() <= 1e-4 * ub.abs(), "x = {x}: {ua} vs {ub}");
    }
}

#[test]
fn the_finite_element_model_reads_per_span_data_and_meshes_a_stitch_wire() {
    use contactline::catenary::FeModel;
    // per-span supports and dropper stiffnesses reach the FE statics (the uniform accessors
    // would refuse these supports); the same line in both forms gives the same FE statics
    let mut spec = CatenarySpec::benchmark().to_span_list();
    let uniform = FeModel::new(&spec).unwrap();
    let base = FeModel::new(&CatenarySpec::benchmark()).unwrap();
    assert_eq!(uniform.statics.dropper_tension_n, base.statics.dropper_tension_n);
    if let Spans::List(l) = &mut spec.spans {
        l[5].support.as_mut().unwrap().steady_arm_stiffness_n_per_m = Some(2.0e4);
        l[2].droppers.as_mut().unwrap()[4].axial_stiffness_ea_n = Some(5.0e4);
    }
    let m = FeModel::new(&spec).unwrap();
    assert_ne!(m.statics.dropper_stiffness_n_per_m, base.statics.dropper_stiffness_n_per_m);
    let mut stitched = CatenarySpec::benchmark();
    stitched.stitch_wire = Some(StitchWire { length_m: 18.0, tension_n: 3500.0, mass_per_length_kg_per_m: 0.31, clamp_mass_kg: 0.2 });
    let m = FeModel::new(&stitched).unwrap(); // a third wire on its own nodes around each support
    assert!(m.mesh.dofs > base.mesh.dofs && m.mesh.stitch_nodes.len() == 9);
    // stitch wires at neighbouring supports that would share nodes are refused, naming the key
    // (tensioned so that the 60 m wire still holds its droppers up: at 3500 N it would sag 2 m
    // below the contact wire, which `validate` refuses)
    stitched.stitch_wire.as_mut().unwrap().length_m = 60.0;
    stitched.stitch_wire.as_mut().unwrap().tension_n = 40_000.0;
    stitched.validate().unwrap();
    let e = FeModel::new(&stitched).err().unwrap();
    assert_eq!(e.field, "stitch_wire", "{e}");
    assert!(e.message.contains("overlap"), "{e}");
}
