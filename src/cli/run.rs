//! `contactline run`: one or more pantographs under the catenary (on a rigid roof or on car
//! bodies), EN 50317 statistics, CSV and plots.
use anyhow::Context;
use contactline::csv_out::OutDir;
use contactline::plot::{LinePlot, Series as PlotSeries};
use contactline::sim::{self, RunResult, Scenario};
use contactline::stats::lowpass_20hz;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write a CSV of the time series and PNG plots into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Let --out replace files that contactline did not write.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub cache: super::CacheArgs,
}

/// The flags that set up a scenario (shared by `run` and `montecarlo`).
#[derive(clap::Args, Clone)]
pub struct ScenarioArgs {
    /// Scenario file (JSON); the built-in default scenario when absent.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Train speed, km/h.
    #[arg(long = "speed-kmh")]
    speed_kmh: Option<f64>,
    /// Pantograph: a preset (multibody, en50318-2002, benchmark-3mass, dsa380) or a JSON file.
    #[arg(long)]
    pantograph: Option<String>,
    /// Catenary description (JSON file).
    #[arg(long)]
    catenary: Option<PathBuf>,
    /// Mean uplift force, N (default: EN 50367, 70 N + 0.00097·v²).
    #[arg(long = "uplift-n")]
    uplift_n: Option<f64>,
    /// Time step, s.
    #[arg(long = "dt-s")]
    dt_s: Option<f64>,
    /// Catenary formulation: modal (the sine series, default) or fe (finite elements, the check).
    #[arg(long = "catenary-model")]
    catenary_model: Option<contactline::catenary::Formulation>,
    /// Start state: equilibrium (default: pantograph and catenary in their joint static
    /// equilibrium) or at-rest (the strips meet an undeflected wire).
    #[arg(long)]
    start: Option<contactline::sim::scenario::StartState>,
    /// Droppers as linear springs (they also carry compression).
    #[arg(long = "linear-droppers")]
    linear_droppers: bool,
    /// Number of pantographs, one behind the other (1–4). Two or more without a catenary run on
    /// the benchmark over 20 spans, statistics over spans 4–9 unless --stats-spans says otherwise.
    #[arg(long)]
    pantographs: Option<usize>,
    /// Distance between consecutive pantographs, m.
    #[arg(long = "spacing-m")]
    spacing_m: Option<f64>,
    /// Put each pantograph on a car body excited by the track (the defaults of a typical
    /// high-speed car and the built-in track irregularity, 1 mm standard deviation).
    #[arg(long = "train-body")]
    train_body: bool,
    /// Standard deviation of the built-in track irregularity, mm (0: a level track); implies --train-body.
    #[arg(long = "irregularity-mm")]
    irregularity_mm: Option<f64>,
    /// Statistics spans FIRST,LAST (1-based; with several pantographs, the last one's).
    #[arg(long = "stats-spans", value_parser = parse_spans)]
    stats_spans: Option<[usize; 2]>,
    /// Statistics over [A, B) metres from the first support, A,B (instead of spans; with
    /// several pantographs, the last one's window).
    #[arg(long = "stats-window-m", value_parser = parse_pair_m)]
    stats_window_m: Option<[f64; 2]>,
    /// Contact-wire height deviation measured along the line: CSV of x_m, deviation_m.
    #[arg(long = "deviation-csv")]
    deviation_csv: Option<PathBuf>,
    /// Random contact-wire deviation of this RMS, mm (band-limited power-law PSD, see
    /// --deviation-wavelengths-m and --deviation-exponent), drawn with --deviation-seed.
    #[arg(long = "deviation-rms-mm")]
    deviation_rms_mm: Option<f64>,
    /// Seed of the random deviation.
    #[arg(long = "deviation-seed", default_value_t = 0)]
    deviation_seed: u64,
    /// Wavelength band of the random deviation MIN,MAX, m.
    #[arg(long = "deviation-wavelengths-m", value_parser = parse_pair_m)]
    deviation_wavelengths_m: Option<[f64; 2]>,
    /// Exponent n of the random deviation's PSD S ∝ k^−n.
    #[arg(long = "deviation-exponent")]
    deviation_exponent: Option<f64>,
    /// How the droppers' tension is checked: screened (default) or full (f64 every check, the
    /// reference; the results are the same).
    #[arg(long = "dropper-check")]
    dropper_check: Option<contactline::catenary::CheckMode>,
}

impl ScenarioArgs {
    /// The power-law PSD the deviation flags describe (defaults: those of `montecarlo`).
    pub fn psd(&self, rms_mm: Option<f64>) -> contactline::sim::deviation::Psd {
        use contactline::sim::deviation::Psd;
        let Psd::PowerLaw { rms_m, wavelength_min_m, wavelength_max_m, exponent } = contactline::sim::montecarlo::default_psd() else { unreachable!() };
        let w = self.deviation_wavelengths_m.unwrap_or([wavelength_min_m, wavelength_max_m]);
        Psd::PowerLaw {
            rms_m: rms_mm.map_or(rms_m, |r| r * 1e-3),
            wavelength_min_m: w[0],
            wavelength_max_m: w[1],
            exponent: self.deviation_exponent.unwrap_or(exponent),
        }
    }

    pub fn deviation_rms_mm(&self) -> Option<f64> {
        self.deviation_rms_mm
    }
}

/// The scenario with command-line overrides applied.
pub fn scenario_from(a: &ScenarioArgs) -> anyhow::Result<Scenario> {
    let mut s = match &a.scenario {
        None => Scenario::default(),
        Some(p) => {
            let text = contactline::limits::read_cli_input(p, "scenario file").map_err(anyhow::Error::msg)?;
            Scenario::from_json_str(&text).map_err(anyhow::Error::msg).with_context(|| format!("in {}", p.display()))?
        }
    };
    if let Some(v) = a.speed_kmh {
        s.speed_kmh = v;
    }
    if let Some(p) = &a.pantograph {
        s.pantograph = p.clone();
    }
    if let Some(c) = &a.catenary {
        s.catenary = Some(contactline::sim::scenario::CatenarySource::File(c.display().to_string()));
    }
    if let Some(u) = a.uplift_n {
        s.uplift_n = Some(u);
    }
    if let Some(d) = a.dt_s {
        s.dt_s = d;
    }
    if let Some(m) = a.catenary_model {
        s.catenary_model = m;
    }
    if let Some(st) = a.start {
        s.start_state = st;
    }
    if a.linear_droppers {
        s.linear_droppers = true;
    }
    if let Some(n) = a.pantographs {
        s.pantographs = n;
        if n > 1 && a.scenario.is_none() && s.catenary.is_none() && a.stats_spans.is_none() {
            s.stats_spans = contactline::sim::scenario::LONG_LINE_STATS_SPANS;
        }
    }
    if let Some(d) = a.spacing_m {
        s.spacing_m = d;
    }
    // physical bounds, checked before anything runs: a contact-wire deviation or a track
    // irregularity of 1e9 mm made the pantograph state non-finite (and the run panic)
    for (flag, v) in [("--deviation-rms-mm", a.deviation_rms_mm), ("--irregularity-mm", a.irregularity_mm)] {
        if let Some(v) = v {
            anyhow::ensure!(
                v.is_finite() && (0.0..=MAX_RMS_MM).contains(&v),
                "{flag} must be between 0 and {MAX_RMS_MM} mm (a tenth of a metre), got {}",
                contactline::limits::short(v)
            );
        }
    }
    // the random deviation's band and exponent, named by their flags (a 1e-9 m wave asked for
    // 4.4 TB, an exponent of 1e300 gave no deviation at all and 100 % contact loss)
    use contactline::sim::deviation as dev;
    if let Some([lo, hi]) = a.deviation_wavelengths_m {
        dev::check_wavelengths(lo, hi).map_err(|e| anyhow::anyhow!("--deviation-wavelengths-m {},{}: {e}", contactline::limits::short(lo), contactline::limits::short(hi)))?;
    }
    if let Some(n) = a.deviation_exponent {
        dev::check_exponent(n).map_err(|e| anyhow::anyhow!("--deviation-exponent {e}"))?;
    }
    if (a.train_body || a.irregularity_mm.is_some()) && s.train_body.is_none() {
        s.train_body = Some(Default::default());
    }
    if let (Some(mm), Some(tb)) = (a.irregularity_mm, s.train_body.as_mut()) {
        tb.irregularity_std_m = mm * 1e-3;
    }
    if let Some(c) = a.dropper_check {
        s.dropper_check = c;
    }
    if let Some(sp) = a.stats_spans {
        s.stats_spans = sp;
        s.stats_window_m = None;
    }
    if let Some(w) = a.stats_window_m {
        s.stats_window_m = Some(w);
    }
    use contactline::sim::deviation::DeviationSpec;
    match (&a.deviation_csv, a.deviation_rms_mm) {
        (Some(_), Some(_)) => anyhow::bail!("--deviation-csv and --deviation-rms-mm: give one of the two"),
        (Some(p), None) => s.contact_wire_deviation = Some(DeviationSpec::Measured { file: Some(p.display().to_string()), points: None }),
        (None, Some(r)) => s.contact_wire_deviation = Some(DeviationSpec::Psd { psd: a.psd(Some(r)), seed: a.deviation_seed, stream: 0 }),
        (None, None) => {}
    }
    Ok(s)
}

/// Largest RMS contact-wire deviation / track irregularity the CLI accepts, mm: 0.1 m, far
/// beyond real lines (a few mm to a few cm) and well inside the system height.
const MAX_RMS_MM: f64 = contactline::sim::deviation::MAX_RMS_M * 1e3;

fn parse_spans(text: &str) -> Result<[usize; 2], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    match parts[..] {
        [a, b] => Ok([a.parse().map_err(|_| format!("`{a}` is not a span number"))?, b.parse().map_err(|_| format!("`{b}` is not a span number"))?]),
        _ => Err(format!("expected FIRST,LAST, got `{text}`")),
    }
}

fn parse_pair_m(text: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let num = |t: &str| t.parse::<f64>().map_err(|_| format!("`{t}` is not a length in metres"));
    match parts[..] {
        [a, b] => Ok([num(a)?, num(b)?]),
        _ => Err(format!("expected A,B (metres), got `{text}`")),
    }
}

/// Run with a progress bar on a terminal, the catenary's model from `cache`; `record`: which
/// time series to keep (the statistics are the same either way).
pub fn run_with_progress(s: &Scenario, cache: &super::CacheArgs, record: sim::Record) -> anyhow::Result<RunResult> {
    let spec = s.catenary_spec().map_err(anyhow::Error::msg)?;
    let model = cache.build(&spec, s.catenary_model)?;
    let pspec = contactline::pantograph::PantographSpec::from_arg(&s.pantograph)?;
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}%").expect("template"));
        b.set_message(format!("{} km/h", s.speed_kmh));
        b
    });
    let r = sim::run_recording(s, &pspec, Some(model), record, &mut |f| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(r?)
}

/// The EN 50317 statistics, one per line (shared by `run` and `cosim`).
pub fn print_stats(st: &contactline::stats::ContactStats) {
    println!("  mean contact force      {:8.1} N", st.mean_n);
    println!("  standard deviation σ    {:8.1} N", st.std_n);
    println!("  statistical max (m+3σ)  {:8.1} N", st.stat_max_n);
    println!("  statistical min (m−3σ)  {:8.1} N", st.stat_min_n);
    println!("  actual max / min        {:8.1} / {:.1} N", st.max_n, st.min_n);
    println!("  contact loss            {:8.2} %", st.loss_pct);
}

pub fn print_summary(r: &RunResult) {
    let window = format!("{:.1}–{:.1} m", r.stats_window_m[0], r.stats_window_m[1]);
    if r.pantographs.len() > 1 {
        println!(
            "{} × {} pantograph {} m apart at {} km/h{}, mean uplift {:.1} N, statistics over the same time for each (the last over spans {}–{} unless a window in metres was given; 20 Hz low-pass)",
            r.pantographs.len(),
            r.pantograph,
            r.spacing_m.unwrap_or(0.0),
            r.speed_kmh,
            if r.train_body { " on car bodies" } else { "" },
            r.applied_mean_force_n,
            r.stats_spans[0],
            r.stats_spans[1],
        );
        for p in &r.pantographs {
            println!(" pantograph {} ({} m behind the lead, window {:.0}–{:.0} m):", p.pantograph, p.behind_m, p.window_m[0], p.window_m[1]);
            print_stats(&p.stats);
        }
    } else {
        println!(
            "{} pantograph at {} km/h{}, mean uplift {:.1} N, statistics over {window} (spans {}–{} unless a window in metres was given; 20 Hz low-pass)",
            r.pantograph,
            r.speed_kmh,
            if r.train_body { " on a car body" } else { "" },
            r.applied_mean_force_n,
            r.stats_spans[0],
            r.stats_spans[1],
        );
        print_stats(&r.stats);
    }
    println!("  max uplift at supports  {:8.1} mm", r.uplift_max_mm);
    if let Some(d) = &r.deviation {
        let seed = d.seed.map_or(String::new(), |s| format!(", seed {s}, stream {}", d.stream.unwrap_or(0)));
        println!("  contact-wire deviation  {:8.2} mm RMS over the window ({}{seed})", d.rms_mm, d.kind);
    }
    println!("  {:.1} s simulated in {:.2} s of stepping: {:.0}× real time ({} catenary, {} degrees of freedom, dt {} s)", r.simulated_s, r.wall_s, r.real_time_factor, r.catenary_model.name(), r.dofs, r.dt_s);
}

/// CSV of the time series and the two plots.
pub fn write_outputs(out: &mut OutDir, r: &RunResult) -> anyhow::Result<()> {
    let s = &r.series;
    let filtered: Vec<Vec<f64>> = s.strip_force_n.iter().map(|f| lowpass_20hz(f, r.dt_s)).collect::<Result<_, _>>()?;
    let mut cols: Vec<(String, &[f64])> = vec![("time_s".into(), &s.time_s), ("position_m".into(), &s.position_m)];
    for (i, (f, ff)) in s.strip_force_n.iter().zip(&filtered).enumerate() {
        cols.push((format!("strip{}_force_raw_n", i + 1), f));
        cols.push((format!("strip{}_force_filtered_n", i + 1), ff));
    }
    cols.push(("total_force_raw_n".into(), &s.total_force_n));
    cols.push(("total_force_filtered_n".into(), &s.filtered_force_n));
    cols.push(("wire_height_under_head_m".into(), &s.wire_height_m));
    for (x, u) in s.support_x_m.iter().zip(&s.support_uplift_m) {
        cols.push((format!("uplift_support_at_{:.0}_m", x), u));
    }
    // More pantographs, car bodies: their columns after the lead's.
    let more = s.pantographs.len() > 1 || r.train_body;
    if more {
        for (k, p) in s.pantographs.iter().enumerate() {
            let n = k + 1;
            if k > 0 {
                cols.push((format!("pantograph{n}_position_m"), &p.position_m));
                cols.push((format!("pantograph{n}_total_force_raw_n"), &p.total_force_n));
                cols.push((format!("pantograph{n}_total_force_filtered_n"), &p.filtered_force_n));
            }
            if !p.roof_force_n.is_empty() {
                cols.push((format!("pantograph{n}_roof_force_n"), &p.roof_force_n));
            }
            if !p.roof_displacement_m.is_empty() {
                cols.push((format!("pantograph{n}_roof_displacement_m"), &p.roof_displacement_m));
            }
        }
    }
    let named: Vec<(&str, &[f64])> = cols.iter().map(|(n, c)| (n.as_str(), *c)).collect();
    out.write_csv("run.csv", &named)?;

    let every = (s.time_s.len() / 4000).max(1);
    let pick = |y: &[f64]| -> Vec<(f64, f64)> { s.position_m.iter().zip(y).step_by(every).map(|(x, y)| (*x, *y)).collect() };
    let mut p = LinePlot::new(format!("Contact force at {} km/h ({})", r.speed_kmh, r.pantograph), "position x (m)", "contact force (N)");
    if s.pantographs.len() > 1 {
        // each pantograph's filtered force over its own position
        for (k, ps) in s.pantographs.iter().enumerate() {
            let pts = ps.position_m.iter().zip(&ps.filtered_force_n).step_by(every).map(|(x, y)| (*x, *y)).collect();
            p.series.push(PlotSeries::new(format!("pantograph {} (20 Hz low-pass)", k + 1), pts));
        }
    } else {
        p.series.push(PlotSeries::new("raw", pick(&s.total_force_n)));
        p.series.push(PlotSeries::new("20 Hz low-pass", pick(&s.filtered_force_n)));
    }
    p.vlines = s.support_x_m.clone();
    out.write_with("contact_force.png", |tmp| p.save_png(tmp, (1400, 600)))?;

    let mut u = LinePlot::new("Uplift of the contact wire at the steady arms", "time t (s)", "uplift (mm)");
    for (x, up) in s.support_x_m.iter().zip(&s.support_uplift_m) {
        let pts = s.time_s.iter().zip(up).step_by(every).map(|(t, v)| (*t, v * 1e3)).collect();
        u.series.push(PlotSeries::new(format!("support at {x:.0} m"), pts));
    }
    out.write_with("uplift.png", |tmp| u.save_png(tmp, (1400, 600)))?;
    Ok(())
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let s = scenario_from(&a.scenario)?;
    // the output directory first: an unwritable folder or a foreign file in the way is an error
    // before the run, not after it
    let mut out = a.out.as_ref().map(|d| OutDir::create_with(d, a.force)).transpose()?;
    if let Some(out) = out.as_mut() {
        for name in ["run.csv", "contact_force.png", "uplift.png"] {
            out.claim(name)?;
        }
    }
    // the wire height and the uplift series are written only with --out
    let record = if a.out.is_some() { sim::Record::All } else { sim::Record::ContactForce };
    let r = run_with_progress(&s, &a.cache, record)?;
    if let Some(out) = out.as_mut() {
        write_outputs(out, &r)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print_summary(&r);
    }
    Ok(ExitCode::SUCCESS)
}
