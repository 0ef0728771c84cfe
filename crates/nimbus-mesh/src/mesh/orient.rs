//! Orientation: whether neighbouring faces wind consistently, and a repair that flips faces
//! so each orientable component is consistent.
//!
//! Two faces on a manifold edge agree when they walk it in opposite directions. Propagating
//! "same or flipped" across manifold edges from a seed face either labels a whole component
//! without contradiction (orientable) or finds one (a Möbius-like component). Non-manifold
//! edges are not used for propagation: with three or more faces there is no right answer.

use super::{Mesh, Topology, geometry::signed_volume};

/// The result of [`analyze`].
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationReport {
    /// Manifold edges whose two faces wind the same way (as stored).
    pub inconsistent_edges: usize,
    /// Per component: whether it can be oriented consistently.
    pub orientable: Vec<bool>,
    /// Faces to flip so every orientable component is consistent. Within a closed component
    /// the result has outward normals (positive volume); within an open one, the choice that
    /// flips the fewest faces.
    pub flip: Vec<bool>,
}

impl OrientationReport {
    /// Whether the stored winding is already consistent everywhere.
    pub fn is_consistent(&self) -> bool {
        self.inconsistent_edges == 0
    }

    /// The number of faces the repair flips.
    pub fn flipped_faces(&self) -> usize {
        self.flip.iter().filter(|&&f| f).count()
    }
}

/// Checks the winding of `mesh` and works out the per-component repair.
pub fn analyze(mesh: &Mesh, topology: &Topology) -> OrientationReport {
    let nf = mesh.face_count();
    let mut inconsistent_edges = 0;
    for e in 0..topology.edge_count() {
        let dirs = topology.edge_face_directions(e);
        if dirs.len() == 2 && dirs[0] == dirs[1] {
            inconsistent_edges += 1;
        }
    }
    let comps = topology.face_components();
    let mut orientable = vec![true; topology.component_count()];
    // flip[f] relative to the component's seed; `None` until visited.
    let mut state: Vec<Option<bool>> = vec![None; nf];
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); topology.component_count()];
    let mut stack = Vec::new();
    for seed in 0..nf {
        if state[seed].is_some() {
            continue;
        }
        state[seed] = Some(false);
        stack.push(seed as u32);
        while let Some(f) = stack.pop() {
            let f = f as usize;
            members[comps[f] as usize].push(f as u32);
            let sf = state[f].unwrap_or(false);
            for e in topology.face_edges(f) {
                if e == super::topology::NO_EDGE {
                    continue;
                }
                let faces = topology.edge_faces(e as usize);
                if faces.len() != 2 || faces[0] == faces[1] {
                    continue;
                }
                let dirs = topology.edge_face_directions(e as usize);
                let (g, same) = if faces[0] as usize == f {
                    (faces[1] as usize, dirs[0] == dirs[1])
                } else {
                    (faces[0] as usize, dirs[0] == dirs[1])
                };
                // Walking the edge the same way means one of the two must flip.
                let want = sf ^ same;
                match state[g] {
                    None => {
                        state[g] = Some(want);
                        stack.push(g as u32);
                    }
                    Some(have) if have != want => orientable[comps[f] as usize] = false,
                    Some(_) => {}
                }
            }
        }
    }
    let mut flip: Vec<bool> = state.iter().map(|s| s.unwrap_or(false)).collect();
    for (c, faces) in members.iter().enumerate() {
        if !orientable[c] {
            // No consistent choice exists; leave the component as stored.
            for &f in faces {
                flip[f as usize] = false;
            }
            continue;
        }
        let closed = faces.iter().all(|&f| {
            topology.face_edges(f as usize).iter().all(|&e| {
                e != super::topology::NO_EDGE && topology.edge_faces(e as usize).len() == 2
            })
        });
        let invert = if closed {
            let oriented = faces.iter().map(|&f| f as usize);
            let vol: f64 = signed_volume(mesh, oriented.clone().filter(|&f| !flip[f]))
                - signed_volume(mesh, oriented.filter(|&f| flip[f]));
            vol < 0.0
        } else {
            let flipped = faces.iter().filter(|&&f| flip[f as usize]).count();
            flipped * 2 > faces.len()
        };
        if invert {
            for &f in faces {
                flip[f as usize] = !flip[f as usize];
            }
        }
    }
    OrientationReport {
        inconsistent_edges,
        orientable,
        flip,
    }
}

/// `mesh` with each orientable component consistently wound (see [`OrientationReport::flip`]).
pub fn reorient(mesh: &Mesh, topology: &Topology) -> (Mesh, OrientationReport) {
    let report = analyze(mesh, topology);
    (mesh.with_flipped(&report.flip), report)
}
