//! Every line file in `data/` with the default formulation (the finite elements reduced to their
//! modes) against the finite elements themselves (`contactline compare`, EN 50318:2018's
//! comparison between simulation methods): σ within 2 %, the actual maximum, minimum and the
//! support uplift within 3 %. Here the two-mass EN 50318:2002 head at 300 km/h on each line; the
//! full matrix (two-mass and multibody pantographs at 250, 300 and 350 km/h) is the ignored
//! test, which writes the table of docs/validation.md ("Every line file").
use contactline::catenary::Formulation;
use contactline::sim::compare::{compare, modal_side, Comparison, EXTREMES};
use contactline::sim::scenario::CatenarySource;
use contactline::sim::{ModelCache, Scenario};

/// The line descriptions in `data/` (the files with spans), sorted.
fn line_files() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/data");
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .filter(|p| std::fs::read_to_string(p).unwrap().contains("\"spans\""))
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    out.sort();
    out
}

fn compared(file: &str, pantograph: &str, speed_kmh: f64) -> Comparison {
    let s = Scenario { pantograph: pantograph.into(), speed_kmh, catenary: Some(CatenarySource::File(file.into())), ..Scenario::default() };
    assert_eq!(modal_side(&s), Formulation::FeModal);
    compare(&s, &ModelCache::disabled()).unwrap_or_else(|e| panic!("{file}: {e}"))
}

fn check(file: &str, pantograph: &str, speed_kmh: f64, c: &Comparison) {
    let sigma = c.sigma_relative();
    assert!(sigma.abs() <= 0.02, "{file}, {pantograph} at {speed_kmh} km/h: σ fe-modal {} N, fe {} N ({:+.2} %)", c.modal.stats.std_n, c.fe.stats.std_n, 100.0 * sigma);
    for r in c.rows.iter().filter(|r| EXTREMES.contains(&r.key)) {
        let rel = r.relative.unwrap_or(0.0);
        assert!(rel.abs() <= 0.03, "{file}, {pantograph} at {speed_kmh} km/h: {} fe-modal {}, fe {} ({:+.2} %)", r.key, r.modal, r.fe, 100.0 * rel);
    }
}

#[test]
fn every_line_file_agrees_with_the_finite_elements() {
    let files = line_files();
    assert!(files.len() >= 5, "line files: {files:?}");
    assert!(files.iter().any(|f| std::fs::read_to_string(f).unwrap().contains("\"stitch_wire\"")), "a stitched line among {files:?}");
    for f in &files {
        let c = compared(f, "en50318-2002", 300.0);
        check(f, "en50318-2002", 300.0, &c);
    }
}

#[test]
#[ignore]
fn every_line_file_table() {
    let mut table = String::from("| line | pantograph | km/h | σ fe-modal, N | σ fe, N | σ | max | min | support uplift |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    let mut failures = Vec::new();
    for f in &line_files() {
        for p in ["en50318-2002", "multibody"] {
            for v in [250.0, 300.0, 350.0] {
                let c = compared(f, p, v);
                let rel = |key: &str| c.rows.iter().find(|r| r.key == key).and_then(|r| r.relative).map_or("—".into(), |x| format!("{:+.2} %", 100.0 * x));
                let name = std::path::Path::new(f).file_name().unwrap().to_string_lossy().into_owned();
                table += &format!(
                    "| {name} | {p} | {v} | {:.2} | {:.2} | {:+.2} % | {} | {} | {} |\n",
                    c.modal.stats.std_n,
                    c.fe.stats.std_n,
                    100.0 * c.sigma_relative(),
                    rel("max_n"),
                    rel("min_n"),
                    rel("uplift_max_mm")
                );
                if let Err(e) = std::panic::catch_unwind(|| check(f, p, v, &c)) {
                    failures.push(e.downcast_ref::<String>().cloned().unwrap_or_default());
                }
            }
        }
    }
    let out = concat!(env!("CARGO_MANIFEST_DIR"), "/target/every-line.md");
    std::fs::write(out, &table).unwrap();
    eprintln!("{table}");
    assert!(failures.is_empty(), "{} cases beyond the tolerances (table in {out})", failures.len());
}
