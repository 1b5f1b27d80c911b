//! Fuzz target `fmu_state`: see `contactline::fuzzing::fmu_state_bytes`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| contactline::fuzzing::fmu_state_bytes(data));
