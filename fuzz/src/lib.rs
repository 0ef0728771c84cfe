//! What the fuzz targets share: each entry point must return a value or an error, never panic.
//!
//! The targets use the library only through scene parsing, the mesh readers and one call into
//! the pipeline's frame building ([`frame`]), so that a change inside the geometry or the
//! renderer does not break them.

use std::path::Path;

use nimbus::mesh::{MeshFormat, parse_mesh};
use nimbus::scene::Scene;

/// Scenes with more frames than this are parsed and validated only: building every frame of a
/// long animation would slow the fuzzer down without reaching new code.
const MAX_FRAMES: usize = 1000;

/// Parses and validates a scene, then builds its first and last frame's pooled IFS.
pub fn scene(data: &[u8], name: &str) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(scene) = nimbus::scene::parse_scene(text, Path::new(name))
        && scene.frame_count() <= MAX_FRAMES
    {
        frame(&scene, 0);
        frame(&scene, scene.frame_count() - 1);
    }
}

/// Builds frame `i`'s pooled, convergence-checked IFS in the scene's space (space curves for a
/// scene with a camera); an error is a fine outcome.
///
/// The fuzz crate's only calls into frame building: when the pipeline's entry point moves,
/// these are the lines to change.
fn frame(scene: &Scene, i: usize) {
    if scene.camera().is_some() {
        let _ = nimbus::pipeline::frame_ifs::<nimbus::geom::space::SpaceCurve>(scene, i);
    } else {
        let _ = nimbus::pipeline::frame_ifs::<nimbus::geom::QuadBezier>(scene, i);
    }
}

/// Reads a mesh in `format`, then builds the topology of whatever parses.
pub fn mesh(data: &[u8], name: &str, format: MeshFormat) {
    if let Ok(file) = parse_mesh(Path::new(name), data, format) {
        let _ = nimbus::mesh::Topology::new(&file.mesh);
    }
}
