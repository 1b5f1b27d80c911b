//! Fuzz target `scenario_json`: see `contactline::fuzzing::scenario_bytes`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| contactline::fuzzing::scenario_bytes(data));
