//! `contactline bench`: what a step of the default scenario costs, and where the time goes.
//!
//! For each formulation (modal; finite elements once built): the model's build time cold (built)
//! and warm (loaded from the model cache), then the default coupled run stepped `--repeat`
//! times (best kept, CPU time of this thread where the platform has it, else wall time): µs per
//! step, real-time factor, and the split — pantograph (predictor and corrector), free modal
//! update, dropper check, implicit solve (contact and slack-dropper unknowns, the solves, the
//! commit), recording (what `contactline run` records: the contact forces and the bounded maximum
//! of the uplift at the statistics window's steady arms; `run --out`'s full series cost more).
//! The modal model runs with the screened dropper check and with the plain full check, which must
//! give the same contact forces (checked: the bench fails otherwise). `--cutoffs-hz` adds the cost of a bare
//! catenary step (one contact at 300 km/h) against the modal cut-off, `--fe-element-lengths-m`
//! against the element length. `--spans N` instead builds the benchmark line over N spans (build
//! time, size, peak memory) and runs the default scenario over it.
use contactline::catenary::modal::{as_modal, as_modal_mut};
use contactline::catenary::{Catenary, CatenaryModel, CatenarySpec, CatenaryState, CheckMode, FeModel, Formulation, ModalModel, PenaltyContact, StepProfile};
use contactline::pantograph::PantographSpec;
use contactline::sim::run::{build_model, supports_within, Coupled};
use contactline::sim::Scenario;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Runs of the default scenario per configuration (the best is reported).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Also time a bare catenary step against these modal cut-offs, Hz (comma-separated).
    #[arg(long = "cutoffs-hz", value_delimiter = ',')]
    cutoffs_hz: Vec<f64>,
    /// Also time a bare finite-element catenary step against these element lengths, m (with
    /// --spans and --catenary-model fe: the long line at each of these element lengths instead).
    #[arg(long = "fe-element-lengths-m", value_delimiter = ',')]
    fe_element_lengths_m: Vec<f64>,
    /// Steps per cut-off or element-length measurement.
    #[arg(long, default_value_t = 4000)]
    steps: usize,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    cache: super::CacheArgs,
    /// Long tension sections instead: build the benchmark line with this many spans at the
    /// benchmark's converged resolution (2400 sine terms per 550 m, the default cut-off), report
    /// build time, size and the process's peak memory, then one coupled run over it.
    #[arg(long)]
    spans: Option<usize>,
    /// With --spans: the formulation to build (modal, default; fe at its default element length;
    /// fe-modal; fe-components).
    #[arg(long = "catenary-model", default_value = "modal")]
    catenary_model: contactline::catenary::Formulation,
}

/// CPU time of the calling thread, s (wall time where the platform does not say).
fn thread_time() -> f64 {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    match cpu_time::ThreadTime::try_now() {
        Ok(t) => t.as_duration().as_secs_f64(),
        Err(_) => START.get_or_init(Instant::now).elapsed().as_secs_f64(),
    }
}

/// One stepping of the default scenario.
#[derive(Clone, Debug, Default, serde::Serialize)]
struct Stepping {
    formulation: &'static str,
    check: &'static str,
    steps: usize,
    us_per_step: f64,
    real_time_factor: f64,
    pantograph_us: f64,
    free_us: Option<f64>,
    check_us: Option<f64>,
    solve_us: Option<f64>,
    /// The catenary's step as a whole, where the formulation does not split it.
    catenary_us: f64,
    recording_us: f64,
    /// Dropper checks per step, the share refined with their own row's bound, the share decided in f64.
    checks_per_step: Option<f64>,
    refined_share: Option<f64>,
    exact_share: Option<f64>,
    /// Half-precision rows of the screening read per step (a pass over all rows reads every dropper's).
    rows_per_step: Option<f64>,
    #[serde(skip)]
    forces: Vec<u64>,
}

#[derive(Debug, Default, serde::Serialize)]
struct FormulationBench {
    formulation: &'static str,
    dofs: usize,
    build_cold_s: Option<f64>,
    load_warm_s: Option<f64>,
    stepping: Vec<Stepping>,
    unavailable: Option<String>,
}

/// The default scenario's coupled run, recording what `contactline run` records; `profiled`:
/// time the parts (wall clock, a few reads per step) instead of the whole (thread CPU time).
fn step_default(model: &Arc<dyn CatenaryModel>, check: CheckMode, profiled: bool) -> anyhow::Result<Stepping> {
    let s = Scenario { dropper_check: check, ..Scenario::default() };
    let uplift = s.mean_uplift_n();
    let panto = PantographSpec::from_arg(&s.pantograph)?.build(uplift)?;
    let layout = model.layout();
    let v = s.speed_kmh / 3.6;
    let x0 = layout.spec.extra_length_m + s.start_m;
    let line_end = layout.span_end_m(layout.span_count()) - 2.0;
    let steps = ((line_end - x0) / (v * s.dt_s)).floor() as usize;
    let mut c = Coupled::new(model.clone(), panto, uplift, x0, v, s.contact_stiffness_n_per_m);
    if let Some(m) = as_modal_mut(c.catenary.as_mut()) {
        m.set_check_mode(check);
    }
    c.settle()?;
    if let Some(m) = as_modal_mut(c.catenary.as_mut()) {
        m.set_profiling(profiled);
    }
    let wall = Instant::now();
    let clock = |p: bool| if p { wall.elapsed().as_secs_f64() } else { thread_time() };
    let counts0 = as_modal(c.catenary.as_ref()).map(|m| m.check_counts());
    let (xa, xb) = s.stats_window_x_m(layout).map_err(anyhow::Error::msg)?;
    let window = supports_within(model.support_x_m(), xa, xb);
    let mut uplift_max = 0.0f64;
    let mut forces = Vec::with_capacity(steps);
    let (mut t_step, mut t_rec) = (0.0, 0.0);
    let t_all = clock(false);
    for _ in 0..steps {
        let t = if profiled { clock(true) } else { 0.0 };
        c.step(s.dt_s).map_err(anyhow::Error::msg)?;
        let t1 = if profiled { clock(true) } else { 0.0 };
        uplift_max = c.catenary.support_uplift_max(&window, uplift_max);
        if profiled {
            t_rec += clock(true) - t1;
            t_step += t1 - t;
        }
        forces.push(c.forces_n().iter().sum::<f64>().to_bits());
    }
    let t_all = clock(false) - t_all;
    std::hint::black_box(uplift_max);
    let n = steps as f64;
    let prof = as_modal(c.catenary.as_ref()).and_then(|m| m.profile()).unwrap_or_default();
    let StepProfile { free_s, check_s, solve_s, .. } = prof;
    let split = prof.steps > 0;
    let cat = if split { free_s + check_s + solve_s } else { 0.0 };
    // Without a split the pantograph's share is not known apart from the catenary's.
    let (pantograph_us, catenary_us) = if split { ((t_step - cat) / n * 1e6, cat / n * 1e6) } else { (0.0, t_step / n * 1e6) };
    let counts = match (counts0, as_modal(c.catenary.as_ref()).map(|m| m.check_counts())) {
        (Some(a), Some(b)) => Some((b.checks - a.checks, b.exact - a.exact, b.refined - a.refined, b.rows - a.rows)),
        _ => None,
    };
    let total = if profiled { t_step + t_rec } else { t_all };
    Ok(Stepping {
        formulation: model.formulation().name(),
        check: check.name(),
        steps,
        us_per_step: total / n * 1e6,
        real_time_factor: n * s.dt_s / total,
        pantograph_us,
        free_us: split.then(|| free_s / n * 1e6),
        check_us: split.then(|| check_s / n * 1e6),
        solve_us: split.then(|| solve_s / n * 1e6),
        catenary_us,
        recording_us: t_rec / n * 1e6,
        checks_per_step: counts.map(|(c, ..)| c as f64 / n),
        refined_share: counts.map(|(c, _, r, _)| r as f64 / c.max(1) as f64),
        exact_share: counts.map(|(c, e, ..)| e as f64 / c.max(1) as f64),
        rows_per_step: counts.map(|(.., rows)| rows as f64 / n),
        forces,
    })
}

/// The best of `repeat` plain runs for the totals, the best profiled one for the split (its
/// shares scaled onto the plain total: the clock reads cost a little themselves).
fn best_of(model: &Arc<dyn CatenaryModel>, check: CheckMode, repeat: usize) -> anyhow::Result<Stepping> {
    let best = |profiled: bool| -> anyhow::Result<Stepping> {
        let mut best: Option<Stepping> = None;
        for _ in 0..repeat.max(1) {
            let r = step_default(model, check, profiled)?;
            if best.as_ref().is_none_or(|b| r.us_per_step < b.us_per_step) {
                best = Some(r);
            }
        }
        Ok(best.expect("at least one run"))
    };
    let plain = best(false)?;
    let prof = best(true)?;
    if prof.forces != plain.forces {
        anyhow::bail!("profiling changed the contact forces");
    }
    let f = plain.us_per_step / prof.us_per_step;
    let scale = |v: Option<f64>| v.map(|x| x * f);
    Ok(Stepping {
        pantograph_us: prof.pantograph_us * f,
        free_us: scale(prof.free_us),
        check_us: scale(prof.check_us),
        solve_us: scale(prof.solve_us),
        catenary_us: prof.catenary_us * f,
        recording_us: prof.recording_us * f,
        ..plain
    })
}

fn bench_formulation(f: Formulation, a: &Args) -> anyhow::Result<FormulationBench> {
    let spec = CatenarySpec::benchmark();
    let mut out = FormulationBench { formulation: f.name(), ..Default::default() };
    let t = Instant::now();
    let model = match build_model(&spec, f) {
        Ok(m) => m,
        Err(e) => {
            out.unavailable = Some(e.to_string());
            return Ok(out);
        }
    };
    out.build_cold_s = Some(t.elapsed().as_secs_f64());
    out.dofs = model.dofs();
    let cache = a.cache.cache();
    let modes = matches!(f, Formulation::Modal | Formulation::FeModal);
    if f != Formulation::Fe && cache.dir().is_some() {
        // make sure the file is there, then time a load
        cache.build_model(&spec, f)?;
        let t = Instant::now();
        let (_, outcome) = cache.build_model(&spec, f)?;
        if outcome.loaded() {
            out.load_warm_s = Some(t.elapsed().as_secs_f64());
        }
    }
    let checks: &[CheckMode] = if modes { &[CheckMode::Screened, CheckMode::Full] } else { &[CheckMode::Screened] };
    for &ch in checks {
        out.stepping.push(best_of(&model, ch, a.repeat)?);
    }
    if out.stepping.len() == 2 && out.stepping[0].forces != out.stepping[1].forces {
        anyhow::bail!("the screened and the full dropper check gave different contact forces");
    }
    Ok(out)
}

fn us(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.2}")).unwrap_or_else(|| "—".into())
}

/// Peak resident memory of this process so far (VmHWM), MiB.
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok()))
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// CPU time of this process (all its threads), s.
fn process_cpu_s() -> f64 {
    // SAFETY: getrusage fills the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return f64::NAN;
    }
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    s(u.ru_utime) + s(u.ru_stime)
}

/// The benchmark over `spans` spans (element length `fe_element_m` for the FE, else the
/// description's): build time (wall and CPU), size, peak memory, then the default scenario run
/// over it: µs per step (wall clock of the stepping, and CPU time of the process over the whole
/// run, its equilibrium start included, per step) and σ.
fn long_section(spans: usize, formulation: contactline::catenary::Formulation, fe_element_m: Option<f64>) -> anyhow::Result<ExitCode> {
    let mut spec = CatenarySpec::benchmark();
    spec.spans = contactline::catenary::line::spec::Spans::uniform(spans, 55.0);
    spec.discretization.sine_terms_per_wire = (2400.0 * spans as f64 / 10.0).round() as usize;
    if let Some(h) = fe_element_m {
        spec.discretization.fe_element_length_m = h;
    }
    let (t, c) = (Instant::now(), process_cpu_s());
    let m = contactline::sim::run::build_model(&spec, formulation)?;
    let (build, build_cpu) = (t.elapsed().as_secs_f64(), process_cpu_s() - c);
    let rss_build = peak_rss_mib();
    let s = contactline::sim::Scenario { stats_spans: [4, spans - 3], ..Default::default() };
    let c = process_cpu_s();
    let r = contactline::sim::run(&s, contactline::sim::RunOptions { model: Some(m.clone()), ..Default::default() })?;
    let run_cpu = process_cpu_s() - c;
    let steps = (r.simulated_s / s.dt_s).round();
    println!(
        "{{\"model\": \"{}\", \"spans\": {spans}, \"length_m\": {}, \"sine_terms_per_wire\": {}, \"fe_element_length_m\": {}, \"dofs\": {}, \"build_s\": {build:.2}, \"build_cpu_s\": {build_cpu:.2}, \"peak_rss_after_build_mib\": {rss_build:.0}, \"peak_rss_mib\": {:.0}, \"run_simulated_s\": {:.2}, \"steps\": {steps}, \"run_wall_s\": {:.2}, \"run_cpu_s\": {run_cpu:.2}, \"us_per_step\": {:.1}, \"cpu_us_per_step\": {:.1}, \"real_time_factor\": {:.1}, \"std_n\": {:.3}, \"mean_n\": {:.3}}}",
        formulation.name(),
        m.layout().length_m,
        spec.discretization.sine_terms_per_wire,
        spec.discretization.fe_element_length_m,
        m.dofs(),
        peak_rss_mib(),
        r.simulated_s,
        r.wall_s,
        r.wall_s / steps * 1e6,
        run_cpu / steps * 1e6,
        r.real_time_factor,
        r.stats.std_n,
        r.stats.mean_n
    );
    Ok(ExitCode::SUCCESS)
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if let Some(n) = a.spans {
        anyhow::ensure!(n >= 8, "--spans: at least 8 spans (statistics over spans 4..n-3)");
        if a.catenary_model == Formulation::Fe && !a.fe_element_lengths_m.is_empty() {
            for &h in &a.fe_element_lengths_m {
                long_section(n, a.catenary_model, Some(h))?;
            }
            return Ok(ExitCode::SUCCESS);
        }
        return long_section(n, a.catenary_model, None);
    }
    let benches: Vec<FormulationBench> = Formulation::ALL.into_iter().map(|f| bench_formulation(f, &a)).collect::<Result<_, _>>()?;
    let mut cutoffs = Vec::new();
    for &fc in &a.cutoffs_hz {
        let mut spec = CatenarySpec::benchmark();
        spec.discretization.modal_cutoff_hz = fc;
        let t = Instant::now();
        let m = Arc::new(ModalModel::new(&spec)?);
        let build = t.elapsed().as_secs_f64();
        let mut c = Catenary::new(m.clone());
        let (dt, v) = (1e-3, 300.0 / 3.6);
        let t = thread_time();
        for i in 0..a.steps {
            let x = 100.0 + v * dt * i as f64;
            c.step_with_contacts(dt, &[], &[PenaltyContact { x_m: x, z_m: m.static_height_m(x) + 0.05, stiffness_n_per_m: 50_000.0 }]);
        }
        let us = (thread_time() - t) / a.steps as f64 * 1e6;
        cutoffs.push(serde_json::json!({"cutoff_hz": fc, "modes": m.modes(), "basis_size": m.basis_size, "build_s": build, "us_per_step": us}));
    }
    let mut fe_sizes = Vec::new();
    for &h in &a.fe_element_lengths_m {
        let mut spec = CatenarySpec::benchmark();
        spec.discretization.fe_element_length_m = h;
        let t = Instant::now();
        let m = Arc::new(FeModel::new(&spec)?);
        let build = t.elapsed().as_secs_f64();
        let mut c = m.clone().start();
        let (dt, v) = (1e-3, 300.0 / 3.6);
        let t = thread_time();
        for i in 0..a.steps {
            let x = 100.0 + v * dt * i as f64;
            c.step_with_contacts(dt, &[], &[PenaltyContact { x_m: x, z_m: m.static_height_m(x) + 0.05, stiffness_n_per_m: 50_000.0 }]);
        }
        let us = (thread_time() - t) / a.steps as f64 * 1e6;
        fe_sizes.push(serde_json::json!({"element_m": h, "nodes": m.mesh.nodes(), "unknowns": m.dofs(), "build_s": build, "us_per_step": us}));
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&serde_json::json!({"default_scenario": benches, "cutoffs": cutoffs, "fe_element_lengths": fe_sizes}))?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("default scenario (multibody pantograph, 300 km/h, dt 1 ms, benchmark catenary): best of {} runs, CPU time of the stepping thread;", a.repeat.max(1));
    println!("the split (µs per step) from the best of {} profiled runs (wall clock per part), scaled to that total", a.repeat.max(1));
    for b in &benches {
        if let Some(why) = &b.unavailable {
            println!("\n{}: not available ({why})", b.formulation);
            continue;
        }
        println!(
            "\n{} ({} dofs): model build cold {:.2} s, warm {}",
            b.formulation,
            b.dofs,
            b.build_cold_s.unwrap_or(f64::NAN),
            b.load_warm_s.map(|s| format!("{s:.3} s (loaded from the model cache)")).unwrap_or_else(|| "— (no cache)".into())
        );
        println!(
            "  {:>9} {:>7} {:>8} {:>7} | {:>10} {:>7} {:>7} {:>7} {:>9} | {:>10} {:>8} {:>8} {:>9}",
            "check", "us/step", "x real", "steps", "pantograph", "free", "check", "solve", "recording", "checks/step", "refined", "in f64", "rows/step"
        );
        for s in &b.stepping {
            println!(
                "  {:>9} {:>7.2} {:>8.0} {:>7} | {:>10.2} {:>7} {:>7} {:>7} {:>9.2} | {:>10} {:>8} {:>8} {:>9}",
                s.check,
                s.us_per_step,
                s.real_time_factor,
                s.steps,
                s.pantograph_us,
                us(s.free_us),
                us(s.check_us),
                us(s.solve_us.or(Some(s.catenary_us))),
                s.recording_us,
                s.checks_per_step.map(|c| format!("{c:.1}")).unwrap_or_else(|| "—".into()),
                s.refined_share.map(|e| format!("{:.2} %", e * 100.0)).unwrap_or_else(|| "—".into()),
                s.exact_share.map(|e| format!("{:.3} %", e * 100.0)).unwrap_or_else(|| "—".into()),
                s.rows_per_step.map(|r| format!("{r:.1}")).unwrap_or_else(|| "—".into()),
            );
        }
        if b.stepping.len() == 2 {
            println!("  screened and full checks: the same contact force at every step (bit for bit)");
        }
    }
    if !cutoffs.is_empty() {
        println!("\nbare catenary step (one penalty contact at 300 km/h, dt = 1 ms) against the modal cut-off");
        println!("{:>10} {:>7} {:>11} {:>9} {:>11} {:>11}", "cutoff_hz", "modes", "basis_size", "build_s", "us_per_step", "x_real_time");
        for c in &cutoffs {
            let us = c["us_per_step"].as_f64().unwrap_or(f64::NAN);
            println!("{:>10} {:>7} {:>11} {:>9.2} {:>11.2} {:>11.0}", c["cutoff_hz"], c["modes"], c["basis_size"], c["build_s"].as_f64().unwrap_or(f64::NAN), us, 1e3 / us);
        }
    }
    if !fe_sizes.is_empty() {
        println!("\nbare finite-element catenary step (one penalty contact at 300 km/h, dt = 1 ms) against the element length");
        println!("{:>10} {:>7} {:>11} {:>9} {:>11} {:>11}", "element_m", "nodes", "unknowns", "build_s", "us_per_step", "x_real_time");
        for c in &fe_sizes {
            let us = c["us_per_step"].as_f64().unwrap_or(f64::NAN);
            println!("{:>10} {:>7} {:>11} {:>9.2} {:>11.2} {:>11.1}", c["element_m"], c["nodes"], c["unknowns"], c["build_s"].as_f64().unwrap_or(f64::NAN), us, 1e3 / us);
        }
    }
    Ok(ExitCode::SUCCESS)
}
