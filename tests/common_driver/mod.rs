//! A minimal in-process FMI master over the C ABI functions (`contactline::fmi2::abi`, what
//! `export_fmi2!` exports), for the parallel-instance and soak tests.
#![allow(dead_code)]
use contactline::fmi2::abi;
use contactline::fmi2::sys::*;
use contactline::fmi2::Fmi2Model;
use contactline::fuzzing::fmi_calls::{master_callbacks, take_last_error};
use std::ffi::CString;
use std::sync::atomic::{AtomicUsize, Ordering};

pub const OK: fmi2Status = fmi2Status_fmi2OK;

pub struct Fmu<M: Fmi2Model> {
    pub c: fmi2Component,
    pub name: String,
    t: f64,
    _m: std::marker::PhantomData<M>,
}

// SAFETY: an instance may move between threads (FMI 2.0 §2.1.5), it is never shared.
unsafe impl<M: Fmi2Model> Send for Fmu<M> {}

pub fn small_catenary() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/small-catenary.json").to_string()
}

impl<M: Fmi2Model> Fmu<M> {
    pub fn new() -> Self {
        static N: AtomicUsize = AtomicUsize::new(0);
        let name = format!("drv-{}-{}", M::MODEL_IDENTIFIER, N.fetch_add(1, Ordering::Relaxed));
        let cb = master_callbacks();
        let cn = CString::new(name.clone()).unwrap();
        let g = CString::new(contactline::fmi2::guid::<M>()).unwrap();
        let res = CString::new(format!("file://{}/fmu-build/resources/{}", env!("CARGO_MANIFEST_DIR"), M::MODEL_IDENTIFIER)).unwrap();
        let c = unsafe { abi::instantiate::<M>(cn.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), res.as_ptr(), &cb, 0, 0) };
        assert!(!c.is_null());
        Fmu { c, name, t: 0.0, _m: std::marker::PhantomData }
    }
    fn check(&self, s: fmi2Status, what: &str) {
        assert_eq!(s, OK, "{}: {what}: {}", self.name, take_last_error(&self.name));
    }
    pub fn set_real(&self, vr: u32, x: f64) {
        self.check(unsafe { abi::set_real::<M>(self.c, &vr, 1, &x) }, "fmi2SetReal");
    }
    pub fn set_bool(&self, vr: u32, x: bool) {
        let b = x as fmi2Boolean;
        self.check(unsafe { abi::set_boolean::<M>(self.c, &vr, 1, &b) }, "fmi2SetBoolean");
    }
    pub fn set_string(&self, vr: u32, s: &str) {
        let cs = CString::new(s).unwrap();
        let p = cs.as_ptr();
        self.check(unsafe { abi::set_string::<M>(self.c, &vr, 1, &p) }, "fmi2SetString");
    }
    pub fn init(&mut self) {
        unsafe {
            self.check(abi::setup_experiment::<M>(self.c, 0, 0.0, 0.0, 0, 0.0), "setup");
            self.check(abi::enter_initialization_mode::<M>(self.c), "enter");
            self.check(abi::exit_initialization_mode::<M>(self.c), "exit");
        }
        self.t = 0.0;
    }
    pub fn step(&mut self, h: f64) {
        self.check(unsafe { abi::do_step::<M>(self.c, self.t, h, 1) }, "fmi2DoStep");
        self.t += h;
    }
    pub fn real(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        self.check(unsafe { abi::get_real::<M>(self.c, &vr, 1, &mut x) }, "fmi2GetReal");
        x
    }
    pub fn get_state(&self, s: &mut fmi2FMUstate) {
        self.check(unsafe { abi::get_fmu_state::<M>(self.c, s) }, "fmi2GetFMUstate");
    }
    pub fn set_state(&self, s: fmi2FMUstate) {
        self.check(unsafe { abi::set_fmu_state::<M>(self.c, s) }, "fmi2SetFMUstate");
    }
}

impl<M: Fmi2Model> Drop for Fmu<M> {
    fn drop(&mut self) {
        unsafe { abi::free_instance::<M>(self.c) }
    }
}

/// Resident set size of this process, bytes (Linux /proc/self/statm).
pub fn rss_bytes() -> u64 {
    let s = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: u64 = s.split_whitespace().nth(1).and_then(|v| v.parse().ok()).unwrap_or(0);
    pages * 4096
}

/// Gauss–Seidel co-simulation with the pantograph corrector of `contactline cosim` (the
/// Pantograph rolled back with fmi2Get/SetFMUstate), both FMUs given; returns the total contact
/// force per step.
pub fn cosim(
    pan: &mut Fmu<contactline::fmu::pantograph::Pantograph>,
    cat: &mut Fmu<contactline::fmu::catenary::Catenary>,
    steps: usize,
    h: f64,
    mut each: impl FnMut(usize, &mut Fmu<contactline::fmu::catenary::Catenary>),
) -> Vec<f64> {
    use contactline::fmu::{catenary::vr as c, pantograph::vr as p};
    let mut out = Vec::with_capacity(steps);
    let mut f = [cat.real(c::STRIP1_CONTACT_FORCE_N), cat.real(c::STRIP2_CONTACT_FORCE_N)];
    let mut saved: fmi2FMUstate = std::ptr::null_mut();
    for i in 0..steps {
        each(i, cat);
        pan.get_state(&mut saved);
        pan.set_real(p::STRIP1_CONTACT_FORCE_N, f[0]);
        pan.set_real(p::STRIP2_CONTACT_FORCE_N, f[1]);
        pan.step(h);
        cat.set_real(c::STRIP1_HEIGHT_M, pan.real(p::STRIP1_HEIGHT_M));
        cat.set_real(c::STRIP2_HEIGHT_M, pan.real(p::STRIP2_HEIGHT_M));
        cat.step(h);
        let new = [cat.real(c::STRIP1_CONTACT_FORCE_N), cat.real(c::STRIP2_CONTACT_FORCE_N)];
        pan.set_state(saved);
        pan.t -= h;
        pan.set_real(p::STRIP1_CONTACT_FORCE_N, 0.5 * (f[0] + new[0]));
        pan.set_real(p::STRIP2_CONTACT_FORCE_N, 0.5 * (f[1] + new[1]));
        pan.step(h);
        f = new;
        out.push(f[0] + f[1]);
    }
    unsafe { abi::free_fmu_state::<contactline::fmu::pantograph::Pantograph>(pan.c, &mut saved) };
    out
}
