//! `contactline static`: dropper forces and lengths, support forces and the elasticity of the
//! catenary in its static state.
use anyhow::Context;
use contactline::catenary::{elasticity, solve_static, CatenarySpec, Layout};
use serde::Serialize;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Catenary description (JSON); the built-in benchmark catenary when absent.
    #[arg(long)]
    catenary: Option<std::path::PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Dropper {
    span: usize,
    index: usize,
    x_m: f64,
    force_n: f64,
    length_m: f64,
}

#[derive(Serialize)]
struct Support {
    span: usize,
    x_m: f64,
    messenger_force_n: f64,
    steady_arm_force_n: f64,
}

#[derive(Serialize)]
struct Elasticity {
    x_m: f64,
    uplift_mm: f64,
}

#[derive(Serialize)]
struct Report {
    droppers: Vec<Dropper>,
    supports: Vec<Support>,
    elasticity: Vec<Elasticity>,
}

/// Load a catenary description from a file, or the built-in benchmark.
pub fn load_catenary(path: Option<&std::path::Path>) -> anyhow::Result<CatenarySpec> {
    match path {
        None => Ok(CatenarySpec::benchmark()),
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("cannot read catenary file {}", p.display()))?;
            CatenarySpec::from_json_str(&text).with_context(|| format!("in catenary file {}", p.display()))
        }
    }
}

/// Force of the elasticity check, N (upward).
const ELASTICITY_FORCE_N: f64 = 100.0;

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let spec = load_catenary(a.catenary.as_deref())?;
    spec.validate()?;
    let layout = Layout::new(&spec);
    let s = solve_static(&layout);
    let droppers = layout
        .droppers
        .iter()
        .enumerate()
        .map(|(i, d)| Dropper { span: d.span, index: d.index, x_m: d.x_m, force_n: s.dropper_tension_n[i], length_m: s.dropper_length_m[i] })
        .collect();
    let supports = s
        .supports
        .iter()
        .map(|f| Support { span: f.number, x_m: f.x_m, messenger_force_n: f.messenger_n, steady_arm_force_n: f.steady_arm_n })
        .collect();
    let central = layout.span_count().div_ceil(2);
    let xs = elasticity::span_points(&layout, central, 0.5);
    let up = elasticity::elasticity_m(&layout, &s, &xs, ELASTICITY_FORCE_N);
    let el: Vec<Elasticity> = xs.iter().zip(&up).map(|(&x, &u)| Elasticity { x_m: x, uplift_mm: u * 1e3 }).collect();
    let report = Report { droppers, supports, elasticity: el };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    let lengths: Vec<f64> = layout.spans.iter().map(|s| s.length_m).collect();
    let span_text = if lengths.iter().all(|&l| l == lengths[0]) {
        format!("{} spans of {} m", lengths.len(), lengths[0])
    } else {
        format!("{} spans of {:.1}–{:.1} m", lengths.len(), lengths.iter().copied().fold(f64::INFINITY, f64::min), lengths.iter().copied().fold(0.0, f64::max))
    };
    println!("Static state: {span_text} ({:.1} m), {} sine terms per wire", layout.length_m, spec.discretization.sine_terms_per_wire);
    println!("\nDroppers (central span {central})\n span idx      x (m)   force (N)  length (m)");
    for d in report.droppers.iter().filter(|d| d.span == central) {
        println!("{:5} {:4} {:10.2} {:11.2} {:11.4}", d.span, d.index, d.x_m, d.force_n, d.length_m);
    }
    println!("\nSupports\n  no.      x (m)  messenger (N)  steady arm (N)");
    for f in &report.supports {
        println!("{:5} {:10.2} {:14.2} {:15.2}", f.span, f.x_m, f.messenger_force_n, f.steady_arm_force_n);
    }
    let (mid, sup) = (&report.elasticity[report.elasticity.len() / 2], &report.elasticity[0]);
    println!(
        "\nElasticity under {ELASTICITY_FORCE_N} N (span {central}): {:.1} mm at mid-span (x = {:.1} m), {:.1} mm at the support (x = {:.1} m)",
        mid.uplift_mm, mid.x_m, sup.uplift_mm, sup.x_m
    );
    Ok(ExitCode::SUCCESS)
}
