//! A bounded property test over every parser entry point: thousands of seeded mutations of valid
//! scenes (RON and TOML) and meshes (PLY ascii and binary, OBJ, STL ascii and binary, OFF). Each
//! must give a value or a clear error, never a panic; scene errors must point inside the text.
//! It runs in a few seconds inside `cargo test`; the cargo-fuzz targets in `fuzz/` explore the
//! same entry points without a bound.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use nimbus::mesh::{MeshFormat, encode_ply, parse_mesh};
use nimbus::mesh::{PlyEncoding, PlyWriteOptions, shapes};

use crate::util::{Gen, root};

/// Tokens that tend to break parsers and validators.
const TOKENS: &[&[u8]] = &[
    b"(",
    b")",
    b"[",
    b"]",
    b",",
    b":",
    b"=",
    b"\"",
    b"'",
    b"\n",
    b"NaN",
    b"inf",
    b"-1e309",
    b"1e999",
    b"0",
    b"-0.0",
    b"1.0",
    b"4294967296",
    b"-1",
    b"p0",
    b"time",
    b"u",
    b"keyframes",
    b"copy",
    b"\xc3\xa9",
    b"\xff",
    b"#",
    b"//",
    b"/*",
    b"face",
    b"vertex",
    b"element",
    b"3",
    b"999999999",
];

/// One random edit: flip, delete, insert a token, duplicate a slice, or truncate.
fn mutate(g: &mut Gen, input: &[u8]) -> Vec<u8> {
    let mut v = input.to_vec();
    for _ in 0..1 + g.below(4) {
        if v.is_empty() {
            v.extend_from_slice(TOKENS[g.below(TOKENS.len())]);
            continue;
        }
        let at = g.below(v.len());
        match g.below(5) {
            0 => v[at] ^= 1 << g.below(8),
            1 => {
                let end = (at + 1 + g.below(8)).min(v.len());
                v.drain(at..end);
            }
            2 => {
                let t = TOKENS[g.below(TOKENS.len())];
                v.splice(at..at, t.iter().copied());
            }
            3 => {
                let end = (at + 1 + g.below(32)).min(v.len());
                let piece = v[at..end].to_vec();
                v.splice(at..at, piece);
            }
            _ => v.truncate(at),
        }
    }
    v
}

fn check_scene(name: &str, bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes).into_owned();
    let path = Path::new(name);
    let result = catch_unwind(AssertUnwindSafe(|| {
        match nimbus::scene::parse_scene(&text, path) {
            Ok(scene) => {
                // Valid after mutation: building the first and last frame must not panic either.
                if scene.frame_count() <= 10_000 {
                    let _ = nimbus::pipeline::frame_ifs::<nimbus::geom::QuadBezier>(&scene, 0);
                    let _ = nimbus::pipeline::frame_ifs::<nimbus::geom::QuadBezier>(
                        &scene,
                        scene.frame_count() - 1,
                    );
                }
            }
            Err(e) => {
                if let Some(span) = e.span() {
                    assert!(
                        span.start <= span.end && span.end <= text.len(),
                        "span {span:?} outside the text"
                    );
                }
                assert!(!e.render(false).is_empty());
            }
        }
    }));
    assert!(result.is_ok(), "{name}: panic on input:\n{text}");
}

#[test]
fn mutated_scenes_never_panic() {
    let mut g = Gen(1);
    for name in ["stratus.ron", "cumulonimbus.ron", "lenticular.toml"] {
        let original = std::fs::read(root().join("scenes").join(name)).unwrap();
        for _ in 0..700 {
            let m = mutate(&mut g, &original);
            check_scene(name, &m);
        }
    }
}

fn mesh_inputs() -> Vec<(&'static str, MeshFormat, Vec<u8>)> {
    let tet = shapes::tetrahedron();
    let ply = |encoding| {
        let mut b = Vec::new();
        let opts = PlyWriteOptions {
            encoding,
            face_colors: None,
            unwelded: false,
        };
        encode_ply(&mut b, &tet, &opts).unwrap();
        b
    };
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n".to_vec();
    let off =
        b"OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n".to_vec();
    let stl_ascii = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n".to_vec();
    let mut stl_bin = vec![0u8; 80];
    stl_bin.extend_from_slice(&1u32.to_le_bytes());
    for v in [0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        stl_bin.extend_from_slice(&v.to_le_bytes());
    }
    stl_bin.extend_from_slice(&[0, 0]);
    vec![
        ("t.ply", MeshFormat::Ply, ply(PlyEncoding::Ascii)),
        (
            "t.ply",
            MeshFormat::Ply,
            ply(PlyEncoding::BinaryLittleEndian),
        ),
        ("t.ply", MeshFormat::Ply, ply(PlyEncoding::BinaryBigEndian)),
        ("t.obj", MeshFormat::Obj, obj),
        ("t.off", MeshFormat::Off, off),
        ("t.stl", MeshFormat::Stl, stl_ascii),
        ("t.stl", MeshFormat::Stl, stl_bin),
    ]
}

#[test]
fn mutated_meshes_never_panic() {
    let mut g = Gen(2);
    for (name, format, original) in mesh_inputs() {
        assert!(
            parse_mesh(Path::new(name), &original, format).is_ok(),
            "{name} fixture does not parse"
        );
        for _ in 0..400 {
            let m = mutate(&mut g, &original);
            let r = catch_unwind(AssertUnwindSafe(|| {
                if let Ok(file) = parse_mesh(Path::new(name), &m, format) {
                    // Whatever parses must also survive the topology pass.
                    let _ = nimbus::mesh::Topology::new(&file.mesh);
                }
            }));
            assert!(
                r.is_ok(),
                "{name}: panic on input {:?}",
                String::from_utf8_lossy(&m)
            );
        }
    }
}
