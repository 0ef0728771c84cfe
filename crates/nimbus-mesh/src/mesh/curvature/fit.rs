//! Large-scale principal curvatures: a least-squares quadric fitted per vertex over its k-ring.
//!
//! [`super::tensor`] (Rusinkiewicz) measures curvature at the scale of one ring of
//! triangles, which on a detailed mesh is the curvature of small bumps and faceting. The
//! watershed wants the curvature of parts (a handle, a limb, a cusp), so this estimator looks
//! at a larger neighbourhood. At each vertex p with normal n and tangents t1, t2:
//!
//! 1. the neighbourhood is every vertex within `rings` edge steps of p, without those whose
//!    normal faces away from n (the far side of a thin part wrapped by the rings: a height
//!    field over the tangent plane cannot represent it);
//! 2. in the frame (t1, t2, n), a least-squares fit z = a x² + b xy + c y² + d x + e y through p
//!    (the linear terms absorb a tilted normal);
//! 3. the curvatures of that graph surface at p from its fundamental forms: E = 1 + d²,
//!    F = de, G = 1 + e² and L, M, N = 2a, b, 2c over sqrt(1 + d² + e²); the principal
//!    curvatures are the eigenvalues of the shape operator I⁻¹ II.
//!
//! Sign as in [`super::tensor`]: positive where the surface bends away from the normal
//! (the unit sphere has k1 = k2 = +1). A vertex whose fit is singular (fewer than 5 usable
//! neighbours, or collinear ones) gets zero curvature. Each vertex is independent, so the
//! result does not depend on the thread count.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::tensor::{Curvature, corner_areas, max_weighted_normals};
use crate::mesh::{Mesh, Topology};

/// Principal curvatures from a quadric fitted over the `rings`-ring of each vertex.
pub fn quadric_curvatures(mesh: &Mesh, topology: &Topology, rings: usize) -> Curvature {
    let p = mesh.positions();
    let nv = p.len();
    let normals = max_weighted_normals(mesh);
    let (_, point_areas) = corner_areas(mesh);
    // Per vertex: (k1, k2, dir1, dir2, fitted normal). The scratch holds, per vertex, the
    // last centre that visited it (a vertex is the centre once, so no reset is needed) and
    // the breadth-first queue.
    let fits: Vec<(f64, f64, DVec3, DVec3, DVec3)> = (0..nv)
        .into_par_iter()
        .with_min_len(256)
        .map_init(
            || (vec![u32::MAX; nv], Vec::<u32>::new()),
            |(seen, queue), v| fit_vertex(p, &normals, topology, rings, v, seen, queue),
        )
        .collect();
    let mut c = Curvature {
        k1: Vec::with_capacity(nv),
        k2: Vec::with_capacity(nv),
        dir1: Vec::with_capacity(nv),
        dir2: Vec::with_capacity(nv),
        normals: Vec::with_capacity(nv),
        point_areas,
    };
    for (k1, k2, d1, d2, n) in fits {
        c.k1.push(k1);
        c.k2.push(k2);
        c.dir1.push(d1);
        c.dir2.push(d2);
        c.normals.push(n);
    }
    c
}

/// The fit at vertex `v` (see the module docs).
fn fit_vertex(
    p: &[DVec3],
    normals: &[DVec3],
    t: &Topology,
    rings: usize,
    v: usize,
    seen: &mut [u32],
    queue: &mut Vec<u32>,
) -> (f64, f64, DVec3, DVec3, DVec3) {
    let zero = (0.0, 0.0, DVec3::ZERO, DVec3::ZERO, normals[v]);
    let n = normals[v];
    if n == DVec3::ZERO {
        return zero;
    }
    // Breadth-first by rings; `queue[..end]` is everything within the rings done so far.
    queue.clear();
    queue.push(v as u32);
    seen[v] = v as u32;
    let mut start = 0;
    for _ in 0..rings {
        let end = queue.len();
        for i in start..end {
            for &u in t.vertex_neighbors(queue[i] as usize) {
                if seen[u as usize] != v as u32 {
                    seen[u as usize] = v as u32;
                    queue.push(u);
                }
            }
        }
        if queue.len() == end {
            break;
        }
        start = end;
    }
    let t1 = n.any_orthonormal_vector();
    let t2 = n.cross(t1);
    // Coordinates are divided by the neighbourhood's largest offset so the normal equations
    // are well conditioned at any mesh scale; the coefficients are rescaled after.
    let scale = queue[1..]
        .iter()
        .map(|&u| (p[u as usize] - p[v]).length_squared())
        .fold(0.0f64, f64::max)
        .sqrt();
    if scale <= 0.0 || !scale.is_finite() {
        return zero;
    }
    let mut ata = [[0.0f64; 5]; 5];
    let mut atz = [0.0f64; 5];
    for &u in &queue[1..] {
        let u = u as usize;
        if normals[u].dot(n) <= 0.0 {
            continue;
        }
        let d = (p[u] - p[v]) / scale;
        let (x, y, z) = (d.dot(t1), d.dot(t2), d.dot(n));
        let phi = [x * x, x * y, y * y, x, y];
        for i in 0..5 {
            atz[i] += phi[i] * z;
            for j in 0..=i {
                ata[i][j] += phi[i] * phi[j];
            }
        }
    }
    let Some(s) = cholesky_solve(ata, atz) else {
        return zero;
    };
    // Back to the mesh's units: z = a x² + ... with x = X / scale gives a / scale, d unchanged.
    let (a, b, c, fx, fy) = (s[0] / scale, s[1] / scale, s[2] / scale, s[3], s[4]);
    let w = (1.0 + fx * fx + fy * fy).sqrt();
    let (e, f, g) = (1.0 + fx * fx, fx * fy, 1.0 + fy * fy);
    let (l, m, nn) = (2.0 * a / w, b / w, 2.0 * c / w);
    let det = e * g - f * f;
    // Shape operator S = I⁻¹ II (in the basis X_x = t1 + fx n, X_y = t2 + fy n).
    let s00 = (g * l - f * m) / det;
    let s01 = (g * m - f * nn) / det;
    let s10 = (e * m - f * l) / det;
    let s11 = (e * nn - f * m) / det;
    let half_tr = 0.5 * (s00 + s11);
    let disc = (0.25 * (s00 - s11).powi(2) + s01 * s10).max(0.0).sqrt();
    // The graph's curvatures are negative where it bends away from n (z < 0): negate.
    let (lo, hi) = (half_tr - disc, half_tr + disc);
    let (k1, k2) = (-lo, -hi);
    let xu = t1 + n * fx;
    let xv = t2 + n * fy;
    let dir = |lambda: f64| -> DVec3 {
        let a = DVec2::new(s01, lambda - s00);
        let b = DVec2::new(lambda - s11, s10);
        let e = if a.length_squared() >= b.length_squared() {
            a
        } else {
            b
        };
        if e.length_squared() <= 1e-24 {
            return DVec3::ZERO;
        }
        (xu * e.x + xv * e.y).normalize_or_zero()
    };
    let (mut d1, mut d2) = (dir(lo), dir(hi));
    if d1 == DVec3::ZERO {
        // Umbilic: any tangent pair.
        d1 = xu.normalize_or_zero();
        d2 = xu.cross(xv).cross(d1).normalize_or_zero();
    } else if d2 == DVec3::ZERO {
        d2 = xu.cross(xv).cross(d1).normalize_or_zero();
    }
    if !(k1.is_finite() && k2.is_finite()) {
        return zero;
    }
    (k1, k2, d1, d2, xu.cross(xv).normalize_or_zero())
}

/// Solves `a x = b` for a symmetric positive definite 5×5 `a` given by its lower triangle;
/// `None` when a pivot is not clearly positive (a degenerate neighbourhood).
fn cholesky_solve(a: [[f64; 5]; 5], b: [f64; 5]) -> Option<[f64; 5]> {
    let tr: f64 = (0..5).map(|i| a[i][i]).sum();
    let mut l = [[0.0f64; 5]; 5];
    for i in 0..5 {
        for j in 0..=i {
            let s = a[i][j] - (0..j).map(|q| l[i][q] * l[j][q]).sum::<f64>();
            if i == j {
                if s.partial_cmp(&(1e-12 * tr)) != Some(std::cmp::Ordering::Greater) {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0; 5];
    for i in 0..5 {
        y[i] = (b[i] - (0..i).map(|q| l[i][q] * y[q]).sum::<f64>()) / l[i][i];
    }
    let mut x = [0.0; 5];
    for i in (0..5).rev() {
        x[i] = (y[i] - (i + 1..5).map(|q| l[q][i] * x[q]).sum::<f64>()) / l[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn cholesky_solves_a_known_system() {
        // Lower triangle: 4 + i on the diagonal, 0.5 below it.
        let a: [[f64; 5]; 5] = std::array::from_fn(|i| {
            std::array::from_fn(|j| match j.cmp(&i) {
                std::cmp::Ordering::Equal => 4.0 + i as f64,
                std::cmp::Ordering::Less => 0.5,
                std::cmp::Ordering::Greater => 0.0,
            })
        });
        let x = [1.0, -2.0, 0.5, 3.0, -1.0];
        let full = |i: usize, j: usize| if j <= i { a[i][j] } else { a[j][i] };
        let b: [f64; 5] = std::array::from_fn(|i| (0..5).map(|j| full(i, j) * x[j]).sum());
        let got = cholesky_solve(a, b).unwrap();
        for i in 0..5 {
            assert!((got[i] - x[i]).abs() < 1e-12, "{got:?}");
        }
        assert!(cholesky_solve([[0.0; 5]; 5], b).is_none());
    }

    #[test]
    fn plane_is_flat() {
        let m = shapes::grid(6, 6, |x, y| 0.3 * x - 0.2 * y);
        let c = quadric_curvatures(&m, &Topology::new(&m), 2);
        assert!(c.k1.iter().chain(&c.k2).all(|k| k.abs() < 1e-9));
    }

    #[test]
    fn sphere_of_radius_two_has_curvature_one_half() {
        let unit = shapes::icosphere(4);
        let pos = unit.positions().iter().map(|&q| q * 2.0).collect();
        let m = Mesh::new(pos, unit.faces().to_vec()).unwrap();
        // A quadric through a spherical cap overestimates its curvature a little (the cap's
        // quartic term): under 1 % with 2 rings of this icosphere (2562 vertices).
        let c = quadric_curvatures(&m, &Topology::new(&m), 2);
        for v in 0..m.vertex_count() {
            assert!((c.k1[v] - 0.5).abs() < 1e-2, "k1 {}", c.k1[v]);
            assert!((c.k2[v] - 0.5).abs() < 1e-2, "k2 {}", c.k2[v]);
        }
    }
}
