//! The Princeton Segmentation Benchmark's metrics, computed as its `segEval` program does
//! (see `docs/segmentation.md`): all are errors, 0 for identical segmentations.
//!
//! - **Rand index** error: the fraction of face pairs on which the two disagree. segEval
//!   divides by N·⌊(N−1)/2⌋ (an integer halving); [`RandIndex::Benchmark`] copies that,
//!   [`RandIndex::Exact`] divides by C(N, 2).
//! - **Cut discrepancy**: pooled mean edge-graph distance from each cut vertex of one side to
//!   the other side's cut, over the mean radius R (area-weighted mean distance of face
//!   centroids to the surface centroid). `None` when either side has no cut.
//! - **Hamming distance** on areas, with its missing rate Rm and false-alarm rate Rf.
//! - **Consistency errors** GCE and LCE (Martin et al.), area flavour (the paper's plots) and
//!   face-count flavour; both 0 when either side has one segment or one segment per face.

use std::collections::HashMap;

use glam::DVec3;

use super::labels::canonicalize;
use crate::mesh::{Mesh, Topology, face_areas, face_centroids};

/// How the Rand index is normalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RandIndex {
    /// segEval's D / (N·⌊(N−1)/2⌋).
    #[default]
    Benchmark,
    /// The textbook D / C(N, 2).
    Exact,
}

/// The scores of one computed segmentation against one reference.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Scores {
    /// Rand index error (1 − RI).
    #[serde(rename = "RI")]
    pub ri: f64,
    /// Cut discrepancy (`None` when undefined).
    #[serde(rename = "CD")]
    pub cd: Option<f64>,
    /// Hamming distance, (Rm + Rf) / 2.
    #[serde(rename = "HD")]
    pub hd: f64,
    /// Missing rate.
    #[serde(rename = "Rm")]
    pub rm: f64,
    /// False-alarm rate.
    #[serde(rename = "Rf")]
    pub rf: f64,
    /// Global consistency error, area flavour.
    #[serde(rename = "GCE")]
    pub gce: f64,
    /// Local consistency error, area flavour.
    #[serde(rename = "LCE")]
    pub lce: f64,
    /// Global consistency error, face-count flavour.
    #[serde(rename = "GCEf")]
    pub gce_f: f64,
    /// Local consistency error, face-count flavour.
    #[serde(rename = "LCEf")]
    pub lce_f: f64,
}

/// What the metrics need from a mesh, computed once for many comparisons.
#[derive(Debug, Clone)]
pub struct EvalMesh {
    areas: Vec<f64>,
    /// Vertex graph with Euclidean edge lengths (CSR).
    offsets: Vec<u32>,
    targets: Vec<u32>,
    lengths: Vec<f64>,
    /// Faces of each edge (CSR over the topology's edges), and the edges' vertices.
    edge_faces: Vec<Vec<u32>>,
    edges: Vec<[u32; 2]>,
    radius: f64,
}

impl EvalMesh {
    /// Prepares `mesh`.
    pub fn new(mesh: &Mesh) -> Self {
        let t = Topology::new(mesh);
        let p = mesh.positions();
        let nv = mesh.vertex_count();
        let mut offsets = Vec::with_capacity(nv + 1);
        let mut targets = Vec::new();
        let mut lengths = Vec::new();
        offsets.push(0);
        for v in 0..nv {
            for &u in t.vertex_neighbors(v) {
                targets.push(u);
                lengths.push(p[v].distance(p[u as usize]));
            }
            offsets.push(targets.len() as u32);
        }
        let areas = face_areas(mesh);
        let total: f64 = areas.iter().sum();
        let cents = face_centroids(mesh);
        let centre: DVec3 = if total > 0.0 {
            cents
                .iter()
                .zip(&areas)
                .map(|(c, a)| *c * *a)
                .sum::<DVec3>()
                / total
        } else {
            DVec3::ZERO
        };
        let radius = if total > 0.0 {
            cents
                .iter()
                .zip(&areas)
                .map(|(c, a)| a * c.distance(centre))
                .sum::<f64>()
                / total
        } else {
            0.0
        };
        EvalMesh {
            areas,
            offsets,
            targets,
            lengths,
            edge_faces: (0..t.edge_count())
                .map(|e| t.edge_faces(e).to_vec())
                .collect(),
            edges: t.edges().to_vec(),
            radius,
        }
    }

    /// The number of faces.
    pub fn face_count(&self) -> usize {
        self.areas.len()
    }

    /// Vertices on a cut: endpoints of edges with faces in different segments.
    fn cut_vertices(&self, labels: &[u32]) -> Vec<u32> {
        let mut on = vec![false; self.offsets.len() - 1];
        for (e, fs) in self.edge_faces.iter().enumerate() {
            if fs
                .iter()
                .any(|&f| labels[f as usize] != labels[fs[0] as usize])
            {
                on[self.edges[e][0] as usize] = true;
                on[self.edges[e][1] as usize] = true;
            }
        }
        (0..on.len() as u32).filter(|&v| on[v as usize]).collect()
    }

    /// Edge-graph distance of every vertex to the nearest of `sources`.
    fn distances(&self, sources: &[u32]) -> Vec<f64> {
        use std::cmp::Reverse;
        let n = self.offsets.len() - 1;
        let mut dist = vec![f64::INFINITY; n];
        let mut heap = std::collections::BinaryHeap::new();
        for &s in sources {
            dist[s as usize] = 0.0;
            heap.push(Reverse((0u64, s)));
        }
        while let Some(Reverse((bits, v))) = heap.pop() {
            let d = f64::from_bits(bits);
            if d > dist[v as usize] {
                continue;
            }
            let r = self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize;
            for (&u, &w) in self.targets[r.clone()].iter().zip(&self.lengths[r]) {
                let nd = d + w;
                if nd < dist[u as usize] {
                    dist[u as usize] = nd;
                    heap.push(Reverse((nd.to_bits(), u)));
                }
            }
        }
        dist
    }

    /// Cut discrepancy of `a` against `b` (`None` when either has no cut).
    pub fn cut_discrepancy(&self, a: &[u32], b: &[u32]) -> Option<f64> {
        let (ca, cb) = (self.cut_vertices(a), self.cut_vertices(b));
        if ca.is_empty() || cb.is_empty() || self.radius <= 0.0 {
            return None;
        }
        let (da, db) = (self.distances(&ca), self.distances(&cb));
        let sum: f64 = cb.iter().map(|&v| da[v as usize]).sum::<f64>()
            + ca.iter().map(|&v| db[v as usize]).sum::<f64>();
        let mean = sum / (ca.len() + cb.len()) as f64;
        mean.is_finite().then_some(mean / self.radius)
    }

    /// All scores of `computed` against `reference` (labels may be any integers).
    ///
    /// # Panics
    /// When either labelling does not have one label per face.
    pub fn score(&self, computed: &[u32], reference: &[u32], ri: RandIndex) -> Scores {
        let n = self.face_count();
        assert!(
            computed.len() == n && reference.len() == n,
            "one label per face"
        );
        let mut s1 = computed.to_vec();
        let mut s2 = reference.to_vec();
        let k1 = canonicalize(&mut s1);
        let k2 = canonicalize(&mut s2);
        // Contingency: face counts and areas per (s1, s2) pair.
        let mut joint: HashMap<(u32, u32), (u64, f64)> = HashMap::new();
        let mut c1 = vec![(0u64, 0.0f64); k1];
        let mut c2 = vec![(0u64, 0.0f64); k2];
        for f in 0..n {
            let a = self.areas[f];
            let e = joint.entry((s1[f], s2[f])).or_insert((0, 0.0));
            e.0 += 1;
            e.1 += a;
            c1[s1[f] as usize].0 += 1;
            c1[s1[f] as usize].1 += a;
            c2[s2[f] as usize].0 += 1;
            c2[s2[f] as usize].1 += a;
        }
        let ri_err = rand_from_counts(
            n,
            c1.iter().map(|c| c.0),
            c2.iter().map(|c| c.0),
            joint.values().map(|c| c.0),
            ri,
        );
        // Hamming.
        let total: f64 = self.areas.iter().sum();
        let mut best_for_2 = vec![0.0f64; k2];
        let mut best_for_1 = vec![0.0f64; k1];
        for (&(i, j), &(_, a)) in &joint {
            best_for_2[j as usize] = best_for_2[j as usize].max(a);
            best_for_1[i as usize] = best_for_1[i as usize].max(a);
        }
        let (rm, rf) = if total > 0.0 {
            (
                (total - best_for_2.iter().sum::<f64>()) / total,
                (total - best_for_1.iter().sum::<f64>()) / total,
            )
        } else {
            (0.0, 0.0)
        };
        // Consistency errors.
        let trivial = |k: usize| k == 1 || k == n;
        let (mut gce, mut lce, mut gce_f, mut lce_f) = (0.0, 0.0, 0.0, 0.0);
        if !trivial(k1) && !trivial(k2) {
            let (mut e12, mut e21, mut l) = (0.0, 0.0, 0.0);
            let (mut e12f, mut e21f, mut lf) = (0.0, 0.0, 0.0);
            for f in 0..n {
                let (i, j) = (s1[f] as usize, s2[f] as usize);
                let (cnt, ar) = joint[&(s1[f], s2[f])];
                let a12 = if c1[i].1 > 0.0 {
                    (c1[i].1 - ar) / c1[i].1
                } else {
                    0.0
                };
                let a21 = if c2[j].1 > 0.0 {
                    (c2[j].1 - ar) / c2[j].1
                } else {
                    0.0
                };
                let f12 = (c1[i].0 - cnt) as f64 / c1[i].0 as f64;
                let f21 = (c2[j].0 - cnt) as f64 / c2[j].0 as f64;
                e12 += a12;
                e21 += a21;
                l += a12.min(a21);
                e12f += f12;
                e21f += f21;
                lf += f12.min(f21);
            }
            let nf = n as f64;
            gce = f64::min(e12, e21) / nf;
            lce = l / nf;
            gce_f = f64::min(e12f, e21f) / nf;
            lce_f = lf / nf;
        }
        Scores {
            ri: ri_err,
            cd: self.cut_discrepancy(&s1, &s2),
            hd: 0.5 * (rm + rf),
            rm,
            rf,
            gce,
            lce,
            gce_f,
            lce_f,
        }
    }

    /// The Rand index error alone of `computed` against each of `references`, averaged: the
    /// headline metric without the cost of the cut discrepancy (for parameter sweeps).
    ///
    /// # Panics
    /// When `references` is empty or a labelling has the wrong length.
    pub fn rand_error_all(&self, computed: &[u32], references: &[Vec<u32>], ri: RandIndex) -> f64 {
        assert!(!references.is_empty(), "at least one reference");
        let total: f64 = references.iter().map(|r| rand_error(computed, r, ri)).sum();
        total / references.len() as f64
    }

    /// Scores against several references, averaged (cut discrepancy over the references where
    /// it is defined; `None` when it is defined for none).
    ///
    /// # Panics
    /// When `references` is empty or a labelling has the wrong length.
    pub fn score_all(&self, computed: &[u32], references: &[Vec<u32>], ri: RandIndex) -> Scores {
        assert!(!references.is_empty(), "at least one reference");
        let all: Vec<Scores> = references
            .iter()
            .map(|r| self.score(computed, r, ri))
            .collect();
        mean_scores(&all)
    }
}

/// The Rand index error of `computed` against `reference` (labels may be any integers).
///
/// # Panics
/// When the two labellings differ in length.
pub fn rand_error(computed: &[u32], reference: &[u32], ri: RandIndex) -> f64 {
    assert_eq!(computed.len(), reference.len(), "one label per face");
    let (mut s1, mut s2) = (computed.to_vec(), reference.to_vec());
    let k1 = canonicalize(&mut s1);
    let k2 = canonicalize(&mut s2);
    let (mut c1, mut c2) = (vec![0u64; k1], vec![0u64; k2]);
    let mut joint: HashMap<(u32, u32), u64> = HashMap::new();
    for (&a, &b) in s1.iter().zip(&s2) {
        c1[a as usize] += 1;
        c2[b as usize] += 1;
        *joint.entry((a, b)).or_insert(0) += 1;
    }
    rand_from_counts(
        s1.len(),
        c1.into_iter(),
        c2.into_iter(),
        joint.into_values(),
        ri,
    )
}

/// D / normaliser from the segment sizes of both sides and their intersections.
fn rand_from_counts(
    n: usize,
    c1: impl Iterator<Item = u64>,
    c2: impl Iterator<Item = u64>,
    joint: impl Iterator<Item = u64>,
    ri: RandIndex,
) -> f64 {
    let pairs = |x: u64| -> u128 { u128::from(x) * u128::from(x.saturating_sub(1)) / 2 };
    let sum1: u128 = c1.map(pairs).sum();
    let sum2: u128 = c2.map(pairs).sum();
    let sum12: u128 = joint.map(pairs).sum();
    let disagree = (sum1 + sum2 - 2 * sum12) as f64;
    let nn = n as u64;
    let denom = match ri {
        RandIndex::Benchmark => (nn as f64) * ((nn.saturating_sub(1)) / 2) as f64,
        RandIndex::Exact => (nn as f64) * (nn.saturating_sub(1)) as f64 / 2.0,
    };
    if denom > 0.0 { disagree / denom } else { 0.0 }
}

/// The mean of several score sets (cut discrepancy over those where it is defined).
pub fn mean_scores(all: &[Scores]) -> Scores {
    let n = all.len().max(1) as f64;
    let mean = |f: fn(&Scores) -> f64| all.iter().map(f).sum::<f64>() / n;
    let cds: Vec<f64> = all.iter().filter_map(|s| s.cd).collect();
    Scores {
        ri: mean(|s| s.ri),
        cd: (!cds.is_empty()).then(|| cds.iter().sum::<f64>() / cds.len() as f64),
        hd: mean(|s| s.hd),
        rm: mean(|s| s.rm),
        rf: mean(|s| s.rf),
        gce: mean(|s| s.gce),
        lce: mean(|s| s.lce),
        gce_f: mean(|s| s.gce_f),
        lce_f: mean(|s| s.lce_f),
    }
}
