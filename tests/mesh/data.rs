//! The shared real meshes, checked against the facts their READMEs state
//! (`$NIMBUS_DATA/teeth/README.md`, `$NIMBUS_DATA/psb/README.md`).

use nimbus::mesh::{
    MeshInfo, Orientation, Topology, face_areas, face_centroids, face_normals, load_mesh, read_seg,
};

use super::data_dir;

/// One row of the teeth README's property table.
struct Tooth {
    file: &'static str,
    vertices: usize,
    faces: usize,
    edges: usize,
    boundary_edges: usize,
    area: f64,
    bbox_min: [f64; 3],
    bbox_max: [f64; 3],
    slivers: usize,
    /// Edge length min / mean / max.
    edge: [f64; 3],
}

// hills spans x up to 2π; the README prints it rounded, which clippy mistakes for a bad TAU.
#[allow(clippy::approx_constant)]
const TEETH: [Tooth; 3] = [
    Tooth {
        file: "molar-chlorocebus.ply",
        vertices: 5054,
        faces: 9999,
        edges: 15052,
        boundary_edges: 107,
        area: 69.54,
        bbox_min: [0.117, 0.131, 0.095],
        bbox_max: [5.952, 4.641, 4.566],
        slivers: 0,
        edge: [0.073, 0.128, 0.267],
    },
    Tooth {
        file: "ex_tooth1.ply",
        vertices: 5118,
        faces: 10000,
        edges: 15117,
        boundary_edges: 234,
        area: 118.68,
        bbox_min: [4.837, 2.750, 85.404],
        bbox_max: [11.395, 11.271, 89.858],
        slivers: 13,
        edge: [0.0011, 0.175, 0.518],
    },
    Tooth {
        file: "hills.ply",
        vertices: 14097,
        faces: 27720,
        edges: 41816,
        boundary_edges: 472,
        area: 1002.6,
        bbox_min: [-18.85, -1.571, -6.004],
        bbox_max: [6.283, 20.420, 5.992],
        slivers: 0,
        edge: [0.175, 0.328, 0.664],
    },
];

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn teeth_match_their_readme() {
    let Some(dir) = data_dir("teeth") else { return };
    for t in &TEETH {
        let f = load_mesh(&dir.join(t.file)).unwrap();
        let topo = Topology::new(&f.mesh);
        let i = MeshInfo::new(&f.mesh, &topo, f.polygons, f.triangulated);
        let name = t.file;
        assert_eq!(
            (i.vertices, i.faces, i.edges),
            (t.vertices, t.faces, t.edges),
            "{name}"
        );
        assert_eq!(
            i.triangulated_polygons, 0,
            "{name}: every face is a triangle"
        );
        assert!(!i.closed, "{name}");
        assert_eq!(
            (i.boundary_edges, i.boundary_loops),
            (t.boundary_edges, 1),
            "{name}"
        );
        assert_eq!(topo.boundary_loops()[0].len(), t.boundary_edges, "{name}");
        assert_eq!(
            (i.non_manifold_edges, i.non_manifold_vertices),
            (0, 0),
            "{name}"
        );
        assert_eq!(i.orientation, Orientation::Consistent, "{name}");
        assert_eq!(i.components, 1, "{name}");
        assert_eq!((i.duplicate_faces, i.degenerate_faces), (0, 0), "{name}");
        assert_eq!(i.unreferenced_vertices, 0, "{name}");
        assert_eq!(i.duplicate_vertices, 0, "{name}");
        assert_eq!(i.sliver_faces, t.slivers, "{name}");
        if name == "molar-chlorocebus.ply" {
            assert!(i.min_angle >= 23.0, "remeshed: every angle is at least 23°");
        }
        let got = [i.edge_length.min, i.edge_length.mean, i.edge_length.max];
        for k in 0..3 {
            // The README gives 2 to 3 significant figures.
            let tol = if t.edge[k] < 0.01 { 1e-4 } else { 1e-3 };
            assert!(
                (got[k] - t.edge[k]).abs() <= tol,
                "{name}: edge lengths {got:?}"
            );
        }
        assert_eq!(i.euler_characteristic, 1, "{name}: a disc");
        // The README rounds areas to 4 significant figures and the box to 3 decimals.
        assert!(
            (i.area - t.area).abs() / t.area < 1e-3,
            "{name}: area {}",
            i.area
        );
        for k in 0..3 {
            assert!(
                (i.bbox.min[k] - t.bbox_min[k]).abs() < 2e-3,
                "{name}: min {:?}",
                i.bbox.min
            );
            assert!(
                (i.bbox.max[k] - t.bbox_max[k]).abs() < 2e-3,
                "{name}: max {:?}",
                i.bbox.max
            );
        }
        assert_eq!(
            i.faces_to_flip, 0,
            "{name}: already consistent, nothing to flip"
        );
        // Winding: the caps' normals point outward, away from the box centre on average;
        // the README says hills' point to −z.
        let (n, c, a) = (
            face_normals(&f.mesh),
            face_centroids(&f.mesh),
            face_areas(&f.mesh),
        );
        let center = f.mesh.bounds().center();
        let outward: f64 = (0..n.len()).map(|k| n[k].dot(c[k] - center) * a[k]).sum();
        let mean_z: f64 = (0..n.len()).map(|k| n[k].z * a[k]).sum();
        if name == "hills.ply" {
            assert!(mean_z < 0.0, "{name}: normals should point -z");
        } else {
            assert!(outward > 0.0, "{name}: normals should point outward");
        }
    }
}

/// The PSB README's table: mesh id, faces, number of human segmentations.
const PSB: [(u32, usize, usize); 19] = [
    (1, 9408, 16),
    (21, 30396, 15),
    (41, 14028, 12),
    (61, 10796, 14),
    (81, 12736, 12),
    (101, 16998, 15),
    (121, 11888, 9),
    (141, 27848, 14),
    (161, 27648, 14),
    (181, 14480, 13),
    (201, 8970, 13),
    (221, 14238, 11),
    (241, 6952, 12),
    (281, 50542, 6),
    (301, 18500, 10),
    (321, 29986, 11),
    (341, 3322, 14),
    (361, 29734, 10),
    (381, 13872, 13),
];

#[test]
#[cfg_attr(
    not(nimbus_data),
    ignore = "needs the shared test data: set NIMBUS_DATA (README, Test data)"
)]
fn psb_meshes_are_closed_manifold_oriented_and_connected() {
    let Some(dir) = data_dir("psb") else { return };
    for &(id, faces, segs) in &PSB {
        let path = dir.join(format!("off/{id}.off"));
        let f = load_mesh(&path).unwrap();
        let topo = Topology::new(&f.mesh);
        let i = MeshInfo::new(&f.mesh, &topo, f.polygons, f.triangulated);
        assert_eq!(i.faces, faces, "{id}");
        assert!(i.closed, "{id}");
        assert_eq!(i.edges * 2, i.faces * 3, "{id}: closed, so E = 3F/2");
        assert_eq!((i.non_manifold_edges, i.components), (0, 1), "{id}");
        assert_eq!(i.orientation, Orientation::Consistent, "{id}");
        // The third count on the OFF header line is the edge count.
        let header = std::fs::read_to_string(&path).unwrap();
        let counts: Vec<usize> = header
            .lines()
            .nth(1)
            .unwrap()
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        assert_eq!((counts[0], counts[2]), (i.vertices, i.edges), "{id}");
        let seg_dir = dir.join(format!("seg/{id}"));
        let n = std::fs::read_dir(&seg_dir).unwrap().count();
        assert_eq!(n, segs, "{id}: human segmentations");
        for k in 0..segs {
            let labels = read_seg(&seg_dir.join(format!("{id}_{k}.seg")), faces).unwrap();
            assert_eq!(labels.len(), faces);
        }
    }
}
