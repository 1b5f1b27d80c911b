//! The FMI 2.0 call-order state machine, argument checks, get/set rules, logging and panics,
//! through the `extern "C"` functions emitted by `export_fmi2!` for the Oscillator test model.

mod common;
use common::*;
use contactline::fmu::oscillator::Oscillator;

contactline::export_fmi2!(Oscillator);
use fmi2_exports::*;

/// A test instance; frees itself on drop.
struct Osc {
    c: fmi2Component,
    name: String,
}

impl Osc {
    fn new(name: &str) -> Osc {
        Self::with_logging(name, false)
    }
    fn with_logging(name: &str, logging_on: bool) -> Osc {
        let cb = callbacks();
        let c = unsafe {
            fmi2Instantiate(
                cs(name).as_ptr(),
                fmi2Type_fmi2CoSimulation,
                cs(&guid()).as_ptr(),
                cs("file:///tmp/osc%20resources").as_ptr(),
                &cb,
                0,
                logging_on as i32,
            )
        };
        assert!(!c.is_null(), "instantiate failed: {:?}", errors(name));
        Osc { c, name: name.into() }
    }
    fn set_real(&self, vr: u32, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }
    fn real(&self, vr: u32) -> (fmi2Status, f64) {
        let mut x = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) };
        (s, x)
    }
    fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), OK);
        }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    fn last_error(&self) -> String {
        last_error(&self.name)
    }
}

impl Drop for Osc {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

#[test]
fn exports_all_34_functions_with_header_types() {
    // The macro's const block already checked each signature against fmi2…TYPE; here the names.
    assert_eq!(EXPORTED.len(), 34);
    let mut names = EXPORTED.to_vec();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 34);
    assert_eq!(str_of(fmi2GetVersion()), "2.0");
    assert_eq!(str_of(fmi2GetTypesPlatform()), "default");
}

#[test]
fn instantiate_refuses_wrong_guid_type_and_nulls() {
    let cb = callbacks();
    let name = "wrong-guid";
    let c = unsafe {
        fmi2Instantiate(cs(name).as_ptr(), fmi2Type_fmi2CoSimulation, cs("{0000}").as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(c.is_null());
    assert!(last_error(name).contains("GUID"), "{:?}", errors(name));

    let name = "model-exchange";
    let c = unsafe {
        fmi2Instantiate(cs(name).as_ptr(), fmi2Type_fmi2ModelExchange, cs(&guid()).as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(c.is_null());
    assert!(last_error(name).contains("fmuType"));

    // NULL callbacks, NULL GUID, NULL name: NULL instance, no crash.
    let c = unsafe {
        fmi2Instantiate(cs("x").as_ptr(), fmi2Type_fmi2CoSimulation, cs(&guid()).as_ptr(), std::ptr::null(), std::ptr::null(), 0, 0)
    };
    assert!(c.is_null());
    let c = unsafe { fmi2Instantiate(cs("nullguid").as_ptr(), fmi2Type_fmi2CoSimulation, std::ptr::null(), std::ptr::null(), &cb, 0, 0) };
    assert!(c.is_null());
    assert!(last_error("nullguid").contains("fmuGUID is NULL"));
    let c = unsafe { fmi2Instantiate(std::ptr::null(), fmi2Type_fmi2CoSimulation, cs(&guid()).as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert!(c.is_null());
    // Unsupported resource URI scheme.
    let c = unsafe {
        fmi2Instantiate(cs("http").as_ptr(), fmi2Type_fmi2CoSimulation, cs(&guid()).as_ptr(), cs("http://x/y").as_ptr(), &cb, 0, 0)
    };
    assert!(c.is_null());
    assert!(last_error("http").contains("only file: URIs"));
}

#[test]
fn callbacks_are_copied_at_instantiation() {
    // One real master passes a stack temporary: overwrite ours right after instantiation.
    let mut cb = Box::new(callbacks());
    let c = unsafe {
        fmi2Instantiate(cs("copied").as_ptr(), fmi2Type_fmi2CoSimulation, cs(&guid()).as_ptr(), std::ptr::null(), &*cb, 0, 0)
    };
    assert!(!c.is_null());
    cb.logger = None;
    drop(cb);
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.1, 0) }, ERROR);
    assert!(last_error("copied").contains("fmi2DoStep: not allowed in state Instantiated"));
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn call_order_is_enforced() {
    let o = Osc::new("order");
    let c = o.c;
    unsafe {
        // Instantiated: no step, no get, no exit, no terminate.
        assert_eq!(o.step(0.0, 0.1), ERROR);
        assert!(o.last_error().contains("not allowed in state Instantiated"), "{}", o.last_error());
        assert_eq!(o.real(vr::POSITION_M).0, ERROR);
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        assert_eq!(fmi2Terminate(c), ERROR);
        // Initialization mode: no step, no setup experiment.
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        assert_eq!(o.step(0.0, 0.1), ERROR);
        assert_eq!(fmi2EnterInitializationMode(c), ERROR);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        // Step complete.
        assert_eq!(o.step(0.0, 0.1), OK);
        assert_eq!(fmi2EnterInitializationMode(c), ERROR);
        assert_eq!(fmi2Terminate(c), OK);
        // Terminated: only get, state, reset, free.
        assert_eq!(o.step(0.1, 0.1), ERROR);
        assert!(o.last_error().contains("not allowed in state Terminated"));
        assert_eq!(o.set_real(vr::FORCE_N, 1.0), ERROR);
        assert_eq!(o.real(vr::POSITION_M).0, OK);
        assert_eq!(fmi2Reset(c), OK);
        assert_eq!(o.real(vr::POSITION_M).0, ERROR);
        o.init();
        assert_eq!(o.step(0.0, 0.1), OK);
    }
}

#[test]
fn null_freed_and_foreign_components_are_refused() {
    unsafe {
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2EnterInitializationMode(std::ptr::null_mut()), ERROR);
        let mut junk = [0u64; 64];
        assert_eq!(fmi2Reset(junk.as_mut_ptr() as fmi2Component), ERROR);
        fmi2FreeInstance(std::ptr::null_mut());
        fmi2FreeInstance(junk.as_mut_ptr() as fmi2Component);
        let o = Osc::new("freed");
        let c = o.c;
        drop(o); // frees
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), ERROR);
        fmi2FreeInstance(c); // double free is ignored
    }
}

#[test]
fn null_arrays_and_unknown_value_references_are_refused() {
    let o = Osc::new("nulls");
    o.init();
    unsafe {
        let mut x = 0.0;
        let vr0 = vr::POSITION_M;
        assert_eq!(fmi2GetReal(o.c, std::ptr::null(), 1, &mut x), ERROR);
        assert!(o.last_error().contains("vr is NULL"), "{}", o.last_error());
        assert_eq!(fmi2GetReal(o.c, &vr0, 1, std::ptr::null_mut()), ERROR);
        assert!(o.last_error().contains("value is NULL"));
        assert_eq!(fmi2SetReal(o.c, &vr::FORCE_N, 1, std::ptr::null()), ERROR);
        // n = 0 with NULL arrays is fine.
        assert_eq!(fmi2GetReal(o.c, std::ptr::null(), 0, std::ptr::null_mut()), OK);
        assert_eq!(fmi2SetReal(o.c, std::ptr::null(), 0, std::ptr::null()), OK);
        let bad = [vr::POSITION_M, 999];
        let mut out = [0.0; 2];
        assert_eq!(fmi2GetReal(o.c, bad.as_ptr(), 2, out.as_mut_ptr()), ERROR);
        assert!(o.last_error().contains("value reference 999 (vr[1])"), "{}", o.last_error());
        let mut i = 0;
        assert_eq!(fmi2GetInteger(o.c, &vr0, 1, &mut i), ERROR);
        assert!(o.last_error().contains("'position_m', a Real, not a Integer"), "{}", o.last_error());
        let mut s: fmi2String = std::ptr::null();
        assert_eq!(fmi2SetString(o.c, &vr::LABEL, 1, &s), ERROR);
        assert_eq!(fmi2GetString(o.c, &vr::LABEL_OUT, 1, &mut s), OK);
        assert_eq!(str_of(s), "osc");
        let mut v: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(o.c, std::ptr::null_mut()), ERROR);
        assert_eq!(fmi2SetFMUstate(o.c, v), ERROR);
        assert_eq!(fmi2FreeFMUstate(o.c, &mut v), OK); // *state NULL: ignored
        // The instance is still usable after the refusals.
        assert_eq!(o.step(0.0, 0.01), OK);
    }
}

#[test]
fn non_finite_and_invalid_values_are_refused_naming_variable_and_value() {
    let o = Osc::new("values");
    for (x, what) in [(f64::NAN, "NaN"), (f64::INFINITY, "inf"), (f64::NEG_INFINITY, "-inf")] {
        assert_eq!(o.set_real(vr::MASS_KG, x), ERROR);
        let e = o.last_error();
        assert!(e.contains("'mass_kg'") && e.contains(what), "{e}");
    }
    assert_eq!(o.set_real(vr::MASS_KG, -2.0), ERROR);
    assert!(o.last_error().contains("'mass_kg' (vr 0): value -2 is below min 0"), "{}", o.last_error());
    assert_eq!(o.set_real(vr::MASS_KG, 0.0), ERROR);
    assert!(o.last_error().contains("value 0 refused: must be > 0"), "{}", o.last_error());
    assert_eq!(o.set_real(vr::FORCE_N, f64::NAN), ERROR);
    assert!(o.last_error().contains("'force_n'"));
    // A refused multi-set changes nothing (all values are checked before any is stored).
    let vrs = [vr::X0_M, vr::MASS_KG];
    let xs = [0.5, f64::NAN];
    assert_eq!(unsafe { fmi2SetReal(o.c, vrs.as_ptr(), 2, xs.as_ptr()) }, ERROR);
    unsafe { assert_eq!(fmi2EnterInitializationMode(o.c), OK) };
    assert_eq!(o.real(vr::POSITION_M), (OK, 0.01));
    assert_eq!(o.real(vr::MASS_KG), (OK, 1.0));
}

#[test]
fn causality_and_variability_rules() {
    let o = Osc::new("rules");
    // Instantiated: parameters and inputs; never outputs.
    assert_eq!(o.set_real(vr::MASS_KG, 2.0), OK);
    assert_eq!(o.set_real(vr::FORCE_N, 1.0), OK);
    assert_eq!(o.set_real(vr::POSITION_M, 1.0), ERROR);
    assert!(o.last_error().contains("'position_m'") && o.last_error().contains("the FMU computes it"), "{}", o.last_error());
    unsafe { assert_eq!(fmi2EnterInitializationMode(o.c), OK) };
    // Initialization mode: parameters re-initialize the calculated outputs.
    assert_eq!(o.set_real(vr::X0_M, 0.25), OK);
    assert_eq!(o.real(vr::POSITION_M), (OK, 0.25));
    assert_eq!(o.set_real(vr::X0_M, 0.5), OK);
    assert_eq!(o.real(vr::POSITION_M), (OK, 0.5));
    unsafe { assert_eq!(fmi2ExitInitializationMode(o.c), OK) };
    // Stepping: inputs and tunable parameters only.
    assert_eq!(o.set_real(vr::FORCE_N, 2.0), OK);
    assert_eq!(o.set_real(vr::STIFFNESS_N_PER_M, 50.0), OK);
    assert_eq!(o.set_real(vr::MASS_KG, 3.0), ERROR);
    assert!(o.last_error().contains("fixed parameter"), "{}", o.last_error());
    let t = 1;
    assert_eq!(unsafe { fmi2SetBoolean(o.c, &vr::FREEZE, 1, &t) }, OK);
    let x_before = o.real(vr::POSITION_M).1;
    assert_eq!(o.step(0.0, 0.1), OK);
    assert_eq!(o.real(vr::POSITION_M).1, x_before, "freeze (tunable) is honoured");
    let mut n = 0;
    assert_eq!(unsafe { fmi2GetInteger(o.c, &vr::STEP_COUNT, 1, &mut n) }, OK);
    assert_eq!(n, 1);
}

#[test]
fn do_step_checks_time_and_step() {
    let o = Osc::new("steps");
    unsafe {
        assert_eq!(fmi2SetupExperiment(o.c, 0, 0.0, 1.0, 1, 1.5), OK);
        assert_eq!(fmi2EnterInitializationMode(o.c), OK);
        assert_eq!(fmi2ExitInitializationMode(o.c), OK);
    }
    assert_eq!(o.step(0.0, 0.1), ERROR);
    assert!(o.last_error().contains("differs from the FMU's time 1"), "{}", o.last_error());
    assert_eq!(o.step(1.0, 0.0), ERROR);
    assert_eq!(o.step(1.0, -0.1), ERROR);
    assert_eq!(o.step(1.0, f64::NAN), ERROR);
    assert_eq!(o.step(1.0, 0.25), OK);
    assert_eq!(o.step(1.25, 0.5), ERROR);
    assert!(o.last_error().contains("stopTime"));
    assert_eq!(o.step(1.25, 0.25), OK);
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(o.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) }, OK);
    assert_eq!(t, 1.5);
    let mut b = 1;
    assert_eq!(unsafe { fmi2GetBooleanStatus(o.c, fmi2StatusKind_fmi2Terminated, &mut b) }, OK);
    assert_eq!(b, 0);
    let mut s = OK;
    assert_eq!(unsafe { fmi2GetStatus(o.c, fmi2StatusKind_fmi2DoStepStatus, &mut s) }, DISCARD);
}

#[test]
fn oscillator_physics_matches_the_analytic_free_oscillation() {
    let o = Osc::new("physics");
    assert_eq!(o.set_real(vr::DAMPING_N_S_PER_M, 0.0), OK);
    assert_eq!(o.set_real(vr::MAX_SUBSTEP_S, 1e-5), OK);
    o.init();
    // x(t) = x0 cos(ωt), ω = sqrt(k/m) = 10 rad/s.
    let (h, n) = (1e-3, 500);
    for i in 0..n {
        assert_eq!(o.step(i as f64 * h, h), OK);
    }
    let x = o.real(vr::POSITION_M).1;
    let exact = 0.01 * (10.0f64 * 0.5).cos();
    assert!((x - exact).abs() < 1e-6, "{x} vs {exact}");
}

#[test]
fn unsupported_functions_return_error() {
    let o = Osc::new("unsupported");
    o.init();
    unsafe {
        assert_eq!(fmi2GetDirectionalDerivative(o.c, std::ptr::null(), 0, std::ptr::null(), 0, std::ptr::null(), std::ptr::null_mut()), ERROR);
        assert!(o.last_error().contains("providesDirectionalDerivative=false"));
        assert_eq!(fmi2SetRealInputDerivatives(o.c, std::ptr::null(), 0, std::ptr::null(), std::ptr::null()), ERROR);
        assert_eq!(fmi2GetRealOutputDerivatives(o.c, std::ptr::null(), 0, std::ptr::null(), std::ptr::null_mut()), ERROR);
        assert_eq!(fmi2CancelStep(o.c), ERROR);
    }
    assert_eq!(o.step(0.0, 0.1), OK, "still usable");
}

#[test]
fn logging_honours_logging_on_and_categories() {
    let quiet = Osc::with_logging("quiet", false);
    quiet.init();
    assert!(messages("quiet").is_empty(), "{:?}", messages("quiet"));
    assert_eq!(quiet.step(1.0, 0.1), ERROR);
    assert_eq!(messages("quiet").len(), 1, "errors are always reported");

    let loud = Osc::with_logging("loud", true);
    loud.init();
    assert!(messages("loud").iter().any(|m| m.contains("fmi2ExitInitializationMode")));

    let sel = Osc::new("selected");
    let cats = [cs("logEvents")];
    let ptrs = [cats[0].as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(sel.c, 1, 1, ptrs.as_ptr()) }, OK);
    sel.init();
    assert!(messages("selected").iter().any(|m| m.contains("fmi2EnterInitializationMode")));
    let bad = [cs("logNoSuchThing")];
    let ptrs = [bad[0].as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(sel.c, 1, 1, ptrs.as_ptr()) }, ERROR);
    assert!(sel.last_error().contains("unknown log category \"logNoSuchThing\""));
    // A '%' in a message is printed, not interpreted by the master's printf-style logger.
    assert_eq!(unsafe { fmi2SetDebugLogging(sel.c, 1, 1, [cs("%s%n").as_ptr()].as_ptr()) }, ERROR);
    assert!(sel.last_error().contains("%s%n"));
}

#[test]
fn reset_returns_to_start_values() {
    let o = Osc::new("reset");
    assert_eq!(o.set_real(vr::X0_M, 0.3), OK);
    o.init();
    assert_eq!(o.step(0.0, 0.1), OK);
    unsafe { assert_eq!(fmi2Reset(o.c), OK) };
    unsafe { assert_eq!(fmi2EnterInitializationMode(o.c), OK) };
    assert_eq!(o.real(vr::POSITION_M), (OK, 0.01));
}

#[test]
fn resource_uris_are_decoded() {
    use contactline::fmi2::instance::resource_path;
    use std::path::PathBuf;
    assert_eq!(resource_path("file:///tmp/a%20b/res").unwrap(), PathBuf::from("/tmp/a b/res"));
    assert_eq!(resource_path("file://localhost/x/y").unwrap(), PathBuf::from("/x/y"));
    assert_eq!(resource_path("file:/x/y/").unwrap(), PathBuf::from("/x/y/"));
    assert_eq!(resource_path("/plain/path").unwrap(), PathBuf::from("/plain/path"));
    assert!(resource_path("file://host/x").is_err());
    assert!(resource_path("file:///x%2").is_err());
    assert!(resource_path("https://x").is_err());
}
