//! Entry points shared by the fuzz targets (`fuzz/`), the regression test that replays every
//! committed input (`tests/fuzz_regressions.rs`) and the random FMI call sequences
//! (`tests/fmi2_random_calls.rs`). Not part of the library's API.
//!
//! Each `*_bytes` function takes arbitrary bytes and must return normally: a panic, an abort, a
//! hang or an unbounded allocation is a finding. Only the JSON readers' and state decoders'
//! *errors* are expected.
#![doc(hidden)]

pub mod fmi_calls;

use crate::catenary::{modal::budget as limits, CatenarySpec, CatenaryState, ModalModel, PenaltyContact};
use crate::pantograph::{PantographSpec, RoofMotion};
use crate::sim::Scenario;
use std::sync::Arc;

/// Largest modal model a fuzz input may build, bytes (by the estimate): small enough that each
/// input costs milliseconds.
pub const FUZZ_BUILD_BYTES: f64 = 16.0 * 1024.0 * 1024.0;

/// A catenary JSON: parse and validate; if it is valid and small, build its modal model, settle
/// it under a strip and take a few steps.
pub fn catenary_bytes(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(spec) = CatenarySpec::from_json_str(text) else { return };
    build_and_step(&spec);
}

fn build_and_step(spec: &CatenarySpec) {
    if limits::estimate(spec).total_bytes() > FUZZ_BUILD_BYTES {
        return;
    }
    let Ok(model) = ModalModel::new(spec) else { return };
    let model = Arc::new(model);
    let mut c = crate::catenary::Catenary::new(model.clone());
    let x = 0.5 * model.layout.length_m;
    let h = model.static_height_m(x);
    for i in 0..5 {
        let contact = PenaltyContact { x_m: x + 0.1 * i as f64, z_m: h + 0.01, stiffness_n_per_m: 50_000.0 };
        let f = c.step_with_contacts(1e-3, &[], &[contact]);
        assert!(f.iter().all(|v| v.is_finite()), "contact force not finite for a valid catenary");
    }
}

/// A pantograph JSON: parse, validate, build for a 100 N uplift and take a few steps.
pub fn pantograph_bytes(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(spec) = PantographSpec::from_json_str(text) else { return };
    let Ok(mut p) = spec.build(100.0) else { return };
    let f = vec![50.0; p.strip_count()];
    for _ in 0..10 {
        p.step(1e-3, RoofMotion::default(), &f);
    }
    let s = p.state();
    let _ = p.restore(&s);
}

/// A scenario JSON: parse; an inline catenary is validated (and built if small). Catenary
/// files named by the scenario are not read (the fuzzer must not read the machine's files).
pub fn scenario_bytes(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(s) = Scenario::from_json_str(text) else { return };
    let _ = s.mean_uplift_n();
    if let Some(crate::sim::scenario::CatenarySource::Inline(_)) = &s.catenary {
        if let Ok(spec) = s.catenary_spec() {
            build_and_step(&spec);
        }
    }
    let _ = PantographSpec::preset(&s.pantograph);
    if s.dt_s.is_finite() && s.speed_kmh.is_finite() && s.dt_s > 0.0 && s.speed_kmh > 0.0 {
        let _ = crate::sim::limits::check_steps(330.0, s.speed_kmh / 3.6, s.dt_s, 2, 9, true);
    }
}

/// FMU state blobs: the bytes as a serialized state for each FMU, and as the model's own state
/// wrapped in a valid header and checksum (so the fuzzer reaches `load_state`); each accepted
/// state is set and stepped.
pub fn fmu_state_bytes(data: &[u8]) {
    fmi_calls::state_blob::<crate::fmu::oscillator::Oscillator>(data);
    fmi_calls::state_blob::<crate::fmu::pantograph::Pantograph>(data);
    fmi_calls::state_blob::<crate::fmu::catenary::Catenary>(data);
    fmi_calls::state_blob::<crate::fmu::train_body::TrainBody>(data);
}

/// A sequence of FMI calls decoded from the bytes, run against each FMU through the C ABI and
/// checked against the FMI 2.0 state machine ([`fmi_calls::run`]). Panics on a violation.
pub fn fmi_calls_bytes(data: &[u8]) {
    let calls = fmi_calls::decode(data);
    let which = data.first().copied().unwrap_or(0) % 4;
    let r = match which {
        0 => fmi_calls::run::<crate::fmu::oscillator::Oscillator>(&calls),
        1 => fmi_calls::run::<crate::fmu::pantograph::Pantograph>(&calls),
        2 => fmi_calls::run::<crate::fmu::catenary::Catenary>(&calls),
        _ => fmi_calls::run::<crate::fmu::train_body::TrainBody>(&calls),
    };
    if let Err(v) = r {
        panic!("FMI 2.0 violation: {v}");
    }
}

/// The fuzz targets by name, for the regression test.
pub const TARGETS: &[(&str, fn(&[u8]))] = &[
    ("catenary_json", catenary_bytes),
    ("pantograph_json", pantograph_bytes),
    ("scenario_json", scenario_bytes),
    ("fmu_state", fmu_state_bytes),
    ("fmi_calls", fmi_calls_bytes),
];
