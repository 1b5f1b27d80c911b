//! The FMI 2.0 Co-Simulation C functions, generic over the model. [`crate::export_fmi2!`]
//! emits one `#[no_mangle] extern "C" fn fmi2*` per function below, each a one-line call.
//!
//! Every function:
//! - looks its `fmi2Component` up in the registry of live instances (a NULL, freed or foreign
//!   pointer gets `fmi2Error`, it is never dereferenced);
//! - checks the call against the state machine of FMI 2.0 §4.2.4 (an illegal call is refused
//!   with `fmi2Error` and a logged message, and leaves the instance unchanged);
//! - refuses NULL array pointers and unknown value references with `fmi2Error`, naming them;
//! - runs inside `catch_unwind`: a panic is logged and becomes `fmi2Error`, the instance goes to
//!   mode Error (from which `fmi2Reset`, `fmi2SetFMUstate` or `fmi2FreeInstance` recover).
//!
//! Refusals of bad arguments leave the instance as it was; a failure of the model
//! (`initialize`, `do_step`, `load_state`) puts it in mode Error (FMI 2.0 §2.1.3: after
//! `fmi2Error` the simulation can only continue from a saved FMU state or after a reset).
//!
//! # Safety
//! All functions are `unsafe`: the master must pass pointers that satisfy the FMI 2.0 C API
//! (arrays of at least the given length, NUL-terminated strings).

// Every function shares the module's `# Safety` contract above.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::description;
use super::instance::{self, c_str, cstring, Instance, Logger, CAT_DISCARD};
use super::model::{Fmi2Model, InstantiateContext};
use super::state::{self, Mode, Saved};
use super::sys::*;
use super::variables::{SetPhase, Table, Type, Value, Variable};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;

/// Modes in which an instance exists (everything but start/end and fatal).
const ANY: &[Mode] = &[
    Mode::Instantiated,
    Mode::InitializationMode,
    Mode::StepComplete,
    Mode::StepFailed,
    Mode::Terminated,
    Mode::Error,
];
/// `fmi2Get{Real,Integer,Boolean,String}`, `fmi2GetDirectionalDerivative` (FMI 2.0 §4.2.4).
const GET: &[Mode] = &[Mode::InitializationMode, Mode::StepComplete, Mode::StepFailed, Mode::Terminated, Mode::Error];
/// `fmi2Set{Real,Integer,Boolean,String}`, `fmi2SetRealInputDerivatives`.
const SET: &[Mode] = &[Mode::Instantiated, Mode::InitializationMode, Mode::StepComplete];
/// `fmi2GetRealOutputDerivatives`, `fmi2Get*Status`.
const AFTER_STEP: &[Mode] = &[Mode::StepComplete, Mode::StepFailed, Mode::Terminated, Mode::Error];
const STATUS: &[Mode] = &[Mode::StepComplete, Mode::StepFailed, Mode::Terminated];

type R = Result<fmi2Status, String>;

/// Longest string value `fmi2SetString` accepts, bytes.
pub const MAX_STRING_BYTES: usize = 65_536;
/// Most FMU states one instance keeps alive at a time (`fmi2GetFMUstate` and
/// `fmi2DeSerializeFMUstate` with a NULL `*FMUstate` make a new one; `fmi2FreeFMUstate` frees).
pub const MAX_FMU_STATES: usize = 10_000;

/// Runs `f` on the live instance `c` if its mode is in `allowed`; see the module docs.
unsafe fn with<M: Fmi2Model>(
    c: fmi2Component,
    func: &str,
    allowed: &[Mode],
    f: impl FnOnce(&mut Instance<M>) -> R,
) -> fmi2Status {
    let run = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: lookup only returns registered, live instances.
        let Some(inst) = (unsafe { instance::lookup::<M>(c) }) else {
            return Err(None);
        };
        if !allowed.contains(&inst.mode) {
            return Err(Some(format!(
                "{func}: not allowed in state {:?} (FMI 2.0 §4.2.4 allows it in {allowed:?})",
                inst.mode
            )));
        }
        f(inst).map_err(|m| Some(format!("{func}: {m}")))
    }));
    // SAFETY: as above; the closure's borrow has ended.
    let inst = unsafe { instance::lookup::<M>(c) };
    // the model's notes of this call ([`instance::note`]), before its outcome
    let notes = instance::take_notes();
    if let Some(inst) = &inst {
        for n in &notes {
            let _ = catch_unwind(AssertUnwindSafe(|| inst.log.note(&format!("{func}: {n}"))));
        }
    }
    match (run, inst) {
        (Ok(Ok(status)), _) => status,
        (Ok(Err(Some(msg))), Some(inst)) => {
            inst.log.error(&msg);
            ERROR
        }
        (Ok(Err(_)), _) => ERROR,
        (Err(p), Some(inst)) => {
            inst.mode = Mode::Error;
            let msg = format!("{func}: internal error (panic): {}", instance::panic_message(&*p));
            // The logger itself may be what panicked: do not let a second panic escape.
            let _ = catch_unwind(AssertUnwindSafe(|| inst.log.error(&msg)));
            ERROR
        }
        (Err(_), None) => ERROR,
    }
}

/// A slice from a master's array; NULL is refused unless `n == 0`.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL (with {n} elements)"));
    }
    // SAFETY: the master guarantees `n` elements (FMI 2.0 §2.1.7).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL (with {n} elements)"));
    }
    // SAFETY: as in `slice`.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

fn var(table: &Table, vr: fmi2ValueReference, i: usize, ty: Type) -> Result<&Variable, String> {
    let v = table
        .get(vr)
        .ok_or_else(|| format!("value reference {vr} (vr[{i}]) is not a variable of this FMU"))?;
    if v.ty() != ty {
        return Err(format!("value reference {vr} (vr[{i}]) is '{}', a {}, not a {}", v.name, v.ty().name(), ty.name()));
    }
    Ok(v)
}

// ---------------------------------------------------------------------------------------------
// §2.1.4 Inquire platform and version number of the header files

/// `fmi2GetTypesPlatform`: "default" (FMI 2.0 §2.1.4).
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}
/// `fmi2GetVersion`: "2.0" (FMI 2.0 §2.1.4).
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

// ---------------------------------------------------------------------------------------------
// §2.1.5 Creation, destruction and logging of FMU instances

/// `fmi2SetDebugLogging` (FMI 2.0 §2.1.5): see [`Logger`] for the policy.
pub unsafe fn set_debug_logging<M: Fmi2Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetDebugLogging", ANY, |inst| {
            let cats = slice(categories, n, "categories")?;
            let mut names = Vec::with_capacity(n);
            for (i, &p) in cats.iter().enumerate() {
                names.push(c_str(p).ok_or_else(|| format!("categories[{i}] is NULL or not UTF-8"))?);
            }
            inst.log.set(logging_on != 0, &names)?;
            Ok(OK)
        })
    }
}

/// `fmi2Instantiate` (FMI 2.0 §2.1.5). Returns NULL (after logging why, when a logger is given)
/// if `functions` is NULL, `fmuType` is not `fmi2CoSimulation`, the GUID differs from the one
/// of the modelDescription, or the model cannot be created. The callback struct is copied.
pub unsafe fn instantiate<M: Fmi2Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| -> Option<fmi2Component> {
        if functions.is_null() {
            return None;
        }
        // SAFETY: non-NULL, and valid during this call (FMI 2.0 §2.1.5); copied here.
        let callbacks = unsafe { *functions };
        let name = c_str(instance_name).unwrap_or("?");
        let log = Logger::new(callbacks, name, logging_on != 0);
        let fail = |msg: String| {
            log.error(&format!("fmi2Instantiate: {msg}"));
            None
        };
        if c_str(instance_name).is_none() {
            return fail("instanceName is NULL or not UTF-8".into());
        }
        if fmu_type != fmi2Type_fmi2CoSimulation {
            return fail(format!("fmuType {fmu_type} refused: this FMU is fmi2CoSimulation (1) only"));
        }
        let (_, own_guid) = match description::generate::<M>() {
            Ok(x) => x,
            Err(e) => return fail(format!("invalid variable table: {e}")),
        };
        match c_str(guid) {
            None => return fail("fmuGUID is NULL or not UTF-8".into()),
            Some(g) if g != own_guid => {
                return fail(format!("GUID {g:?} does not match this FMU's GUID {own_guid:?} (modelDescription and binary differ)"))
            }
            Some(_) => {}
        }
        let resource_dir = match c_str(resource_location) {
            None => None,
            Some(uri) => match instance::resource_path(uri) {
                Ok(p) => Some(p),
                Err(e) => return fail(e),
            },
        };
        let table = Table::new(M::variables()).ok()?;
        let ctx = InstantiateContext { instance_name: name, resource_dir: resource_dir.as_deref() };
        let model = match M::instantiate(&ctx) {
            Ok(m) => m,
            Err(e) => return fail(format!("model: {e}")),
        };
        log.event(&format!(
            "fmi2Instantiate: {} instantiated, resources {}",
            M::MODEL_IDENTIFIER,
            resource_dir.as_deref().map_or("none".to_string(), |p| p.display().to_string())
        ));
        let values = table.start_values();
        let inst = Box::new(Instance::<M> {
            log,
            mode: Mode::Instantiated,
            table,
            guid: own_guid,
            values,
            model,
            instance_name: name.to_owned(),
            resource_dir,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            first_step: None,
            needs_init: true,
            states: Default::default(),
            string_out: Vec::new(),
        });
        let p = Box::into_raw(inst);
        instance::register(p);
        Some(p as fmi2Component)
    }));
    match r {
        Ok(Some(p)) => p,
        _ => std::ptr::null_mut(),
    }
}

/// `fmi2FreeInstance` (FMI 2.0 §2.1.5): frees the instance and all its FMU states. A pointer
/// that is not a live instance (NULL, already freed) is ignored.
pub unsafe fn free_instance<M: Fmi2Model>(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if instance::unregister::<M>(c) {
            // SAFETY: was registered from Box::into_raw and is now unregistered: sole owner.
            drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
        }
    }));
}

// ---------------------------------------------------------------------------------------------
// §2.1.6 Initialization, termination and resetting

/// `fmi2SetupExperiment` (FMI 2.0 §2.1.6): only in state Instantiated. The tolerance is ignored
/// (the models are fixed-step); `startTime` becomes the first communication point, a defined
/// `stopTime` bounds `fmi2DoStep`.
pub unsafe fn setup_experiment<M: Fmi2Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", &[Mode::Instantiated], |inst| {
            if !start_time.is_finite() {
                return Err(format!("startTime {start_time} is not finite"));
            }
            let stop = (stop_time_defined != 0).then_some(stop_time);
            if let Some(s) = stop {
                if !(s.is_finite() && s >= start_time) {
                    return Err(format!("stopTime {s} is not finite or before startTime {start_time}"));
                }
            }
            inst.start_time = start_time;
            inst.time = start_time;
            inst.stop_time = stop;
            Ok(OK)
        })
    }
}

/// `fmi2EnterInitializationMode` (FMI 2.0 §2.1.6): Instantiated → InitializationMode.
pub unsafe fn enter_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2EnterInitializationMode", &[Mode::Instantiated], |inst| {
            inst.mode = Mode::InitializationMode;
            inst.needs_init = true;
            inst.log.event("fmi2EnterInitializationMode");
            Ok(OK)
        })
    }
}

/// Runs the model's `initialize` if values changed since its last run (initialization mode).
fn ensure_initialized<M: Fmi2Model>(inst: &mut Instance<M>) -> Result<(), String> {
    if inst.mode == Mode::InitializationMode && inst.needs_init {
        // a failed computation leaves the values as they were (a master reading them in the
        // error state never sees a half-written or non-finite output)
        let before = inst.values.clone();
        if let Err(e) = inst.model.initialize(&mut inst.values) {
            inst.mode = Mode::Error;
            inst.values = before;
            return Err(format!("initialization failed: {e}"));
        }
        if let Err(e) = check_outputs(inst, "initialization") {
            inst.values = before;
            return Err(e);
        }
        inst.needs_init = false;
    }
    Ok(())
}

/// After a model computation: every Real value must be finite (else mode Error).
fn check_outputs<M: Fmi2Model>(inst: &mut Instance<M>, what: &str) -> Result<(), String> {
    let bad = inst.values.as_slice().iter().position(|v| matches!(v, Value::Real(x) if !x.is_finite()));
    if let Some(i) = bad {
        inst.mode = Mode::Error;
        let v = &inst.table.variables[i];
        return Err(format!("{what} produced the non-finite value {} for '{}' (vr {})", inst.values.as_slice()[i], v.name, v.vr));
    }
    Ok(())
}

/// `fmi2ExitInitializationMode` (FMI 2.0 §2.1.6): builds the model from the parameters
/// (`initialize`) and enters StepComplete (§4.2.4 "slaveInitialized").
pub unsafe fn exit_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2ExitInitializationMode", &[Mode::InitializationMode], |inst| {
            ensure_initialized(inst)?;
            inst.mode = Mode::StepComplete;
            inst.log.event("fmi2ExitInitializationMode: stepping");
            Ok(OK)
        })
    }
}

/// `fmi2Terminate` (FMI 2.0 §2.1.6): from StepComplete or StepFailed to Terminated.
pub unsafe fn terminate<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2Terminate", &[Mode::StepComplete, Mode::StepFailed], |inst| {
            inst.mode = Mode::Terminated;
            inst.log.event("fmi2Terminate");
            Ok(OK)
        })
    }
}

/// `fmi2Reset` (FMI 2.0 §2.1.6): back to the state right after `fmi2Instantiate` — the model is
/// instantiated anew, all values return to their start values; saved FMU states and logging
/// switches are kept.
pub unsafe fn reset<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2Reset", ANY, |inst| {
            let ctx = InstantiateContext { instance_name: &inst.instance_name, resource_dir: inst.resource_dir.as_deref() };
            match M::instantiate(&ctx) {
                Ok(m) => inst.model = m,
                Err(e) => {
                    inst.mode = Mode::Error;
                    return Err(format!("model: {e}"));
                }
            }
            inst.values = inst.table.start_values();
            inst.mode = Mode::Instantiated;
            inst.time = 0.0;
            inst.start_time = 0.0;
            inst.stop_time = None;
            inst.first_step = None;
            inst.needs_init = true;
            inst.log.event("fmi2Reset");
            Ok(OK)
        })
    }
}

// ---------------------------------------------------------------------------------------------
// §2.1.7 Getting and setting variable values

unsafe fn get<M: Fmi2Model, T>(
    c: fmi2Component,
    func: &str,
    ty: Type,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    mut conv: impl FnMut(&Value, &mut T),
) -> fmi2Status {
    unsafe {
        with::<M>(c, func, GET, |inst| {
            let vrs = slice(vr, n, "vr")?;
            let out = slice_mut(out, n, "value")?;
            for (i, &r) in vrs.iter().enumerate() {
                var(&inst.table, r, i, ty)?;
            }
            ensure_initialized(inst)?;
            for (o, &r) in out.iter_mut().zip(vrs) {
                conv(inst.values.get(r).expect("checked"), o);
            }
            Ok(OK)
        })
    }
}

/// `fmi2GetReal` (FMI 2.0 §2.1.7). In initialization mode the model is (re)initialized first
/// if a value changed, so calculated initial unknowns are current.
pub unsafe fn get_real<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        get::<M, fmi2Real>(c, "fmi2GetReal", Type::Real, vr, n, value, |v, o| {
            if let Value::Real(x) = v {
                *o = *x
            }
        })
    }
}
/// `fmi2GetInteger` (FMI 2.0 §2.1.7).
pub unsafe fn get_integer<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Integer) -> fmi2Status {
    unsafe {
        get::<M, fmi2Integer>(c, "fmi2GetInteger", Type::Integer, vr, n, value, |v, o| {
            if let Value::Integer(x) = v {
                *o = *x
            }
        })
    }
}
/// `fmi2GetBoolean` (FMI 2.0 §2.1.7): fmi2True = 1, fmi2False = 0.
pub unsafe fn get_boolean<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Boolean) -> fmi2Status {
    unsafe {
        get::<M, fmi2Boolean>(c, "fmi2GetBoolean", Type::Boolean, vr, n, value, |v, o| {
            if let Value::Boolean(x) = v {
                *o = *x as fmi2Boolean
            }
        })
    }
}
/// `fmi2GetString` (FMI 2.0 §2.1.7): the returned strings stay valid until the next call of
/// `fmi2GetString` or `fmi2FreeInstance` on this instance.
pub unsafe fn get_string<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2String) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetString", GET, |inst| {
            let vrs = slice(vr, n, "vr")?;
            let out = slice_mut(value, n, "value")?;
            for (i, &r) in vrs.iter().enumerate() {
                var(&inst.table, r, i, Type::String)?;
            }
            ensure_initialized(inst)?;
            let strings: Vec<CString> = vrs
                .iter()
                .map(|&r| match inst.values.get(r) {
                    Some(Value::String(s)) => cstring(s),
                    _ => CString::default(),
                })
                .collect();
            for (o, s) in out.iter_mut().zip(&strings) {
                *o = s.as_ptr();
            }
            inst.string_out = strings;
            Ok(OK)
        })
    }
}

/// Common part of `fmi2Set*`: all values are checked first (unknown vr, type, settable in
/// this state per causality/variability, finite, min/max, the model's own check); only if all
/// pass are they stored, so a refused call changes nothing.
unsafe fn set<M: Fmi2Model>(
    c: fmi2Component,
    func: &str,
    ty: Type,
    vr: *const fmi2ValueReference,
    n: usize,
    values: impl FnOnce() -> Result<Vec<Value>, String>,
) -> fmi2Status {
    unsafe {
        with::<M>(c, func, SET, |inst| {
            let vrs = slice(vr, n, "vr")?;
            let values = values()?;
            let phase = match inst.mode {
                Mode::Instantiated => SetPhase::Instantiated,
                Mode::InitializationMode => SetPhase::InitializationMode,
                _ => SetPhase::Stepping,
            };
            for (i, (&r, val)) in vrs.iter().zip(&values).enumerate() {
                let v = var(&inst.table, r, i, ty)?;
                v.settable(phase)
                    .map_err(|e| format!("variable '{}' (vr {r}) cannot be set in state {:?}: {e}", v.name, inst.mode))?;
                inst.table.check_value(v, val)?;
                inst.model
                    .check(v, val)
                    .map_err(|e| format!("variable '{}' (vr {r}): value {val} refused: {e}", v.name))?;
            }
            for (&r, val) in vrs.iter().zip(values) {
                inst.values.put(r, val);
            }
            if n > 0 {
                inst.needs_init = true;
            }
            Ok(OK)
        })
    }
}

/// `fmi2SetReal` (FMI 2.0 §2.1.7): NaN and ±∞ are refused, naming the variable and the value.
pub unsafe fn set_real<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Real) -> fmi2Status {
    unsafe {
        set::<M>(c, "fmi2SetReal", Type::Real, vr, n, || {
            Ok(slice(value, n, "value")?.iter().map(|&x| Value::Real(x)).collect())
        })
    }
}
/// `fmi2SetInteger` (FMI 2.0 §2.1.7).
pub unsafe fn set_integer<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Integer) -> fmi2Status {
    unsafe {
        set::<M>(c, "fmi2SetInteger", Type::Integer, vr, n, || {
            Ok(slice(value, n, "value")?.iter().map(|&x| Value::Integer(x)).collect())
        })
    }
}
/// `fmi2SetBoolean` (FMI 2.0 §2.1.7): any non-zero value is fmi2True.
pub unsafe fn set_boolean<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Boolean) -> fmi2Status {
    unsafe {
        set::<M>(c, "fmi2SetBoolean", Type::Boolean, vr, n, || {
            Ok(slice(value, n, "value")?.iter().map(|&x| Value::Boolean(x != 0)).collect())
        })
    }
}
/// `fmi2SetString` (FMI 2.0 §2.1.7): the strings are copied; NULL or non-UTF-8 is refused.
pub unsafe fn set_string<M: Fmi2Model>(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2String) -> fmi2Status {
    unsafe {
        set::<M>(c, "fmi2SetString", Type::String, vr, n, || {
            slice(value, n, "value")?
                .iter()
                .enumerate()
                .map(|(i, &p)| {
                    let s = c_str(p).ok_or_else(|| format!("value[{i}] is NULL or not UTF-8"))?;
                    if s.len() > MAX_STRING_BYTES {
                        return Err(format!("value[{i}] is a string of {} bytes, longer than the limit of {MAX_STRING_BYTES}", s.len()));
                    }
                    Ok(Value::from(s))
                })
                .collect()
        })
    }
}

// ---------------------------------------------------------------------------------------------
// §2.1.8 Getting and setting the complete FMU state

/// `fmi2GetFMUstate` (FMI 2.0 §2.1.8): copies the state (mode, time, every variable value and
/// the model's bytes). If `*FMUstate` is a state of this instance it is overwritten, if it is
/// NULL a new one is made; any other pointer is refused.
pub unsafe fn get_fmu_state<M: Fmi2Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetFMUstate", ANY, |inst| {
            if s.is_null() {
                return Err("FMUstate is NULL".into());
            }
            let saved = inst.save();
            let cur = *s;
            if cur.is_null() {
                room_for_state(inst)?;
                let b = Box::new(saved);
                let key = &*b as *const Saved as usize;
                inst.states.insert(key, b);
                *s = key as fmi2FMUstate;
            } else {
                let slot = inst
                    .states
                    .get_mut(&(cur as usize))
                    .ok_or("*FMUstate is neither NULL nor a state of this instance")?;
                **slot = saved;
            }
            Ok(OK)
        })
    }
}

/// `fmi2SetFMUstate` (FMI 2.0 §2.1.8): restores a state made by this instance.
pub unsafe fn set_fmu_state<M: Fmi2Model>(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetFMUstate", ANY, |inst| {
            let saved = inst
                .states
                .get(&(s as usize))
                .ok_or("FMUstate is NULL or not a state of this instance (freed, or from another instance)")?
                .clone();
            inst.restore(&saved)?;
            inst.log.event(&format!("fmi2SetFMUstate: time {}", inst.time));
            Ok(OK)
        })
    }
}

/// `fmi2FreeFMUstate` (FMI 2.0 §2.1.8): frees a state and sets `*FMUstate` to NULL; a NULL
/// `*FMUstate` is ignored.
pub unsafe fn free_fmu_state<M: Fmi2Model>(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2FreeFMUstate", ANY, |inst| {
            if s.is_null() {
                return Err("FMUstate is NULL".into());
            }
            if (*s).is_null() {
                return Ok(OK);
            }
            inst.states.remove(&(*s as usize)).ok_or("*FMUstate is not a state of this instance")?;
            *s = std::ptr::null_mut();
            Ok(OK)
        })
    }
}

fn room_for_state<M: Fmi2Model>(inst: &Instance<M>) -> Result<(), String> {
    if inst.states.len() >= MAX_FMU_STATES {
        return Err(format!("{} FMU states of this instance are alive, the limit is {MAX_FMU_STATES}: free some with fmi2FreeFMUstate", inst.states.len()));
    }
    Ok(())
}

/// A deserialized state comes from outside: before it is accepted, every value must pass the
/// checks a set would (type, finite, min/max, the model's own check), the times must be
/// consistent, and the model must accept its bytes (tried on a fresh model, so the instance is
/// untouched). A state that passes here restores without error at `fmi2SetFMUstate`.
fn check_saved<M: Fmi2Model>(inst: &Instance<M>, saved: &Saved) -> Result<(), String> {
    let bad = |what: String| Err(format!("state refused: {what}"));
    if !saved.time.is_finite() || !saved.start_time.is_finite() {
        return bad(format!("time {} / start time {} not finite", saved.time, saved.start_time));
    }
    if let Some(stop) = saved.stop_time {
        if !(stop.is_finite() && stop >= saved.start_time && saved.time <= stop + 1e-9 * stop.abs().max(1.0)) {
            return bad(format!("stop time {stop} not finite or before the start time {} or the time {}", saved.start_time, saved.time));
        }
    }
    if let Some(h) = saved.first_step {
        if !(h.is_finite() && h > 0.0) {
            return bad(format!("step size {h} not finite and > 0"));
        }
    }
    for (var, val) in inst.table.variables.iter().zip(&saved.values) {
        inst.table.check_value(var, val).map_err(|e| format!("state refused: {e}"))?;
        if let Value::String(s) = val {
            if s.len() > MAX_STRING_BYTES {
                return bad(format!("variable '{}' holds a string of {} bytes, longer than the limit of {MAX_STRING_BYTES}", var.name, s.len()));
            }
        }
        if var.causality != super::variables::Causality::Output {
            inst.model.check(var, val).map_err(|e| format!("state refused: variable '{}' (vr {}): value {val}: {e}", var.name, var.vr))?;
        }
    }
    let ctx = InstantiateContext { instance_name: &inst.instance_name, resource_dir: inst.resource_dir.as_deref() };
    let mut trial = M::instantiate(&ctx).map_err(|e| format!("state refused: model: {e}"))?;
    trial.load_state(&saved.model).map_err(|e| format!("state refused by the model: {e}"))?;
    Ok(())
}

fn saved_of<M: Fmi2Model>(inst: &Instance<M>, s: fmi2FMUstate) -> Result<&Saved, String> {
    inst.states
        .get(&(s as usize))
        .map(|b| &**b)
        .ok_or_else(|| "FMUstate is NULL or not a state of this instance".to_string())
}

/// `fmi2SerializedFMUstateSize` (FMI 2.0 §2.1.8).
pub unsafe fn serialized_fmu_state_size<M: Fmi2Model>(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializedFMUstateSize", ANY, |inst| {
            if size.is_null() {
                return Err("size is NULL".into());
            }
            *size = state::serialize(saved_of(inst, s)?, &inst.guid).len();
            Ok(OK)
        })
    }
}

/// `fmi2SerializeFMUstate` (FMI 2.0 §2.1.8): writes the blob described in [`state`] into a
/// buffer of at least `fmi2SerializedFMUstateSize` bytes.
pub unsafe fn serialize_fmu_state<M: Fmi2Model>(c: fmi2Component, s: fmi2FMUstate, out: *mut fmi2Byte, size: usize) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializeFMUstate", ANY, |inst| {
            let blob = state::serialize(saved_of(inst, s)?, &inst.guid);
            if size < blob.len() {
                return Err(format!("buffer of {size} bytes is smaller than the state ({} bytes)", blob.len()));
            }
            let out = slice_mut(out as *mut u8, blob.len(), "serializedState")?;
            out.copy_from_slice(&blob);
            Ok(OK)
        })
    }
}

/// `fmi2DeSerializeFMUstate` (FMI 2.0 §2.1.8): verifies magic, format version, GUID, length
/// and checksum; a wrong, truncated or corrupted blob is refused. The state is then usable with
/// `fmi2SetFMUstate` (also in another instance than the one that serialized it).
pub unsafe fn de_serialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    blob: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DeSerializeFMUstate", ANY, |inst| {
            if s.is_null() {
                return Err("FMUstate is NULL".into());
            }
            if blob.is_null() {
                return Err("serializedState is NULL".into());
            }
            let bytes = slice(blob as *const u8, size, "serializedState")?;
            let saved = state::deserialize(bytes, &inst.guid, &inst.table)?;
            check_saved(inst, &saved)?;
            let cur = *s;
            if cur.is_null() {
                room_for_state(inst)?;
                let b = Box::new(saved);
                let key = &*b as *const Saved as usize;
                inst.states.insert(key, b);
                *s = key as fmi2FMUstate;
            } else {
                let slot = inst
                    .states
                    .get_mut(&(cur as usize))
                    .ok_or("*FMUstate is neither NULL nor a state of this instance")?;
                **slot = saved;
            }
            Ok(OK)
        })
    }
}

// ---------------------------------------------------------------------------------------------
// §2.1.9 Partial derivatives; §4.2.1 input/output derivatives — not provided

/// `fmi2GetDirectionalDerivative` (FMI 2.0 §2.1.9): not provided
/// (`providesDirectionalDerivative="false"`), always `fmi2Error`.
pub unsafe fn get_directional_derivative<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2GetDirectionalDerivative", GET, |_| Err("not provided (providesDirectionalDerivative=false)".into())) }
}
/// `fmi2SetRealInputDerivatives` (FMI 2.0 §4.2.1): inputs are not interpolated
/// (`canInterpolateInputs="false"`), always `fmi2Error`.
pub unsafe fn set_real_input_derivatives<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2SetRealInputDerivatives", SET, |_| Err("not supported (canInterpolateInputs=false)".into())) }
}
/// `fmi2GetRealOutputDerivatives` (FMI 2.0 §4.2.1): `maxOutputDerivativeOrder="0"`, always
/// `fmi2Error`.
pub unsafe fn get_real_output_derivatives<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2GetRealOutputDerivatives", AFTER_STEP, |_| Err("not supported (maxOutputDerivativeOrder=0)".into())) }
}

// ---------------------------------------------------------------------------------------------
// §4.2.2 Computation

/// `fmi2DoStep` (FMI 2.0 §4.2.2): only in StepComplete. `currentCommunicationPoint` must equal
/// the FMU's time (to 1e-9 relative), `communicationStepSize` must be finite and > 0, must not
/// pass a defined stop time and, unless the model can handle variable step sizes, must equal
/// the first step. A model failure (or a non-finite output) puts the instance in mode Error.
/// `noSetFMUStatePriorToCurrentPoint` is accepted and ignored.
pub unsafe fn do_step<M: Fmi2Model>(c: fmi2Component, t: fmi2Real, h: fmi2Real, _no_prior: fmi2Boolean) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DoStep", &[Mode::StepComplete], |inst| {
            if !t.is_finite() || !h.is_finite() || h <= 0.0 || !(t + h).is_finite() || t + h == t {
                return Err(format!(
                    "currentCommunicationPoint {} / communicationStepSize {}: need finite values and a step > 0 that advances the time",
                    crate::limits::short(t),
                    crate::limits::short(h)
                ));
            }
            let tol = 1e-9 * inst.time.abs().max(1.0);
            if (t - inst.time).abs() > tol {
                return Err(format!("currentCommunicationPoint {t} differs from the FMU's time {}", inst.time));
            }
            if let Some(stop) = inst.stop_time {
                if t + h > stop + 1e-9 * stop.abs().max(1.0) {
                    return Err(format!("step to {} passes the stopTime {stop}", t + h));
                }
            }
            match inst.first_step {
                None => inst.first_step = Some(h),
                Some(h0) if !M::info().can_handle_variable_communication_step_size && (h - h0).abs() > 1e-12 * h0 => {
                    return Err(format!("communicationStepSize {h} differs from the first one {h0} (canHandleVariableCommunicationStepSize=false)"));
                }
                _ => {}
            }
            let before = inst.values.clone();
            if let Err(e) = inst.model.do_step(&mut inst.values, t, h) {
                inst.mode = Mode::Error;
                inst.values = before;
                return Err(format!("step from t = {} s by {} s failed: {e}", crate::limits::short(t), crate::limits::short(h)));
            }
            if let Err(e) = check_outputs(inst, "the step") {
                inst.values = before;
                return Err(e);
            }
            inst.time = t + h;
            Ok(OK)
        })
    }
}

/// `fmi2CancelStep` (FMI 2.0 §4.2.2): no asynchronous step can be in progress
/// (`canRunAsynchronuously="false"`), always `fmi2Error`.
pub unsafe fn cancel_step<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2CancelStep", ANY, |_| Err("no asynchronous step in progress (canRunAsynchronuously=false)".into())) }
}

// ---------------------------------------------------------------------------------------------
// §4.2.3 Retrieving status information from the slave

fn discard<M: Fmi2Model>(inst: &Instance<M>, func: &str, what: &str) -> R {
    inst.log.log(DISCARD, CAT_DISCARD, &format!("{func}: {what} is not available (no asynchronous stepping)"));
    Ok(DISCARD)
}

/// `fmi2GetStatus` (FMI 2.0 §4.2.3): `fmi2Discard`, as no step is ever pending.
pub unsafe fn get_status<M: Fmi2Model>(c: fmi2Component, _s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetStatus", STATUS, |inst| {
            if value.is_null() {
                return Err("value is NULL".into());
            }
            discard(inst, "fmi2GetStatus", "the status")
        })
    }
}
/// `fmi2GetRealStatus` (FMI 2.0 §4.2.3): `fmi2LastSuccessfulTime` gives the FMU's time; other
/// kinds `fmi2Discard`.
pub unsafe fn get_real_status<M: Fmi2Model>(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetRealStatus", STATUS, |inst| {
            if value.is_null() {
                return Err("value is NULL".into());
            }
            if s == fmi2StatusKind_fmi2LastSuccessfulTime {
                *value = inst.time;
                Ok(OK)
            } else {
                discard(inst, "fmi2GetRealStatus", "this status kind")
            }
        })
    }
}
/// `fmi2GetIntegerStatus` (FMI 2.0 §4.2.3): no integer status is defined, `fmi2Discard`.
pub unsafe fn get_integer_status<M: Fmi2Model>(c: fmi2Component, _s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetIntegerStatus", STATUS, |inst| {
            if value.is_null() {
                return Err("value is NULL".into());
            }
            discard(inst, "fmi2GetIntegerStatus", "an integer status")
        })
    }
}
/// `fmi2GetBooleanStatus` (FMI 2.0 §4.2.3): `fmi2Terminated` is fmi2False (the FMU never asks to
/// end the simulation); other kinds `fmi2Discard`.
pub unsafe fn get_boolean_status<M: Fmi2Model>(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetBooleanStatus", STATUS, |inst| {
            if value.is_null() {
                return Err("value is NULL".into());
            }
            if s == fmi2StatusKind_fmi2Terminated {
                *value = 0;
                Ok(OK)
            } else {
                discard(inst, "fmi2GetBooleanStatus", "this status kind")
            }
        })
    }
}
/// `fmi2GetStringStatus` (FMI 2.0 §4.2.3): `fmi2PendingStatus` only exists while a step is
/// pending, `fmi2Discard`.
pub unsafe fn get_string_status<M: Fmi2Model>(c: fmi2Component, _s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetStringStatus", STATUS, |inst| {
            if value.is_null() {
                return Err("value is NULL".into());
            }
            discard(inst, "fmi2GetStringStatus", "the pending status")
        })
    }
}
