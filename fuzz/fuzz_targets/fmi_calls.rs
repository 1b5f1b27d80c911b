//! Fuzz target `fmi_calls`: see `contactline::fuzzing::fmi_calls_bytes`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| contactline::fuzzing::fmi_calls_bytes(data));
