//! The fast paths give the plain paths' results: the screened dropper check against the full
//! f64 check (same statistics, same slack-dropper events, same forces at every step), and a
//! cached modal model against a freshly built one; damaged cache files are detected and rebuilt.
//! Nothing here asserts on time.
use contactline::catenary::{CatenaryModel, CatenarySpec, CheckMode, ModalModel};
use contactline::pantograph::PantographSpec;
use contactline::sim::run::Coupled;
use contactline::sim::{run, RunOptions, CacheOutcome, ModelCache, RunResult, Scenario};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

fn modal() -> Arc<ModalModel> {
    static M: OnceLock<Arc<ModalModel>> = OnceLock::new();
    M.get_or_init(|| Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap())).clone()
}

fn go(s: &Scenario, m: Arc<dyn CatenaryModel>) -> RunResult {
    run(s, RunOptions { model: Some(m), ..Default::default() }).unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn assert_same_run(a: &RunResult, b: &RunResult, what: &str) {
    let (x, y) = (&a.stats, &b.stats);
    for (name, p, q) in [
        ("mean", x.mean_n, y.mean_n),
        ("std", x.std_n, y.std_n),
        ("max", x.max_n, y.max_n),
        ("min", x.min_n, y.min_n),
        ("loss", x.loss_pct, y.loss_pct),
        ("uplift", a.uplift_max_mm, b.uplift_max_mm),
    ] {
        assert_eq!(p.to_bits(), q.to_bits(), "{what}: {name} differs: {p} vs {q}");
    }
    assert_eq!(a.slack_dropper_steps, b.slack_dropper_steps, "{what}: slack-dropper events differ");
    assert_eq!(bits(&a.series.total_force_n), bits(&b.series.total_force_n), "{what}: contact forces differ");
    for (u, v) in a.series.support_uplift_m.iter().zip(&b.series.support_uplift_m) {
        assert_eq!(bits(u), bits(v), "{what}: support uplifts differ");
    }
}

fn screened_vs_full(s: Scenario) -> (RunResult, RunResult) {
    let screened = go(&Scenario { dropper_check: CheckMode::Screened, ..s.clone() }, modal());
    let full = go(&Scenario { dropper_check: CheckMode::Full, ..s }, modal());
    (screened, full)
}

#[test]
fn the_screened_check_gives_the_full_checks_run_on_the_default_scenario() {
    let (a, b) = screened_vs_full(Scenario::default());
    assert_same_run(&a, &b, "default scenario");
    assert!(a.slack_dropper_steps > 1000, "only {} slack-dropper steps", a.slack_dropper_steps);
    // and the statistics are still those the docs give, to 10⁻¹⁰: the same bits with either of
    // glibc's variants (tests/machine_independence.rs) and with AVX-512 hidden on the machine
    // they were pinned on; an AMD EPYC without AVX-512 gives σ 60.37776964824053 N (1.3·10⁻¹¹
    // off: its matrix products take another kernel). Any change of the physics moves them far more.
    for (what, got, then) in [("σ", a.stats.std_n, 60.37776964816209), ("mean", a.stats.mean_n, 156.6356004679139)] {
        assert!(((got - then) / then).abs() < 1e-10, "{what} {got} N against {then} N");
    }
    assert_eq!(a.slack_dropper_steps, 7176);
}

#[test]
fn the_screened_check_gives_the_full_checks_run_in_fe_modal_on_the_stitched_line() {
    // the finite elements' modes (stitch wires, one residual mode per dropper) in the same screen
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/data/highspeed-stitched-c350-like.json");
    let spec = CatenarySpec::from_json_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    let m: Arc<dyn CatenaryModel> = Arc::new(contactline::catenary::fe_modal::build(&spec).unwrap());
    let s = Scenario {
        pantograph: "en50318-2002".into(),
        catenary: Some(contactline::sim::scenario::CatenarySource::File(file.into())),
        ..Scenario::default()
    };
    let a = go(&Scenario { dropper_check: CheckMode::Screened, ..s.clone() }, m.clone());
    let b = go(&Scenario { dropper_check: CheckMode::Full, ..s }, m);
    assert_same_run(&a, &b, "fe-modal, stitched line");
    assert!(a.slack_dropper_steps > 0, "no slack-dropper steps");
}

#[test]
fn the_screened_check_gives_the_full_checks_run_with_many_slack_droppers() {
    // the two-mass head at 350 km/h loses contact and slackens droppers in every span
    let s = Scenario { pantograph: "en50318-2002".into(), speed_kmh: 350.0, uplift_n: Some(157.3), ..Scenario::default() };
    let (a, b) = screened_vs_full(s);
    assert_same_run(&a, &b, "en50318-2002 at 350 km/h");
    assert!(a.slack_dropper_steps > 5000, "only {} slack-dropper steps", a.slack_dropper_steps);
    assert!(a.stats.loss_pct > 0.0);
}

/// The default scenario's pantograph and the benchmark's modal catenary, coupled at `start_m`
/// from the first support and settled in their joint static equilibrium.
fn settled_default(start_m: f64) -> Coupled {
    let m: Arc<dyn CatenaryModel> = modal();
    let s = Scenario::default();
    let uplift = s.mean_uplift_n();
    let panto = PantographSpec::from_arg(&s.pantograph).unwrap().build(uplift).unwrap();
    let x0 = m.layout().spec.extra_length_m + start_m;
    let mut c = Coupled::new(m, panto, uplift, x0, s.speed_kmh / 3.6, s.contact_stiffness_n_per_m);
    c.settle().unwrap();
    c
}

#[test]
fn the_screening_decides_almost_every_check_without_the_f64_dot() {
    let s = Scenario::default();
    let mut c = settled_default(100.0);
    for _ in 0..2000 {
        c.step(s.dt_s).unwrap();
    }
    let n = contactline::catenary::modal::as_modal(c.catenary.as_ref()).expect("the modal catenary").check_counts();
    assert!(n.checks >= 2000 * 90, "{n:?}");
    assert!(n.slack > 0, "{n:?}");
    assert!((n.exact as f64) < 0.01 * n.checks as f64, "{} of {} checks needed the f64 dot", n.exact, n.checks);
    // the predicted reference spares most rows: well under half of the 90 droppers per step
    let rows_per_step = n.rows as f64 / 2000.0;
    assert!(rows_per_step < 45.0, "{rows_per_step} half-precision rows per step");
}

/// A fresh directory for one test's cache.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("contactline-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_cached_model_runs_bit_for_bit_like_a_freshly_built_one() {
    let dir = temp_dir("identical");
    let cache = ModelCache::at(&dir);
    let spec = CatenarySpec::benchmark();
    let (_, first) = cache.modal(&spec).unwrap();
    assert!(matches!(first, CacheOutcome::Built { stored: Ok(()), .. }), "{first:?}");
    let (loaded, second) = cache.modal(&spec).unwrap();
    assert!(second.loaded(), "{second:?}");
    let fresh = modal();
    assert_eq!(bits(&loaded.omega), bits(&fresh.omega));
    assert_eq!(loaded.to_bytes(), fresh.to_bytes());
    let s = Scenario::default();
    assert_same_run(&go(&s, loaded), &go(&s, fresh), "cached vs fresh model");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn damaged_or_foreign_cache_files_are_detected_and_rebuilt() {
    let dir = temp_dir("damaged");
    let cache = ModelCache::at(&dir);
    let mut spec = CatenarySpec::benchmark();
    spec.discretization.modal_cutoff_hz = 20.0; // small: quick to build
    let (built, _) = cache.modal(&spec).unwrap();
    let path = cache.path_for(&spec).unwrap();
    let good = std::fs::read(&path).unwrap();
    type Damage = fn(&mut Vec<u8>);
    let damages: [(&str, Damage); 5] = [
        ("truncated", |b| b.truncate(b.len() - 1000)),
        ("bit-flipped payload", |b| {
            let i = b.len() / 2;
            b[i] ^= 0x04
        }),
        ("bit-flipped key", |b| b[30] ^= 0x01),
        ("other format version", |b| b[8..12].copy_from_slice(&99u32.to_le_bytes())),
        ("not a model file", |b| b[0] = b'X'),
    ];
    for (what, damage) in damages {
        let mut bad = good.clone();
        damage(&mut bad);
        std::fs::write(&path, &bad).unwrap();
        let (m, outcome) = cache.modal(&spec).unwrap();
        match &outcome {
            CacheOutcome::Rebuilt { reason, stored, .. } => {
                assert!(stored.is_ok(), "{what}: {stored:?}");
                assert!(!reason.is_empty());
            }
            o => panic!("{what}: expected a rebuild, got {o:?}"),
        }
        assert_eq!(m.to_bytes(), built.to_bytes(), "{what}: the rebuilt model differs");
        // the file was replaced by a good one
        assert_eq!(std::fs::read(&path).unwrap(), good, "{what}: file not restored");
        assert!(cache.modal(&spec).unwrap().1.loaded(), "{what}: not loaded after the rebuild");
    }
    // a file of another catenary under this one's name is refused too
    let mut other = spec.clone();
    other.contact_wire.tension_n += 1.0;
    let other_file = contactline::sim::cache::encode(&ModelCache::key(&other), &built.to_bytes());
    std::fs::write(&path, other_file).unwrap();
    let (_, outcome) = cache.modal(&spec).unwrap();
    assert!(matches!(&outcome, CacheOutcome::Rebuilt { reason, .. } if reason.contains("another model")), "{outcome:?}");
    // no temporary files are left behind
    let names: Vec<String> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_cache_directory_nothing_is_written() {
    let (m, outcome) = ModelCache::disabled().modal(&{
        let mut s = CatenarySpec::benchmark();
        s.discretization.modal_cutoff_hz = 20.0;
        s
    })
    .unwrap();
    assert_eq!(outcome, CacheOutcome::Disabled);
    assert!(m.modes() > 0);
}

#[test]
fn the_study_shares_each_frames_start_between_speeds_bit_for_bit() {
    use contactline::pantograph::FrameParameter;
    use contactline::sim::study::StudySpec;
    let m: Arc<dyn CatenaryModel> = modal();
    let spec = StudySpec { parameters: vec![FrameParameter::L1.into()], ratios: vec![0.05], speeds_kmh: vec![250.0, 300.0], ..StudySpec::default() };
    let rows = spec.run(m.clone(), 2, &|| {}).unwrap();
    let frames = spec.frames(m.as_ref()).unwrap();
    let varied = frames.iter().find(|f| f.ratio == 0.05).unwrap().params;
    for r in &rows {
        let params = if r.ratio == 0.0 { spec.base.frame } else { varied };
        let alone = spec.run_case(params, r.speed_kmh, &m, None).unwrap();
        assert_eq!(r.std_n.unwrap().to_bits(), alone.to_bits(), "{} {} at {} km/h", r.parameter, r.ratio, r.speed_kmh);
    }
}

#[test]
fn recording_only_the_statistics_series_gives_the_same_result() {
    // `contactline run` without --out keeps only what the statistics need; its JSON must be the
    // full recording's (roof force included), on a rigid roof and on a car body
    use contactline::sim::{run, Record, RunOptions};
    let m: Arc<dyn CatenaryModel> = modal();
    for s in [Scenario::default(), Scenario { train_body: Some(Default::default()), ..Scenario::default() }] {
        let pspec = PantographSpec::from_arg(&s.pantograph).unwrap();
        let json = |record| {
            let r = run(&s, RunOptions { pantograph: Some(&pspec), model: Some(m.clone()), record, ..Default::default() }).unwrap();
            let mut v = serde_json::to_value(&r).unwrap();
            for k in ["wall_s", "real_time_factor"] {
                v.as_object_mut().unwrap().remove(k);
            }
            v
        };
        let (all, lean) = (json(Record::All), json(Record::ContactForce));
        assert!(all["pantographs"][0]["roof_force_mean_n"].is_number(), "{all}");
        assert_eq!(lean, all, "train body: {}", s.train_body.is_some());
    }
}

#[test]
fn the_screened_check_and_the_cache_keep_their_bits_on_a_per_span_line_with_a_deviation() {
    // per-site dropper and support data (spans of 48–62 m, one stiffer steady arm) and a random
    // contact-wire deviation: the screen's rows and bounds come from the per-site model
    use contactline::sim::deviation::DeviationSpec;
    use contactline::sim::scenario::CatenarySource;
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/data/benchmark-uneven-spans.json");
    let s = Scenario {
        catenary: Some(CatenarySource::File(file.into())),
        contact_wire_deviation: Some(DeviationSpec::Psd { psd: contactline::sim::montecarlo::default_psd(), seed: 3, stream: 1 }),
        ..Scenario::default()
    };
    let spec = s.catenary_spec().unwrap();
    let dir = temp_dir("per-span");
    let cache = ModelCache::at(&dir);
    let (built, _) = cache.modal(&spec).unwrap();
    let (loaded, outcome) = cache.modal(&spec).unwrap();
    assert!(outcome.loaded(), "{outcome:?}");
    assert_eq!(loaded.to_bytes(), built.to_bytes());
    let full = go(&Scenario { dropper_check: CheckMode::Full, ..s.clone() }, built);
    let screened = go(&Scenario { dropper_check: CheckMode::Screened, ..s }, loaded);
    assert_same_run(&screened, &full, "uneven spans with a deviation, cached model");
    assert!(full.slack_dropper_steps > 1000, "only {} slack-dropper steps", full.slack_dropper_steps);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_bounded_support_uplift_maximum_is_the_plain_fold() {
    // support_uplift_max may skip supports it proves cannot raise the running maximum: it must
    // give the plain fold's bits at every step, for the run's own maximum and for probes just
    // above and below the largest uplift of the step
    use contactline::catenary::CatenaryState;
    let m: Arc<dyn CatenaryModel> = modal();
    let s = Scenario::default();
    let mut c = settled_default(s.start_m);
    let supports: Vec<usize> = (0..m.support_x_m().len()).collect();
    let window = &supports[2..6];
    let (mut fast, mut plain) = (0.0f64, 0.0f64);
    for i in 0..4000 {
        c.step(s.dt_s).unwrap();
        let cat: &mut dyn CatenaryState = c.catenary.as_mut();
        let fold = |cat: &dyn CatenaryState, start: f64| window.iter().fold(start, |a, &j| a.max(cat.support_uplift_at_m(j)));
        let p = fold(cat, plain);
        fast = cat.support_uplift_max(window, fast);
        assert_eq!(fast.to_bits(), p.to_bits(), "step {i}");
        plain = p;
        if i % 7 == 0 {
            let top = fold(cat, f64::NEG_INFINITY);
            for probe in [top, top + 1e-9, top - 1e-9, top + 1e-4, f64::NEG_INFINITY] {
                assert_eq!(cat.support_uplift_max(window, probe).to_bits(), fold(cat, probe).to_bits(), "step {i}, probe {probe}");
            }
        }
    }
}
