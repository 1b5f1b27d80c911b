//! The ContactLine FMU adapter (in process, through the `Fmi2Model` trait as the FMI layer
//! calls it): with the roof inputs unconnected it is `contactline run`, to the last bit; under a
//! TrainBody adapter stepped first it is `contactline run --train-body`; its state restores bit
//! for bit; it refuses a step that is too long and a pantograph that leaves the line.
use contactline::fmi2::{Fmi2Model, InstantiateContext, Table, Value, Values};
use contactline::fmu::contact_line::{vr, ContactLine, MAX_COMMUNICATION_STEP_S};
use contactline::fmu::train_body::{vr as tb, TrainBody};
use contactline::sim::run::MAX_DT_S;
use contactline::sim::Scenario;
use contactline::stats::{lowpass_20hz, window_by_position, ContactStats};

fn instance<M: Fmi2Model>() -> (M, Values, Table) {
    let table = Table::new(M::variables()).unwrap();
    let values = table.start_values();
    let m = M::instantiate(&InstantiateContext { instance_name: "test", resource_dir: None }).unwrap();
    (m, values, table)
}

/// A ContactLine with `params` set (checked as the layer checks them), initialized.
fn contact_line(params: &[(u32, Value)]) -> (ContactLine, Values) {
    let (mut m, mut v, table) = instance::<ContactLine>();
    let mut all = vec![(vr::USE_MODEL_CACHE, Value::Boolean(false))];
    all.extend(params.iter().cloned());
    for (r, val) in all {
        let var = table.get(r).unwrap();
        table.check_value(var, &val).unwrap();
        m.check(var, &val).unwrap();
        match val {
            Value::Real(x) => v.set_real(r, x),
            Value::Integer(x) => v.set_integer(r, x),
            Value::Boolean(x) => v.set_boolean(r, x),
            Value::String(s) => v.set_string(r, &s),
        }
    }
    m.initialize(&mut v).unwrap();
    (m, v)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn with_a_rigid_roof_it_is_contactline_run() {
    let s = Scenario::default();
    let r = contactline::sim::run(&s, Default::default()).unwrap();
    let (mut m, mut v) = contact_line(&[]);
    let steps = r.series.time_s.len();
    let (mut total, mut x) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    for i in 0..steps {
        m.do_step(&mut v, i as f64 * s.dt_s, s.dt_s).unwrap();
        total.push(v.real(vr::contact_force_n(1)));
        x.push(v.real(vr::position_m(1)));
        assert_eq!(v.real(vr::strip_contact_force_n(1, 1)) + v.real(vr::strip_contact_force_n(1, 2)), total[i]);
    }
    let worst = total.iter().zip(&r.series.total_force_n).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-12 * 157.3, "largest difference of the contact force {worst:e} N");
    assert_eq!(x, r.series.position_m);
    // the statistics of `contactline run`: 20 Hz low-pass, the same window
    let model = contactline::sim::run::build_model(&s.catenary_spec().unwrap(), s.catenary_model).unwrap();
    let (xa, xb) = s.stats_window_x_m(model.layout()).unwrap();
    let filtered = lowpass_20hz(&total, s.dt_s).unwrap();
    let st = ContactStats::from_filtered(&total, &filtered, window_by_position(&x, xa, xb).unwrap()).unwrap();
    for (what, a, b) in [("std", st.std_n, r.stats.std_n), ("mean", st.mean_n, r.stats.mean_n), ("max", st.max_n, r.stats.max_n)] {
        assert!(rel(a, b) <= 1e-12, "{what}: FMU {a} vs run {b}");
    }
    // it reached the end of the default experiment's line
    assert!(x[steps - 1] > 6.0 * 300.0 / 3.6, "{}", x[steps - 1]);
    assert!(v.real(vr::MAX_SUPPORT_UPLIFT_M) > 0.03 && v.real(vr::MAX_SUPPORT_UPLIFT_M) < 0.2);
}

#[test]
fn on_train_bodies_stepped_first_it_is_contactline_run_train_body() {
    let s = Scenario { train_body: Some(Default::default()), end_m: Some(400.0), stats_spans: [4, 6], ..Scenario::default() };
    let tbs = s.train_body.clone().unwrap();
    let r = contactline::sim::run(&s, Default::default()).unwrap();
    let (mut cl, mut v) = contact_line(&[]);
    let (mut car, mut cv, _) = instance::<TrainBody>();
    let x0 = v.real(vr::position_m(1));
    cv.set_real(tb::START_POSITION_M, x0 - tbs.pantograph_position_m);
    cv.set_real(tb::PANTOGRAPH_POSITION_M, tbs.pantograph_position_m);
    cv.set_real(tb::ROOF_FORCE_N, v.real(vr::roof_force_n(1)));
    car.initialize(&mut cv).unwrap();
    let mut total = Vec::new();
    for i in 0..r.series.time_s.len() {
        let t = i as f64 * s.dt_s;
        // the car first (under the last roof force), then the contact line on the roof's new motion
        cv.set_real(tb::ROOF_FORCE_N, v.real(vr::roof_force_n(1)));
        car.do_step(&mut cv, t, s.dt_s).unwrap();
        v.set_real(vr::roof_displacement_m(1), cv.real(tb::ROOF_DISPLACEMENT_M));
        v.set_real(vr::roof_velocity_m_per_s(1), cv.real(tb::ROOF_VELOCITY_M_PER_S));
        cl.do_step(&mut v, t, s.dt_s).unwrap();
        total.push(v.real(vr::contact_force_n(1)));
    }
    let worst = total.iter().zip(&r.series.total_force_n).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-9, "largest difference of the contact force {worst:e} N");
    // and the car body moved the roof (else this would test nothing beyond the rigid roof)
    assert!(r.series.pantographs[0].roof_displacement_m.iter().any(|d| d.abs() > 1e-4));
}

#[test]
fn the_state_restores_bit_for_bit_also_in_a_fresh_instance() {
    // two pantographs (one of them a lumped head) on the 10-span line, an absolute catenary_file
    let line = concat!(env!("CARGO_MANIFEST_DIR"), "/data/benchmark-catenary.json");
    let params = [
        (vr::PANTOGRAPH_COUNT, Value::Integer(2)),
        (vr::SPACING_M, Value::Real(60.0)),
        (vr::PANTOGRAPH, Value::String("dsa380".into())),
        (vr::CATENARY_FILE, Value::String(line.into())),
    ];
    let (mut m, mut v) = contact_line(&params);
    let h = 1e-3;
    let run = |m: &mut ContactLine, v: &mut Values, from: usize| -> Vec<u64> {
        let mut out = Vec::new();
        for i in from..from + 300 {
            v.set_real(vr::roof_displacement_m(2), 1e-3 * (i as f64 * 0.01).sin());
            v.set_real(vr::roof_velocity_m_per_s(2), 1e-3 * 10.0 * (i as f64 * 0.01).cos());
            m.do_step(v, i as f64 * h, h).unwrap();
            for k in 1..=2 {
                out.extend([vr::contact_force_n(k), vr::roof_force_n(k), vr::position_m(k)].map(|r| v.real(r).to_bits()));
            }
            out.push(v.real(vr::MAX_SUPPORT_UPLIFT_M).to_bits());
        }
        out
    };
    run(&mut m, &mut v, 0);
    let saved = (m.save_state(), v.clone());
    let first = run(&mut m, &mut v, 300);
    // in place
    m.load_state(&saved.0).unwrap();
    let mut v2 = saved.1.clone();
    assert_eq!(run(&mut m, &mut v2, 300), first);
    // in a fresh instance (rebuilt from the state alone)
    let (mut fresh, _, _) = instance::<ContactLine>();
    fresh.load_state(&saved.0).unwrap();
    let mut v3 = saved.1.clone();
    assert_eq!(run(&mut fresh, &mut v3, 300), first);
    assert!(fresh.load_state(&saved.0[..saved.0.len() / 2]).is_err());
    // a NaN anywhere in the dynamics (here the last catenary value) is refused, not stepped on
    let mut nan = saved.0.clone();
    let n = nan.len();
    nan[n - 8..].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    assert!(fresh.load_state(&nan).unwrap_err().contains("non-finite"));
}

#[test]
fn a_long_step_is_split_into_internal_steps_and_a_very_long_one_refused() {
    // 8 ms (fmpy's simulate_fmu on the default experiment): eight steps of 1 ms
    let (mut a, mut va) = contact_line(&[]);
    let (mut b, mut vb) = contact_line(&[]);
    for i in 0..40 {
        a.do_step(&mut va, i as f64 * 8e-3, 8e-3).unwrap();
        for j in 0..8 {
            b.do_step(&mut vb, (8 * i + j) as f64 * 1e-3, 1e-3).unwrap();
        }
    }
    for r in [vr::contact_force_n(1), vr::roof_force_n(1), vr::position_m(1), vr::MAX_SUPPORT_UPLIFT_M] {
        assert!(rel(va.real(r), vb.real(r)) < 1e-9, "vr {r}: {} vs {}", va.real(r), vb.real(r));
    }
    // a nanosecond clock's 1 ms (a rounding error longer) is one step, not two
    let (mut c, mut vc) = contact_line(&[]);
    let (mut d, mut vd) = contact_line(&[]);
    c.do_step(&mut vc, 0.0, 1e-3 * (1.0 + 1e-15)).unwrap();
    d.do_step(&mut vd, 0.0, 1e-3).unwrap();
    assert!(rel(vc.real(vr::contact_force_n(1)), vd.real(vr::contact_force_n(1))) < 1e-12);
    // max_step_s cannot exceed the limit of the stiff contact
    let (m, _, table) = instance::<ContactLine>();
    let var = table.get(vr::MAX_STEP_S).unwrap();
    let too_long = Value::Real(2.0 * MAX_DT_S);
    assert!(table.check_value(var, &too_long).and_then(|_| m.check(var, &too_long)).is_err());
    // a step too long to hold the roof over: refused, named with the limit
    let e = a.do_step(&mut va, 0.32, 0.25).unwrap_err();
    assert!(e.contains("0.25 s") && e.contains(&format!("{MAX_COMMUNICATION_STEP_S} s")) && e.contains(&format!("{MAX_DT_S} s")), "{e}");
}

#[test]
fn leaving_the_line_is_refused_with_the_position() {
    let (mut m, mut v) = contact_line(&[(vr::START, Value::String("at-rest".into())), (vr::START_M, Value::Real(540.0))]);
    let mut err = None;
    for i in 0..1000 {
        if let Err(e) = m.do_step(&mut v, i as f64 * 1e-3, 1e-3) {
            err = Some((i, e));
            break;
        }
    }
    let (i, e) = err.expect("the pantograph left the line and the FMU went on");
    // the 550 m line: the lead's front strip passes its last support within some 10 m
    assert!(i > 50 && i < 150, "after {i} steps: {e}");
    assert!(e.contains("left the line") && e.contains("550 m"), "{e}");
    // and a start off the line is refused at initialization
    let (mut m, mut v, _) = instance::<ContactLine>();
    v.set_real(vr::START_M, 600.0);
    let e = m.initialize(&mut v).unwrap_err();
    assert!(e.contains("start_m") && e.contains("600"), "{e}");
}

#[test]
fn a_violent_roof_motion_fails_the_step_instead_of_returning_its_forces() {
    let (mut m, mut v) = contact_line(&[(vr::START, Value::String("at-rest".into()))]);
    m.do_step(&mut v, 0.0, 1e-3).unwrap();
    v.set_real(vr::roof_displacement_m(1), 1.0);
    v.set_real(vr::roof_velocity_m_per_s(1), 900.0);
    let mut err = None;
    for i in 1..50 {
        if let Err(e) = m.do_step(&mut v, i as f64 * 1e-3, 1e-3) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("a 1 m, 900 m/s roof motion passed as a regular step");
    assert!(e.contains("10000 N"), "{e}");
}

#[test]
fn parameters_are_checked_when_set() {
    let (m, _, table) = instance::<ContactLine>();
    for (r, val, why) in [
        (vr::CATENARY_MODEL, Value::String("sine".into()), "unknown catenary model"),
        (vr::START, Value::String("moving".into()), "unknown start state"),
        (vr::CONTACT_STIFFNESS_N_PER_M, Value::Real(0.0), ""),
    ] {
        let var = table.get(r).unwrap();
        let e = table.check_value(var, &val).and_then(|_| m.check(var, &val)).unwrap_err();
        assert!(e.contains(why), "{e}");
    }
    // a pantograph that is neither a preset nor a file: at initialization, named
    let (mut m, mut v, _) = instance::<ContactLine>();
    v.set_string(vr::PANTOGRAPH, "/nonexistent/pantograph.json");
    let e = m.initialize(&mut v).unwrap_err();
    assert!(e.contains("/nonexistent/pantograph.json") && e.contains("multibody"), "{e}");
}
