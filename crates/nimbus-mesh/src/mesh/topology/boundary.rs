//! Boundary loops: chains of edges with a single face.

use super::{Topology, exclusive_prefix};

/// Walks the boundary edges into chains: from a vertex, leave by any unused boundary edge
/// until the chain returns to its start or runs out.
pub(super) fn boundary_loops(t: &Topology) -> Vec<Vec<u32>> {
    let boundary: Vec<usize> = t.boundary_edges().collect();
    if boundary.is_empty() {
        return Vec::new();
    }
    let nv = t.vertex_count;
    let mut degree = vec![0u32; nv];
    for &e in &boundary {
        let [a, b] = t.edges[e];
        degree[a as usize] += 1;
        degree[b as usize] += 1;
    }
    let offsets = exclusive_prefix(&degree);
    let mut cursor = offsets.clone();
    let mut incident = vec![0u32; offsets[nv] as usize];
    for (k, &e) in boundary.iter().enumerate() {
        for v in t.edges[e] {
            incident[cursor[v as usize] as usize] = k as u32;
            cursor[v as usize] += 1;
        }
    }
    let mut used = vec![false; boundary.len()];
    // Per vertex, how far its incident list has been consumed, so the walk stays linear.
    let mut next = offsets.clone();
    let mut loops = Vec::new();
    for start_k in 0..boundary.len() {
        if used[start_k] {
            continue;
        }
        used[start_k] = true;
        let [start, mut at] = t.edges[boundary[start_k]];
        let mut chain = vec![start];
        while at != start {
            chain.push(at);
            let a = at as usize;
            let mut found = None;
            while next[a] < offsets[a + 1] {
                let k = incident[next[a] as usize] as usize;
                next[a] += 1;
                if !used[k] {
                    found = Some(k);
                    break;
                }
            }
            let Some(k) = found else { break };
            used[k] = true;
            let [x, y] = t.edges[boundary[k]];
            at = if x == at { y } else { x };
        }
        loops.push(chain);
    }
    loops
}
