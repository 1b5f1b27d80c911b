//! The vehicle system as an SSP 1.0 System Structure Description (SystemStructure.ssd): two
//! car bodies (TrainBody.fmu, one pantograph on each) and one ContactLine.fmu holding the
//! catenary, both pantographs and their contacts, with every connection, the parameter
//! bindings and a default experiment — the system `contactline run --pantographs 2 --spacing-m
//! 200 --train-body` runs in process. The stiff contact stays inside ContactLine; the master
//! couples only the roofs, where the coupling is soft.
//!
//! `fmu-build` packs it as `target/fmu/vehicle.ssp` (the SSD and the two FMUs under
//! `resources/`); `systems/vehicle.ssd` is the same description with the FMUs referenced in
//! `../target/fmu/` (libcosim loads it as it is; a test keeps it current).
//!
//! Connections (k = 1, 2; pantograph k stands on car k, as mount 1 of its TrainBody):
//! - car k `roof1_displacement_m`, `roof1_velocity_m_per_s` → contact line `roofk_displacement_m`,
//!   `roofk_velocity_m_per_s`;
//! - contact line `roofk_force_n` → car k `roof1_force_n`.
//!
//! The speed is a parameter binding of every component's `speed_kmh` input (a master that ramps
//! it sets those inputs). Only parameters that differ from the FMUs' defaults are bound: the
//! contact line's String parameters (pantograph preset, line, start) keep their defaults
//! (multibody; the benchmark line, over 20 spans for two pantographs; the equilibrium start),
//! so that a master that sets no String variables (fmpy's `simulate_ssp`) runs the same system.
use std::fmt::Write as _;

use crate::sim::scenario::{LONG_LINE_SPANS, LONG_LINE_STATS_SPANS};
use crate::vehicle::{track::DEFAULT_STD_M, DEFAULT_PANTOGRAPH_POSITION_M};

/// The vehicle system's data (the defaults are `contactline run`'s for two pantographs).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleSystem {
    pub speed_kmh: f64,
    /// number of pantographs, each on its own car (1–4)
    pub pantographs: usize,
    pub spacing_m: f64,
    /// where the trailing pantograph starts, m (the lead starts `(pantographs − 1)·spacing_m` ahead)
    pub start_m: f64,
    pub step_s: f64,
    /// the contact line's `pantograph` (bound only if not the FMU's default, multibody)
    pub preset: String,
    /// the contact line's `catenary_file` in ContactLine.fmu's resources; empty (default, not
    /// bound): the benchmark over 20 spans, the default line of `contactline run --pantographs 2`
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
            pantographs: 2,
            spacing_m: 200.0,
            start_m: 5.0,
            step_s: 1e-3,
            preset: "multibody".into(),
            catenary_file: String::new(),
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
        self.start_m + (self.pantographs - 1) as f64 * self.spacing_m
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
    S(String),
}

/// The SSD. `fmu_prefix` is prepended to the FMU file names (`resources/` inside the .ssp,
/// `../target/fmu/` beside it).
pub fn vehicle_ssd(sys: &VehicleSystem, fmu_prefix: &str) -> String {
    let lead = sys.lead_start_m();
    let n = sys.pantographs;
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
         description=\"{n} pantographs {} m apart on {n} car bodies under one catenary at {} km/h, the contacts inside ContactLine.fmu (contactline run --pantographs {n} --spacing-m {} --train-body)\">",
        env!("CARGO_PKG_VERSION"),
        num(sys.spacing_m),
        num(sys.speed_kmh),
        num(sys.spacing_m)
    );
    x.push_str("  <ssd:System name=\"vehicle\" description=\"car k carries pantograph k; pantograph 1 leads\">\n    <ssd:Elements>\n");
    let component = |x: &mut String, name: &str, fmu: &str, conns: &[(String, &str)], params: &[(String, P)]| {
        let _ = writeln!(x, "      <ssd:Component name=\"{name}\" type=\"application/x-fmu-sharedlibrary\" source=\"{fmu_prefix}{fmu}.fmu\">");
        x.push_str("        <ssd:Connectors>\n");
        for (c, kind) in conns {
            let _ = writeln!(x, "          <ssd:Connector name=\"{c}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>");
        }
        x.push_str("        </ssd:Connectors>\n");
        x.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
        x.push_str("              <ssv:ParameterSet version=\"1.0\" name=\"initialValues\">\n                <ssv:Parameters>\n");
        for (pname, v) in params {
            let val = match v {
                P::R(r) => format!("<ssv:Real value=\"{}\"/>", num(*r)),
                P::I(i) => format!("<ssv:Integer value=\"{i}\"/>"),
                P::S(s) => format!("<ssv:String value=\"{s}\"/>"),
            };
            let _ = writeln!(x, "                  <ssv:Parameter name=\"{pname}\">{val}</ssv:Parameter>");
        }
        x.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n");
        x.push_str("            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
        x.push_str("      </ssd:Component>\n");
    };
    let s = |v: &str| v.to_string();
    for k in 1..=n {
        let behind = (k - 1) as f64 * sys.spacing_m;
        let centre = lead - behind - sys.pantograph_position_m;
        component(
            &mut x,
            &format!("car{k}"),
            "TrainBody",
            &[(s("roof1_force_n"), "input"), (s("roof1_displacement_m"), "output"), (s("roof1_velocity_m_per_s"), "output")],
            &[
                (s("start_position_m"), P::R(centre)),
                (s("pantograph_count"), P::I(1)),
                (s("pantograph1_position_m"), P::R(sys.pantograph_position_m)),
                (s("irregularity_std_m"), P::R(sys.irregularity_std_m)),
                (s("speed_kmh"), P::R(sys.speed_kmh)),
            ],
        );
    }
    let mut conns = Vec::new();
    for k in 1..=n {
        conns.push((format!("roof{k}_displacement_m"), "input"));
        conns.push((format!("roof{k}_velocity_m_per_s"), "input"));
        conns.push((format!("roof{k}_force_n"), "output"));
    }
    for k in 1..=n {
        conns.push((format!("pantograph{k}_contact_force_n"), "output"));
        conns.push((format!("pantograph{k}_position_m"), "output"));
    }
    let mut params = vec![
        (s("pantograph_count"), P::I(n as i32)),
        (s("spacing_m"), P::R(sys.spacing_m)),
        (s("start_m"), P::R(sys.start_m)),
        (s("speed_kmh"), P::R(sys.speed_kmh)),
    ];
    if sys.preset != "multibody" {
        params.push((s("pantograph"), P::S(sys.preset.clone())));
    }
    if !sys.catenary_file.is_empty() {
        params.push((s("catenary_file"), P::S(sys.catenary_file.clone())));
    }
    component(&mut x, "contact_line", "ContactLine", &conns, &params);
    x.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    let conn = |x: &mut String, a: &str, ac: &str, b: &str, bc: &str| {
        let _ = writeln!(x, "      <ssd:Connection startElement=\"{a}\" startConnector=\"{ac}\" endElement=\"{b}\" endConnector=\"{bc}\"/>");
    };
    for k in 1..=n {
        let car = format!("car{k}");
        conn(&mut x, &car, "roof1_displacement_m", "contact_line", &format!("roof{k}_displacement_m"));
        conn(&mut x, &car, "roof1_velocity_m_per_s", "contact_line", &format!("roof{k}_velocity_m_per_s"));
        conn(&mut x, "contact_line", &format!("roof{k}_force_n"), &car, "roof1_force_n");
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
pub const VEHICLE_FMUS: [&str; 2] = ["TrainBody", "ContactLine"];
