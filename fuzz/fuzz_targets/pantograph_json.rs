//! Fuzz target `pantograph_json`: see `contactline::fuzzing::pantograph_bytes`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| contactline::fuzzing::pantograph_bytes(data));
