//! `contactline compare [run flags]`: the same scenario with the modal and the finite-element
//! catenary, every statistic side by side with the relative difference (EN 50318:2018's
//! comparison between simulation methods). Exit 1 when σ differs by more than `--tolerance`.
use contactline::csv_out::OutDir;
use super::run::{scenario_from, write_outputs, Args as RunArgs};
use contactline::sim::{self, Comparison};
use serde::Serialize;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The flags of `contactline run` (`--catenary-model` is ignored: both are run; `--out DIR`
    /// writes DIR/modal and DIR/fe).
    #[command(flatten)]
    run: RunArgs,
    /// Largest accepted relative difference of σ between the two formulations (0.03 = 3 %).
    #[arg(long, default_value_t = 0.03)]
    tolerance: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    sigma_relative_difference: f64,
    tolerance: f64,
    within_tolerance: bool,
    #[serde(flatten)]
    comparison: &'a Comparison,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.tolerance.is_finite() && a.tolerance >= 0.0, "--tolerance must be zero or positive, got {}", a.tolerance);
    let s = scenario_from(&a.run.scenario)?;
    // the output directories first: an unwritable folder is an error before the runs
    let mut outs = match &a.run.out {
        // `--out` itself first (its last level only), then the two result folders in it
        Some(dir) => Some([(OutDir::create_with(dir, a.run.force)?, OutDir::create_with(dir.join("modal"), a.run.force)?).1, OutDir::create_with(dir.join("fe"), a.run.force)?]),
        None => None,
    };
    let c = sim::compare(&s, &a.run.cache.cache())?;
    if let Some([modal, fe]) = outs.as_mut() {
        write_outputs(modal, &c.modal)?;
        write_outputs(fe, &c.fe)?;
    }
    let rel = c.sigma_relative();
    let ok = rel.abs() <= a.tolerance;
    if a.run.json {
        let r = Report { sigma_relative_difference: rel, tolerance: a.tolerance, within_tolerance: ok, comparison: &c };
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "σ (std of the contact force): modal {:.2} N, fe {:.2} N, {:+.2} % — {} the {:.1} % tolerance",
            c.modal.stats.std_n,
            c.fe.stats.std_n,
            100.0 * rel,
            if ok { "within" } else { "BEYOND" },
            100.0 * a.tolerance
        );
        let m = &c.modal;
        println!("{} pantograph at {} km/h, mean uplift {:.1} N, statistics over spans {}–{} (20 Hz low-pass)", m.pantograph, m.speed_kmh, m.applied_mean_force_n, m.stats_spans[0], m.stats_spans[1]);
        println!("  {:<28} {:>10} {:>10} {:>10} {:>9}", "statistic", "modal", "fe", "fe−modal", "relative");
        for r in &c.rows {
            let rel = r.relative.map_or("—".to_string(), |v| format!("{:+.2} %", 100.0 * v));
            println!("  {:<28} {:>10.2} {:>10.2} {:>+10.2} {:>9}", format!("{} ({})", r.label, r.unit), r.modal, r.fe, r.difference, rel);
        }
        for r in [&c.modal, &c.fe] {
            println!("  {:<5} {:>6} degrees of freedom, {:.1} s simulated in {:.2} s of stepping ({:.1}× real time)", r.catenary_model.name(), r.dofs, r.simulated_s, r.wall_s, r.real_time_factor);
        }
    }
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
