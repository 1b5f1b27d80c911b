//! The finite-element catenary, the independent check of the modal one: its own statics against
//! the sine series', exact tension-only statics, the integrator, rollback, convergence in the
//! element size, and agreement with the modal model in coupled runs.
use contactline::catenary::fe::solver::Factor;
use contactline::catenary::statics::network::Network;
use contactline::catenary::{
    solve_static, CatenaryModel, CatenarySpec, CatenaryState, FeCatenary, FeModel, Formulation, Layout, ModalModel, PenaltyContact, PointForce, WireId,
};
use contactline::sim::{compare, run, RunOptions, ModelCache, RunResult, Scenario};
use std::sync::{Arc, OnceLock};

fn fe() -> Arc<FeModel> {
    static M: OnceLock<Arc<FeModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(FeModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

fn modal() -> Arc<ModalModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn fe_statics_match_the_sine_series_statics() {
    // Two discretizations of the same design rule: every dropper force and steady-arm force.
    let sine = solve_static(&Layout::new(&CatenarySpec::benchmark()));
    let m = fe();
    let mut worst: f64 = 0.0;
    for (d, (a, b)) in m.statics.dropper_tension_n.iter().zip(&sine.dropper_tension_n).enumerate() {
        assert!(rel(*a, *b) < 2.5e-3, "dropper {d}: FE {a:.3} N, sine series {b:.3} N");
        worst = worst.max(rel(*a, *b));
    }
    let sine_arms: Vec<f64> = sine.supports.iter().filter(|s| s.x_m > 1.0 && s.x_m < m.layout.length_m - 1.0).map(|s| s.steady_arm_n).collect();
    assert_eq!(sine_arms.len(), m.statics.steady_arm_n.len());
    for (a, b) in m.statics.steady_arm_n.iter().zip(&sine_arms) {
        assert!(rel(*a, *b) < 5e-3, "steady arm: FE {a:.3} N, sine series {b:.3} N");
    }
    for (a, b) in m.statics.dropper_length_m.iter().zip(&sine.dropper_length_m) {
        assert!((a - b).abs() < 0.5e-3, "dropper length: FE {a:.5} m, sine series {b:.5} m");
    }
    // The FE wire is at its pre-sag at the droppers and at support height at the steady arms.
    for d in &m.layout.droppers {
        assert!((m.static_height_m(d.x_m) + d.presag_m).abs() < 1e-9);
    }
    for s in m.layout.interior_supports() {
        assert!(m.static_height_m(s.x_m).abs() < 1e-9 && m.statics.height_m(&m.mesh, WireId::Messenger, s.x_m).abs() < 1e-9);
    }
    eprintln!("FE vs sine-series statics: worst dropper force difference {:.3} %", worst * 100.0);
}

#[test]
fn fe_statics_match_with_anchors_beyond_the_end_supports() {
    // Every support interior (springs at both end supports), the wires pinned 12 m beyond.
    let mut spec = CatenarySpec::benchmark();
    spec.extra_length_m = 12.0;
    spec.spans = contactline::catenary::line::spec::Spans::uniform(4, 55.0);
    let sine = solve_static(&Layout::new(&spec));
    let m = FeModel::new(&spec).unwrap();
    assert_eq!(m.support_x.len(), 5);
    for (d, (a, b)) in m.statics.dropper_tension_n.iter().zip(&sine.dropper_tension_n).enumerate() {
        assert!(rel(*a, *b) < 2.5e-3, "dropper {d}: FE {a:.3} N, sine series {b:.3} N");
    }
}

#[test]
fn a_bad_element_length_is_refused_naming_the_field() {
    for h in [0.0, -0.25, f64::NAN, 100.0, 1e-4] {
        let mut s = CatenarySpec::benchmark();
        s.discretization.fe_element_length_m = h;
        let e = FeModel::new(&s).err().expect("refused");
        assert_eq!(e.field, "discretization.fe_element_length_m", "{h}: {e}");
    }
    // Absent from a JSON description: the default.
    let mut v = serde_json::to_value(CatenarySpec::benchmark()).unwrap();
    v["discretization"].as_object_mut().unwrap().remove("fe_element_length_m");
    let s = CatenarySpec::from_json_str(&v.to_string()).unwrap();
    assert_eq!(s.discretization.fe_element_length_m, 0.5);
}

/// Static tension-only uplift by refactorizing: the stiffness without the slack droppers' springs,
/// their static tensions removed as loads, iterated until no dropper changes — independent of the
/// active set of the time stepping.
fn direct_static_uplift_m(m: &FeModel, x: f64, force: f64) -> (f64, usize) {
    let n = m.mesh.dofs;
    let nd = m.dropper_dofs.len();
    let mut slack = vec![false; nd];
    for _ in 0..100 {
        let mut t = m.stiffness.scaled_triplets(1.0);
        let mut f = vec![0.0; n];
        m.add_point_forces(&[PointForce { x_m: x, force_n: force }], &mut f);
        for d in 0..nd {
            if slack[d] {
                let (a, b) = m.dropper_dofs[d];
                let k = m.statics.dropper_stiffness_n_per_m[d];
                t.extend([(a, a, -k), (b, b, -k), (a, b, k), (b, a, k)]);
                let t0 = m.statics.dropper_tension_n[d];
                f[b] -= t0;
                f[a] += t0;
            }
        }
        let k = Factor::new(n, &t).unwrap();
        k.solve_in_place(&mut f);
        let mut changed = false;
        for d in 0..nd {
            let (a, b) = m.dropper_dofs[d];
            let tension = m.statics.dropper_tension_n[d] - m.statics.dropper_stiffness_n_per_m[d] * (f[b] - f[a]);
            if slack[d] != (tension < 0.0) {
                slack[d] = tension < 0.0;
                changed = true;
            }
        }
        if !changed {
            return (m.mesh.eval(&f, WireId::Contact, x), slack.iter().filter(|&&s| s).count());
        }
    }
    panic!("direct static solve did not settle");
}

#[test]
fn settled_under_a_force_the_fe_line_has_the_exact_tension_only_statics() {
    let m = fe();
    let modal = modal();
    let net = Network::new(&modal.layout, &modal.statics);
    let mut any_slack = false;
    // Mid-span, near a dropper, at a support (x = 275 m is support 6).
    for &x in &[302.5, 296.0, 306.1, 275.0] {
        for &f in &[100.0, 300.0] {
            let mut c = FeCatenary::new(m.clone());
            c.settle(&[PointForce { x_m: x, force_n: f }], 0.0);
            let settled = c.height_m(x) - m.static_height_m(x);
            let (direct, slack) = direct_static_uplift_m(&m, x, f);
            assert_eq!(c.slack_droppers(), slack, "x = {x}, {f} N: slack droppers");
            any_slack |= slack > 0;
            assert!(rel(settled, direct) < 1e-6, "x = {x}, {f} N: settled {settled} m, direct {direct} m");
            // The sine series' exact network statics (the other discretization).
            let sine = net.uplift_m(&modal.layout, x, f);
            eprintln!("x = {x} m, {f} N: FE settled {:.3} mm, FE direct {:.3} mm, sine-series network {:.3} mm, {slack} slack", settled * 1e3, direct * 1e3, sine * 1e3);
            assert!(rel(settled, sine) < 2e-3, "x = {x}, {f} N: FE {:.2} mm, sine-series network {:.2} mm", settled * 1e3, sine * 1e3);
            for d in 0..m.dropper_dofs.len() {
                assert!(c.dropper_tension_n(d) >= 0.0);
            }
        }
    }
    assert!(any_slack, "300 N should slacken droppers");
    // The force counts as the last step's contact force; the wire sits still.
    let mut c = FeCatenary::new(m.clone());
    c.settle(&[PointForce { x_m: 296.0, force_n: 300.0 }], 0.0);
    assert_eq!(c.contact_forces_n(), &[300.0]);
}

#[test]
fn without_damping_the_fe_wire_conserves_energy() {
    // One 200 m span, no droppers, no damping: Newmark's average acceleration conserves the
    // energy of the linear system exactly (to round-off).
    let mut s = CatenarySpec::benchmark();
    s.spans = contactline::catenary::line::spec::Spans::uniform(1, 200.0);
    s.droppers.positions_m.clear();
    s.droppers.presag_m.clear();
    s.damping.rayleigh_alpha_per_s = 0.0;
    s.damping.rayleigh_beta_s = 0.0;
    s.discretization.sine_terms_per_wire = 400;
    s.discretization.fe_element_length_m = 0.5;
    let m = Arc::new(FeModel::new(&s).unwrap());
    let mut c = FeCatenary::new(m.clone());
    for _ in 0..50 {
        c.step(1e-3, &[PointForce { x_m: 70.0, force_n: 500.0 }]);
    }
    // The trapezoidal rule spreads the load's release over one step; from then on, no load.
    c.step(1e-3, &[]);
    let e0 = c.energy_j();
    for _ in 0..5000 {
        c.step(1e-3, &[]);
    }
    let e1 = c.energy_j();
    assert!(e0 > 0.0 && rel(e1, e0) < 1e-9, "energy {e0} J -> {e1} J");
}

#[test]
fn restoring_a_state_reproduces_the_next_fe_steps_bit_for_bit() {
    let m = fe();
    let mut c = FeCatenary::new(m.clone());
    let (dt, v) = (1e-3, 300.0 / 3.6);
    let contact = |i: usize| {
        let x = 250.0 + v * dt * i as f64;
        [PenaltyContact { x_m: x, z_m: m.static_height_m(x) + 0.08, stiffness_n_per_m: 50_000.0 }]
    };
    for i in 0..150 {
        c.step_with_contacts(dt, &[], &contact(i));
    }
    let saved = c.state();
    let go = |c: &mut dyn CatenaryState| -> Vec<[u64; 3]> {
        (150..250)
            .map(|i| {
                let f = c.step_with_contacts(dt, &[], &contact(i))[0];
                [f.to_bits(), c.height_m(260.0).to_bits(), c.slack_droppers() as u64]
            })
            .collect()
    };
    let first = go(&mut c);
    assert!(first.iter().any(|r| r[2] > 0), "the strip should slacken droppers");
    // The same line restored, a clone, and a line of a second model (its influence columns not
    // yet solved, so solved in another order) restored.
    c.restore(&saved).unwrap();
    assert_eq!(first, go(&mut c));
    c.restore(&saved).unwrap();
    let mut cl = c.clone_box();
    assert_eq!(first, go(cl.as_mut()));
    let mut fresh = FeCatenary::new(Arc::new(FeModel::new(&CatenarySpec::benchmark()).unwrap()));
    fresh.restore(&saved).unwrap();
    assert_eq!(first, go(&mut fresh));
    assert!(c.restore(&saved[..10]).is_err());
}

fn fe_with_element(h: f64) -> Arc<dyn CatenaryModel> {
    let mut s = CatenarySpec::benchmark();
    s.discretization.fe_element_length_m = h;
    Arc::new(FeModel::new(&s).unwrap())
}

/// Runs end 15 m past the statistics spans (the zero-phase filter's tail stays outside them).
const END_M: f64 = 400.0;

fn two_mass(speed_kmh: f64) -> Scenario {
    Scenario { speed_kmh, pantograph: "en50318-2002".into(), uplift_n: Some(157.3), end_m: Some(END_M), ..Scenario::default() }
}

fn both(s: &Scenario) -> (RunResult, RunResult) {
    let a = run(&Scenario { catenary_model: Formulation::Modal, ..s.clone() }, RunOptions { model: Some(modal()), ..Default::default() }).unwrap();
    let b = run(&Scenario { catenary_model: Formulation::Fe, ..s.clone() }, RunOptions { model: Some(fe()), ..Default::default() }).unwrap();
    (a, b)
}

#[test]
fn fe_sigma_is_converged_in_the_element_size() {
    // the default element length is the coarsest whose σ is within 0.5 % of the 0.125 m one's
    let s = Scenario { catenary_model: Formulation::Fe, ..two_mass(300.0) };
    let h = contactline::catenary::line::spec::DEFAULT_FE_ELEMENT_LENGTH_M;
    let a = run(&s, RunOptions { model: Some(fe_with_element(h)), ..Default::default() }).unwrap();
    let b = run(&s, RunOptions { model: Some(fe_with_element(0.125)), ..Default::default() }).unwrap();
    let d = rel(a.stats.std_n, b.stats.std_n);
    eprintln!("FE σ: {:.3} N at {h} m, {:.3} N at 0.125 m ({:.2} %)", a.stats.std_n, b.stats.std_n, d * 100.0);
    assert!(d < 0.005, "σ {} N at {h} m, {} N at 0.125 m ({:.2} %)", a.stats.std_n, b.stats.std_n, d * 100.0);
}

fn assert_agree(name: &str, a: &RunResult, b: &RunResult) {
    let (ds, dm, du) = (rel(b.stats.std_n, a.stats.std_n), rel(b.stats.mean_n, a.stats.mean_n), rel(b.uplift_max_mm, a.uplift_max_mm));
    eprintln!(
        "{name}: σ modal {:.2} N, FE {:.2} N ({:+.2} %); mean {:.2} / {:.2} N ({:.2} %); uplift {:.1} / {:.1} mm ({:.2} %)",
        a.stats.std_n,
        b.stats.std_n,
        100.0 * (b.stats.std_n - a.stats.std_n) / a.stats.std_n,
        a.stats.mean_n,
        b.stats.mean_n,
        dm * 100.0,
        a.uplift_max_mm,
        b.uplift_max_mm,
        du * 100.0
    );
    assert!(ds < 0.03, "{name}: σ modal {} N, FE {} N", a.stats.std_n, b.stats.std_n);
    assert!(dm < 0.005, "{name}: mean modal {} N, FE {} N", a.stats.mean_n, b.stats.mean_n);
    assert!(du < 0.05, "{name}: max support uplift modal {} mm, FE {} mm", a.uplift_max_mm, b.uplift_max_mm);
}

#[test]
fn modal_and_fe_agree_on_the_default_scenario() {
    let s = Scenario { end_m: Some(END_M), ..Scenario::default() };
    let (a, b) = both(&s);
    assert_agree("default (multibody, 300 km/h)", &a, &b);
}

#[test]
fn modal_and_fe_agree_on_the_two_mass_pantograph_at_250_and_300_kmh() {
    for v in [250.0, 300.0] {
        let (a, b) = both(&two_mass(v));
        assert_agree(&format!("en50318-2002 at {v} km/h, 157.3 N"), &a, &b);
    }
}

#[test]
fn with_linear_droppers_modal_and_fe_agree_within_two_percent() {
    let s = Scenario { linear_droppers: true, ..two_mass(300.0) };
    let (a, b) = both(&s);
    let d = rel(b.stats.std_n, a.stats.std_n);
    eprintln!("linear droppers: σ modal {:.2} N, FE {:.2} N ({:.2} %)", a.stats.std_n, b.stats.std_n, d * 100.0);
    assert!(d < 0.02, "linear droppers: σ modal {} N, FE {} N", a.stats.std_n, b.stats.std_n);
}

#[test]
fn compare_runs_both_formulations_side_by_side() {
    // A short, slow run: the comparison's rows are the two runs' statistics.
    let s = Scenario { speed_kmh: 150.0, pantograph: "en50318-2002".into(), end_m: Some(END_M), ..Scenario::default() };
    // the default (fe-modal), and the sine series when asked for
    for (asked, checked) in [(Formulation::default(), Formulation::FeModal), (Formulation::Fe, Formulation::FeModal), (Formulation::Modal, Formulation::Modal)] {
        let c = compare(&Scenario { catenary_model: asked, ..s.clone() }, &ModelCache::disabled()).unwrap();
        assert_eq!(c.modal.catenary_model, checked);
        assert_eq!(c.fe.catenary_model, Formulation::Fe);
        let std = c.rows.iter().find(|r| r.key == "std_n").unwrap();
        assert_eq!((std.modal, std.fe), (c.modal.stats.std_n, c.fe.stats.std_n));
        assert!(c.sigma_relative().abs() < 0.03, "{checked:?}: σ {} N, FE {} N", std.modal, std.fe);
    }
}
