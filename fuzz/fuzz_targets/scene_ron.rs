//! Fuzz target: RON scene parsing, validation, and the IFS of the first and last frame.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| nimbus_fuzz::scene(data, "fuzz.ron"));
