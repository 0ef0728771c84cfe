//! Fuzz target: every mesh reader (the first byte picks the format: PLY, OBJ, STL, OFF), then
//! the topology pass on whatever parses.
#![no_main]

use nimbus::mesh::io::{MeshFormat, parse_mesh};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else { return };
    let (name, format) = match pick % 4 {
        0 => ("f.ply", MeshFormat::Ply),
        1 => ("f.obj", MeshFormat::Obj),
        2 => ("f.stl", MeshFormat::Stl),
        _ => ("f.off", MeshFormat::Off),
    };
    if let Ok(file) = parse_mesh(std::path::Path::new(name), rest, format) {
        let _ = nimbus::mesh::Topology::new(&file.mesh);
    }
});
