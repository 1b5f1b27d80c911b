//! `contactline run`: one or more pantographs under the catenary (on a rigid roof or on car
//! bodies), EN 50317 statistics, CSV and plots.
use anyhow::Context;
use contactline::csv_out::OutDir;
use contactline::plot::{LinePlot, Series as PlotSeries};
use contactline::sim::{self, RunResult, Scenario, ScenarioOverrides};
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
    #[arg(long, help = format!("Pantograph: a preset ({}) or a JSON file.", contactline::pantograph::preset_list()))]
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
    /// Catenary formulation: fe-modal (the finite elements reduced to their modes, default, every
    /// line), modal (the paper's sine series, two uniform wires), fe (the finite elements, the
    /// check) or fe-components (the finite elements in their component modes, span by span:
    /// build and step linear in the length, for long lines).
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
    /// The flags as the library's overrides (one field per flag).
    pub fn overrides(&self) -> ScenarioOverrides {
        ScenarioOverrides {
            from_file: self.scenario.is_some(),
            speed_kmh: self.speed_kmh,
            pantograph: self.pantograph.clone(),
            catenary_file: self.catenary.as_ref().map(|c| c.display().to_string()),
            uplift_n: self.uplift_n,
            dt_s: self.dt_s,
            catenary_model: self.catenary_model,
            start: self.start,
            linear_droppers: self.linear_droppers,
            pantographs: self.pantographs,
            spacing_m: self.spacing_m,
            train_body: self.train_body,
            irregularity_mm: self.irregularity_mm,
            stats_spans: self.stats_spans,
            stats_window_m: self.stats_window_m,
            deviation_csv: self.deviation_csv.as_ref().map(|p| p.display().to_string()),
            deviation_rms_mm: self.deviation_rms_mm,
            deviation_seed: self.deviation_seed,
            deviation_wavelengths_m: self.deviation_wavelengths_m,
            deviation_exponent: self.deviation_exponent,
            dropper_check: self.dropper_check,
        }
    }

    pub fn deviation_rms_mm(&self) -> Option<f64> {
        self.deviation_rms_mm
    }
}

/// The scenario (the file's, else the built-in default) with command-line overrides applied.
pub fn scenario_from(a: &ScenarioArgs) -> anyhow::Result<Scenario> {
    let s = match &a.scenario {
        None => Scenario::default(),
        Some(p) => {
            let text = contactline::limits::read_cli_input(p, "scenario file").map_err(anyhow::Error::msg)?;
            Scenario::from_json_str(&text).map_err(anyhow::Error::msg).with_context(|| format!("in {}", p.display()))?
        }
    };
    a.overrides().apply(s).map_err(anyhow::Error::msg)
}

pub(crate) fn parse_spans(text: &str) -> Result<[usize; 2], String> {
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
    let mut progress = |f: f64| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
    };
    let r = sim::run(s, sim::RunOptions { pantograph: Some(&pspec), model: Some(model), record, progress: Some(&mut progress), ..Default::default() });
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
    print_zones(r);
    println!("  {:.1} s simulated in {:.2} s of stepping: {:.0}× real time ({} catenary, {} degrees of freedom, dt {} s)", r.simulated_s, r.wall_s, r.real_time_factor, r.catenary_model.name(), r.dofs, r.dt_s);
}

/// On a line of tension sections: each pantograph's statistics over the plain spans and the
/// overlaps it ran through, with each wire's largest share.
fn print_zones(r: &RunResult) {
    for p in r.pantographs.iter().filter(|p| !p.zones.is_empty()) {
        println!(" pantograph {} by zone (m from the first support; largest force on each section's wire):", p.pantograph);
        println!("  {:<16} {:>13} {:>8} {:>7} {:>7} {:>7} {:>6}  wires", "zone", "m", "mean N", "σ N", "max N", "min N", "loss %");
        for z in &p.zones {
            let wires: Vec<String> = z.wires.iter().map(|w| format!("{} {:.0} N", w.section, w.max_n)).collect();
            println!(
                "  {:<16} {:>6.0}–{:<6.0} {:>8.1} {:>7.1} {:>7.1} {:>7.1} {:>6.2}  {}",
                z.name,
                z.window_m[0],
                z.window_m[1],
                z.stats.mean_n,
                z.stats.std_n,
                z.stats.max_n,
                z.stats.min_n,
                z.stats.loss_pct,
                wires.join(", ")
            );
        }
    }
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
    // a line of tension sections: each pantograph's force on the contact wire of each section
    // (numbered in the order of `tension_sections`)
    for (k, p) in s.pantographs.iter().enumerate() {
        for (j, f) in p.wire_force_n.iter().enumerate() {
            cols.push((format!("pantograph{}_section{}_force_raw_n", k + 1, j + 1), f));
        }
    }
    let named: Vec<(&str, &[f64])> = cols.iter().map(|(n, c)| (n.as_str(), *c)).collect();
    out.write_csv("run.csv", &named)?;

    let title = format!("Contact force at {} km/h ({}), EN 50317 statistics of the 20 Hz low-pass force", r.speed_kmh, r.pantograph);
    let mut panels = force_panels(r);
    if panels.len() == 1 {
        let p = LinePlot { title, ..panels.remove(0) };
        out.write_with("contact_force.png", |tmp| p.save_png(tmp, (1400, 620)))?;
    } else {
        let n = panels.len();
        let g = contactline::plot::PanelGrid { title, rows: n, cols: 1, panels: panels.into_iter().map(Into::into).collect() };
        out.write_with("contact_force.png", |tmp| g.save_png(tmp, (1400, 60 + 440 * n as u32)))?;
    }
    let u = uplift_plot(r);
    out.write_with("uplift.png", |tmp| u.save_png(tmp, (1400, 900)))?;
    Ok(())
}

/// Points (x, y) of two series, thinned to about 4000 (peaks kept).
fn xy(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
    contactline::plot::decimate(&pts, 4000)
}

/// The statistics window [a, b) in the plot's positions (from the line's start; `window_m`
/// counts from the first support, at `first_support_m`), if it holds the samples of `st`: the
/// same count and mean; else `None` (not drawn).
fn window_in_positions(position: &[f64], filtered: &[f64], window_m: [f64; 2], first_support_m: f64, st: &contactline::stats::ContactStats) -> Option<[f64; 2]> {
    let [a, b] = window_m.map(|x| x + first_support_m);
    let w = contactline::stats::window_by_position(position, a, b).ok()?;
    let mean = filtered[w.clone()].iter().sum::<f64>() / w.len() as f64;
    (w.len() == st.samples && (mean - st.mean_n).abs() <= 1e-9 * st.mean_n.abs().max(1.0)).then_some([a, b])
}

const OVERLAP_COLOUR: (u8, u8, u8) = (221, 236, 221);

/// The overlaps of a line of tension sections as shaded bands (one legend entry).
fn overlap_bands(s: &contactline::sim::Series) -> Vec<contactline::plot::XBand> {
    s.overlaps_m
        .iter()
        .enumerate()
        .map(|(k, (_, a, b))| contactline::plot::XBand { from: *a, to: *b, label: if k == 0 { "overlaps".into() } else { String::new() }, colour: OVERLAP_COLOUR })
        .collect()
}

/// The EN 50317 statistics as rows of a plot's text box.
fn stats_rows(st: &contactline::stats::ContactStats) -> Vec<(String, String)> {
    vec![
        ("mean Fm".into(), format!("{:.1} N", st.mean_n)),
        ("σ".into(), format!("{:.1} N", st.std_n)),
        ("Fm + 3σ".into(), format!("{:.1} N", st.stat_max_n)),
        ("Fm − 3σ".into(), format!("{:.1} N", st.stat_min_n)),
        ("max".into(), format!("{:.1} N", st.max_n)),
        ("min".into(), format!("{:.1} N", st.min_n)),
        ("contact loss".into(), format!("{:.2} %", st.loss_pct)),
    ]
}

const WINDOW_COLOUR: (u8, u8, u8) = (250, 236, 204);

/// Contact force against position, one panel per pantograph (over its own position): raw and
/// 20 Hz low-pass, the supports, its statistics window shaded, mean Fm and Fm ± 3σ, and its
/// statistics in the side box; every panel on the same axes.
fn force_panels(r: &RunResult) -> Vec<LinePlot> {
    use contactline::plot::{HLine, Legend, XBand};
    let s = &r.series;
    let one = s.pantographs.len() <= 1;
    // (title, position, raw, filtered, window, statistics) of each pantograph
    type Each<'a> = (String, &'a [f64], &'a [f64], &'a [f64], [f64; 2], &'a contactline::stats::ContactStats);
    let each: Vec<Each> = if one {
        vec![(String::new(), &s.position_m, &s.total_force_n, &s.filtered_force_n, r.stats_window_m, &r.stats)]
    } else {
        s.pantographs
            .iter()
            .zip(&r.pantographs)
            .map(|(ps, q)| (if q.behind_m > 0.0 { format!("pantograph {} ({} m behind the lead)", q.pantograph, q.behind_m) } else { format!("pantograph {} (the lead)", q.pantograph) }, &ps.position_m[..], &ps.total_force_n[..], &ps.filtered_force_n[..], q.window_m, &q.stats))
            .collect()
    };
    let mut panels: Vec<LinePlot> = each
        .iter()
        .map(|&(ref title, x, raw, filtered, window_m, st)| {
            let mut p = LinePlot::new(title.clone(), "position of the pantograph x (m)", "contact force (N)");
            p.legend = Legend::Side;
            p.series.push(PlotSeries::new("raw", xy(x, raw)).styled((158, 202, 225), 1));
            p.series.push(PlotSeries::new("20 Hz low-pass", xy(x, filtered)).styled((31, 78, 156), 2));
            if let Some(w) = window_in_positions(x, filtered, window_m, s.first_support_m, st) {
                p.bands.push(XBand { from: w[0], to: w[1], label: "statistics window".into(), colour: WINDOW_COLOUR });
            }
            // over the window: the overlaps are where the line changes
            p.bands.extend(overlap_bands(s));
            p.vlines = s.support_x_m.clone();
            p.vlines_label = "supports".into();
            p.hlines.push(HLine { y: st.mean_n, label: "Fm".into(), colour: (0, 0, 0), dashed: false });
            p.hlines.push(HLine { y: st.stat_max_n, label: "Fm + 3σ".into(), colour: (192, 57, 43), dashed: true });
            p.hlines.push(HLine { y: st.stat_min_n, label: "Fm − 3σ".into(), colour: (192, 57, 43), dashed: true });
            p.text_box.push((format!("statistics, {:.0}–{:.0} m", window_m[0], window_m[1]), String::new()));
            p.text_box.extend(stats_rows(st));
            p
        })
        .collect();
    // the same axes in every panel
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in &panels {
        for q in p.series.iter().flat_map(|s| &s.points) {
            (x_lo, x_hi, y_lo, y_hi) = (x_lo.min(q.0), x_hi.max(q.0), y_lo.min(q.1), y_hi.max(q.1));
        }
        for h in &p.hlines {
            (y_lo, y_hi) = (y_lo.min(h.y), y_hi.max(h.y));
        }
    }
    if x_lo < x_hi && y_lo < y_hi {
        let pad = 0.03 * (y_hi - y_lo);
        for p in &mut panels {
            p.x_range = Some(x_lo..x_hi);
            p.y_range = Some(y_lo - pad..y_hi + pad);
        }
    }
    panels
}

/// Uplift of the steady arms against the (lead) pantograph's position: above, each support's
/// uplift from one span before to one span after it (neighbours in alternating colours, the
/// maximum of each marked with its value); below, each support's largest uplift over the run
/// against its position.
fn uplift_plot(r: &RunResult) -> contactline::plot::PanelGrid {
    use contactline::plot::{Dot, Legend, PanelGrid, XBand};
    let s = &r.series;
    let sx = &s.support_x_m;
    let first = |v: &[f64]| v.first().copied().unwrap_or(0.0);
    let last = |v: &[f64]| v.last().copied().unwrap_or(1.0);
    let (lo, hi) = (first(&s.position_m).min(first(sx)), last(&s.position_m).max(last(sx)));
    let x_range = lo - 0.01 * (hi - lo)..hi + 0.01 * (hi - lo);
    let colours = [(31, 119, 180), (214, 39, 40)];
    let panel = |title: &str, x_label: &str, y_label: &str, window: Option<[f64; 2]>| {
        let mut p = LinePlot::new(title, x_label, y_label);
        p.legend = Legend::Side;
        p.vlines = sx.clone();
        p.vlines_label = "supports".into();
        p.x_range = Some(x_range.clone());
        if let Some(w) = window {
            p.bands.push(XBand { from: w[0], to: w[1], label: "statistics window".into(), colour: WINDOW_COLOUR });
        }
        p
    };
    // above, the lead's window in its positions; below, the steady arms of the statistics spans
    // (the last pantograph's window, where `uplift_max_mm` is taken; the same with one)
    let lead = window_in_positions(&s.position_m, &s.filtered_force_n, r.stats_window_m, s.first_support_m, &r.stats);
    let arms = match (s.pantographs.last(), r.pantographs.last()) {
        (Some(ps), Some(q)) if s.pantographs.len() > 1 => window_in_positions(&ps.position_m, &ps.filtered_force_n, q.window_m, s.first_support_m, &q.stats),
        _ => lead,
    };
    let mut near = panel("Uplift of each steady arm while the pantograph passes it (one span either side)", "position of the (lead) pantograph x (m)", "uplift (mm)", lead);
    let mut peaks = panel("Largest uplift of each steady arm over the run", "position of the steady arm x (m)", "largest uplift (mm)", arms);
    let mut top = Vec::new();
    for (k, (&x, up)) in sx.iter().zip(&s.support_uplift_m).enumerate() {
        let before = if k > 0 { x - sx[k - 1] } else { sx.get(1).map_or(50.0, |n| n - x) };
        let after = sx.get(k + 1).map_or(before, |n| n - x);
        let pts: Vec<(f64, f64)> = s.position_m.iter().zip(up).filter(|(p, _)| **p >= x - before && **p <= x + after).map(|(p, u)| (*p, u * 1e3)).collect();
        let c = colours[k % 2];
        if let Some(&(px, pu)) = pts.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
            near.dots.push(Dot { x: px, y: pu, text: format!("{pu:.0}"), colour: c });
        }
        near.series.push(PlotSeries::new("", contactline::plot::decimate(&pts, 1500)).styled(c, 2));
        let m = up.iter().copied().fold(f64::NEG_INFINITY, f64::max) * 1e3;
        if m.is_finite() {
            top.push((x, m));
            peaks.dots.push(Dot { x, y: m, text: format!("{m:.1}"), colour: (31, 78, 156) });
        }
    }
    peaks.series.push(PlotSeries::new("largest uplift", top.clone()).styled((31, 78, 156), 2));
    near.text_box = vec![
        ("one curve per steady arm,".into(), String::new()),
        ("while the pantograph is".into(), String::new()),
        ("within a span of it; dot:".into(), String::new()),
        ("its largest uplift (mm)".into(), String::new()),
    ];
    if let Some(&(x, m)) = top.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
        peaks.text_box.push(("largest".into(), format!("{m:.1} mm at {x:.0} m")));
    }
    peaks.text_box.push(("in the statistics window".into(), String::new()));
    peaks.text_box.push(("(spans' steady arms)".into(), format!("{:.1} mm", r.uplift_max_mm)));
    // one scale of millimetres in both panels (room above for the dots' values)
    let hi = top.iter().map(|t| t.1).fold(0.0f64, f64::max);
    let lo = near.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)).fold(0.0f64, f64::min);
    let pad = 0.06 * (hi - lo).max(1.0);
    near.y_range = Some(lo - pad..hi + 2.0 * pad);
    peaks.y_range = Some(0.0..hi + 2.0 * pad);
    PanelGrid { title: format!("Uplift of the contact wire at the steady arms, {} km/h ({})", r.speed_kmh, r.pantograph), rows: 2, cols: 1, panels: vec![near.into(), peaks.into()] }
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
