//! The finite elements stepped in their component modes (`fe-components`,
//! `catenary::components`), against the finite elements themselves on the same inputs:
//! - statics: with the residual flexibility the components' static uplift under a force is the
//!   FE's, anywhere, droppers taut or slack (the stitched line included);
//! - linear dynamics: the wire under a moving force, droppers as springs, within 0.5 % (RMS) of
//!   the FE's deflection;
//! - the coupled run: σ of the default scenario within 2 % of the FE's, and the maximum and the
//!   support uplift within 3 %;
//! - the build and the size grow linearly with the line (40 spans, which fe-modal refuses);
//! - in time it converges to the FE: σ within 0.5 % at 0.25 ms (within 2 % at 1 ms);
//! - the screened dropper check gives the full check's bits;
//! - a saved state restores the next step bit for bit;
//! - a model from the model cache runs bit for bit like a freshly built one, and bytes that do
//!   not fit the description are refused.
use contactline::catenary::components;
use contactline::catenary::{CatenaryModel, CatenarySpec, CatenaryState, FeCatenary, FeModel, Formulation, PointForce};
use contactline::sim::{run, RunOptions, Scenario};
use std::sync::Arc;

mod reduced;
use reduced::stitched;

#[test]
fn statics_are_the_fe_statics() {
    for spec in [CatenarySpec::benchmark(), stitched()] {
        reduced::assert_statics_are_the_fe_statics(Arc::new(components::build(&spec).unwrap()), &spec, 4, &[2.0, 7.0, 9.3, 27.5]);
    }
}

#[test]
fn a_moving_force_deflects_the_wire_as_in_the_fe() {
    let spec = CatenarySpec::benchmark();
    let m = Arc::new(components::build(&spec).unwrap());
    let fe = Arc::new(FeModel::new(&spec).unwrap());
    let mut a = m.clone().start();
    let mut b = FeCatenary::new(fe.clone());
    a.set_tension_only(false);
    b.tension_only = false;
    let (h, v, x0) = (1e-3, 300.0 / 3.6, spec.extra_length_m + 55.0);
    let (mut d2, mut r2) = (0.0, 0.0);
    for i in 1..=4000 {
        let f = [PointForce { x_m: x0 + v * h * i as f64, force_n: 150.0 }];
        a.step_with_contacts(h, &f, &[]);
        b.step(h, &f);
        let (ya, yb) = (a.height_m(f[0].x_m), b.height_m(f[0].x_m));
        let y0 = fe.static_height_m(f[0].x_m);
        d2 += (ya - yb) * (ya - yb);
        r2 += (yb - y0) * (yb - y0);
    }
    let rel = (d2 / r2).sqrt();
    assert!(rel < 0.005, "deflection under the force: components − FE {:.3} % (RMS) of the FE's", 100.0 * rel);
}

#[test]
fn the_default_run_agrees_with_the_fe() {
    let with = |f: Formulation| {
        let s = Scenario { catenary_model: f, ..Scenario::default() };
        run(&s, RunOptions::default()).unwrap()
    };
    let (c, f) = (with(Formulation::FeComponents), with(Formulation::Fe));
    let rel = |a: f64, b: f64| (a - b) / b;
    assert!(rel(c.stats.std_n, f.stats.std_n).abs() < 0.02, "σ: components {} N, FE {} N", c.stats.std_n, f.stats.std_n);
    assert!(rel(c.stats.max_n, f.stats.max_n).abs() < 0.03, "max: components {} N, FE {} N", c.stats.max_n, f.stats.max_n);
    assert!(rel(c.uplift_max_mm, f.uplift_max_mm).abs() < 0.03, "uplift: components {} mm, FE {} mm", c.uplift_max_mm, f.uplift_max_mm);
    assert!(c.slack_dropper_steps > 0, "droppers slacken in the run");
}

#[test]
fn the_build_grows_linearly() {
    let sized = |n: usize| {
        let mut spec = CatenarySpec::benchmark();
        spec.spans = contactline::catenary::line::spec::Spans::uniform(n, 55.0);
        spec.discretization.sine_terms_per_wire = 240 * n;
        components::build(&spec).unwrap().dofs()
    };
    let (a, b) = (sized(10), sized(40));
    // the same components per span: four times the spans, four times the unknowns (the end
    // spans and their extra length aside)
    assert!((b as f64 / a as f64 - 4.0).abs() < 0.2, "10 spans: {a} unknowns, 40 spans: {b}");
}

#[test]
fn the_screened_dropper_check_gives_the_full_checks_bits() {
    use contactline::catenary::CheckMode;
    let m: Arc<dyn CatenaryModel> = Arc::new(components::build(&CatenarySpec::benchmark()).unwrap());
    let go = |check: CheckMode| {
        let s = Scenario { catenary_model: Formulation::FeComponents, dropper_check: check, ..Scenario::default() };
        let r = run(&s, RunOptions { model: Some(m.clone()), ..Default::default() }).unwrap();
        (r.slack_dropper_steps, [r.stats.std_n, r.stats.max_n, r.stats.min_n, r.uplift_max_mm].map(f64::to_bits))
    };
    let (screened, full) = (go(CheckMode::Screened), go(CheckMode::Full));
    assert_eq!(screened, full, "screened and full check: slack-dropper steps, σ, max, min, uplift");
    assert!(full.0 > 1000, "droppers slacken in the run: {} slack-dropper steps", full.0);
}

#[test]
fn a_saved_state_restores_the_next_step() {
    let m = Arc::new(components::build(&CatenarySpec::benchmark()).unwrap());
    let mut a = m.clone().start();
    let x = m.layout().spec.extra_length_m + 120.0;
    a.settle(&[PointForce { x_m: x, force_n: 150.0 }], 300.0 / 3.6);
    for i in 0..200 {
        a.step_with_contacts(1e-3, &[PointForce { x_m: x + 0.083 * i as f64, force_n: 150.0 + (i % 7) as f64 }], &[]);
    }
    let saved = a.state();
    let mut b = m.clone().start();
    b.restore(&saved).unwrap();
    let f = [PointForce { x_m: x + 20.0, force_n: 170.0 }];
    a.step_with_contacts(1e-3, &f, &[]);
    b.step_with_contacts(1e-3, &f, &[]);
    assert_eq!(a.state(), b.state());
    assert_eq!(a.height_m(x + 20.0).to_bits(), b.height_m(x + 20.0).to_bits());
    assert!(b.restore(&saved[..saved.len() - 1]).is_err(), "a truncated state is refused");
}

#[test]
fn in_time_it_converges_to_the_fe() {
    // the step's own error (Newmark's on the components' modes) at 1 ms, gone at 0.25 ms
    let with = |f: Formulation, dt_s: f64| {
        let s = Scenario { catenary_model: f, pantograph: "en50318-2002".into(), dt_s, ..Scenario::default() };
        run(&s, RunOptions::default()).unwrap().stats.std_n
    };
    let fe = with(Formulation::Fe, 2.5e-4);
    let (fine, coarse) = (with(Formulation::FeComponents, 2.5e-4), with(Formulation::FeComponents, 1e-3));
    assert!(((fine - fe) / fe).abs() < 0.005, "σ at 0.25 ms: components {fine} N, FE {fe} N");
    assert!(((coarse - fe) / fe).abs() < 0.02, "σ at 1 ms: components {coarse} N, FE at 0.25 ms {fe} N");
    assert!((fine - fe).abs() < (coarse - fe).abs(), "σ nearer the FE's at the shorter step: {fine} and {coarse} N against {fe} N");
}

#[test]
fn a_cached_model_runs_like_a_fresh_one_and_bytes_that_do_not_fit_are_refused() {
    use contactline::sim::{CacheOutcome, ModelCache};
    let dir = std::env::temp_dir().join(format!("contactline-test-components-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = ModelCache::at(&dir);
    let spec = CatenarySpec::benchmark();
    let (built, first) = cache.components(&spec).unwrap();
    assert!(matches!(first, CacheOutcome::Built { stored: Ok(()), .. }), "{first:?}");
    let (loaded, second) = cache.components(&spec).unwrap();
    assert!(second.loaded(), "{second:?}");
    let bytes = built.to_bytes();
    assert_eq!(loaded.to_bytes(), bytes);
    let go = |m: Arc<dyn CatenaryModel>| {
        let s = Scenario { catenary_model: Formulation::FeComponents, ..Scenario::default() };
        let r = run(&s, RunOptions { model: Some(m), ..Default::default() }).unwrap();
        [r.stats.std_n, r.stats.max_n, r.stats.min_n, r.uplift_max_mm].map(f64::to_bits)
    };
    assert_eq!(go(loaded), go(built), "σ, max, min and uplift of the cached and the fresh model");
    // another line's model, cut or padded bytes: errors, never a panic
    let uneven = concat!(env!("CARGO_MANIFEST_DIR"), "/data/benchmark-uneven-spans.json");
    let other = CatenarySpec::from_json_str(&std::fs::read_to_string(uneven).unwrap()).unwrap();
    assert!(components::load(&other, &bytes).is_err(), "the benchmark's model loaded for another line");
    for cut in [0, 8, 100, bytes.len() / 3, bytes.len() / 2, bytes.len() - 8] {
        assert!(components::load(&spec, &bytes[..cut]).is_err(), "{cut} of {} bytes loaded", bytes.len());
    }
    let mut padded = bytes.clone();
    padded.extend_from_slice(&[0; 8]);
    assert!(components::load(&spec, &padded).is_err(), "bytes after the model accepted");
    assert!(components::load(&spec, &bytes).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}
