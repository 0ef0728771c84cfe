//! Segmentation tests: the four algorithms on shapes with known answers, bad input, the
//! benchmark metrics on hand-computed cases, the curvature estimator against analytic meshes,
//! the `segment`/`eval` commands, scene jobs, and runs on the shared real data.

mod algorithms;
pub(crate) mod cli;
mod curvature;
mod data;
mod metrics;

use glam::DVec3;
use nimbus::mesh::{Mesh, shapes};

/// Two unit icospheres, centred 10 apart along x: one mesh, two components.
pub fn two_blobs(subdivisions: u32) -> Mesh {
    let a = shapes::icosphere(subdivisions);
    let n = a.vertex_count() as u32;
    let mut p = a.positions().to_vec();
    p.extend(
        a.positions()
            .iter()
            .map(|&q| q + DVec3::new(10.0, 0.0, 0.0)),
    );
    let mut f = a.faces().to_vec();
    f.extend(a.faces().iter().map(|t| t.map(|v| v + n)));
    Mesh::new(p, f).unwrap()
}

/// Whether every segment of `labels` is edge-connected on `mesh`.
pub fn segments_connected(mesh: &Mesh, labels: &[u32]) -> bool {
    let t = nimbus::mesh::Topology::new(mesh);
    let k = labels.iter().max().map_or(0, |&m| m as usize + 1);
    let mut seen = vec![false; labels.len()];
    let mut pieces = vec![0; k];
    for s in 0..labels.len() {
        if seen[s] {
            continue;
        }
        pieces[labels[s] as usize] += 1;
        let mut stack = vec![s];
        seen[s] = true;
        while let Some(f) = stack.pop() {
            for &g in t.face_neighbors(f) {
                let g = g as usize;
                if !seen[g] && labels[g] == labels[f] {
                    seen[g] = true;
                    stack.push(g);
                }
            }
        }
    }
    pieces.iter().all(|&p| p == 1)
}
