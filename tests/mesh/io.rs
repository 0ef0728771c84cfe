//! Readers and writers: every format and encoding round-trips a known mesh.

use std::path::{Path, PathBuf};

use nimbus::mesh::{
    Mesh, MeshFormat, PlyEncoding, PlyWriteOptions, Topology, load_mesh, read_seg, shapes,
    write_ply, write_seg,
};

fn tmp(dir: &tempfile::TempDir, name: &str) -> PathBuf {
    dir.path().join(name)
}

/// Positions as f32, the precision the PLY writer stores.
fn as_f32(m: &Mesh) -> Vec<[f32; 3]> {
    m.positions()
        .iter()
        .map(|p| p.as_vec3().to_array())
        .collect()
}

#[test]
fn ply_round_trips_in_every_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let m = shapes::icosphere(1);
    let colors: Vec<[u8; 3]> = (0..m.face_count()).map(|f| [f as u8, 2, 3]).collect();
    for (name, encoding) in [
        ("a.ply", PlyEncoding::Ascii),
        ("le.ply", PlyEncoding::BinaryLittleEndian),
        ("be.ply", PlyEncoding::BinaryBigEndian),
    ] {
        for face_colors in [None, Some(&colors[..])] {
            let path = tmp(&dir, name);
            let opts = PlyWriteOptions {
                encoding,
                face_colors,
                unwelded: false,
            };
            write_ply(&path, &m, &opts).unwrap();
            let back = load_mesh(&path).unwrap();
            assert_eq!(back.format, MeshFormat::Ply);
            assert_eq!(back.mesh.faces(), m.faces(), "{name}");
            let got: Vec<[f32; 3]> = as_f32(&back.mesh);
            assert_eq!(got, as_f32(&m), "{name}");
        }
    }
}

#[test]
fn unwelded_ply_has_three_vertices_per_face_and_vertex_colours() {
    let dir = tempfile::tempdir().unwrap();
    let m = shapes::cube();
    let colors = vec![[200u8, 10, 10]; m.face_count()];
    let path = tmp(&dir, "u.ply");
    let opts = PlyWriteOptions {
        encoding: PlyEncoding::Ascii,
        face_colors: Some(&colors),
        unwelded: true,
    };
    write_ply(&path, &m, &opts).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let header = &text[..text.find("end_header").unwrap()];
    let vertex_part =
        &header[header.find("element vertex").unwrap()..header.find("element face").unwrap()];
    assert!(vertex_part.contains("property uchar red"), "{header}");
    let back = load_mesh(&path).unwrap().mesh;
    assert_eq!(back.vertex_count(), 36);
    // Unwelded faces share no edges.
    assert_eq!(Topology::new(&back).component_count(), 12);
}

#[test]
fn ply_with_extra_elements_properties_and_polygons() {
    let dir = tempfile::tempdir().unwrap();
    let path = tmp(&dir, "extra.ply");
    let text = "ply\nformat ascii 1.0\ncomment a unit square and a triangle\n\
        element vertex 5\nproperty double x\nproperty double y\nproperty double z\n\
        property float confidence\n\
        element face 2\nproperty uchar flags\nproperty list uchar uint vertex_indices\n\
        property list uchar float texcoord\n\
        element edge 1\nproperty int vertex1\nproperty int vertex2\n\
        end_header\n\
        0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n2 0 0 0.5\n\
        7 4 0 1 2 3 2 0.5 0.5\n0 3 1 4 2 0\n\
        0 1\n";
    std::fs::write(&path, text).unwrap();
    let f = load_mesh(&path).unwrap();
    assert_eq!(f.polygons, 2);
    assert_eq!(f.triangulated, 1);
    assert_eq!(f.mesh.face_count(), 3);
    assert_eq!(f.mesh.faces(), &[[0, 1, 2], [0, 2, 3], [1, 4, 2]]);
}

#[test]
fn obj_quads_are_triangulated_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let path = tmp(&dir, "quads.obj");
    let mut text = String::from("# cube as quads\nmtllib missing.mtl\n");
    for i in 0..8 {
        text += &format!("v {} {} {}\n", i & 1, (i >> 1) & 1, (i >> 2) & 1);
    }
    for q in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        text += &format!("f {} {} {} {}\n", q[0], q[1], q[2], q[3]);
    }
    std::fs::write(&path, text).unwrap();
    let f = load_mesh(&path).unwrap();
    assert_eq!(f.format, MeshFormat::Obj);
    assert_eq!(
        (f.polygons, f.triangulated, f.mesh.face_count()),
        (6, 6, 12)
    );
    let t = Topology::new(&f.mesh);
    assert!(t.is_closed());
    assert_eq!(t.edge_count(), 18);
}

#[test]
fn obj_objects_are_merged_and_welded() {
    let dir = tempfile::tempdir().unwrap();
    let path = tmp(&dir, "two.obj");
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\no first\nf 1 2 3\no second\nf 1 3 4\n";
    std::fs::write(&path, text).unwrap();
    let m = load_mesh(&path).unwrap().mesh;
    assert_eq!((m.vertex_count(), m.face_count()), (4, 2));
    assert_eq!(Topology::new(&m).component_count(), 1);
}

/// Binary STL bytes for the triangles of `m`, corners unshared as STL stores them.
fn binary_stl(m: &Mesh) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend((m.face_count() as u32).to_le_bytes());
    for f in 0..m.face_count() {
        b.extend([0u8; 12]);
        for p in m.triangle(f) {
            for c in p.as_vec3().to_array() {
                b.extend(c.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

fn ascii_stl(m: &Mesh) -> String {
    let mut s = String::from("solid test\n");
    for f in 0..m.face_count() {
        s += "facet normal 0 0 0\nouter loop\n";
        for p in m.triangle(f) {
            s += &format!("vertex {} {} {}\n", p.x as f32, p.y as f32, p.z as f32);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid test\n"
}

#[test]
fn stl_both_encodings_are_welded_into_a_closed_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let m = shapes::icosphere(1);
    let bin = tmp(&dir, "b.stl");
    std::fs::write(&bin, binary_stl(&m)).unwrap();
    let asc = tmp(&dir, "a.STL");
    std::fs::write(&asc, ascii_stl(&m)).unwrap();
    for path in [bin, asc] {
        let f = load_mesh(&path).unwrap();
        assert_eq!(f.format, MeshFormat::Stl);
        assert_eq!(
            f.mesh.vertex_count(),
            m.vertex_count(),
            "{}",
            path.display()
        );
        let t = Topology::new(&f.mesh);
        assert!(t.is_closed());
        assert_eq!(t.edge_count(), 120);
    }
}

#[test]
fn off_with_comments_and_polygons() {
    let dir = tempfile::tempdir().unwrap();
    let path = tmp(&dir, "sq.off");
    std::fs::write(
        &path,
        "OFF\n# a square\n4 1 0\n\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 255 0 0\n",
    )
    .unwrap();
    let f = load_mesh(&path).unwrap();
    assert_eq!(f.format, MeshFormat::Off);
    assert_eq!((f.polygons, f.triangulated), (1, 1));
    assert_eq!(f.mesh.faces(), &[[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn format_is_sniffed_without_extension() {
    let dir = tempfile::tempdir().unwrap();
    let path = tmp(&dir, "noext");
    std::fs::write(&path, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
    assert_eq!(load_mesh(&path).unwrap().format, MeshFormat::Off);
}

#[test]
fn seg_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = tmp(&dir, "l.seg");
    let labels: Vec<u32> = (0..20).map(|i| i % 3).collect();
    write_seg(&path, &labels).unwrap();
    assert_eq!(read_seg(&path, 20).unwrap(), labels);
    let e = read_seg(&path, 21).unwrap_err();
    assert!(
        e.to_string().contains("20 labels") && e.to_string().contains("21 faces"),
        "{e}"
    );
    assert!(Path::new(&path).exists());
}

#[test]
fn face_colours_are_written_after_each_face() {
    let dir = tempfile::tempdir().unwrap();
    let m = shapes::tetrahedron();
    let colors = [[1u8, 2, 3], [4, 5, 6], [7, 8, 9], [10, 11, 12]];
    let path = tmp(&dir, "c.ply");
    let opts = PlyWriteOptions {
        encoding: PlyEncoding::Ascii,
        face_colors: Some(&colors),
        unwelded: false,
    };
    write_ply(&path, &m, &opts).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let body = &text[text.find("end_header\n").unwrap() + 11..];
    let faces: Vec<Vec<u32>> = body
        .lines()
        .skip(4)
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    for (f, line) in faces.iter().enumerate() {
        let t = m.faces()[f];
        assert_eq!(line[..4], [3, t[0], t[1], t[2]]);
        assert_eq!(line[4..], colors[f].map(u32::from));
    }
    let wrong = PlyWriteOptions {
        face_colors: Some(&colors[..2]),
        ..opts
    };
    assert_eq!(write_ply(&path, &m, &wrong).unwrap_err().exit_code(), 2);
}
