//! `contactline bench`: cost of one catenary step (a strip moving at 300 km/h under the default
//! pantograph's force) against the modal resolution and the finite-element size.
use contactline::catenary::{Catenary, CatenaryModel, CatenarySpec, CatenaryState, FeModel, ModalModel, PenaltyContact};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Modal cut-off frequencies to measure, Hz.
    #[arg(long, value_delimiter = ',', default_value = "25,40,60")]
    cutoffs_hz: Vec<f64>,
    /// Finite-element lengths to measure (the FE formulation), m; empty: none.
    #[arg(long = "fe-element-lengths-m", value_delimiter = ',', default_value = "0.5,0.25,0.125")]
    fe_element_lengths_m: Vec<f64>,
    /// Steps per measurement.
    #[arg(long, default_value_t = 4000)]
    steps: usize,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    println!("catenary step, benchmark catenary (10 spans), one penalty contact at 300 km/h, dt = 1 ms");
    println!("{:>10} {:>7} {:>11} {:>9} {:>10} {:>11}", "cutoff_hz", "modes", "basis_size", "build_s", "us_per_step", "x_real_time");
    for &fc in &a.cutoffs_hz {
        let mut spec = CatenarySpec::benchmark();
        spec.discretization.modal_cutoff_hz = fc;
        let t = Instant::now();
        let m = Arc::new(ModalModel::new(&spec)?);
        let build = t.elapsed().as_secs_f64();
        let mut c = Catenary::new(m.clone());
        let (dt, v) = (1e-3, 300.0 / 3.6);
        let t = Instant::now();
        for i in 0..a.steps {
            let x = 100.0 + v * dt * i as f64;
            c.step_with_contacts(dt, &[], &[PenaltyContact { x_m: x, z_m: m.static_height_m(x) + 0.05, stiffness_n_per_m: 50_000.0 }]);
        }
        let us = t.elapsed().as_secs_f64() / a.steps as f64 * 1e6;
        println!("{fc:>10} {:>7} {:>11} {build:>9.2} {us:>10.1} {:>11.0}", m.modes(), m.basis_size, 1e3 / us);
    }
    if !a.fe_element_lengths_m.is_empty() {
        println!("finite elements, the same step");
        println!("{:>10} {:>7} {:>11} {:>9} {:>10} {:>11}", "element_m", "nodes", "unknowns", "build_s", "us_per_step", "x_real_time");
    }
    for &h in &a.fe_element_lengths_m {
        let mut spec = CatenarySpec::benchmark();
        spec.discretization.fe_element_length_m = h;
        let t = Instant::now();
        let m = Arc::new(FeModel::new(&spec)?);
        let build = t.elapsed().as_secs_f64();
        let mut c = m.clone().start();
        let (dt, v) = (1e-3, 300.0 / 3.6);
        let t = Instant::now();
        for i in 0..a.steps {
            let x = 100.0 + v * dt * i as f64;
            c.step_with_contacts(dt, &[], &[PenaltyContact { x_m: x, z_m: m.static_height_m(x) + 0.05, stiffness_n_per_m: 50_000.0 }]);
        }
        let us = t.elapsed().as_secs_f64() / a.steps as f64 * 1e6;
        println!("{h:>10} {:>7} {:>11} {build:>9.2} {us:>10.1} {:>11.1}", m.mesh.nodes(), m.dofs(), 1e3 / us);
    }
    Ok(ExitCode::SUCCESS)
}
