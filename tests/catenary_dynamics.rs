//! The catenary in time: a bare wire against string theory, energy, waves, rollback, and the
//! dynamic model at rest against the static elasticity.
use contactline::catenary::statics::network::Network;
use contactline::catenary::{Catenary, CatenarySpec, CatenaryState, ModalModel, PenaltyContact, PointForce};
use std::sync::{Arc, OnceLock};

/// One 200 m span, no droppers, no bending stiffness, no damping: two uncoupled taut strings.
fn bare_wire(cutoff_hz: f64) -> CatenarySpec {
    let mut s = CatenarySpec::benchmark();
    s.spans = contactline::catenary::line::spec::Spans::uniform(1, 200.0);
    s.droppers.positions_m.clear();
    s.droppers.presag_m.clear();
    s.messenger.bending_stiffness_n_m2 = 0.0;
    s.contact_wire.bending_stiffness_n_m2 = 0.0;
    s.damping.rayleigh_alpha_per_s = 0.0;
    s.damping.rayleigh_beta_s = 0.0;
    s.discretization.sine_terms_per_wire = 400;
    s.discretization.modal_cutoff_hz = cutoff_hz;
    s
}

fn benchmark() -> Arc<ModalModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

#[test]
fn taut_wire_frequencies_follow_string_theory() {
    let spec = bare_wire(30.0);
    let m = ModalModel::new(&spec).unwrap();
    let (t, rho, l) = (spec.contact_wire.tension_n, spec.contact_wire.mass_per_length_kg_per_m, 200.0);
    let c = (t / rho).sqrt();
    let mut checked = 0;
    for n in 1.. {
        let f = n as f64 / (2.0 * l) * c;
        if f > 29.0 {
            break;
        }
        let w = 2.0 * std::f64::consts::PI * f;
        let nearest = m.omega.iter().map(|&o| (o - w).abs() / w).fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-6, "mode {n}: {f} Hz missing (nearest rel. error {nearest:e})");
        checked += 1;
    }
    assert!(checked > 40);
}

/// Mode amplitudes of a contact-wire displacement u(x) with zero messenger displacement:
/// η = Φᵀ M q = ∫ ρ φ(x) u(x) dx (modes are M-orthonormal).
fn project(m: &ModalModel, u: impl Fn(f64) -> f64) -> Vec<f64> {
    let rho = m.layout.spec.contact_wire.mass_per_length_kg_per_m;
    let (n, l) = (8000, m.layout.length_m);
    let dx = l / n as f64;
    let mut eta = vec![0.0; m.modes()];
    let mut phi = vec![0.0; m.modes()];
    for i in 1..n {
        let x = i as f64 * dx;
        m.contact_modes_into(x, &mut phi);
        let w = rho * u(x) * dx;
        for (e, p) in eta.iter_mut().zip(&phi) {
            *e += w * p;
        }
    }
    eta
}

#[test]
fn undamped_wire_conserves_energy_for_ten_seconds() {
    let m = Arc::new(ModalModel::new(&bare_wire(30.0)).unwrap());
    let eta = project(&m, |x| 0.05 * (-(x - 70.0f64).powi(2) / 50.0).exp());
    let mut c = Catenary::new(m.clone());
    c.set_modal_state(&eta, &vec![0.0; eta.len()]);
    let e0 = c.energy_j();
    for _ in 0..10_000 {
        c.step(1e-3, &[]);
    }
    let e1 = c.energy_j();
    assert!(e0 > 0.0 && ((e1 - e0) / e0).abs() < 1e-9, "energy {e0} J -> {e1} J");
}

#[test]
fn a_pulse_travels_at_the_wave_speed() {
    let m = Arc::new(ModalModel::new(&bare_wire(120.0)).unwrap());
    let c_wave = m.contact_wave_speed_m_per_s();
    let x0 = 100.0;
    let eta = project(&m, |x| 0.01 * (-(x - x0).powi(2) / (2.0 * 2.0f64.powi(2))).exp());
    let mut c = Catenary::new(m.clone());
    c.set_modal_state(&eta, &vec![0.0; eta.len()]);
    let (dt, steps) = (1e-3, 300);
    for _ in 0..steps {
        c.step(dt, &[]);
    }
    let t = dt * steps as f64;
    // d'Alembert: two half-height pulses at x0 ± c t.
    let dyn_height = |x: f64| c.height_m(x) - m.static_height_m(x);
    let peak = (0..3200).map(|i| x0 + 0.025 * i as f64).max_by(|a, b| dyn_height(*a).total_cmp(&dyn_height(*b))).unwrap();
    let speed = (peak - x0) / t;
    assert!((speed - c_wave).abs() / c_wave < 0.005, "pulse speed {speed} m/s vs √(T/ρ) = {c_wave} m/s");
    let h = dyn_height(peak);
    assert!((h - 0.005).abs() < 0.0005, "pulse height {h} m, expected half of 0.01 m");
}

#[test]
fn restoring_a_state_reproduces_the_next_steps_bit_for_bit() {
    let m = benchmark();
    let mut c = Catenary::new(m.clone());
    let contact = |i: usize| PenaltyContact { x_m: 100.0 + 83.3 * 1e-3 * i as f64, z_m: 0.02, stiffness_n_per_m: 50_000.0 };
    for i in 0..200 {
        c.step_with_contacts(1e-3, &[], &[contact(i)]);
    }
    let saved = c.state();
    let run = |c: &mut Catenary| -> Vec<u64> {
        (200..260).flat_map(|i| {
            let f = c.step_with_contacts(1e-3, &[], &[contact(i)])[0];
            [f.to_bits(), c.height_m(120.0).to_bits()]
        }).collect()
    };
    let first = run(&mut c);
    c.restore(&saved).unwrap();
    assert_eq!(first, run(&mut c));
    assert!(c.restore(&saved[..10]).is_err());
}

#[test]
fn at_rest_the_dynamic_model_matches_the_static_elasticity() {
    // Heavy damping so that the line settles; a strip held at a fixed height presses on it.
    let mut spec = CatenarySpec::benchmark();
    spec.damping.rayleigh_alpha_per_s = 10.0;
    spec.damping.rayleigh_beta_s = 1e-3;
    let m = Arc::new(ModalModel::new(&spec).unwrap());
    let net = Network::new(&m.layout, &m.statics);
    for &x in &[247.5, 250.25, 275.0] {
        let (f, kc) = (120.0, 50_000.0);
        let up = net.uplift_m(&m.layout, x, f);
        let z = m.static_height_m(x) + up + f / kc;
        let mut c = Catenary::new(m.clone());
        for _ in 0..5000 {
            c.step_with_contacts(5e-3, &[], &[PenaltyContact { x_m: x, z_m: z, stiffness_n_per_m: kc }]);
        }
        let got = c.contact_forces_n()[0];
        let uplift = c.contact_heights_m()[0] - m.static_height_m(x);
        assert!((got - f).abs() / f < 0.01, "x = {x}: force {got} N vs {f} N");
        assert!((uplift - up).abs() / up < 0.01, "x = {x}: uplift {uplift} m vs static {up} m");
    }
}

#[test]
fn droppers_slacken_under_a_large_uplift_and_carry_no_compression() {
    let m = benchmark();
    let mut c = Catenary::new(m.clone());
    let mut most = 0;
    for _ in 0..300 {
        c.step(1e-3, &[PointForce { x_m: 250.25, force_n: 400.0 }]);
        most = most.max(c.slack_droppers());
        for d in 0..m.statics.dropper_tension_n.len() {
            assert!(c.dropper_tension_n(d) >= 0.0);
        }
    }
    assert!(most > 0, "400 N suddenly applied between two droppers should slacken them");
}

#[test]
fn cached_step_coefficients_give_the_same_bits_as_fresh_ones() {
    // A whole-nanosecond master clock (libcosim) passes steps that differ by an ulp; the catenary
    // keeps the coefficients of several distinct steps. Stepping with the cache must give the
    // same bits as a fresh catenary (empty cache) restored from the same state each step.
    let m = Arc::new(ModalModel::new(&bare_wire(30.0)).unwrap());
    let eta = project(&m, |x| 0.05 * (-(x - 70.0f64).powi(2) / 50.0).exp());
    let mut cached = Catenary::new(m.clone());
    cached.set_modal_state(&eta, &vec![0.0; eta.len()]);
    let contact = [PenaltyContact { x_m: 90.0, z_m: 0.01, stiffness_n_per_m: 5e4 }];
    for i in 0..200usize {
        let dt = ((i + 1) as f64 * 1e6) / 1e9 - (i as f64 * 1e6) / 1e9;
        let mut fresh = Catenary::new(m.clone());
        fresh.restore(&cached.state()).unwrap();
        let f_fresh = fresh.step_with_contacts(dt, &[], &contact).to_vec();
        let f_cached = cached.step_with_contacts(dt, &[], &contact).to_vec();
        assert_eq!(f_fresh, f_cached, "step {i}");
        assert_eq!(fresh.state(), cached.state(), "step {i}");
    }
}
