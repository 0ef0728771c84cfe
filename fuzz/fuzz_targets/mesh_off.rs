//! Fuzz target: the OFF reader alone (ascii and binary where the format has both).
#![no_main]

use nimbus::mesh::MeshFormat;

libfuzzer_sys::fuzz_target!(|data: &[u8]| nimbus_fuzz::mesh(data, "f.off", MeshFormat::Off));
