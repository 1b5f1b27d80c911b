//! The vehicle system as an SSP 1.0 System Structure Description (SystemStructure.ssd): two
//! car bodies (TrainBody.fmu, one pantograph on each), two pantographs (Pantograph.fmu) and one
//! catenary serving both (Catenary.fmu), with every connection, the parameter bindings and a
//! default experiment — the system `contactline run --pantographs 2 --spacing-m 200
//! --train-body --start at-rest` runs in process.
//!
//! `fmu-build` packs it as `target/fmu/vehicle.ssp` (the SSD and the three FMUs under
//! `resources/`); `systems/vehicle.ssd` is the same description with the FMUs referenced in
//! `../target/fmu/` (libcosim loads it as it is; a test keeps it current).
//!
//! Connections (k = 1, 2; pantograph k stands on car k):
//! - car k `roof1_displacement_m`, `roof1_velocity_m_per_s` → pantograph k's roof inputs;
//! - pantograph k `roof_force_n` → car k `roof1_force_n`;
//! - pantograph k `strip{1,2}_height_m` → the catenary's strip heights of pantograph k;
//! - the catenary's contact forces of pantograph k → pantograph k `strip{1,2}_contact_force_n`.
//!
//! The speed is a parameter binding of every component's `speed_kmh` input (a master that ramps
//! it sets those inputs).
use std::fmt::Write as _;

use crate::sim::scenario::{en50367_mean_force_n, LONG_LINE_SPANS, LONG_LINE_STATS_SPANS};
use crate::vehicle::{track::DEFAULT_STD_M, DEFAULT_PANTOGRAPH_POSITION_M};

/// The vehicle system's data (the defaults are `contactline run`'s for two pantographs).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSystem {
    pub speed_kmh: f64,
    pub spacing_m: f64,
    /// where the trailing pantograph starts, m (the lead starts `spacing_m` ahead)
    pub start_m: f64,
    pub step_s: f64,
    pub preset: String,
    /// the catenary's JSON file in Catenary.fmu's resources
    pub catenary_file: String,
    /// length of that line, m (the run ends 2 m before its end)
    pub line_m: f64,
    pub span_m: f64,
    pub stats_spans: [usize; 2],
    pub pantograph_position_m: f64,
    pub irregularity_std_m: f64,
}

impl Default for VehicleSystem {
    fn default() -> Self {
        VehicleSystem {
            speed_kmh: 300.0,
            spacing_m: 200.0,
            start_m: 5.0,
            step_s: 1e-3,
            preset: "multibody".into(),
            catenary_file: "benchmark-20-spans.json".into(),
            line_m: LONG_LINE_SPANS as f64 * 55.0,
            span_m: 55.0,
            stats_spans: LONG_LINE_STATS_SPANS,
            pantograph_position_m: DEFAULT_PANTOGRAPH_POSITION_M,
            irregularity_std_m: DEFAULT_STD_M,
        }
    }
}

impl VehicleSystem {
    /// Where the lead pantograph starts, m.
    pub fn lead_start_m(&self) -> f64 {
        self.start_m + self.spacing_m
    }
    /// Number of steps: the lead runs until 2 m before the end of the line (as `contactline run`).
    pub fn steps(&self) -> usize {
        ((self.line_m - 2.0 - self.lead_start_m()) / (self.speed_kmh / 3.6 * self.step_s)).floor() as usize
    }
}

/// A real number as the shortest text that reads back as the same double.
fn num(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

enum P {
    R(f64),
    I(i32),
    B(bool),
    S(String),
}

/// The SSD. `fmu_prefix` is prepended to the FMU file names (`resources/` inside the .ssp,
/// `../target/fmu/` beside it).
pub fn vehicle_ssd(sys: &VehicleSystem, fmu_prefix: &str) -> String {
    let uplift = en50367_mean_force_n(sys.speed_kmh);
    let lead = sys.lead_start_m();
    let stop = sys.steps() as f64 * sys.step_s;
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<ssd:SystemStructureDescription xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\" \
         version=\"1.0\" name=\"vehicle\" generationTool=\"contactline {}\" \
         description=\"Two pantographs {} m apart on two car bodies under one catenary at {} km/h (contactline run --pantographs 2 --spacing-m {} --train-body --start at-rest)\">",
        env!("CARGO_PKG_VERSION"),
        num(sys.spacing_m),
        num(sys.speed_kmh),
        num(sys.spacing_m)
    );
    x.push_str("  <ssd:System name=\"vehicle\" description=\"car k carries pantograph k; pantograph 1 leads\">\n    <ssd:Elements>\n");
    let component = |x: &mut String, name: &str, fmu: &str, conns: &[(&str, &str, &str)], params: &[(&str, P)]| {
        let _ = writeln!(x, "      <ssd:Component name=\"{name}\" type=\"application/x-fmu-sharedlibrary\" source=\"{fmu_prefix}{fmu}.fmu\">");
        x.push_str("        <ssd:Connectors>\n");
        for (c, kind, ty) in conns {
            let _ = writeln!(x, "          <ssd:Connector name=\"{c}\" kind=\"{kind}\"><ssc:{ty}/></ssd:Connector>");
        }
        x.push_str("        </ssd:Connectors>\n");
        x.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
        x.push_str("              <ssv:ParameterSet version=\"1.0\" name=\"initialValues\">\n                <ssv:Parameters>\n");
        for (pname, v) in params {
            let val = match v {
                P::R(r) => format!("<ssv:Real value=\"{}\"/>", num(*r)),
                P::I(i) => format!("<ssv:Integer value=\"{i}\"/>"),
                P::B(b) => format!("<ssv:Boolean value=\"{b}\"/>"),
                P::S(s) => format!("<ssv:String value=\"{s}\"/>"),
            };
            let _ = writeln!(x, "                  <ssv:Parameter name=\"{pname}\">{val}</ssv:Parameter>");
        }
        x.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n");
        x.push_str("            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
        x.push_str("      </ssd:Component>\n");
    };
    for k in 1..=2 {
        let behind = if k == 1 { 0.0 } else { sys.spacing_m };
        let centre = lead - behind - sys.pantograph_position_m;
        component(
            &mut x,
            &format!("car{k}"),
            "TrainBody",
            &[("roof1_force_n", "input", "Real"), ("roof1_displacement_m", "output", "Real"), ("roof1_velocity_m_per_s", "output", "Real")],
            &[
                ("start_position_m", P::R(centre)),
                ("pantograph_count", P::I(1)),
                ("pantograph1_position_m", P::R(sys.pantograph_position_m)),
                ("irregularity_std_m", P::R(sys.irregularity_std_m)),
                ("speed_kmh", P::R(sys.speed_kmh)),
            ],
        );
    }
    for k in 1..=2 {
        component(
            &mut x,
            &format!("pantograph{k}"),
            "Pantograph",
            &[
                ("strip1_contact_force_n", "input", "Real"),
                ("strip2_contact_force_n", "input", "Real"),
                ("roof_displacement_m", "input", "Real"),
                ("roof_velocity_m_per_s", "input", "Real"),
                ("strip1_height_m", "output", "Real"),
                ("strip2_height_m", "output", "Real"),
                ("roof_force_n", "output", "Real"),
            ],
            &[("preset", P::S(sys.preset.clone())), ("aerodynamic_uplift", P::B(true)), ("speed_kmh", P::R(sys.speed_kmh))],
        );
    }
    let cat = |k: u32, what: &str| if k == 1 { what.to_string() } else { format!("pantograph{k}_{what}") };
    let mut cconns: Vec<(String, &str)> = Vec::new();
    for k in 1..=2 {
        for i in 1..=2 {
            cconns.push((cat(k, &format!("strip{i}_height_m")), "input"));
            cconns.push((cat(k, &format!("strip{i}_contact_force_n")), "output"));
        }
        cconns.push((cat(k, "position_m"), "output"));
    }
    let cconns_ref: Vec<(&str, &str, &str)> = cconns.iter().map(|(n, k)| (n.as_str(), *k, "Real")).collect();
    component(
        &mut x,
        "catenary",
        "Catenary",
        &cconns_ref,
        &[
            ("catenary_file", P::S(sys.catenary_file.clone())),
            ("pantograph_count", P::I(2)),
            ("pantograph2_offset_m", P::R(sys.spacing_m)),
            ("start_position_m", P::R(lead)),
            ("pantograph_uplift_n", P::R(uplift)),
            ("speed_kmh", P::R(sys.speed_kmh)),
        ],
    );
    x.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    let conn = |x: &mut String, a: &str, ac: &str, b: &str, bc: &str| {
        let _ = writeln!(x, "      <ssd:Connection startElement=\"{a}\" startConnector=\"{ac}\" endElement=\"{b}\" endConnector=\"{bc}\"/>");
    };
    for k in 1..=2u32 {
        let (car, pan) = (format!("car{k}"), format!("pantograph{k}"));
        conn(&mut x, &car, "roof1_displacement_m", &pan, "roof_displacement_m");
        conn(&mut x, &car, "roof1_velocity_m_per_s", &pan, "roof_velocity_m_per_s");
        conn(&mut x, &pan, "roof_force_n", &car, "roof1_force_n");
        for i in 1..=2 {
            conn(&mut x, &pan, &format!("strip{i}_height_m"), "catenary", &cat(k, &format!("strip{i}_height_m")));
            conn(&mut x, "catenary", &cat(k, &format!("strip{i}_contact_force_n")), &pan, &format!("strip{i}_contact_force_n"));
        }
    }
    x.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    let _ = writeln!(x, "  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{}\">", num(stop));
    x.push_str("    <ssd:Annotations>\n      <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm>\n");
    let _ = writeln!(x, "          <osp:FixedStepAlgorithm baseStepSize=\"{}\"/>", num(sys.step_s));
    x.push_str("        </osp:Algorithm>\n      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n");
    x.push_str("</ssd:SystemStructureDescription>\n");
    x
}

/// The committed `systems/vehicle.ssd`: the default system, FMUs in `../target/fmu/`.
pub fn committed_vehicle_ssd() -> String {
    vehicle_ssd(&VehicleSystem::default(), "../target/fmu/")
}

/// The SSD packed in `target/fmu/vehicle.ssp`: FMUs in the archive's `resources/`.
pub fn packaged_vehicle_ssd() -> String {
    vehicle_ssd(&VehicleSystem::default(), "resources/")
}

/// The FMUs the vehicle system uses (model names).
pub const VEHICLE_FMUS: [&str; 3] = ["TrainBody", "Pantograph", "Catenary"];
