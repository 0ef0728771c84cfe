//! The watershed's height: a dimensionless curvature per vertex, sign-corrected for inward
//! winding and optionally smoothed.

use super::Height;
use crate::mesh::Topology;
use crate::mesh::curvature::Curvature;
use crate::segment::SegmentMesh;

impl Height {
    /// This height of `c` times `r`, with the curvature of the vertices in `flip` negated
    /// (negating swaps the principal curvatures: the minimum becomes −k1).
    pub(super) fn of(self, c: &Curvature, flip: &[bool], r: f64) -> Vec<f64> {
        (0..c.k1.len())
            .map(|v| {
                let (k1, k2) = if flip[v] {
                    (-c.k2[v], -c.k1[v])
                } else {
                    (c.k1[v], c.k2[v])
                };
                r * match self {
                    Height::Mean => 0.5 * (k1 + k2),
                    Height::MinCurvature => k2,
                }
            })
            .collect()
    }
}

/// `rounds` rounds of replacing each vertex's height by the mean over itself and its
/// neighbours.
pub(super) fn smooth(t: &Topology, mut h: Vec<f64>, rounds: usize) -> Vec<f64> {
    for _ in 0..rounds {
        // An interrupted run is never written (the pipeline checks before writing).
        if nimbus_base::interrupt::requested() {
            break;
        }
        h = (0..h.len())
            .map(|v| {
                let nb = t.vertex_neighbors(v);
                (h[v] + nb.iter().map(|&u| h[u as usize]).sum::<f64>()) / (1 + nb.len()) as f64
            })
            .collect();
    }
    h
}

/// On a closed mesh, the winding decides the sign of the curvature. The vertices of a closed
/// component whose faces wind inward (negative enclosed volume) are marked, so that their
/// curvature is negated and "convex" always means convex with respect to the outward normal.
/// Open meshes keep their winding's sign.
pub(super) fn inward_vertices(sm: &SegmentMesh<'_>) -> Vec<bool> {
    let t = sm.topology();
    let mut flip = vec![false; sm.mesh().vertex_count()];
    if !t.is_closed() {
        return flip;
    }
    let mesh = sm.mesh();
    let comp = t.face_components();
    let mut volume = vec![0.0f64; t.component_count()];
    for (f, &c) in comp.iter().enumerate() {
        let [a, b, d] = mesh.triangle(f);
        volume[c as usize] += a.dot(b.cross(d)) / 6.0;
    }
    for (f, tri) in mesh.faces().iter().enumerate() {
        if volume[comp[f] as usize] < 0.0 {
            for &v in tri {
                flip[v as usize] = true;
            }
        }
    }
    flip
}

/// Whether each vertex is a corner of some face.
pub(super) fn used_vertices(sm: &SegmentMesh<'_>) -> Vec<bool> {
    let mut used = vec![false; sm.mesh().vertex_count()];
    for f in sm.mesh().faces() {
        for &v in f {
            used[v as usize] = true;
        }
    }
    used
}
