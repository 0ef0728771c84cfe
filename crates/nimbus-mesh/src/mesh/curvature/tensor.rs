//! Per-vertex principal curvatures and directions by Rusinkiewicz's per-face tensor method
//! ("Estimating Curvatures and Their Derivatives on Triangle Meshes", 2004):
//!
//! 1. vertex normals with Max's (1999) weights (the face normal over the product of the two
//!    squared edge lengths at the corner);
//! 2. per face, a least-squares second fundamental form from the change of the vertex normals
//!    along its three edges, in a frame of the face;
//! 3. each face tensor rotated into the frames of its vertices and averaged with mixed-Voronoi
//!    corner areas (Meyer et al. 2003);
//! 4. the eigen-decomposition of each 2×2 vertex tensor.
//!
//! Sign: curvature is positive where the surface bends away from the normal, i.e. convex with
//! respect to the outward normal of a consistently oriented closed mesh (the unit sphere has
//! k1 = k2 = +1). k1 ≥ k2. Degenerate faces are skipped; a vertex no face contributes to gets
//! zero curvature.

use glam::DVec3;
use rayon::prelude::*;

use crate::mesh::Mesh;

/// Principal curvatures and directions per vertex.
#[derive(Debug, Clone)]
pub struct Curvature {
    /// Maximum principal curvature per vertex.
    pub k1: Vec<f64>,
    /// Minimum principal curvature per vertex (k2 ≤ k1).
    pub k2: Vec<f64>,
    /// Unit direction of k1 (tangent), zero where undefined.
    pub dir1: Vec<DVec3>,
    /// Unit direction of k2.
    pub dir2: Vec<DVec3>,
    /// The vertex normals used (Max weights).
    pub normals: Vec<DVec3>,
    /// Mixed-Voronoi area of each vertex.
    pub point_areas: Vec<f64>,
}

impl Curvature {
    /// Mean curvature (k1 + k2) / 2 per vertex.
    pub fn mean(&self) -> Vec<f64> {
        self.k1
            .iter()
            .zip(&self.k2)
            .map(|(a, b)| 0.5 * (a + b))
            .collect()
    }
}

/// Vertex normals with Max's weights.
pub fn max_weighted_normals(mesh: &Mesh) -> Vec<DVec3> {
    let p = mesh.positions();
    let mut n = vec![DVec3::ZERO; p.len()];
    for f in mesh.faces() {
        let [a, b, c] = f.map(|v| p[v as usize]);
        let (ea, eb, ec) = (a - b, b - c, c - a);
        let (la, lb, lc) = (
            ea.length_squared(),
            eb.length_squared(),
            ec.length_squared(),
        );
        if la == 0.0 || lb == 0.0 || lc == 0.0 {
            continue;
        }
        let fnrm = ea.cross(eb);
        n[f[0] as usize] += fnrm * (1.0 / (la * lc));
        n[f[1] as usize] += fnrm * (1.0 / (lb * la));
        n[f[2] as usize] += fnrm * (1.0 / (lc * lb));
    }
    n.iter().map(|v| v.normalize_or_zero()).collect()
}

/// Mixed-Voronoi corner areas per face (Meyer et al.), and their sums per vertex.
pub fn corner_areas(mesh: &Mesh) -> (Vec<[f64; 3]>, Vec<f64>) {
    let p = mesh.positions();
    let mut corners = Vec::with_capacity(mesh.face_count());
    let mut point = vec![0.0; p.len()];
    for f in mesh.faces() {
        let v = f.map(|i| p[i as usize]);
        let e = [v[2] - v[1], v[0] - v[2], v[1] - v[0]];
        let area = 0.5 * e[0].cross(e[1]).length();
        let l2 = e.map(|x| x.length_squared());
        let ew = [
            l2[0] * (l2[1] + l2[2] - l2[0]),
            l2[1] * (l2[2] + l2[0] - l2[1]),
            l2[2] * (l2[0] + l2[1] - l2[2]),
        ];
        let mut c = [0.0; 3];
        if area > 0.0 {
            if ew[0] <= 0.0 {
                c[1] = -0.25 * l2[2] * area / e[0].dot(e[2]);
                c[2] = -0.25 * l2[1] * area / e[0].dot(e[1]);
                c[0] = area - c[1] - c[2];
            } else if ew[1] <= 0.0 {
                c[2] = -0.25 * l2[0] * area / e[1].dot(e[0]);
                c[0] = -0.25 * l2[2] * area / e[1].dot(e[2]);
                c[1] = area - c[2] - c[0];
            } else if ew[2] <= 0.0 {
                c[0] = -0.25 * l2[1] * area / e[2].dot(e[1]);
                c[1] = -0.25 * l2[0] * area / e[2].dot(e[0]);
                c[2] = area - c[0] - c[1];
            } else {
                let s = 0.5 * area / (ew[0] + ew[1] + ew[2]);
                for j in 0..3 {
                    c[j] = s * (ew[(j + 1) % 3] + ew[(j + 2) % 3]);
                }
            }
            if c.iter().any(|x| !x.is_finite()) {
                c = [area / 3.0; 3];
            }
        }
        for j in 0..3 {
            point[f[j] as usize] += c[j];
        }
        corners.push(c);
    }
    (corners, point)
}

/// Rotates the frame (u, v) so its normal becomes `n`.
fn rotate_frame(u: DVec3, v: DVec3, n: DVec3) -> (DVec3, DVec3) {
    let old = u.cross(v);
    let ndot = old.dot(n);
    if ndot <= -1.0 {
        return (-u, -v);
    }
    let perp = n - old * ndot;
    let dperp = (old + n) * (1.0 / (1.0 + ndot));
    (u - dperp * u.dot(perp), v - dperp * v.dot(perp))
}

/// Re-expresses the tensor (ku, kuv, kv) given in frame (ou, ov) in the frame (nu, nv).
fn project(ou: DVec3, ov: DVec3, t: [f64; 3], nu: DVec3, nv: DVec3) -> [f64; 3] {
    let (ru, rv) = rotate_frame(nu, nv, ou.cross(ov));
    let (u1, v1) = (ru.dot(ou), ru.dot(ov));
    let (u2, v2) = (rv.dot(ou), rv.dot(ov));
    [
        t[0] * u1 * u1 + t[1] * 2.0 * u1 * v1 + t[2] * v1 * v1,
        t[0] * u1 * u2 + t[1] * (u1 * v2 + u2 * v1) + t[2] * v1 * v2,
        t[0] * u2 * u2 + t[1] * 2.0 * u2 * v2 + t[2] * v2 * v2,
    ]
}

/// Solves the symmetric 3×3 system `w x = m`; `None` when singular.
fn solve3(w: [[f64; 3]; 3], m: [f64; 3]) -> Option<[f64; 3]> {
    let det = w[0][0] * (w[1][1] * w[2][2] - w[1][2] * w[2][1])
        - w[0][1] * (w[1][0] * w[2][2] - w[1][2] * w[2][0])
        + w[0][2] * (w[1][0] * w[2][1] - w[1][1] * w[2][0]);
    let scale = w[0][0].abs() + w[1][1].abs() + w[2][2].abs();
    // Also rejects a NaN determinant.
    if det.abs().partial_cmp(&(1e-14 * scale * scale * scale)) != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    let mut x = [0.0; 3];
    for (i, xi) in x.iter_mut().enumerate() {
        let mut a = w;
        for r in 0..3 {
            a[r][i] = m[r];
        }
        *xi = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
            / det;
    }
    Some(x)
}

/// Estimates principal curvatures and directions at every vertex of `mesh`.
pub fn principal_curvatures(mesh: &Mesh) -> Curvature {
    let p = mesh.positions();
    let nv = p.len();
    let normals = max_weighted_normals(mesh);
    let (corners, point_areas) = corner_areas(mesh);
    // An initial tangent frame per vertex: an edge direction crossed with the normal.
    let mut pdir1 = vec![DVec3::ZERO; nv];
    for f in mesh.faces() {
        let [a, b, c] = f.map(|i| i as usize);
        pdir1[a] = p[b] - p[a];
        pdir1[b] = p[c] - p[b];
        pdir1[c] = p[a] - p[c];
    }
    let mut pdir2 = vec![DVec3::ZERO; nv];
    for v in 0..nv {
        pdir1[v] = pdir1[v].cross(normals[v]).normalize_or_zero();
        pdir2[v] = normals[v].cross(pdir1[v]);
    }
    // Per face (in parallel): the tensor fitted in the face's frame, re-expressed in each
    // corner vertex's frame and weighted by the corner's share of the vertex's area.
    let contributions: Vec<Option<[[f64; 3]; 3]>> = mesh
        .faces()
        .par_iter()
        .enumerate()
        .map(|(fi, f)| {
            let vi = f.map(|i| i as usize);
            let v = vi.map(|i| p[i]);
            let e = [v[2] - v[1], v[0] - v[2], v[1] - v[0]];
            let t = e[0].normalize_or_zero();
            let n = e[0].cross(e[1]);
            let b = n.cross(t).normalize_or_zero();
            if t == DVec3::ZERO || b == DVec3::ZERO {
                return None;
            }
            let mut m = [0.0; 3];
            let mut w = [[0.0; 3]; 3];
            for j in 0..3 {
                let u = e[j].dot(t);
                let vv = e[j].dot(b);
                w[0][0] += u * u;
                w[0][1] += u * vv;
                w[2][2] += vv * vv;
                let dn = normals[vi[(j + 2) % 3]] - normals[vi[(j + 1) % 3]];
                let (dnu, dnv) = (dn.dot(t), dn.dot(b));
                m[0] += dnu * u;
                m[1] += dnu * vv + dnv * u;
                m[2] += dnv * vv;
            }
            w[1][1] = w[0][0] + w[2][2];
            w[1][2] = w[0][1];
            w[1][0] = w[0][1];
            w[2][1] = w[1][2];
            let sff = solve3(w, m)?;
            let mut out = [[0.0; 3]; 3];
            for j in 0..3 {
                let vj = vi[j];
                if point_areas[vj] <= 0.0 {
                    continue;
                }
                let c = project(t, b, sff, pdir1[vj], pdir2[vj]);
                let wt = corners[fi][j] / point_areas[vj];
                out[j] = c.map(|x| wt * x);
            }
            Some(out)
        })
        .collect();
    let mut tensor = vec![[0.0f64; 3]; nv];
    for (f, c) in mesh.faces().iter().zip(&contributions) {
        if let Some(c) = c {
            for j in 0..3 {
                for q in 0..3 {
                    tensor[f[j] as usize][q] += c[j][q];
                }
            }
        }
    }
    let mut k1 = vec![0.0; nv];
    let mut k2 = vec![0.0; nv];
    let mut dir1 = vec![DVec3::ZERO; nv];
    let mut dir2 = vec![DVec3::ZERO; nv];
    for v in 0..nv {
        let [ku, kuv, kv] = tensor[v];
        let (ru, rv) = rotate_frame(pdir1[v], pdir2[v], normals[v]);
        let (mut c, mut s, mut tt) = (1.0, 0.0, 0.0);
        if kuv != 0.0 {
            let h = 0.5 * (kv - ku) / kuv;
            tt = if h < 0.0 {
                1.0 / (h - (1.0 + h * h).sqrt())
            } else {
                1.0 / (h + (1.0 + h * h).sqrt())
            };
            c = 1.0 / (1.0 + tt * tt).sqrt();
            s = tt * c;
        }
        let a = ku - tt * kuv;
        let bb = kv + tt * kuv;
        let (mut d1, mut d2) = (ru * c - rv * s, ru * s + rv * c);
        let (mut x1, mut x2) = (a, bb);
        if x1 < x2 {
            std::mem::swap(&mut x1, &mut x2);
            std::mem::swap(&mut d1, &mut d2);
        }
        let (x1, x2) = if x1.is_finite() && x2.is_finite() {
            (x1, x2)
        } else {
            (0.0, 0.0)
        };
        k1[v] = x1;
        k2[v] = x2;
        dir1[v] = d1.normalize_or_zero();
        dir2[v] = d2.normalize_or_zero();
    }
    Curvature {
        k1,
        k2,
        dir1,
        dir2,
        normals,
        point_areas,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn unit_sphere_has_curvature_one() {
        let m = shapes::icosphere(3);
        let c = principal_curvatures(&m);
        for v in 0..m.vertex_count() {
            assert!((c.k1[v] - 1.0).abs() < 1e-3, "k1 {}", c.k1[v]);
            assert!((c.k2[v] - 1.0).abs() < 1e-3, "k2 {}", c.k2[v]);
        }
    }

    #[test]
    fn plane_is_flat() {
        let m = shapes::grid(4, 4, |_, _| 0.0);
        let c = principal_curvatures(&m);
        assert!(c.k1.iter().chain(&c.k2).all(|k| k.abs() < 1e-12));
    }
}
