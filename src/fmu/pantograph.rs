//! The Pantograph FMU adapter: variable table + mapping to the pantograph physics
//! ([`crate::pantograph`]: the paper's multibody frame or a lumped preset).
//!
//! Strip heights are given above rail level: the strips' working position is at
//! `working_height_m`, and the outputs add each strip's displacement from it.
//!
//! Mean uplift: with `aerodynamic_uplift` (the default) it follows the input `speed_kmh` as
//! `uplift_static_n + uplift_aero_n_per_kmh2·v²` (EN 50367: 70 N + 0.00097·v²), the static part
//! from the raising drive, the aerodynamic part from the air; without, it is `uplift_n`, all
//! static. The model is built in equilibrium with the uplift at initialization.
//! `roof_force_n` is the force the frame base puts on the roof (down): the pantograph's weight,
//! the static part of the uplift, and the dynamic forces through the frame
//! ([`crate::pantograph::Pantograph::roof_force_n`]).

use crate::fmi2::{
    decode_f64s, encode_f64s, Fmi2Model, InstantiateContext, ModelInfo, Type, Unit, Value, Values,
    Variable,
};

/// Value references (part of the FMU's interface: never renumber, only add).
pub mod vr {
    // parameters 0..
    pub const PRESET: u32 = 0;
    pub const UPLIFT_N: u32 = 1;
    pub const CONTACT_STIFFNESS_N_PER_M: u32 = 2;
    pub const WORKING_HEIGHT_M: u32 = 3;
    pub const AERODYNAMIC_UPLIFT: u32 = 4;
    pub const UPLIFT_STATIC_N: u32 = 5;
    pub const UPLIFT_AERO_N_PER_KMH2: u32 = 6;
    // inputs 100..
    pub const STRIP1_CONTACT_FORCE_N: u32 = 100;
    pub const STRIP2_CONTACT_FORCE_N: u32 = 101;
    pub const ROOF_DISPLACEMENT_M: u32 = 102;
    pub const ROOF_VELOCITY_M_PER_S: u32 = 103;
    pub const SPEED_KMH: u32 = 104;
    // outputs 200..
    pub const STRIP1_HEIGHT_M: u32 = 200;
    pub const STRIP2_HEIGHT_M: u32 = 201;
    pub const STRIP1_VELOCITY_M_PER_S: u32 = 202;
    pub const STRIP2_VELOCITY_M_PER_S: u32 = 203;
    pub const STRIP_COUNT: u32 = 204;
    pub const ROOF_FORCE_N: u32 = 205;
}

/// Range of each Real parameter and input the physics is built for (see [`super::limits`]).
pub const RANGES: &[super::limits::Range] = &[
    (vr::UPLIFT_N, 0.0, 1.0e4),
    (vr::CONTACT_STIFFNESS_N_PER_M, 1.0, 1.0e9),
    (vr::WORKING_HEIGHT_M, -1.0e3, 1.0e3),
    (vr::STRIP1_CONTACT_FORCE_N, -1.0e6, 1.0e6),
    (vr::STRIP2_CONTACT_FORCE_N, -1.0e6, 1.0e6),
    (vr::ROOF_DISPLACEMENT_M, -100.0, 100.0),
    (vr::ROOF_VELOCITY_M_PER_S, -1.0e3, 1.0e3),
];

/// Presets the `preset` parameter accepts.
pub const PRESETS: &[&str] = &crate::pantograph::PRESETS;

/// The Pantograph FMU: physics exists after initialization.
pub struct Pantograph {
    physics: Option<Physics>,
}

impl Fmi2Model for Pantograph {
    const MODEL_IDENTIFIER: &'static str = "Pantograph";

    fn info() -> ModelInfo {
        ModelInfo::contactline("Pantograph", "Single-arm high-speed pantograph (collector strips' heights under contact forces and roof motion)", 10.0)
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        vec![
            Variable::parameter(PRESET, "preset", "multibody", "Pantograph model: multibody (the paper's frame, eqs. 1-7), en50318-2002, benchmark-3mass or dsa380"),
            Variable::parameter(WORKING_HEIGHT_M, "working_height_m", 5.3, "Height of the strips' working position above rail level")
                .unit(Unit::M),
            Variable::parameter(
                UPLIFT_N,
                "uplift_n",
                157.3,
                "Mean uplift force on the head if aerodynamic_uplift is false (all of it static; 157.3 N: EN 50367 AC target at 300 km/h)",
            )
            .unit(Unit::N)
            .min(0.0),
            Variable::parameter(
                AERODYNAMIC_UPLIFT,
                "aerodynamic_uplift",
                true,
                "If true the mean uplift follows the speed input: uplift_static_n + uplift_aero_n_per_kmh2 * speed_kmh^2 (EN 50367); else uplift_n",
            ),
            Variable::parameter(UPLIFT_STATIC_N, "uplift_static_n", 70.0, "Static part of the mean uplift (raising drive), if aerodynamic_uplift")
                .unit(Unit::N)
                .min(0.0),
            Variable::parameter(
                UPLIFT_AERO_N_PER_KMH2,
                "uplift_aero_n_per_kmh2",
                0.00097,
                "Aerodynamic coefficient c of the uplift c * v^2 (v in km/h, force in N), if aerodynamic_uplift",
            )
            .min(0.0),
            Variable::parameter(
                CONTACT_STIFFNESS_N_PER_M,
                "contact_stiffness_n_per_m",
                50000.0,
                "Penalty stiffness of the strip-wire contact (same value as in the Catenary FMU)",
            )
            .unit(Unit::NPerM)
            .min(0.0),
            Variable::input(STRIP1_CONTACT_FORCE_N, "strip1_contact_force_n", 0.0, "Contact force on strip 1 (pushes the strip down)")
                .unit(Unit::N),
            Variable::input(STRIP2_CONTACT_FORCE_N, "strip2_contact_force_n", 0.0, "Contact force on strip 2 (pushes the strip down)")
                .unit(Unit::N),
            Variable::input(ROOF_DISPLACEMENT_M, "roof_displacement_m", 0.0, "Vertical displacement of the car roof (frame base)")
                .unit(Unit::M),
            Variable::input(ROOF_VELOCITY_M_PER_S, "roof_velocity_m_per_s", 0.0, "Vertical velocity of the car roof")
                .unit(Unit::MPerS),
            Variable::input(SPEED_KMH, "speed_kmh", 300.0, "Train speed (sets the aerodynamic part of the uplift)")
                .unit(Unit::KmPerH)
                .min(0.0),
            Variable::output(STRIP1_HEIGHT_M, "strip1_height_m", Type::Real, "Height of collector strip 1 above rail level")
                .unit(Unit::M),
            Variable::output(STRIP2_HEIGHT_M, "strip2_height_m", Type::Real, "Height of collector strip 2 above rail level")
                .unit(Unit::M),
            Variable::output(STRIP1_VELOCITY_M_PER_S, "strip1_velocity_m_per_s", Type::Real, "Vertical velocity of strip 1")
                .unit(Unit::MPerS),
            Variable::output(STRIP2_VELOCITY_M_PER_S, "strip2_velocity_m_per_s", Type::Real, "Vertical velocity of strip 2")
                .unit(Unit::MPerS),
            Variable::output(STRIP_COUNT, "strip_count", Type::Integer, "Number of collector strips (1 or 2)"),
            Variable::output(
                ROOF_FORCE_N,
                "roof_force_n",
                Type::Real,
                "Vertical force of the frame base on the roof (down positive): weight, static uplift, inertia and contact forces through the frame, less the aerodynamic uplift",
            )
            .unit(Unit::N),
        ]
    }

    fn instantiate(_ctx: &InstantiateContext<'_>) -> Result<Self, String> {
        Ok(Pantograph { physics: None })
    }

    fn check(&self, var: &Variable, value: &Value) -> Result<(), String> {
        super::limits::check_range(RANGES, var, value)?;
        match (var.vr, value) {
            (vr::PRESET, Value::String(s)) if !PRESETS.contains(&s.as_str()) => {
                Err(format!("unknown preset (known: {})", PRESETS.join(", ")))
            }
            (vr::CONTACT_STIFFNESS_N_PER_M, Value::Real(k)) if *k <= 0.0 => Err("must be > 0".into()),
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let p = build(v)?;
        publish(&p, v);
        self.physics = Some(p);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64) -> Result<(), String> {
        let p = self.physics.as_mut().ok_or("not initialized")?;
        step(p, v, h)
    }

    fn save_state(&self) -> Vec<u8> {
        encode_f64s(&self.physics.as_ref().map(|p| p.state()).unwrap_or_default())
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let xs = decode_f64s(bytes)?;
        match &mut self.physics {
            // The same pantograph (the usual rollback): restore in place, no rebuild.
            Some(p) if xs.len() > 3 && p.same_build(&xs[..3]) => p.panto.restore(&xs[3..]),
            _ => {
                self.physics = if xs.is_empty() { None } else { Some(Physics::restore(&xs)?) };
                Ok(())
            }
        }
    }
}

// ----- the mapping to physics -----

/// The pantograph and what it was built from (kept in the state, so that a fresh instance can
/// take a serialized state).
pub struct Physics {
    preset: usize,
    uplift_n: f64,
    working_height_m: f64,
    panto: Box<dyn crate::pantograph::Pantograph>,
}

impl Physics {
    fn new(preset: usize, uplift_n: f64, working_height_m: f64) -> Result<Self, String> {
        let spec = crate::pantograph::PantographSpec::preset(PRESETS[preset]).map_err(|e| e.to_string())?;
        let panto = spec.build(uplift_n).map_err(|e| format!("uplift_n = {uplift_n}: {e}"))?;
        Ok(Physics { preset, uplift_n, working_height_m, panto })
    }
    /// Whether a state header (preset, uplift, working height) names this very pantograph.
    fn same_build(&self, header: &[f64]) -> bool {
        header == [self.preset as f64, self.uplift_n, self.working_height_m]
    }
    fn state(&self) -> Vec<f64> {
        let mut s = vec![self.preset as f64, self.uplift_n, self.working_height_m];
        s.extend(self.panto.state());
        s
    }
    fn restore(s: &[f64]) -> Result<Self, String> {
        let [preset, uplift, wh, rest @ ..] = s else { return Err(format!("pantograph state has {} values, too few", s.len())) };
        if !(*preset >= 0.0 && (*preset as usize) < PRESETS.len() && preset.fract() == 0.0) {
            return Err(format!("pantograph state names preset {preset}, not one of {}", PRESETS.len()));
        }
        let mut p = Physics::new(*preset as usize, *uplift, *wh)?;
        p.panto.restore(rest)?;
        Ok(p)
    }
}

/// The uplift's (static, aerodynamic) parts for the present parameters and speed input, N.
fn uplift_parts(v: &Values) -> (f64, f64) {
    if v.boolean(vr::AERODYNAMIC_UPLIFT) {
        let s = v.real(vr::SPEED_KMH);
        (v.real(vr::UPLIFT_STATIC_N), v.real(vr::UPLIFT_AERO_N_PER_KMH2) * s * s)
    } else {
        (v.real(vr::UPLIFT_N), 0.0)
    }
}

/// Parameters (and initial inputs) → physics, at initialization.
fn build(v: &Values) -> Result<Physics, String> {
    let name = v.string(vr::PRESET);
    let preset = PRESETS.iter().position(|p| *p == name).ok_or_else(|| format!("preset = {name:?}: unknown (known: {})", PRESETS.join(", ")))?;
    let (st, aero) = uplift_parts(v);
    let mut p = Physics::new(preset, st + aero, v.real(vr::WORKING_HEIGHT_M))?;
    p.panto.set_uplift_n(st, aero);
    Ok(p)
}

/// Inputs → one communication step of the physics → outputs.
fn step(p: &mut Physics, v: &mut Values, h: f64) -> Result<(), String> {
    let forces = [v.real(vr::STRIP1_CONTACT_FORCE_N), v.real(vr::STRIP2_CONTACT_FORCE_N)];
    let n = p.panto.strip_count();
    let roof = crate::pantograph::RoofMotion { displacement_m: v.real(vr::ROOF_DISPLACEMENT_M), velocity_m_s: v.real(vr::ROOF_VELOCITY_M_PER_S) };
    let (st, aero) = uplift_parts(v);
    p.panto.set_uplift_n(st, aero);
    p.panto.step(h, roof, &forces[..n]);
    publish(p, v);
    Ok(())
}

fn publish(p: &Physics, v: &mut Values) {
    let n = p.panto.strip_count();
    // A single-strip head reports its one strip on both outputs.
    let (a, b) = (0, if n > 1 { 1 } else { 0 });
    v.set_real(vr::STRIP1_HEIGHT_M, p.working_height_m + p.panto.strip_displacement_m(a));
    v.set_real(vr::STRIP2_HEIGHT_M, p.working_height_m + p.panto.strip_displacement_m(b));
    v.set_real(vr::STRIP1_VELOCITY_M_PER_S, p.panto.strip_velocity_m_s(a));
    v.set_real(vr::STRIP2_VELOCITY_M_PER_S, p.panto.strip_velocity_m_s(b));
    v.set_integer(vr::STRIP_COUNT, n as i32);
    v.set_real(vr::ROOF_FORCE_N, p.panto.roof_force_n());
}
