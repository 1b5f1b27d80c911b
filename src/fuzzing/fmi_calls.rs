//! Random FMI 2.0 call sequences through the C ABI of an FMU (the very functions
//! `export_fmi2!` exports call [`crate::fmi2::abi`]), checked against an independent model of
//! the FMI 2.0 Co-Simulation state machine (FMI 2.0.4 §4.2.4, the table of allowed calls per
//! state):
//! - every status must be one FMI 2.0 allows for that call in some state the instance can be in
//!   (the checker tracks the *set* of possible states, since a failing model computation may or
//!   may not put the instance in the error state);
//! - a call that is illegal in every possible state must return fmi2Error;
//! - calls that cannot fail when legal (fmi2SetupExperiment with valid times,
//!   fmi2EnterInitializationMode, fmi2Terminate, fmi2Reset, fmi2GetFMUstate, fmi2FreeFMUstate,
//!   a serialize/deserialize round trip of a state saved outside the error state) must return
//!   fmi2OK;
//! - every fmi2Error comes with a message passed to the master's logger;
//! - every Real read with fmi2OK is finite; a bit-flipped state blob is refused.
//!
//! Sequences come from bytes ([`decode`]): the fuzz target `fmi_calls` feeds libFuzzer's bytes,
//! the proptest test random byte vectors.
use std::collections::{BTreeMap, BTreeSet};
use std::ffi::CString;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, Once};

use crate::fmi2::abi;
use crate::fmi2::state::{self, Mode};
use crate::fmi2::sys::*;
use crate::fmi2::{Fmi2Model, Table, Type, Value};

// ----- the master's logger: fmi-sys's C logger forwards to the `log` crate, counted here -----

static ERRORS: Mutex<BTreeMap<String, (usize, String)>> = Mutex::new(BTreeMap::new());
static INSTALLED: Mutex<bool> = Mutex::new(false);

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.level() == log::Level::Error {
            let mut m = ERRORS.lock().unwrap_or_else(|e| e.into_inner());
            let e = m.entry(r.target().to_owned()).or_default();
            e.0 += 1;
            e.1 = r.args().to_string();
        }
    }
    fn flush(&self) {}
}

/// Installs the capturing `log` logger (once per process). Returns false if another logger was
/// installed first: then logged messages cannot be checked.
pub fn install_log_capture() -> bool {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let ok = log::set_logger(&Capture).is_ok();
        if ok {
            log::set_max_level(log::LevelFilter::Warn);
        }
        *INSTALLED.lock().unwrap_or_else(|e| e.into_inner()) = ok;
    });
    *INSTALLED.lock().unwrap_or_else(|e| e.into_inner())
}

static PANICS: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// Counts every panic (also those the FMI layer catches and turns into fmi2Error): "no panic on
/// any input" is checked, not only "no crash". Installed once per process, with the other hook
/// kept for panics outside the FMI calls.
pub fn install_panic_counter() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let msg = format!("{info}");
            PANICS.lock().unwrap_or_else(|e| e.into_inner()).push(msg);
            previous(info);
        }));
    });
}

fn panics() -> usize {
    PANICS.lock().unwrap_or_else(|e| e.into_inner()).len()
}
fn last_panic() -> String {
    PANICS.lock().unwrap_or_else(|e| e.into_inner()).last().cloned().unwrap_or_default()
}

fn errors_logged(name: &str) -> usize {
    ERRORS.lock().unwrap_or_else(|e| e.into_inner()).get(name).map_or(0, |e| e.0)
}

/// The last error message logged by instance `name` (empty if none), and forgets it.
pub fn take_last_error(name: &str) -> String {
    ERRORS.lock().unwrap_or_else(|e| e.into_inner()).remove(name).map(|e| e.1).unwrap_or_default()
}

/// The callbacks a test master passes: fmi-sys's C logger, captured by [`install_log_capture`].
pub fn master_callbacks() -> fmi2CallbackFunctions {
    install_log_capture();
    callbacks()
}

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

// ----- the calls -----

/// One FMI call with its arguments (indices pick variables, values and state slots).
#[derive(Clone, Debug)]
pub enum Call {
    Setup { start: f64, stop: Option<f64> },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    Step { h: f64, wrong_time: bool },
    SetReal { var: usize, value: f64 },
    SetInteger { var: usize, value: i32 },
    SetBoolean { var: usize, value: bool },
    SetString { var: usize, value: usize },
    Get { var: usize },
    GetUnknownVr,
    GetState { slot: usize },
    SetState { slot: usize },
    FreeState { slot: usize },
    RoundTrip { slot: usize, flip: Option<usize> },
    DebugLogging { on: bool, bad_category: bool },
    Status,
    Cancel,
    Derivative,
}

const SLOTS: usize = 3;
/// Most calls decoded from one input.
pub const MAX_CALLS: usize = 64;

/// Real values tried: typical ones near the variable's start value, and hostile ones.
fn real_value(start: f64, pick: u8) -> f64 {
    match pick % 16 {
        0 | 1 => start,
        2 => 0.0,
        3 => -0.0,
        4 => 1.0,
        5 => -1.0,
        6 => 1e-300,
        7 => 1e300,
        8 => -1e300,
        9 => f64::NAN,
        10 => f64::INFINITY,
        11 => f64::NEG_INFINITY,
        12 => start * 2.0,
        13 => start * 0.5,
        14 => start + 0.01,
        _ => -5.0,
    }
}

fn step_size(pick: u8) -> f64 {
    [1e-3, 1e-3, 1e-3, 1e-3, 5e-4, 2e-3, 1e-2, 0.1, 1.0, 1e-9, 0.0, -1e-3, f64::NAN, f64::INFINITY, 1e300, 1e-3][pick as usize % 16]
}

/// Strings tried for a String variable of FMU `model`.
fn strings(model: &str) -> Vec<String> {
    let small = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/small-catenary.json").to_string();
    // Built for fuzzing (instrumented, AddressSanitizer), building the built-in benchmark's modal
    // model takes longer than libFuzzer's timeout: there, the strings stay with the small
    // catenary (the first fmi_calls run reported exactly that as a timeout).
    let benchmark: Vec<String> = if cfg!(fuzzing) { vec![small.clone(), small.clone()] } else { vec!["benchmark-catenary.json".into(), "".into()] };
    match model {
        "Catenary" => [vec![small.clone(), small], benchmark, vec![
            "../../../etc/passwd".into(),
            "/dev/zero".into(),
            "/tmp".into(),
            "/nonexistent/catenary.json".into(),
            "x".repeat(5000),
        ]]
        .concat(),
        "Pantograph" => crate::pantograph::PRESETS.iter().map(|p| p.to_string()).chain(["nonsense".into(), "".into()]).collect(),
        _ => vec!["".into(), "label".into(), "ü%s%n".into(), "x".repeat(70_000)],
    }
}

/// Decodes a call sequence from bytes (at most [`MAX_CALLS`]); any bytes give a sequence.
pub fn decode(data: &[u8]) -> Vec<Call> {
    let mut it = data.iter().copied().skip(1); // byte 0 picks the FMU
    let mut next = move || it.next();
    let mut calls = Vec::new();
    while calls.len() < MAX_CALLS {
        let Some(op) = next() else { break };
        let a = next().unwrap_or(0);
        let b = next().unwrap_or(0);
        let c = match op % 24 {
            0 => Call::Setup { start: [0.0, 0.0, 1.0, -1.0, f64::NAN, 1e300][a as usize % 6], stop: [None, None, Some(10.0), Some(0.005), Some(-1.0), Some(f64::INFINITY)][b as usize % 6] },
            1 | 2 => Call::EnterInit,
            3 | 4 => Call::ExitInit,
            5 => Call::Terminate,
            6 => Call::Reset,
            7..=10 => Call::Step { h: step_size(a), wrong_time: b % 16 == 0 },
            11 | 12 => Call::SetReal { var: a as usize, value: f64::from_bits(b as u64) }, // value picked below
            13 => Call::SetInteger { var: a as usize, value: [0, 1, -1, i32::MAX, i32::MIN, 2][b as usize % 6] },
            14 => Call::SetBoolean { var: a as usize, value: b % 2 == 1 },
            15 => Call::SetString { var: a as usize, value: b as usize },
            16 | 17 => Call::Get { var: a as usize },
            18 => Call::GetUnknownVr,
            19 => Call::GetState { slot: a as usize % SLOTS },
            20 => Call::SetState { slot: a as usize % SLOTS },
            21 => match b % 3 {
                0 => Call::FreeState { slot: a as usize % SLOTS },
                1 => Call::RoundTrip { slot: a as usize % SLOTS, flip: None },
                _ => Call::RoundTrip { slot: a as usize % SLOTS, flip: Some(a as usize * 251 + b as usize) },
            },
            22 => Call::DebugLogging { on: a % 2 == 1, bad_category: b % 4 == 0 },
            _ => match a % 3 {
                0 => Call::Status,
                1 => Call::Cancel,
                _ => Call::Derivative,
            },
        };
        calls.push(c);
    }
    calls
}

/// What a sequence did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub calls: usize,
    pub ok: usize,
    pub errors: usize,
    pub discards: usize,
    /// Calls refused because they were illegal in the instance's state.
    pub illegal: usize,
}

// ----- the reference state machine (FMI 2.0.4 §4.2.4, Co-Simulation) -----

use Mode::*;
const EXISTING: &[Mode] = &[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error];
const GETTABLE: &[Mode] = &[InitializationMode, StepComplete, StepFailed, Terminated, Error];
const SETTABLE: &[Mode] = &[Instantiated, InitializationMode, StepComplete];
const STATUS: &[Mode] = &[StepComplete, StepFailed, Terminated];

fn allowed(c: &Call) -> &'static [Mode] {
    match c {
        Call::Setup { .. } | Call::EnterInit => &[Instantiated],
        Call::ExitInit => &[InitializationMode],
        Call::Terminate => &[StepComplete, StepFailed],
        Call::Reset | Call::GetState { .. } | Call::SetState { .. } | Call::FreeState { .. } | Call::RoundTrip { .. } | Call::DebugLogging { .. } => EXISTING,
        Call::Step { .. } => &[StepComplete],
        Call::SetReal { .. } | Call::SetInteger { .. } | Call::SetBoolean { .. } | Call::SetString { .. } => SETTABLE,
        Call::Get { .. } | Call::GetUnknownVr | Call::Derivative => GETTABLE,
        Call::Status => STATUS,
        Call::Cancel => &[], // only while a step is in progress, which never happens here
    }
}

fn name_of(c: &Call) -> &'static str {
    match c {
        Call::Setup { .. } => "fmi2SetupExperiment",
        Call::EnterInit => "fmi2EnterInitializationMode",
        Call::ExitInit => "fmi2ExitInitializationMode",
        Call::Terminate => "fmi2Terminate",
        Call::Reset => "fmi2Reset",
        Call::Step { .. } => "fmi2DoStep",
        Call::SetReal { .. } => "fmi2SetReal",
        Call::SetInteger { .. } => "fmi2SetInteger",
        Call::SetBoolean { .. } => "fmi2SetBoolean",
        Call::SetString { .. } => "fmi2SetString",
        Call::Get { .. } | Call::GetUnknownVr => "fmi2Get*",
        Call::GetState { .. } => "fmi2GetFMUstate",
        Call::SetState { .. } => "fmi2SetFMUstate",
        Call::FreeState { .. } => "fmi2FreeFMUstate",
        Call::RoundTrip { .. } => "fmi2Serialize/DeSerializeFMUstate",
        Call::DebugLogging { .. } => "fmi2SetDebugLogging",
        Call::Status => "fmi2GetRealStatus",
        Call::Cancel => "fmi2CancelStep",
        Call::Derivative => "fmi2GetDirectionalDerivative",
    }
}

/// Runs `calls` on a fresh instance of `M` and checks every status (see the module doc).
pub fn run<M: Fmi2Model>(calls: &[Call]) -> Result<Stats, String> {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let logs = install_log_capture();
    install_panic_counter();
    let name = format!("seq-{}-{}", M::MODEL_IDENTIFIER, COUNTER.fetch_add(1, Ordering::Relaxed));
    let cname = CString::new(name.clone()).unwrap();
    let guid = CString::new(crate::fmi2::guid::<M>()).unwrap();
    let res = resource_uri(M::MODEL_IDENTIFIER);
    let table = Table::new(M::variables()).map_err(|e| e.to_string())?;
    let pool = strings(M::MODEL_IDENTIFIER);
    let cb = callbacks();
    // SAFETY: valid C strings and callbacks for the whole call.
    let c = unsafe { abi::instantiate::<M>(cname.as_ptr(), fmi2Type_fmi2CoSimulation, guid.as_ptr(), res.as_ptr(), &cb, 0, 0) };
    if c.is_null() {
        return Err("fmi2Instantiate returned NULL for a valid GUID".into());
    }
    keep_small_catenary::<M>(c, &pool);
    let mut modes: BTreeSet<Mode> = [Instantiated].into();
    let mut slots: Vec<(fmi2FMUstate, BTreeSet<Mode>)> = vec![(std::ptr::null_mut(), BTreeSet::new()); SLOTS];
    let mut stats = Stats::default();
    let mut result = Ok(());
    for (i, call) in calls.iter().enumerate() {
        let before = errors_logged(&name);
        let panics_before = panics();
        let (status, must_ok, saved_modes) = unsafe { perform::<M>(c, call, &table, &pool, &mut slots, &modes) };
        stats.calls += 1;
        let legal_somewhere = modes.iter().any(|m| allowed(call).contains(m));
        let legal_everywhere = modes.iter().all(|m| allowed(call).contains(m));
        match status {
            s if s == fmi2Status_fmi2OK => stats.ok += 1,
            s if s == fmi2Status_fmi2Error => stats.errors += 1,
            s if s == fmi2Status_fmi2Discard => stats.discards += 1,
            _ => {}
        }
        let fail = |why: String| Err(format!("call {i} {} ({call:?}) in possible states {modes:?}: {why}", name_of(call)));
        if !legal_everywhere && !legal_somewhere {
            stats.illegal += 1;
        }
        if panics() != panics_before {
            result = fail(format!("a panic (caught by the FMI layer): {}", last_panic()));
            break;
        }
        if status == fmi2Status_fmi2Error && logs && errors_logged(&name) == before {
            result = fail("fmi2Error without a logged message".into());
            break;
        }
        if must_ok && legal_everywhere && status != fmi2Status_fmi2OK {
            result = fail(format!("status {status}, but FMI 2.0 lets this call only succeed here"));
            break;
        }
        let mut next = BTreeSet::new();
        for &m in &modes {
            if !allowed(call).contains(&m) {
                if status == fmi2Status_fmi2Error {
                    next.insert(m);
                }
                continue;
            }
            match status {
                s if s == fmi2Status_fmi2OK => match call {
                    Call::EnterInit => {
                        next.insert(InitializationMode);
                    }
                    Call::ExitInit => {
                        next.insert(StepComplete);
                    }
                    Call::Terminate => {
                        next.insert(Terminated);
                    }
                    Call::Reset => {
                        next.insert(Instantiated);
                    }
                    Call::SetState { .. } => next.extend(saved_modes.iter().copied()),
                    _ => {
                        next.insert(m);
                    }
                },
                s if s == fmi2Status_fmi2Error => {
                    next.insert(m);
                    next.insert(Error);
                }
                s if s == fmi2Status_fmi2Discard && matches!(call, Call::Status) => {
                    next.insert(m);
                }
                _ => {}
            }
        }
        if next.is_empty() {
            result = fail(format!("status {status} is not one FMI 2.0 allows for this call in any of these states"));
            break;
        }
        modes = next;
    }
    // SAFETY: c is a live instance; states are freed with it.
    unsafe {
        abi::free_instance::<M>(c);
        abi::free_instance::<M>(c); // a second free of the same pointer is ignored
    }
    ERRORS.lock().unwrap_or_else(|e| e.into_inner()).remove(&name);
    result.map(|()| stats)
}

/// The default (empty) catenary_file is the benchmark: too slow instrumented (see [`strings`]),
/// so built for fuzzing the Catenary gets the small one after instantiation and after every
/// fmi2Reset (which restores the default; a second fmi_calls run found that as a timeout).
fn keep_small_catenary<M: Fmi2Model>(c: fmi2Component, pool: &[String]) {
    if cfg!(fuzzing) && M::MODEL_IDENTIFIER == "Catenary" {
        let small = CString::new(pool[0].clone()).unwrap();
        let p = small.as_ptr();
        let vr = 0u32;
        // SAFETY: a live instance and a valid C string for the whole call.
        unsafe { abi::set_string::<M>(c, &vr, 1, &p) };
    }
}

fn resource_uri(model: &str) -> CString {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/fmu-build/resources/");
    CString::new(format!("file://{dir}{model}")).unwrap()
}

/// Performs one call. Returns its status, whether it must succeed when legal, and (for
/// fmi2SetFMUstate) the possible states the restored state was saved in.
unsafe fn perform<M: Fmi2Model>(
    c: fmi2Component,
    call: &Call,
    table: &Table,
    pool: &[String],
    slots: &mut [(fmi2FMUstate, BTreeSet<Mode>)],
    modes: &BTreeSet<Mode>,
) -> (fmi2Status, bool, BTreeSet<Mode>) {
    let vars = &table.variables;
    let none = BTreeSet::new();
    unsafe {
        match call {
            Call::Setup { start, stop } => {
                let valid = start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= *start);
                (abi::setup_experiment::<M>(c, 0, 0.0, *start, stop.is_some() as i32, stop.unwrap_or(0.0)), valid, none)
            }
            Call::EnterInit => (abi::enter_initialization_mode::<M>(c), true, none),
            Call::ExitInit => (abi::exit_initialization_mode::<M>(c), false, none),
            Call::Terminate => (abi::terminate::<M>(c), true, none),
            Call::Reset => {
                let r = abi::reset::<M>(c);
                if r == fmi2Status_fmi2OK {
                    keep_small_catenary::<M>(c, pool);
                }
                (r, true, none)
            }
            Call::Step { h, wrong_time } => {
                let mut t = 0.0;
                let _ = abi::get_real_status::<M>(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
                let t = if *wrong_time { t + 1.0 } else { t };
                (abi::do_step::<M>(c, t, *h, 0), false, none)
            }
            Call::SetReal { var, value } => {
                let v = &vars[var % vars.len()];
                let start = if let Value::Real(x) = v.start { x } else { 0.0 };
                let x = real_value(start, value.to_bits() as u8);
                (abi::set_real::<M>(c, &v.vr, 1, &x), false, none)
            }
            Call::SetInteger { var, value } => {
                let v = &vars[var % vars.len()];
                (abi::set_integer::<M>(c, &v.vr, 1, value), false, none)
            }
            Call::SetBoolean { var, value } => {
                let v = &vars[var % vars.len()];
                let b = *value as fmi2Boolean;
                (abi::set_boolean::<M>(c, &v.vr, 1, &b), false, none)
            }
            Call::SetString { var, value } => {
                let v = &vars[var % vars.len()];
                let s = CString::new(pool[value % pool.len()].clone()).unwrap();
                let p = s.as_ptr();
                (abi::set_string::<M>(c, &v.vr, 1, &p), false, none)
            }
            Call::Get { var } => {
                let v = &vars[var % vars.len()];
                match v.ty() {
                    Type::Real => {
                        let mut x = 0.0;
                        let s = abi::get_real::<M>(c, &v.vr, 1, &mut x);
                        if s == fmi2Status_fmi2OK && !x.is_finite() {
                            return (fmi2Status_fmi2Fatal, false, none); // flagged as a violation
                        }
                        (s, false, none)
                    }
                    Type::Integer => {
                        let mut x = 0;
                        (abi::get_integer::<M>(c, &v.vr, 1, &mut x), false, none)
                    }
                    Type::Boolean => {
                        let mut x = 0;
                        (abi::get_boolean::<M>(c, &v.vr, 1, &mut x), false, none)
                    }
                    Type::String => {
                        let mut p: fmi2String = std::ptr::null();
                        (abi::get_string::<M>(c, &v.vr, 1, &mut p), false, none)
                    }
                }
            }
            Call::GetUnknownVr => {
                let vr = 987_654u32;
                let mut x = 0.0;
                let s = abi::get_real::<M>(c, &vr, 1, &mut x);
                // an unknown value reference is refused wherever the call is legal
                (if s == fmi2Status_fmi2OK { fmi2Status_fmi2Fatal } else { s }, false, none)
            }
            Call::GetState { slot } => {
                let s = abi::get_fmu_state::<M>(c, &mut slots[*slot].0);
                if s == fmi2Status_fmi2OK {
                    slots[*slot].1 = modes.clone();
                }
                (s, true, none)
            }
            Call::SetState { slot } => {
                let (p, saved) = &slots[*slot];
                (abi::set_fmu_state::<M>(c, *p), false, saved.clone())
            }
            Call::FreeState { slot } => {
                let s = abi::free_fmu_state::<M>(c, &mut slots[*slot].0);
                if s == fmi2Status_fmi2OK {
                    slots[*slot].1.clear();
                }
                (s, true, none)
            }
            Call::RoundTrip { slot, flip } => {
                let p = slots[*slot].0;
                if p.is_null() {
                    let mut n = 0usize;
                    // not a state of this instance: refused
                    let s = abi::serialized_fmu_state_size::<M>(c, p, &mut n);
                    return (if s == fmi2Status_fmi2OK { fmi2Status_fmi2Fatal } else { s }, false, none);
                }
                let mut n = 0usize;
                let s = abi::serialized_fmu_state_size::<M>(c, p, &mut n);
                if s != fmi2Status_fmi2OK {
                    return (s, true, none);
                }
                let mut buf = vec![0u8; n];
                let s = abi::serialize_fmu_state::<M>(c, p, buf.as_mut_ptr() as *mut fmi2Byte, n);
                if s != fmi2Status_fmi2OK {
                    return (s, true, none);
                }
                if let Some(at) = flip {
                    let i = at % buf.len();
                    buf[i] ^= 1 << (at % 8);
                    let mut fresh: fmi2FMUstate = std::ptr::null_mut();
                    let s = abi::de_serialize_fmu_state::<M>(c, buf.as_ptr() as *const fmi2Byte, n, &mut fresh);
                    // a flipped bit must be caught by the checksum
                    return (if s == fmi2Status_fmi2OK { fmi2Status_fmi2Fatal } else { s }, false, none);
                }
                // a state saved after a failed computation (the model's own state may then hold
                // non-finite values) may be refused when it comes back from outside
                let must = !slots[*slot].1.contains(&Error);
                let s = abi::de_serialize_fmu_state::<M>(c, buf.as_ptr() as *const fmi2Byte, n, &mut slots[*slot].0);
                (s, must, none)
            }
            Call::DebugLogging { on, bad_category } => {
                if *bad_category {
                    let cat = CString::new("noSuchCategory").unwrap();
                    let p = cat.as_ptr();
                    let s = abi::set_debug_logging::<M>(c, *on as i32, 1, &p);
                    (if s == fmi2Status_fmi2OK { fmi2Status_fmi2Fatal } else { s }, false, none)
                } else {
                    (abi::set_debug_logging::<M>(c, *on as i32, 0, std::ptr::null()), true, none)
                }
            }
            Call::Status => {
                let mut t = 0.0;
                (abi::get_real_status::<M>(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t), false, none)
            }
            Call::Cancel => (abi::cancel_step::<M>(c), false, none),
            Call::Derivative => (abi::get_directional_derivative::<M>(c), false, none),
        }
    }
}

/// The bytes as FMU state blobs for `M` (see [`super::fmu_state_bytes`]). Panics only on a
/// violation: a deserialized state that is then refused by fmi2SetFMUstate.
pub fn state_blob<M: Fmi2Model>(data: &[u8]) {
    install_log_capture();
    let cname = CString::new(format!("state-{}", M::MODEL_IDENTIFIER)).unwrap();
    let guid_s = crate::fmi2::guid::<M>();
    let guid = CString::new(guid_s.clone()).unwrap();
    let res = resource_uri(M::MODEL_IDENTIFIER);
    let cb = callbacks();
    let table = Table::new(M::variables()).unwrap();
    unsafe {
        let c = abi::instantiate::<M>(cname.as_ptr(), fmi2Type_fmi2CoSimulation, guid.as_ptr(), res.as_ptr(), &cb, 0, 0);
        assert!(!c.is_null());
        if M::MODEL_IDENTIFIER == "Catenary" {
            let small = CString::new(strings("Catenary")[0].clone()).unwrap();
            let p = small.as_ptr();
            let vr = 0u32;
            abi::set_string::<M>(c, &vr, 1, &p);
        }
        abi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0);
        abi::enter_initialization_mode::<M>(c);
        abi::exit_initialization_mode::<M>(c);
        abi::do_step::<M>(c, 0.0, 1e-3, 0);
        let mut own: fmi2FMUstate = std::ptr::null_mut();
        abi::get_fmu_state::<M>(c, &mut own);
        let mut n = 0usize;
        abi::serialized_fmu_state_size::<M>(c, own, &mut n);
        let mut real = vec![0u8; n];
        abi::serialize_fmu_state::<M>(c, own, real.as_mut_ptr() as *mut fmi2Byte, n);
        let mut blobs = vec![data.to_vec()];
        if let Ok(mut saved) = state::deserialize(&real, &guid_s, &table) {
            // the bytes as the model's own state, in a valid blob
            let mut s2 = saved.clone();
            s2.model = data.to_vec();
            blobs.push(state::serialize(&s2, &guid_s));
            // the bytes XORed into the real model state
            for (i, b) in data.iter().enumerate() {
                if saved.model.is_empty() {
                    break;
                }
                let k = (i * 7) % saved.model.len();
                saved.model[k] ^= b;
            }
            blobs.push(state::serialize(&saved, &guid_s));
            // the bytes XORed into the whole payload, checksum fixed
            let mut p = real.clone();
            let end = p.len() - 8;
            for (i, b) in data.iter().enumerate() {
                let k = 28 + i % (end - 28);
                p[k] ^= b;
            }
            let sum = state::fnv1a64(&p[..end]);
            p[end..].copy_from_slice(&sum.to_le_bytes());
            blobs.push(p);
        }
        for blob in &blobs {
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            let s = abi::de_serialize_fmu_state::<M>(c, blob.as_ptr() as *const fmi2Byte, blob.len(), &mut st);
            if s == fmi2Status_fmi2OK {
                let s = abi::set_fmu_state::<M>(c, st);
                assert_eq!(s, fmi2Status_fmi2OK, "a deserialized state was refused by fmi2SetFMUstate");
                let mut t = 0.0;
                abi::get_real_status::<M>(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
                let _ = abi::do_step::<M>(c, t, 1e-3, 0);
                for v in &table.variables {
                    if v.ty() == Type::Real {
                        let mut x = 0.0;
                        if abi::get_real::<M>(c, &v.vr, 1, &mut x) == fmi2Status_fmi2OK {
                            assert!(x.is_finite(), "{} read {x} with fmi2OK", v.name);
                        }
                    }
                }
                abi::free_fmu_state::<M>(c, &mut st);
                // back to a good state for the next blob
                abi::set_fmu_state::<M>(c, own);
            }
        }
        abi::free_instance::<M>(c);
    }
}
