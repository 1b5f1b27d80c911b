//! The TrainBody FMU adapter: variable table + mapping to the car-body physics
//! ([`crate::vehicle::CarBody`]: bounce and pitch on the secondary suspension, excited by the
//! track through the bogies).
//!
//! The car's centre starts at `start_position_m` along the line and moves with the input
//! `speed_kmh` (held over each step). Up to four pantographs stand on its roof at
//! `pantographk_position_m` along the car (+ forward of the centre); each gives its
//! `roofk_force_n` (down, as Pantograph.fmu's `roof_force_n`) and gets `roofk_displacement_m`
//! and `roofk_velocity_m_per_s` back. The car starts at rest in its static state on the track
//! under the roof forces present at initialization (connect them before leaving
//! initialization mode, as libcosim's initialization does); roof displacements are measured
//! from that state. Track: the built-in irregularity of standard deviation
//! `irregularity_std_m` (0: a level track), or `irregularity_file` (CSV `x_m,z_m`; relative
//! paths are looked up in the FMU's resources).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::fmi2::{decode_f64s, encode_f64s, Fmi2Model, InstantiateContext, ModelInfo, Type, Unit, Value, Values, Variable};
use crate::vehicle::{CarBody, CarBodySpec, TrackProfile, MAX_MOUNTS};

/// Value references (part of the FMU's interface: never renumber, only add).
pub mod vr {
    // parameters 0..
    pub const MASS_KG: u32 = 0;
    pub const PITCH_INERTIA_KG_M2: u32 = 1;
    pub const BOGIE_SPACING_M: u32 = 2;
    pub const SECONDARY_STIFFNESS_N_PER_M: u32 = 3;
    pub const SECONDARY_DAMPING_N_S_PER_M: u32 = 4;
    pub const WHEELBASE_M: u32 = 5;
    pub const START_POSITION_M: u32 = 6;
    pub const IRREGULARITY_STD_M: u32 = 7;
    pub const IRREGULARITY_FILE: u32 = 8;
    pub const PANTOGRAPH_COUNT: u32 = 9;
    /// pantograph k's position along the car: 10 + k − 1 (k = 1…4)
    pub const PANTOGRAPH_POSITION_M: u32 = 10;
    // inputs 100..
    pub const SPEED_KMH: u32 = 100;
    /// pantograph k's roof force: 101 + k − 1
    pub const ROOF_FORCE_N: u32 = 101;
    // outputs 200..
    /// roof displacement under pantograph k: 200 + k − 1
    pub const ROOF_DISPLACEMENT_M: u32 = 200;
    /// roof velocity under pantograph k: 210 + k − 1
    pub const ROOF_VELOCITY_M_PER_S: u32 = 210;
    pub const BOUNCE_M: u32 = 220;
    pub const PITCH_RAD: u32 = 221;
    pub const POSITION_M: u32 = 222;
    pub const FRONT_BOGIE_M: u32 = 223;
    pub const REAR_BOGIE_M: u32 = 224;
}

/// The TrainBody FMU: physics exists after initialization.
pub struct TrainBody {
    resource_dir: Option<PathBuf>,
    physics: Option<Physics>,
}

impl Fmi2Model for TrainBody {
    const MODEL_IDENTIFIER: &'static str = "TrainBody";

    fn info() -> ModelInfo {
        ModelInfo::contactline(
            "TrainBody",
            "Car body (bounce and pitch on the secondary suspension) excited by the vertical track irregularity, carrying up to four pantographs on its roof",
            // any step: fmpy.simulate_fmu with its defaults steps it at 16 ms
            10.0,
        )
    }

    fn guide() -> &'static str {
        include_str!("guide/TrainBody.html")
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        let d = CarBodySpec::default();
        let mut v = vec![
            Variable::parameter(MASS_KG, "mass_kg", d.mass_kg, "Car body mass").unit(Unit::Kg).min(0.0),
            Variable::parameter(PITCH_INERTIA_KG_M2, "pitch_inertia_kg_m2", d.pitch_inertia_kg_m2, "Car body pitch moment of inertia about its centre of mass").unit(Unit::KgM2).min(0.0),
            Variable::parameter(BOGIE_SPACING_M, "bogie_spacing_m", d.bogie_spacing_m, "Distance between the two bogie centres").unit(Unit::M).min(0.0),
            Variable::parameter(SECONDARY_STIFFNESS_N_PER_M, "secondary_stiffness_n_per_m", d.secondary_stiffness_n_per_m, "Vertical secondary suspension stiffness of one bogie (both air springs)")
                .unit(Unit::NPerM)
                .min(0.0),
            Variable::parameter(SECONDARY_DAMPING_N_S_PER_M, "secondary_damping_n_s_per_m", d.secondary_damping_n_s_per_m, "Vertical secondary suspension damping of one bogie")
                .unit(Unit::NSPerM)
                .min(0.0),
            Variable::parameter(WHEELBASE_M, "wheelbase_m", d.wheelbase_m, "Distance between a bogie's two wheelsets (the bogie follows their mean rail height)")
                .unit(Unit::M)
                .min(0.0),
            Variable::parameter(START_POSITION_M, "start_position_m", 13.0, "Position of the car body's centre along the line at t = startTime").unit(Unit::M),
            Variable::parameter(
                IRREGULARITY_STD_M,
                "irregularity_std_m",
                crate::vehicle::track::DEFAULT_STD_M,
                "Standard deviation of the built-in vertical track irregularity (3-120 m wavelengths; 0: level track)",
            )
            .unit(Unit::M)
            .min(0.0),
            Variable::parameter(
                IRREGULARITY_FILE,
                "irregularity_file",
                "",
                "CSV x_m,z_m of the rail height along the line instead of the built-in profile; relative paths are looked up in the FMU's resources",
            ),
            Variable::parameter(PANTOGRAPH_COUNT, "pantograph_count", 1, "Number of pantographs on the roof (1-4)").min(1.0).max(MAX_MOUNTS as f64),
            Variable::input(SPEED_KMH, "speed_kmh", 300.0, "Train speed").unit(Unit::KmPerH),
        ];
        let default_pos = [crate::vehicle::DEFAULT_PANTOGRAPH_POSITION_M, 8.0, 0.0, -4.0];
        for k in 0..MAX_MOUNTS as u32 {
            let n = k + 1;
            v.push(
                Variable::parameter(PANTOGRAPH_POSITION_M + k, &format!("pantograph{n}_position_m"), default_pos[k as usize], &format!("Position of pantograph {n} along the car from its centre (+ forward)"))
                    .unit(Unit::M),
            );
            v.push(
                Variable::input(ROOF_FORCE_N + k, &format!("roof{n}_force_n"), 0.0, &format!("Force of pantograph {n} on the roof (down positive; Pantograph.fmu's roof_force_n)"))
                    .unit(Unit::N),
            );
            v.push(
                Variable::output(ROOF_DISPLACEMENT_M + k, &format!("roof{n}_displacement_m"), Type::Real, &format!("Roof displacement under pantograph {n} (up, from the start state)"))
                    .unit(Unit::M),
            );
            v.push(
                Variable::output(ROOF_VELOCITY_M_PER_S + k, &format!("roof{n}_velocity_m_per_s"), Type::Real, &format!("Roof velocity under pantograph {n} (up)"))
                    .unit(Unit::MPerS),
            );
        }
        v.extend([
            Variable::output(BOUNCE_M, "bounce_m", Type::Real, "Car body bounce (up) from its static state on a level track").unit(Unit::M),
            Variable::output(PITCH_RAD, "pitch_rad", Type::Real, "Car body pitch (nose up)").unit(Unit::Rad),
            Variable::output(POSITION_M, "position_m", Type::Real, "Position of the car body's centre along the line").unit(Unit::M),
            Variable::output(FRONT_BOGIE_M, "front_bogie_m", Type::Real, "Vertical displacement of the front bogie (mean rail height under its wheelsets)").unit(Unit::M),
            Variable::output(REAR_BOGIE_M, "rear_bogie_m", Type::Real, "Vertical displacement of the rear bogie").unit(Unit::M),
        ]);
        v
    }

    fn instantiate(ctx: &InstantiateContext<'_>) -> Result<Self, String> {
        Ok(TrainBody { resource_dir: ctx.resource_dir.map(Path::to_path_buf), physics: None })
    }

    fn check(&self, var: &Variable, value: &Value) -> Result<(), String> {
        use vr::*;
        match (var.vr, value) {
            (MASS_KG | PITCH_INERTIA_KG_M2 | BOGIE_SPACING_M | SECONDARY_STIFFNESS_N_PER_M, Value::Real(x)) if *x <= 0.0 => Err("must be > 0".into()),
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        let p = build(v, self.resource_dir.as_deref())?;
        publish(&p, v);
        self.physics = Some(p);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64) -> Result<(), String> {
        let p = self.physics.as_mut().ok_or("not initialized")?;
        let n = p.body_mounts;
        let forces: Vec<f64> = (0..n as u32).map(|k| v.real(vr::ROOF_FORCE_N + k)).collect();
        p.body.step(h, v.real(vr::SPEED_KMH) / 3.6, &forces);
        publish(p, v);
        Ok(())
    }

    fn save_state(&self) -> Vec<u8> {
        self.physics.as_ref().map(|p| p.state()).unwrap_or_default()
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.is_empty() {
            self.physics = None;
            return Ok(());
        }
        match &mut self.physics {
            // The same car (the usual rollback): restore in place.
            Some(p) if p.same_build(bytes) => {
                let f = decode_f64s(&bytes[p.header_len()..])?;
                p.body.restore(&f)
            }
            _ => {
                self.physics = Some(Physics::restore(bytes, self.resource_dir.as_deref())?);
                Ok(())
            }
        }
    }
}

// ----- the mapping to physics -----

/// The car body and what it was built from (kept in the state, so that a fresh instance can
/// take a serialized state).
pub struct Physics {
    /// [mass, pitch inertia, bogie spacing, stiffness, damping, wheelbase, irregularity std, mounts, positions…]
    header: Vec<f64>,
    irregularity_file: String,
    body: CarBody,
    body_mounts: usize,
}

impl Physics {
    fn new(header: Vec<f64>, irregularity_file: &str, position_m: f64, static_roof_n: &[f64], resource_dir: Option<&Path>) -> Result<Self, String> {
        let spec = CarBodySpec {
            mass_kg: header[0],
            pitch_inertia_kg_m2: header[1],
            bogie_spacing_m: header[2],
            secondary_stiffness_n_per_m: header[3],
            secondary_damping_n_s_per_m: header[4],
            wheelbase_m: header[5],
        };
        let n = header[7] as usize;
        let track = match super::limits::resolve_resource_file(irregularity_file, resource_dir, "irregularity_file")? {
            None => TrackProfile::builtin(header[6]).map_err(|e| format!("irregularity_std_m: {e}"))?,
            Some(p) => {
                let text = super::limits::read_resource_text(&p, "irregularity_file")?;
                TrackProfile::from_csv_str(&text).map_err(|e| format!("irregularity_file {:?}: {e}", p.display().to_string()))?
            }
        };
        let body = CarBody::new(spec, Arc::new(track), position_m, &header[8..8 + n], static_roof_n)?;
        Ok(Physics { header, irregularity_file: irregularity_file.to_string(), body, body_mounts: n })
    }
    fn header_len(&self) -> usize {
        8 + self.irregularity_file.len() + encode_f64s(&self.header).len()
    }
    fn state(&self) -> Vec<u8> {
        let mut out = (self.irregularity_file.len() as u64).to_le_bytes().to_vec();
        out.extend(self.irregularity_file.as_bytes());
        out.extend(encode_f64s(&self.header));
        out.extend(encode_f64s(&self.body.state()));
        out
    }
    fn same_build(&self, bytes: &[u8]) -> bool {
        let n = self.header_len();
        bytes.len() > n && self.state()[..n] == bytes[..n]
    }
    fn restore(bytes: &[u8], resource_dir: Option<&Path>) -> Result<Self, String> {
        let bad = || "train body state is truncated or malformed".to_string();
        let n = u64::from_le_bytes(bytes.get(..8).ok_or_else(bad)?.try_into().map_err(|_| bad())?) as usize;
        let file = std::str::from_utf8(bytes.get(8..8usize.checked_add(n).ok_or_else(bad)?).ok_or_else(bad)?).map_err(|_| bad())?;
        let rest = &bytes[8 + n..];
        let hn = u64::from_le_bytes(rest.get(..8).ok_or_else(bad)?.try_into().map_err(|_| bad())?) as usize;
        let hbytes = 8usize.checked_add(hn.checked_mul(8).ok_or_else(bad)?).ok_or_else(bad)?;
        let header = decode_f64s(rest.get(..hbytes).ok_or_else(bad)?)?;
        if header.len() < 8 || !(header[7] >= 1.0 && header[7] <= MAX_MOUNTS as f64) || header.len() != 8 + header[7] as usize {
            return Err(bad());
        }
        let body_state = decode_f64s(&rest[hbytes..])?;
        let mounts = header[7] as usize;
        let zeros = vec![0.0; mounts];
        let mut p = Physics::new(header, file, 0.0, &zeros, resource_dir)?;
        p.body.restore(&body_state)?;
        Ok(p)
    }
}

/// Parameters (and initial inputs) → physics, at initialization.
fn build(v: &Values, resource_dir: Option<&Path>) -> Result<Physics, String> {
    use vr::*;
    let n = v.integer(PANTOGRAPH_COUNT) as usize;
    let mut header: Vec<f64> = [MASS_KG, PITCH_INERTIA_KG_M2, BOGIE_SPACING_M, SECONDARY_STIFFNESS_N_PER_M, SECONDARY_DAMPING_N_S_PER_M, WHEELBASE_M, IRREGULARITY_STD_M]
        .iter()
        .map(|&r| v.real(r))
        .collect();
    header.push(n as f64);
    header.extend((0..n as u32).map(|k| v.real(PANTOGRAPH_POSITION_M + k)));
    let forces: Vec<f64> = (0..n as u32).map(|k| v.real(ROOF_FORCE_N + k)).collect();
    Physics::new(header, v.string(IRREGULARITY_FILE), v.real(START_POSITION_M), &forces, resource_dir)
}

fn publish(p: &Physics, v: &mut Values) {
    for k in 0..p.body_mounts {
        let r = p.body.roof(k);
        v.set_real(vr::ROOF_DISPLACEMENT_M + k as u32, r.displacement_m);
        v.set_real(vr::ROOF_VELOCITY_M_PER_S + k as u32, r.velocity_m_s);
    }
    let (z, th) = p.body.bounce_pitch();
    let w = p.body.bogies_m();
    v.set_real(vr::BOUNCE_M, z);
    v.set_real(vr::PITCH_RAD, th);
    v.set_real(vr::POSITION_M, p.body.position_m());
    v.set_real(vr::FRONT_BOGIE_M, w[0]);
    v.set_real(vr::REAR_BOGIE_M, w[1]);
}
