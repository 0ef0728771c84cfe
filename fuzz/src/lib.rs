//! What the fuzz targets share: each entry point must return a value or an error, never panic.

use std::path::Path;

use nimbus::mesh::io::{MeshFormat, parse_mesh};

/// Parses and validates a scene, then builds its first and last frame's pooled IFS.
pub fn scene(data: &[u8], name: &str) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(scene) = nimbus::scene::parse_scene(text, Path::new(name)) {
        if scene.frame_count() <= 1000 {
            let _ = scene.frame_ifs(0);
            let _ = scene.frame_ifs(scene.frame_count() - 1);
        }
    }
}

/// Reads a mesh in `format`, then builds the topology of whatever parses.
pub fn mesh(data: &[u8], name: &str, format: MeshFormat) {
    if let Ok(file) = parse_mesh(Path::new(name), data, format) {
        let _ = nimbus::mesh::Topology::new(&file.mesh);
    }
}
