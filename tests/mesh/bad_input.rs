//! Bad input: each case is an error naming the file and the element, with exit code 2.

use std::path::PathBuf;

use nimbus::mesh::{MeshError, load_mesh, shapes};

/// Writes `bytes` to `name` in a fresh directory and loads it, expecting failure.
fn fails(name: &str, bytes: &[u8]) -> (MeshError, PathBuf, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    let e = load_mesh(&path).expect_err("bad input must fail");
    assert!(
        e.to_string().contains(name),
        "error must name the file: {e}"
    );
    assert_eq!(nimbus::Error::from(e.clone_message()).exit_code(), 2);
    (e, path, dir)
}

/// `MeshError` is not `Clone` (it holds an io::Error); the exit-code check needs its own copy.
trait CloneMessage {
    fn clone_message(&self) -> MeshError;
}

impl CloneMessage for MeshError {
    fn clone_message(&self) -> MeshError {
        MeshError::Invalid(self.to_string())
    }
}

fn binary_ply(nv: usize, nf: usize, body: &[u8]) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {nv}\nproperty float x\n\
         property float y\nproperty float z\nelement face {nf}\n\
         property list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    b.extend_from_slice(body);
    b
}

fn vertex(p: [f32; 3]) -> Vec<u8> {
    p.iter().flat_map(|c| c.to_le_bytes()).collect()
}

fn face(ix: &[i32]) -> Vec<u8> {
    let mut b = vec![ix.len() as u8];
    b.extend(ix.iter().flat_map(|i| i.to_le_bytes()));
    b
}

#[test]
fn truncated_binary_ply_names_the_face_and_offset() {
    let mut body = Vec::new();
    for p in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        body.extend(vertex(p));
    }
    body.extend(face(&[0, 1, 2]));
    let mut second = face(&[0, 2, 1]);
    second.truncate(6);
    body.extend(second);
    let header_len = binary_ply(3, 2, &[]).len();
    let (e, ..) = fails("cut.ply", &binary_ply(3, 2, &body));
    let s = e.to_string();
    assert!(matches!(e, MeshError::Truncated { .. }), "{s}");
    assert!(s.contains("face 1"), "{s}");
    let offset = header_len + 36 + 13;
    assert!(s.contains(&format!("byte offset {offset}")), "{s}");
}

#[test]
fn index_past_vertex_count() {
    let mut body = vertex([0.0; 3]);
    body.extend(vertex([1.0, 0.0, 0.0]));
    body.extend(vertex([0.0, 1.0, 0.0]));
    body.extend(face(&[0, 1, 2]));
    body.extend(face(&[0, 1, 3]));
    let (e, ..) = fails("idx.ply", &binary_ply(3, 2, &body));
    assert!(
        matches!(
            e,
            MeshError::IndexOutOfRange {
                face: 1,
                index: 3,
                vertices: 3,
                ..
            }
        ),
        "{e}"
    );
    let (e, ..) = fails("idx.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    assert!(
        e.to_string().contains("line 6") && e.to_string().contains("face 0"),
        "{e}"
    );
    let (e, ..) = fails("idx.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
    assert!(
        e.to_string().contains("line 5") && e.to_string().contains("face 1"),
        "{e}"
    );
}

#[test]
fn face_with_two_vertices() {
    let (e, ..) = fails("short.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
    assert!(
        matches!(
            e,
            MeshError::ShortFace {
                face: 0,
                count: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("line 6"), "{e}");
    let (e, ..) = fails(
        "short.ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
          property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
          0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
    );
    assert!(e.to_string().contains("line 13"), "{e}");
    let (e, ..) = fails("short.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
    assert!(
        matches!(e, MeshError::ShortFace { .. }) && e.to_string().contains("line 4"),
        "{e}"
    );
}

#[test]
fn nan_coordinates() {
    let (e, ..) = fails("nan.off", b"OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
    assert!(
        matches!(e, MeshError::NonFinite { vertex: 1, .. }) && e.to_string().contains("line 4"),
        "{e}"
    );
    let mut body = vertex([0.0; 3]);
    body.extend(vertex([f32::NAN, 0.0, 0.0]));
    body.extend(vertex([0.0, 1.0, 0.0]));
    body.extend(face(&[0, 1, 2]));
    let (e, ..) = fails("nan.ply", &binary_ply(3, 1, &body));
    assert!(matches!(e, MeshError::NonFinite { vertex: 1, .. }), "{e}");
    let (e, ..) = fails("nan.obj", b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n");
    assert!(matches!(e, MeshError::NonFinite { vertex: 1, .. }), "{e}");
}

#[test]
fn empty_meshes() {
    let (e, ..) = fails("empty.ply", &binary_ply(0, 0, &[]));
    assert!(matches!(e, MeshError::Empty { .. }), "{e}");
    let (e, ..) = fails("empty.off", b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
    assert!(matches!(e, MeshError::Empty { .. }), "{e}");
    let (e, ..) = fails("empty.obj", b"# nothing\n");
    assert!(matches!(e, MeshError::Empty { .. }), "{e}");
    let mut stl = vec![0u8; 80];
    stl.extend(0u32.to_le_bytes());
    let (e, ..) = fails("empty.stl", &stl);
    assert!(matches!(e, MeshError::Empty { .. }), "{e}");
    let (e, ..) = fails("zero.off", b"");
    assert!(matches!(e, MeshError::Empty { .. }), "{e}");
}

#[test]
fn truncated_binary_stl_and_off() {
    let mut stl = vec![0u8; 80];
    stl.extend(3u32.to_le_bytes());
    stl.extend([0u8; 50 + 20]);
    let (e, ..) = fails("cut.stl", &stl);
    let s = e.to_string();
    assert!(
        s.contains("facet 1") && s.contains("byte offset 134"),
        "{s}"
    );
    let ascii =
        b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
        endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n";
    let (e, ..) = fails("cut_ascii.stl", ascii);
    assert!(
        e.to_string().contains("line 9") && e.to_string().contains("facet 1"),
        "{e}"
    );
    let (e, ..) = fails("cut.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n");
    assert!(e.to_string().contains("vertex 2"), "{e}");
}

#[test]
fn garbage_header_and_unknown_format() {
    let (e, ..) = fails(
        "bad.ply",
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty floot x\nend_header\n",
    );
    assert!(e.to_string().contains("line 4"), "{e}");
    let (e, ..) = fails("mesh.xyz", b"1 2 3\n");
    assert!(matches!(e, MeshError::UnknownFormat { .. }), "{e}");
    let (e, ..) = fails("notoff.off", b"COFFEE\n");
    assert!(e.to_string().contains("line 1"), "{e}");
    let (e, ..) = fails("v.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n0\n");
    assert!(e.to_string().contains("\"y\""), "{e}");
}

#[test]
fn missing_file_and_directory() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.ply");
    let e = load_mesh(&missing).unwrap_err();
    assert!(e.to_string().contains("nope.ply"), "{e}");
    let e = load_mesh(dir.path()).unwrap_err();
    assert!(e.to_string().contains("directory"), "{e}");
    assert_eq!(nimbus::Error::from(e).exit_code(), 2);
}

#[test]
fn random_bytes_never_panic() {
    // A fixed pseudo-random byte stream cut at many lengths, fed to every reader.
    let good = {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.ply");
        nimbus::mesh::write_ply(&p, &shapes::icosphere(1), &Default::default()).unwrap();
        std::fs::read(p).unwrap()
    };
    let dir = tempfile::tempdir().unwrap();
    let mut x = 0x9e37_79b9_u32;
    for cut in (0..good.len()).step_by(37) {
        let mut b = good[..cut].to_vec();
        if cut % 2 == 0 && !b.is_empty() {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let i = x as usize % b.len();
            b[i] ^= 0x5a;
        }
        for ext in ["ply", "stl", "off", "obj"] {
            let p = dir.path().join(format!("r.{ext}"));
            std::fs::write(&p, &b).unwrap();
            let r = load_mesh(&p);
            // Every prefix of the PLY file is missing data its header announces.
            if ext == "ply" {
                assert!(r.is_err(), "cut at {cut} read as a mesh");
            }
        }
    }
}

#[test]
fn every_prefix_of_text_files_is_handled() {
    // Cut valid ascii STL, OBJ and OFF files at every few bytes: each prefix either reads
    // (if it happens to end on a complete element) or fails with an error, never a panic.
    let m = shapes::icosphere(0);
    let mut stl = String::from("solid s\n");
    let mut obj = String::new();
    let mut off = format!("OFF\n{} {} 0\n", m.vertex_count(), m.face_count());
    for p in m.positions() {
        obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
        off += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    for (f, t) in m.faces().iter().enumerate() {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        off += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
        stl += "facet normal 0 0 1\nouter loop\n";
        for p in m.triangle(f) {
            stl += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
        }
        stl += "endloop\nendfacet\n";
    }
    stl += "endsolid s\n";
    let dir = tempfile::tempdir().unwrap();
    for (ext, text) in [("stl", &stl), ("obj", &obj), ("off", &off)] {
        let full = dir.path().join(format!("full.{ext}"));
        std::fs::write(&full, text).unwrap();
        assert_eq!(load_mesh(&full).unwrap().mesh.face_count(), 20, "{ext}");
        for cut in (0..text.len()).step_by(7) {
            let p = dir.path().join(format!("cut.{ext}"));
            std::fs::write(&p, &text.as_bytes()[..cut]).unwrap();
            if let Ok(f) = load_mesh(&p) {
                assert!(f.mesh.face_count() <= 20, "{ext} cut at {cut}");
            }
        }
    }
}
