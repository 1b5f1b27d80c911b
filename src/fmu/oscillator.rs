//! `Oscillator`: a tiny damped mass–spring model that exercises every feature of the layer
//! (fixed and tunable parameters, a model-side check, Real/Integer/Boolean/String variables,
//! an input, outputs, model state). Used by the layer's tests and packaged as the test FMU
//! `target/fmu/Oscillator.fmu`. It is also the reference for how an adapter is written.
//!
//! m·x'' + d·x' + k·x = F, integrated with semi-implicit (symplectic) Euler substeps of at most
//! `max_substep_s`.

use crate::fmi2::{decode_f64s, encode_f64s, Fmi2Model, InstantiateContext, ModelInfo};
use crate::fmi2::{Type, Unit, Value, Values, Variable};

/// Value references of the Oscillator (stable: they are part of the FMU's interface).
pub mod vr {
    pub const MASS_KG: u32 = 0;
    pub const STIFFNESS_N_PER_M: u32 = 1;
    pub const DAMPING_N_S_PER_M: u32 = 2;
    pub const X0_M: u32 = 3;
    pub const MAX_SUBSTEP_S: u32 = 4;
    pub const LABEL: u32 = 5;
    pub const FREEZE: u32 = 6;
    pub const FORCE_N: u32 = 10;
    pub const POSITION_M: u32 = 20;
    pub const VELOCITY_M_PER_S: u32 = 21;
    pub const STEP_COUNT: u32 = 22;
    pub const LABEL_OUT: u32 = 23;
}

/// Most internal substeps one `fmi2DoStep` may take (a tiny `max_substep_s` must not hang the
/// master).
pub const MAX_SUBSTEPS: f64 = 1.0e6;

/// The test model: the physics state is `None` until initialization.
pub struct Oscillator {
    /// [x, v] once initialized.
    state: Option<[f64; 2]>,
    steps: i32,
}

impl Fmi2Model for Oscillator {
    const MODEL_IDENTIFIER: &'static str = "Oscillator";

    fn info() -> ModelInfo {
        ModelInfo::contactline("Oscillator", "Test FMU of the contactline FMI layer: damped mass-spring oscillator m x'' + d x' + k x = F", 1.0)
    }

    fn guide() -> &'static str {
        include_str!("../fmu/guide/Oscillator.html")
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        vec![
            Variable::parameter(MASS_KG, "mass_kg", 1.0, "Moving mass (> 0)").unit(Unit::Kg).min(0.0),
            Variable::parameter(STIFFNESS_N_PER_M, "stiffness_n_per_m", 100.0, "Spring stiffness")
                .unit(Unit::NPerM)
                .min(0.0)
                .tunable(),
            Variable::parameter(DAMPING_N_S_PER_M, "damping_n_s_per_m", 0.5, "Viscous damping")
                .unit(Unit::NSPerM)
                .min(0.0),
            Variable::parameter(X0_M, "x0_m", 0.01, "Initial position").unit(Unit::M),
            Variable::parameter(MAX_SUBSTEP_S, "max_substep_s", 1e-4, "Largest internal time step (> 0)")
                .unit(Unit::S),
            Variable::parameter(LABEL, "label", "osc", "Free text, copied to label_out"),
            Variable::parameter(FREEZE, "freeze", false, "If true the state does not evolve").tunable(),
            Variable::input(FORCE_N, "force_n", 0.0, "External force on the mass").unit(Unit::N),
            Variable::output(POSITION_M, "position_m", Type::Real, "Position of the mass").unit(Unit::M),
            Variable::output(VELOCITY_M_PER_S, "velocity_m_per_s", Type::Real, "Velocity of the mass")
                .unit(Unit::MPerS),
            Variable::output(STEP_COUNT, "step_count", Type::Integer, "Number of fmi2DoStep calls"),
            Variable::output(LABEL_OUT, "label_out", Type::String, "The label parameter"),
        ]
    }

    fn instantiate(_ctx: &InstantiateContext<'_>) -> Result<Self, String> {
        Ok(Oscillator { state: None, steps: 0 })
    }

    fn check(&self, var: &Variable, value: &Value) -> Result<(), String> {
        match (var.vr, value) {
            (vr::MASS_KG | vr::MAX_SUBSTEP_S, Value::Real(x)) if *x <= 0.0 => Err("must be > 0".into()),
            _ => Ok(()),
        }
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        self.state = Some([v.real(vr::X0_M), 0.0]);
        self.steps = 0;
        publish(self, v);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _t: f64, h: f64) -> Result<(), String> {
        let [mut x, mut xd] = self.state.ok_or("not initialized")?;
        if !v.boolean(vr::FREEZE) {
            let (m, k, d, f) = (v.real(vr::MASS_KG), v.real(vr::STIFFNESS_N_PER_M), v.real(vr::DAMPING_N_S_PER_M), v.real(vr::FORCE_N));
            let n = (h / v.real(vr::MAX_SUBSTEP_S)).ceil().max(1.0);
            if !(n <= MAX_SUBSTEPS) {
                let short = crate::limits::short;
                return Err(format!("communicationStepSize {} s / max_substep_s {} s = {n:e} substeps, more than the limit of {MAX_SUBSTEPS:e}", short(h), short(v.real(vr::MAX_SUBSTEP_S))));
            }
            let n = n as usize;
            let dt = h / n as f64;
            for _ in 0..n {
                xd += dt * (f - k * x - d * xd) / m;
                x += dt * xd;
            }
        }
        self.state = Some([x, xd]);
        self.steps += 1;
        publish(self, v);
        Ok(())
    }

    fn save_state(&self) -> Vec<u8> {
        let mut xs = vec![self.steps as f64];
        xs.extend(self.state.iter().flatten());
        encode_f64s(&xs)
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let xs = decode_f64s(bytes)?;
        if xs.iter().any(|x| !x.is_finite()) {
            return Err("Oscillator state holds a value that is not finite".into());
        }
        match xs[..] {
            [n] => *self = Oscillator { state: None, steps: n as i32 },
            [n, x, xd] => *self = Oscillator { state: Some([x, xd]), steps: n as i32 },
            _ => return Err(format!("Oscillator state has {} values, expected 1 or 3", xs.len())),
        }
        Ok(())
    }
}

/// Writes the outputs from the physics state.
fn publish(o: &Oscillator, v: &mut Values) {
    let [x, xd] = o.state.unwrap_or([0.0, 0.0]);
    v.set_real(vr::POSITION_M, x);
    v.set_real(vr::VELOCITY_M_PER_S, xd);
    v.set_integer(vr::STEP_COUNT, o.steps);
    let label = v.string(vr::LABEL).to_owned();
    v.set_string(vr::LABEL_OUT, &label);
}
