//! Helpers for the FMI layer's tests. Each test file that includes this module invokes
//! `contactline::export_fmi2!(Oscillator)` itself, so the calls below go through the very
//! `extern "C"` functions the macro exports (module `crate::fmi2_exports`).
#![allow(dead_code)]

use std::ffi::{c_char, CStr, CString};
use std::sync::{Mutex, Once};

pub use contactline::fmi2::sys::*;
use contactline::fmu::oscillator::Oscillator;

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;

/// Messages logged by the FMUs: (instance name, level, message). The master's logger is
/// fmi-sys's C-variadic `callback_logger_handler` (logger.c), which formats the message and
/// forwards it to the `log` crate, captured here.
static LOG: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOG.lock().unwrap().push((r.target().to_owned(), r.level(), r.args().to_string()));
    }
    fn flush(&self) {}
}

pub fn init_log() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// All messages logged by instance `name`.
pub fn messages(name: &str) -> Vec<String> {
    LOG.lock().unwrap().iter().filter(|(n, _, _)| n == name).map(|(_, _, m)| m.clone()).collect()
}
/// Messages of instance `name` at level Error.
pub fn errors(name: &str) -> Vec<String> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(n, l, _)| n == name && *l == log::Level::Error)
        .map(|(_, _, m)| m.clone())
        .collect()
}
pub fn last_error(name: &str) -> String {
    errors(name).pop().unwrap_or_default()
}

pub fn callbacks() -> fmi2CallbackFunctions {
    init_log();
    fmi2CallbackFunctions {
        logger: Some(logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

pub fn cs(s: &str) -> CString {
    CString::new(s).unwrap()
}

pub fn guid() -> String {
    contactline::fmi2::guid::<Oscillator>()
}

pub fn str_of(p: *const c_char) -> String {
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

#[allow(unused_imports)]
pub use contactline::fmu::oscillator::vr;
