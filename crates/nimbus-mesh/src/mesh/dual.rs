//! The dual graph: one node per face, one edge per pair of faces sharing a mesh edge, weighted
//! by the distance between the faces' centroids. Shortest paths in it are the paper's
//! "geodesic distance" between faces (Section III-B); the multi-source and incremental
//! variants serve the top-down and Lloyd segmentations.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::DVec3;

use super::{Mesh, Topology, face_centroids};

/// Face adjacency with centroid-distance weights, in compressed sparse rows.
#[derive(Debug, Clone)]
pub struct DualGraph {
    offsets: Vec<u32>,
    targets: Vec<u32>,
    weights: Vec<f64>,
}

/// A heap entry packed in one word: the f32 bits of the distance (non-negative floats order
/// like their bits) above the face index. The f32 key only orders the queue; distances stay
/// f64, and a face whose distance improves is pushed again, so the result is exact even when
/// rounding pops two nearly equal entries out of order.
type Key = Reverse<u64>;

#[inline]
fn key(d: f64, f: u32) -> Key {
    Reverse(((d as f32).to_bits() as u64) << 32 | u64::from(f))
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
        Self::from_centroids(topology, &face_centroids(mesh))
    }

    /// Builds the graph from the face adjacency of `topology` and the face `centroids` (when
    /// the caller has them already).
    pub fn from_centroids(topology: &Topology, centroids: &[DVec3]) -> Self {
        let nf = topology.face_count();
        let mut offsets = Vec::with_capacity(nf + 1);
        let mut targets = Vec::with_capacity(3 * nf);
        let mut weights = Vec::with_capacity(3 * nf);
        offsets.push(0);
        let mut row: Vec<u32> = Vec::with_capacity(8);
        for f in 0..nf {
            row.clear();
            row.extend_from_slice(topology.face_neighbors(f));
            if row.len() > 1 {
                // Two faces sharing two edges (a fold) need one graph edge.
                row.sort_unstable();
                row.dedup();
            }
            for &g in &row {
                targets.push(g);
                weights.push(centroids[f].distance(centroids[g as usize]));
            }
            offsets.push(targets.len() as u32);
        }
        DualGraph {
            offsets,
            targets,
            weights,
        }
    }

    /// The same adjacency with `weights` in the order [`DualGraph::neighbors`] lists the
    /// entries, face by face (one per directed entry; both directions of an edge must agree,
    /// and weights must be non-negative, for shortest paths to be a distance). Other measures
    /// on the same rows, such as Katz and Tal's angular distance, are built this way.
    ///
    /// # Panics
    /// When `weights` does not hold one weight per entry.
    pub fn with_weights(&self, weights: Vec<f64>) -> DualGraph {
        assert_eq!(weights.len(), self.weights.len(), "one weight per entry");
        DualGraph {
            offsets: self.offsets.clone(),
            targets: self.targets.clone(),
            weights,
        }
    }

    /// The number of nodes (faces).
    pub fn node_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The number of undirected edges (adjacent face pairs).
    pub fn edge_count(&self) -> usize {
        self.targets.len() / 2
    }

    /// The neighbours of face `f` and the distance to each.
    #[inline]
    pub fn neighbors(&self, f: usize) -> impl Iterator<Item = (u32, f64)> + '_ {
        let r = self.offsets[f] as usize..self.offsets[f + 1] as usize;
        self.targets[r.clone()]
            .iter()
            .copied()
            .zip(self.weights[r].iter().copied())
    }

    /// Distances from the nearest of `sources` to every face; infinite in components without a
    /// source.
    pub fn distances_from(&self, sources: &[u32]) -> Vec<f64> {
        let mut dist = vec![f64::INFINITY; self.node_count()];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            dist[s as usize] = 0.0;
            heap.push(key(0.0, s));
        }
        self.run(&mut dist, None, &mut heap);
        dist
    }

    /// Multi-source Dijkstra: for every face, the distance to and the index (into `sources`) of
    /// its nearest source; ties go to the earlier source. Unreached faces get `u32::MAX`.
    pub fn nearest_sources(&self, sources: &[u32]) -> (Vec<f64>, Vec<u32>) {
        let mut dist = vec![f64::INFINITY; self.node_count()];
        let mut label = vec![u32::MAX; self.node_count()];
        let mut heap = BinaryHeap::new();
        for (i, &s) in sources.iter().enumerate() {
            if dist[s as usize] > 0.0 {
                dist[s as usize] = 0.0;
                label[s as usize] = i as u32;
                heap.push(key(0.0, s));
            }
        }
        self.run(&mut dist, Some(&mut label), &mut heap);
        (dist, label)
    }

    /// Adds `source` (with label `id`) to an existing multi-source result: relaxes only faces
    /// that get strictly closer, so the cost is proportional to the region that changes hands.
    pub fn add_source(&self, source: u32, id: u32, dist: &mut [f64], label: &mut [u32]) {
        let mut heap = BinaryHeap::new();
        if dist[source as usize] > 0.0 || label[source as usize] == u32::MAX {
            dist[source as usize] = 0.0;
            label[source as usize] = id;
            heap.push(key(0.0, source));
        }
        self.run(dist, Some(label), &mut heap);
    }

    /// Distances from the nearest of `sources` along paths that never leave the source's
    /// region (`region[f]` labels every face; an edge between two regions is not used).
    /// Infinite for faces whose region holds no source.
    pub fn distances_within(&self, sources: &[u32], region: &[u32]) -> Vec<f64> {
        let mut dist = vec![f64::INFINITY; self.node_count()];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            dist[s as usize] = 0.0;
            heap.push(key(0.0, s));
        }
        self.run_where(&mut dist, None, &mut heap, |f, g| region[f] == region[g]);
        dist
    }

    /// The sum of distances from `source` to every face it reaches, and how many it reaches.
    pub fn distance_sum(&self, source: u32, dist: &mut Vec<f64>) -> (f64, usize) {
        dist.clear();
        dist.resize(self.node_count(), f64::INFINITY);
        let mut heap = BinaryHeap::new();
        dist[source as usize] = 0.0;
        heap.push(key(0.0, source));
        self.run(dist, None, &mut heap);
        dist.iter()
            .filter(|d| d.is_finite())
            .fold((0.0, 0), |(s, n), &d| (s + d, n + 1))
    }

    /// The Dijkstra loop over a seeded heap.
    fn run(&self, dist: &mut [f64], label: Option<&mut [u32]>, heap: &mut BinaryHeap<Key>) {
        self.run_where(dist, label, heap, |_, _| true);
    }

    /// [`DualGraph::run`] using only the edges (f, g) that `usable` allows (monomorphised, so
    /// the unrestricted loop pays nothing for it).
    fn run_where(
        &self,
        dist: &mut [f64],
        mut label: Option<&mut [u32]>,
        heap: &mut BinaryHeap<Key>,
        usable: impl Fn(usize, usize) -> bool,
    ) {
        while let Some(Reverse(packed)) = heap.pop() {
            let f = packed as u32;
            let fu = f as usize;
            let d = dist[fu];
            if ((d as f32).to_bits() as u64) != packed >> 32 {
                // Stale: the face has been pushed again with a smaller distance.
                continue;
            }
            let l = label.as_ref().map(|l| l[fu]);
            let (a, b) = (self.offsets[fu] as usize, self.offsets[fu + 1] as usize);
            for (&g, &w) in self.targets[a..b].iter().zip(&self.weights[a..b]) {
                let nd = d + w;
                let gu = g as usize;
                if nd < dist[gu] && usable(fu, gu) {
                    dist[gu] = nd;
                    if let (Some(lab), Some(l)) = (label.as_deref_mut(), l) {
                        lab[gu] = l;
                    }
                    heap.push(key(nd, g));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn strip_distances_add_up() {
        // A 4x1 grid: 8 faces in a strip.
        let m = shapes::grid(4, 1, |_, _| 0.0);
        let t = Topology::new(&m);
        let g = DualGraph::new(&m, &t);
        let d = g.distances_from(&[0]);
        assert_eq!(d[0], 0.0);
        assert!(d.iter().all(|x| x.is_finite()));
        // Distances grow along the strip.
        assert!(d[7] > d[4] && d[4] > d[1]);
        let (dist, lab) = g.nearest_sources(&[0, 7]);
        assert_eq!(lab[0], 0);
        assert_eq!(lab[7], 1);
        assert!(dist[3] <= d[3]);
        let mut buf = Vec::new();
        let (sum, n) = g.distance_sum(0, &mut buf);
        assert_eq!(n, 8);
        assert!((sum - d.iter().sum::<f64>()).abs() < 1e-12);
    }

    #[test]
    fn region_restricted_distances_do_not_cross_regions() {
        // An 8-face strip split into faces 0..4 and 4..8; a source in the left region only.
        let m = shapes::grid(4, 1, |_, _| 0.0);
        let t = Topology::new(&m);
        let g = DualGraph::new(&m, &t);
        let region = [0, 0, 0, 0, 1, 1, 1, 1];
        let within = g.distances_within(&[0], &region);
        let free = g.distances_from(&[0]);
        assert_eq!(&within[..4], &free[..4]);
        assert!(within[4..].iter().all(|d| d.is_infinite()));
        // Weights scaled by a constant scale every distance.
        let twice: Vec<f64> = (0..g.node_count())
            .flat_map(|f| g.neighbors(f).map(|(_, w)| 2.0 * w).collect::<Vec<_>>())
            .collect();
        let doubled = g.with_weights(twice).distances_from(&[0]);
        for (a, b) in doubled.iter().zip(&free) {
            assert!((a - 2.0 * b).abs() < 1e-12);
        }
    }
}
