//! Fuzz target `catenary_json`: see `contactline::fuzzing::catenary_bytes`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| contactline::fuzzing::catenary_bytes(data));
