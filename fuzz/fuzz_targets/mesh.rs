//! Fuzz target: every mesh reader at once; the first byte picks PLY, OBJ, STL or OFF.
#![no_main]

use nimbus::mesh::MeshFormat;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let (name, format) = match pick % 4 {
        0 => ("f.ply", MeshFormat::Ply),
        1 => ("f.obj", MeshFormat::Obj),
        2 => ("f.stl", MeshFormat::Stl),
        _ => ("f.off", MeshFormat::Off),
    };
    nimbus_fuzz::mesh(rest, name, format);
});
