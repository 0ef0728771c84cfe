//! Area-relative curvature (molaR's `ARC`): the mean curvature of each face's most curved
//! vertex, scaled by the root of the surface area, averaged over the faces.

use glam::DVec3;

use super::surface::{BoundaryDiscard, Surface, quantile7};

/// molaR's hard-coded normalising constant (its origin is not documented).
const ARC_CONSTANT: f64 = 2.4481;

/// ARC of a mesh: the pinned JSON object.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Arc {
    /// Mean of C_f over all faces, zeros included (not area-weighted).
    pub mean: f64,
    /// Mean of the C_f ≥ 0.
    pub positive: f64,
    /// Mean of the C_f < 0.
    pub negative: f64,
}

/// ARC with its per-face values, for maps.
#[derive(Debug, Clone)]
pub struct ArcFaces {
    /// The means.
    pub summary: Arc,
    /// C_f per face after the boundary and range zeros.
    pub value: Vec<f64>,
}

/// Computes ARC with faces zeroed by `boundary` and values outside the type-7 quantiles
/// `range` (molaR's `Range`, 0.01 and 0.99) set to zero.
pub fn arc(surface: &Surface<'_>, boundary: BoundaryDiscard, range: (f64, f64)) -> ArcFaces {
    let mesh = surface.mesh();
    let k = surface.scale();
    let q: Vec<DVec3> = mesh.positions().iter().map(|&p| p * k).collect();
    let h = mean_curvature(&q, mesh.faces(), &crate::mesh::vertex_normals(mesh));
    let root_area = (surface.area() * k * k).sqrt();
    let mut value: Vec<f64> = mesh
        .faces()
        .iter()
        .enumerate()
        .map(|(f, face)| {
            if surface.discarded(boundary, f) {
                return 0.0;
            }
            // The vertex with the largest |H|, the earlier one on a tie.
            let mut best = h[face[0] as usize];
            for &v in &face[1..] {
                if h[v as usize].abs() > best.abs() {
                    best = h[v as usize];
                }
            }
            best * root_area / ARC_CONSTANT
        })
        .collect();
    let low = quantile7(&value, range.0);
    let high = quantile7(&value, range.1);
    for c in &mut value {
        if *c < low || *c > high {
            *c = 0.0;
        }
    }
    let mean_of = |keep: &dyn Fn(f64) -> bool| {
        let (sum, n) = value
            .iter()
            .filter(|&&c| keep(c))
            .fold((0.0, 0usize), |(s, n), &c| (s + c, n + 1));
        if n == 0 { f64::NAN } else { sum / n as f64 }
    };
    ArcFaces {
        summary: Arc {
            mean: mean_of(&|_| true),
            positive: mean_of(&|c| c >= 0.0),
            negative: mean_of(&|c| c < 0.0),
        },
        value,
    }
}

/// Signed vertex mean curvature from the cotangent Laplacian over the mixed (Voronoi) area,
/// as VCG's `UpdateCurvature::MeanAndGaussian` computes it: the sign is that of the Laplacian
/// against the area-weighted vertex normal, and a vertex without area gets zero.
fn mean_curvature(q: &[DVec3], faces: &[[u32; 3]], normals: &[DVec3]) -> Vec<f64> {
    let n = q.len();
    let mut area = vec![0.0; n];
    let mut lap = vec![DVec3::ZERO; n];
    for face in faces {
        let [i0, i1, i2] = face.map(|v| v as usize);
        let (p0, p1, p2) = (q[i0], q[i1], q[i2]);
        let angle = |a: DVec3, b: DVec3| {
            (a.normalize_or_zero().dot(b.normalize_or_zero()))
                .clamp(-1.0, 1.0)
                .acos()
                .abs()
        };
        let a0 = angle(p1 - p0, p2 - p0);
        let a1 = angle(p0 - p1, p2 - p1);
        let a2 = std::f64::consts::PI - (a0 + a1);
        let (c0, c1, c2) = (cot(a0), cot(a1), cot(a2));
        let right = std::f64::consts::FRAC_PI_2;
        if a0 < right && a1 < right && a2 < right {
            let (e01, e12, e20) = (
                p1.distance_squared(p0),
                p2.distance_squared(p1),
                p0.distance_squared(p2),
            );
            area[i0] += (e20 * c1 + e01 * c2) / 8.0;
            area[i1] += (e01 * c2 + e12 * c0) / 8.0;
            area[i2] += (e12 * c0 + e20 * c1) / 8.0;
        } else {
            let t = 0.5 * (p1 - p0).cross(p2 - p0).length();
            area[i0] += if a0 >= right { t / 2.0 } else { t / 4.0 };
            area[i1] += if a1 >= right { t / 2.0 } else { t / 4.0 };
            area[i2] += if a2 >= right { t / 2.0 } else { t / 4.0 };
        }
        lap[i0] += ((p0 - p1) * c2 + (p0 - p2) * c1) / 4.0;
        lap[i1] += ((p1 - p0) * c2 + (p1 - p2) * c0) / 4.0;
        lap[i2] += ((p2 - p0) * c1 + (p2 - p1) * c0) / 4.0;
    }
    (0..n)
        .map(|i| {
            if area[i] <= f64::from(f32::EPSILON) {
                return 0.0;
            }
            let sign = if lap[i].dot(normals[i]) > 0.0 {
                1.0
            } else {
                -1.0
            };
            sign * lap[i].length() / area[i]
        })
        .collect()
}

fn cot(a: f64) -> f64 {
    a.cos() / a.sin()
}
