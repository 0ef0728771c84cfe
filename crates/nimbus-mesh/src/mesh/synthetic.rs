//! Generated meshes for the segmentation demos and benchmarks: a synthetic lower molar (an
//! open crown with four cusps, so the bundled scene runs without the licensed scans) and
//! √3-subdivision (Kobbelt 2000, without the smoothing step) to make larger meshes of the same
//! shape.

use std::f64::consts::TAU;

use glam::DVec3;

use super::{Mesh, Topology};

/// Shape of [`molar`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MolarShape {
    /// Rings of the polar triangulation: 6·rings² faces.
    pub rings: u32,
    /// Half-length of the crown along x (mesiodistal).
    pub half_length: f64,
    /// Half-width along y (buccolingual).
    pub half_width: f64,
    /// Height of the crown body.
    pub height: f64,
    /// Height of the cusps above the body.
    pub cusp_height: f64,
}

impl Default for MolarShape {
    fn default() -> Self {
        // About the size of the shared Chlorocebus M1 (5.8 × 4.5 mm), with ~10k faces.
        MolarShape {
            rings: 41,
            half_length: 2.9,
            half_width: 2.25,
            height: 2.6,
            cusp_height: 1.2,
        }
    }
}

/// The height of the crown at (x, y), for ρ = the elliptic radius in 0..=1.
fn crown_height(s: &MolarShape, x: f64, y: f64, rho: f64) -> f64 {
    let (a, b) = (s.half_length, s.half_width);
    let (u, v) = (x / a, y / b);
    // Body: flat on top, falling steeply to the cervical rim at ρ = 1.
    let body = s.height * (1.0 - rho.powi(8)).max(0.0).sqrt();
    // Four cusps at the corners, joined by two transverse lophs, a central transverse valley.
    let g = |du: f64, dv: f64, w: f64| (-(du * du + dv * dv) / (w * w)).exp();
    let cusps: f64 = [(-0.5, 0.5), (-0.45, -0.52), (0.5, -0.5), (0.48, 0.54)]
        .iter()
        .map(|&(cu, cv)| g(u - cu, v - cv, 0.3))
        .sum();
    let lophs = (-((u.abs() - 0.48) / 0.14).powi(2)).exp() * (1.0 - v * v).max(0.0) * 0.35;
    let valley = (-(u / 0.18).powi(2)).exp() * 0.45;
    let relief = (cusps + lophs - valley) * (1.0 - rho * rho).max(0.0).powf(0.7);
    body + s.cusp_height * relief
}

/// A synthetic lower molar crown: an open cap (one boundary loop at z = 0, the cervical rim)
/// with four cusps at the corners, two transverse lophs between them and a central valley,
/// occlusal side toward +z, outward (+z-ish) winding. Vertices lie on a polar grid of
/// `shape.rings` rings (6i vertices on ring i), so the mesh is regular and has 6·rings² faces.
pub fn molar(shape: &MolarShape) -> Mesh {
    let n = shape.rings.max(1);
    let mut p = vec![DVec3::new(0.0, 0.0, crown_height(shape, 0.0, 0.0, 0.0))];
    let mut start = vec![0u32];
    for i in 1..=n {
        start.push(p.len() as u32);
        let rho = f64::from(i) / f64::from(n);
        let m = 6 * i;
        for j in 0..m {
            let t = TAU * f64::from(j) / f64::from(m);
            let (x, y) = (
                shape.half_length * rho * t.cos(),
                shape.half_width * rho * t.sin(),
            );
            // The wall bulges slightly outward below the crown's widest point.
            let z = crown_height(shape, x, y, rho);
            p.push(DVec3::new(x, y, z));
        }
    }
    let ring = |i: u32, j: u32| -> u32 {
        if i == 0 {
            0
        } else {
            start[i as usize] + j % (6 * i)
        }
    };
    let mut f = Vec::with_capacity((6 * n * n) as usize);
    for j in 0..6 {
        f.push([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..n {
        let (ni, no) = (6 * i, 6 * (i + 1));
        let (mut a, mut b) = (0u32, 0u32);
        while a < ni || b < no {
            // Advance whichever ring's next vertex comes first in angle.
            let inner_next = f64::from(a + 1) / f64::from(ni);
            let outer_next = f64::from(b + 1) / f64::from(no);
            if b >= no || (a < ni && inner_next < outer_next) {
                f.push([ring(i, a), ring(i + 1, b), ring(i, a + 1)]);
                a += 1;
            } else {
                f.push([ring(i, a), ring(i + 1, b), ring(i + 1, b + 1)]);
                b += 1;
            }
        }
    }
    Mesh::from_valid(p, f)
}

/// One step of √3-subdivision without smoothing: a vertex at each face centroid, every
/// interior edge flipped to join the centroids of its two faces. A closed mesh triples its
/// face count; each boundary edge keeps one triangle with its face's centroid. Faces on
/// non-manifold or inconsistently oriented edges are split like boundary faces.
pub fn sqrt3_subdivide(mesh: &Mesh) -> Mesh {
    let t = Topology::new(mesh);
    let nv = mesh.vertex_count() as u32;
    let mut p = mesh.positions().to_vec();
    for f in 0..mesh.face_count() {
        let [a, b, c] = mesh.triangle(f);
        p.push((a + b + c) / 3.0);
    }
    let centre = |f: u32| nv + f;
    let mut faces = Vec::with_capacity(3 * mesh.face_count());
    for e in 0..t.edge_count() {
        let [lo, hi] = t.edges()[e];
        let fs = t.edge_faces(e);
        let dirs = t.edge_face_directions(e);
        let walk = |i: usize| if dirs[i] { (lo, hi) } else { (hi, lo) };
        if fs.len() == 2 && dirs[0] != dirs[1] {
            // Face f walks a→b; g walks b→a.
            let (f, g) = (fs[0], fs[1]);
            let (a, b) = walk(0);
            faces.push([a, centre(g), centre(f)]);
            faces.push([centre(g), b, centre(f)]);
        } else {
            for (i, &f) in fs.iter().enumerate() {
                let (a, b) = walk(i);
                faces.push([a, b, centre(f)]);
            }
        }
    }
    Mesh::from_valid(p, faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{face_areas, shapes};

    #[test]
    fn molar_is_an_open_disc() {
        let m = molar(&MolarShape {
            rings: 10,
            ..Default::default()
        });
        assert_eq!(m.face_count(), 600);
        let t = Topology::new(&m);
        assert_eq!(t.euler_characteristic(), 1);
        assert_eq!(t.boundary_loops().len(), 1);
        assert_eq!(t.component_count(), 1);
        assert!(crate::mesh::orient::analyze(&m, &t).is_consistent());
        assert!(face_areas(&m).iter().all(|&a| a > 0.0));
    }

    #[test]
    fn subdivision_triples_a_closed_mesh_and_keeps_its_area() {
        let m = shapes::icosphere(1);
        let s = sqrt3_subdivide(&m);
        assert_eq!(s.face_count(), 3 * m.face_count());
        let t = Topology::new(&s);
        assert!(t.is_closed());
        assert!(crate::mesh::orient::analyze(&s, &t).is_consistent());
        let (a0, a1): (f64, f64) = (face_areas(&m).iter().sum(), face_areas(&s).iter().sum());
        // Flipping edges of a convex polyhedron with centroids inside shrinks its area a bit.
        assert!(a1 < a0 && a1 > 0.9 * a0);
    }
}
