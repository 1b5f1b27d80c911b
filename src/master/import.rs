//! The importing side of FMI 2.0 co-simulation: what a master needs to run a `.fmu` file. Kept
//! apart from the export layer [`crate::fmi2`]; it shares only fmi-sys's C types with it.
//!
//! [`Fmu::open`] unzips the archive into a temporary directory of its own, reads
//! `modelDescription.xml` (fmi-schema's FMI 2.0 reader: GUID, co-simulation `modelIdentifier`,
//! value references by name), loads `binaries/<platform>/<modelIdentifier>.so` with libloading and
//! resolves the fmi2 functions as fmi-sys's `fmi2…TYPE` pointers. [`Fmu::instantiate`] gives an
//! [`Instance`]: one co-simulation slave, logging through fmi-sys's C logger
//! (`callback_logger_handler`, which formats the variadic message and hands it to the `log`
//! crate; captured here per instance and attached to errors).
//!
//! Errors, never panics: a missing or malformed file, a missing function or variable, a NULL
//! instance, and every fmi2 status other than `fmi2OK` (warnings included) are an
//! [`ImportError`] naming the file or the function and the instance.
//!
//! Release order (Drop): an [`Instance`] borrows its [`Fmu`], so instances go first
//! (`fmi2Terminate` if initialized and not terminated, then `fmi2FreeInstance`); then the FMU
//! unloads its library and removes its temporary directory.
use std::collections::BTreeMap;
use std::ffi::{c_void, CString};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, Once};

use crate::fmi2::sys;

/// FMI 2.0 §2.3 platform folder and shared-library suffix of this build.
pub const PLATFORM: Option<(&str, &str)> = if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    Some(("linux64", "so"))
} else if cfg!(all(target_os = "macos", target_pointer_width = "64")) {
    Some(("darwin64", "dylib"))
} else if cfg!(all(target_os = "windows", target_pointer_width = "64")) {
    Some(("win64", "dll"))
} else {
    None
};

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("{what} {path}: {err}")]
    Io { what: &'static str, path: PathBuf, err: std::io::Error },
    #[error("{path}: cannot unzip: {err}")]
    Zip { path: PathBuf, err: zip::result::ZipError },
    #[error("{path}: modelDescription.xml: {msg}")]
    Description { path: PathBuf, msg: String },
    #[error("no FMI 2.0 platform folder is defined for this build's target")]
    Platform,
    #[error("cannot load {path}: {err}")]
    Load { path: PathBuf, err: libloading::Error },
    #[error("{path}: function {function} is missing: {err}")]
    Symbol { path: PathBuf, function: &'static str, err: libloading::Error },
    #[error("{fmu}: no variable named {name:?} in modelDescription.xml")]
    NoVariable { fmu: String, name: String },
    #[error("{function}: {what}")]
    Argument { function: &'static str, what: String },
    #[error("{function} returned NULL for instance {instance:?} (model {model}){log}")]
    Instantiate { function: &'static str, instance: String, model: String, log: String },
    #[error("{function} returned {status} for instance {instance:?}{log}")]
    Status { function: &'static str, status: &'static str, instance: String, log: String },
}

fn io<'a>(what: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> ImportError + 'a {
    move |err| ImportError::Io { what, path: path.to_path_buf(), err }
}

/// Name of an fmi2Status value.
pub fn status_name(s: sys::fmi2Status) -> &'static str {
    match s {
        sys::fmi2Status_fmi2OK => "fmi2OK",
        sys::fmi2Status_fmi2Warning => "fmi2Warning",
        sys::fmi2Status_fmi2Discard => "fmi2Discard",
        sys::fmi2Status_fmi2Error => "fmi2Error",
        sys::fmi2Status_fmi2Fatal => "fmi2Fatal",
        sys::fmi2Status_fmi2Pending => "fmi2Pending",
        _ => "an unknown fmi2Status",
    }
}

// ----- log capture: fmi-sys's logger.c → callback_log → `log` crate → here -----

/// Messages logged by instances: (instance name, level, message), oldest first, at most
/// [`LOG_CAP`] kept.
static LOG: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());
const LOG_CAP: usize = 1000;

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        // Called from inside the FMU's call into the logger: never panic here.
        if let Ok(mut v) = LOG.lock() {
            if v.len() >= LOG_CAP {
                v.drain(..LOG_CAP / 2);
            }
            v.push((r.target().to_owned(), r.level(), r.args().to_string()));
        }
    }
    fn flush(&self) {}
}

fn init_log() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // If the program installed a logger of its own, messages go there instead.
        if log::set_logger(&Capture).is_ok() {
            log::set_max_level(log::LevelFilter::Trace);
        }
    });
}

/// Takes the messages instance `name` logged so far.
pub fn take_messages(name: &str) -> Vec<(log::Level, String)> {
    let Ok(mut v) = LOG.lock() else { return Vec::new() };
    let mut out = Vec::new();
    v.retain(|(n, l, m)| {
        if n == name {
            out.push((*l, m.clone()));
            false
        } else {
            true
        }
    });
    out
}

fn log_suffix(name: &str) -> String {
    let m = take_messages(name);
    if m.is_empty() {
        String::new()
    } else {
        let lines: Vec<String> = m.iter().map(|(l, s)| format!("  [{l}] {s}")).collect();
        format!("; the FMU logged:\n{}", lines.join("\n"))
    }
}

unsafe extern "C" {
    fn calloc(nobj: usize, size: usize) -> *mut c_void;
    fn free(obj: *mut c_void);
}

// ----- the temporary directory -----

/// A directory removed (with its contents) on drop.
#[derive(Debug)]
struct TempDir(PathBuf);

impl TempDir {
    fn new(stem: &str) -> Result<Self, ImportError> {
        static N: AtomicU64 = AtomicU64::new(0);
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
        let p = std::env::temp_dir().join(format!(
            "contactline-{stem}-{}-{}-{nanos}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&p).map_err(io("creating temporary directory", &p))?;
        Ok(TempDir(p))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `file://` URI of an absolute path (RFC 3986: unreserved characters and `/` kept, the rest
/// percent-encoded byte by byte).
pub fn file_uri(p: &Path) -> String {
    let mut s = String::from("file://");
    for b in p.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

// ----- the FMU -----

/// The fmi2 functions a co-simulation master calls, resolved from the shared library.
#[derive(Clone, Copy)]
struct Api {
    instantiate: sys::fmi2InstantiateTYPE,
    free_instance: sys::fmi2FreeInstanceTYPE,
    setup_experiment: sys::fmi2SetupExperimentTYPE,
    enter_initialization_mode: sys::fmi2EnterInitializationModeTYPE,
    exit_initialization_mode: sys::fmi2ExitInitializationModeTYPE,
    terminate: sys::fmi2TerminateTYPE,
    set_real: sys::fmi2SetRealTYPE,
    get_real: sys::fmi2GetRealTYPE,
    set_string: sys::fmi2SetStringTYPE,
    do_step: sys::fmi2DoStepTYPE,
    get_fmu_state: sys::fmi2GetFMUstateTYPE,
    set_fmu_state: sys::fmi2SetFMUstateTYPE,
    free_fmu_state: sys::fmi2FreeFMUstateTYPE,
}

/// One unzipped FMU with its library loaded. Fields drop in order: the library is unloaded
/// before the temporary directory is removed.
pub struct Fmu {
    api: Api,
    _lib: libloading::Library,
    path: PathBuf,
    pub model_name: String,
    pub model_identifier: String,
    pub guid: String,
    vrs: BTreeMap<String, u32>,
    /// Names of the Real variables with causality input, and of those with causality output.
    real_inputs: Vec<String>,
    real_outputs: Vec<String>,
    resources: PathBuf,
    unzipped: TempDir,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu").field("path", &self.path).field("model_identifier", &self.model_identifier).field("guid", &self.guid).finish()
    }
}

impl Fmu {
    /// Unzips `path`, reads its model description and loads its co-simulation library.
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu, ImportError> {
        let path = path.as_ref().to_path_buf();
        let file = std::fs::File::open(&path).map_err(io("opening FMU", &path))?;
        let mut zip = zip::ZipArchive::new(std::io::BufReader::new(file)).map_err(|err| ImportError::Zip { path: path.clone(), err })?;
        let stem = path.file_stem().map_or("fmu".into(), |s| s.to_string_lossy().into_owned());
        let stem: String = stem.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
        let unzipped = TempDir::new(&stem)?;
        zip.extract(&unzipped.0).map_err(|err| ImportError::Zip { path: path.clone(), err })?;

        let md_path = unzipped.0.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path).map_err(io("reading", &md_path))?;
        let desc = |msg: String| ImportError::Description { path: path.clone(), msg };
        let md: fmi_schema::fmi2::Fmi2ModelDescription = xml.parse().map_err(|e: fmi_schema::Error| desc(e.to_string()))?;
        if !md.fmi_version.starts_with("2.") {
            return Err(desc(format!("fmiVersion {:?}: only FMI 2.0 is supported", md.fmi_version)));
        }
        let cs = md.co_simulation.as_ref().ok_or_else(|| desc("no <CoSimulation> element: not a co-simulation FMU".into()))?;
        let model_identifier = cs.model_identifier.clone();
        let vrs = md.model_variables.variables.iter().map(|v| (v.name.clone(), v.value_reference)).collect();
        let reals = |c: fmi_schema::fmi2::Causality| -> Vec<String> {
            md.model_variables
                .variables
                .iter()
                .filter(|v| v.causality == c && matches!(v.elem, fmi_schema::fmi2::ScalarVariableElement::Real(_)))
                .map(|v| v.name.clone())
                .collect()
        };
        let (real_inputs, real_outputs) = (reals(fmi_schema::fmi2::Causality::Input), reals(fmi_schema::fmi2::Causality::Output));

        let (platform, ext) = PLATFORM.ok_or(ImportError::Platform)?;
        let so = unzipped.0.join("binaries").join(platform).join(format!("{model_identifier}.{ext}"));
        if !so.is_file() {
            return Err(ImportError::Io {
                what: "no co-simulation library for this platform at",
                path: so,
                err: std::io::ErrorKind::NotFound.into(),
            });
        }
        // SAFETY: loading runs the library's initializers; an FMU is trusted code by nature.
        let lib = unsafe { libloading::Library::new(&so) }.map_err(|err| ImportError::Load { path: so.clone(), err })?;
        macro_rules! resolve {
            ($name:literal) => {{
                // SAFETY: the symbol is declared by the FMI 2.0 standard with this signature
                // (fmi2FunctionTypes.h), which fmi-sys's typedef reproduces.
                let f = unsafe { lib.get(concat!($name, "\0").as_bytes()) }
                    .map(|s: libloading::Symbol<'_, _>| *s)
                    .map_err(|err| ImportError::Symbol { path: so.clone(), function: $name, err })?;
                if Option::is_none(&f) {
                    return Err(ImportError::Symbol {
                        path: so.clone(),
                        function: $name,
                        err: libloading::Error::DlSymUnknown,
                    });
                }
                f
            }};
        }
        let api = Api {
            instantiate: resolve!("fmi2Instantiate"),
            free_instance: resolve!("fmi2FreeInstance"),
            setup_experiment: resolve!("fmi2SetupExperiment"),
            enter_initialization_mode: resolve!("fmi2EnterInitializationMode"),
            exit_initialization_mode: resolve!("fmi2ExitInitializationMode"),
            terminate: resolve!("fmi2Terminate"),
            set_real: resolve!("fmi2SetReal"),
            get_real: resolve!("fmi2GetReal"),
            set_string: resolve!("fmi2SetString"),
            do_step: resolve!("fmi2DoStep"),
            get_fmu_state: resolve!("fmi2GetFMUstate"),
            set_fmu_state: resolve!("fmi2SetFMUstate"),
            free_fmu_state: resolve!("fmi2FreeFMUstate"),
        };
        Ok(Fmu {
            api,
            _lib: lib,
            path,
            model_name: md.model_name.clone(),
            model_identifier,
            guid: md.guid.clone(),
            vrs,
            real_inputs,
            real_outputs,
            resources: unzipped.0.join("resources"),
            unzipped,
        })
    }

    /// The .fmu file this was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the archive was unzipped (removed when the FMU is dropped).
    pub fn unzipped_dir(&self) -> &Path {
        &self.unzipped.0
    }

    /// Value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Result<u32, ImportError> {
        self.vrs.get(name).copied().ok_or_else(|| ImportError::NoVariable { fmu: self.path.display().to_string(), name: name.into() })
    }

    /// The connections by equal names from this FMU to `to`: (output value reference here,
    /// input value reference there) for every Real output with a Real input of the same name.
    pub fn links_to(&self, to: &Fmu) -> Vec<(u32, u32)> {
        self.real_outputs.iter().filter(|n| to.real_inputs.contains(n)).map(|n| (self.vrs[n], to.vrs[n])).collect()
    }

    /// Value references of several variables, in order.
    pub fn vrs<const N: usize>(&self, names: [&str; N]) -> Result<[u32; N], ImportError> {
        let mut out = [0; N];
        for (o, n) in out.iter_mut().zip(names) {
            *o = self.vr(n)?;
        }
        Ok(out)
    }

    /// Instantiates a co-simulation slave called `instance_name` (not visible).
    pub fn instantiate(&self, instance_name: &str, logging_on: bool) -> Result<Instance<'_>, ImportError> {
        init_log();
        let arg = |what: &str| ImportError::Argument { function: "fmi2Instantiate", what: what.into() };
        let name = CString::new(instance_name).map_err(|_| arg("instance name contains a NUL byte"))?;
        let guid = CString::new(self.guid.as_str()).map_err(|_| arg("GUID contains a NUL byte"))?;
        let resources = CString::new(file_uri(&self.resources)).map_err(|_| arg("resource path contains a NUL byte"))?;
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(sys::logger::callback_logger_handler),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let _ = take_messages(instance_name); // a fresh log for this instance
        let f = self.api.instantiate.ok_or_else(|| arg("not resolved"))?;
        // SAFETY: all pointers are valid NUL-terminated strings / a live callback struct; the
        // callbacks are kept (boxed, address stable) as long as the instance.
        let c = unsafe {
            f(name.as_ptr(), sys::fmi2Type_fmi2CoSimulation, guid.as_ptr(), resources.as_ptr(), &*callbacks, 0, logging_on as sys::fmi2Boolean)
        };
        if c.is_null() {
            return Err(ImportError::Instantiate {
                function: "fmi2Instantiate",
                instance: instance_name.into(),
                model: self.model_identifier.clone(),
                log: log_suffix(instance_name),
            });
        }
        Ok(Instance { fmu: self, c, name: instance_name.into(), _cname: name, _callbacks: callbacks, initialized: false, terminated: false, state: std::ptr::null_mut() })
    }
}

// ----- one instance -----

/// An instantiated co-simulation slave. Dropping it terminates (if initialized) and frees it.
pub struct Instance<'f> {
    fmu: &'f Fmu,
    c: sys::fmi2Component,
    name: String,
    _cname: CString,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
    initialized: bool,
    terminated: bool,
    /// The one saved FMU state (null until the first `save_state`).
    state: sys::fmi2FMUstate,
}

impl Instance<'_> {
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn fmu(&self) -> &Fmu {
        self.fmu
    }

    fn check(&self, function: &'static str, status: sys::fmi2Status) -> Result<(), ImportError> {
        if status == sys::fmi2Status_fmi2OK {
            return Ok(());
        }
        Err(ImportError::Status { function, status: status_name(status), instance: self.name.clone(), log: log_suffix(&self.name) })
    }

    fn func<F>(&self, f: Option<F>, function: &'static str) -> Result<F, ImportError> {
        f.ok_or(ImportError::Argument { function, what: "not resolved".into() })
    }

    pub fn setup_experiment(&mut self, start_time_s: f64, stop_time_s: Option<f64>) -> Result<(), ImportError> {
        let f = self.func(self.fmu.api.setup_experiment, "fmi2SetupExperiment")?;
        // SAFETY: live component from fmi2Instantiate.
        let s = unsafe { f(self.c, 0, 0.0, start_time_s, stop_time_s.is_some() as sys::fmi2Boolean, stop_time_s.unwrap_or(0.0)) };
        self.check("fmi2SetupExperiment", s)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), ImportError> {
        let f = self.func(self.fmu.api.enter_initialization_mode, "fmi2EnterInitializationMode")?;
        // SAFETY: live component.
        let s = unsafe { f(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), ImportError> {
        let f = self.func(self.fmu.api.exit_initialization_mode, "fmi2ExitInitializationMode")?;
        // SAFETY: live component.
        let s = unsafe { f(self.c) };
        self.check("fmi2ExitInitializationMode", s)?;
        self.initialized = true;
        Ok(())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), ImportError> {
        if vrs.len() != values.len() {
            return Err(ImportError::Argument { function: "fmi2SetReal", what: format!("{} value references but {} values", vrs.len(), values.len()) });
        }
        let f = self.func(self.fmu.api.set_real, "fmi2SetReal")?;
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetReal", s)
    }

    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<(), ImportError> {
        if vrs.len() != values.len() {
            return Err(ImportError::Argument { function: "fmi2GetReal", what: format!("{} value references but room for {} values", vrs.len(), values.len()) });
        }
        let f = self.func(self.fmu.api.get_real, "fmi2GetReal")?;
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }

    /// The values of `vrs`, as an array.
    pub fn get_reals<const N: usize>(&self, vrs: &[u32; N]) -> Result<[f64; N], ImportError> {
        let mut out = [0.0; N];
        self.get_real(vrs, &mut out)?;
        Ok(out)
    }

    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), ImportError> {
        let v = CString::new(value).map_err(|_| ImportError::Argument { function: "fmi2SetString", what: "value contains a NUL byte".into() })?;
        let f = self.func(self.fmu.api.set_string, "fmi2SetString")?;
        let p = v.as_ptr();
        // SAFETY: one value reference, one valid string.
        let s = unsafe { f(self.c, &vr, 1, &p) };
        self.check("fmi2SetString", s)
    }

    pub fn do_step(&mut self, current_communication_point_s: f64, communication_step_size_s: f64) -> Result<(), ImportError> {
        let f = self.func(self.fmu.api.do_step, "fmi2DoStep")?;
        // SAFETY: live component; noSetFMUStatePriorCurrentPoint = false (the master may roll back).
        let s = unsafe { f(self.c, current_communication_point_s, communication_step_size_s, 0) };
        self.check("fmi2DoStep", s)
    }

    /// Save the FMU's state into this instance's one state slot (fmi2GetFMUstate).
    pub fn save_state(&mut self) -> Result<(), ImportError> {
        let f = self.func(self.fmu.api.get_fmu_state, "fmi2GetFMUstate")?;
        // SAFETY: live component; the slot is null or a state this component returned.
        let s = unsafe { f(self.c, &mut self.state) };
        self.check("fmi2GetFMUstate", s)
    }

    /// Roll the FMU back to the state saved last (fmi2SetFMUstate).
    pub fn restore_state(&mut self) -> Result<(), ImportError> {
        if self.state.is_null() {
            return Err(ImportError::Argument { function: "fmi2SetFMUstate", what: "no state saved yet".into() });
        }
        let f = self.func(self.fmu.api.set_fmu_state, "fmi2SetFMUstate")?;
        // SAFETY: live component and a state it returned.
        let s = unsafe { f(self.c, self.state) };
        self.check("fmi2SetFMUstate", s)
    }

    pub fn terminate(&mut self) -> Result<(), ImportError> {
        let f = self.func(self.fmu.api.terminate, "fmi2Terminate")?;
        // SAFETY: live component.
        let s = unsafe { f(self.c) };
        self.terminated = true;
        self.check("fmi2Terminate", s)
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if self.initialized && !self.terminated {
            let _ = self.terminate();
        }
        if let (false, Some(f)) = (self.state.is_null(), self.fmu.api.free_fmu_state) {
            // SAFETY: a state this live component returned, freed once.
            unsafe { f(self.c, &mut self.state) };
        }
        if let Some(f) = self.fmu.api.free_instance {
            // SAFETY: live component, freed exactly once; the callbacks outlive this call.
            unsafe { f(self.c) };
        }
        let _ = take_messages(&self.name);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uri_encodes_what_it_must() {
        assert_eq!(file_uri(Path::new("/tmp/a b/c%d/Ü")), "file:///tmp/a%20b/c%25d/%C3%9C");
        assert_eq!(file_uri(Path::new("/x/y-z_1.2~")), "file:///x/y-z_1.2~");
    }

    #[test]
    fn bad_paths_are_errors_not_crashes() {
        let e = Fmu::open("/nonexistent/None.fmu").unwrap_err();
        assert!(matches!(e, ImportError::Io { .. }) && e.to_string().contains("/nonexistent/None.fmu"), "{e}");
        let d = TempDir::new("test").unwrap();
        let p = d.0.join("junk.fmu");
        std::fs::write(&p, b"not a zip").unwrap();
        let e = Fmu::open(&p).unwrap_err();
        assert!(matches!(e, ImportError::Zip { .. }), "{e}");
    }

    #[test]
    fn temp_dir_is_removed_on_drop() {
        let d = TempDir::new("drop").unwrap();
        let p = d.0.clone();
        std::fs::write(p.join("f"), b"x").unwrap();
        drop(d);
        assert!(!p.exists());
    }
}
