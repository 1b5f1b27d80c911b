//! `contactline validate`: the EN 50318:2002 check of the two-mass pantograph at 250 and
//! 300 km/h against the acceptance ranges (reference README §3).
//!
//! The 2002 reference catenary's full table is not public. We run a reconstruction from what
//! public models claim for it: 10 spans of 60 m, 9 droppers per span, contact wire 20 kN and
//! 1.35 kg/m, messenger 16 kN and 1.07 kg/m, droppers of about 10⁵ N/m; pre-sag span/1000. The
//! remaining data (bending stiffness, clamps, supports, damping) are the benchmark's.
use contactline::catenary::CatenarySpec;
use contactline::sim::{self, Scenario};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Print the runs' statistics as JSON as well.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    cache: super::CacheArgs,
}

/// The reconstructed EN 50318:2002 reference catenary.
pub fn en50318_2002_reconstruction() -> CatenarySpec {
    let mut s = CatenarySpec::benchmark();
    let span_m = 60.0;
    s.spans = contactline::catenary::line::spec::Spans::uniform(10, span_m);
    let (first, last) = (4.5, 55.5);
    let xs: Vec<f64> = (0..9).map(|i| first + (last - first) * i as f64 / 8.0).collect();
    let sag = span_m / 1000.0;
    s.droppers.presag_m = xs.iter().map(|x| 4.0 * sag * (x - first) * (last - x) / ((last - first) * (last - first))).collect();
    s.droppers.positions_m = xs;
    s.droppers.axial_stiffness_ea_n = 1.0e5; // ≈ 10⁵ N/m for a 1 m dropper
    s.contact_wire.tension_n = 20_000.0;
    s.contact_wire.mass_per_length_kg_per_m = 1.35;
    s.messenger.tension_n = 16_000.0;
    s.messenger.mass_per_length_kg_per_m = 1.07;
    s
}

/// (quantity, unit, value getter, range at 250 km/h, range at 300 km/h)
type Check = (&'static str, &'static str, fn(&contactline::sim::RunResult) -> f64, [f64; 2], [f64; 2]);
const CHECKS: [Check; 8] = [
    ("mean contact force", "N", |r| r.stats.mean_n, [110.0, 120.0], [110.0, 120.0]),
    ("standard deviation", "N", |r| r.stats.std_n, [26.0, 31.0], [32.0, 40.0]),
    ("statistical max (mean + 3σ)", "N", |r| r.stats.stat_max_n, [190.0, 210.0], [210.0, 230.0]),
    ("statistical min (mean − 3σ)", "N", |r| r.stats.stat_min_n, [20.0, 40.0], [-5.0, 20.0]),
    ("actual max", "N", |r| r.stats.max_n, [175.0, 210.0], [190.0, 225.0]),
    ("actual min", "N", |r| r.stats.min_n, [50.0, 75.0], [30.0, 55.0]),
    ("max uplift at support", "mm", |r| r.uplift_max_mm, [48.0, 55.0], [55.0, 65.0]),
    ("loss of contact", "%", |r| r.stats.loss_pct, [0.0, 0.0], [0.0, 0.0]),
];

/// Mean uplift applied: the middle of the standard's range for the mean contact force, N.
pub const VALIDATION_UPLIFT_N: f64 = 115.0;

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    println!("EN 50318:2002 validation, two-mass pantograph (en50318-2002), mean uplift {VALIDATION_UPLIFT_N} N.");
    println!("NOTE: the 2002 reference catenary is not public; this runs a RECONSTRUCTION of it");
    println!("      (10 × 60 m spans, 9 droppers, 20 kN / 16 kN, 1.35 / 1.07 kg/m, droppers ≈ 1e5 N/m; other data from the 2015 benchmark).");
    let spec = en50318_2002_reconstruction();
    let model = a.cache.build(&spec, contactline::catenary::Formulation::Modal)?;
    let mut all_pass = true;
    let mut results = Vec::new();
    for (col, speed) in [250.0, 300.0].into_iter().enumerate() {
        let sc = Scenario {
            speed_kmh: speed,
            pantograph: "en50318-2002".into(),
            catenary: Some(contactline::sim::scenario::CatenarySource::Inline(Box::new(spec.clone()))),
            uplift_n: Some(VALIDATION_UPLIFT_N),
            ..Scenario::default()
        };
        let r = sim::run(&sc, sim::RunOptions { model: Some(model.clone()), ..Default::default() })?;
        println!("\n{speed} km/h");
        for (name, unit, get, r250, r300) in CHECKS {
            let range = if col == 0 { r250 } else { r300 };
            let v = get(&r);
            let ok = v >= range[0] - 1e-9 && v <= range[1] + 1e-9;
            all_pass &= ok;
            println!("  {name:30} {v:9.1} {unit:3}  range {:>6.1} … {:<6.1}  {}", range[0], range[1], if ok { "PASS" } else { "FAIL" });
        }
        results.push(r);
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&results)?);
    }
    println!("\nResult: {}", if all_pass { "all quantities in range (PASS)" } else { "some quantities out of range (FAIL) — on a reconstructed catenary" });
    Ok(if all_pass { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
