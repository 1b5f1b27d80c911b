//! Contact-wire geometry deviation and the Monte Carlo over it: a zero profile is the perfect
//! line, a random profile has its PSD, a seed gives the same bits, samples do not depend on
//! threads or on how a run is split.
use contactline::catenary::{CatenaryModel, CatenarySpec, ModalModel};
use contactline::sim::deviation::{DeviationProfile, DeviationSpec, Psd};
use contactline::sim::montecarlo::{summarize, MonteCarloSpec};
use contactline::sim::{run, RunOptions, Scenario};
use std::sync::{Arc, OnceLock};

fn model() -> Arc<dyn CatenaryModel> {
    static M: OnceLock<Arc<dyn CatenaryModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

fn short() -> Scenario {
    Scenario { pantograph: "benchmark-3mass".into(), stats_spans: [2, 3], end_m: Some(170.0), ..Scenario::default() }
}

#[test]
fn a_zero_deviation_reproduces_the_perfect_line_exactly() {
    let perfect = run(&short(), RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    let zeros = Scenario { contact_wire_deviation: Some(DeviationSpec::Measured { file: None, points: Some(vec![[0.0, 0.0], [550.0, 0.0]]) }), ..short() };
    let z = run(&zeros, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    assert_eq!(perfect.series.total_force_n, z.series.total_force_n);
    assert_eq!(perfect.stats, z.stats);
    let psd0 = Psd::PowerLaw { rms_m: 0.0, wavelength_min_m: 2.0, wavelength_max_m: 60.0, exponent: 3.0 };
    let zeros = Scenario { contact_wire_deviation: Some(DeviationSpec::Psd { psd: psd0, seed: 3, stream: 0 }), ..short() };
    let z = run(&zeros, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    assert_eq!(perfect.series.total_force_n, z.series.total_force_n);
    assert_eq!(z.deviation.unwrap().rms_mm, 0.0);
    // and a real deviation changes the force
    let psd = Psd::PowerLaw { rms_m: 0.004, wavelength_min_m: 2.0, wavelength_max_m: 60.0, exponent: 3.0 };
    let d = Scenario { contact_wire_deviation: Some(DeviationSpec::Psd { psd, seed: 3, stream: 0 }), ..short() };
    let d = run(&d, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    assert_ne!(perfect.stats.std_n, d.stats.std_n);
    let info = d.deviation.unwrap();
    assert_eq!((info.kind, info.seed, info.stream), ("psd", Some(3), Some(0)));
    assert!(info.rms_mm > 1.0 && info.rms_mm < 8.0, "{info:?}");
}

#[test]
fn a_measured_profile_offsets_the_contact_surface() {
    // a constant 10 mm rise of the surface: the pantograph sees the same wire 10 mm higher and
    // follows it; the mean force changes only by the frame's roof spring (160 N/m × 10 mm)
    let up = Scenario { contact_wire_deviation: Some(DeviationSpec::Measured { file: None, points: Some(vec![[0.0, 0.01]]) }), ..short() };
    let r = run(&up, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    let perfect = run(&short(), RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    assert!((r.stats.mean_n - perfect.stats.mean_n).abs() < 3.0, "{} vs {}", r.stats.mean_n, perfect.stats.mean_n);
    assert!((r.deviation.unwrap().rms_mm - 10.0).abs() < 1e-9);
    // the shipped example CSV loads and interpolates linearly
    let p = DeviationProfile::from_csv(&std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/data/deviation-example.csv")).unwrap()).unwrap();
    let (a, b) = (p.at(10.0), p.at(10.5));
    assert!((p.at(10.25) - 0.5 * (a + b)).abs() < 1e-15);
    assert!((p.rms_m(0.0, 550.0) - 0.003).abs() < 2e-4, "{}", p.rms_m(0.0, 550.0));
    assert!(DeviationProfile::from_csv("x,d\n1,0\n0,1\n").unwrap_err().contains("does not increase"));
    assert!(DeviationProfile::from_csv("x,d\n1,0\n2,abc\n").unwrap_err().contains("line 3"));
}

/// Upper/lower quantile of χ²_ν/ν (Wilson–Hilferty), z standard normal quantile.
fn chi2_over_nu(nu: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * nu);
    (1.0 - a + z * a.sqrt()).powi(3)
}

#[test]
fn a_random_profile_has_its_psd() {
    let length = 3000.0;
    let psd = Psd::PowerLaw { rms_m: 0.005, wavelength_min_m: 2.0, wavelength_max_m: 100.0, exponent: 2.5 };
    let p = DeviationProfile::random(&psd, 11, 0, length).unwrap();
    // periodogram at the line's harmonics k_j = j/L from the grid samples (one period)
    let n = p.x_m.len() - 1;
    let dk = 1.0 / length;
    let (j0, j1) = ((1.0 / 100.0 / dk).ceil() as usize, (0.5 / dk).floor() as usize);
    // the target S(k) ∝ k^-2.5 scaled to the variance
    let norm: f64 = (j0..=j1).map(|j| (j as f64 * dk).powf(-2.5)).sum::<f64>() * dk;
    let target = |k: f64| 0.005 * 0.005 * k.powf(-2.5) / norm;
    let est: Vec<f64> = (j0..=j1)
        .map(|j| {
            let k = j as f64 * dk;
            let (mut c, mut s) = (0.0, 0.0);
            for i in 0..n {
                let (sn, cs) = (std::f64::consts::TAU * k * p.x_m[i]).sin_cos();
                c += p.d_m[i] * cs;
                s += p.d_m[i] * sn;
            }
            let (a, b) = (2.0 * c / n as f64, 2.0 * s / n as f64);
            // (a² + b²)/(2 S Δk) ~ χ²₂/2
            (a * a + b * b) / (2.0 * target(k) * dk)
        })
        .collect();
    // bands of 40 harmonics: the mean ratio ~ χ²₈₀/80; 99.9 % two-sided (z = 3.29)
    let m = 40;
    let (lo, hi) = (chi2_over_nu(2.0 * m as f64, -3.29), chi2_over_nu(2.0 * m as f64, 3.29));
    let mut bands = 0;
    for chunk in est.chunks_exact(m) {
        let r = chunk.iter().sum::<f64>() / m as f64;
        assert!(r > lo && r < hi, "band ratio {r} outside [{lo}, {hi}]");
        bands += 1;
    }
    assert!(bands >= 20, "{bands}");
    // and over all harmonics, tightly
    let all = est.iter().sum::<f64>() / est.len() as f64;
    let nu = 2.0 * est.len() as f64;
    assert!(all > chi2_over_nu(nu, -3.29) && all < chi2_over_nu(nu, 3.29), "{all}");
    // outside the band there is nothing
    let k = 0.7;
    let c: f64 = (0..n).map(|i| p.d_m[i] * (std::f64::consts::TAU * k * p.x_m[i]).cos()).sum::<f64>() / n as f64;
    assert!(c.abs() < 1e-9, "{c}");
    // a table of the same PSD gives a profile of the same variance (within the estimate)
    let ks: Vec<f64> = (0..50).map(|i| 0.01 * (50.0f64).powf(i as f64 / 49.0)).collect();
    let table = Psd::Table { spatial_frequency_per_m: ks.clone(), psd_m2_per_cycle_per_m: ks.iter().map(|&k| target(k)).collect() };
    let q = DeviationProfile::random(&table, 11, 0, length).unwrap();
    let var_q = q.rms_m(0.0, length).powi(2);
    let var_p = p.rms_m(0.0, length).powi(2);
    assert!((var_q / var_p - 1.0).abs() < 0.3, "{var_q} vs {var_p}");
}

#[test]
fn the_seed_reproduces_a_profile_bit_for_bit() {
    let psd = Psd::PowerLaw { rms_m: 0.003, wavelength_min_m: 2.0, wavelength_max_m: 60.0, exponent: 3.0 };
    let a = DeviationProfile::random(&psd, 42, 5, 550.0).unwrap();
    let b = DeviationProfile::random(&psd, 42, 5, 550.0).unwrap();
    assert_eq!(a.d_m, b.d_m);
    assert_ne!(a.d_m, DeviationProfile::random(&psd, 43, 5, 550.0).unwrap().d_m);
    assert_ne!(a.d_m, DeviationProfile::random(&psd, 42, 6, 550.0).unwrap().d_m);
}

fn mc(samples: usize, first: u64) -> MonteCarloSpec {
    MonteCarloSpec {
        scenario: short(),
        psd: Psd::PowerLaw { rms_m: 0.003, wavelength_min_m: 2.0, wavelength_max_m: 60.0, exponent: 3.0 },
        seed: 7,
        first_sample: first,
        samples,
        tension_tolerance: 0.0,
        dropper_length_tolerance_m: 0.0,
    }
}

#[test]
fn monte_carlo_rows_depend_only_on_the_seed_and_the_sample() {
    let one = mc(4, 0).run(model(), Some(1), &|| {}).unwrap();
    let two = mc(4, 0).run(model(), Some(2), &|| {}).unwrap();
    assert_eq!(one, two);
    let tail = mc(2, 2).run(model(), Some(2), &|| {}).unwrap();
    assert_eq!(&one[2..], &tail[..]);
    assert_eq!(summarize(&one), summarize(&two));
    // samples differ from each other; sample 0 is the run with the seed on stream 0
    assert!(one.windows(2).all(|w| w[0].std_n != w[1].std_n));
    let psd = mc(1, 0).psd;
    let s = Scenario { contact_wire_deviation: Some(DeviationSpec::Psd { psd, seed: 7, stream: 0 }), ..short() };
    let r = run(&s, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    assert_eq!(r.stats.std_n, one[0].std_n);
}

#[test]
fn monte_carlo_tolerances_rebuild_the_catenary_per_sample() {
    let mut spec = mc(2, 0);
    spec.tension_tolerance = 0.05;
    spec.dropper_length_tolerance_m = 0.005;
    let small: Arc<dyn CatenaryModel> = {
        let mut c = CatenarySpec::benchmark();
        c.discretization.modal_cutoff_hz = 25.0;
        c.discretization.sine_terms_per_wire = 800;
        Arc::new(ModalModel::new(&c).unwrap())
    };
    let rows = spec.run(small.clone(), Some(2), &|| {}).unwrap();
    assert!(rows.iter().all(|r| r.tension_factor.iter().all(|f| (f - 1.0).abs() <= 0.05 && *f != 1.0)), "{rows:?}");
    assert_eq!(rows, spec.run(small, Some(1), &|| {}).unwrap());
}

/// Two benchmark-3mass pantographs 110 m apart on the benchmark line: the trailing one starts
/// 10 m from the first support, the lead at 120 m; the trailing one's statistics over spans 3–5.
fn pair() -> Scenario {
    Scenario { pantograph: "benchmark-3mass".into(), pantographs: 2, spacing_m: 110.0, start_m: 10.0, stats_spans: [3, 5], end_m: Some(390.0), ..Scenario::default() }
}

fn measured(points: Vec<[f64; 2]>) -> Option<DeviationSpec> {
    Some(DeviationSpec::Measured { file: None, points: Some(points) })
}

#[test]
fn with_two_pantographs_a_zero_deviation_is_the_perfect_line_bit_for_bit() {
    let perfect = run(&pair(), RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    let z = run(&Scenario { contact_wire_deviation: measured(vec![[0.0, 0.0], [550.0, 0.0]]), ..pair() }, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    assert_eq!(perfect.pantographs.len(), 2);
    for k in 0..2 {
        let (a, b) = (&perfect.series.pantographs[k], &z.series.pantographs[k]);
        assert!(a.total_force_n.iter().zip(&b.total_force_n).all(|(x, y)| x.to_bits() == y.to_bits()), "pantograph {}", k + 1);
        assert_eq!(perfect.pantographs[k].stats, z.pantographs[k].stats);
    }
    assert_eq!(z.deviation.unwrap().rms_mm, 0.0);
}

#[test]
fn a_deviation_behind_the_lead_moves_only_the_trailing_pantograph() {
    // A 5 mm bump at 60–80 m, behind the lead's start (120 m): only the trailing pantograph
    // runs over it. Before it gets there the run is the perfect line's bit for bit; over it the
    // trailing pantograph's force changes by far more than the lead's (which feels it only
    // through the catenary's waves).
    let perfect = run(&pair(), RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    let bump = Scenario { contact_wire_deviation: measured(vec![[60.0, 0.0], [70.0, 0.005], [80.0, 0.0]]), ..pair() };
    let r = run(&bump, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    let x0 = model().layout().spec.extra_length_m;
    let trail_x = &r.series.pantographs[1].position_m;
    let before = trail_x.iter().position(|&x| x - x0 > 58.0).unwrap();
    let over = trail_x.iter().position(|&x| x - x0 > 85.0).unwrap();
    for k in 0..2 {
        let (a, b) = (&perfect.series.pantographs[k].total_force_n, &r.series.pantographs[k].total_force_n);
        assert!(a[..before].iter().zip(&b[..before]).all(|(x, y)| x.to_bits() == y.to_bits()), "pantograph {} differs before the bump", k + 1);
    }
    let change = |k: usize| {
        let (a, b) = (&perfect.series.pantographs[k].total_force_n, &r.series.pantographs[k].total_force_n);
        a[before..over].iter().zip(&b[before..over]).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    };
    let (lead, trail) = (change(0), change(1));
    eprintln!("largest force change over the bump: lead {lead:.3} N, trailing {trail:.3} N");
    assert!(trail > 20.0 && trail > 10.0 * lead, "lead {lead} N, trailing {trail} N");
}

#[test]
fn the_joint_equilibrium_puts_every_pantograph_on_the_deviated_surface() {
    // The surface 10 mm higher everywhere: settled on it, each pantograph starts pressing as on
    // the perfect line (a pantograph settled against the undeviated wire would start 10 mm into
    // the surface: 10 mm × the penalty stiffness, hundreds of newtons).
    let perfect = run(&pair(), RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    let up = run(&Scenario { contact_wire_deviation: measured(vec![[0.0, 0.01]]), ..pair() }, RunOptions { model: Some(model()), ..Default::default() }).unwrap();
    for k in 0..2 {
        let (a, b) = (perfect.series.pantographs[k].total_force_n[0], up.series.pantographs[k].total_force_n[0]);
        assert!((a - b).abs() < 5.0, "pantograph {}: first force {b} N on the raised surface, {a} N on the perfect line", k + 1);
        let (a, b) = (perfect.pantographs[k].stats.mean_n, up.pantographs[k].stats.mean_n);
        assert!((a - b).abs() < 3.0, "pantograph {}: mean {b} N vs {a} N", k + 1);
    }
}

#[test]
fn scenario_keys_of_both_sides_coexist_and_bad_ones_are_named() {
    let text = r#"{"pantographs": 2, "spacing_m": 110.0, "stats_window_m": [100.0, 300.0], "speed_profile": [[0.0, 250.0], [2.0, 300.0]],
                  "train_body": {}, "contact_wire_deviation": {"kind": "psd", "psd": {"form": "power-law", "rms_m": 0.002, "wavelength_min_m": 2.0, "wavelength_max_m": 60.0, "exponent": 3.0}, "seed": 4, "stream": 1}}"#;
    let s = Scenario::from_json_str(text).unwrap();
    assert_eq!((s.pantographs, s.stats_window_m, s.train_body.is_some()), (2, Some([100.0, 300.0]), true));
    assert!(matches!(s.contact_wire_deviation, Some(DeviationSpec::Psd { seed: 4, stream: 1, .. })));
    for (text, names) in [
        (r#"{"pantographs": "two"}"#, "`pantographs`"),
        (r#"{"stats_window_m": [1.0]}"#, "`stats_window_m`"),
        (r#"{"contact_wire_deviation": {"kind": "psd", "seed": 1}}"#, "psd"),
        (r#"{"contact_wire_deviation": {"kind": "measured", "points": [[0.0, "a"]]}}"#, "contact_wire_deviation"),
        (r#"{"speed_profile": [[0.0, 250.0], [1.0]]}"#, "speed_profile"),
        (r#"{"stats_windows_m": [1.0, 2.0]}"#, "stats_windows_m"),
    ] {
        let e = Scenario::from_json_str(text).unwrap_err();
        assert!(e.contains(names), "{text}: {e}");
    }
}
