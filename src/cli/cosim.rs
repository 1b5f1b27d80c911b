//! `contactline cosim`: the Rust co-simulation master ([`contactline::master::cosim`]) on the
//! default scenario, with the statistics of `contactline run`. The couplings, the start and the
//! nanosecond clock are described there.
use contactline::csv_out::OutDir;
use contactline::master::cosim::{cosimulate, Coupling, InitOrder, Setup};
use contactline::sim::Scenario;
use contactline::stats::{lowpass_20hz, window_by_position, ContactStats};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Directory holding Pantograph.fmu and Catenary.fmu.
    #[arg(long, default_value = "target/fmu")]
    fmus: PathBuf,
    /// Train speed, km/h.
    #[arg(long = "speed-kmh", default_value_t = 300.0)]
    speed_kmh: f64,
    /// Communication step, s.
    #[arg(long = "step-s", default_value_t = 1e-3)]
    step_s: f64,
    /// The coupling: gauss-seidel, jacobi or rollback.
    #[arg(long, default_value = "gauss-seidel", value_parser = Coupling::NAMES)]
    coupling: String,
    /// The same as `--coupling jacobi` (libcosim's order).
    #[arg(long)]
    jacobi: bool,
    /// Gauss–Seidel with the catenary first.
    #[arg(long = "catenary-first")]
    catenary_first: bool,
    /// The FMUs' start: equilibrium or at-rest.
    #[arg(long, default_value = "equilibrium", value_parser = ["equilibrium", "at-rest"])]
    start: String,
    /// Exchanges of values in initialization mode.
    #[arg(long = "init-passes", default_value_t = 3)]
    init_passes: usize,
    /// The order of each exchange in initialization mode: gauss-seidel (the pantograph's outputs
    /// to the catenary, then back) or jacobi (both FMUs' outputs read, then both set: libcosim's
    /// initialization is `--init-order jacobi --init-passes 2`).
    #[arg(long = "init-order", default_value = "gauss-seidel", value_parser = ["gauss-seidel", "jacobi"])]
    init_order: String,
    /// libcosim's clock: communication points in whole nanoseconds, converted to seconds each step.
    #[arg(long = "ns-clock")]
    ns_clock: bool,
    /// Print one JSON object (the keys of scripts/cosim.py --json) instead of the summary.
    #[arg(long)]
    json: bool,
    /// Write cosim.csv (SI headers) into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Let --out replace files that contactline did not write.
    #[arg(long)]
    force: bool,
}

/// The statistics, with the keys of scripts/cosim.py's JSON.
#[derive(Serialize)]
pub struct CosimResult {
    pub master: &'static str,
    pub coupling: &'static str,
    pub start: String,
    pub speed_kmh: f64,
    pub applied_mean_force_n: f64,
    /// mean_n, std_n, stat_max_n, stat_min_n, max_n, min_n, loss_pct, samples.
    #[serde(flatten)]
    pub stats: ContactStats,
    pub uplift_max_mm_whole_line: f64,
    pub simulated_s: f64,
    pub wall_s: f64,
    pub real_time_factor: f64,
    pub dt_s: f64,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if !(a.speed_kmh.is_finite() && a.speed_kmh > 0.0) {
        anyhow::bail!("--speed-kmh must be a positive speed, got {}", a.speed_kmh);
    }
    if !(a.step_s.is_finite() && a.step_s > 0.0 && a.step_s <= contactline::sim::run::MAX_DT_S) {
        anyhow::bail!("--step-s must be in (0, {}] s, got {}", contactline::sim::run::MAX_DT_S, a.step_s);
    }
    // The default scenario's line and statistics window (as `contactline run`).
    let scenario = Scenario { speed_kmh: a.speed_kmh, ..Scenario::default() };
    let spec = scenario.catenary_spec().map_err(anyhow::Error::msg)?;
    let uplift = scenario.mean_uplift_n();
    let layout = contactline::catenary::Layout::new(&spec);
    let [first, last] = scenario.stats_spans;
    let (xa, xb) = scenario.stats_window_x_m(&layout).map_err(anyhow::Error::msg)?;
    let x0 = spec.extra_length_m + scenario.start_m;
    let x_end = layout.span_end_m(layout.span_count()) - 2.0;
    let (h, v) = (a.step_s, a.speed_kmh / 3.6);
    let steps = ((x_end - x0) / (v * h)).floor() as usize;
    let coupling: Coupling = if a.jacobi { Coupling::Jacobi } else { a.coupling.parse().map_err(anyhow::Error::msg)? };
    let setup = Setup {
        fmus: a.fmus.clone(),
        coupling,
        catenary_first: a.catenary_first,
        start: a.start.clone(),
        speed_kmh: a.speed_kmh,
        step_s: h,
        ns_clock: a.ns_clock,
        steps,
        init_passes: a.init_passes,
        init_order: if a.init_order == "jacobi" { InitOrder::Jacobi } else { InitOrder::GaussSeidel },
        start_position_m: x0,
    };
    let rec = cosimulate(&setup)?;
    let wall_s = rec.wall_s;
    let uplift_max_m = rec.uplift_max_m;

    let filtered = lowpass_20hz(&rec.total_force_n, h)?;
    let window = window_by_position(&rec.position_m, xa, xb)?;
    let st = ContactStats::from_filtered(&rec.total_force_n, &filtered, window)?;
    let simulated_s = steps as f64 * h;
    let r = CosimResult {
        master: "contactline cosim",
        coupling: match coupling {
            Coupling::Jacobi => "jacobi",
            Coupling::GaussSeidel if a.catenary_first => "gauss-seidel (catenary first)",
            Coupling::GaussSeidel => "gauss-seidel",
            Coupling::Rollback => "rollback",
        },
        start: a.start.clone(),
        speed_kmh: a.speed_kmh,
        applied_mean_force_n: uplift,
        stats: st,
        uplift_max_mm_whole_line: uplift_max_m * 1e3,
        simulated_s,
        wall_s,
        real_time_factor: simulated_s / wall_s.max(1e-12),
        dt_s: h,
    };
    if let Some(dir) = &a.out {
        let mut out = OutDir::create_with(dir, a.force)?;
        out.write_csv(
            "cosim.csv",
            &[
                ("time_s", &rec.time_s),
                ("position_m", &rec.position_m),
                ("strip1_force_raw_n", &rec.strip_force_n[0]),
                ("strip2_force_raw_n", &rec.strip_force_n[1]),
                ("total_force_raw_n", &rec.total_force_n),
                ("total_force_filtered_n", &filtered),
            ],
        )?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "Rust co-simulation master ({} coupling) of {} and {} at {} km/h, step {} s, mean uplift {:.1} N, statistics over spans {first}–{last} (20 Hz low-pass)",
            r.coupling,
            rec.pantograph_fmu.display(),
            rec.catenary_fmu.display(),
            r.speed_kmh,
            h,
            uplift
        );
        super::run::print_stats(&r.stats);
        println!("  max uplift at supports  {:8.1} mm (whole line)", r.uplift_max_mm_whole_line);
        println!("  {:.1} s simulated in {:.2} s of stepping: {:.0}× real time", r.simulated_s, r.wall_s, r.real_time_factor);
    }
    Ok(ExitCode::SUCCESS)
}
