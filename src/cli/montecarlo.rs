//! `contactline montecarlo`: the distribution of σ, F_max, F_min and contact loss over random
//! contact-wire geometry deviations (and optionally tension and dropper-length tolerances).
use super::run::{scenario_from, ScenarioArgs};
use anyhow::Context;
use contactline::csv_out::OutDir;
use contactline::plot::{LinePlot, Panel, PanelGrid, Series};
use contactline::sim::montecarlo::{histogram, summarize, Distribution, MonteCarloSpec, SampleRow, QUANTITIES};
use serde::Serialize;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Number of samples.
    #[arg(long, default_value_t = 16)]
    samples: usize,
    /// Seed: sample i draws its deviation from (seed, stream i).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Index of the first sample (to split a run: samples a..a+n of a larger run are the same rows).
    #[arg(long = "first-sample", default_value_t = 0)]
    first_sample: u64,
    /// Relative tolerance on both wires' tensions (uniform in ±t; 0: none). Each sample then
    /// builds its own catenary model.
    #[arg(long = "tension-tolerance", default_value_t = 0.0)]
    tension_tolerance: f64,
    /// Tolerance on each dropper's length, m (uniform in ±t; 0: none). Each sample then builds
    /// its own catenary model.
    #[arg(long = "dropper-length-tolerance-m", default_value_t = 0.0)]
    dropper_length_tolerance_m: f64,
    /// Threads running samples in parallel (default: the available cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Print one JSON object (seed, PSD, rows, summary) instead of the table.
    #[arg(long)]
    json: bool,
    /// Directory for montecarlo.csv and histograms.png.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The shared catenary model (without tolerances) comes from the model cache.
    #[command(flatten)]
    cache: super::CacheArgs,
}

#[derive(Serialize)]
struct Report<'a> {
    seed: u64,
    first_sample: u64,
    samples: usize,
    psd: &'a contactline::sim::deviation::Psd,
    speed_kmh: f64,
    pantograph: &'a str,
    stats_window_m: [f64; 2],
    tension_tolerance: f64,
    dropper_length_tolerance_m: f64,
    /// One catenary model shared by every sample (no tolerances).
    shared_model: bool,
    rows: &'a [SampleRow],
    summary: serde_json::Map<String, serde_json::Value>,
    build_wall_s: f64,
    samples_wall_s: f64,
    samples_per_wall_s: f64,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if a.scenario.deviation_rms_mm().is_none() && scenario_from(&a.scenario)?.contact_wire_deviation.is_some() {
        anyhow::bail!("montecarlo draws the deviation itself: give its PSD with --deviation-rms-mm (and --deviation-wavelengths-m, --deviation-exponent), not a measured profile");
    }
    let mut scenario = scenario_from(&a.scenario)?;
    scenario.contact_wire_deviation = None;
    let psd = a.scenario.overrides().psd(a.scenario.deviation_rms_mm());
    let mc = MonteCarloSpec {
        scenario: scenario.clone(),
        psd: psd.clone(),
        seed: a.seed,
        first_sample: a.first_sample,
        samples: a.samples,
        tension_tolerance: a.tension_tolerance,
        dropper_length_tolerance_m: a.dropper_length_tolerance_m,
    };
    mc.validate().map_err(anyhow::Error::msg)?;
    let t0 = Instant::now();
    let spec = scenario.catenary_spec().map_err(anyhow::Error::msg)?;
    let model = a.cache.build(&spec, scenario.catenary_model).context("catenary")?;
    let build_wall_s = t0.elapsed().as_secs_f64();
    let bar = std::io::stderr().is_terminal().then(|| indicatif::ProgressBar::new(a.samples as u64));
    let done = AtomicUsize::new(0);
    let t1 = Instant::now();
    let rows = mc
        .run(model.clone(), a.jobs, &|| {
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(b) = &bar {
                b.set_position(n as u64);
            }
        })
        .map_err(anyhow::Error::msg)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let samples_wall_s = t1.elapsed().as_secs_f64();
    let summary = summarize(&rows);
    let (xa, xb) = scenario.stats_window_x_m(model.layout()).map_err(anyhow::Error::msg)?;
    let x0 = model.layout().spec.extra_length_m;
    if let Some(dir) = &a.out {
        write_outputs(dir, &rows, &summary, &scenario)?;
    }
    if a.json {
        let mut map = serde_json::Map::new();
        for (q, d) in &summary {
            map.insert(q.clone(), serde_json::to_value(d)?);
        }
        let report = Report {
            seed: a.seed,
            first_sample: a.first_sample,
            samples: a.samples,
            psd: &psd,
            speed_kmh: scenario.speed_kmh,
            pantograph: &scenario.pantograph,
            stats_window_m: [xa - x0, xb - x0],
            tension_tolerance: a.tension_tolerance,
            dropper_length_tolerance_m: a.dropper_length_tolerance_m,
            shared_model: a.tension_tolerance == 0.0 && a.dropper_length_tolerance_m == 0.0,
            rows: &rows,
            summary: map,
            build_wall_s,
            samples_wall_s,
            samples_per_wall_s: rows.len() as f64 / samples_wall_s.max(1e-12),
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "Monte Carlo: {} samples (seed {}, first sample {}), {} at {} km/h, statistics over {:.1}–{:.1} m; deviation PSD {}",
        rows.len(),
        a.seed,
        a.first_sample,
        scenario.pantograph,
        scenario.speed_kmh,
        xa - x0,
        xb - x0,
        serde_json::to_string(&psd)?
    );
    println!("{:>18} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}", "quantity", "mean", "std", "min", "p5", "p50", "p95", "max");
    for (q, d) in &summary {
        let Distribution { mean, std, min, p5, p50, p95, max, .. } = d;
        println!("{q:>18} {mean:9.3} {std:9.3} {min:9.3} {p5:9.3} {p50:9.3} {p95:9.3} {max:9.3}");
    }
    println!(
        "model built in {build_wall_s:.2} s; {} samples in {samples_wall_s:.2} s ({:.2} samples/s)",
        rows.len(),
        rows.len() as f64 / samples_wall_s.max(1e-12)
    );
    Ok(ExitCode::SUCCESS)
}

fn write_outputs(dir: &std::path::Path, rows: &[SampleRow], summary: &[(String, Distribution)], s: &contactline::sim::Scenario) -> anyhow::Result<()> {
    let mut out = OutDir::create(dir)?;
    let col = |f: &dyn Fn(&SampleRow) -> f64| -> Vec<f64> { rows.iter().map(f).collect() };
    let cols: Vec<(String, Vec<f64>)> = vec![
        ("sample".into(), col(&|r| r.sample as f64)),
        ("deviation_rms_mm".into(), col(&|r| r.deviation_rms_mm)),
        ("mean_n".into(), col(&|r| r.mean_n)),
        ("std_n".into(), col(&|r| r.std_n)),
        ("max_n".into(), col(&|r| r.max_n)),
        ("min_n".into(), col(&|r| r.min_n)),
        ("loss_pct".into(), col(&|r| r.loss_pct)),
        ("uplift_max_mm".into(), col(&|r| r.uplift_max_mm)),
    ];
    let named: Vec<(&str, &[f64])> = cols.iter().map(|(n, c)| (n.as_str(), c.as_slice())).collect();
    out.write_csv("montecarlo.csv", &named)?;
    let labels = [("std_n", "σ (N)"), ("max_n", "F_max (N)"), ("min_n", "F_min (N)"), ("loss_pct", "contact loss (%)")];
    let bins = (rows.len() as f64).sqrt().ceil().clamp(5.0, 40.0) as usize;
    let mut panels: Vec<Panel> = Vec::new();
    for (q, label) in labels {
        let v: Vec<f64> = rows.iter().map(|r| r.quantity(q)).collect();
        let (edges, counts) = histogram(&v, bins);
        let mut pts = vec![(edges[0], 0.0)];
        for (i, &c) in counts.iter().enumerate() {
            pts.push((edges[i], c as f64));
            pts.push((edges[i + 1], c as f64));
        }
        pts.push((edges[bins], 0.0));
        let d = &summary.iter().find(|(n, _)| n == q).expect("summarized").1;
        let mut p = LinePlot::new(format!("{label}: p5 {:.2}, p50 {:.2}, p95 {:.2}", d.p5, d.p50, d.p95), label, "samples");
        p.series.push(Series::new("", pts));
        p.vlines = vec![d.p5, d.p50, d.p95];
        panels.push(p.into());
    }
    let _ = QUANTITIES;
    let grid = PanelGrid { title: format!("Monte Carlo over contact-wire deviation: {} samples, {} km/h, {}", rows.len(), s.speed_kmh, s.pantograph), rows: 2, cols: 2, panels };
    grid.save_png(out.claim("histograms.png")?, (1400, 1000))?;
    Ok(())
}
