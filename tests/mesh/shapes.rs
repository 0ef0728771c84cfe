//! Topology, orientation and the dual graph on shapes whose answers are known.

use glam::DVec3;
use nimbus::mesh::{DualGraph, Mesh, MeshInfo, Orientation, Topology, orient, shapes};

fn info(m: &Mesh) -> MeshInfo {
    MeshInfo::new(m, &Topology::new(m), m.face_count(), 0)
}

#[test]
fn tetrahedron_is_the_smallest_closed_mesh() {
    let m = shapes::tetrahedron();
    let i = info(&m);
    assert_eq!((i.vertices, i.faces, i.edges), (4, 4, 6));
    assert!(i.closed);
    assert_eq!(
        (i.boundary_loops, i.components, i.non_manifold_edges),
        (0, 1, 0)
    );
    assert_eq!(i.orientation, Orientation::Consistent);
    assert_eq!(i.euler_characteristic, 2);
    // Regular tetrahedron with edge 2√2: area = √3·a² = 8√3.
    assert!((i.area - 8.0 * 3f64.sqrt()).abs() < 1e-12);
    let t = Topology::new(&m);
    // The paper's M = 3N/2 pairs of adjacent faces for a closed mesh.
    assert_eq!(t.adjacent_face_pairs().count(), 3 * m.face_count() / 2);
    assert!(
        orient::analyze(&m, &t).flip.iter().all(|&f| !f),
        "outward already"
    );
}

#[test]
fn cube_counts_and_area() {
    let m = shapes::cube();
    let i = info(&m);
    assert_eq!((i.vertices, i.faces, i.edges), (8, 12, 18));
    assert!(i.closed);
    assert_eq!(i.orientation, Orientation::Consistent);
    assert!((i.area - 6.0).abs() < 1e-12);
    assert_eq!(i.bbox.size(), DVec3::ONE);
    let t = Topology::new(&m);
    for f in 0..12 {
        assert_eq!(t.face_neighbors(f).len(), 3);
    }
}

#[test]
fn icosphere_counts_follow_subdivision() {
    for n in 0..4 {
        let m = shapes::icosphere(n);
        let i = info(&m);
        let k = 4usize.pow(n);
        assert_eq!((i.faces, i.vertices, i.edges), (20 * k, 10 * k + 2, 30 * k));
        assert!(i.closed);
        assert_eq!(i.euler_characteristic, 2);
        assert_eq!(i.orientation, Orientation::Consistent);
        assert_eq!(
            i.duplicate_faces + i.degenerate_faces + i.non_manifold_vertices,
            0
        );
        // Outward already: the repair flips nothing.
        assert_eq!(i.faces_to_flip, 0, "subdivision {n}");
    }
    // The area converges to the sphere's from below.
    let a = info(&shapes::icosphere(4)).area;
    assert!(a < 4.0 * std::f64::consts::PI && a > 0.99 * 4.0 * std::f64::consts::PI);
}

#[test]
fn open_grid_has_one_boundary_loop() {
    let (nx, ny) = (5u32, 3u32);
    let m = shapes::grid(nx, ny, |_, _| 0.0);
    let t = Topology::new(&m);
    let i = info(&m);
    assert_eq!(i.vertices, 24);
    assert_eq!(i.faces, 30);
    // Edges: horizontal nx(ny+1) + vertical (nx+1)ny + one diagonal per cell.
    assert_eq!(i.edges, (nx * (ny + 1) + (nx + 1) * ny + nx * ny) as usize);
    assert!(!i.closed);
    assert_eq!(i.boundary_loops, 1);
    assert_eq!(i.boundary_edges, (2 * (nx + ny)) as usize);
    assert_eq!(t.boundary_loops()[0].len(), (2 * (nx + ny)) as usize);
    assert_eq!(i.euler_characteristic, 1);
    assert!((i.area - 15.0).abs() < 1e-12);
    assert_eq!(i.orientation, Orientation::Consistent);
}

#[test]
fn two_grids_are_two_components_with_two_loops() {
    let a = shapes::grid(2, 2, |_, _| 0.0);
    let mut p = a.positions().to_vec();
    let n = p.len() as u32;
    p.extend(
        a.positions()
            .iter()
            .map(|q| *q + DVec3::new(10.0, 0.0, 0.0)),
    );
    let mut f = a.faces().to_vec();
    f.extend(a.faces().iter().map(|t| t.map(|v| v + n)));
    let m = Mesh::new(p, f).unwrap();
    let i = info(&m);
    assert_eq!((i.components, i.boundary_loops), (2, 2));
    let comps = Topology::new(&m).face_components().to_vec();
    assert!(comps[..8].iter().all(|&c| c == 0) && comps[8..].iter().all(|&c| c == 1));
}

/// Three triangles sharing the edge 0–1, like pages of a book.
fn book() -> Mesh {
    let p = vec![
        DVec3::ZERO,
        DVec3::X,
        DVec3::new(0.5, 1.0, 0.0),
        DVec3::new(0.5, -1.0, 0.0),
        DVec3::new(0.5, 0.0, 1.0),
    ];
    Mesh::new(p, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap()
}

#[test]
fn non_manifold_edge_is_found() {
    let m = book();
    let t = Topology::new(&m);
    assert_eq!(t.non_manifold_edges().len(), 1);
    let e = t.non_manifold_edges()[0] as usize;
    assert_eq!(t.edges()[e], [0, 1]);
    assert_eq!(t.edge_faces(e).len(), 3);
    // Every face is adjacent to both others across the shared edge.
    for f in 0..3 {
        assert_eq!(t.face_neighbors(f).len(), 2);
    }
    let i = info(&m);
    assert!(!i.closed);
    assert_eq!(i.components, 1);
    assert_eq!(i.edges, 7);
}

#[test]
fn bowtie_vertex_is_non_manifold() {
    // Two triangles touching only at vertex 0.
    let p = vec![
        DVec3::ZERO,
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(-1.0, 0.0, 0.0),
        DVec3::new(-1.0, -1.0, 0.0),
    ];
    let m = Mesh::new(p, vec![[0, 1, 2], [0, 3, 4]]).unwrap();
    let t = Topology::new(&m);
    assert_eq!(t.non_manifold_vertices(), &[0]);
    assert_eq!(t.component_count(), 2);
    assert_eq!(t.boundary_loops().len(), 2);
}

#[test]
fn flipped_faces_are_detected_and_repaired() {
    let m = shapes::icosphere(2);
    let flip: Vec<bool> = (0..m.face_count()).map(|f| f % 7 == 3).collect();
    let flipped_count = flip.iter().filter(|&&f| f).count();
    let bad = m.with_flipped(&flip);
    let t = Topology::new(&bad);
    let report = orient::analyze(&bad, &t);
    assert!(!report.is_consistent());
    assert!(report.orientable.iter().all(|&o| o));
    // Closed component: the repair restores outward normals, i.e. flips exactly those faces.
    assert_eq!(report.flip, flip);
    assert_eq!(report.flipped_faces(), flipped_count);
    let (fixed, _) = orient::reorient(&bad, &t);
    assert_eq!(fixed.faces(), m.faces());
    assert_eq!(info(&bad).orientation, Orientation::Inconsistent);
}

#[test]
fn open_mesh_repair_keeps_the_majority() {
    let m = shapes::grid(4, 4, |_, _| 0.0);
    let flip: Vec<bool> = (0..m.face_count()).map(|f| f < 5).collect();
    let bad = m.with_flipped(&flip);
    let report = orient::analyze(&bad, &Topology::new(&bad));
    assert_eq!(report.flip, flip);
}

#[test]
fn mobius_strip_is_not_orientable() {
    // A strip of 5 quads (10 triangles) whose ends are joined with a half twist.
    let n = 5u32;
    let mut p = Vec::new();
    for i in 0..n {
        let a = f64::from(i) / f64::from(n) * std::f64::consts::TAU;
        let w = a / 2.0;
        for s in [-0.3, 0.3] {
            let r = 1.0 + s * w.cos();
            p.push(DVec3::new(r * a.cos(), r * a.sin(), s * w.sin()));
        }
    }
    let mut f = Vec::new();
    for i in 0..n {
        let (a, b) = (2 * i, 2 * i + 1);
        // The last quad joins the end to the start swapped: the half twist.
        let (c, d) = if i + 1 == n {
            (1, 0)
        } else {
            (2 * i + 2, 2 * i + 3)
        };
        f.push([a, c, d]);
        f.push([a, d, b]);
    }
    let m = Mesh::new(p, f).unwrap();
    let t = Topology::new(&m);
    let report = orient::analyze(&m, &t);
    assert_eq!(report.orientable, vec![false]);
    assert_eq!(info(&m).orientation, Orientation::NonOrientable);
    assert_eq!(
        t.boundary_loops().len(),
        1,
        "a Möbius strip has one boundary"
    );
}

#[test]
fn degenerate_and_duplicate_faces_are_counted() {
    let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(2.0, 0.0, 0.0)];
    let faces = vec![[0, 1, 2], [2, 1, 0], [0, 1, 3], [1, 1, 2]];
    let m = Mesh::new(p, faces).unwrap();
    let t = Topology::new(&m);
    // [0,1,3] is collinear, [1,1,2] repeats a vertex.
    assert_eq!(t.degenerate_faces(), &[2, 3]);
    assert_eq!(t.duplicate_faces(), &[1]);
}

#[test]
fn dual_graph_distances_are_centroid_distances() {
    let m = shapes::grid(3, 1, |_, _| 0.0);
    let t = Topology::new(&m);
    let d = DualGraph::new(&m, &t);
    assert_eq!(d.node_count(), 6);
    assert_eq!(d.edge_count(), t.adjacent_face_pairs().count());
    let c = nimbus::mesh::face_centroids(&m);
    for f in 0..6 {
        for (g, w) in d.neighbors(f) {
            assert!((w - c[f].distance(c[g as usize])).abs() < 1e-15);
        }
    }
    let dist = d.distances_from(&[0]);
    assert_eq!(dist[0], 0.0);
    // Along a strip the path is a chain of neighbour hops, so it is at least the straight line.
    for f in 1..6 {
        assert!(dist[f] >= c[0].distance(c[f]) - 1e-12 && dist[f].is_finite());
    }
}

#[test]
fn faces_sharing_several_edges_get_one_dual_edge() {
    // The same triangle twice, wound both ways: they share all three edges.
    let m = Mesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::Y],
        vec![[0, 1, 2], [0, 2, 1]],
    )
    .unwrap();
    let t = Topology::new(&m);
    assert_eq!(t.face_neighbors(0), &[1, 1, 1]);
    let d = DualGraph::new(&m, &t);
    assert_eq!(d.edge_count(), 1);
    assert_eq!(d.neighbors(0).collect::<Vec<_>>(), vec![(1, 0.0)]);
}
