//! The in-process vehicle run: several pantographs under one catenary, car bodies on the track,
//! a changing speed. The single-pantograph path on a rigid roof is the old run bit for bit; the
//! multiple-pantograph effect; the roof reaction's mean; a speed ramp.
use contactline::catenary::{CatenaryModel, CatenarySpec, ModalModel, PenaltyContact};
use contactline::pantograph::{PantographSpec, RoofMotion};
use contactline::sim::run::working_height_m;
use contactline::sim::scenario::{benchmark_long, en50367_mean_force_n, StartState, LONG_LINE_STATS_SPANS};
use contactline::sim::{run, RunOptions, RunResult, Scenario};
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
    run(s, RunOptions { model: Some(m), ..Default::default() }).unwrap()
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

/// Mean and σ of `f` over windows of `len` m of position centred at each of `centres`.
fn windowed(x: &[f64], f: &[f64], centres: &[f64], len: f64) -> Vec<(f64, f64)> {
    centres
        .iter()
        .map(|&c| {
            let w = window_by_position(x, c - 0.5 * len, c + 0.5 * len).unwrap();
            let v = &f[w];
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (m, (v.iter().map(|y| (y - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt())
        })
        .collect()
}

#[test]
fn a_speed_ramp_from_250_to_300_kmh_runs_without_a_jump_at_its_corners() {
    // 250 km/h until 1.5 s, linear to 300 km/h at 3.5 s (1.5 m/s² for 2 s); the uplift's
    // aerodynamic part follows the speed.
    let model = short();
    let (t1, t2) = (1.5, 3.5);
    let ramp = Scenario { speed_profile: Some(vec![[t1, 250.0], [t2, 300.0]]), ..Scenario::default() };
    let r = go(&ramp, model.clone());
    let a = go(&Scenario { speed_kmh: 250.0, ..Scenario::default() }, model.clone());
    let b = go(&Scenario { speed_kmh: 300.0, ..Scenario::default() }, model.clone());
    // Until the first corner the ramp run is the 250 km/h run, bit for bit (the run is causal).
    let n1 = (t1 / ramp.dt_s).round() as usize;
    for i in 0..n1 {
        assert_eq!(r.series.total_force_n[i].to_bits(), a.series.total_force_n[i].to_bits(), "step {i}");
    }
    assert_ne!(r.series.total_force_n[n1 + 5].to_bits(), a.series.total_force_n[n1 + 5].to_bits());
    // The position is the integral of the speed (held over each step).
    let x_t2 = r.series.position_m[(t2 / ramp.dt_s).round() as usize - 1];
    let exact = 5.0 + 250.0 / 3.6 * t2 + 0.5 * 50.0 / 3.6 * (t2 - t1);
    assert!((x_t2 - exact).abs() < 0.01, "x(t2) = {x_t2} m vs {exact} m");
    // One-span windows every 5 m: the mean follows the EN 50367 uplift at the speed of the
    // moment, and σ changes from window to window no faster than in the constant-speed runs.
    let centres: Vec<f64> = (0..=66).map(|i| 100.0 + 5.0 * i as f64).collect();
    let ws = |q: &RunResult| windowed(&q.series.position_m, &q.series.filtered_force_n, &centres, 55.0);
    let (wr, wa, wb) = (ws(&r), ws(&a), ws(&b));
    let mut worst_mean: f64 = 0.0;
    for (c, (m, _)) in centres.iter().zip(&wr) {
        let t = r.series.time_s[r.series.position_m.partition_point(|&p| p < *c)];
        worst_mean = worst_mean.max((m - en50367_mean_force_n(ramp.speed_at_kmh(t))).abs());
    }
    assert!(worst_mean < 5.0, "a one-span mean departs from the uplift by {worst_mean} N");
    let steps = |w: &[(f64, f64)]| w.windows(2).map(|p| (p[1].1 - p[0].1).abs()).collect::<Vec<f64>>();
    let normal = steps(&wa).into_iter().chain(steps(&wb)).fold(0.0, f64::max);
    let ramp_steps = steps(&wr);
    let x_corner = [r.series.position_m[n1], x_t2];
    for xc in x_corner {
        let near = centres.windows(2).zip(&ramp_steps).filter(|(c, _)| (c[0] - xc).abs() <= 55.0).map(|(_, d)| *d).fold(0.0, f64::max);
        assert!(near <= 1.5 * normal, "σ jumps by {near} N between windows near the corner at {xc:.0} m (at constant speed at most {normal} N)");
        eprintln!("corner at {xc:.0} m: largest change of one-span σ {near:.2} N (constant speed: {normal:.2} N)");
    }
    eprintln!("one-span mean within {worst_mean:.2} N of the uplift at the speed of the moment");
}

#[test]
fn the_trailing_pantograph_runs_worse_and_the_leading_one_does_not_notice_it() {
    // 300 km/h, 200 m: the trailing pantograph runs in the waves the lead leaves (the multiple-
    // pantograph effect); the lead runs as if alone (forward waves are weak).
    let model = long();
    let two = go(&pair(300.0, 200.0), model.clone());
    let (lead, trail) = (&two.pantographs[0], &two.pantographs[1]);
    assert_eq!((lead.window_m, trail.window_m), ([365.0, 695.0], [165.0, 495.0]));
    assert!(trail.stats.std_n > 1.1 * lead.stats.std_n, "σ trailing {} N, leading {} N", trail.stats.std_n, lead.stats.std_n);
    // The lead alone, starting where it started, over the same window.
    let alone = go(&Scenario { start_m: 205.0, pantographs: 1, ..pair(300.0, 200.0) }, model);
    let st = stats_over(&alone, 365.0, 695.0);
    let d = (st.std_n - lead.stats.std_n).abs() / st.std_n;
    eprintln!("σ lead {:.3} N (alone {:.3} N, {:.3} %), trailing {:.3} N", lead.stats.std_n, st.std_n, 100.0 * d, trail.stats.std_n);
    assert!(d < 0.01, "the trailing pantograph changes the lead's σ by {:.2} %", 100.0 * d);
}

#[test]
fn with_the_wake_damped_out_both_pantographs_run_alike() {
    // Mass-proportional damping α = 3 s⁻¹ (β = 10⁻⁴ s as the benchmark): every mode decays at
    // α/2 = 1.5 s⁻¹, so the lead's wake has fallen to e^(−1.5·2.4) ≈ 3 % when the trailing
    // pantograph arrives 2.4 s later. (With α = 1 s⁻¹ the two still differ by 8 %.)
    let mut spec = benchmark_long();
    spec.damping.rayleigh_alpha_per_s = 3.0;
    let model: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&spec).unwrap());
    let r = go(&pair(300.0, 200.0), model);
    let (lead, trail) = (r.pantographs[0].stats.std_n, r.pantographs[1].stats.std_n);
    eprintln!("α = 3 1/s: σ lead {lead:.3} N, trailing {trail:.3} N");
    assert!((trail - lead).abs() / lead < 0.02, "σ lead {lead} N, trailing {trail} N");
}

#[test]
fn bad_trains_are_refused_with_the_reason() {
    let model = long();
    let e = run(&Scenario { pantographs: 5, ..pair(300.0, 200.0) }, RunOptions { model: Some(model.clone()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("pantographs"), "{e}");
    let e = run(&Scenario { spacing_m: -3.0, ..pair(300.0, 200.0) }, RunOptions { model: Some(model.clone()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("spacing_m"), "{e}");
    let e = run(&pair(300.0, 700.0), RunOptions { model: Some(model.clone()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("statistics window"), "{e}");
    let e = run(&Scenario { speed_profile: Some(vec![[1.0, 250.0], [0.5, 300.0]]), ..Scenario::default() }, RunOptions { model: Some(short()), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("speed_profile"), "{e}");
}

#[test]
fn the_shipped_long_line_is_the_built_in_one() {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/data/benchmark-20-spans.json")).unwrap();
    assert_eq!(CatenarySpec::from_json_str(&text).unwrap(), benchmark_long());
    // the Catenary FMU ships the same file in its resources
    let fmu = std::fs::read_to_string(format!("{root}/fmu-build/resources/Catenary/benchmark-20-spans.json")).unwrap();
    assert_eq!(fmu, text);
    assert_eq!(Scenario { pantographs: 2, ..Scenario::default() }.catenary_spec().unwrap(), benchmark_long());
}

/// The table of docs/validation.md ("Several pantographs"): σ of both pantographs at 250/300/350 km/h for spacings 100/200/400 m,
/// on a rigid roof and on car bodies over the built-in 1 mm track. Not a check (slow):
/// `cargo test --release --test vehicle_run -- --ignored --nocapture sigma_table`.
#[test]
#[ignore]
fn sigma_table() {
    let model = long();
    println!("| speed | spacing | σ lead, rigid roof | σ trailing, rigid roof | σ lead, car bodies, 1 mm track | σ trailing, car bodies, 1 mm track |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for v in [250.0, 300.0, 350.0] {
        for d in [100.0, 200.0, 400.0] {
            let base = Scenario { end_m: Some(55.0 * 9.0 + d + 55.0), ..pair(v, d) };
            let rigid = go(&base, model.clone());
            let cars = go(&Scenario { train_body: Some(TrainBodySpec::default()), ..base.clone() }, model.clone());
            let s = |r: &RunResult, k: usize| r.pantographs[k].stats.std_n;
            let l = |r: &RunResult, k: usize| r.pantographs[k].stats.loss_pct;
            println!(
                "| {v} km/h | {d} m | {:.2} N ({:.1} %) | {:.2} N ({:.1} %) | {:.2} N ({:.1} %) | {:.2} N ({:.1} %) |",
                s(&rigid, 0), l(&rigid, 0), s(&rigid, 1), l(&rigid, 1), s(&cars, 0), l(&cars, 0), s(&cars, 1), l(&cars, 1)
            );
        }
    }
}
