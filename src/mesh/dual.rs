//! The dual graph: one node per face, one edge per pair of faces sharing a mesh edge, weighted
//! by the distance between the faces' centroids. Shortest paths in it are the paper's
//! "geodesic distance" between faces (Section III-B).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::{Mesh, Topology, face_centroids};

/// Face adjacency with centroid distances, in compressed sparse rows.
#[derive(Debug, Clone)]
pub struct DualGraph {
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    weights: Vec<f64>,
}

impl DualGraph {
    /// Builds the dual graph of `mesh` from its topology.
    ///
    /// # Panics
    /// When `topology` was built from a mesh with a different number of faces.
    pub fn new(mesh: &Mesh, topology: &Topology) -> Self {
        assert_eq!(
            mesh.face_count(),
            topology.face_count(),
            "topology of another mesh"
        );
        let centroids = face_centroids(mesh);
        let nf = mesh.face_count();
        let mut offsets = Vec::with_capacity(nf + 1);
        let mut neighbors = Vec::new();
        let mut weights = Vec::new();
        offsets.push(0);
        neighbors.reserve(nf * 3);
        for f in 0..nf {
            let start = neighbors.len();
            neighbors.extend_from_slice(topology.face_neighbors(f));
            // Two faces can share two edges (a fold); one dual edge is enough.
            neighbors[start..].sort_unstable();
            let mut kept = start;
            for i in start..neighbors.len() {
                if i == start || neighbors[i] != neighbors[kept - 1] {
                    neighbors[kept] = neighbors[i];
                    kept += 1;
                }
            }
            neighbors.truncate(kept);
            for &g in &neighbors[start..] {
                weights.push(centroids[f].distance(centroids[g as usize]));
            }
            offsets.push(neighbors.len() as u32);
        }
        DualGraph {
            offsets,
            neighbors,
            weights,
        }
    }

    /// The number of nodes (faces).
    pub fn node_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The number of undirected edges (adjacent face pairs).
    pub fn edge_count(&self) -> usize {
        self.neighbors.len() / 2
    }

    /// The neighbours of face `f` with the centroid distance to each.
    pub fn neighbors(&self, f: usize) -> impl Iterator<Item = (u32, f64)> + '_ {
        let r = self.offsets[f] as usize..self.offsets[f + 1] as usize;
        self.neighbors[r.clone()]
            .iter()
            .copied()
            .zip(self.weights[r].iter().copied())
    }

    /// Shortest-path distances from the nearest of `sources` to every face (Dijkstra);
    /// `f64::INFINITY` for faces in other components.
    ///
    /// # Panics
    /// When a source is not a face index.
    pub fn distances_from(&self, sources: &[u32]) -> Vec<f64> {
        let mut dist = vec![f64::INFINITY; self.node_count()];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            dist[s as usize] = 0.0;
            heap.push(Entry(0.0, s));
        }
        while let Some(Entry(d, f)) = heap.pop() {
            if d > dist[f as usize] {
                continue;
            }
            for (g, w) in self.neighbors(f as usize) {
                let nd = d + w;
                if nd < dist[g as usize] {
                    dist[g as usize] = nd;
                    heap.push(Entry(nd, g));
                }
            }
        }
        dist
    }
}

/// A heap entry ordered so the smallest distance pops first.
#[derive(PartialEq)]
struct Entry(f64, u32);

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .0
            .total_cmp(&self.0)
            .then_with(|| other.1.cmp(&self.1))
    }
}
