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
    /// Long tension sections instead: build the benchmark line with this many spans at the
    /// benchmark's converged resolution (2400 sine terms per 550 m, the default cut-off), report
    /// build time, size and the process's peak memory, then one coupled run over it.
    #[arg(long)]
    spans: Option<usize>,
    /// With --spans: the formulation to build (modal, default, or fe at its default element length).
    #[arg(long = "catenary-model", default_value = "modal")]
    catenary_model: contactline::catenary::Formulation,
}

/// Peak resident memory of this process so far (VmHWM), MiB.
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok()))
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn long_section(spans: usize, formulation: contactline::catenary::Formulation) -> anyhow::Result<ExitCode> {
    let mut spec = CatenarySpec::benchmark();
    spec.spans = contactline::catenary::spec::Spans::uniform(spans, 55.0);
    spec.discretization.sine_terms_per_wire = (2400.0 * spans as f64 / 10.0).round() as usize;
    let t = Instant::now();
    let m = contactline::sim::run::build_model(&spec, formulation)?;
    let build = t.elapsed().as_secs_f64();
    let rss_build = peak_rss_mib();
    let s = contactline::sim::Scenario { stats_spans: [4, spans - 3], ..Default::default() };
    let r = contactline::sim::run(&s, Some(m.clone()), &mut |_| {})?;
    println!(
        "{{\"model\": \"{}\", \"spans\": {spans}, \"length_m\": {}, \"sine_terms_per_wire\": {}, \"dofs\": {}, \"build_s\": {build:.2}, \"peak_rss_after_build_mib\": {rss_build:.0}, \"peak_rss_mib\": {:.0}, \"run_simulated_s\": {:.2}, \"run_wall_s\": {:.2}, \"real_time_factor\": {:.1}, \"std_n\": {:.3}, \"mean_n\": {:.3}}}",
        formulation.name(),
        m.layout().length_m,
        spec.discretization.sine_terms_per_wire,
        m.dofs(),
        peak_rss_mib(),
        r.simulated_s,
        r.wall_s,
        r.real_time_factor,
        r.stats.std_n,
        r.stats.mean_n
    );
    Ok(ExitCode::SUCCESS)
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if let Some(n) = a.spans {
        anyhow::ensure!(n >= 8, "--spans: at least 8 spans (statistics over spans 4..n-3)");
        return long_section(n, a.catenary_model);
    }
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
