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
//! ahead of `position_m`, strip 2 as far behind. The physics is either formulation behind
//! [`crate::catenary::CatenaryModel`] (`catenary_model`: modal or fe), built once per catenary
//! description and process and shared by instances ([`super::models`]).
//!
//! **Start** (`start` = `equilibrium`, the default): the joint static state of `contactline run`,
//! found with the Pantograph FMU through the exchange of values in initialization mode, one
//! Newton iteration per exchange ([`settle_start`]). `at-rest`: the line in its static state
//! under each strip's share of the uplift.
//!
//! **Strip times**: the strip heights hold at `strip_time_s`, from the Pantograph FMU: at the end
//! of the step under Gauss–Seidel with the pantograph first (then the pair is the in-process
//! run), at its start under Jacobi, when each height is extrapolated over the step with its
//! velocity. A step beyond 5 ms or one whose contact force would pass
//! [`MAX_CONTACT_FORCE_N`] is refused with a message.
//!
//! Several pantographs (`pantograph_count`, 1–4) run under the one catenary, pantograph k
//! `pantographk_offset_m` behind pantograph 1 (the reference of `position_m`), all with the same
//! strip spacing, contact stiffness and working height; all their strips are solved together
//! in each step, so a trailing pantograph runs in the waves the ones ahead leave. Pantograph
//! k ≥ 2 has its inputs at value references 100 + 10(k−1) … and its outputs at 200 + 10(k−1) …
//! (strip heights; contact forces, wire heights, position); those of pantographs beyond the
//! count are not read and stay 0. The position integrates the speed input held over each step,
//! so a master ramping the speed gets a speed ramp.
//!
//! **Strips** (`pantograph_strip_count`, 1 or 2, from the Pantograph FMU's output of the same
//! name, read at initialization like `pantograph_uplift_n`): with 2 (the default) each
//! pantograph meets the wire at its two strips; with 1 (a single-strip head: the lumped presets)
//! at one point, `position_m`, its force on `strip1_contact_force_n` and
//! `strip2_contact_force_n` 0 — the contact of `contactline run` for that preset (two contacts
//! on one head gave about twice the run's mean force).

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
    pub const USE_MODEL_CACHE: u32 = 20;
    pub const START: u32 = 21;
    pub const CATENARY_MODEL: u32 = 22;
    // inputs 100.. (pantograph 1)
    pub const SPEED_KMH: u32 = 100;
    pub const PANTOGRAPH_POSITION_M: u32 = 101;
    pub const STRIP1_HEIGHT_M: u32 = 102;
    pub const STRIP2_HEIGHT_M: u32 = 103;
    pub const STRIP1_VELOCITY_M_PER_S: u32 = 104;
    pub const STRIP2_VELOCITY_M_PER_S: u32 = 105;
    pub const STRIP_TIME_S: u32 = 106;
    pub const START_ITERATION_ANSWERED: u32 = 107;
    pub const PANTOGRAPH_STRIP_COUNT: u32 = 108;
    // outputs 200.. (pantograph 1)
    pub const STRIP1_CONTACT_FORCE_N: u32 = 200;
    pub const STRIP2_CONTACT_FORCE_N: u32 = 201;
    pub const WIRE1_HEIGHT_M: u32 = 202;
    pub const WIRE2_HEIGHT_M: u32 = 203;
    pub const POSITION_M: u32 = 204;
    pub const MAX_SUPPORT_UPLIFT_M: u32 = 205;
    pub const STRIP1_CONTACT_STIFFNESS_N_PER_M: u32 = 206;
    pub const STRIP2_CONTACT_STIFFNESS_N_PER_M: u32 = 207;
    pub const CONTACT_TIME_S: u32 = 208;
    pub const CATENARY_SPEED_KMH: u32 = 209;
    pub const START_ITERATION: u32 = 250;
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
    /// ∂(force of pantograph k's strip i)/∂(wire height over its strip j), input.
    pub const fn start_stiffness_n_per_m(k: u32, i: u32, j: u32) -> u32 {
        300 + 10 * (k - 1) + 2 * (i - 1) + (j - 1)
    }
    pub const fn strip_velocity_m_per_s(k: u32, strip: u32) -> u32 {
        if k == 1 { STRIP1_VELOCITY_M_PER_S + strip - 1 } else { 100 + 10 * (k - 1) + 2 + strip - 1 }
    }
    pub const fn contact_stiffness_n_per_m(k: u32, strip: u32) -> u32 {
        if k == 1 { STRIP1_CONTACT_STIFFNESS_N_PER_M + strip - 1 } else { 200 + 10 * (k - 1) + 5 + strip - 1 }
    }
}

/// Most pantographs the Catenary FMU serves.
pub const MAX_PANTOGRAPHS: usize = crate::sim::scenario::MAX_PANTOGRAPHS;

/// The Catenary FMU.
pub struct Catenary {
    resource_dir: Option<PathBuf>,
    physics: Option<Physics>,
    /// The equilibrium start's iteration so far (kept across the initializations of one
    /// initialization mode: each exchange of values with the pantograph is one iteration).
    start: Option<StartIteration>,
}

impl Fmi2Model for Catenary {
    const MODEL_IDENTIFIER: &'static str = "Catenary";

    fn info() -> ModelInfo {
        ModelInfo::contactline("Catenary", "Two-wire overhead catenary with implicit penalty contact at the pantograph's collector strips", 4.0)
    }

    fn guide() -> &'static str {
        include_str!("guide/Catenary.html")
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
            Variable::input(
                PANTOGRAPH_UPLIFT_N,
                "pantograph_uplift_n",
                157.3,
                "Mean uplift of the pantograph, from the Pantograph FMU (read at initialization: places the strips' working position and the equilibrium start's first guess)",
            )
            .unit(Unit::N)
            .min(0.0),
            Variable::input(
                PANTOGRAPH_STRIP_COUNT,
                "pantograph_strip_count",
                2.0,
                "Collector strips of each pantograph, 1 or 2, from the Pantograph FMU (read at initialization): 1 makes one contact per pantograph at position_m (a single-strip head; strip2_contact_force_n stays 0), 2 one at each strip",
            )
            .min(1.0)
            .max(2.0),
            Variable::parameter(START, "start", "equilibrium", "Start state: equilibrium (the joint static state with the pantograph, found through the exchange of values in initialization mode) or at-rest (the line in its static state, the strips' forces their static share of the uplift)"),
            Variable::parameter(CATENARY_MODEL, "catenary_model", Formulation::default().name(), "Formulation of the catenary's dynamics: fe-modal (the finite elements reduced to their modes, fast, every line file), modal (the paper's sine series, two uniform wires), fe (the finite elements themselves, the check) or fe-components (the finite elements stepped in their component modes, span by span: long lines)"),
            Variable::parameter(CONTACT_WIRE_HEIGHT_M, "contact_wire_height_m", 5.3, "Height of the contact wire's support level above rail level")
                .unit(Unit::M),
            Variable::parameter(
                USE_MODEL_CACHE,
                "use_model_cache",
                true,
                "Load the catenary's reduced model (fe-modal, fe-components, modal) from the user's model cache ($XDG_CACHE_HOME/contactline or ~/.cache/contactline), storing it there after building it; false: always build it",
            ),
            Variable::input(SPEED_KMH, "speed_kmh", 300.0, "Train speed (integrated to the position unless use_position_input)")
                .unit(Unit::KmPerH),
            Variable::input(PANTOGRAPH_POSITION_M, "pantograph_position_m", 0.0, "Position of strip 1 along the line (if use_position_input)")
                .unit(Unit::M),
            Variable::input(STRIP1_HEIGHT_M, "strip1_height_m", 5.3, "Height of collector strip 1 (its working position is at contact_wire_height_m)").unit(Unit::M),
            Variable::input(STRIP2_HEIGHT_M, "strip2_height_m", 5.3, "Height of collector strip 2 (its working position is at contact_wire_height_m)").unit(Unit::M),
            Variable::input(STRIP1_VELOCITY_M_PER_S, "strip1_velocity_m_per_s", 0.0, "Vertical velocity of strip 1 (extrapolates its height when it is one step old)").unit(Unit::MPerS),
            Variable::input(STRIP2_VELOCITY_M_PER_S, "strip2_velocity_m_per_s", 0.0, "Vertical velocity of strip 2").unit(Unit::MPerS),
            Variable::input(
                STRIP_TIME_S,
                "strip_time_s",
                -1.0,
                "Time at which the strip inputs hold, from the Pantograph FMU: the end of the step (Gauss-Seidel, pantograph first) or its start (Jacobi), when the heights are extrapolated over the step with the velocities; -1: not connected, they hold at the end",
            )
            .unit(Unit::S),
            Variable::input(
                START_ITERATION_ANSWERED,
                "start_iteration_answered",
                0.0,
                "The start_iteration the Pantograph FMU's strip heights answer (relaxed against its wire heights); the equilibrium start advances only on an answer to its latest iteration",
            ),
            Variable::output(STRIP1_CONTACT_FORCE_N, "strip1_contact_force_n", Type::Real, "Contact force on strip 1 (>= 0, pushes it down)")
                .unit(Unit::N),
            Variable::output(STRIP2_CONTACT_FORCE_N, "strip2_contact_force_n", Type::Real, "Contact force on strip 2 (>= 0, pushes it down)")
                .unit(Unit::N),
            Variable::output(WIRE1_HEIGHT_M, "wire1_height_m", Type::Real, "Contact wire height at strip 1, on the strips' footing").unit(Unit::M),
            Variable::output(WIRE2_HEIGHT_M, "wire2_height_m", Type::Real, "Contact wire height at strip 2, on the strips' footing").unit(Unit::M),
            Variable::output(POSITION_M, "position_m", Type::Real, "Position of strip 1 along the line").unit(Unit::M),
            Variable::output(MAX_SUPPORT_UPLIFT_M, "max_support_uplift_m", Type::Real, "Largest uplift of the contact wire at a support so far")
                .unit(Unit::M),
            Variable::output(STRIP1_CONTACT_STIFFNESS_N_PER_M, "strip1_contact_stiffness_n_per_m", Type::Real, "Derivative of strip 1's contact force with its height at a fixed wire: the penalty stiffness in contact, 0 out of it")
                .unit(Unit::NPerM),
            Variable::output(STRIP2_CONTACT_STIFFNESS_N_PER_M, "strip2_contact_stiffness_n_per_m", Type::Real, "The same for strip 2")
                .unit(Unit::NPerM),
            Variable::output(START_ITERATION, "start_iteration", Type::Real, "Iterations of the equilibrium start done in initialization mode (the wire-height outputs belong to the last)"),
            Variable::output(CONTACT_TIME_S, "contact_time_s", Type::Real, "Time at which the contact-force outputs hold (the end of the last step)").unit(Unit::S),
            Variable::output(CATENARY_SPEED_KMH, "catenary_speed_kmh", Type::Real, "The speed the pantograph is moved at (the Pantograph FMU checks it against its own speed_kmh)")
                .unit(Unit::KmPerH),
        ];
        for k in 1..=MAX_PANTOGRAPHS as u32 {
            let prefix = if k == 1 { String::new() } else { format!("pantograph{k}_") };
            for i in 1..=2u32 {
                for j in 1..=2u32 {
                    vars.push(
                        Variable::input(
                            start_stiffness_n_per_m(k, i, j),
                            &format!("{prefix}start_stiffness_{i}{j}_n_per_m"),
                            0.0,
                            &format!("From the Pantograph FMU (pantograph {k}): change of its strip {i}'s static force per metre the wire over its strip {j} rises (the equilibrium start's Newton step; 0: a plain fixed-point step)"),
                        )
                        .unit(Unit::NPerM),
                    );
                }
            }
        }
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
                    Variable::input(strip_velocity_m_per_s(k, i), &p(&format!("strip{i}_velocity_m_per_s")), 0.0, &format!("Vertical velocity of pantograph {k}'s collector strip {i}"))
                        .unit(Unit::MPerS),
                );
            }
            for i in 1..=2 {
                vars.push(
                    Variable::output(contact_stiffness_n_per_m(k, i), &p(&format!("strip{i}_contact_stiffness_n_per_m")), Type::Real, &format!("Penalty stiffness of pantograph {k}'s strip {i} in contact, 0 out of it"))
                        .unit(Unit::NPerM),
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
        Ok(Catenary { resource_dir: ctx.resource_dir.map(Path::to_path_buf), physics: None, start: None })
    }

    fn check(&self, var: &Variable, value: &Value) -> Result<(), String> {
        super::limits::check_range(RANGES, var, value)?;
        match (var.vr, value) {
            (vr::CONTACT_STIFFNESS_N_PER_M, Value::Real(k)) if *k <= 0.0 => Err("must be > 0".into()),
            (vr::PANTOGRAPH_STRIP_COUNT, Value::Real(n)) if *n != 1.0 && *n != 2.0 => Err(format!("{} strips: a pantograph has 1 or 2", crate::limits::short(*n))),
            (vr::CATENARY_FILE, Value::String(f)) if f.len() > super::limits::MAX_PATH_BYTES => {
                Err(format!("a path of {} bytes is longer than the limit of {}", f.len(), super::limits::MAX_PATH_BYTES))
            }
            (vr::START, Value::String(s)) => s.parse::<crate::sim::scenario::StartState>().map(|_| ()),
            (vr::CATENARY_MODEL, Value::String(s)) => s.parse::<Formulation>().map(|_| ()),
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let mut p = build(v, self.resource_dir.as_deref())?;
        if v.string(vr::START).parse::<crate::sim::scenario::StartState>()? == crate::sim::scenario::StartState::Equilibrium {
            let it = settle_start(&mut p, v, self.start.take())?;
            publish_contacts(&p, v, &it.forces, 0.0);
            v.set_real(vr::START_ITERATION, it.count as f64);

            self.start = Some(it);
        } else {
            self.start = None;
            publish_initial(&p, v);
            v.set_real(vr::START_ITERATION, 0.0);
        }
        self.physics = Some(p);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), String> {
        let p = self.physics.as_mut().ok_or("not initialized")?;
        step(p, v, t, h)
    }

    fn save_state(&self) -> Vec<u8> {
        self.physics.as_ref().map(|p| p.state()).unwrap_or_default()
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.physics = if bytes.is_empty() { None } else { Some(Physics::restore(bytes)?) };
        Ok(())
    }
}

/// Range of each Real parameter and input the physics is built for (see [`super::limits`]):
/// the FMU's own, then every pantograph's, the same for each of them (pantograph k's strip
/// heights and velocities, its start stiffnesses, and for k ≥ 2 its offset behind pantograph 1;
/// a pantograph-2 strip height of 1e300 was accepted while pantograph 1's was refused).
pub const RANGES: &[super::limits::Range] = &{
    const OWN: [super::limits::Range; 7] = [
        (vr::CONTACT_STIFFNESS_N_PER_M, 1.0, 1.0e9),
        (vr::START_POSITION_M, -1.0e6, 1.0e6),
        (vr::STRIP_OFFSET_M, 0.0, 100.0),
        (vr::PANTOGRAPH_UPLIFT_N, 0.0, 1.0e4),
        (vr::CONTACT_WIRE_HEIGHT_M, -1.0e3, 1.0e3),
        (vr::SPEED_KMH, -2000.0, 2000.0),
        (vr::PANTOGRAPH_POSITION_M, -1.0e6, 1.0e6),
    ];
    /// Per pantograph: 2 strip heights, 2 strip velocities, 4 start stiffnesses, its offset.
    const PER: usize = 9;
    let mut out = [(0u32, 0.0f64, 0.0f64); OWN.len() + PER * MAX_PANTOGRAPHS];
    let mut i = 0;
    while i < OWN.len() {
        out[i] = OWN[i];
        i += 1;
    }
    let mut k = 1u32;
    while k as usize <= MAX_PANTOGRAPHS {
        let base = OWN.len() + PER * (k as usize - 1);
        let mut s = 1u32;
        while s <= 2 {
            out[base + s as usize - 1] = (vr::strip_height_m(k, s), -1.0e3, 1.0e3);
            out[base + 2 + s as usize - 1] = (vr::strip_velocity_m_per_s(k, s), -1.0e3, 1.0e3);
            let mut j = 1u32;
            while j <= 2 {
                out[base + 4 + 2 * (s as usize - 1) + j as usize - 1] = (vr::start_stiffness_n_per_m(k, s, j), -1.0e9, 1.0e9);
                j += 1;
            }
            s += 1;
        }
        // pantograph 1 has no offset: its slot repeats its first strip height
        out[base + 8] = if k == 1 { (vr::strip_height_m(1, 1), -1.0e3, 1.0e3) } else { (vr::PANTOGRAPH_OFFSET_M + k - 2, 0.0, crate::catenary::line::limits::MAX_LINE_LENGTH_M) };
        k += 1;
    }
    out
};

/// Resolves `catenary_file`: relative paths inside the FMU's resources folder, or an absolute
/// path (the policy of [`super::limits`]); the file is checked when it is read.
pub fn resolve_catenary_file(name: &str, resource_dir: Option<&Path>) -> Result<Option<PathBuf>, String> {
    super::limits::resolve_resource_file(name, resource_dir, "catenary_file")
}

// ----- the mapping to physics -----

use crate::catenary::{CatenarySpec, CatenaryState, Formulation, PenaltyContact, PointForce};

use super::limits::MAX_CONTACT_FORCE_N;

/// The catenary, the moving pantograph positions and the contact settings.
pub struct Physics {
    spec_json: String,
    formulation: Formulation,
    cat: Box<dyn CatenaryState>,
    /// Length of the line, m, and its number of interior supports.
    line_m: f64,
    supports: usize,
    /// [position, contact stiffness, strip spacing, working offset, wire support height, max uplift]
    scalars: [f64; 6],
    /// Each pantograph's distance behind pantograph 1 (0 for pantograph 1), m.
    behind_m: Vec<f64>,
    /// Contacts per pantograph: 1 (a single-strip head, at its position) or 2.
    strips: usize,
}

impl Physics {
    /// The contacts of all pantographs, strip heights `z[k]` (above rail level), in order.
    fn contacts(&self, z: &[[f64; 2]]) -> Vec<PenaltyContact> {
        let [x, kc, spacing, offset, h0, _] = self.scalars;
        let at = |xk: f64, dx: f64, zi: f64| PenaltyContact { x_m: xk + dx, z_m: zi - h0 + offset, stiffness_n_per_m: kc };
        let mut out = Vec::with_capacity(self.strips * z.len());
        for (zk, b) in z.iter().zip(&self.behind_m) {
            let xk = x - b;
            if self.strips == 1 {
                out.push(at(xk, 0.0, zk[0]));
            } else {
                out.push(at(xk, 0.5 * spacing, zk[0]));
                out.push(at(xk, -0.5 * spacing, zk[1]));
            }
        }
        out
    }
    /// Everything the physics was built from, as text (the equilibrium start's iteration
    /// continues only while this stays the same).
    fn key(&self, speed_kmh: f64) -> String {
        let bits: Vec<u64> = self.scalars.iter().chain(&self.behind_m).chain([&speed_kmh, &(self.strips as f64)]).map(|x| x.to_bits()).collect();
        format!("{} {:?} {}", self.formulation.name(), bits, self.spec_json)
    }
    fn state(&self) -> Vec<u8> {
        let mut f = self.scalars.to_vec();
        f.push(self.behind_m.len() as f64);
        f.extend(&self.behind_m);
        f.push(self.formulation.code());
        f.push(self.strips as f64);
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
        if !(np >= 1.0 && np <= MAX_PANTOGRAPHS as f64 && np.fract() == 0.0) || f.len() < 9 + np as usize {
            return Err(bad());
        }
        let np = np as usize;
        let formulation = Formulation::from_code(f[7 + np]).ok_or_else(bad)?;
        let strips = match f[8 + np] {
            x if x == 1.0 => 1,
            x if x == 2.0 => 2,
            _ => return Err(bad()),
        };
        let model = super::models::catenary_model(json, formulation, true)?;
        let mut cat = model.clone().start();
        cat.restore(&f[9 + np..])?;
        Ok(Physics {
            spec_json: json.to_string(),
            formulation,
            cat,
            line_m: model.layout().length_m,
            supports: model.support_x_m().len(),
            scalars: f[..6].try_into().map_err(|_| bad())?,
            behind_m: f[7..7 + np].to_vec(),
            strips,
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
    let formulation: Formulation = v.string(vr::CATENARY_MODEL).parse().map_err(|e| format!("catenary_model: {e}"))?;
    let json = serde_json::to_string(&spec).map_err(|e| e.to_string())?;
    let model = super::models::catenary_model(&json, formulation, v.boolean(vr::USE_MODEL_CACHE)).map_err(|e| format!("catenary_model = {}: {e}", formulation.name()))?;
    let kc = v.real(vr::CONTACT_STIFFNESS_N_PER_M);
    let uplift = v.real(vr::PANTOGRAPH_UPLIFT_N);
    let strips = if v.real(vr::PANTOGRAPH_STRIP_COUNT) == 1.0 { 1 } else { 2 };
    let offset = crate::sim::run::working_height_m(model.as_ref(), uplift, strips, kc);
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
    let p = Physics {
        spec_json: json,
        formulation,
        line_m: model.layout().length_m,
        supports: model.support_x_m().len(),
        cat: model.clone().start(),
        scalars,
        behind_m,
        strips,
    };
    Ok(p)
}

/// The strip-height inputs of every pantograph.
fn strip_heights(p: &Physics, v: &Values) -> Vec<[f64; 2]> {
    (1..=p.behind_m.len() as u32).map(|k| [v.real(vr::strip_height_m(k, 1)), v.real(vr::strip_height_m(k, 2))]).collect()
}

/// Outputs at initialization (`start` = at-rest): each pantograph's static uplift shared by
/// its strips, the line in its static state.
fn publish_initial(p: &Physics, v: &mut Values) {
    let f = v.real(vr::PANTOGRAPH_UPLIFT_N) / p.strips as f64;
    let h0 = p.scalars[4];
    let x = p.scalars[0];
    // a single strip at the position, two at ± half the spacing
    let dx = if p.strips == 1 { 0.0 } else { 0.5 * p.scalars[2] };
    for (k, b) in (1..).zip(&p.behind_m) {
        let xk = x - b;
        v.set_real(vr::contact_force_n(k, 1), f);
        v.set_real(vr::contact_force_n(k, 2), if p.strips == 1 { 0.0 } else { f });
        v.set_real(vr::wire_height_m(k, 1), h0 - p.scalars[3] + p.cat.height_m(xk + dx));
        v.set_real(vr::wire_height_m(k, 2), h0 - p.scalars[3] + p.cat.height_m(xk - dx));
        v.set_real(vr::position_m(k), xk);
    }
    publish_common(p, v, &vec![f; p.strips * p.behind_m.len()], 0.0);
    v.set_real(vr::MAX_SUPPORT_UPLIFT_M, 0.0);
}

/// The equilibrium start so far: its iteration count, the forces the line is settled under,
/// the wire heights under the strips that gives (relative to the support level) and the line's
/// static compliance there.
pub struct StartIteration {
    key: String,
    count: u32,
    forces: Vec<f64>,
    wire: Vec<f64>,
    /// Per pantograph, ∂(wire height over strip i)/∂(force on strip j) of the settled line, m/N
    /// (row-major 2×2).
    compliance: Vec<[f64; 4]>,
}

/// One iteration of the joint static equilibrium of [`crate::sim::run::Coupled::settle`], the
/// catenary's half. Each iteration settles the line under forces F, giving the wire heights w
/// over the strips and the line's static compliance C = ∂w/∂F there. When the Pantograph FMU's
/// strip heights answer the latest iteration (`start_iteration_answered` = `start_iteration`),
/// it has relaxed against w exactly as the run's start does, and its strips' penalty forces
/// against that wire are G(F), the run's fixed-point map. With the pantograph's static
/// stiffness K = ∂G/∂w (`start_stiffness_ij_n_per_m`) the next forces are Newton's step for
/// F = G(F): F + (I − K·C)⁻¹·(G − F) (K = 0 gives the run's plain step G). Newton's step lands
/// on the run's fixed point to the map's slight nonlinearity in one answer, whatever order the
/// master exchanges the values in. The first iteration (or after a parameter change) settles
/// the line under each strip's share of the uplift, as the run's does; strip heights that
/// answer no iteration, or an older one, repeat the last.
fn settle_start(p: &mut Physics, v: &Values, last: Option<StartIteration>) -> Result<StartIteration, String> {
    let speed = v.real(vr::SPEED_KMH);
    let key = p.key(speed);
    let contacts = p.contacts(&strip_heights(p, v));
    let answered = v.real(vr::START_ITERATION_ANSWERED);
    let (count, forces) = match last {
        Some(it) if it.key == key && answered == it.count as f64 && p.strips == 1 => {
            // one contact per pantograph: Newton's step F + (G − F)/(1 − K·C)
            let mut next = Vec::with_capacity(contacts.len());
            for (k, c) in (1..).zip(&it.compliance) {
                let s = k as usize - 1;
                let g = contacts[s].stiffness_n_per_m * (contacts[s].z_m - it.wire[s]).max(0.0);
                let d = 1.0 - v.real(vr::start_stiffness_n_per_m(k, 1, 1)) * c[0];
                let r = g - it.forces[s];
                let step = if d.is_finite() && d.abs() > 1e-6 { r / d } else { r };
                next.push((it.forces[s] + step).max(0.0));
            }
            (it.count + 1, next)
        }
        Some(it) if it.key == key && answered == it.count as f64 => {
            let mut next = Vec::with_capacity(contacts.len());
            for (k, c) in (1..).zip(&it.compliance) {
                let s = 2 * (k as usize - 1);
                let g: Vec<f64> = (s..s + 2).map(|j| contacts[j].stiffness_n_per_m * (contacts[j].z_m - it.wire[j]).max(0.0)).collect();
                let stiff = |i: u32, j: u32| v.real(vr::start_stiffness_n_per_m(k, i, j));
                // J = K·C, then (I − J) d = G − F by Cramer's rule
                let kk = [stiff(1, 1), stiff(1, 2), stiff(2, 1), stiff(2, 2)];
                let j = [kk[0] * c[0] + kk[1] * c[2], kk[0] * c[1] + kk[1] * c[3], kk[2] * c[0] + kk[3] * c[2], kk[2] * c[1] + kk[3] * c[3]];
                let (a, b, cc, d) = (1.0 - j[0], -j[1], -j[2], 1.0 - j[3]);
                let det = a * d - b * cc;
                let r = [g[0] - it.forces[s], g[1] - it.forces[s + 1]];
                let step = if det.is_finite() && det.abs() > 1e-6 { [(d * r[0] - b * r[1]) / det, (a * r[1] - cc * r[0]) / det] } else { r };
                next.extend([(it.forces[s] + step[0]).max(0.0), (it.forces[s + 1] + step[1]).max(0.0)]);
            }
            (it.count + 1, next)
        }
        Some(it) if it.key == key => (it.count, it.forces),
        _ => (1, vec![v.real(vr::PANTOGRAPH_UPLIFT_N) / p.strips as f64; contacts.len()]),
    };
    let settle = |cat: &mut dyn CatenaryState, forces: &[f64]| -> Result<Vec<f64>, String> {
        let loads: Vec<PointForce> = contacts.iter().zip(forces).map(|(c, &f)| PointForce { x_m: c.x_m, force_n: f }).collect();
        cat.settle(&loads, speed / 3.6);
        let wire = cat.contact_heights_m().to_vec();
        if wire.len() != forces.len() || wire.iter().any(|w| !w.is_finite()) {
            return Err("the line did not settle under the strips' forces".into());
        }
        Ok(wire)
    };
    // the compliance by a newton more on each strip, on a copy of the line
    let mut probe = p.cat.clone_box();
    let wire = settle(p.cat.as_mut(), &forces)?;
    // (one strip: its compliance alone, in ck[0])
    let ns = p.strips;
    let mut compliance = vec![[0.0; 4]; p.behind_m.len()];
    for (k, ck) in compliance.iter_mut().enumerate() {
        for j in 0..ns {
            let mut f = forces.clone();
            f[ns * k + j] += 1.0;
            let w = settle(probe.as_mut(), &f)?;
            for i in 0..ns {
                ck[2 * i + j] = w[ns * k + i] - wire[ns * k + i];
            }
        }
    }
    Ok(StartIteration { key, count, forces, wire, compliance })
}

/// The outputs of the contacts after a step or a settle: each strip's force, the wire height over
/// it (on the strips' footing: a strip at its working position reads `contact_wire_height_m`),
/// each pantograph's position, the time they hold at and the largest support uplift so far.
fn publish_contacts(p: &Physics, v: &mut Values, forces: &[f64], time_s: f64) {
    let (h0, offset) = (p.scalars[4], p.scalars[3]);
    let wire = p.cat.contact_heights_m();
    let ns = p.strips;
    for (k, b) in (1..).zip(&p.behind_m) {
        let j = ns * (k as usize - 1);
        // a single strip: its force on strip 1 (strip 2 none), the wire over it on both
        v.set_real(vr::contact_force_n(k, 1), forces[j]);
        v.set_real(vr::contact_force_n(k, 2), if ns == 1 { 0.0 } else { forces[j + 1] });
        v.set_real(vr::wire_height_m(k, 1), wire[j] + h0 - offset);
        v.set_real(vr::wire_height_m(k, 2), wire[j + ns - 1] + h0 - offset);
        v.set_real(vr::position_m(k), p.scalars[0] - b);
    }
    publish_common(p, v, forces, time_s);
    v.set_real(vr::MAX_SUPPORT_UPLIFT_M, p.scalars[5]);
}

/// The outputs every call writes: each strip's contact stiffness, the time the outputs hold,
/// the speed.
fn publish_common(p: &Physics, v: &mut Values, forces: &[f64], time_s: f64) {
    let kc = p.scalars[1];
    let ns = p.strips;
    for k in 1..=p.behind_m.len() as u32 {
        for i in 1..=2u32 {
            // a single strip reports its stiffness on both (the Pantograph FMU reads strip 1's)
            let f = forces[ns * (k as usize - 1) + (i as usize - 1).min(ns - 1)];
            v.set_real(vr::contact_stiffness_n_per_m(k, i), if f > 0.0 { kc } else { 0.0 });
        }
    }
    v.set_real(vr::CONTACT_TIME_S, time_s);
    v.set_real(vr::CATENARY_SPEED_KMH, v.real(vr::SPEED_KMH));
}

/// Inputs → one communication step of the physics → outputs.
///
/// The strips' heights hold at `strip_time_s`: at the end of the step when the pantograph has
/// run first, else at its start, and then each is extrapolated to the end with its velocity.
fn step(p: &mut Physics, v: &mut Values, t: f64, h: f64) -> Result<(), String> {
    if h > crate::sim::run::MAX_DT_S {
        return Err(format!("communicationStepSize {h} s is beyond the {} s the contact is stable at", crate::sim::run::MAX_DT_S));
    }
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
    let ts = v.real(vr::STRIP_TIME_S);
    let lag = if ts >= 0.0 { ((t + h) - ts).clamp(0.0, h) } else { 0.0 };
    let mut z = strip_heights(p, v);
    if lag > 0.0 {
        for (k, zk) in (1..).zip(z.iter_mut()) {
            for (i, zi) in (1..).zip(zk.iter_mut()) {
                *zi += lag * v.real(vr::strip_velocity_m_per_s(k, i));
            }
        }
    }
    let contacts = p.contacts(&z);
    let f = p.cat.step_with_contacts(h, &[], &contacts).to_vec();
    if let Some((j, fj)) = f.iter().enumerate().find(|(_, fj)| !(fj.abs() <= MAX_CONTACT_FORCE_N)) {
        return Err(format!(
            "the contact force on pantograph {} strip {} would be {fj} N, beyond the physical bound of {MAX_CONTACT_FORCE_N} N (strip height {} m: is the coupling unstable?)",
            j / p.strips + 1,
            j % p.strips + 1,
            z[j / p.strips][j % p.strips]
        ));
    }
    p.scalars[5] = (0..p.supports).map(|j| p.cat.support_uplift_at_m(j)).fold(p.scalars[5], f64::max);
    publish_contacts(p, v, &f, t + h);
    Ok(())
}
