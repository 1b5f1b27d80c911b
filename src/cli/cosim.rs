//! `contactline cosim`: the Rust co-simulation master. Loads Pantograph.fmu and Catenary.fmu
//! through [`contactline::fmi2_import`], wires every output to the input of the same name of the
//! other FMU (as `scripts/cosim.py` does with fmpy) and runs the default scenario, with the
//! statistics of `contactline run`.
//!
//! Start: in initialization mode the values are exchanged `--init-passes` times (3); each
//! exchange is one iteration of the joint static equilibrium (`--start equilibrium`, the FMUs'
//! default), or the FMUs start each in its own static state (`--start at-rest`).
//!
//! Couplings (`--coupling`):
//! - `gauss-seidel` (default): per step the pantograph advances, then the catenary with its new
//!   outputs (`--catenary-first`: the other way round); the Pantograph FMU applies the run's
//!   predictor–corrector itself.
//! - `jacobi` (libcosim's fixed-step algorithm, `scripts/cosim_libcosim.py`; also `--jacobi`):
//!   both advance from the same communication point with each other's outputs of the last step.
//! - `rollback`: the master's predictor–corrector (the pantograph's `coupling` = plain; its
//!   state saved, its step redone under the mean of the old and new forces).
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
    /// The coupling: gauss-seidel, jacobi or rollback.
    #[arg(long, value_enum, default_value_t = Coupling::GaussSeidel)]
    coupling: Coupling,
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

/// How the master couples the two FMUs.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Coupling {
    GaussSeidel,
    Jacobi,
    Rollback,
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
    let coupling = if a.jacobi { Coupling::Jacobi } else { a.coupling };
    let p_force = pan_fmu.vrs(["strip1_contact_force_n", "strip2_contact_force_n"])?;
    let c_start = cat_fmu.vr("start_position_m")?;
    let c_force = cat_fmu.vrs(["strip1_contact_force_n", "strip2_contact_force_n"])?;
    let c_position = cat_fmu.vr("position_m")?;
    let c_uplift_max = cat_fmu.vr("max_support_uplift_m")?;
    let (p2c, c2p) = (pan_fmu.links_to(&cat_fmu), cat_fmu.links_to(&pan_fmu));

    // Instances borrow their FMUs: they are freed before the libraries are unloaded.
    let mut pan = pan_fmu.instantiate("pantograph", false)?;
    let mut cat = cat_fmu.instantiate("catenary", false)?;
    for (s, f) in [(&mut pan, &pan_fmu), (&mut cat, &cat_fmu)] {
        s.setup_experiment(0.0, None)?;
        s.set_string(f.vr("start")?, &a.start)?;
        // the pantograph's uplift follows its speed input (EN 50367, as `contactline run`)
        s.set_real(&[f.vr("speed_kmh")?], &[a.speed_kmh])?;
    }
    if coupling == Coupling::Rollback {
        pan.set_string(pan_fmu.vr("coupling")?, "plain")?;
    }
    for s in [&mut pan, &mut cat] {
        s.enter_initialization_mode()?;
    }
    for _ in 0..a.init_passes {
        if a.init_order == "jacobi" {
            let to_cat = outputs(&pan, &p2c)?;
            let to_pan = outputs(&cat, &c2p)?;
            set_inputs(&mut cat, &p2c, &to_cat)?;
            set_inputs(&mut pan, &c2p, &to_pan)?;
        } else {
            exchange(&pan, &mut cat, &p2c)?;
            exchange(&cat, &mut pan, &c2p)?;
        }
    }
    for s in [&mut pan, &mut cat] {
        s.exit_initialization_mode()?;
    }
    let [start] = cat.get_reals(&[c_start])?;
    if start != x0 {
        anyhow::bail!("the Catenary FMU starts at {start} m, the default scenario at {x0} m");
    }

    let mut rec = Record::default();
    let t0 = Instant::now();
    for i in 0..steps {
        let (t, hi) = clock(i);
        match coupling {
            Coupling::Jacobi => {
                exchange(&pan, &mut cat, &p2c)?;
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
                cat.do_step(t, hi)?;
            }
            Coupling::GaussSeidel if a.catenary_first => {
                exchange(&pan, &mut cat, &p2c)?;
                cat.do_step(t, hi)?;
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
            }
            Coupling::GaussSeidel => {
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
                exchange(&pan, &mut cat, &p2c)?;
                cat.do_step(t, hi)?;
            }
            Coupling::Rollback => {
                // The master's predictor–corrector: predict the strips under the last forces,
                // solve the contact, then redo the pantograph's step under the mean force.
                let old = cat.get_reals(&c_force)?;
                pan.save_state()?;
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
                exchange(&pan, &mut cat, &p2c)?;
                cat.do_step(t, hi)?;
                let new = cat.get_reals(&c_force)?;
                pan.restore_state()?;
                pan.set_real(&p_force, &[0.5 * (old[0] + new[0]), 0.5 * (old[1] + new[1])])?;
                pan.do_step(t, hi)?;
            }
        }
        let [x] = cat.get_reals(&[c_position])?;
        let forces = cat.get_reals(&c_force)?;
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

use contactline::fmi2_import::Instance;

/// Copies the outputs of `from` to the inputs of `to` along `links` (value-reference pairs).
fn exchange(from: &Instance<'_>, to: &mut Instance<'_>, links: &[(u32, u32)]) -> anyhow::Result<()> {
    let values = outputs(from, links)?;
    set_inputs(to, links, &values)
}

/// The values of the outputs of `links` (their first value references) in `from`.
fn outputs(from: &Instance<'_>, links: &[(u32, u32)]) -> anyhow::Result<Vec<f64>> {
    let src: Vec<u32> = links.iter().map(|l| l.0).collect();
    let mut values = vec![0.0; src.len()];
    if !src.is_empty() {
        from.get_real(&src, &mut values)?;
    }
    Ok(values)
}

/// Sets the inputs of `links` (their second value references) in `to`.
fn set_inputs(to: &mut Instance<'_>, links: &[(u32, u32)], values: &[f64]) -> anyhow::Result<()> {
    let dst: Vec<u32> = links.iter().map(|l| l.1).collect();
    if !dst.is_empty() {
        to.set_real(&dst, values)?;
    }
    Ok(())
}
