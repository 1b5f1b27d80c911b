//! Steps the default scenario's pantograph alone as the coupled loop does, a predictor and a
//! corrector from the same saved state under slightly different contact forces, `n` times
//! (default 200 000), and prints µs per pair: the pantograph's share of a coupled step. For
//! instruction counts, run it under callgrind:
//!
//!     cargo build --release --example pantograph_profile
//!     valgrind --tool=callgrind target/release/examples/pantograph_profile 20000
use contactline::pantograph::{PantographSpec, RoofMotion};
use contactline::sim::Scenario;

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(200_000);
    let s = Scenario::default();
    let uplift = s.mean_uplift_n();
    let mut p = PantographSpec::from_arg(&s.pantograph).expect("the default pantograph").build(uplift).expect("the default pantograph at its uplift");
    let mut saved = Vec::new();
    let mut sum = 0.0;
    let t = std::time::Instant::now();
    for i in 0..n {
        let f = [0.5 * uplift + 30.0 * (i as f64 * 0.01).sin(), 0.5 * uplift];
        p.state_into(&mut saved);
        p.step(s.dt_s, RoofMotion::default(), &f);
        p.restore(&saved).expect("its own state");
        p.step(s.dt_s, RoofMotion::default(), &[f[0] + 1.0, f[1]]);
        sum += p.strip_displacement_m(0);
    }
    let us = t.elapsed().as_secs_f64() / n.max(1) as f64 * 1e6;
    println!("{us:.3} µs per predictor and corrector step, strip displacement checksum {sum}");
}
