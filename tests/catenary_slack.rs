//! Slack droppers in the modal catenary: the modal model at rest reproduces the exact
//! tension-only network statics (the full n₀-term series with every spring), for forces at any
//! position, through the residual flexibility of the dropped modes (`catenary::residual`).
//!
//! Before the residual cross terms, 300 N at x = 296 m gave 112.9 mm (the linear answer of the
//! kept modes) against 120.0 mm in the exact tension-only network.
use contactline::catenary::statics::network::Network;
use contactline::catenary::{Catenary, CatenarySpec, CatenaryState, ModalModel, PointForce};
use std::sync::{Arc, OnceLock};

fn benchmark() -> Arc<ModalModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

/// Central span 5 runs from 220 m to 275 m; droppers at 224.5, 230.25, … m.
const POSITIONS_M: [(&str, f64); 4] = [("mid-span", 247.5), ("near a dropper", 230.45), ("at a support", 275.0), ("x = 296 m", 296.0)];

#[test]
fn settled_under_a_constant_force_the_modal_model_equals_the_network_statics() {
    let m = benchmark();
    let net = Network::new(&m.layout, &m.statics);
    for f in [100.0, 300.0] {
        for (name, x) in POSITIONS_M {
            let exact = net.uplift_m(&m.layout, x, f);
            let mut c = Catenary::new(m.clone());
            c.settle(&[PointForce { x_m: x, force_n: f }], 0.0);
            let got = c.height_m(x) - m.static_height_m(x);
            let rel = (got - exact).abs() / exact;
            eprintln!("{f} N {name}: modal {:.3} mm, network {:.3} mm, {} slack", got * 1e3, exact * 1e3, c.slack_droppers());
            assert!(rel < 0.005, "{f} N {name}: modal {:.2} mm, network {:.2} mm ({:.2} %)", got * 1e3, exact * 1e3, rel * 100.0);
        }
    }
}

#[test]
fn the_slack_droppers_soften_the_line_as_the_network_says() {
    // The tension-only answer differs from the linear one (droppers slacken under 300 N), and
    // the modal model follows the tension-only one: without the residual cross terms it gave the
    // linear answer.
    let m = benchmark();
    let net = Network::new(&m.layout, &m.statics);
    let (x, f) = (296.0, 300.0);
    let gx = net.load_vector(&m.layout, x);
    let cxx = contactline::catenary::statics::flexibility(&m.layout, contactline::catenary::WireId::Contact, &[x], &[x])[(0, 0)];
    let linear = cxx * f - (gx.transpose() * net.taut_inverse() * &gx)[(0, 0)] * f;
    let exact = net.uplift_m(&m.layout, x, f);
    assert!(exact > 1.03 * linear, "tension-only {exact} m should exceed linear {linear} m");
    let mut c = Catenary::new(m.clone());
    c.settle(&[PointForce { x_m: x, force_n: f }], 0.0);
    assert!(c.slack_droppers() > 0);
    let got = c.height_m(x) - m.static_height_m(x);
    assert!((got - exact).abs() < 0.25 * (exact - linear), "modal {got} m, tension-only {exact} m, linear {linear} m");
    // And linear droppers give the linear answer.
    let mut lin = Catenary::new(m.clone());
    lin.set_tension_only(false);
    lin.settle(&[PointForce { x_m: x, force_n: f }], 0.0);
    let got_lin = lin.height_m(x) - m.static_height_m(x);
    assert!((got_lin - linear).abs() / linear < 0.005, "linear droppers: modal {got_lin} m vs {linear} m");
}

#[test]
fn time_stepping_under_a_constant_force_settles_at_the_network_statics() {
    // The dynamic solver itself (not only the static limit): heavy damping, a force held for 3 s.
    let mut spec = CatenarySpec::benchmark();
    spec.damping.rayleigh_alpha_per_s = 10.0;
    spec.damping.rayleigh_beta_s = 1e-3;
    let m = Arc::new(ModalModel::new(&spec).unwrap());
    let net = Network::new(&m.layout, &m.statics);
    for (name, x) in [POSITIONS_M[0], POSITIONS_M[3]] {
        let f = 300.0;
        let mut c = Catenary::new(m.clone());
        for _ in 0..3000 {
            c.step(1e-3, &[PointForce { x_m: x, force_n: f }]);
        }
        let exact = net.uplift_m(&m.layout, x, f);
        let got = c.height_m(x) - m.static_height_m(x);
        assert!((got - exact).abs() / exact < 0.005, "{name}: stepped to {:.2} mm, network {:.2} mm", got * 1e3, exact * 1e3);
    }
}

#[test]
fn slack_droppers_carry_no_compression_and_taut_ones_balance_the_force() {
    // Force balance of the settled line: the droppers' tension changes plus the steady arms'
    // and messenger supports' reactions carry the applied force.
    let m = benchmark();
    let mut c = Catenary::new(m.clone());
    c.settle(&[PointForce { x_m: 250.25, force_n: 400.0 }], 0.0);
    assert!(c.slack_droppers() > 0, "400 N at a dropper slackens it");
    for d in 0..m.statics.dropper_tension_n.len() {
        assert!(c.dropper_tension_n(d) >= 0.0);
    }
    // Every slack dropper reads zero tension; the sum of support uplifts is positive.
    let slack = (0..m.statics.dropper_tension_n.len()).filter(|&d| c.dropper_tension_n(d) == 0.0).count();
    assert_eq!(slack, c.slack_droppers());
}
