//! Steps the default scenario's coupled line (multibody head, 300 km/h, dt 1 ms) from a settled
//! state 100 m into the line, `reps` × 4000 steps (the default formulation, fe-modal; a second
//! argument names another: `modal`, `fe`, `fe-components`), and prints µs per step, a checksum of the
//! contact force and the dropper-check counts. For instruction counts that a noisy machine
//! cannot blur, run it under callgrind with only the step collected:
//!
//!     cargo build --release --example step_profile
//!     valgrind --tool=callgrind --toggle-collect='*step_on_roofs*' target/release/examples/step_profile 1
//!
//! (Collected ÷ 4000 = instructions per coupled step.)
use contactline::catenary::{CatenarySpec, CheckMode, Formulation};
use contactline::pantograph::PantographSpec;
use contactline::sim::run::Coupled;
use contactline::sim::{ModelCache, Scenario};

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(5);
    let formulation = std::env::args().nth(2).map_or(Formulation::FeModal, |a| a.parse().expect("a formulation: modal, fe, fe-modal, fe-components"));
    let (model, _) = ModelCache::from_options(None, false).build_model(&CatenarySpec::benchmark(), formulation).expect("the benchmark model");
    let s = Scenario::default();
    let uplift = s.mean_uplift_n();
    let panto = PantographSpec::from_arg(&s.pantograph).expect("the default pantograph").build(uplift).expect("the default pantograph at its uplift");
    let x0 = model.layout().spec.extra_length_m + 100.0;
    let mut c = Coupled::new(model.clone(), panto, uplift, x0, s.speed_kmh / 3.6, s.contact_stiffness_n_per_m);
    if let Some(m) = contactline::catenary::modal::as_modal_mut(c.catenary.as_mut()) {
        m.set_check_mode(CheckMode::Screened);
    }
    c.settle().expect("the equilibrium start");
    let (cat, pan, pos) = (c.catenary.state(), c.pantographs[0].state(), c.position_m);
    let t = std::time::Instant::now();
    let mut sum = 0.0;
    for _ in 0..reps {
        c.catenary.restore(&cat).expect("its own state");
        c.pantographs[0].restore(&pan).expect("its own state");
        c.position_m = pos;
        for _ in 0..4000 {
            c.step(s.dt_s).unwrap();
            sum += c.forces_n().iter().sum::<f64>();
        }
    }
    let us = t.elapsed().as_secs_f64() / (reps * 4000).max(1) as f64 * 1e6;
    println!("{us:.2} µs per step, contact force checksum {sum}, {:?}", contactline::catenary::modal::as_modal(c.catenary.as_ref()).map(|m| m.check_counts()));
}
