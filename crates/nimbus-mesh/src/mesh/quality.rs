//! Mesh quality figures for `info`: edge lengths, smallest angles (slivers) and coincident
//! vertices. Scans need these to choose scales and to spot trouble before segmenting.

use super::{Mesh, Topology};

/// Smallest, mean and largest edge length.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EdgeLengths {
    /// Shortest edge.
    pub min: f64,
    /// Mean over unique edges.
    pub mean: f64,
    /// Longest edge.
    pub max: f64,
}

/// Edge length statistics over the unique edges (zeros for a mesh without edges).
pub(crate) fn edge_lengths(mesh: &Mesh, topology: &Topology) -> EdgeLengths {
    let p = mesh.positions();
    let (mut min, mut max, mut sum) = (f64::INFINITY, 0.0f64, 0.0);
    for &[a, b] in topology.edges() {
        let l = p[a as usize].distance(p[b as usize]);
        min = min.min(l);
        max = max.max(l);
        sum += l;
    }
    let n = topology.edge_count();
    if n == 0 {
        return EdgeLengths {
            min: 0.0,
            mean: 0.0,
            max: 0.0,
        };
    }
    EdgeLengths {
        min,
        mean: sum / n as f64,
        max,
    }
}

/// The smallest interior angle of each face, in degrees (0 for degenerate faces).
pub(crate) fn min_angles(mesh: &Mesh) -> Vec<f64> {
    (0..mesh.face_count())
        .map(|f| {
            let [a, b, c] = mesh.triangle(f);
            let angle = |p: glam::DVec3, q: glam::DVec3, r: glam::DVec3| {
                let (u, v) = (q - p, r - p);
                // atan2 of |u×v| and u·v stays accurate for the tiny angles slivers have.
                u.cross(v).length().atan2(u.dot(v)).to_degrees()
            };
            angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b))
        })
        .collect()
}

/// Vertices at exactly the same position as an earlier vertex (−0 and +0 alike).
pub(crate) fn duplicate_vertices(mesh: &Mesh) -> usize {
    let mut keys: Vec<[u64; 3]> = mesh
        .positions()
        .iter()
        .map(|p| p.to_array().map(|c| (c + 0.0).to_bits()))
        .collect();
    keys.sort_unstable();
    keys.windows(2).filter(|w| w[0] == w[1]).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn cube_figures() {
        let m = shapes::cube();
        let e = edge_lengths(&m, &Topology::new(&m));
        assert_eq!((e.min, e.max), (1.0, 2f64.sqrt()));
        let a = min_angles(&m);
        assert!(a.iter().all(|&x| (x - 45.0).abs() < 1e-9));
        assert_eq!(duplicate_vertices(&m), 0);
        let mut p = m.positions().to_vec();
        p.push(p[3]);
        let m2 = Mesh::new(p, m.faces().to_vec()).unwrap();
        assert_eq!(duplicate_vertices(&m2), 1);
    }
}
