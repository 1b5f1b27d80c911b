//! `contactline cosim`: the Rust co-simulation master. Loads Pantograph.fmu and Catenary.fmu
//! through [`contactline::fmi2_import`] and runs the coupling of `scripts/cosim.py` (fmpy) over the
//! default scenario, with the statistics of `contactline run`.
//!
//! Coupling orders (`--jacobi`):
//! - Gauss–Seidel (default; cosim.py, `contactline run`): per step the pantograph advances under
//!   the contact forces of the last step, then the catenary advances with the strips' new heights,
//!   then the pantograph is rolled back (fmi2SetFMUstate) and advanced again under the mean of
//!   the old and new forces.
//! - Jacobi (libcosim's fixed-step algorithm, `scripts/cosim_libcosim.py`): both advance from the
//!   same communication point with each other's outputs of the last step; the first step sees
//!   the outputs after initialization.
//!
//! `--ns-clock` takes libcosim's clock as well: communication points are whole nanoseconds,
//! each converted to seconds (tᵢ = i·step_ns/10⁹), and the step passed to fmi2DoStep is
//! tᵢ₊₁ − tᵢ, which differs from `--step-s` by an ulp now and then. `--jacobi --ns-clock`
//! reproduces libcosim's run (`scripts/cosim_libcosim.py`) bit for bit.
use anyhow::Context;
use contactline::csv_out::OutDir;
use contactline::fmi2_import::Fmu;
use contactline::sim::Scenario;
use contactline::stats::{lowpass_20hz, window_by_position, ContactStats};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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
    /// Jacobi coupling (libcosim's order) instead of Gauss–Seidel.
    #[arg(long)]
    jacobi: bool,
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

/// The recorded series: one sample per communication step, after it.
#[derive(Default)]
struct Record {
    time_s: Vec<f64>,
    position_m: Vec<f64>,
    strip_force_n: [Vec<f64>; 2],
    total_force_n: Vec<f64>,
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
    let step_ns = (h * 1e9).round();
    if a.ns_clock && (step_ns * 1e-9 - h).abs() > 1e-15 * h {
        anyhow::bail!("--ns-clock: --step-s {h} is not a whole number of nanoseconds");
    }
    // Communication point and step size of step i, s.
    let clock = |i: usize| -> (f64, f64) {
        if a.ns_clock {
            let t = (i as f64 * step_ns) / 1e9;
            (t, ((i + 1) as f64 * step_ns) / 1e9 - t)
        } else {
            (i as f64 * h, h)
        }
    };

    let pan_fmu = Fmu::open(a.fmus.join("Pantograph.fmu")).context("Pantograph FMU")?;
    let cat_fmu = Fmu::open(a.fmus.join("Catenary.fmu")).context("Catenary FMU")?;
    let p_uplift = pan_fmu.vr("uplift_n")?;
    let p_speed = pan_fmu.vr("speed_kmh")?;
    let p_force = pan_fmu.vrs(["strip1_contact_force_n", "strip2_contact_force_n"])?;
    let p_height = pan_fmu.vrs(["strip1_height_m", "strip2_height_m"])?;
    let c_uplift = cat_fmu.vr("pantograph_uplift_n")?;
    let c_speed = cat_fmu.vr("speed_kmh")?;
    let c_start = cat_fmu.vr("start_position_m")?;
    let c_height = cat_fmu.vrs(["strip1_height_m", "strip2_height_m"])?;
    let c_force = cat_fmu.vrs(["strip1_contact_force_n", "strip2_contact_force_n"])?;
    let c_position = cat_fmu.vr("position_m")?;
    let c_uplift_max = cat_fmu.vr("max_support_uplift_m")?;

    // Instances borrow their FMUs: they are freed before the libraries are unloaded.
    let mut pan = pan_fmu.instantiate("pantograph", false)?;
    let mut cat = cat_fmu.instantiate("catenary", false)?;
    pan.setup_experiment(0.0, None)?;
    cat.setup_experiment(0.0, None)?;
    pan.set_real(&[p_uplift], &[uplift])?;
    // the pantograph's uplift follows its speed input (EN 50367, as `contactline run`)
    pan.set_real(&[p_speed], &[a.speed_kmh])?;
    cat.set_real(&[c_uplift], &[uplift])?;
    cat.set_real(&[c_speed], &[a.speed_kmh])?;
    for s in [&mut pan, &mut cat] {
        s.enter_initialization_mode()?;
        s.exit_initialization_mode()?;
    }
    let [start] = cat.get_reals(&[c_start])?;
    if start != x0 {
        anyhow::bail!("the Catenary FMU starts at {start} m, the default scenario at {x0} m");
    }

    let mut rec = Record::default();
    let mut forces = cat.get_reals(&c_force)?;
    let mut heights = pan.get_reals(&p_height)?;
    let t0 = Instant::now();
    for i in 0..steps {
        let (t, hi) = clock(i);
        if a.jacobi {
            pan.set_real(&p_force, &forces)?;
            cat.set_real(&c_height, &heights)?;
            pan.do_step(t, hi)?;
            cat.do_step(t, hi)?;
            heights = pan.get_reals(&p_height)?;
            forces = cat.get_reals(&c_force)?;
        } else {
            // Staggered predictor–corrector, as `contactline run`: predict the strips under the
            // last forces, solve the contact, then redo the pantograph's step under the mean force.
            pan.save_state()?;
            pan.set_real(&p_force, &forces)?;
            pan.do_step(t, hi)?;
            heights = pan.get_reals(&p_height)?;
            cat.set_real(&c_height, &heights)?;
            cat.do_step(t, hi)?;
            let new = cat.get_reals(&c_force)?;
            pan.restore_state()?;
            pan.set_real(&p_force, &[0.5 * (forces[0] + new[0]), 0.5 * (forces[1] + new[1])])?;
            pan.do_step(t, hi)?;
            forces = new;
        }
        let [x] = cat.get_reals(&[c_position])?;
        rec.time_s.push(t + hi);
        rec.position_m.push(x);
        rec.strip_force_n[0].push(forces[0]);
        rec.strip_force_n[1].push(forces[1]);
        rec.total_force_n.push(forces[0] + forces[1]);
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let [uplift_max_m] = cat.get_reals(&[c_uplift_max])?;
    pan.terminate()?;
    cat.terminate()?;
    drop((pan, cat));

    let filtered = lowpass_20hz(&rec.total_force_n, h)?;
    let window = window_by_position(&rec.position_m, xa, xb)?;
    let st = ContactStats::from_filtered(&rec.total_force_n, &filtered, window)?;
    let simulated_s = steps as f64 * h;
    let r = CosimResult {
        master: "contactline cosim",
        coupling: if a.jacobi { "jacobi" } else { "gauss-seidel" },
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
            pan_fmu.path().display(),
            cat_fmu.path().display(),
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
