//! Per-face and per-vertex geometry: normals, areas, centroids, bounds.

use glam::DVec3;

use super::Mesh;

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Aabb {
    /// The smallest corner.
    pub min: DVec3,
    /// The largest corner.
    pub max: DVec3,
}

impl Aabb {
    /// The box around `points` (an inverted, empty box when there are none).
    pub fn of_points(points: &[DVec3]) -> Self {
        points.iter().fold(
            Aabb {
                min: DVec3::splat(f64::INFINITY),
                max: DVec3::splat(f64::NEG_INFINITY),
            },
            |b, &p| Aabb {
                min: b.min.min(p),
                max: b.max.max(p),
            },
        )
    }

    /// Edge lengths of the box.
    pub fn size(&self) -> DVec3 {
        self.max - self.min
    }

    /// The centre of the box.
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    /// The length of the box's diagonal.
    pub fn diagonal(&self) -> f64 {
        self.size().length()
    }
}

/// The unnormalised normal of face `f`: its direction follows the winding (right-hand rule),
/// its length is twice the area.
fn cross(mesh: &Mesh, f: usize) -> DVec3 {
    let [a, b, c] = mesh.triangle(f);
    (b - a).cross(c - a)
}

/// Unit face normals following the stored winding; zero for degenerate faces.
pub fn face_normals(mesh: &Mesh) -> Vec<DVec3> {
    (0..mesh.face_count())
        .map(|f| cross(mesh, f).normalize_or_zero())
        .collect()
}

/// Face areas.
pub fn face_areas(mesh: &Mesh) -> Vec<f64> {
    (0..mesh.face_count())
        .map(|f| 0.5 * cross(mesh, f).length())
        .collect()
}

/// Face centroids (mean of the three corners).
pub fn face_centroids(mesh: &Mesh) -> Vec<DVec3> {
    (0..mesh.face_count())
        .map(|f| {
            let [a, b, c] = mesh.triangle(f);
            (a + b + c) / 3.0
        })
        .collect()
}

/// Area-weighted vertex normals following the stored winding (unit length; zero for vertices
/// no face uses).
pub fn vertex_normals(mesh: &Mesh) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; mesh.vertex_count()];
    for (f, face) in mesh.faces().iter().enumerate() {
        let c = cross(mesh, f);
        for &v in face {
            n[v as usize] += c;
        }
    }
    n.iter().map(|v| v.normalize_or_zero()).collect()
}

/// The signed volume enclosed by the faces (positive when a closed mesh's normals point out).
pub(super) fn signed_volume(mesh: &Mesh, faces: impl Iterator<Item = usize>) -> f64 {
    faces
        .map(|f| {
            let [a, b, c] = mesh.triangle(f);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_right_triangle() {
        let m = Mesh::new(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]).unwrap();
        assert_eq!(face_areas(&m), vec![0.5]);
        assert_eq!(face_normals(&m), vec![DVec3::Z]);
        assert_eq!(vertex_normals(&m), vec![DVec3::Z; 3]);
        let b = m.bounds();
        assert_eq!(b.size(), DVec3::new(1.0, 1.0, 0.0));
    }
}
