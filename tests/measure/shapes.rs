//! The measures on shapes whose answers are known.

use std::f64::consts::PI;

use glam::DVec3;
use nimbus::measure::{
    self, BoundaryDiscard, DneParams, MeasureName, Params, PatchRule, SizeRule, Surface,
};
use nimbus::mesh::shapes::{grid, icosphere};
use nimbus::mesh::{Mesh, Topology};

/// The faces of `mesh` whose corners all pass `keep`, with the unused vertices dropped.
fn sub_mesh(mesh: &Mesh, keep: impl Fn(DVec3) -> bool) -> Mesh {
    let mut index = vec![u32::MAX; mesh.vertex_count()];
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for f in mesh.faces() {
        if f.iter().all(|&v| keep(mesh.positions()[v as usize])) {
            faces.push(f.map(|v| {
                if index[v as usize] == u32::MAX {
                    index[v as usize] = positions.len() as u32;
                    positions.push(mesh.positions()[v as usize]);
                }
                index[v as usize]
            }));
        }
    }
    Mesh::new(positions, faces).unwrap()
}

fn all_faces_dne() -> DneParams {
    DneParams {
        outliers: 0.0,
        boundary: BoundaryDiscard::None,
        ..Default::default()
    }
}

#[test]
fn dne_of_a_plane_is_zero() {
    for mesh in [
        grid(12, 9, |_, _| 0.0),
        grid(12, 9, |x, y| 0.3 * x - 0.2 * y),
    ] {
        let t = Topology::new(&mesh);
        let s = Surface::new(&mesh, &t, SizeRule::Molar);
        let d = measure::dne::dne(&s, &DneParams::default())
            .unwrap()
            .summary;
        assert!(d.total.abs() < 1e-12, "{d:?}");
        // Both triangles of every rim cell touch the rim.
        assert_eq!(d.boundary_faces, 2 * (2 * (12 + 9) - 4));
        // Without the boundary discard, molaR's zero normal at the two grid corners that
        // only one face uses puts energy into those faces; the corrected variant does not.
        let quirk = measure::dne::dne(&s, &all_faces_dne()).unwrap().summary;
        assert!(quirk.total > 1.0, "{quirk:?}");
        let fixed = DneParams {
            lone_normal: measure::LoneVertexNormal::Face,
            ..all_faces_dne()
        };
        let fixed = measure::dne::dne(&s, &fixed).unwrap().summary;
        assert!(fixed.total.abs() < 1e-12, "{fixed:?}");
    }
}

#[test]
fn dne_of_a_sphere_patch_converges_to_twice_its_area_over_r_squared() {
    // On a sphere of radius R both principal curvatures are 1/R: the energy density is 2/R².
    let r = 3.0;
    let mut errors = Vec::new();
    for level in [3, 4, 5] {
        let sphere = icosphere(level);
        let scaled: Vec<DVec3> = sphere.positions().iter().map(|p| *p * r).collect();
        let sphere = Mesh::new(scaled, sphere.faces().to_vec()).unwrap();
        let cap = sub_mesh(&sphere, |p| p.z > 0.4 * r);
        let t = Topology::new(&cap);
        let s = Surface::new(&cap, &t, SizeRule::Molar);
        // The rim's one-sided vertex normals are discarded, as molaR does by default.
        let interior = DneParams {
            outliers: 0.0,
            ..Default::default()
        };
        let d = measure::dne::dne(&s, &interior).unwrap().summary;
        let kept: f64 = (0..cap.face_count())
            .filter(|&f| !s.discarded(BoundaryDiscard::Vertex, f))
            .map(|f| s.areas()[f])
            .sum();
        let exact = 2.0 * kept / (r * r);
        errors.push(((d.total - exact) / exact).abs());
        // Outward normals on a sphere diverge: the whole cap is convex.
        assert!(d.concave.abs() < 1e-9 * d.total, "{d:?}");
    }
    assert!(errors[2] < errors[1] && errors[1] < errors[0], "{errors:?}");
    assert!(errors[2] < 0.01, "{errors:?}");
}

/// An open 8-sided pyramid whose side normals point at the OPC bin centres, each side split
/// into 4 triangles (midpoint subdivision).
fn pyramid() -> Mesh {
    let apex = DVec3::new(0.0, 0.0, 1.0);
    let corner = |k: i32| {
        let a = -PI + f64::from(k) * PI / 4.0;
        DVec3::new(a.cos(), a.sin(), 0.0)
    };
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for k in 0..8 {
        let (a, b, c) = (corner(k), corner(k + 1), apex);
        let base = positions.len() as u32;
        positions.extend([a, b, c, (a + b) / 2.0, (b + c) / 2.0, (c + a) / 2.0]);
        let [pa, pb, pc, ab, bc, ca] = [0, 1, 2, 3, 4, 5].map(|i| base + i);
        faces.extend([[pa, ab, ca], [ab, pb, bc], [ca, bc, pc], [ab, bc, ca]]);
    }
    Mesh::new(positions, faces).unwrap()
}

#[test]
fn opc_of_the_eight_sided_pyramid_is_one_patch_per_bin() {
    let mesh = pyramid();
    let t = Topology::new(&mesh);
    let s = Surface::new(&mesh, &t, SizeRule::Molar);
    let o = measure::opc::opc(&s, 0.0, &PatchRule::default()).unwrap();
    assert_eq!(o.summary.patches, 8);
    assert_eq!(o.summary.per_bin, [1; 8]);
    // Each bin's faces are the 4 triangles of one side.
    for (f, &b) in o.bin.iter().enumerate() {
        assert_eq!(usize::from(b), f / 4, "face {f}");
    }
    let five = PatchRule {
        min_faces: 5,
        min_area: 0.0,
    };
    assert_eq!(
        measure::opc::opc(&s, 0.0, &five).unwrap().summary.patches,
        0
    );
    // A side is 1/8 of the area: counted above 0.12 of the total, not above 0.13.
    let area = |min_area| PatchRule {
        min_faces: 3,
        min_area,
    };
    assert_eq!(
        measure::opc::opc(&s, 0.0, &area(0.12))
            .unwrap()
            .summary
            .patches,
        8
    );
    assert_eq!(
        measure::opc::opc(&s, 0.0, &area(0.13))
            .unwrap()
            .summary
            .patches,
        0
    );
    // Rotating by less than half a bin keeps every side in its bin.
    let r = measure::opc::opcr(&s, 4, 5.0, &PatchRule::default()).unwrap();
    assert_eq!(r.runs, vec![8; 4]);
    assert_eq!(r.mean, 8.0);
}

/// A flat disc of `rings` rings around an off-centre point, each ring turned by an irrational
/// angle so that no two points share an x or y coordinate.
fn disc(rings: u32) -> Mesh {
    let centre = DVec3::new(2.5, -1.25, 0.7);
    let mut positions = vec![centre];
    let mut faces = Vec::new();
    let per_ring = |r: u32| 6 * r;
    let index = |r: u32, i: u32| -> u32 {
        if r == 0 {
            0
        } else {
            1 + 3 * r * (r - 1) + i % per_ring(r)
        }
    };
    for r in 1..=rings {
        let turn = f64::from(r) * 0.618_033_988_7;
        for i in 0..per_ring(r) {
            let a = 2.0 * PI * (f64::from(i) + turn) / f64::from(per_ring(r));
            positions.push(centre + f64::from(r) * DVec3::new(a.cos(), a.sin(), 0.0));
        }
    }
    // Join each ring to the one inside it by walking both around by angle.
    for r in 1..=rings {
        let (n_out, n_in) = (per_ring(r), per_ring(r - 1).max(1));
        let (mut i, mut j) = (0u32, 0u32);
        let angle = |ring: u32, k: u32| {
            if ring == 0 {
                return f64::from(k);
            }
            (f64::from(k) + f64::from(ring) * 0.618_033_988_7) / f64::from(per_ring(ring))
        };
        while i < n_out || (r > 1 && j < n_in) {
            let advance_outer =
                r == 1 || j >= n_in || (i < n_out && angle(r, i + 1) < angle(r - 1, j + 1));
            if advance_outer {
                faces.push([index(r - 1, j), index(r, i), index(r, i + 1)]);
                i += 1;
            } else {
                faces.push([index(r - 1, j), index(r, i), index(r - 1, j + 1)]);
                j += 1;
            }
        }
    }
    Mesh::new(positions, faces).unwrap()
}

#[test]
fn rfi_of_a_flat_disc_is_zero() {
    let mesh = disc(6);
    let t = Topology::new(&mesh);
    assert_eq!(t.boundary_loops().len(), 1);
    assert!(t.non_manifold_edges().is_empty());
    let s = Surface::new(&mesh, &t, SizeRule::Molar);
    // A disc of radius 6 is convex: with a large enough alpha the footprint is its outline.
    let r = measure::rfi::rfi(&s, 1000.0).unwrap().summary;
    assert!(r.rfi.abs() < 1e-12, "{r:?}");
    assert!((r.area_2d - r.area_3d).abs() < 1e-9 * r.area_3d);
    // Tilting the disc by 60° doubles the area over the same-shaped footprint: RFI = ln(2)/2.
    let tilt = glam::DQuat::from_rotation_x(PI / 3.0);
    let tilted: Vec<DVec3> = mesh.positions().iter().map(|p| tilt * *p).collect();
    let tilted = Mesh::new(tilted, mesh.faces().to_vec()).unwrap();
    let t = Topology::new(&tilted);
    let s = Surface::new(&tilted, &t, SizeRule::Molar);
    let r = measure::rfi::rfi(&s, 1000.0).unwrap().summary;
    assert!((r.rfi - 0.5 * 2f64.ln()).abs() < 1e-9, "{r:?}");
}

#[test]
fn a_closed_mesh_has_dne_but_no_footprint() {
    let mesh = icosphere(2);
    let t = Topology::new(&mesh);
    let s = Surface::new(&mesh, &t, SizeRule::Molar);
    let params = Params {
        boundary: BoundaryDiscard::None,
        ..Params::default()
    };
    let m = measure::measure(&s, &params, &MeasureName::ALL);
    let dne = m.dne.unwrap().value().cloned().unwrap();
    assert!(dne.total > 0.0);
    let rfi = m.rfi.unwrap();
    assert!(rfi.value().is_none());
    let json = serde_json::to_string(&rfi).unwrap();
    assert!(json.contains("closed surface"), "{json}");
    assert!(m.opc.unwrap().value().is_some());
}

#[test]
fn slope_of_a_tilted_plane_is_its_angle() {
    // z = x·tan(30.2°): molaR rounds each face to 30°, the exact variant keeps 30.2°.
    let tan = 30.2f64.to_radians().tan();
    let mesh = grid(4, 4, |x, _| x * tan);
    let t = Topology::new(&mesh);
    let s = Surface::new(&mesh, &t, SizeRule::Molar);
    let rounded = measure::slope::slope(&s, measure::SlopeRounding::Degrees).unwrap();
    assert!((rounded.summary.mean - 30.0).abs() < 1e-9);
    let exact = measure::slope::slope(&s, measure::SlopeRounding::Exact).unwrap();
    assert!((exact.summary.mean - 30.2).abs() < 1e-9);
}

#[test]
fn arc_of_a_plane_is_zero_and_of_a_sphere_cap_positive() {
    let plane = grid(8, 8, |x, y| 0.1 * x + 0.05 * y);
    let t = Topology::new(&plane);
    let s = Surface::new(&plane, &t, SizeRule::Molar);
    let a = measure::arc::arc(&s, BoundaryDiscard::Vertex, (0.01, 0.99)).summary;
    assert!(a.mean.abs() < 1e-9, "{a:?}");
    let sphere = icosphere(4);
    let cap = sub_mesh(&sphere, |p| p.z > 0.0);
    let t = Topology::new(&cap);
    let s = Surface::new(&cap, &t, SizeRule::Molar);
    let a = measure::arc::arc(&s, BoundaryDiscard::Vertex, (0.0, 1.0)).summary;
    // Every interior face carries H = 1/R times sqrt(area); the discarded rim brings zeros.
    let h = (s.area() * s.scale() * s.scale()).sqrt() / (s.scale() * 2.4481);
    assert!(
        a.positive > 0.5 * h && a.positive < h * 1.01,
        "{a:?} vs {h}"
    );
    assert!(a.negative.is_nan(), "{a:?}");
}
