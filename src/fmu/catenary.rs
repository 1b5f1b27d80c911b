//! The Catenary FMU adapter: variable table + mapping to the catenary physics.
//!
//! The FMU moves the pantograph along the line (integrating `speed_kmh`, or taking
//! `pantograph_position_m` when `use_position_input` is true) and computes the penalty contact
//! force of each strip implicitly with its own compliance at the contact point, so the
//! co-simulation exchanges heights one way and forces the other.
//!
//! Heights are above rail level: the contact wire's support level is at `contact_wire_height_m`,
//! and the strips' working position (their height when the pantograph's outputs read
//! `contact_wire_height_m`) is put at the wire's mean height under `pantograph_uplift_n`, as the
//! in-process run does ([`crate::sim::run::working_height_m`]). Strip 1 is `strip_offset_m`/2
//! ahead of `position_m`, strip 2 as far behind. The physics is [`crate::catenary::Catenary`]; its
//! modal model is built once per catenary description and process, and shared by instances.
//!
//! Several pantographs (`pantograph_count`, 1–4) run under the one catenary, pantograph k
//! `pantographk_offset_m` behind pantograph 1 (the reference of `position_m`), all with the same
//! strip spacing, contact stiffness and working height; all their strips are solved together
//! in each step, so a trailing pantograph runs in the waves the ones ahead leave. Pantograph
//! k ≥ 2 has its inputs at value references 100 + 10(k−1) … and its outputs at 200 + 10(k−1) …
//! (strip heights; contact forces, wire heights, position); those of pantographs beyond the
//! count are not read and stay 0. The position integrates the speed input held over each step,
//! so a master ramping the speed gets a speed ramp.

use std::path::{Path, PathBuf};

use crate::fmi2::{
    decode_f64s, encode_f64s, Fmi2Model, InstantiateContext, ModelInfo, Type, Unit, Value, Values,
    Variable,
};

/// Value references (part of the FMU's interface: never renumber, only add).
pub mod vr {
    // parameters 0..
    pub const CATENARY_FILE: u32 = 0;
    pub const CONTACT_STIFFNESS_N_PER_M: u32 = 1;
    pub const START_POSITION_M: u32 = 2;
    pub const STRIP_OFFSET_M: u32 = 3;
    pub const USE_POSITION_INPUT: u32 = 4;
    pub const PANTOGRAPH_UPLIFT_N: u32 = 5;
    pub const CONTACT_WIRE_HEIGHT_M: u32 = 6;
    pub const PANTOGRAPH_COUNT: u32 = 7;
    /// pantograph k's distance behind pantograph 1: `PANTOGRAPH_OFFSET_M + k − 2` (k = 2…4)
    pub const PANTOGRAPH_OFFSET_M: u32 = 8;
    // inputs 100.. (pantograph 1)
    pub const SPEED_KMH: u32 = 100;
    pub const PANTOGRAPH_POSITION_M: u32 = 101;
    pub const STRIP1_HEIGHT_M: u32 = 102;
    pub const STRIP2_HEIGHT_M: u32 = 103;
    // outputs 200.. (pantograph 1)
    pub const STRIP1_CONTACT_FORCE_N: u32 = 200;
    pub const STRIP2_CONTACT_FORCE_N: u32 = 201;
    pub const WIRE1_HEIGHT_M: u32 = 202;
    pub const WIRE2_HEIGHT_M: u32 = 203;
    pub const POSITION_M: u32 = 204;
    pub const MAX_SUPPORT_UPLIFT_M: u32 = 205;
    /// Pantograph k (1-based, k ≥ 2): inputs from 100 + 10(k − 1), outputs from 200 + 10(k − 1).
    pub const fn strip_height_m(k: u32, strip: u32) -> u32 {
        if k == 1 { STRIP1_HEIGHT_M + strip - 1 } else { 100 + 10 * (k - 1) + strip - 1 }
    }
    pub const fn contact_force_n(k: u32, strip: u32) -> u32 {
        if k == 1 { STRIP1_CONTACT_FORCE_N + strip - 1 } else { 200 + 10 * (k - 1) + strip - 1 }
    }
    pub const fn wire_height_m(k: u32, strip: u32) -> u32 {
        if k == 1 { WIRE1_HEIGHT_M + strip - 1 } else { 200 + 10 * (k - 1) + 2 + strip - 1 }
    }
    pub const fn position_m(k: u32) -> u32 {
        if k == 1 { POSITION_M } else { 200 + 10 * (k - 1) + 4 }
    }
}

/// Most pantographs the Catenary FMU serves.
pub const MAX_PANTOGRAPHS: usize = crate::sim::scenario::MAX_PANTOGRAPHS;

/// The Catenary FMU.
pub struct Catenary {
    resource_dir: Option<PathBuf>,
    physics: Option<Physics>,
}

impl Fmi2Model for Catenary {
    const MODEL_IDENTIFIER: &'static str = "Catenary";

    fn info() -> ModelInfo {
        ModelInfo::contactline("Catenary", "Two-wire overhead catenary with implicit penalty contact at the pantograph's collector strips", 10.0)
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        let mut vars = vec![
            Variable::parameter(
                CATENARY_FILE,
                "catenary_file",
                "",
                "Catenary JSON; relative paths are looked up in the FMU's resources; empty = built-in benchmark",
            ),
            Variable::parameter(CONTACT_STIFFNESS_N_PER_M, "contact_stiffness_n_per_m", 50000.0, "Penalty stiffness of the strip-wire contact")
                .unit(Unit::NPerM)
                .min(0.0),
            Variable::parameter(START_POSITION_M, "start_position_m", 5.0, "Pantograph position along the line at t = startTime")
                .unit(Unit::M),
            Variable::parameter(STRIP_OFFSET_M, "strip_offset_m", 0.6, "Along-track distance from strip 1 back to strip 2")
                .unit(Unit::M)
                .min(0.0),
            Variable::parameter(
                USE_POSITION_INPUT,
                "use_position_input",
                false,
                "If true the position is the input pantograph_position_m, else speed_kmh is integrated",
            ),
            Variable::parameter(PANTOGRAPH_UPLIFT_N, "pantograph_uplift_n", 157.3, "Mean uplift the pantograph is set for (places the strips' working position)")
                .unit(Unit::N)
                .min(0.0),
            Variable::parameter(CONTACT_WIRE_HEIGHT_M, "contact_wire_height_m", 5.3, "Height of the contact wire's support level above rail level")
                .unit(Unit::M),
            Variable::input(SPEED_KMH, "speed_kmh", 300.0, "Train speed (integrated to the position unless use_position_input)")
                .unit(Unit::KmPerH),
            Variable::input(PANTOGRAPH_POSITION_M, "pantograph_position_m", 0.0, "Position of strip 1 along the line (if use_position_input)")
                .unit(Unit::M),
            Variable::input(STRIP1_HEIGHT_M, "strip1_height_m", 5.3, "Height of collector strip 1 (its working position is at contact_wire_height_m)").unit(Unit::M),
            Variable::input(STRIP2_HEIGHT_M, "strip2_height_m", 5.3, "Height of collector strip 2 (its working position is at contact_wire_height_m)").unit(Unit::M),
            Variable::output(STRIP1_CONTACT_FORCE_N, "strip1_contact_force_n", Type::Real, "Contact force on strip 1 (>= 0, pushes it down)")
                .unit(Unit::N),
            Variable::output(STRIP2_CONTACT_FORCE_N, "strip2_contact_force_n", Type::Real, "Contact force on strip 2 (>= 0, pushes it down)")
                .unit(Unit::N),
            Variable::output(WIRE1_HEIGHT_M, "wire1_height_m", Type::Real, "Contact wire height at strip 1, on the strips' footing").unit(Unit::M),
            Variable::output(WIRE2_HEIGHT_M, "wire2_height_m", Type::Real, "Contact wire height at strip 2, on the strips' footing").unit(Unit::M),
            Variable::output(POSITION_M, "position_m", Type::Real, "Position of strip 1 along the line").unit(Unit::M),
            Variable::output(MAX_SUPPORT_UPLIFT_M, "max_support_uplift_m", Type::Real, "Largest uplift of the contact wire at a support so far")
                .unit(Unit::M),
        ];
        vars.push(
            Variable::parameter(PANTOGRAPH_COUNT, "pantograph_count", 1, "Number of pantographs under the catenary (1-4), pantograph 1 leading")
                .min(1.0)
                .max(MAX_PANTOGRAPHS as f64),
        );
        for k in 2..=MAX_PANTOGRAPHS as u32 {
            let p = |what: &str| format!("pantograph{k}_{what}");
            vars.push(
                Variable::parameter(PANTOGRAPH_OFFSET_M + k - 2, &p("offset_m"), 200.0 * (k - 1) as f64, &format!("Distance of pantograph {k} behind pantograph 1 along the train (if pantograph_count >= {k})"))
                    .unit(Unit::M)
                    .min(0.0),
            );
            for i in 1..=2 {
                vars.push(
                    Variable::input(strip_height_m(k, i), &p(&format!("strip{i}_height_m")), 5.3, &format!("Height of pantograph {k}'s collector strip {i}"))
                        .unit(Unit::M),
                );
            }
            for i in 1..=2 {
                vars.push(
                    Variable::output(contact_force_n(k, i), &p(&format!("strip{i}_contact_force_n")), Type::Real, &format!("Contact force on pantograph {k}'s strip {i} (>= 0, pushes it down)"))
                        .unit(Unit::N),
                );
            }
            for i in 1..=2 {
                vars.push(
                    Variable::output(wire_height_m(k, i), &p(&format!("wire{i}_height_m")), Type::Real, &format!("Contact wire height at pantograph {k}'s strip {i}, on the strips' footing"))
                        .unit(Unit::M),
                );
            }
            vars.push(Variable::output(position_m(k), &p("position_m"), Type::Real, &format!("Position of pantograph {k}'s strip 1 along the line")).unit(Unit::M));
        }
        vars
    }

    fn instantiate(ctx: &InstantiateContext<'_>) -> Result<Self, String> {
        Ok(Catenary { resource_dir: ctx.resource_dir.map(Path::to_path_buf), physics: None })
    }

    fn check(&self, var: &Variable, value: &Value) -> Result<(), String> {
        super::limits::check_range(RANGES, var, value)?;
        match (var.vr, value) {
            (vr::CONTACT_STIFFNESS_N_PER_M, Value::Real(k)) if *k <= 0.0 => Err("must be > 0".into()),
            (vr::CATENARY_FILE, Value::String(f)) if f.len() > super::limits::MAX_PATH_BYTES => {
                Err(format!("a path of {} bytes is longer than the limit of {}", f.len(), super::limits::MAX_PATH_BYTES))
            }
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let p = build(v, self.resource_dir.as_deref())?;
        publish_initial(&p, v);
        self.physics = Some(p);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64) -> Result<(), String> {
        let p = self.physics.as_mut().ok_or("not initialized")?;
        step(p, v, h)
    }

    fn save_state(&self) -> Vec<u8> {
        self.physics.as_ref().map(|p| p.state()).unwrap_or_default()
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.physics = if bytes.is_empty() { None } else { Some(Physics::restore(bytes)?) };
        Ok(())
    }
}

/// Range of each Real parameter and input the physics is built for (see [`super::limits`]).
pub const RANGES: &[super::limits::Range] = &[
    (vr::CONTACT_STIFFNESS_N_PER_M, 1.0, 1.0e9),
    (vr::START_POSITION_M, -1.0e6, 1.0e6),
    (vr::STRIP_OFFSET_M, 0.0, 100.0),
    (vr::PANTOGRAPH_UPLIFT_N, 0.0, 1.0e4),
    (vr::CONTACT_WIRE_HEIGHT_M, -1.0e3, 1.0e3),
    (vr::SPEED_KMH, -2000.0, 2000.0),
    (vr::PANTOGRAPH_POSITION_M, -1.0e6, 1.0e6),
    (vr::STRIP1_HEIGHT_M, -1.0e3, 1.0e3),
    (vr::STRIP2_HEIGHT_M, -1.0e3, 1.0e3),
];

/// Resolves `catenary_file`: relative paths inside the FMU's resources folder, or an absolute
/// path (the policy of [`super::limits`]); the file is checked when it is read.
pub fn resolve_catenary_file(name: &str, resource_dir: Option<&Path>) -> Result<Option<PathBuf>, String> {
    super::limits::resolve_resource_file(name, resource_dir, "catenary_file")
}

// ----- the mapping to physics -----

use crate::catenary::{CatenaryModel, CatenarySpec, CatenaryState, Formulation, PenaltyContact};
use std::sync::{Arc, Mutex, OnceLock};

/// Catenary models by catenary description (JSON), built once per process. The cache keeps the
/// [`MODEL_CACHE`] most recently built descriptions (instances hold their own reference, so an
/// evicted model lives on while it is used): a master that loads many catenaries one after the
/// other does not accumulate their models.
fn modal_model(spec_json: &str) -> Result<Arc<dyn CatenaryModel>, String> {
    type Cache = Vec<(String, Arc<dyn CatenaryModel>)>;
    static CACHE: OnceLock<Mutex<Cache>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    // The lock is held while a model is built: instances initialized at once in several threads
    // build it once, not once each (a benchmark model is ~230 MB and seconds of work).
    let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, m)) = c.iter().find(|(k, _)| k == spec_json) {
        return Ok(m.clone());
    }
    let spec = CatenarySpec::from_json_str(spec_json).map_err(|e| e.to_string())?;
    let m = crate::sim::run::build_model(&spec, Formulation::Modal).map_err(|e| e.to_string())?;
    if c.len() >= MODEL_CACHE {
        c.remove(0);
    }
    c.push((spec_json.to_string(), m.clone()));
    Ok(m)
}

/// Catenary models kept built per process (see `modal_model`).
pub const MODEL_CACHE: usize = 4;

/// The catenary, the moving pantograph positions and the contact settings.
pub struct Physics {
    spec_json: String,
    cat: Box<dyn CatenaryState>,
    /// Length of the line, m, and its number of interior supports.
    line_m: f64,
    supports: usize,
    /// [position, contact stiffness, strip spacing, working offset, wire support height, max uplift]
    scalars: [f64; 6],
    /// Each pantograph's distance behind pantograph 1 (0 for pantograph 1), m.
    behind_m: Vec<f64>,
}

impl Physics {
    /// The contacts of all pantographs, strip heights `z[k]` (above rail level), in order.
    fn contacts(&self, z: &[[f64; 2]]) -> Vec<PenaltyContact> {
        let [x, kc, spacing, offset, h0, _] = self.scalars;
        let at = |xk: f64, dx: f64, zi: f64| PenaltyContact { x_m: xk + dx, z_m: zi - h0 + offset, stiffness_n_per_m: kc };
        let mut out = Vec::with_capacity(2 * z.len());
        for (zk, b) in z.iter().zip(&self.behind_m) {
            let xk = x - b;
            out.push(at(xk, 0.5 * spacing, zk[0]));
            out.push(at(xk, -0.5 * spacing, zk[1]));
        }
        out
    }
    fn state(&self) -> Vec<u8> {
        let mut f = self.scalars.to_vec();
        f.push(self.behind_m.len() as f64);
        f.extend(&self.behind_m);
        f.extend(self.cat.state());
        let mut out = (self.spec_json.len() as u64).to_le_bytes().to_vec();
        out.extend(self.spec_json.as_bytes());
        out.extend(encode_f64s(&f));
        out
    }
    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let bad = || "catenary state is truncated or malformed".to_string();
        let n = u64::from_le_bytes(bytes.get(..8).ok_or_else(bad)?.try_into().map_err(|_| bad())?) as usize;
        let json = std::str::from_utf8(bytes.get(8..8usize.checked_add(n).ok_or_else(bad)?).ok_or_else(bad)?).map_err(|_| bad())?;
        let f = decode_f64s(&bytes[8 + n..])?;
        if f.len() < 7 {
            return Err(bad());
        }
        let np = f[6];
        if !(np >= 1.0 && np <= MAX_PANTOGRAPHS as f64 && np.fract() == 0.0) || f.len() < 7 + np as usize {
            return Err(bad());
        }
        let np = np as usize;
        let model = modal_model(json)?;
        let mut cat = model.clone().start();
        cat.restore(&f[7 + np..])?;
        Ok(Physics {
            spec_json: json.to_string(),
            cat,
            line_m: model.layout().length_m,
            supports: model.support_x_m().len(),
            scalars: f[..6].try_into().map_err(|_| bad())?,
            behind_m: f[7..7 + np].to_vec(),
        })
    }
}

/// Parameters (and initial inputs) → physics, at initialization.
fn build(v: &Values, resource_dir: Option<&Path>) -> Result<Physics, String> {
    let spec = match resolve_catenary_file(v.string(vr::CATENARY_FILE), resource_dir)? {
        None => CatenarySpec::benchmark(),
        Some(p) => {
            let text = super::limits::read_resource_text(&p, "catenary_file")?;
            CatenarySpec::from_json_str(&text).map_err(|e| format!("catenary_file {}: {e}", p.display()))?
        }
    };
    let json = serde_json::to_string(&spec).map_err(|e| e.to_string())?;
    let model = modal_model(&json)?;
    let kc = v.real(vr::CONTACT_STIFFNESS_N_PER_M);
    let uplift = v.real(vr::PANTOGRAPH_UPLIFT_N);
    let offset = crate::sim::run::working_height_m(model.as_ref(), uplift, 2, kc);
    let x0 = if v.boolean(vr::USE_POSITION_INPUT) { v.real(vr::PANTOGRAPH_POSITION_M) } else { v.real(vr::START_POSITION_M) };
    let line = spec.total_length_m();
    let which = if v.boolean(vr::USE_POSITION_INPUT) { "pantograph_position_m" } else { "start_position_m" };
    let half = 0.5 * v.real(vr::STRIP_OFFSET_M);
    let np = v.integer(vr::PANTOGRAPH_COUNT) as usize;
    let mut behind_m = vec![0.0];
    behind_m.extend((2..=np as u32).map(|k| v.real(vr::PANTOGRAPH_OFFSET_M + k - 2)));
    for (k, b) in behind_m.iter().enumerate() {
        let x = x0 - b;
        if !(x - half >= 0.0 && x + half <= line) {
            return Err(format!(
                "{which} = {x0} m: the strips of pantograph {} (at {x} m, strip_offset_m = {} m) would lie outside the line (0 … {line} m)",
                k + 1,
                2.0 * half
            ));
        }
    }
    let scalars = [x0, kc, v.real(vr::STRIP_OFFSET_M), offset, v.real(vr::CONTACT_WIRE_HEIGHT_M), 0.0];
    let p = Physics { spec_json: json, line_m: model.layout().length_m, supports: model.support_x_m().len(), cat: model.clone().start(), scalars, behind_m };
    Ok(p)
}

/// Outputs at initialization: each pantograph's static uplift shared by its strips.
fn publish_initial(p: &Physics, v: &mut Values) {
    let f = 0.5 * v.real(vr::PANTOGRAPH_UPLIFT_N);
    let h0 = p.scalars[4];
    let x = p.scalars[0];
    for (k, b) in (1..).zip(&p.behind_m) {
        let xk = x - b;
        v.set_real(vr::contact_force_n(k, 1), f);
        v.set_real(vr::contact_force_n(k, 2), f);
        v.set_real(vr::wire_height_m(k, 1), h0 - p.scalars[3] + p.cat.height_m(xk + 0.5 * p.scalars[2]));
        v.set_real(vr::wire_height_m(k, 2), h0 - p.scalars[3] + p.cat.height_m(xk - 0.5 * p.scalars[2]));
        v.set_real(vr::position_m(k), xk);
    }
    v.set_real(vr::MAX_SUPPORT_UPLIFT_M, 0.0);
}

/// Inputs → one communication step of the physics → outputs.
fn step(p: &mut Physics, v: &mut Values, h: f64) -> Result<(), String> {
    let line = p.line_m;
    let x = if v.boolean(vr::USE_POSITION_INPUT) { v.real(vr::PANTOGRAPH_POSITION_M) } else { p.scalars[0] + v.real(vr::SPEED_KMH) / 3.6 * h };
    let half = 0.5 * p.scalars[2];
    let from = if v.boolean(vr::USE_POSITION_INPUT) { "pantograph_position_m" } else { "the position integrated from speed_kmh" };
    for (k, b) in p.behind_m.iter().enumerate() {
        let xk = x - b;
        if !(xk - half >= 0.0 && xk + half <= line) {
            return Err(format!("{from} = {x} m: the strips of pantograph {} (strip_offset_m = {} m) have left the line (0 … {line} m)", k + 1, p.scalars[2]));
        }
    }
    p.scalars[0] = x;
    let z: Vec<[f64; 2]> = (1..=p.behind_m.len() as u32).map(|k| [v.real(vr::strip_height_m(k, 1)), v.real(vr::strip_height_m(k, 2))]).collect();
    let contacts = p.contacts(&z);
    let f = p.cat.step_with_contacts(h, &[], &contacts).to_vec();
    let up = (0..p.supports).map(|j| p.cat.support_uplift_at_m(j)).fold(p.scalars[5], f64::max);
    p.scalars[5] = up;
    let (h0, offset) = (p.scalars[4], p.scalars[3]);
    // Wire heights on the strips' footing: a strip at its working position reads contact_wire_height_m.
    let wire = p.cat.contact_heights_m().to_vec();
    for (k, b) in (1..).zip(&p.behind_m) {
        let j = 2 * (k as usize - 1);
        v.set_real(vr::contact_force_n(k, 1), f[j]);
        v.set_real(vr::contact_force_n(k, 2), f[j + 1]);
        v.set_real(vr::wire_height_m(k, 1), wire[j] + h0 - offset);
        v.set_real(vr::wire_height_m(k, 2), wire[j + 1] + h0 - offset);
        v.set_real(vr::position_m(k), x - b);
    }
    v.set_real(vr::MAX_SUPPORT_UPLIFT_M, up);
    Ok(())
}
