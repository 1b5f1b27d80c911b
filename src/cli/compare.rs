//! `contactline compare [run flags]`: the same scenario with a modal formulation (`fe-modal` by
//! default, `--catenary-model modal` for the sine series') and the finite-element catenary, every
//! statistic side by side with the relative difference (EN 50318:2018's comparison between
//! simulation methods). Exit 1 when σ differs by more than `--tolerance`, or the maximum, the
//! minimum or the support uplift by more than `--extremes-tolerance-pct`.
use contactline::csv_out::OutDir;
use super::run::{scenario_from, write_outputs, Args as RunArgs};
use contactline::sim::{self, Comparison};
use serde::Serialize;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// The flags of `contactline run` (`--catenary-model`: the modal formulation checked against
    /// the finite elements, `fe-modal` by default; the finite elements run at a quarter of
    /// `--dt-s`, their converged step; `--out DIR` writes DIR/modal and DIR/fe).
    #[command(flatten)]
    run: RunArgs,
    /// Largest accepted relative difference of σ between the two formulations, % (2 = 2 %).
    #[arg(long = "tolerance-pct", visible_alias = "tolerance", default_value_t = 3.0)]
    tolerance_pct: f64,
    /// Largest accepted relative difference of the actual maximum, minimum and the support
    /// uplift, %.
    #[arg(long, default_value_t = 3.0)]
    extremes_tolerance_pct: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    sigma_relative_difference: f64,
    tolerance_pct: f64,
    extremes_relative_difference: f64,
    extremes_worst: &'static str,
    extremes_tolerance_pct: f64,
    within_tolerance: bool,
    #[serde(flatten)]
    comparison: &'a Comparison,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    for (flag, v) in [("--tolerance-pct", a.tolerance_pct), ("--extremes-tolerance-pct", a.extremes_tolerance_pct)] {
        anyhow::ensure!(v.is_finite() && v >= 0.0, "{flag} must be zero or positive, got {v}");
    }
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
    let (worst, ext) = c.extremes_relative();
    let sigma_ok = 100.0 * rel.abs() <= a.tolerance_pct;
    let extremes_ok = 100.0 * ext.abs() <= a.extremes_tolerance_pct;
    let ok = sigma_ok && extremes_ok;
    if a.run.json {
        let r = Report {
            sigma_relative_difference: rel,
            tolerance_pct: a.tolerance_pct,
            extremes_relative_difference: ext,
            extremes_worst: worst,
            extremes_tolerance_pct: a.extremes_tolerance_pct,
            within_tolerance: ok,
            comparison: &c,
        };
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "σ (std of the contact force): {} {:.2} N, fe {:.2} N, {:+.2} % — {} the {:.1} % tolerance",
            c.modal.catenary_model.name(),
            c.modal.stats.std_n,
            c.fe.stats.std_n,
            100.0 * rel,
            if sigma_ok { "within" } else { "BEYOND" },
            a.tolerance_pct
        );
        println!(
            "extremes (max, min, support uplift): largest difference {:+.2} % ({worst}) — {} the {:.1} % tolerance",
            100.0 * ext,
            if extremes_ok { "within" } else { "BEYOND" },
            a.extremes_tolerance_pct
        );
        let m = &c.modal;
        println!("{} pantograph at {} km/h, mean uplift {:.1} N, statistics over spans {}–{} (20 Hz low-pass)", m.pantograph, m.speed_kmh, m.applied_mean_force_n, m.stats_spans[0], m.stats_spans[1]);
        let name = c.modal.catenary_model.name();
        println!("  {:<28} {:>10} {:>10} {:>10} {:>9}", "statistic", name, "fe", format!("fe−{name}"), "relative");
        for r in &c.rows {
            let rel = r.relative.map_or("—".to_string(), |v| format!("{:+.2} %", 100.0 * v));
            println!("  {:<28} {:>10.2} {:>10.2} {:>+10.2} {:>9}", format!("{} ({})", r.label, r.unit), r.modal, r.fe, r.difference, rel);
        }
        for r in [&c.modal, &c.fe] {
            println!("  {:<8} {:>6} degrees of freedom, dt {} s, {:.1} s simulated in {:.2} s of stepping ({:.1}× real time)", r.catenary_model.name(), r.dofs, r.dt_s, r.simulated_s, r.wall_s, r.real_time_factor);
        }
    }
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
