//! The coupled run: force balance of the mean, the quasi-static limit, step convergence,
//! determinism.
use contactline::catenary::statics::network::Network;
use contactline::catenary::{CatenaryModel, CatenarySpec, ModalModel};
use contactline::sim::scenario::StartState;
use contactline::sim::{en50367_mean_force_n, run, RunOptions, RunResult, Scenario};
use std::sync::{Arc, OnceLock};

fn modal() -> Arc<ModalModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

fn model() -> Arc<dyn CatenaryModel> {
    modal()
}

fn go(s: &Scenario) -> RunResult {
    run(s, RunOptions { model: Some(model()), ..Default::default() }).unwrap()
}

#[test]
fn without_contact_loss_the_mean_force_is_the_applied_uplift() {
    for p in ["multibody", "en50318-2002"] {
        let s = Scenario { speed_kmh: 200.0, pantograph: p.into(), ..Scenario::default() };
        let r = go(&s);
        assert_eq!(r.stats.loss_pct, 0.0, "{p}: expected no contact loss at 200 km/h");
        let f = en50367_mean_force_n(200.0);
        assert!((r.stats.mean_n - f).abs() / f < 0.01, "{p}: mean {} N vs applied {f} N", r.stats.mean_n);
    }
}

#[test]
fn at_walking_pace_the_wire_follows_the_static_elasticity() {
    // 10 km/h: the contact force stays at the uplift and the wire under the head sits at its
    // static height plus the static uplift under that force (tension-only droppers).
    let s = Scenario { speed_kmh: 10.0, pantograph: "en50318-2002".into(), uplift_n: Some(100.0), start_m: 400.0, stats_spans: [8, 10], ..Scenario::default() };
    let r = go(&s);
    let m = modal();
    let net = Network::new(&m.layout, &m.statics);
    let mut worst: f64 = 0.0;
    for (i, &x) in r.series.position_m.iter().enumerate().skip(20_000).step_by(2000) {
        let f = r.series.total_force_n[i];
        assert!((f - 100.0).abs() < 3.0, "x = {x}: force {f} N");
        let expected = m.static_height_m(x) + net.uplift_m(&m.layout, x, f);
        let got = r.series.wire_height_m[i];
        worst = worst.max((got - expected).abs());
    }
    assert!(worst < 1.0e-3, "wire height differs from the static elasticity by {worst} m");
}

#[test]
fn halving_the_time_step_changes_sigma_by_less_than_one_percent() {
    for p in ["en50318-2002", "dsa380"] {
        let a = go(&Scenario { pantograph: p.into(), ..Scenario::default() });
        let b = go(&Scenario { pantograph: p.into(), dt_s: 0.5e-3, ..Scenario::default() });
        let d = (a.stats.std_n - b.stats.std_n).abs() / b.stats.std_n;
        assert!(d < 0.01, "{p}: σ {} N at 1 ms, {} N at 0.5 ms ({:.2} %)", a.stats.std_n, b.stats.std_n, d * 100.0);
    }
}

#[test]
fn halving_the_time_step_changes_the_multibody_sigma_by_less_than_one_percent() {
    // Without the pantograph corrector of `Coupled::step` this moved σ by 1.06 %.
    let a = go(&Scenario::default());
    let b = go(&Scenario { dt_s: 0.5e-3, ..Scenario::default() });
    assert!((a.stats.std_n - b.stats.std_n).abs() / b.stats.std_n < 0.01, "σ {} N at 1 ms, {} N at 0.5 ms", a.stats.std_n, b.stats.std_n);
}

#[test]
fn doubling_the_sine_terms_changes_sigma_by_less_than_one_percent() {
    let mut fine = CatenarySpec::benchmark();
    fine.discretization.sine_terms_per_wire *= 2;
    let fine: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&fine).unwrap());
    let s = Scenario { pantograph: "en50318-2002".into(), ..Scenario::default() };
    let a = go(&s);
    let b = run(&s, RunOptions { model: Some(fine), ..Default::default() }).unwrap();
    assert!((a.stats.std_n - b.stats.std_n).abs() / b.stats.std_n < 0.01, "σ {} N vs {} N with twice the terms", a.stats.std_n, b.stats.std_n);
}

#[test]
fn raising_the_modal_cutoff_changes_sigma_by_less_than_one_percent() {
    // σ falls from 82.6 N at 40 Hz to 74.4 N at 50 Hz and settles at 73.3 N (60 Hz), 73.2 N
    // (80 Hz): the default 60 Hz is converged, a lower cut-off would not be.
    let mut fine = CatenarySpec::benchmark();
    fine.discretization.modal_cutoff_hz *= 1.25;
    let fine: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&fine).unwrap());
    let s = Scenario { pantograph: "en50318-2002".into(), ..Scenario::default() };
    let a = go(&s);
    let b = run(&s, RunOptions { model: Some(fine), ..Default::default() }).unwrap();
    assert!((a.stats.std_n - b.stats.std_n).abs() / b.stats.std_n < 0.01, "σ {} N at the default cut-off vs {} N at 1.25 times it", a.stats.std_n, b.stats.std_n);
}

#[test]
fn the_same_scenario_gives_the_same_bits() {
    let s = Scenario::default();
    let (a, b) = (go(&s), go(&s));
    assert_eq!(a.stats.std_n.to_bits(), b.stats.std_n.to_bits());
    assert_eq!(a.series.total_force_n.iter().map(|f| f.to_bits()).collect::<Vec<_>>(), b.series.total_force_n.iter().map(|f| f.to_bits()).collect::<Vec<_>>());
}

#[test]
fn bad_scenarios_are_refused_with_the_reason() {
    let wave = model().contact_wave_speed_m_per_s() * 3.6;
    let e = run(&Scenario { speed_kmh: wave + 1.0, ..Scenario::default() }, RunOptions { model: Some(model()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("wave speed"), "{e}");
    let e = run(&Scenario { dt_s: 0.05, ..Scenario::default() }, RunOptions { model: Some(model()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("dt_s"), "{e}");
    let e = run(&Scenario { speed_kmh: f64::NAN, ..Scenario::default() }, RunOptions { model: Some(model()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("speed_kmh"), "{e}");
    let e = run(&Scenario { stats_spans: [8, 3], ..Scenario::default() }, RunOptions { model: Some(model()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("stats_spans"), "{e}");
    let e = run(&Scenario { pantograph: "no-such-pantograph".into(), ..Scenario::default() }, RunOptions { model: Some(model()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("no-such-pantograph"), "{e}");
}

/// σ of the filtered contact force over the positions [a, b] as a time integral (trapezoidal
/// rule, the window's edges interpolated), N. The sample statistic over a half-open window is a
/// rectangle rule, first order in dt at the window's edges whatever the integrator's order; the
/// integral form shows the time integration's own order.
fn sigma_integral(r: &RunResult, a: f64, b: f64) -> f64 {
    let (x, f) = (&r.series.position_m, &r.series.filtered_force_n);
    let at = |p: f64| -> f64 {
        let i = x.partition_point(|&v| v < p).clamp(1, x.len() - 1);
        let t = (p - x[i - 1]) / (x[i] - x[i - 1]);
        f[i - 1] + t * (f[i] - f[i - 1])
    };
    let mut pts: Vec<(f64, f64)> = vec![(a, at(a))];
    pts.extend(x.iter().zip(f).filter(|(&xi, _)| xi > a && xi < b).map(|(&xi, &fi)| (xi, fi)));
    pts.push((b, at(b)));
    let (mut s1, mut s2) = (0.0, 0.0);
    for w in pts.windows(2) {
        let h = w[1].0 - w[0].0;
        s1 += 0.5 * h * (w[0].1 + w[1].1);
        s2 += 0.5 * h * (w[0].1 * w[0].1 + w[1].1 * w[1].1);
    }
    let (m1, m2) = (s1 / (b - a), s2 / (b - a));
    (m2 - m1 * m1).sqrt()
}

#[test]
fn sigma_converges_at_second_order_in_the_time_step() {
    // Loads linear over the step (contacts and slack droppers), the pantograph corrector, the
    // exact modal propagator: second order. The two-mass head on the benchmark at 300 km/h loses
    // no contact but slackens droppers at every passage.
    let s = |dt_s: f64| Scenario { pantograph: "en50318-2002".into(), uplift_n: Some(157.3), dt_s, ..Scenario::default() };
    let (a, b) = (165.0, 385.0);
    let sig: Vec<f64> = [1e-3, 0.5e-3, 0.25e-3].iter().map(|&dt| sigma_integral(&go(&s(dt)), a, b)).collect();
    let (d1, d2) = ((sig[0] - sig[1]).abs(), (sig[1] - sig[2]).abs());
    eprintln!("σ (time integral) at 1, 0.5, 0.25 ms: {:?} N; changes {d1:.2e}, {d2:.2e}, ratio {:.3}", sig, d2 / d1);
    assert!(d1 / sig[1] < 0.005, "dt → dt/2 changes σ by {:.3} %", d1 / sig[1] * 100.0);
    assert!(d2 / d1 > 0.12 && d2 / d1 < 0.4, "dt/2 → dt/4 changes σ by {d2:.2e} N, dt → dt/2 by {d1:.2e} N: not second order");
}

#[test]
fn the_equilibrium_start_has_no_start_up_impulse() {
    // Worst relative departure of the raw contact force from the uplift over the 10 samples
    // (10 ms) from sample i.
    let departure = |f: &[f64], i: usize, u: f64| f[i..i + 10].iter().map(|&x| (x - u).abs() / u).fold(0.0, f64::max);
    let offset = CatenarySpec::benchmark().extra_length_m;
    for p in ["multibody", "en50318-2002"] {
        for v in [250.0, 300.0] {
            let s = Scenario { pantograph: p.into(), speed_kmh: v, ..Scenario::default() };
            let u = s.mean_uplift_n();
            let r = go(&s);
            let f = &r.series.total_force_n;
            let start = departure(f, 0, u);
            // At rest, the strips meet the undeflected wire: the old start's impulse.
            let rest = departure(&go(&Scenario { start_state: StartState::AtRest, ..s }).series.total_force_n, 0, u);
            // The line's own: the same measure on every 10 ms of the statistics spans, where
            // the start has long passed.
            let [a, b] = r.stats_window_m;
            let x = &r.series.position_m;
            let mut steady: Vec<f64> = (0..f.len() - 10).filter(|&i| x[i] >= a + offset && x[i] < b + offset).map(|i| departure(f, i, u)).collect();
            steady.sort_by(f64::total_cmp);
            let median = steady[steady.len() / 2];
            let quiet = steady.iter().filter(|&&d| d < 0.1).count() as f64 / steady.len() as f64;
            eprintln!(
                "{p} at {v} km/h: first 10 ms depart by {:.1} % (equilibrium), {:.0} % (at rest); 10 ms of the steady spans: median {:.1} %, {:.1} % of them within 10 %",
                start * 100.0,
                rest * 100.0,
                median * 100.0,
                quiet * 100.0
            );
            assert!(rest > 2.0, "{p} at {v} km/h: the at-rest start departs by only {:.0} %", rest * 100.0);
            assert!(start < 0.05 * rest, "{p} at {v} km/h: equilibrium start {:.1} % against at rest {:.0} %", start * 100.0, rest * 100.0);
            // No impulse rings: the start is quieter than the line's own steady motion.
            assert!(start < median, "{p} at {v} km/h: the start departs by {:.1} %, the steady spans' median 10 ms by {:.1} %", start * 100.0, median * 100.0);
            if v <= 250.0 {
                // At 300 km/h (68 % of the contact wire's wave speed) the static shape is not the
                // moving-load shape: the force leaves the static value within 10 ms on its way to
                // the moving state, which itself stays within 10 % of the uplift in under 2 % of
                // its 10 ms windows (docs/validation.md, "The start state").
                assert!(start < 0.1, "{p} at {v} km/h: the raw force departs from the uplift by {:.1} % in the first 10 ms", start * 100.0);
            }
        }
    }
}

#[test]
fn from_the_equilibrium_start_sigma_does_not_depend_on_where_the_first_span_is_entered() {
    // A start impulse rings through the lightly damped line into the statistics spans (4–7); its
    // size, and so σ, depends on where in the first span the run starts. From the joint static
    // equilibrium there is no impulse, and σ barely moves with the start position.
    let spread = |state: StartState| {
        let sig: Vec<f64> = [5.0, 15.0, 27.5, 40.0].iter().map(|&x| go(&Scenario { start_m: x, start_state: state, ..Scenario::default() }).stats.std_n).collect();
        let (lo, hi) = sig.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
        eprintln!("{state:?}: σ {sig:?} N for starts at 5, 15, 27.5, 40 m");
        (hi - lo) / lo
    };
    let (eq, rest) = (spread(StartState::Equilibrium), spread(StartState::AtRest));
    assert!(rest > 0.1, "from rest σ moves by only {:.1} % with the start position: the measure cannot see a start impulse", rest * 100.0);
    assert!(eq < 0.02, "from equilibrium σ moves by {:.1} % with the start position (from rest {:.1} %)", eq * 100.0, rest * 100.0);
}
