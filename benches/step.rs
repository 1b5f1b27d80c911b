//! Criterion bench of one coupled step of the default scenario (the catenary's step with the
//! screened and with the full dropper check, and the pantograph's predictor and corrector), from
//! a state in mid-run. The modal model comes from the model cache (built on the first run).
use contactline::catenary::{CatenaryModel, CatenarySpec, CheckMode};
use contactline::pantograph::PantographSpec;
use contactline::sim::run::Coupled;
use contactline::sim::{ModelCache, Scenario};
use criterion::{criterion_group, criterion_main, Criterion};
use std::sync::Arc;

fn coupled(model: &Arc<dyn CatenaryModel>, check: CheckMode) -> Coupled {
    let s = Scenario::default();
    let uplift = s.mean_uplift_n();
    let panto = PantographSpec::from_arg(&s.pantograph).unwrap().build(uplift).unwrap();
    let x0 = model.layout().spec.extra_length_m + 200.0;
    let mut c = Coupled::new(model.clone(), panto, uplift, x0, s.speed_kmh / 3.6, s.contact_stiffness_n_per_m);
    contactline::catenary::modal::as_modal_mut(c.catenary.as_mut()).expect("the modal catenary").set_check_mode(check);
    c.settle().unwrap();
    for _ in 0..500 {
        c.step(s.dt_s).unwrap();
    }
    c
}

fn bench(cr: &mut Criterion) {
    let (m, _) = ModelCache::from_options(None, false).modal(&CatenarySpec::benchmark()).unwrap();
    let model: Arc<dyn CatenaryModel> = m;
    for check in [CheckMode::Screened, CheckMode::Full] {
        let start = coupled(&model, check);
        let (cat, panto) = (start.catenary.state(), start.pantographs[0].state());
        let mut c = coupled(&model, check);
        cr.bench_function(&format!("coupled step, {} check", check.name()), |b| {
            let mut n = 0;
            b.iter(|| {
                // stay within a stretch of line: back to the start state every 1000 steps
                if n % 1000 == 0 {
                    c.catenary.restore(&cat).unwrap();
                    c.pantographs[0].restore(&panto).unwrap();
                    c.position_m = start.position_m;
                }
                n += 1;
                c.step(1e-3)
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
