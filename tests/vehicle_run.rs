//! The in-process vehicle run: several pantographs under one catenary, car bodies on the track,
//! a changing speed. The single-pantograph path on a rigid roof is the old run bit for bit; the
//! multiple-pantograph effect; the roof reaction's mean; a speed ramp.
use contactline::catenary::{CatenaryModel, CatenarySpec, ModalModel, PenaltyContact};
use contactline::pantograph::{PantographSpec, RoofMotion};
use contactline::sim::run::working_height_m;
use contactline::sim::scenario::{benchmark_long, en50367_mean_force_n, StartState, LONG_LINE_STATS_SPANS};
use contactline::sim::{run, RunResult, Scenario};
use contactline::stats::{lowpass_20hz, window_by_position, ContactStats};
use contactline::vehicle::TrainBodySpec;
use std::sync::{Arc, OnceLock};

fn short() -> Arc<dyn CatenaryModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

fn long() -> Arc<dyn CatenaryModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&benchmark_long()).unwrap())).clone()
}

fn go(s: &Scenario, m: Arc<dyn CatenaryModel>) -> RunResult {
    run(s, Some(m), &mut |_| {}).unwrap()
}

/// Two pantographs `spacing` apart on the long line (the last over spans 4–9).
fn pair(speed_kmh: f64, spacing: f64) -> Scenario {
    Scenario { speed_kmh, pantographs: 2, spacing_m: spacing, stats_spans: LONG_LINE_STATS_SPANS, ..Scenario::default() }
}

/// Statistics of a single-pantograph run over another window of its own positions.
fn stats_over(r: &RunResult, xa: f64, xb: f64) -> ContactStats {
    let s = &r.series;
    let w = window_by_position(&s.position_m, xa, xb).unwrap();
    ContactStats::from_filtered(&s.total_force_n, &s.filtered_force_n, w).unwrap()
}

#[test]
fn one_pantograph_on_a_rigid_roof_is_the_old_run_bit_for_bit() {
    // The run before several pantographs, car bodies and speed profiles, written out: the
    // pantograph steps under the last forces, the catenary solves the contact, the pantograph
    // redoes its step under the mean force (at-rest start, constant speed).
    let model = short();
    let s = Scenario { start_state: StartState::AtRest, end_m: Some(420.0), ..Scenario::default() };
    let uplift = en50367_mean_force_n(s.speed_kmh);
    let mut p = PantographSpec::preset("multibody").unwrap().build(uplift).unwrap();
    let n = p.strip_count();
    let wh = working_height_m(model.as_ref(), uplift, n, s.contact_stiffness_n_per_m);
    let mut cat = model.clone().start();
    let v = s.speed_kmh / 3.6;
    let mut x = model.layout().spec.extra_length_m + s.start_m;
    let steps = ((420.0 - x) / (v * s.dt_s)).floor() as usize;
    let mut forces = vec![uplift / n as f64; n];
    let mut total = Vec::with_capacity(steps);
    for _ in 0..steps {
        let saved = p.state();
        let old = forces.clone();
        p.step(s.dt_s, RoofMotion::default(), &forces);
        x += v * s.dt_s;
        let contacts: Vec<PenaltyContact> = (0..n)
            .map(|i| PenaltyContact { x_m: x + p.strip_offset_m(i), z_m: wh + p.strip_displacement_m(i), stiffness_n_per_m: s.contact_stiffness_n_per_m })
            .collect();
        forces.copy_from_slice(cat.step_with_contacts(s.dt_s, &[], &contacts));
        p.restore(&saved).unwrap();
        let mean: Vec<f64> = old.iter().zip(&forces).map(|(a, b)| 0.5 * (a + b)).collect();
        p.step(s.dt_s, RoofMotion::default(), &mean);
        total.push(forces.iter().sum::<f64>());
    }
    let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    for spacing in [200.0, 55.0] {
        let r = go(&Scenario { spacing_m: spacing, ..s.clone() }, model.clone());
        assert_eq!(r.series.total_force_n.len(), steps);
        assert!(bits(&r.series.total_force_n) == bits(&total), "the generalized run differs from the old one");
        assert!(bits(&r.series.pantographs[0].total_force_n) == bits(&total));
        assert_eq!(r.pantographs.len(), 1);
        assert_eq!(r.pantographs[0].stats.std_n.to_bits(), r.stats.std_n.to_bits());
    }
    // The same statistics from the filtered series as before.
    let f = lowpass_20hz(&total, s.dt_s).unwrap();
    let r = go(&s, model.clone());
    let w = window_by_position(&r.series.position_m, 165.0, 385.0).unwrap();
    assert_eq!(ContactStats::from_filtered(&total, &f, w).unwrap().std_n.to_bits(), r.stats.std_n.to_bits());
}

#[test]
fn a_car_body_on_a_level_track_barely_moves_the_contact() {
    // The roof reaction alone moves a 32 t body by micrometres: σ within 0.1 %. With the
    // built-in irregularity (1 mm) the roof moves by millimetres at about 1 Hz.
    let model = short();
    let rigid = go(&Scenario::default(), model.clone());
    let level = go(&Scenario { train_body: Some(TrainBodySpec { irregularity_std_m: 0.0, ..TrainBodySpec::default() }), ..Scenario::default() }, model.clone());
    let d = (level.stats.std_n - rigid.stats.std_n).abs() / rigid.stats.std_n;
    assert!(d < 1e-3 && d > 0.0, "σ {} vs {} on a rigid roof ({d:e})", level.stats.std_n, rigid.stats.std_n);
    let roof = &level.series.pantographs[0].roof_displacement_m;
    assert!(roof.iter().all(|z| z.abs() < 1e-4), "roof moves {:e} m on a level track", roof.iter().fold(0.0f64, |a, b| a.max(b.abs())));
    let rough = go(&Scenario { train_body: Some(TrainBodySpec::default()), ..Scenario::default() }, model);
    let zmax = rough.series.pantographs[0].roof_displacement_m.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(zmax > 3e-4 && zmax < 2e-2, "roof amplitude {zmax} m on the built-in track");
    eprintln!("σ rigid {:.3} N, level track {:.3} N, 1 mm track {:.3} N (roof up to {:.2} mm)", rigid.stats.std_n, level.stats.std_n, rough.stats.std_n, zmax * 1e3);
}

#[test]
fn the_roofs_mean_force_is_the_mean_contact_force_plus_the_weight() {
    let model = short();
    for (p, uplift) in [("multibody", None), ("en50318-2002", None), ("multibody", Some(120.0))] {
        let s = Scenario { pantograph: p.into(), uplift_n: uplift, ..Scenario::default() };
        let r = go(&s, model.clone());
        let ps = &r.series.pantographs[0];
        let w = window_by_position(&ps.position_m, 165.0, 385.0).unwrap();
        let mean = |v: &[f64]| v[w.clone()].iter().sum::<f64>() / w.len() as f64;
        let weight = PantographSpec::preset(p).unwrap().build(100.0).unwrap().weight_n();
        let aero = if uplift.is_none() { 0.00097 * 300.0 * 300.0 } else { 0.0 };
        let (roof, contact) = (mean(&ps.roof_force_n), mean(&ps.total_force_n));
        let expected = contact + weight - aero;
        eprintln!("{p} {uplift:?}: roof {roof:.3} N, contact {contact:.3} N + weight {weight:.3} N − aerodynamic {aero:.1} N = {expected:.3} N");
        // The difference is the change of the bodies' momentum between the window's ends over
        // its duration (2.6 s): ~0.2 N for the lumped head, up to ~1.5 N for the multibody frame,
        // whose bars are heavy (the exact identity R = W + F + dP/dt is tested in multibody.rs).
        let tol = if p == "multibody" { 2.0 } else { 0.3 };
        assert!((roof - expected).abs() < tol, "{p}: mean roof force {roof} N vs {expected} N");
        assert_eq!(r.pantographs[0].roof_force_mean_n.unwrap().to_bits(), roof.to_bits());
    }
}
