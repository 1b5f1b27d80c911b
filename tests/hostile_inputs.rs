//! Hostile values for every parameter and input of every FMU, hostile strings and files,
//! hostile state blobs, and oversized descriptions through the CLI: each is refused with the
//! variable or field named (or accepted and harmless), and the instance stays usable.
//!
//! The full list of cases with the message each gives is written to
//! `target/hostile-cases.md` (and printed with `--nocapture`); `docs/hostile-cases.md` is a copy.
use contactline::fmi2::state;
use contactline::fmi2::sys::*;
use contactline::fmu::oscillator::Oscillator;
use contactline::fmi2::{abi, Causality, Fmi2Model, Table, Type, Value};
use contactline::fmu::{catenary::Catenary, pantograph::Pantograph, train_body::TrainBody};
use contactline::fuzzing::fmi_calls::{master_callbacks, take_last_error};
use std::ffi::{c_char, CString};
use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERR: fmi2Status = fmi2Status_fmi2Error;

static CASES: Mutex<Vec<(String, String, String)>> = Mutex::new(Vec::new());

fn record(group: &str, case: impl Into<String>, outcome: impl Into<String>) {
    CASES.lock().unwrap().push((group.to_string(), case.into(), outcome.into()));
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}
fn small_catenary() -> String {
    root().join("tests/data/small-catenary.json").display().to_string()
}

struct Fmu<M: Fmi2Model> {
    c: fmi2Component,
    name: String,
    _m: std::marker::PhantomData<M>,
}

impl<M: Fmi2Model> Fmu<M> {
    fn with_resources(res: Option<&str>) -> Self {
        static N: AtomicUsize = AtomicUsize::new(0);
        let name = format!("hostile-{}-{}", M::MODEL_IDENTIFIER, N.fetch_add(1, Ordering::Relaxed));
        let cb = master_callbacks();
        let cn = CString::new(name.clone()).unwrap();
        let g = CString::new(contactline::fmi2::guid::<M>()).unwrap();
        let r = res.map(|r| CString::new(r).unwrap());
        let c = unsafe { abi::instantiate::<M>(cn.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), r.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()), &cb, 0, 0) };
        assert!(!c.is_null());
        let f = Fmu { c, name, _m: std::marker::PhantomData };
        if M::MODEL_IDENTIFIER == "Catenary" {
            // a small catenary keeps each case fast; the built-in one is tested elsewhere
            assert_eq!(f.set_string(0, &small_catenary()).0, OK);
        }
        f
    }
    fn new() -> Self {
        let res = format!("file://{}/fmu-build/resources/{}", env!("CARGO_MANIFEST_DIR"), M::MODEL_IDENTIFIER);
        Self::with_resources(Some(&res))
    }
    fn msg(&self, s: fmi2Status) -> (fmi2Status, String) {
        (s, if s == OK { String::new() } else { take_last_error(&self.name) })
    }
    fn set_real(&self, vr: u32, x: f64) -> (fmi2Status, String) {
        self.msg(unsafe { abi::set_real::<M>(self.c, &vr, 1, &x) })
    }
    fn set_string(&self, vr: u32, s: &str) -> (fmi2Status, String) {
        let cs = CString::new(s).unwrap();
        let p = cs.as_ptr();
        self.msg(unsafe { abi::set_string::<M>(self.c, &vr, 1, &p) })
    }
    fn set_raw_string(&self, vr: u32, bytes: &[u8]) -> (fmi2Status, String) {
        let mut v = bytes.to_vec();
        v.push(0);
        let p = v.as_ptr() as *const c_char;
        self.msg(unsafe { abi::set_string::<M>(self.c, &vr, 1, &p) })
    }
    fn init(&self) -> (fmi2Status, String) {
        unsafe {
            let s = abi::setup_experiment::<M>(self.c, 0, 0.0, 0.0, 0, 0.0);
            if s != OK {
                return self.msg(s);
            }
            let s = abi::enter_initialization_mode::<M>(self.c);
            if s != OK {
                return self.msg(s);
            }
            self.msg(abi::exit_initialization_mode::<M>(self.c))
        }
    }
    fn time(&self) -> f64 {
        let mut t = 0.0;
        unsafe { abi::get_real_status::<M>(self.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
        t
    }
    fn step(&self, h: f64) -> (fmi2Status, String) {
        let t = self.time();
        self.msg(unsafe { abi::do_step::<M>(self.c, t, h, 0) })
    }
    fn steps(&self, n: usize) -> (fmi2Status, String) {
        for _ in 0..n {
            let r = self.step(1e-3);
            if r.0 != OK {
                return r;
            }
        }
        (OK, String::new())
    }
    fn reals_finite(&self) -> bool {
        let t = Table::new(M::variables()).unwrap();
        t.variables.iter().filter(|v| v.ty() == Type::Real).all(|v| {
            let mut x = 0.0;
            let s = unsafe { abi::get_real::<M>(self.c, &v.vr, 1, &mut x) };
            s != OK || x.is_finite()
        })
    }
    fn state_blob(&self) -> Vec<u8> {
        unsafe {
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(abi::get_fmu_state::<M>(self.c, &mut st), OK);
            let mut n = 0;
            assert_eq!(abi::serialized_fmu_state_size::<M>(self.c, st, &mut n), OK);
            let mut b = vec![0u8; n];
            assert_eq!(abi::serialize_fmu_state::<M>(self.c, st, b.as_mut_ptr() as *mut fmi2Byte, n), OK);
            abi::free_fmu_state::<M>(self.c, &mut st);
            b
        }
    }
    /// Deserializes `blob`; on success also sets it. Returns the status of the first failing call.
    fn load_blob(&self, blob: &[u8]) -> (fmi2Status, String) {
        unsafe {
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            let s = abi::de_serialize_fmu_state::<M>(self.c, blob.as_ptr() as *const fmi2Byte, blob.len(), &mut st);
            if s != OK {
                return self.msg(s);
            }
            let s = abi::set_fmu_state::<M>(self.c, st);
            abi::free_fmu_state::<M>(self.c, &mut st);
            self.msg(s)
        }
    }
}

impl<M: Fmi2Model> Drop for Fmu<M> {
    fn drop(&mut self) {
        unsafe { abi::free_instance::<M>(self.c) }
    }
}

fn outcome((s, m): &(fmi2Status, String)) -> String {
    if *s == OK {
        "accepted".into()
    } else {
        format!("refused (status {s}): {m}")
    }
}

const HOSTILE: [(&str, f64); 7] = [("NaN", f64::NAN), ("+inf", f64::INFINITY), ("-inf", f64::NEG_INFINITY), ("1e300", 1e300), ("-1e300", -1e300), ("0", 0.0), ("-1", -1.0)];

/// Every Real parameter and input of `M` with every hostile value.
fn hostile_values<M: Fmi2Model>() {
    let table = Table::new(M::variables()).unwrap();
    let group = format!("{} values", M::MODEL_IDENTIFIER);
    for v in table.variables.iter().filter(|v| v.ty() == Type::Real) {
        let input = v.causality == Causality::Input;
        if !(input || v.causality == Causality::Parameter) {
            continue;
        }
        for (label, x) in HOSTILE {
            let f = Fmu::<M>::new();
            if input {
                // inputs: set while stepping, then step
                assert_eq!(f.init().0, OK, "{}", f.init().1);
            }
            let r = f.set_real(v.vr, x);
            let mut text = outcome(&r);
            if r.0 == OK {
                // accepted: the physics must cope, or refuse at initialization / the step
                let after = if input { f.steps(3) } else { let i = f.init(); if i.0 == OK { f.steps(3) } else { i } };
                text = if after.0 == OK { "accepted; initialization and 3 steps fine".into() } else { format!("accepted; then refused (status {}): {}", after.0, after.1) };
            } else {
                assert_eq!(r.0, ERR);
                assert!(r.1.contains(&v.name), "message must name the variable: {}", r.1);
                // the refused set changed nothing: the instance initializes and steps
                if !input {
                    let i = f.init();
                    assert_eq!(i.0, OK, "{} = {label}: after a refused set the instance must still initialize: {}", v.name, i.1);
                }
                let s = f.steps(2);
                assert_eq!(s.0, OK, "{} = {label}: after a refused set the instance must still step: {}", v.name, s.1);
            }
            assert!(f.reals_finite(), "{} = {label}: a Real read with fmi2OK is not finite", v.name);
            record(&group, format!("`{}` = {label}", v.name), text);
        }
    }
}

#[test]
fn hostile_values_for_every_parameter_and_input() {
    hostile_values::<Oscillator>();
    hostile_values::<Pantograph>();
    hostile_values::<Catenary>();
    hostile_values::<TrainBody>();
    write_cases();
}

#[test]
fn hostile_strings_and_files() {
    let g = "strings and catenary_file";
    // strings for every String parameter
    let f = Fmu::<Pantograph>::new();
    record(g, "Pantograph `preset` = \"nonsense\"", outcome(&f.set_string(0, "nonsense")));
    record(g, "Pantograph `preset` = invalid UTF-8 (ff fe)", outcome(&f.set_raw_string(0, &[0xff, 0xfe])));
    record(g, "Pantograph `preset` = 70 000 bytes", outcome(&f.set_string(0, &"x".repeat(70_000))));
    let f = Fmu::<Oscillator>::new();
    record(g, "Oscillator `label` = invalid UTF-8 (c3 28)", outcome(&f.set_raw_string(5, &[0xc3, 0x28])));
    record(g, "Oscillator `label` = 70 000 bytes", outcome(&f.set_string(5, &"y".repeat(70_000))));
    record(g, "Oscillator `label` = \"%s%n%x\" (printf directives)", outcome(&f.set_string(5, "%s%n%x")));
    assert_eq!(f.init().0, OK);

    let d = std::env::temp_dir().join(format!("contactline-hostile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let fifo = d.join("fifo.json");
    let fifo_ok = Command::new("mkfifo").arg(&fifo).status().map(|s| s.success()).unwrap_or(false);
    std::fs::write(d.join("big.json"), vec![b' '; 17 * 1024 * 1024]).unwrap();
    std::fs::write(d.join("binary.json"), [0xff, 0xfe, 0x00, 0x7b]).unwrap();
    std::fs::write(d.join("not-json.json"), "{ this is not json").unwrap();
    std::fs::write(d.join("deep.json"), "[".repeat(100_000)).unwrap();
    let mut bench: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("data/benchmark-catenary.json")).unwrap()).unwrap();
    bench["discretization"]["sine_terms_per_wire"] = serde_json::json!(100_000_000u64);
    std::fs::write(d.join("terms.json"), bench.to_string()).unwrap();
    bench["discretization"]["sine_terms_per_wire"] = serde_json::json!(2400);
    bench["discretization"]["modal_cutoff_hz"] = serde_json::json!(5000.0);
    bench["discretization"]["fe_modal_cutoff_hz"] = serde_json::json!(5000.0);
    std::fs::write(d.join("cutoff.json"), bench.to_string()).unwrap();
    bench["discretization"]["modal_cutoff_hz"] = serde_json::json!(60.0);
    bench["discretization"]["fe_modal_cutoff_hz"] = serde_json::json!(90.0);
    bench["messenger"]["tension_n"] = serde_json::json!(1e300);
    std::fs::write(d.join("tension.json"), bench.to_string()).unwrap();
    let unreadable = d.join("unreadable.json");
    std::fs::write(&unreadable, "{}").unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&unreadable, std::fs::Permissions::from_mode(0o000)).unwrap();
    }
    let res = d.join("res");
    std::fs::create_dir_all(&res).unwrap();
    std::os::unix::fs::symlink(root().join("tests/data/small-catenary.json"), res.join("link-out.json")).unwrap();
    let res_uri = format!("file://{}", res.display());
    let p = |n: &str| d.join(n).display().to_string();
    let mut files: Vec<(String, String, Option<String>)> = vec![
        ("missing file".into(), p("none.json"), None),
        ("a directory".into(), d.display().to_string(), None),
        ("unreadable (mode 000; root can still read it)".into(), p("unreadable.json"), None),
        ("a 17 MiB file".into(), p("big.json"), None),
        ("not UTF-8".into(), p("binary.json"), None),
        ("not JSON".into(), p("not-json.json"), None),
        ("100 000 nested `[`".into(), p("deep.json"), None),
        ("/dev/zero".into(), "/dev/zero".into(), None),
        ("`sine_terms_per_wire` = 1e8".into(), p("terms.json"), None),
        ("`modal_cutoff_hz` and `fe_modal_cutoff_hz` = 5000".into(), p("cutoff.json"), None),
        ("`messenger.tension_n` = 1e300".into(), p("tension.json"), None),
        ("relative `../../etc/passwd`".into(), "../../etc/passwd".into(), None),
        ("relative symlink leading out of resources".into(), "link-out.json".into(), Some(res_uri.clone())),
        ("relative, no fmuResourceLocation".into(), "benchmark-catenary.json".into(), Some(String::new())),
        ("relative, resources folder missing".into(), "benchmark-catenary.json".into(), Some(format!("file://{}", d.join("no-such-dir").display()))),
        ("4097-byte path".into(), "a".repeat(4097), None),
    ];
    if fifo_ok {
        files.push(("a FIFO (nobody writing: must not block)".into(), fifo.display().to_string(), None));
    }
    for (label, value, resources) in files {
        let f = match &resources {
            Some(r) if r.is_empty() => Fmu::<Catenary>::with_resources(None),
            Some(r) => Fmu::<Catenary>::with_resources(Some(r)),
            None => Fmu::<Catenary>::new(),
        };
        let t0 = std::time::Instant::now();
        let set = f.set_string(0, &value);
        let r = if set.0 == OK { f.init() } else { set };
        let waited = t0.elapsed();
        assert!(waited.as_secs() < 60, "{label}: took {waited:?}");
        assert_eq!(r.0, ERR, "{label}: {} must be refused", value);
        record(g, format!("Catenary `catenary_file`: {label}"), outcome(&r));
        // usable afterwards: a refused initialization leaves the instance in the error state,
        // from which fmi2Reset recovers
        unsafe { assert_eq!(abi::reset::<Catenary>(f.c), OK) };
        assert_eq!(f.set_string(0, &small_catenary()).0, OK);
        assert_eq!(f.init().0, OK, "{label}: after reset");
        assert_eq!(f.steps(2).0, OK);
    }
    // The TrainBody FMU's `irregularity_file` (a track CSV) follows the same file policy.
    std::fs::write(d.join("track-not-csv.csv"), "x_m,z_m\n0,0\n0,1\n").unwrap();
    let tracks: Vec<(String, String, Option<String>)> = vec![
        ("missing file".into(), p("none.csv"), None),
        ("a directory".into(), d.display().to_string(), None),
        ("a 17 MiB file".into(), p("big.json"), None),
        ("not UTF-8".into(), p("binary.json"), None),
        ("positions that do not increase".into(), p("track-not-csv.csv"), None),
        ("/dev/zero".into(), "/dev/zero".into(), None),
        ("relative `../../etc/passwd`".into(), "../../etc/passwd".into(), None),
        ("relative symlink leading out of resources".into(), "link-out.json".into(), Some(res_uri.clone())),
        ("relative, no fmuResourceLocation".into(), "track.csv".into(), Some(String::new())),
        ("4097-byte path".into(), "a".repeat(4097), None),
    ];
    let fifo_case = fifo_ok.then(|| ("a FIFO (nobody writing: must not block)".to_string(), fifo.display().to_string(), None));
    for (label, value, resources) in tracks.into_iter().chain(fifo_case) {
        let f = match &resources {
            Some(r) if r.is_empty() => Fmu::<TrainBody>::with_resources(None),
            Some(r) => Fmu::<TrainBody>::with_resources(Some(r)),
            None => Fmu::<TrainBody>::new(),
        };
        let t0 = std::time::Instant::now();
        let set = f.set_string(contactline::fmu::train_body::vr::IRREGULARITY_FILE, &value);
        let r = if set.0 == OK { f.init() } else { set };
        assert!(t0.elapsed().as_secs() < 60, "{label}: took {:?}", t0.elapsed());
        assert_eq!(r.0, ERR, "{label}: {} must be refused", value);
        assert!(r.1.contains("irregularity_file"), "{label}: the message must name the variable: {}", r.1);
        record(g, format!("TrainBody `irregularity_file`: {label}"), outcome(&r));
        unsafe { assert_eq!(abi::reset::<TrainBody>(f.c), OK) };
        assert_eq!(f.set_string(contactline::fmu::train_body::vr::IRREGULARITY_FILE, "").0, OK);
        assert_eq!(f.init().0, OK, "{label}: after reset");
        assert_eq!(f.steps(2).0, OK);
    }
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&unreadable, std::fs::Permissions::from_mode(0o600));
    }
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

fn refit_checksum(b: &mut [u8]) {
    let end = b.len() - 8;
    let sum = state::fnv1a64(&b[..end]);
    b[end..].copy_from_slice(&sum.to_le_bytes());
}

fn blobs<M: Fmi2Model>(g: &str) {
    let f = Fmu::<M>::new();
    assert_eq!(f.init().0, OK);
    assert_eq!(f.steps(3).0, OK);
    let good = f.state_blob();
    let guid = contactline::fmi2::guid::<M>();
    let table = Table::new(M::variables()).unwrap();
    let saved = state::deserialize(&good, &guid, &table).unwrap();
    let mut cases: Vec<(String, Vec<u8>)> = vec![
        ("empty".into(), vec![]),
        ("truncated to half".into(), good[..good.len() / 2].to_vec()),
        ("one byte short".into(), good[..good.len() - 1].to_vec()),
        ("16 bytes too long".into(), [good.clone(), vec![0; 16]].concat()),
        ("one bit flipped in the payload".into(), { let mut b = good.clone(); b[40] ^= 4; b }),
        ("one bit flipped in the checksum".into(), { let mut b = good.clone(); let n = b.len(); b[n - 1] ^= 1; b }),
        ("wrong magic".into(), { let mut b = good.clone(); b[0] = b'X'; b }),
        ("format version 2 (checksum fixed)".into(), { let mut b = good.clone(); b[8] = 2; refit_checksum(&mut b); b }),
        ("another GUID (checksum fixed)".into(), { let mut b = good.clone(); b[12] ^= 0xff; refit_checksum(&mut b); b }),
        ("payload length too large (checksum fixed)".into(), { let mut b = good.clone(); b[27] = 0x7f; refit_checksum(&mut b); b }),
    ];
    let mut nan = saved.clone();
    if let Some(i) = table.variables.iter().position(|v| v.ty() == Type::Real && v.causality != Causality::Output) {
        nan.values[i] = Value::Real(f64::NAN);
        cases.push((format!("valid checksum, `{}` = NaN", table.variables[i].name), state::serialize(&nan, &guid)));
    }
    let mut neg = saved.clone();
    neg.time = f64::INFINITY;
    cases.push(("valid checksum, time = +inf".into(), state::serialize(&neg, &guid)));
    let mut m = saved.clone();
    m.model = vec![1, 2, 3];
    cases.push(("valid checksum, model state of 3 bytes".into(), state::serialize(&m, &guid)));
    let mut m = saved.clone();
    if m.model.len() > 16 {
        let n = m.model.len();
        m.model[n - 8..].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
        cases.push(("valid checksum, a NaN in the model state".into(), state::serialize(&m, &guid)));
    }
    // a blob of another FMU
    let other = Fmu::<Oscillator>::new();
    assert_eq!(other.init().0, OK);
    if M::MODEL_IDENTIFIER != "Oscillator" {
        cases.push(("a blob of the Oscillator FMU".into(), other.state_blob()));
    }
    for (label, blob) in cases {
        let r = f.load_blob(&blob);
        assert_eq!(r.0, ERR, "{label} must be refused");
        record(g, format!("{} state blob: {label}", M::MODEL_IDENTIFIER), outcome(&r));
        // refused at deserialization: the instance is untouched and steps on
        assert_eq!(f.steps(1).0, OK, "{label}: the instance must step on");
    }
    // and the good blob still loads
    assert_eq!(f.load_blob(&good).0, OK);
}

#[test]
fn hostile_state_blobs() {
    let g = "state blobs";
    blobs::<Oscillator>(g);
    blobs::<Pantograph>(g);
    blobs::<Catenary>(g);
    blobs::<TrainBody>(g);
    write_cases();
}

#[test]
fn hostile_calls() {
    let g = "calls";
    let f = Fmu::<Oscillator>::new();
    assert_eq!(f.init().0, OK);
    for (label, h) in [("NaN", f64::NAN), ("0", 0.0), ("-1e-3", -1e-3), ("+inf", f64::INFINITY), ("1e300", 1e300)] {
        let r = f.step(h);
        record(g, format!("Oscillator fmi2DoStep communicationStepSize = {label}"), outcome(&r));
    }
    let r = f.msg(unsafe { abi::do_step::<Oscillator>(f.c, 5.0, 1e-3, 0) });
    record(g, "Oscillator fmi2DoStep at the wrong currentCommunicationPoint", outcome(&r));
    let f = Fmu::<Oscillator>::new();
    assert_eq!(f.set_real(4, 1e-300).0, OK);
    assert_eq!(f.init().0, OK);
    let r = f.step(1e-3);
    assert_eq!(r.0, ERR);
    record(g, "Oscillator `max_substep_s` = 1e-300, then a 1 ms step (must not hang)", outcome(&r));
    // too many FMU states
    let f = Fmu::<Oscillator>::new();
    let mut last = (OK, String::new());
    let mut states = Vec::new();
    for _ in 0..=abi::MAX_FMU_STATES {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        last = f.msg(unsafe { abi::get_fmu_state::<Oscillator>(f.c, &mut st) });
        if last.0 != OK {
            break;
        }
        states.push(st);
    }
    assert_eq!(last.0, ERR);
    record(g, format!("Oscillator fmi2GetFMUstate × {} without freeing", abi::MAX_FMU_STATES + 1), outcome(&last));
    // wrong GUID
    let cb = master_callbacks();
    let c = unsafe { abi::instantiate::<Oscillator>(c"guid".as_ptr(), fmi2Type_fmi2CoSimulation, c"{not-the-guid}".as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert!(c.is_null());
    record(g, "fmi2Instantiate with another GUID", format!("NULL: {}", take_last_error("guid")));
    write_cases();
}

fn cli(args: &[&str], env: &[(&str, &str)]) -> (i32, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_contactline"));
    c.current_dir(root()).args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).lines().next().unwrap_or("").to_string())
}

#[test]
fn oversized_and_hostile_cli_inputs() {
    let g = "command line";
    let d = std::env::temp_dir().join(format!("contactline-hostile-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let bench: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("data/benchmark-catenary.json")).unwrap()).unwrap();
    let with = |name: &str, path: &[&str], v: serde_json::Value| -> String {
        let mut x = bench.clone();
        let mut node = &mut x;
        for k in &path[..path.len() - 1] {
            node = &mut node[*k];
        }
        node[path[path.len() - 1]] = v;
        let p = d.join(name);
        std::fs::write(&p, x.to_string()).unwrap();
        p.display().to_string()
    };
    let cases: Vec<(String, Vec<String>, Vec<(&str, &str)>)> = vec![
        ("`sine_terms_per_wire` = 1e8".into(), vec!["run".into(), "--catenary".into(), with("t.json", &["discretization", "sine_terms_per_wire"], serde_json::json!(100_000_000u64))], vec![]),
        ("`sine_terms_per_wire` = 2e6 (memory budget)".into(), vec!["static".into(), "--catenary".into(), with("t2.json", &["discretization", "sine_terms_per_wire"], serde_json::json!(2_000_000u64))], vec![]),
        ("`sine_terms_per_wire` = 20000 with a 100 MiB budget".into(), vec!["static".into(), "--catenary".into(), with("t3.json", &["discretization", "sine_terms_per_wire"], serde_json::json!(20_000u64))], vec![("CONTACTLINE_MEMORY_BUDGET_MIB", "100")]),
        ("`fe_modal_cutoff_hz` = 5000".into(), vec!["run".into(), "--catenary".into(), with("c.json", &["discretization", "fe_modal_cutoff_hz"], serde_json::json!(5000.0))], vec![]),
        ("`modal_cutoff_hz` = 5000, the sine series".into(), vec!["run".into(), "--catenary-model".into(), "modal".into(), "--catenary".into(), with("c2.json", &["discretization", "modal_cutoff_hz"], serde_json::json!(5000.0))], vec![]),
        ("`spans.count` = 1e6".into(), vec!["static".into(), "--catenary".into(), with("s.json", &["spans", "count"], serde_json::json!(1_000_000u64))], vec![]),
        ("`spans.count` = 0".into(), vec!["static".into(), "--catenary".into(), with("s0.json", &["spans", "count"], serde_json::json!(0))], vec![]),
        ("`spans.length_m` = 1e300".into(), vec!["static".into(), "--catenary".into(), with("l.json", &["spans", "length_m"], serde_json::json!(1e300))], vec![]),
        ("`contact_wire.tension_n` = -1".into(), vec!["static".into(), "--catenary".into(), with("n.json", &["contact_wire", "tension_n"], serde_json::json!(-1.0))], vec![]),
        ("`contact_wire.mass_per_length_kg_per_m` = 1e-300".into(), vec!["static".into(), "--catenary".into(), with("m.json", &["contact_wire", "mass_per_length_kg_per_m"], serde_json::json!(1e-300))], vec![]),
        ("`damping.rayleigh_beta_s` = 1e300".into(), vec!["static".into(), "--catenary".into(), with("b.json", &["damping", "rayleigh_beta_s"], serde_json::json!(1e300))], vec![]),
        ("--dt-s 1e-300".into(), vec!["run".into(), "--scenario".into(), "tests/data/small-scenario.json".into(), "--dt-s".into(), "1e-300".into()], vec![]),
        ("--speed-kmh 1e-300".into(), vec!["run".into(), "--scenario".into(), "tests/data/small-scenario.json".into(), "--speed-kmh".into(), "1e-300".into()], vec![]),
        ("--speed-kmh NaN".into(), vec!["run".into(), "--scenario".into(), "tests/data/small-scenario.json".into(), "--speed-kmh".into(), "NaN".into()], vec![]),
        ("--uplift-n inf".into(), vec!["run".into(), "--scenario".into(), "tests/data/small-scenario.json".into(), "--uplift-n".into(), "inf".into()], vec![]),
        ("--scenario a directory".into(), vec!["run".into(), "--scenario".into(), d.display().to_string()], vec![]),
        ("--scenario /dev/zero".into(), vec!["run".into(), "--scenario".into(), "/dev/zero".into()], vec![]),
        ("--pantograph a directory".into(), vec!["run".into(), "--pantograph".into(), d.display().to_string()], vec![]),
    ];
    for (label, args, env) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, msg) = cli(&a, &env);
        assert_eq!(code, 2, "{label}: {msg}");
        assert!(!msg.contains("panicked") && !msg.contains("memory allocation"), "{label}: {msg}");
        record(g, format!("`contactline {}` {label}", a[0]), format!("exit {code}: {msg}"));
    }
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// Writes every case recorded so far (by all tests of this file) to target/hostile-cases.md.
fn write_cases() {
    let cases = CASES.lock().unwrap();
    let mut groups: Vec<&str> = cases.iter().map(|c| c.0.as_str()).collect();
    groups.dedup();
    let mut text = String::from("# Hostile inputs and what they give\n\nGenerated by `cargo test --release --test hostile_inputs` (target/hostile-cases.md; the temporary directories shown with PID for the process id, the FMU's GUID as {…}).\n");
    let mut seen = std::collections::BTreeSet::new();
    for g in groups {
        if !seen.insert(g) {
            continue;
        }
        text.push_str(&format!("\n## {g}\n\n| case | outcome |\n| --- | --- |\n"));
        for c in cases.iter().filter(|c| c.0 == g) {
            text.push_str(&format!("| {} | {} |\n", c.1.replace('|', "\\|"), c.2.replace('|', "\\|").replace('\n', " ")));
        }
    }
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("target"));
    let _ = std::fs::write(target.join("hostile-cases.md"), for_docs(&text));
}

/// The cases as docs/hostile-cases.md shows them: temporary directories without the process id,
/// a GUID as `{…}`, and the exponent of a long number with a capital E (`1.0000000000000001E304`),
/// so that no word looks like a commit hash (the docs are checked for those).
fn for_docs(text: &str) -> String {
    let text = text.replace(&format!("-{}/", std::process::id()), "-PID/");
    let hex = |c: char| c.is_ascii_hexdigit() && !c.is_ascii_uppercase();
    let is_guid = |g: &str| g.len() == 36 && g.char_indices().all(|(i, c)| if [8, 13, 18, 23].contains(&i) { c == '-' } else { hex(c) });
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_str();
    while let Some(i) = rest.find('{') {
        out.push_str(&rest[..i]);
        let tail = &rest[i..];
        if tail.len() >= 38 && tail.is_char_boundary(37) && is_guid(&tail[1..37]) && tail[37..].starts_with('}') {
            out.push_str("{…}");
            rest = &tail[38..];
        } else {
            out.push('{');
            rest = &tail[1..];
        }
    }
    out.push_str(rest);
    // words of digits with one `e` inside (a number's exponent), 7 characters or more
    let mut done = String::with_capacity(out.len());
    let mut word = String::new();
    let flush = |word: &mut String, done: &mut String| {
        let e = word.find('e');
        let digits = word.chars().filter(|c| c.is_ascii_digit()).count();
        if word.len() >= 7 && digits + 1 == word.len() && e.is_some_and(|i| i > 0 && i + 1 < word.len()) {
            *word = word.replacen('e', "E", 1);
        }
        done.push_str(word);
        word.clear();
    };
    for c in out.chars() {
        if c.is_alphanumeric() || c == '_' {
            word.push(c);
        } else {
            flush(&mut word, &mut done);
            done.push(c);
        }
    }
    flush(&mut word, &mut done);
    done
}

/// Runs the CLI; returns (exit code, stdout, stderr).
fn cli_out(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_contactline")).current_dir(root()).args(args).output().unwrap();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// A temporary directory for one test, removed first if it exists.
fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("contactline-hostile-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The small catenary with `path` set to `v`, written to `dir/name`.
fn small_catenary_with(dir: &std::path::Path, name: &str, path: &[&str], v: serde_json::Value) -> String {
    let mut x: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(small_catenary()).unwrap()).unwrap();
    let mut node = &mut x;
    for k in &path[..path.len() - 1] {
        node = &mut node[*k];
    }
    node[path[path.len() - 1]] = v;
    let p = dir.join(name);
    std::fs::write(&p, x.to_string()).unwrap();
    p.display().to_string()
}

/// A support stiffness of −0 N/m is refused naming the field (it panicked: "spring network is
/// positive definite", since its compliance 1/k was −∞); 0 is no spring.
#[test]
fn negative_zero_support_stiffness_is_refused() {
    let d = tmp_dir("negzero");
    for field in ["messenger_stiffness_n_per_m", "steady_arm_stiffness_n_per_m"] {
        let zero = small_catenary_with(&d, "zero.json", &["supports", field], serde_json::json!(0.0));
        let (c0, out0, e0) = cli_out(&["static", "--json", "--catenary", &zero]);
        assert_eq!(c0, 0, "{field} = 0: {e0}");
        let neg = small_catenary_with(&d, "neg.json", &["supports", field], serde_json::json!(-0.0));
        assert!(std::fs::read_to_string(&neg).unwrap().contains("-0.0"), "the file must hold −0");
        let (c, out, e) = cli_out(&["static", "--json", "--catenary", &neg]);
        assert_eq!(c, 2, "{field} = -0.0: {e}");
        assert!(out.is_empty() && e.contains(field) && e.contains("negative zero") && !e.contains("panicked"), "{field}: {e}");
        assert!(!out0.is_empty());
        record("command line", format!("`contactline static` `supports.{field}` = -0.0"), &e);
    }
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// JSON is strict: a valid description followed by anything but whitespace is refused (it was
/// accepted by the CLI and the FMU), with the problem named.
#[test]
fn text_after_the_json_document_is_refused() {
    let d = tmp_dir("trailing");
    let cat = d.join("cat.json");
    std::fs::write(&cat, std::fs::read_to_string(small_catenary()).unwrap() + " garbage").unwrap();
    let scen = d.join("scen.json");
    std::fs::write(&scen, std::fs::read_to_string(root().join("tests/data/small-scenario.json")).unwrap() + " garbage").unwrap();
    let ws = d.join("ws.json");
    std::fs::write(&ws, std::fs::read_to_string(small_catenary()).unwrap() + " \n\t \n").unwrap();
    let (c, _, e) = cli_out(&["static", "--catenary", ws.to_str().unwrap()]);
    assert_eq!(c, 0, "trailing whitespace is fine: {e}");
    for (label, args) in [("catenary", vec!["static", "--catenary", cat.to_str().unwrap()]), ("scenario", vec!["run", "--scenario", scen.to_str().unwrap()])] {
        let (c, _, e) = cli_out(&args);
        assert_eq!(c, 2, "{label} + garbage: {e}");
        assert!(e.contains("text after the JSON document") && !e.contains("panicked"), "{label}: {e}");
        record("command line", format!("`contactline {}` {label} file followed by ` garbage`", args[0]), format!("exit {c}: {}", e.lines().next().unwrap_or("")));
    }
    let f = Fmu::<Catenary>::new();
    assert_eq!(f.set_string(0, cat.to_str().unwrap()).0, OK);
    let r = f.init();
    assert_eq!(r.0, ERR, "the FMU must refuse a catenary file followed by garbage");
    assert!(r.1.contains("text after the JSON document"), "{}", r.1);
    record("Catenary strings", "`catenary_file` followed by ` garbage`", outcome(&r));
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// `contactline run --json | head -1` ended with a panic, "failed printing to stdout: Broken
/// pipe": SIGPIPE now has its default action, so the process ends quietly when the reader goes.
#[cfg(unix)]
#[test]
fn broken_pipe_is_quiet() {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let mut c = Command::new(env!("CARGO_BIN_EXE_contactline"))
        .current_dir(root())
        .args(["run", "--json", "--scenario", "tests/data/small-scenario.json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(c.stdout.take()); // the reader goes away at once
    let mut err = String::new();
    c.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    let st = c.wait().unwrap();
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
    assert!(st.success() || st.signal() == Some(13), "{st:?}: {err}");
    record("command line", "`contactline run --json` into a closed pipe", format!("{st:?}, nothing on stderr"));
    write_cases();
}

/// `--out` creates at most its last directory level (`--out /nonexistent/deep/dir` exited 0 and
/// created the whole path), and an unusable `--out` says its cause once.
#[test]
fn out_creates_only_the_last_level() {
    let d = tmp_dir("out");
    let deep = d.join("no/such/dir");
    let (c, _, e) = cli_out(&["static", "--out", deep.to_str().unwrap()]);
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("does not exist") && e.contains("--out"), "{e}");
    assert!(!d.join("no").exists(), "nothing may be created");
    record("command line", "`contactline static --out` a path two levels below an existing one", format!("exit {c}: {}", e.lines().next().unwrap_or("")));
    let one = d.join("one");
    let (c, _, e) = cli_out(&["static", "--catenary", &small_catenary(), "--out", one.to_str().unwrap()]);
    assert_eq!(c, 0, "the last level is created: {e}");
    assert!(one.join("elasticity.csv").is_file());
    let file = d.join("afile");
    std::fs::write(&file, "x").unwrap();
    for p in [file.to_str().unwrap(), "/proc"] {
        let (c, _, e) = cli_out(&["static", "--catenary", &small_catenary(), "--out", p]);
        assert_eq!(c, 2, "{p}: {e}");
        let first = e.lines().next().unwrap_or("").to_string();
        let cause = first.rsplit(": ").next().unwrap().to_string();
        assert_eq!(first.matches(&cause).count(), 1, "the cause once: {first}");
        record("command line", format!("`contactline static --out {}`", if p == "/proc" { "/proc" } else { "a file" }), format!("exit {c}: {first}"));
    }
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// `--deviation-rms-mm 1e9` and `--irregularity-mm 1e9` panicked ("multibody pantograph state
/// has a non-finite value"): refused before the run, with the flag and the value named.
#[test]
fn huge_deviation_and_irregularity_are_refused() {
    for flag in ["--deviation-rms-mm", "--irregularity-mm"] {
        for v in ["1e9", "-1", "NaN", "100.5"] {
            let arg = format!("{flag}={v}");
            let (c, _, e) = cli_out(&["run", "--json", "--scenario", "tests/data/small-scenario.json", &arg]);
            assert_eq!(c, 2, "{flag} {v}: {e}");
            assert!(e.contains(flag) && !e.contains("panicked"), "{flag} {v}: {e}");
            record("command line", format!("`contactline run` {flag} {v}"), format!("exit {c}: {}", e.lines().next().unwrap_or("")));
        }
    }
    write_cases();
}

/// Numbers in messages are short: `spans.length_m` = 1e-300 printed a 300-digit decimal.
#[test]
fn numbers_in_messages_are_short() {
    let d = tmp_dir("short");
    for (name, v) in [("tiny.json", 1e-300), ("huge.json", 1e300)] {
        let p = small_catenary_with(&d, name, &["spans", "length_m"], serde_json::json!(v));
        let (c, _, e) = cli_out(&["static", "--catenary", &p]);
        let first = e.lines().next().unwrap_or("").to_string();
        assert_eq!(c, 2, "{first}");
        assert!(!first.contains("000000000000000000000"), "a number in full decimal: {first}");
        assert!(first.len() < 400, "{first}");
        record("command line", format!("`contactline static` small catenary with `spans.length_m` = {v:e}"), format!("exit {c}: {first}"));
    }
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// The benchmark catenary with each (path, value) set, written to `dir/name`.
fn benchmark_with(dir: &std::path::Path, name: &str, sets: &[(&[&str], serde_json::Value)]) -> String {
    let mut x: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join("data/benchmark-catenary.json")).unwrap()).unwrap();
    for (path, v) in sets {
        let mut node = &mut x;
        for k in &path[..path.len() - 1] {
            node = &mut node[*k];
        }
        node[path[path.len() - 1]] = v.clone();
    }
    let p = dir.join(name);
    std::fs::write(&p, x.to_string()).unwrap();
    p.display().to_string()
}

/// A catenary whose static state does not hang: a 10.5 kg/m messenger (`run` panicked after
/// 6 s and 790 MB, "active set did not settle"; `static` printed dropper lengths of −1.4 m) and
/// 2 spans of 1000 m (`static` printed a −185 m dropper, `run` exited 0 with 100 % loss, the
/// Catenary FMU's first step failed on NaN). Both are refused before any model is built, by
/// `static`, `run` and the Catenary FMU, naming the field and the reason.
#[test]
fn unphysical_static_states_are_refused() {
    let d = tmp_dir("statics");
    let heavy = benchmark_with(&d, "heavy.json", &[(&["messenger", "mass_per_length_kg_per_m"], serde_json::json!(10.5))]);
    let long = benchmark_with(
        &d,
        "long.json",
        &[(&["spans", "length_m"], serde_json::json!(1000.0)), (&["spans", "count"], serde_json::json!(2)), (&["discretization", "modal_cutoff_hz"], serde_json::json!(30.0))],
    );
    for (label, path, field) in [("messenger 10.5 kg/m", &heavy, "messenger.mass_per_length_kg_per_m"), ("2 spans × 1000 m", &long, "spans.length_m")] {
        for cmd in [vec!["static", "--catenary", path.as_str()], vec!["run", "--no-cache", "--json", "--catenary", path.as_str()]] {
            let (c, out, e) = cli_out(&cmd);
            let first = e.lines().next().unwrap_or("").to_string();
            assert_eq!(c, 2, "{label} {}: {first}", cmd[0]);
            assert!(out.is_empty(), "{label} {}: nothing on stdout: {out}", cmd[0]);
            assert!(first.contains(&format!("`{field}`")) && first.contains("dropper lengths must be positive") && first.contains("encumbrance_m"), "{label}: {first}");
            assert!(!e.contains("panicked"), "{e}");
            record("command line", format!("`contactline {}` benchmark catenary, {label}", cmd[0]), format!("exit {c}: {first}"));
        }
        let f = Fmu::<Catenary>::new();
        assert_eq!(f.set_string(0, path).0, OK);
        let r = f.init();
        assert_eq!(r.0, ERR, "{label}: the Catenary FMU must refuse it at initialization");
        assert!(r.1.contains(field) && r.1.contains("dropper lengths must be positive"), "{label}: {}", r.1);
        record("Catenary strings", format!("`catenary_file` benchmark catenary, {label}"), outcome(&r));
    }
    // a pre-sag of 1.052 m beside neighbours of 0.041 m (found by the catenary_json fuzzer): the
    // design asks dropper 6 to push with about 8 kN, six times its span's weight
    let mut presag = vec![0.0, 0.024, 0.041, 0.052, 0.055, 1.052, 0.041, 0.024, 0.0];
    let kink = benchmark_with(&d, "kink.json", &[(&["droppers", "presag_m"], serde_json::json!(presag))]);
    let (c, _, e) = cli_out(&["static", "--catenary", kink.as_str()]);
    let first = e.lines().next().unwrap_or("").to_string();
    assert_eq!(c, 2, "{first}");
    assert!(first.contains("`droppers.presag_m[5]`") && first.contains("would have to push") && first.contains("weigh over its span"), "{first}");
    record("command line", "`contactline static` benchmark catenary, pre-sag 1.052 m at dropper 6", format!("exit {c}: {first}"));
    // a small kink the tension-only network still carries is accepted
    presag[5] = 0.1;
    let mild = benchmark_with(&d, "mild.json", &[(&["droppers", "presag_m"], serde_json::json!(presag))]);
    let (c, _, e) = cli_out(&["static", "--catenary", mild.as_str()]);
    assert_eq!(c, 0, "{e}");
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// A coupled step whose pantograph state is no longer finite ended in a panic inside
/// `Coupled::step` (`expect("a state the pantograph itself returned")`: `--deviation-rms-mm
/// 1e9`, or a scenario's `rms_m` of 1e6 m): it is an error naming the pantograph, the state and
/// the position, and `run` ends with it (exit 2) naming the time.
#[test]
fn a_coupled_step_that_is_no_longer_finite_is_an_error() {
    use contactline::catenary::{CatenaryModel, CatenarySpec, ModalModel};
    use contactline::pantograph::{PantographSpec, RoofMotion};
    use contactline::sim::run::Coupled;
    use std::sync::Arc;
    let spec = CatenarySpec::from_json_str(&std::fs::read_to_string(small_catenary()).unwrap()).unwrap();
    let m: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&spec).unwrap());
    for (preset, roof) in [("multibody", 1e300), ("multibody", f64::NAN), ("benchmark-3mass", f64::NAN)] {
        let panto = PantographSpec::from_arg(preset).unwrap().build(157.3).unwrap();
        let x0 = m.layout().spec.extra_length_m + 5.0;
        let mut c = Coupled::new(m.clone(), panto, 157.3, x0, 300.0 / 3.6, 50_000.0);
        c.settle().unwrap();
        let wild = [RoofMotion { displacement_m: roof, velocity_m_s: roof }];
        let mut err = None;
        for _ in 0..5 {
            if let Err(e) = c.step_on_roofs(1e-3, &wild) {
                err = Some(e);
                break;
            }
        }
        let e = err.unwrap_or_else(|| panic!("{preset}: a roof at {roof} m must end the coupling with an error"));
        assert!(e.contains("non-finite") || e.contains("no longer finite"), "{preset}: {e}");
        assert!(e.contains("x = "), "{preset}: the position: {e}");
        record("calls", format!("`Coupled::step_on_roofs` {preset}, roof at {roof} m"), format!("error: {e}"));
    }
    // through `run`: a scenario file with a huge deviation is refused or ends with an error, never a panic
    let d = tmp_dir("diverge");
    let scen = d.join("s.json");
    let text = format!(
        r#"{{"catenary": "{}", "stats_spans": [2, 3], "start_m": 5.0, "train_body": {{"irregularity_std_m": 1e6}}}}"#,
        small_catenary()
    );
    std::fs::write(&scen, text).unwrap();
    let (c, _, e) = cli_out(&["run", "--json", "--scenario", scen.to_str().unwrap()]);
    assert_eq!(c, 2, "{e}");
    assert!(!e.contains("panicked"), "{e}");
    record("command line", "`contactline run` scenario with `train_body.irregularity_std_m` = 1e6", format!("exit {c}: {}", e.lines().next().unwrap_or("")));
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// The random deviation's band, exponent and RMS within what the run represents:
/// `--deviation-wavelengths-m 1e-9,1e9` aborted allocating 4.4 TB, `1e-6,10` took 11.5 GiB,
/// `1e-3,1e3` and `0.01,1e4` ran for minutes; `--deviation-exponent 1e300` exited 0 with no
/// deviation and 100 % loss. Each is refused at once naming the flag, or the scenario key when
/// the deviation comes from a scenario file; a band the run's steps cannot sample and a line
/// too long to draw the band on are refused too.
#[test]
fn deviation_band_exponent_and_rms_are_bounded() {
    let g = "command line";
    let scen = "tests/data/small-scenario.json";
    let flags: &[(&str, &[&str])] = &[
        ("--deviation-wavelengths-m", &["--deviation-wavelengths-m", "1e-9,1e9"]),
        ("--deviation-wavelengths-m", &["--deviation-wavelengths-m", "1e-6,10"]),
        ("--deviation-wavelengths-m", &["--deviation-wavelengths-m", "1e-3,1e3"]),
        ("--deviation-wavelengths-m", &["--deviation-wavelengths-m", "0.01,1e4"]),
        ("--deviation-wavelengths-m", &["--deviation-wavelengths-m", "60,2"]),
        ("--deviation-exponent", &["--deviation-exponent", "1e300"]),
        ("--deviation-exponent", &["--deviation-exponent=-1"]),
        ("--deviation-exponent", &["--deviation-exponent", "NaN"]),
        // 400 km/h at dt 5 ms: steps of 0.56 m sample a 2 m wave less than 4 times
        ("--deviation-wavelengths-m", &["--dt-s", "0.005", "--speed-kmh", "400"]),
    ];
    for (flag, extra) in flags {
        let mut args = vec!["run", "--json", "--scenario", scen, "--deviation-rms-mm", "5"];
        args.extend_from_slice(extra);
        let (c, out, e) = cli_out(&args);
        let first = e.lines().next().unwrap_or("").to_string();
        assert_eq!(c, 2, "{extra:?}: {first}");
        assert!(out.is_empty() && first.contains(flag) && !e.contains("panicked") && !e.contains("memory allocation"), "{extra:?}: {first}");
        record(g, format!("`contactline run --deviation-rms-mm 5 {}`", extra.join(" ")), format!("exit {c}: {first}"));
    }
    // the same bounds from a scenario file, naming its keys
    let d = tmp_dir("deviation");
    let psd = |rms: f64, lo: f64, hi: f64, n: f64| format!(r#"{{"kind": "psd", "seed": 1, "psd": {{"form": "power-law", "rms_m": {rms:e}, "wavelength_min_m": {lo:e}, "wavelength_max_m": {hi:e}, "exponent": {n:e}}}}}"#);
    let cases = [
        ("psd.wavelength_min_m", psd(0.005, 1e-9, 1e9, 3.0)),
        ("psd.wavelength_min_m", psd(0.005, 1e-3, 1e3, 3.0)),
        ("psd.wavelength_max_m", psd(0.005, 2.0, 1e4, 3.0)),
        ("psd.exponent", psd(0.005, 2.0, 60.0, 1e300)),
        ("psd.rms_m", psd(5.0, 2.0, 60.0, 3.0)),
        ("deviation point 1", r#"{"kind": "measured", "points": [[0, 0], [50, 1e6], [100, 0]]}"#.to_string()),
    ];
    for (key, dev) in cases {
        let p = d.join("s.json");
        std::fs::write(&p, format!(r#"{{"catenary": "{}", "stats_spans": [2, 3], "contact_wire_deviation": {dev}}}"#, small_catenary())).unwrap();
        let (c, out, e) = cli_out(&["run", "--json", "--scenario", p.to_str().unwrap()]);
        let first = e.lines().next().unwrap_or("").to_string();
        assert_eq!(c, 2, "{key}: {first}");
        assert!(out.is_empty() && first.contains("contact_wire_deviation") && first.contains(key) && !e.contains("panicked"), "{key}: {first}");
        record(g, format!("`contactline run` scenario `contact_wire_deviation` {dev}"), format!("exit {c}: {first}"));
    }
    // the RMS against the encumbrance: 3σ within half of a 0.45 m system height (a messenger
    // at 40 kN, so that the line itself hangs)
    let mut cat: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(small_catenary()).unwrap()).unwrap();
    cat["encumbrance_m"] = serde_json::json!(0.45);
    cat["messenger"]["tension_n"] = serde_json::json!(40_000.0);
    let low = d.join("low.json").display().to_string();
    std::fs::write(&low, cat.to_string()).unwrap();
    let p = d.join("low-scen.json");
    std::fs::write(&p, format!(r#"{{"catenary": "{low}", "stats_spans": [2, 3], "contact_wire_deviation": {}}}"#, psd(0.08, 2.0, 60.0, 3.0))).unwrap();
    let (c, _, e) = cli_out(&["run", "--json", "--scenario", p.to_str().unwrap()]);
    let first = e.lines().next().unwrap_or("").to_string();
    assert_eq!(c, 2, "{first}");
    assert!(first.contains("psd.rms_m") && first.contains("encumbrance_m"), "{first}");
    record(g, "`contactline run` `rms_m` 0.08 m on a catenary of 0.45 m encumbrance", format!("exit {c}: {first}"));
    // a band too rich for the line: refused before the synthesis allocates or runs
    use contactline::sim::deviation::{DeviationProfile, Psd};
    let wide = Psd::PowerLaw { rms_m: 0.005, wavelength_min_m: 1.0, wavelength_max_m: 1000.0, exponent: 3.0 };
    let e = DeviationProfile::random(&wide, 1, 0, 1.0e5).unwrap_err();
    assert!(e.contains("psd.wavelength_min_m") && e.contains("operations"), "{e}");
    record(g, "a 1-1000 m band on a 100 km line (DeviationProfile::random)", format!("refused: {e}"));
    assert!(DeviationProfile::random(&wide, 1, 0, 550.0).is_ok());
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// Every input and parameter of every pantograph is checked as pantograph 1's: Catenary.fmu
/// with `pantograph_count` 2 accepted `pantograph2_strip1_height_m` = 1e300 (contact force
/// 3.97e304 N, fmi2OK) while `strip1_height_m` = 1e300 was refused. Loops over every
/// `pantographN_*` variable of Catenary.fmu and every `roofN_*` input of ContactLine.fmu, each
/// with every hostile value, against pantograph 1's counterpart; 1e300 is refused for all.
#[test]
fn every_pantographs_inputs_are_checked_as_the_first_ones() {
    use contactline::fmu::contact_line::ContactLine;
    fn per_pantograph<M: Fmi2Model>(count_vr: u32, counterpart: impl Fn(&str) -> Option<String>) -> usize {
        let table = Table::new(M::variables()).unwrap();
        let by_name = |n: &str| table.variables.iter().find(|v| v.name == n);
        let set = |vr: u32, x: f64| {
            let f = Fmu::<M>::new();
            let n: fmi2Integer = 4;
            assert_eq!(unsafe { abi::set_integer::<M>(f.c, &count_vr, 1, &n) }, OK, "pantograph_count = 4");
            f.set_real(vr, x)
        };
        let mut checked = 0;
        for v in table.variables.iter().filter(|v| v.ty() == Type::Real && matches!(v.causality, Causality::Input | Causality::Parameter)) {
            let Some(first) = counterpart(&v.name) else { continue };
            let first = if first.is_empty() { None } else { Some(by_name(&first).unwrap_or_else(|| panic!("{}: no counterpart {first}", v.name))) };
            for (label, x) in HOSTILE.iter().copied().chain([("1e4", 1e4), ("-1e4", -1e4)]) {
                let r = set(v.vr, x);
                if r.0 != OK {
                    assert!(r.1.contains(&v.name), "the message must name the variable: {}", r.1);
                }
                if let Some(p1) = first {
                    let r1 = set(p1.vr, x);
                    assert_eq!(r.0, r1.0, "{} = {label}: {} (pantograph 1's {}: {})", v.name, outcome(&r), p1.name, outcome(&r1));
                }
                if label == "1e300" || label == "NaN" {
                    assert_eq!(r.0, ERR, "{} = {label} must be refused", v.name);
                }
                if label == "1e300" {
                    record(&format!("{} values", M::MODEL_IDENTIFIER), format!("`{}` = {label} (pantograph_count 4)", v.name), outcome(&r));
                }
            }
            checked += 1;
        }
        checked
    }
    // Catenary: `pantographK_x` ↔ pantograph 1's `x`; the offsets have no counterpart ("")
    let n = per_pantograph::<Catenary>(contactline::fmu::catenary::vr::PANTOGRAPH_COUNT, |name| {
        let rest = name.strip_prefix("pantograph")?;
        let (k, x) = rest.split_once('_')?;
        k.parse::<u32>().ok()?;
        Some(if x == "offset_m" { String::new() } else { x.to_string() })
    });
    assert_eq!(n, 3 * 9, "Catenary: 3 pantographs × (2 heights, 2 velocities, 4 start stiffnesses, offset)");
    // and pantograph 1's own per-pantograph inputs are each refused at 1e300
    let table = Table::new(Catenary::variables()).unwrap();
    for v in table.variables.iter().filter(|v| v.causality == Causality::Input && (v.name.starts_with("strip1_") || v.name.starts_with("strip2_") || v.name.starts_with("start_stiffness"))) {
        let f = Fmu::<Catenary>::new();
        let r = f.set_real(v.vr, 1e300);
        assert_eq!(r.0, ERR, "{} = 1e300 must be refused", v.name);
        assert!(r.1.contains(&v.name), "{}", r.1);
    }
    // ContactLine: `roofK_x` ↔ `roof1_x`
    let n = per_pantograph::<ContactLine>(contactline::fmu::contact_line::vr::PANTOGRAPH_COUNT, |name| {
        let rest = name.strip_prefix("roof")?;
        let (k, x) = rest.split_once('_')?;
        (k.parse::<u32>().ok()? >= 2).then(|| format!("roof1_{x}"))
    });
    assert_eq!(n, 3 * 2, "ContactLine: 3 pantographs × (roof displacement, roof velocity)");
    write_cases();
}

/// Messages say their cause once and stay short: `--pantograph /dev/zero` said "is a device"
/// twice; `--out FILE` said "File exists" for a file that is not a directory; a deeply nested
/// JSON named a field path of 480 characters; `--speed-kmh -1` was refused by the parser
/// ("unexpected argument '-1'") instead of the flag's own check.
#[test]
fn messages_say_their_cause_once_and_stay_short() {
    let g = "command line";
    let d = tmp_dir("messages");
    let once = |args: &[&str], cause: &str| {
        let (c, _, e) = cli_out(args);
        let first = e.lines().next().unwrap_or("").to_string();
        assert_eq!(c, 2, "{args:?}: {e}");
        assert_eq!(first.matches(cause).count(), 1, "{args:?}: the cause once: {first}");
        assert_eq!(e.lines().count(), 1, "{args:?}: one line: {e}");
        record(g, format!("`contactline {}`", args.join(" ").replace(d.to_str().unwrap(), "DIR")), format!("exit {c}: {first}"));
        first
    };
    once(&["run", "--pantograph", "/dev/zero"], "is a device");
    let file = d.join("afile");
    std::fs::write(&file, "x").unwrap();
    let first = once(&["static", "--catenary", &small_catenary(), "--out", file.to_str().unwrap()], "not a directory");
    assert!(first.contains("--out"), "{first}");
    // deep nesting: the path keeps its ends and says its depth
    for (kind, text) in [("catenary", "[".repeat(100_000) + &"]".repeat(100_000)), ("scenario", format!("{{\"train_body\": {}1{}}}", "{\"a\": ".repeat(200), "}".repeat(200)))] {
        let p = d.join(format!("{kind}.json"));
        std::fs::write(&p, text).unwrap();
        let args = if kind == "catenary" { ["static", "--catenary", p.to_str().unwrap()] } else { ["run", "--scenario", p.to_str().unwrap()] };
        let (c, _, e) = cli_out(&args);
        let first = e.lines().next().unwrap_or("").to_string();
        assert_eq!(c, 2, "{first}");
        assert!(first.contains('…') && first.contains("levels deep") && first.len() < 300, "{kind}: {} characters: {first}", first.len());
        record(g, format!("`contactline {}` a {kind} file nested 100 000 / 200 deep", args[0]), format!("exit {c}: {first}"));
    }
    // negative numbers after value flags reach the flag's check
    for (args, name) in [(vec!["run", "--json", "--scenario", "tests/data/small-scenario.json", "--speed-kmh", "-1"], "--speed-kmh"), (vec!["run", "--json", "--deviation-rms-mm", "-5"], "--deviation-rms-mm")] {
        let (c, _, e) = cli_out(&args);
        let first = e.lines().next().unwrap_or("").to_string();
        assert_eq!(c, 2, "{first}");
        assert!(first.contains(name) && first.contains('-') && !first.contains("unexpected argument"), "{args:?}: {first}");
        record(g, format!("`contactline {}`", args.join(" ")), format!("exit {c}: {first}"));
    }
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}

/// Peak resident memory of the process `cmd` starts, bytes, with its exit code. Its rusage
/// (`wait4`) counts the memory of the process it was spawned from too (Linux keeps the high-water
/// mark across exec: a child of this test process, which holds FMU instances and models, starts
/// at tens of MiB), so it is spawned from a small process: this test binary run again as
/// [`peak_rss_helper`], which spawns it, waits for it and prints its rusage.
#[cfg(target_os = "linux")]
fn peak_rss_of(cmd: &Command) -> (i32, f64) {
    let mut args = vec![cmd.get_program().to_string_lossy().into_owned()];
    args.extend(cmd.get_args().map(|a| a.to_string_lossy().into_owned()));
    let dir = cmd.get_current_dir().map_or(root(), PathBuf::from);
    let o = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "peak_rss_helper", "--ignored", "--nocapture", "--test-threads=1"])
        .env("CONTACTLINE_PEAK_CMD", serde_json::to_string(&args).unwrap())
        .env("CONTACTLINE_PEAK_DIR", dir)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out.lines().find_map(|l| l.split("PEAK ").nth(1)).unwrap_or_else(|| panic!("no PEAK line: {out}"));
    let (code, bytes) = line.split_once(' ').unwrap();
    (code.parse().unwrap(), bytes.parse().unwrap())
}

/// Run by [`peak_rss_of`] only: spawns `CONTACTLINE_PEAK_CMD` (a JSON list) and prints
/// `PEAK <exit code> <peak RSS bytes>`.
#[cfg(target_os = "linux")]
#[test]
#[ignore]
fn peak_rss_helper() {
    let Ok(cmd) = std::env::var("CONTACTLINE_PEAK_CMD") else { return };
    let args: Vec<String> = serde_json::from_str(&cmd).unwrap();
    let mut c = Command::new(&args[0]);
    c.args(&args[1..]).current_dir(std::env::var("CONTACTLINE_PEAK_DIR").unwrap());
    let (code, bytes) = wait_peak(&mut c);
    println!("PEAK {code} {bytes}");
}

/// Spawns `cmd` and waits for it with `wait4`: (exit code, peak RSS bytes).
#[cfg(target_os = "linux")]
fn wait_peak(cmd: &mut Command) -> (i32, f64) {
    #[repr(C)]
    struct Rusage {
        utime: [i64; 2],
        stime: [i64; 2],
        maxrss_kb: i64,
        rest: [i64; 13],
    }
    extern "C" {
        fn wait4(pid: i32, status: *mut i32, options: i32, rusage: *mut Rusage) -> i32;
    }
    assert_eq!(std::mem::size_of::<usize>(), 8, "the rusage layout here is 64-bit Linux's");
    let child = cmd.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::null()).spawn().unwrap();
    let mut r = Rusage { utime: [0; 2], stime: [0; 2], maxrss_kb: 0, rest: [0; 13] };
    let mut status = 0;
    // SAFETY: waits for our own child and fills one rusage (64-bit Linux layout).
    let got = unsafe { wait4(child.id() as i32, &mut status, 0, &mut r) };
    assert_eq!(got, child.id() as i32);
    let code = if status & 0x7f == 0 { (status >> 8) & 0xff } else { -1 };
    (code, r.maxrss_kb as f64 * 1024.0)
}

/// The benchmark catenary over `spans` spans of 55 m with `terms` sine terms per wire and a
/// `cutoff` Hz modal cut-off.
fn benchmark_over(spans: usize, terms: usize, cutoff: f64) -> contactline::catenary::CatenarySpec {
    let mut spec = contactline::catenary::CatenarySpec::benchmark();
    spec.spans = contactline::catenary::line::spec::Spans::uniform(spans, 55.0);
    spec.discretization.sine_terms_per_wire = terms;
    spec.discretization.modal_cutoff_hz = cutoff;
    spec
}

/// `contactline run --no-cache` of a short scenario (the model build, then a run over the first
/// two spans) on `spec`, written to `dir`: (estimated peak MiB, measured peak MiB, estimated
/// build s, wall s of the whole process).
#[cfg(target_os = "linux")]
fn measure(dir: &std::path::Path, name: &str, spec: &contactline::catenary::CatenarySpec) -> (f64, f64, f64, f64) {
    spec.validate().unwrap();
    let e = contactline::catenary::modal::budget::estimate(spec);
    let t = contactline::catenary::modal::budget::build_time(spec);
    let cat = dir.join(format!("{name}.json"));
    std::fs::write(&cat, serde_json::to_string(spec).unwrap()).unwrap();
    let n = spec.spans.count();
    let window = if n == 1 { r#""stats_window_m": [10.0, 30.0], "end_m": 50.0"#.to_string() } else { format!(r#""stats_spans": [1, 2], "end_m": {}"#, spec.spans.length_m(0) + spec.spans.length_m(1) + 5.0) };
    let scen = dir.join(format!("{name}-scenario.json"));
    std::fs::write(&scen, format!(r#"{{"catenary": "{}", "start_m": 5.0, {window}}}"#, cat.display())).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_contactline"));
    cmd.current_dir(root()).args(["run", "--no-cache", "--json", "--catenary-model", "modal", "--scenario", scen.to_str().unwrap()]);
    let wall = std::time::Instant::now();
    let (code, peak) = peak_rss_of(&cmd);
    assert_eq!(code, 0, "{name}");
    let mib = 1024.0 * 1024.0;
    (e.total_bytes() / mib, peak / mib, t.total_s(), wall.elapsed().as_secs_f64())
}

/// The table of docs/performance.md ("Resource estimates"): `cargo test --release --test
/// hostile_inputs resource_estimate_table -- --ignored --nocapture` (about five minutes; the
/// largest case peaks near 2 GiB).
#[cfg(target_os = "linux")]
#[test]
#[ignore]
fn resource_estimate_table() {
    let d = tmp_dir("estimate-table");
    let mut cases: Vec<(String, contactline::catenary::CatenarySpec)> = [(1, 240, 25.0), (4, 960, 25.0), (4, 960, 60.0), (10, 2400, 25.0), (10, 2400, 60.0), (10, 2400, 100.0), (10, 6000, 60.0), (10, 6000, 150.0), (10, 6000, 200.0), (20, 4800, 60.0)]
        .into_iter()
        .map(|(n, t, c)| (format!("{n} × 55 m"), benchmark_over(n, t, c)))
        .collect();
    // a long line with few droppers: the grid tables dominate the build
    let mut long = benchmark_over(10, 10_000, 1.0);
    long.spans = contactline::catenary::line::spec::Spans::uniform(10, 1000.0);
    (long.droppers.positions_m, long.droppers.presag_m) = (vec![500.0], vec![0.0]);
    (long.messenger.tension_n, long.contact_wire.tension_n) = (3.0e6, 1.0e6);
    cases.push(("10 × 1000 m, 1 dropper per span".into(), long));
    println!("| line | cut-off | sine terms | estimate | measured peak | estimate / peak | estimated build | measured (whole run) |\n| --- | --- | --- | --- | --- | --- | --- | --- |");
    for (k, (name, spec)) in cases.iter().enumerate() {
        let (e, p, tb, w) = measure(&d, &format!("case{k}"), spec);
        let (c, t) = (spec.discretization.modal_cutoff_hz, spec.discretization.sine_terms_per_wire);
        println!("| {name} | {c} Hz | {t} | {e:.0} MiB | {p:.0} MiB | {:.2} | {tb:.1} s | {w:.1} s |", e / p);
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The memory estimate of a modal model is never below the measured peak (the benchmark at
/// 300 Hz and 6000 sine terms was estimated at 3.2 GiB and peaked at 3.89 GiB): three cheap
/// builds, each in its own process, measured by `wait4`. And a build estimated to take longer
/// than the limit (10 spans of 1000 m, one dropper each, 100 000 sine terms, 1 Hz: it passed the
/// memory budget and ran for minutes in Catenary.fmu's fmi2ExitInitializationMode) is refused
/// at once by `run` and by the FMU, naming the field and the limit.
#[cfg(target_os = "linux")]
#[test]
fn resource_estimates_hold() {
    let d = tmp_dir("estimates");
    for (k, (spans, terms, cutoff)) in [(1, 240, 25.0), (4, 960, 60.0), (10, 2400, 25.0)].into_iter().enumerate() {
        let (e, p, _, _) = measure(&d, &format!("case{k}"), &benchmark_over(spans, terms, cutoff));
        assert!(e >= p, "{spans} spans, {terms} terms, {cutoff} Hz: estimated {e:.0} MiB, measured peak {p:.0} MiB");
        record("command line", format!("memory estimate, {spans} × 55 m, {terms} sine terms, {cutoff} Hz"), format!("estimate {e:.0} MiB ≥ measured peak {p:.0} MiB"));
    }
    let mut slow = benchmark_over(10, 100_000, 1.0);
    slow.spans = contactline::catenary::line::spec::Spans::uniform(10, 1000.0);
    (slow.droppers.positions_m, slow.droppers.presag_m) = (vec![500.0], vec![0.0]);
    (slow.messenger.tension_n, slow.contact_wire.tension_n) = (3.0e6, 1.0e6);
    slow.validate().unwrap();
    assert!(contactline::catenary::modal::budget::build_time(&slow).total_s() > contactline::catenary::modal::budget::DEFAULT_BUILD_TIME_LIMIT_S);
    let cat = d.join("slow.json");
    std::fs::write(&cat, serde_json::to_string(&slow).unwrap()).unwrap();
    let (c, _, e) = cli_out(&["run", "--no-cache", "--json", "--catenary-model", "modal", "--catenary", cat.to_str().unwrap()]);
    let first = e.lines().next().unwrap_or("").to_string();
    assert_eq!(c, 2, "{first}");
    assert!(first.contains("discretization.sine_terms_per_wire") && first.contains("over the limit of 300 s") && first.contains("CONTACTLINE_BUILD_TIME_LIMIT_S"), "{first}");
    record("command line", "`contactline run --catenary-model modal` 10 × 1000 m, 1 dropper per span, 100 000 sine terms, 1 Hz", format!("exit {c}: {first}"));
    // the default formulation refuses the 1000 m spans themselves (a dense eigenproblem per span)
    let (c, _, e) = cli_out(&["run", "--no-cache", "--json", "--catenary", cat.to_str().unwrap()]);
    let first = e.lines().next().unwrap_or("").to_string();
    assert_eq!(c, 2, "{first}");
    assert!(first.contains("`spans`") && first.contains("1000 m long"), "{first}");
    record("command line", "`contactline run` (fe-modal) 10 × 1000 m, 1 dropper per span", format!("exit {c}: {first}"));
    let f = Fmu::<Catenary>::new();
    assert_eq!(f.set_string(0, cat.to_str().unwrap()).0, OK);
    assert_eq!(f.set_string(contactline::fmu::catenary::vr::CATENARY_MODEL, "modal").0, OK);
    assert_eq!(unsafe { abi::set_boolean::<Catenary>(f.c, &contactline::fmu::catenary::vr::USE_MODEL_CACHE, 1, &0) }, OK);
    let r = f.init();
    assert_eq!(r.0, ERR);
    assert!(r.1.contains("over the limit of 300 s"), "{}", r.1);
    record("Catenary strings", "`catenary_file` 10 × 1000 m, 100 000 sine terms, 1 Hz (build time)", outcome(&r));
    let _ = std::fs::remove_dir_all(&d);
    write_cases();
}
