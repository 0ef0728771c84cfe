//! Components and defects: edge-connected components, degenerate and duplicate faces,
//! non-manifold vertices.

use super::{NO_EDGE, Topology};
use crate::mesh::Mesh;

/// Edge-connected components by breadth-first search over face adjacency.
pub(super) fn components(t: &Topology, nf: usize) -> (Vec<u32>, usize) {
    let mut comp = vec![u32::MAX; nf];
    let mut count = 0u32;
    let mut queue = Vec::new();
    for seed in 0..nf {
        if comp[seed] != u32::MAX {
            continue;
        }
        comp[seed] = count;
        queue.push(seed as u32);
        while let Some(f) = queue.pop() {
            for &g in t.face_neighbors(f as usize) {
                if comp[g as usize] == u32::MAX {
                    comp[g as usize] = count;
                    queue.push(g);
                }
            }
        }
        count += 1;
    }
    (comp, count as usize)
}

/// Faces with a repeated index, or whose corners are collinear to about 1e-12 relative (the
/// sine of the largest angle's supplement), so scale does not matter.
pub(super) fn degenerate_faces(mesh: &Mesh) -> Vec<u32> {
    (0..mesh.face_count())
        .filter(|&f| {
            let [a, b, c] = mesh.faces()[f];
            if a == b || b == c || a == c {
                return true;
            }
            let [p, q, r] = mesh.triangle(f);
            let longest = (q - p)
                .length_squared()
                .max((r - q).length_squared())
                .max((p - r).length_squared());
            let cross = (q - p).cross(r - p).length_squared();
            cross <= 1e-24 * longest * longest
        })
        .map(|f| f as u32)
        .collect()
}

/// Duplicates share every edge, so it is enough to compare each face with the earlier faces
/// on one of its edges.
pub(super) fn duplicate_faces(t: &Topology, faces: &[[u32; 3]]) -> Vec<u32> {
    let key = |f: &[u32; 3]| {
        let mut k = *f;
        k.sort_unstable();
        k
    };
    let mut out = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        let Some(&e) = t.face_edges[f].iter().find(|&&e| e != NO_EDGE) else {
            continue;
        };
        let k = key(face);
        let dup = t
            .edge_faces(e as usize)
            .iter()
            .any(|&g| (g as usize) < f && key(&faces[g as usize]) == k);
        if dup {
            out.push(f as u32);
        }
    }
    out
}

/// A vertex is non-manifold when the faces around it fall into more than one fan. Corners
/// (face, vertex) are joined when their faces share an edge at that vertex; a vertex whose
/// corners end in more than one set is non-manifold.
pub(super) fn non_manifold_vertices(t: &Topology, faces: &[[u32; 3]]) -> Vec<u32> {
    let mut corners = crate::mesh::UnionFind::new(faces.len() * 3);
    let corner_of = |f: u32, v: u32| -> Option<u32> {
        faces[f as usize]
            .iter()
            .position(|&w| w == v)
            .map(|i| f * 3 + i as u32)
    };
    for e in 0..t.edges.len() {
        let fs = t.edge_faces(e);
        for v in t.edges[e] {
            let Some(first) = corner_of(fs[0], v) else {
                continue;
            };
            for &g in &fs[1..] {
                if let Some(c) = corner_of(g, v) {
                    corners.union(first, c);
                }
            }
        }
    }
    let mut first_root = vec![u32::MAX; t.vertex_count];
    let mut bad = vec![false; t.vertex_count];
    for (f, face) in faces.iter().enumerate() {
        for (i, &v) in face.iter().enumerate() {
            // A degenerate face visits a vertex twice; its first corner stands for it.
            if face[..i].contains(&v) {
                continue;
            }
            let r = corners.find((f * 3 + i) as u32);
            let slot = &mut first_root[v as usize];
            if *slot == u32::MAX {
                *slot = r;
            } else if *slot != r {
                bad[v as usize] = true;
            }
        }
    }
    (0..t.vertex_count as u32)
        .filter(|&v| bad[v as usize])
        .collect()
}
