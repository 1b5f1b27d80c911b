//! The vehicle system's SSD (two TrainBody FMUs and one ContactLine FMU): the committed
//! systems/vehicle.ssd is what the code generates, and it describes the run
//! `contactline run --pantographs 2 --spacing-m 200 --train-body` makes.
use contactline::fmu::system::{committed_vehicle_ssd, packaged_vehicle_ssd, VehicleSystem};
use contactline::sim::scenario::LONG_LINE_STATS_SPANS;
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
    assert_eq!((s.speed_kmh, s.start_m, s.dt_s, s.pantograph.as_str(), s.pantographs), (sys.speed_kmh, sys.start_m, sys.step_s, sys.preset.as_str(), sys.pantographs));
    // the contact line's default line for two pantographs is the scenario's
    assert!(sys.catenary_file.is_empty() && s.catenary.is_none());
    let spec = s.catenary_spec().unwrap();
    assert_eq!(spec.spans.total_m(), sys.line_m);
    assert_eq!(sys.stats_spans, s.stats_spans);
    let xml = committed_vehicle_ssd();
    // the car bodies stand where the in-process run puts them; the contact line starts as it does
    assert!(xml.contains("<ssv:Parameter name=\"start_m\"><ssv:Real value=\"5\"/>"));
    assert!(xml.contains("<ssv:Parameter name=\"start_position_m\"><ssv:Real value=\"213\"/>"));
    assert!(xml.contains("<ssv:Parameter name=\"start_position_m\"><ssv:Real value=\"13\"/>"));
    assert!(xml.contains(&format!("stopTime=\"{:?}\"", sys.steps() as f64 * sys.step_s)));
    assert_eq!(sys.steps(), 10716);
    for c in ["car1", "car2", "contact_line"] {
        assert!(xml.contains(&format!("<ssd:Component name=\"{c}\"")), "{c}");
    }
    assert_eq!(xml.matches("<ssd:Component ").count(), 3);
    assert_eq!(xml.matches("<ssd:Connection ").count(), 6);
    // no String bindings: fmpy's simulate_ssp, which sets none, runs the same system
    assert!(!xml.contains("<ssv:String"));
    // every connector the SSD names is a variable of its FMU, of the kind it says
    use contactline::fmi2::{Causality, Fmi2Model};
    use contactline::fmu::{contact_line::ContactLine, train_body::TrainBody};
    let vars = |fmu: &str| if fmu == "ContactLine" { ContactLine::variables() } else { TrainBody::variables() };
    for comp in xml.split("<ssd:Component ").skip(1) {
        let fmu = comp.split("source=\"../target/fmu/").nth(1).unwrap().split(".fmu").next().unwrap();
        let vs = vars(fmu);
        for c in comp.split("<ssd:Connector name=\"").skip(1) {
            let name = c.split('"').next().unwrap();
            let kind = c.split("kind=\"").nth(1).unwrap().split('"').next().unwrap();
            let v = vs.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{fmu} has no {name}"));
            assert_eq!(v.causality, if kind == "input" { Causality::Input } else { Causality::Output }, "{fmu}.{name}");
        }
        for p in comp.split("<ssv:Parameter name=\"").skip(1) {
            let name = p.split('"').next().unwrap();
            assert!(vs.iter().any(|v| v.name == name), "{fmu} has no {name}");
        }
    }
}
