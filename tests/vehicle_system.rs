//! The vehicle system's SSD: the committed systems/vehicle.ssd is what the code generates, and it
//! describes the run `contactline run --pantographs 2 --spacing-m 200 --train-body` makes.
use contactline::fmu::system::{committed_vehicle_ssd, packaged_vehicle_ssd, VehicleSystem};
use contactline::sim::scenario::{en50367_mean_force_n, LONG_LINE_STATS_SPANS};
use contactline::sim::Scenario;

#[test]
fn committed_ssd_is_current() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/systems/vehicle.ssd");
    if std::env::var_os("CONTACTLINE_WRITE_MODEL_DESCRIPTIONS").is_some() {
        std::fs::write(path, committed_vehicle_ssd()).unwrap();
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(committed == committed_vehicle_ssd(), "systems/vehicle.ssd differs from the generator: run `cargo run -p fmu-build -- --write-model-descriptions` and commit");
    assert_eq!(committed.replace("source=\"../target/fmu/", "source=\"resources/"), packaged_vehicle_ssd());
}

#[test]
fn the_system_is_the_in_process_two_pantograph_run() {
    let sys = VehicleSystem::default();
    let s = Scenario { pantographs: 2, spacing_m: sys.spacing_m, stats_spans: LONG_LINE_STATS_SPANS, ..Scenario::default() };
    assert_eq!((s.speed_kmh, s.start_m, s.dt_s, s.pantograph.as_str()), (sys.speed_kmh, sys.start_m, sys.step_s, sys.preset.as_str()));
    let spec = s.catenary_spec().unwrap();
    assert_eq!(spec.spans.total_m(), sys.line_m);
    assert_eq!(sys.stats_spans, s.stats_spans);
    let xml = committed_vehicle_ssd();
    // the catenary places the strips' working position for the same uplift, to the last bit
    assert!(xml.contains(&format!("<ssv:Parameter name=\"pantograph_uplift_n\"><ssv:Real value=\"{:?}\"/>", en50367_mean_force_n(300.0))));
    assert!(xml.contains("<ssv:Parameter name=\"start_position_m\"><ssv:Real value=\"205\"/>"));
    assert!(xml.contains("<ssv:Parameter name=\"start_position_m\"><ssv:Real value=\"13\"/>"));
    assert!(xml.contains(&format!("stopTime=\"{:?}\"", sys.steps() as f64 * sys.step_s)));
    assert_eq!(sys.steps(), 10716);
    for c in ["car1", "car2", "pantograph1", "pantograph2", "catenary"] {
        assert!(xml.contains(&format!("<ssd:Component name=\"{c}\"")), "{c}");
    }
    assert_eq!(xml.matches("<ssd:Connection ").count(), 14);
}
