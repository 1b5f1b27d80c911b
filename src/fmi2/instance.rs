//! One FMU instance: its copy of the master's callbacks, logging switches, mode, values, model
//! and saved FMU states; and the registry of live instances that lets every entry point refuse
//! a pointer that is not a live instance instead of dereferencing it.

use std::any::TypeId;
use std::collections::{BTreeMap, HashMap};
use std::ffi::{c_char, CString};
use std::path::PathBuf;
use std::sync::Mutex;

use super::model::Fmi2Model;
use super::state::{Mode, Saved};
use super::sys;
use super::variables::{Table, Values};

/// Log categories declared in `<LogCategories>` (FMI 2.0 §2.2.4) and understood by
/// `fmi2SetDebugLogging`. Names follow the FMI 2.0 examples / Reference FMUs.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "Mode changes: instantiation, initialization, termination, reset, FMU state set"),
    ("logStatusWarning", "Messages of calls that return fmi2Warning"),
    ("logStatusDiscard", "Messages of calls that return fmi2Discard"),
    ("logStatusError", "Messages of calls that return fmi2Error (always reported)"),
    ("logStatusFatal", "Messages of calls that return fmi2Fatal (always reported)"),
    ("logAll", "All categories"),
];

pub(crate) const CAT_EVENTS: usize = 0;
pub(crate) const CAT_WARNING: usize = 1;
pub(crate) const CAT_DISCARD: usize = 2;
pub(crate) const CAT_ERROR: usize = 3;
pub(crate) const CAT_FATAL: usize = 4;
const CAT_ALL: usize = 5;

/// Logging through the master's `fmi2CallbackLogger` (FMI 2.0 §2.1.5).
///
/// The callback struct is COPIED at `fmi2Instantiate`: the standard only guarantees the
/// pointer during that call and at least one master passes a stack temporary.
///
/// Policy: `loggingOn` (at instantiation, or by `fmi2SetDebugLogging`) switches the categories;
/// messages of `fmi2Error`/`fmi2Fatal` are always passed to the logger, since the status code
/// alone does not say what went wrong (as the FMI Reference FMUs do). The logger is C-variadic;
/// it is always called with the format `"%s"` and the message as the one argument, so a `%`
/// in a message is never interpreted.
pub(crate) struct Logger {
    callbacks: sys::fmi2CallbackFunctions,
    name: CString,
    enabled: [bool; LOG_CATEGORIES.len()],
}

// SAFETY: the callback struct holds C function pointers and the master's opaque environment
// pointer; FMI 2.0 lets an instance be called from any thread (never concurrently).
unsafe impl Send for Logger {}

impl Logger {
    pub(crate) fn new(callbacks: sys::fmi2CallbackFunctions, name: &str, logging_on: bool) -> Logger {
        Logger { callbacks, name: cstring(name), enabled: [logging_on; LOG_CATEGORIES.len()] }
    }

    /// `fmi2SetDebugLogging` semantics (FMI 2.0 §2.1.5): with no categories `logging_on`
    /// applies to all; otherwise to the listed ones (`logAll` = every category). An unknown
    /// category name is an error.
    pub(crate) fn set(&mut self, logging_on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [logging_on; LOG_CATEGORIES.len()];
            return Ok(());
        }
        let mut idx = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(CAT_ALL) => idx.extend(0..LOG_CATEGORIES.len()),
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<_> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(format!("unknown log category {c:?} (known: {})", known.join(", ")));
                }
            }
        }
        for i in idx {
            self.enabled[i] = logging_on;
        }
        Ok(())
    }

    pub(crate) fn enabled(&self, category: usize) -> bool {
        self.enabled[category] || self.enabled[CAT_ALL]
    }

    /// Passes `message` to the master if the category is enabled (errors and fatal: always).
    pub(crate) fn log(&self, status: sys::fmi2Status, category: usize, message: &str) {
        let always = matches!(category, CAT_ERROR | CAT_FATAL);
        if !(always || self.enabled(category)) {
            return;
        }
        let Some(logger) = self.callbacks.logger else { return };
        let cat = cstring(LOG_CATEGORIES[category].0);
        let msg = cstring(message);
        // SAFETY: the master's logger, called with valid NUL-terminated strings that live across
        // the call; format "%s" consumes exactly the one variadic `char*` argument.
        unsafe {
            logger(
                self.callbacks.componentEnvironment,
                self.name.as_ptr(),
                status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            )
        }
    }
    pub(crate) fn error(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2Error, CAT_ERROR, message)
    }
    /// A [`note`]: always passed, as a warning.
    pub(crate) fn note(&self, message: &str) {
        let Some(logger) = self.callbacks.logger else { return };
        let cat = cstring(LOG_CATEGORIES[CAT_WARNING].0);
        let msg = cstring(message);
        // SAFETY: as in `log`.
        unsafe { logger(self.callbacks.componentEnvironment, self.name.as_ptr(), sys::fmi2Status_fmi2Warning, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr()) }
    }
    pub(crate) fn event(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2OK, CAT_EVENTS, message)
    }
}

thread_local! {
    /// Notes of the model call running on this thread ([`note`]), logged by the layer when the
    /// call returns.
    static NOTES: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A note for the master from inside a model call (`initialize`, `do_step`, `load_state`): what
/// the FMU did instead of what was asked, the call still succeeding — e.g. a corrupt model-cache
/// file rebuilt, which the CLI prints as a `note:`. The layer passes it to the master's logger
/// when the call returns, with status fmi2Warning in category `logStatusWarning`, whatever
/// `loggingOn` says (a master that logs nothing would never learn it; the call returns its own
/// status).
pub fn note(message: impl Into<String>) {
    NOTES.with(|n| n.borrow_mut().push(message.into()));
}

/// The notes of the call that just ran on this thread (and forgets them).
pub(crate) fn take_notes() -> Vec<String> {
    NOTES.with(|n| std::mem::take(&mut *n.borrow_mut()))
}

/// A C string from any Rust string (interior NULs replaced, so this never fails).
pub(crate) fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{2400}")).unwrap_or_default()
}

/// An instance of model `M`, behind the `fmi2Component` pointer.
pub struct Instance<M: Fmi2Model> {
    pub(crate) log: Logger,
    pub(crate) mode: Mode,
    pub(crate) table: Table,
    pub(crate) guid: String,
    pub(crate) values: Values,
    pub(crate) model: M,
    pub(crate) instance_name: String,
    pub(crate) resource_dir: Option<PathBuf>,
    /// Current communication point.
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// The first communication step size (checked when the model cannot vary it).
    pub(crate) first_step: Option<f64>,
    /// Values changed since the model last ran `initialize` (initialization mode).
    pub(crate) needs_init: bool,
    /// FMU states made by this instance, by address (the `fmi2FMUstate` handle).
    pub(crate) states: HashMap<usize, Box<Saved>>,
    /// Strings returned by the last `fmi2GetString` (valid until the next call, FMI 2.0 §2.1.7).
    pub(crate) string_out: Vec<CString>,
}

impl<M: Fmi2Model> Instance<M> {
    pub(crate) fn save(&self) -> Saved {
        Saved {
            mode: self.mode,
            needs_init: self.needs_init,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            first_step: self.first_step,
            values: self.values.as_slice().to_vec(),
            model: self.model.save_state(),
        }
    }
    /// Restores a saved state. On a model error the instance is left in mode Error.
    pub(crate) fn restore(&mut self, s: &Saved) -> Result<(), String> {
        if let Err(e) = self.model.load_state(&s.model) {
            self.mode = Mode::Error;
            return Err(format!("the model refused the state: {e}"));
        }
        self.values.as_mut_slice().clone_from_slice(&s.values);
        self.mode = s.mode;
        self.needs_init = s.needs_init;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.first_step = s.first_step;
        Ok(())
    }
}

/// Live instances: address → model type. Every entry point looks its `fmi2Component` up here
/// before dereferencing it, so a NULL, freed or foreign pointer is refused with `fmi2Error`.
static LIVE: Mutex<BTreeMap<usize, TypeId>> = Mutex::new(BTreeMap::new());

pub(crate) fn register<M: Fmi2Model>(p: *mut Instance<M>) {
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).insert(p as usize, TypeId::of::<M>());
}
pub(crate) fn unregister<M: Fmi2Model>(p: sys::fmi2Component) -> bool {
    let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    if live.get(&(p as usize)) == Some(&TypeId::of::<M>()) {
        live.remove(&(p as usize));
        true
    } else {
        false
    }
}
/// The instance behind `c`, if `c` is a live instance of `M`.
///
/// # Safety
/// The master must not call one instance from two threads at once (FMI 2.0 §2.1.5).
pub(crate) unsafe fn lookup<'a, M: Fmi2Model>(c: sys::fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    let live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    if live.get(&(c as usize)) == Some(&TypeId::of::<M>()) {
        // SAFETY: registered by fmi2Instantiate from a Box<Instance<M>> and not yet freed.
        Some(unsafe { &mut *(c as *mut Instance<M>) })
    } else {
        None
    }
}

/// The message of a panic payload.
pub(crate) fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_owned()
    }
}

/// Decodes `fmuResourceLocation` (FMI 2.0 §2.1.5: a URI, RFC 3986, `file:` scheme) to a path:
/// `file:///a/b`, `file://localhost/a/b` and `file:/a/b`, with `%XX` escapes decoded. A string
/// without a scheme is taken as a path.
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let rest = if let Some(r) = uri.strip_prefix("file://") {
        if let Some(r) = r.strip_prefix("localhost/") {
            format!("/{r}")
        } else if r.starts_with('/') {
            r.to_owned()
        } else {
            return Err(format!("resource location {uri:?}: file URI with a remote host is not supported"));
        }
    } else if let Some(r) = uri.strip_prefix("file:") {
        r.to_owned()
    } else if uri.contains("://") {
        return Err(format!("resource location {uri:?}: only file: URIs are supported"));
    } else {
        uri.to_owned()
    };
    let b = rest.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            if i + 2 >= b.len() {
                return Err(format!("resource location {uri:?}: truncated %-escape"));
            }
            let hex = std::str::from_utf8(&b[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok());
            match hex {
                Some(x) => {
                    out.push(x);
                    i += 3;
                    continue;
                }
                None => return Err(format!("resource location {uri:?}: bad %-escape")),
            }
        }
        out.push(b[i]);
        i += 1;
    }
    let s = String::from_utf8(out).map_err(|_| format!("resource location {uri:?}: not UTF-8 after decoding"))?;
    Ok(PathBuf::from(s))
}

pub(crate) fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the master passes NUL-terminated strings (FMI 2.0 §2.1.2 fmi2String).
    unsafe { std::ffi::CStr::from_ptr(p) }.to_str().ok()
}
