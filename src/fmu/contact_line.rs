//! The ContactLine FMU adapter: variable table + mapping to the coupled run
//! ([`crate::sim::run::Coupled`]): the catenary, 1–4 pantographs and their penalty contacts
//! inside one FMU, so that the stiff contact never crosses a master. Its interface is the roof,
//! where the coupling is soft (the car body's bounce and pitch are slow against the contact).
//!
//! Each communication step is one step of the in-process run's staggered predictor–corrector
//! ([`Coupled::step_on_roofs`], the body of [`Coupled::step`]): the pantographs step on the
//! roof motion of the inputs, the catenary solves all contacts implicitly, the pantographs redo
//! their step under the mean of the old and new contact forces. With the roof inputs left at 0
//! (a rigid roof at rest) the FMU is `contactline run` with the same parameters, step for step
//! and bit for bit; connected to car bodies (TrainBody.fmu) by a master that steps the cars
//! first it is `contactline run --train-body`.
//!
//! The run is set up as [`crate::sim::run::run`] sets up a [`crate::sim::Scenario`]:
//! - the pantographs are `pantograph_count` of `pantograph` (a preset, or a JSON file, looked up
//!   like `catenary_file`), pantograph k `(k − 1)·spacing_m` behind pantograph 1, the lead;
//! - the catenary is `catenary_file` (relative paths in the FMU's resources, which hold every
//!   line file of the project's `data/`; empty: the built-in benchmark line, over 20 spans for
//!   two or more pantographs, as the scenario's default) in the formulation `catenary_model`;
//! - `start_m` is the scenario's: where the LAST pantograph's reference point starts, measured
//!   from the first support (the lead starts `(pantograph_count − 1)·spacing_m` ahead);
//! - the mean uplift follows the speed input as EN 50367 has it for AC lines, 70 N from the
//!   raising drive + 0.00097·v² (v in km/h) from the air; the strips' working position is set
//!   for the uplift at the speed of initialization ([`crate::sim::run::working_height_m`]);
//! - `start = equilibrium` (default) starts in the joint static equilibrium of pantographs and
//!   catenary ([`Coupled::settle`]); `at-rest` with the strips on the undeflected wire.
//!
//! Naming: every per-pantograph variable carries the pantograph's number k, 1 included. The
//! roof interface is named as TrainBody.fmu names it (`roofk_displacement_m`,
//! `roofk_velocity_m_per_s` in, `roofk_force_n` out), so a TrainBody carrying all the
//! pantographs connects name to name; the contact outputs are `pantographk_…`. Value
//! references: inputs `roofk_displacement_m` 110 + k − 1, `roofk_velocity_m_per_s` 120 + k − 1;
//! outputs `roofk_force_n` 200 + k − 1 and pantograph k's contact block from 210 + 10(k − 1)
//! (strip 1, strip 2, total, position). Variables of pantographs beyond the count are not read
//! and stay 0. A single-strip head (the lumped presets) reports its strip as strip 1, strip 2
//! stays 0.
//!
//! Positions are along the line from its start (the sine series' x = 0; the first support is
//! at the catenary's `extra_length_m`, 0 for the benchmark), as TrainBody.fmu's
//! `start_position_m` and `position_m` count them.
//!
//! Steps: a communication step of at most `max_step_s` (default 1 ms, `contactline run`'s
//! `dt_s`; at most [`MAX_DT_S`] = 5 ms, the longest the stiff contact is stable at) is one step
//! of the run at that step; a longer one is split into as many equal internal steps as it needs
//! (fmpy's `simulate_fmu` steps the default experiment at 8 ms, as it keeps at most 1000 output
//! points: 8 steps of 1 ms), the roof motion and the speed held over them all.
//!
//! No silent blow-up: a communication step longer than [`MAX_COMMUNICATION_STEP_S`] is refused,
//! as are a speed at or above the contact wire's wave speed and a pantograph leaving the line; a
//! step whose forces are not finite or exceed [`MAX_CONTACT_FORCE_N`] fails with a message
//! instead of returning them.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::catenary::{CatenaryModel, CatenarySpec, CheckMode, Formulation};
use crate::fmi2::{decode_f64s, encode_f64s, Fmi2Model, InstantiateContext, ModelInfo, Type, Unit, Value, Values, Variable};
use crate::pantograph::{PantographSpec, RoofMotion, PRESETS};
use super::pantograph::{check_aerodynamics, flexibility_variables, with_flexibility, AERODYNAMIC_MODELS};
use crate::sim::run::{Coupled, MAX_DT_S};
use crate::sim::scenario::{en50367_mean_force_n, StartState, EN50367_AERO_N_PER_KMH2, EN50367_STATIC_N, MAX_PANTOGRAPHS};

/// Value references (part of the FMU's interface: never renumber, only add).
pub mod vr {
    // parameters 0..
    pub const PANTOGRAPH: u32 = 0;
    pub const CATENARY_FILE: u32 = 1;
    pub const CATENARY_MODEL: u32 = 2;
    pub const PANTOGRAPH_COUNT: u32 = 3;
    pub const SPACING_M: u32 = 4;
    pub const START_M: u32 = 5;
    pub const START: u32 = 6;
    pub const CONTACT_STIFFNESS_N_PER_M: u32 = 7;
    pub const USE_MODEL_CACHE: u32 = 8;
    pub const MAX_STEP_S: u32 = 9;
    pub const AERODYNAMICS: u32 = 10;
    pub const UPPER_FRAME_BENDING_STIFFNESS_N_M2: u32 = 11;
    pub const UPPER_FRAME_MODES: u32 = 12;
    // inputs 100..
    pub const SPEED_KMH: u32 = 100;
    /// roof displacement under pantograph k (1-based): 110 + k − 1
    pub const fn roof_displacement_m(k: u32) -> u32 {
        110 + k - 1
    }
    /// roof velocity under pantograph k: 120 + k − 1
    pub const fn roof_velocity_m_per_s(k: u32) -> u32 {
        120 + k - 1
    }
    // outputs 200..
    /// pantograph k's force on the roof: 200 + k − 1
    pub const fn roof_force_n(k: u32) -> u32 {
        200 + k - 1
    }
    /// contact force on pantograph k's strip i (1, 2): 210 + 10(k − 1) + i − 1
    pub const fn strip_contact_force_n(k: u32, i: u32) -> u32 {
        210 + 10 * (k - 1) + i - 1
    }
    /// pantograph k's total contact force: 210 + 10(k − 1) + 2
    pub const fn contact_force_n(k: u32) -> u32 {
        210 + 10 * (k - 1) + 2
    }
    /// pantograph k's position: 210 + 10(k − 1) + 3
    pub const fn position_m(k: u32) -> u32 {
        210 + 10 * (k - 1) + 3
    }
    pub const MAX_SUPPORT_UPLIFT_M: u32 = 250;
}

/// Longest communication step, s: the roof motion is held over it, and a car body's bounce
/// (about 1 Hz) must not move much in that time. Steps longer than `max_step_s` are split into
/// equal internal steps no longer than it.
pub const MAX_COMMUNICATION_STEP_S: f64 = 0.1;

pub use super::limits::MAX_CONTACT_FORCE_N;

/// Range of each Real parameter and input the physics is built for (see [`super::limits`]).
pub const RANGES: &[super::limits::Range] = &[
    (vr::SPACING_M, 0.0, 1.0e4),
    (vr::UPPER_FRAME_BENDING_STIFFNESS_N_M2, 0.0, super::pantograph::MAX_BENDING_STIFFNESS_N_M2),
    (vr::START_M, -1.0e6, 1.0e6),
    (vr::CONTACT_STIFFNESS_N_PER_M, 1.0, 1.0e9),
    (vr::MAX_STEP_S, 1.0e-6, MAX_DT_S),
    (vr::SPEED_KMH, 0.0, 2000.0),
    (vr::roof_displacement_m(1), -100.0, 100.0),
    (vr::roof_displacement_m(2), -100.0, 100.0),
    (vr::roof_displacement_m(3), -100.0, 100.0),
    (vr::roof_displacement_m(4), -100.0, 100.0),
    (vr::roof_velocity_m_per_s(1), -1.0e3, 1.0e3),
    (vr::roof_velocity_m_per_s(2), -1.0e3, 1.0e3),
    (vr::roof_velocity_m_per_s(3), -1.0e3, 1.0e3),
    (vr::roof_velocity_m_per_s(4), -1.0e3, 1.0e3),
];

/// The ContactLine FMU: physics exists after initialization.
pub struct ContactLine {
    resource_dir: Option<PathBuf>,
    physics: Option<Physics>,
}

impl Fmi2Model for ContactLine {
    const MODEL_IDENTIFIER: &'static str = "ContactLine";

    fn info() -> ModelInfo {
        // 6 s: the default line (550 m) at the default speed from 5 m to 2 m before its end
        ModelInfo::contactline(
            "ContactLine",
            "Catenary, 1-4 pantographs and their contacts coupled inside one FMU (contactline run), driven by the roof motion under each pantograph",
            6.0,
        )
    }

    fn guide() -> &'static str {
        include_str!("guide/ContactLine.html")
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        let n = MAX_PANTOGRAPHS as u32;
        let mut v = vec![
            Variable::parameter(
                PANTOGRAPH,
                "pantograph",
                PRESETS[0],
                &format!("Pantograph: a preset ({}; the first: the paper's multibody frame, eqs. 1-7) or a pantograph JSON file (relative paths are looked up in the FMU's resources)", crate::pantograph::preset_list()),
            ),
            Variable::parameter(
                CATENARY_FILE,
                "catenary_file",
                "",
                "Catenary JSON; relative paths are looked up in the FMU's resources (which hold the project's data/*.json lines); empty = built-in benchmark (over 20 spans for 2 or more pantographs)",
            ),
            Variable::parameter(
                AERODYNAMICS,
                "aerodynamics",
                AERODYNAMIC_MODELS[0],
                "Where the air's part of the uplift (EN 50367: 0.00097 v^2 N, v in km/h) acts: lumped (at the head) or knee-leading / knee-trailing (drag and lift on each body of a multibody frame, running in that direction, the reference coefficients of data/pantographs/multibody-aero-*.json; the drive gives 70 N). A pantograph file with its own aerodynamics keeps them under lumped",
            ),
            Variable::parameter(CATENARY_MODEL, "catenary_model", Formulation::default().name(), "Formulation of the catenary's dynamics: fe-modal (the finite elements reduced to their modes, every line file), modal (the paper's sine series), fe (the finite elements themselves) or fe-components (the finite elements stepped in their component modes: long lines)"),
            Variable::parameter(PANTOGRAPH_COUNT, "pantograph_count", 1, "Number of pantographs (1-4), pantograph 1 leading").min(1.0).max(MAX_PANTOGRAPHS as f64),
            Variable::parameter(SPACING_M, "spacing_m", 200.0, "Distance between consecutive pantographs (if pantograph_count >= 2)").unit(Unit::M).min(0.0),
            Variable::parameter(
                START_M,
                "start_m",
                5.0,
                "Where the last pantograph starts, from the first support (contactline run's start_m; the lead starts (pantograph_count - 1) * spacing_m ahead)",
            )
            .unit(Unit::M),
            Variable::parameter(
                START,
                "start",
                "equilibrium",
                "How the run starts: equilibrium (the joint static equilibrium of pantographs and catenary) or at-rest (the strips on the undeflected wire)",
            ),
            Variable::parameter(CONTACT_STIFFNESS_N_PER_M, "contact_stiffness_n_per_m", 50000.0, "Penalty stiffness of each strip-wire contact")
                .unit(Unit::NPerM)
                .min(0.0),
            Variable::parameter(
                USE_MODEL_CACHE,
                "use_model_cache",
                true,
                "Load the catenary's reduced model (fe-modal, fe-components, modal) from the user's model cache ($XDG_CACHE_HOME/contactline or ~/.cache/contactline), storing it there after building it; false: always build it",
            ),
            Variable::parameter(
                MAX_STEP_S,
                "max_step_s",
                1.0e-3,
                "Longest internal step of the coupled run (contactline run's dt_s; at most 0.005 s, the longest the stiff contact is stable at): a longer communication step is split into equal internal steps",
            )
            .unit(Unit::S)
            .min(0.0)
            .max(MAX_DT_S),
            Variable::input(
                SPEED_KMH,
                "speed_kmh",
                300.0,
                "Train speed, held over each step; the mean uplift follows it (EN 50367: 70 N + 0.00097 * speed_kmh^2)",
            )
            .unit(Unit::KmPerH)
            .min(0.0),
        ];
        v.extend(flexibility_variables(UPPER_FRAME_BENDING_STIFFNESS_N_M2, UPPER_FRAME_MODES));
        for k in 1..=n {
            v.push(
                Variable::input(
                    roof_displacement_m(k),
                    &format!("roof{k}_displacement_m"),
                    0.0,
                    &format!("Vertical displacement of the roof under pantograph {k} (up, from the start state; TrainBody.fmu's roof displacement; 0: rigid roof)"),
                )
                .unit(Unit::M),
            );
            v.push(
                Variable::input(roof_velocity_m_per_s(k), &format!("roof{k}_velocity_m_per_s"), 0.0, &format!("Vertical velocity of the roof under pantograph {k} (up)"))
                    .unit(Unit::MPerS),
            );
        }
        for k in 1..=n {
            v.push(
                Variable::output(
                    roof_force_n(k),
                    &format!("roof{k}_force_n"),
                    Type::Real,
                    &format!("Force of pantograph {k}'s frame base on the roof (down positive; TrainBody.fmu's roof force input): weight, static uplift, inertia and contact forces through the frame, less the aerodynamic uplift"),
                )
                .unit(Unit::N),
            );
        }
        for k in 1..=n {
            let p = |what: &str| format!("pantograph{k}_{what}");
            for i in 1..=2 {
                v.push(
                    Variable::output(strip_contact_force_n(k, i), &p(&format!("strip{i}_contact_force_n")), Type::Real, &format!("Contact force on pantograph {k}'s collector strip {i} (>= 0, the wire pushes the strip down; raw, unfiltered)"))
                        .unit(Unit::N),
                );
            }
            v.push(
                Variable::output(contact_force_n(k), &p("contact_force_n"), Type::Real, &format!("Total contact force of pantograph {k} (raw; EN 50317 statistics take it through a 20 Hz low-pass)"))
                    .unit(Unit::N),
            );
            v.push(Variable::output(position_m(k), &p("position_m"), Type::Real, &format!("Position of pantograph {k}'s reference point along the line")).unit(Unit::M));
        }
        v.push(
            Variable::output(MAX_SUPPORT_UPLIFT_M, "max_support_uplift_m", Type::Real, "Largest uplift of the contact wire at any interior support (steady arm) so far")
                .unit(Unit::M),
        );
        v
    }

    fn instantiate(ctx: &InstantiateContext<'_>) -> Result<Self, String> {
        Ok(ContactLine { resource_dir: ctx.resource_dir.map(Path::to_path_buf), physics: None })
    }

    fn check(&self, var: &Variable, value: &Value) -> Result<(), String> {
        super::limits::check_range(RANGES, var, value)?;
        match (var.vr, value) {
            (vr::CONTACT_STIFFNESS_N_PER_M, Value::Real(k)) if *k <= 0.0 => Err("must be > 0".into()),
            (vr::CATENARY_FILE | vr::PANTOGRAPH, Value::String(f)) if f.len() > super::limits::MAX_PATH_BYTES => {
                Err(format!("a path of {} bytes is longer than the limit of {}", f.len(), super::limits::MAX_PATH_BYTES))
            }
            (vr::PANTOGRAPH, Value::String(s)) if s.is_empty() => Err(format!("empty: give a preset ({}) or a pantograph JSON file", PRESETS.join(", "))),
            (vr::CATENARY_MODEL, Value::String(s)) => s.parse::<Formulation>().map(|_| ()),
            (vr::START, Value::String(s)) => s.parse::<StartState>().map(|_| ()),
            (vr::AERODYNAMICS, Value::String(s)) => check_aerodynamics(s),
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let setup = Setup::from_values(v, self.resource_dir.as_deref())?;
        let start = v.string(vr::START).parse::<StartState>()?;
        // Initialization may run again after inputs change (a master passing the roof motions):
        // the start depends only on the parameters and the speed, so an identical one is kept.
        let same = matches!(&self.physics, Some(p) if p.fresh && p.header == setup.header() && p.start == start);
        if !same {
            self.physics = Some(Physics::start(setup, start)?);
        }
        let p = self.physics.as_ref().expect("just built");
        p.publish_initial(v);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64) -> Result<(), String> {
        let p = self.physics.as_mut().ok_or("not initialized")?;
        p.step(v, h)
    }

    fn save_state(&self) -> Vec<u8> {
        self.physics.as_ref().map(|p| p.state()).unwrap_or_default()
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.is_empty() {
            self.physics = None;
            return Ok(());
        }
        let (header, rest) = split_header(bytes)?;
        match &mut self.physics {
            // The same run (the usual rollback): restore in place, no rebuild.
            Some(p) if p.header == header => p.restore_dynamics(rest),
            _ => {
                let mut p = Physics::rebuild(Setup::from_header(header)?)?;
                p.restore_dynamics(rest)?;
                self.physics = Some(p);
                Ok(())
            }
        }
    }
}

// ----- the mapping to physics -----

/// What the run is built from: everything a fresh instance needs to rebuild it from a saved
/// state (the files' contents, not their names).
struct Setup {
    /// A preset's name, or the pantograph file's JSON text.
    pantograph: String,
    /// The catenary description as canonical JSON (the key of [`super::models::catenary_model`]).
    catenary_json: String,
    formulation: Formulation,
    count: usize,
    spacing_m: f64,
    contact_stiffness_n_per_m: f64,
    /// The lead's start position along the line, m.
    x0_m: f64,
    /// The speed at initialization (sets the uplift the working position is placed for), km/h.
    speed0_kmh: f64,
    disk_cache: bool,
}

impl Setup {
    fn from_values(v: &Values, resource_dir: Option<&Path>) -> Result<Setup, String> {
        let name = v.string(vr::PANTOGRAPH);
        let pantograph = if PRESETS.contains(&name) {
            name.to_string()
        } else {
            let Some(p) = super::limits::resolve_resource_file(name, resource_dir, "pantograph")? else {
                return Err(format!("pantograph is empty: give a preset ({}) or a pantograph JSON file", PRESETS.join(", ")));
            };
            if !p.exists() {
                return Err(format!("pantograph = {name:?} is neither a preset ({}) nor a file ({})", PRESETS.join(", "), p.display()));
            }
            let text = super::limits::read_resource_text(&p, "pantograph")?;
            PantographSpec::from_json_str(&text).map_err(|e| format!("pantograph {}: {e}", p.display()))?;
            text
        };
        // the air on each body: the pantograph's description with the reference coefficients
        // (the state's header then carries it whole)
        let pantograph = match v.string(vr::AERODYNAMICS) {
            name if name == AERODYNAMIC_MODELS[0] => pantograph,
            name => {
                let running: crate::pantograph::Running = name.parse()?;
                let spec = pantograph_spec(&pantograph).and_then(|s| s.with_reference_aerodynamics(running)).map_err(|e| format!("aerodynamics = {name}: {e}"))?;
                serde_json::to_string(&spec).map_err(|e| e.to_string())?
            }
        };
        // a flexible upper frame, likewise
        let pantograph = match v.real(vr::UPPER_FRAME_BENDING_STIFFNESS_N_M2) {
            ei if ei == 0.0 => pantograph,
            ei => {
                let spec = pantograph_spec(&pantograph).map_err(|e| e.to_string())?;
                let spec = with_flexibility(spec, ei, v.integer(vr::UPPER_FRAME_MODES).max(0) as usize)?;
                serde_json::to_string(&spec).map_err(|e| e.to_string())?
            }
        };
        let count = v.integer(vr::PANTOGRAPH_COUNT) as usize;
        let spec = match super::catenary::resolve_catenary_file(v.string(vr::CATENARY_FILE), resource_dir)? {
            // the scenario's default line: the benchmark, over 20 spans for several pantographs
            None if count > 1 => crate::sim::scenario::benchmark_long(),
            None => CatenarySpec::benchmark(),
            Some(p) => {
                let text = super::limits::read_resource_text(&p, "catenary_file")?;
                CatenarySpec::from_json_str(&text).map_err(|e| format!("catenary_file {}: {e}", p.display()))?
            }
        };
        let spacing_m = v.real(vr::SPACING_M);
        if count > 1 && spacing_m <= 0.0 {
            return Err(format!("spacing_m = {spacing_m} m: {count} pantographs need a positive spacing"));
        }
        let tail = (count - 1) as f64 * spacing_m;
        Ok(Setup {
            pantograph,
            catenary_json: serde_json::to_string(&spec).map_err(|e| e.to_string())?,
            formulation: v.string(vr::CATENARY_MODEL).parse()?,
            count,
            spacing_m,
            contact_stiffness_n_per_m: v.real(vr::CONTACT_STIFFNESS_N_PER_M),
            x0_m: spec.extra_length_m + v.real(vr::START_M) + tail,
            speed0_kmh: v.real(vr::SPEED_KMH),
            disk_cache: v.boolean(vr::USE_MODEL_CACHE),
        })
    }

    fn scalars(&self) -> [f64; 7] {
        let f = self.formulation.code();
        [f, self.count as f64, self.spacing_m, self.contact_stiffness_n_per_m, self.x0_m, self.speed0_kmh, self.disk_cache as u8 as f64]
    }

    /// The setup as bytes: both texts (length-prefixed), then the numbers bit-exactly.
    fn header(&self) -> Vec<u8> {
        let mut out = Vec::new();
        for s in [&self.pantograph, &self.catenary_json] {
            out.extend((s.len() as u64).to_le_bytes());
            out.extend(s.as_bytes());
        }
        out.extend(encode_f64s(&self.scalars()));
        out
    }

    fn from_header(bytes: &[u8]) -> Result<Setup, String> {
        let bad = || "contact line state is truncated or malformed".to_string();
        let mut at = 0usize;
        let mut text = || -> Result<String, String> {
            let n = u64::from_le_bytes(bytes.get(at..at + 8).ok_or_else(bad)?.try_into().map_err(|_| bad())?) as usize;
            let s = std::str::from_utf8(bytes.get(at + 8..(at + 8).checked_add(n).ok_or_else(bad)?).ok_or_else(bad)?).map_err(|_| bad())?;
            at += 8 + n;
            Ok(s.to_string())
        };
        let pantograph = text()?;
        let catenary_json = text()?;
        let f = decode_f64s(&bytes[at..])?;
        let [form, count, spacing_m, kc, x0_m, speed0_kmh, disk] = f[..] else { return Err(bad()) };
        if !(count >= 1.0 && count <= MAX_PANTOGRAPHS as f64 && count.fract() == 0.0) {
            return Err(bad());
        }
        Ok(Setup {
            pantograph,
            catenary_json,
            formulation: Formulation::from_code(form).ok_or_else(bad)?,
            count: count as usize,
            spacing_m,
            contact_stiffness_n_per_m: kc,
            x0_m,
            speed0_kmh,
            disk_cache: disk != 0.0,
        })
    }

    fn pantograph_spec(&self) -> Result<PantographSpec, String> {
        pantograph_spec(&self.pantograph).map_err(|e| e.to_string())
    }
}

/// The pantograph a setup names: a preset's name, or the JSON text of a description.
fn pantograph_spec(preset_or_json: &str) -> Result<PantographSpec, crate::pantograph::Error> {
    if PRESETS.contains(&preset_or_json) {
        PantographSpec::preset(preset_or_json)
    } else {
        PantographSpec::from_json_str(preset_or_json)
    }
}

/// The state's header (the setup) and the rest (the dynamics).
fn split_header(bytes: &[u8]) -> Result<(&[u8], &[u8]), String> {
    let bad = || "contact line state is truncated or malformed".to_string();
    let n = u64::from_le_bytes(bytes.get(..8).ok_or_else(bad)?.try_into().map_err(|_| bad())?) as usize;
    let end = 8usize.checked_add(n).ok_or_else(bad)?;
    Ok((bytes.get(8..end).ok_or_else(bad)?, &bytes[end..]))
}

/// The coupled run and what it was built from.
pub struct Physics {
    header: Vec<u8>,
    start: StartState,
    /// Not stepped yet (an initialization may keep it).
    fresh: bool,
    c: Coupled,
    /// The speed the uplift was last set for, km/h.
    speed_kmh: f64,
    max_uplift_m: f64,
    /// The first and the last support, m (every strip must stay between them).
    line_m: [f64; 2],
    wave_m_per_s: f64,
    supports: usize,
}

impl Physics {
    /// The coupled run of `setup` at its start, as `contactline run` sets one up.
    fn rebuild(setup: Setup) -> Result<Physics, String> {
        let model: Arc<dyn CatenaryModel> = super::models::catenary_model(&setup.catenary_json, setup.formulation, setup.disk_cache)?;
        let pspec = setup.pantograph_spec()?;
        let uplift = en50367_mean_force_n(setup.speed0_kmh);
        let pantos = (0..setup.count).map(|_| pspec.build(uplift)).collect::<Result<Vec<_>, _>>().map_err(|e| format!("pantograph: {e}"))?;
        let behind: Vec<f64> = (0..setup.count).map(|k| k as f64 * setup.spacing_m).collect();
        let v = setup.speed0_kmh;
        let mut c = Coupled::with_pantographs(model.clone(), pantos, behind, uplift, setup.x0_m, v / 3.6, setup.contact_stiffness_n_per_m);
        c.catenary.set_tension_only(true);
        c.catenary.set_check_mode(CheckMode::Screened);
        // EN 50367: 70 N from the drive, 0.00097·v² from the air (following the speed).
        c.aerodynamic_uplift = Some((EN50367_STATIC_N, EN50367_AERO_N_PER_KMH2));
        c.set_speed_kmh(v);
        let layout = model.layout();
        Ok(Physics {
            header: setup.header(),
            start: StartState::Equilibrium,
            fresh: true,
            c,
            speed_kmh: v,
            max_uplift_m: 0.0,
            line_m: [layout.spec.extra_length_m, layout.span_end_m(layout.span_count())],
            wave_m_per_s: model.contact_wave_speed_m_per_s(),
            supports: model.support_x_m().len(),
        })
    }

    /// [`Physics::rebuild`], checked, started as `start` says.
    fn start(setup: Setup, start: StartState) -> Result<Physics, String> {
        let x0 = setup.x0_m;
        let mut p = Physics::rebuild(setup)?;
        p.start = start;
        p.check_speed(p.speed_kmh)?;
        p.check_on_line(x0, "start_m places")?;
        if start == StartState::Equilibrium {
            p.c.settle().map_err(|e| e.to_string())?;
        }
        Ok(p)
    }

    fn check_speed(&self, v_kmh: f64) -> Result<(), String> {
        if v_kmh / 3.6 >= self.wave_m_per_s {
            return Err(format!(
                "speed_kmh = {v_kmh}: at or above the contact wire's wave speed √(T/ρ) = {:.1} km/h, the wire cannot carry the contact",
                self.wave_m_per_s * 3.6
            ));
        }
        Ok(())
    }

    /// Every strip of every pantograph between the first and the last support, the lead at `x`.
    fn check_on_line(&self, x: f64, what: &str) -> Result<(), String> {
        let [a, b] = self.line_m;
        for (k, p) in self.c.pantographs.iter().enumerate() {
            let xk = x - self.c.behind_m[k];
            for i in 0..p.strip_count() {
                let xs = xk + p.strip_offset_m(i);
                if !(xs >= a && xs <= b) {
                    return Err(format!(
                        "{what} pantograph {} at {xk} m (its strip {} at {xs} m), off the line between its first and last support ({a} … {b} m): the pantographs have left the line",
                        k + 1,
                        i + 1
                    ));
                }
            }
        }
        Ok(())
    }

    fn publish_initial(&self, v: &mut Values) {
        for k in 0..self.c.pantographs.len() {
            let r = self.c.pantographs[k].roof_force_n();
            v.set_real(vr::roof_force_n(k as u32 + 1), r);
        }
        self.publish_contacts(v);
        v.set_real(vr::MAX_SUPPORT_UPLIFT_M, self.max_uplift_m);
    }

    fn publish_contacts(&self, v: &mut Values) {
        for k in 0..self.c.pantographs.len() {
            let n = k as u32 + 1;
            let f = self.c.pantograph_forces_n(k);
            v.set_real(vr::strip_contact_force_n(n, 1), f[0]);
            v.set_real(vr::strip_contact_force_n(n, 2), f.get(1).copied().unwrap_or(0.0));
            v.set_real(vr::contact_force_n(n), f.iter().sum());
            v.set_real(vr::position_m(n), self.c.pantograph_position_m(k));
        }
    }

    /// Inputs → one communication step of the coupled run → outputs: one step of the run, or
    /// for a communication step longer than `max_step_s` as many equal ones as it needs (the
    /// roof motion and the speed held over them all).
    fn step(&mut self, v: &mut Values, h: f64) -> Result<(), String> {
        if h > MAX_COMMUNICATION_STEP_S {
            return Err(format!(
                "communication step {h} s is longer than {MAX_COMMUNICATION_STEP_S} s, the longest the roof coupling is held over (the FMU splits steps longer than max_step_s, at most {MAX_DT_S} s, the longest the stiff contact is stable at, into internal steps): use a shorter step"
            ));
        }
        let max_step = v.real(vr::MAX_STEP_S).min(MAX_DT_S);
        // (a step a rounding error longer than max_step_s, as a nanosecond clock gives, is one step)
        let n = ((h / max_step) * (1.0 - 1e-9)).ceil().max(1.0) as usize;
        let dt = if n == 1 { h } else { h / n as f64 };
        if !(dt <= MAX_DT_S * (1.0 + 1e-9)) {
            return Err(format!("internal step {dt} s (communication step {h} s) is longer than {MAX_DT_S} s, the longest the stiff contact is stable at"));
        }
        let speed = v.real(vr::SPEED_KMH);
        if speed != self.speed_kmh {
            self.check_speed(speed)?;
            self.c.set_speed_kmh(speed);
            self.speed_kmh = speed;
        }
        let roofs: Vec<RoofMotion> = (1..=self.c.pantographs.len() as u32)
            .map(|k| RoofMotion { displacement_m: v.real(vr::roof_displacement_m(k)), velocity_m_s: v.real(vr::roof_velocity_m_per_s(k)) })
            .collect();
        for _ in 0..n {
            let x = self.c.position_m + self.c.speed_m_per_s * dt;
            self.check_on_line(x, "the step would take")?;
            self.fresh = false;
            self.c.step_on_roofs(dt, &roofs)?;
            for k in 0..self.c.pantographs.len() {
                let f = self.c.pantograph_forces_n(k);
                let roof = self.c.roof_force_n(k);
                if let Some(bad) = f.iter().copied().chain([roof]).find(|x| !(x.is_finite() && x.abs() <= MAX_CONTACT_FORCE_N)) {
                    return Err(format!(
                        "pantograph {} at {} m: a force of {bad} N (contact forces {f:?} N, roof force {roof} N) is not finite or beyond the physical bound of {MAX_CONTACT_FORCE_N} N: the coupling has failed (a roof motion or a step too large?)",
                        k + 1,
                        self.c.pantograph_position_m(k)
                    ));
                }
            }
            let up = (0..self.supports).map(|j| self.c.catenary.support_uplift_at_m(j)).fold(self.max_uplift_m, f64::max);
            if !up.is_finite() {
                return Err(format!("the contact wire's uplift at a support is {up} m: the catenary has failed"));
            }
            self.max_uplift_m = up;
        }
        for k in 0..self.c.pantographs.len() {
            v.set_real(vr::roof_force_n(k as u32 + 1), self.c.roof_force_n(k));
        }
        self.publish_contacts(v);
        v.set_real(vr::MAX_SUPPORT_UPLIFT_M, self.max_uplift_m);
        Ok(())
    }

    /// The state: the setup (header, length-prefixed), then the dynamics bit-exactly: position,
    /// speed, maximum uplift, start flag, then per pantograph its forces and its state, then the
    /// catenary's state.
    fn state(&self) -> Vec<u8> {
        let mut f = vec![self.c.position_m, self.speed_kmh, self.max_uplift_m, self.fresh as u8 as f64, (self.start == StartState::AtRest) as u8 as f64];
        for (k, p) in self.c.pantographs.iter().enumerate() {
            let forces = self.c.pantograph_forces_n(k);
            f.push(forces.len() as f64);
            f.extend(forces);
            let s = p.state();
            f.push(s.len() as f64);
            f.extend(s);
        }
        f.extend(self.c.catenary.state());
        let mut out = (self.header.len() as u64).to_le_bytes().to_vec();
        out.extend(&self.header);
        out.extend(encode_f64s(&f));
        out
    }

    fn restore_dynamics(&mut self, bytes: &[u8]) -> Result<(), String> {
        let bad = || "contact line state is truncated or malformed".to_string();
        let f = decode_f64s(bytes)?;
        if let Some(i) = f.iter().position(|x| !x.is_finite()) {
            return Err(format!("contact line state has a non-finite value ({} at {i})", f[i]));
        }
        let [x, speed, up, fresh, at_rest, ref rest @ ..] = f[..] else { return Err(bad()) };
        let mut at = 0usize;
        let mut take = |what: &[f64]| -> Result<(usize, usize), String> {
            let n = *what.get(at).ok_or_else(bad)?;
            if !(n >= 0.0 && n.fract() == 0.0 && n as usize <= what.len() - at - 1) {
                return Err(bad());
            }
            let r = (at + 1, at + 1 + n as usize);
            at = r.1;
            Ok(r)
        };
        let mut parts = Vec::with_capacity(self.c.pantographs.len());
        for k in 0..self.c.pantographs.len() {
            let fr = take(rest)?;
            if fr.1 - fr.0 != self.c.pantograph_forces_n(k).len() {
                return Err(bad());
            }
            parts.push((fr, take(rest)?));
        }
        let cat = &rest[at..];
        self.c.set_speed_kmh(speed);
        for (k, (fr, sr)) in parts.into_iter().enumerate() {
            self.c.pantographs[k].restore(&rest[sr.0..sr.1])?;
            self.c.set_pantograph_forces_n(k, &rest[fr.0..fr.1]);
        }
        self.c.catenary.restore(cat)?;
        self.c.position_m = x;
        self.speed_kmh = speed;
        self.max_uplift_m = up;
        self.fresh = fresh != 0.0;
        self.start = if at_rest != 0.0 { StartState::AtRest } else { StartState::Equilibrium };
        Ok(())
    }
}
