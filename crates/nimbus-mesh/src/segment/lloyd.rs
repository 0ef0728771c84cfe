//! Lloyd's algorithm (paper Section III-D): k faces picked at random (or by k-means++), every
//! face joins the nearest centre, then `iterations` rounds of (move each centre to its
//! cluster's centroid, reassign), stopping early when no face changes segment.
//!
//! - [`Distance::Geometric`]: k-means on face centroids weighted by face area. Each round
//!   cannot increase the energy Σ area·|centroid − centre|² (an empty cluster keeps its
//!   centre; a face moves only to a strictly nearer centre).
//! - [`Distance::Geodesic`]: centres are faces. Each round moves a centre to the face of its
//!   cluster nearest (in space) to the cluster's area-weighted centroid ("snapped"), and faces
//!   are assigned by a multi-source Dijkstra on the dual graph, so every segment is connected.
//!   Faces in components that hold no centre join the geometrically nearest one.
//!
//! The paper's N is `iterations`: N = 0 is the assignment to the initial faces alone.

use glam::DVec3;
use rayon::prelude::*;

use super::top_down::{self, TopDownParams, fill_unreached, sample_distinct};
use super::{Distance, Result, SegmentMesh, Segmentation};
use nimbus_base::rng::WyRand;

nimbus_base::names::named_enum!(
    /// How the initial faces are chosen.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Init("init") {
        /// k distinct faces uniformly at random (the paper).
        #[default]
        Random = "random",
        /// k-means++: each next face with probability proportional to area × squared distance
        /// to the nearest chosen centre.
        PlusPlus = "kmeans++" | "plus-plus",
        /// The top-down representatives with the same distance (the face of least total
        /// distance, then farthest points): deterministic, and it starts a centre at the tip of
        /// every protruding part (Katz and Tal's initialisation).
        Farthest = "farthest",
    }
);

nimbus_base::names::named_enum!(
    /// Where a graph-distance (geodesic, angular) round moves each centre.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Centre("centre") {
        /// The cluster's face farthest (in the same distance) from the cluster's boundary: its
        /// innermost face, which stays inside a curved or thin part where the centroid may lie
        /// off the surface or in another part.
        #[default]
        Inner = "inner",
        /// The cluster's face nearest (in space) to its area-weighted centroid.
        Snap = "snap",
    }
);

/// Parameters of [`segment`].
#[derive(Debug, Clone, PartialEq)]
pub struct LloydParams {
    /// The number of clusters.
    pub k: usize,
    /// Refinement rounds after the initial assignment (the paper's N).
    pub iterations: usize,
    /// Geometric or geodesic.
    pub distance: Distance,
    /// Initialisation.
    pub init: Init,
    /// Random seed.
    pub seed: u64,
    /// Centre update for graph distances.
    pub centre: Centre,
}

impl LloydParams {
    /// Defaults: random init, seed 0, N = 10, innermost centres.
    pub fn new(k: usize, distance: Distance) -> Self {
        LloydParams {
            k,
            iterations: 10,
            distance,
            init: Init::Random,
            seed: 0,
            centre: Centre::Inner,
        }
    }
}

/// A Lloyd run: the labels plus the energy after each assignment (geometric only).
#[derive(Debug, Clone)]
pub struct LloydResult {
    /// The labelling.
    pub segmentation: Segmentation,
    /// Energy Σ area·|c − centre|² after the initial assignment and after each round
    /// (geometric distance via [`run`]; empty for geodesic and from [`segment`]).
    pub energies: Vec<f64>,
    /// Rounds actually run (fewer than asked when the assignment stopped changing).
    pub rounds: usize,
}

/// Segments `sm` with Lloyd's algorithm.
///
/// # Errors
/// [`super::SegmentError::BadK`] for k outside 1..=faces.
pub fn segment(sm: &SegmentMesh<'_>, p: &LloydParams) -> Result<Segmentation> {
    run_traced(sm, p, false).map(|r| r.segmentation)
}

/// Like [`segment`], with the energy trace.
///
/// # Errors
/// As [`segment`].
pub fn run(sm: &SegmentMesh<'_>, p: &LloydParams) -> Result<LloydResult> {
    run_traced(sm, p, true)
}

/// [`run`], with the energy trace only when `trace` (it costs a pass per round).
fn run_traced(sm: &SegmentMesh<'_>, p: &LloydParams, trace: bool) -> Result<LloydResult> {
    sm.check_k(p.k)?;
    let seeds = initial_faces(sm, p.k, p.init, p.distance, p.seed)?;
    Ok(match p.distance {
        Distance::Geometric => geometric(sm, &seeds, p.iterations, trace),
        graph => geodesic(sm, graph, seeds, p.iterations, p.centre),
    })
}

/// The initial faces (`distance` matters only to [`Init::Farthest`]).
///
/// # Errors
/// [`super::SegmentError::BadK`] for k outside 1..=faces.
pub fn initial_faces(
    sm: &SegmentMesh<'_>,
    k: usize,
    init: Init,
    distance: Distance,
    seed: u64,
) -> Result<Vec<u32>> {
    sm.check_k(k)?;
    let nf = sm.face_count();
    let mut rng = WyRand::new(seed ^ 0x1170_7d00);
    Ok(match init {
        Init::Random => {
            let pool: Vec<u32> = (0..nf as u32).collect();
            sample_distinct(&pool, k, &mut rng)
        }
        Init::Farthest => {
            let td = TopDownParams {
                seed,
                ..TopDownParams::new(k, distance)
            };
            top_down::run(sm, &td)?.representatives
        }
        Init::PlusPlus => {
            let c = sm.centroids();
            let a = sm.areas();
            let mut chosen = vec![(rng.next_u64() % nf as u64) as u32];
            let mut d2: Vec<f64> = c
                .iter()
                .map(|x| x.distance_squared(c[chosen[0] as usize]))
                .collect();
            while chosen.len() < k {
                let total: f64 = d2.iter().zip(a).map(|(d, a)| d * a).sum();
                let next = if total > 0.0 {
                    let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * total;
                    let mut acc = 0.0;
                    let mut pick = None;
                    for f in 0..nf {
                        acc += d2[f] * a[f];
                        if acc > u && d2[f] > 0.0 {
                            pick = Some(f as u32);
                            break;
                        }
                    }
                    pick.unwrap_or_else(|| first_unchosen(nf, &chosen))
                } else {
                    first_unchosen(nf, &chosen)
                };
                chosen.push(next);
                let cn = c[next as usize];
                for (d, x) in d2.iter_mut().zip(c) {
                    *d = d.min(x.distance_squared(cn));
                }
            }
            chosen
        }
    })
}

fn first_unchosen(nf: usize, chosen: &[u32]) -> u32 {
    (0..nf as u32).find(|f| !chosen.contains(f)).unwrap_or(0)
}

/// Nearest centre of each face (ties to the lower index), in parallel.
fn assign(c: &[DVec3], centres: &[DVec3], label: &mut [u32]) -> bool {
    label
        .par_iter_mut()
        .zip(c.par_iter())
        .map(|(l, &x)| {
            let mut best = (f64::INFINITY, 0u32);
            for (i, &m) in centres.iter().enumerate() {
                let d = x.distance_squared(m);
                if d < best.0 {
                    best = (d, i as u32);
                }
            }
            // Keep the current centre on a tie, so the energy cannot go up.
            let cur = *l as usize;
            if cur < centres.len() && x.distance_squared(centres[cur]) <= best.0 {
                return false;
            }
            let changed = *l != best.1;
            *l = best.1;
            changed
        })
        .reduce(|| false, |a, b| a || b)
}

fn energy(sm: &SegmentMesh<'_>, centres: &[DVec3], label: &[u32]) -> f64 {
    sm.centroids()
        .iter()
        .zip(sm.areas())
        .zip(label)
        .map(|((x, a), &l)| a * x.distance_squared(centres[l as usize]))
        .sum()
}

/// Area-weighted centroid of each cluster (`None` for an empty or zero-area cluster).
fn cluster_means(sm: &SegmentMesh<'_>, k: usize, label: &[u32]) -> Vec<Option<DVec3>> {
    let mut sum = vec![DVec3::ZERO; k];
    let mut w = vec![0.0; k];
    for ((x, a), &l) in sm.centroids().iter().zip(sm.areas()).zip(label) {
        sum[l as usize] += *x * *a;
        w[l as usize] += a;
    }
    sum.iter()
        .zip(&w)
        .map(|(s, &w)| (w > 0.0).then(|| *s / w))
        .collect()
}

fn geometric(sm: &SegmentMesh<'_>, seeds: &[u32], iterations: usize, trace: bool) -> LloydResult {
    let c = sm.centroids();
    let k = seeds.len();
    let mut centres: Vec<DVec3> = seeds.iter().map(|&f| c[f as usize]).collect();
    let mut label = vec![u32::MAX; c.len()];
    assign(c, &centres, &mut label);
    let mut energies = Vec::new();
    if trace {
        energies.push(energy(sm, &centres, &label));
    }
    let mut rounds = 0;
    for _ in 0..iterations {
        for (m, new) in centres.iter_mut().zip(cluster_means(sm, k, &label)) {
            if let Some(n) = new {
                *m = n;
            }
        }
        rounds += 1;
        let changed = assign(c, &centres, &mut label);
        if trace {
            energies.push(energy(sm, &centres, &label));
        }
        if !changed {
            break;
        }
    }
    LloydResult {
        segmentation: Segmentation::from_labels(label),
        energies,
        rounds,
    }
}

fn geodesic(
    sm: &SegmentMesh<'_>,
    distance: Distance,
    mut centres: Vec<u32>,
    iterations: usize,
    centre: Centre,
) -> LloydResult {
    let g = sm.graph_for(distance).expect("a graph distance");
    let c = sm.centroids();
    let k = centres.len();
    let (_, mut label) = g.nearest_sources(&centres);
    fill_unreached(sm, &centres, &mut label);
    let mut rounds = 0;
    for _ in 0..iterations {
        // Innermost faces first; snapping serves the clusters that have none (no boundary)
        // and every cluster with `Centre::Snap`.
        let inner = match centre {
            Centre::Inner => innermost(g, &label, k),
            Centre::Snap => vec![None; k],
        };
        let means = cluster_means(sm, k, &label);
        let mut best = vec![(f64::INFINITY, u32::MAX); k];
        for (f, &l) in label.iter().enumerate() {
            if inner[l as usize].is_some() {
                continue;
            }
            if let Some(m) = means[l as usize] {
                let d = c[f].distance_squared(m);
                if d < best[l as usize].0 {
                    best[l as usize] = (d, f as u32);
                }
            }
        }
        for ((c, inner), (_, snapped)) in centres.iter_mut().zip(inner).zip(&best) {
            if let Some(f) = inner {
                *c = f;
            } else if *snapped != u32::MAX {
                *c = *snapped;
            }
        }
        rounds += 1;
        let (_, mut next) = g.nearest_sources(&centres);
        fill_unreached(sm, &centres, &mut next);
        let changed = next != label;
        label = next;
        if !changed {
            break;
        }
    }
    LloydResult {
        segmentation: Segmentation::from_labels(label),
        energies: Vec::new(),
        rounds,
    }
}

/// Per cluster, the face farthest from the cluster's boundary (faces with a neighbour in
/// another cluster), measured along `g` without leaving the cluster; `None` for a cluster
/// with no boundary (a whole component). Ties go to the lowest face index.
fn innermost(g: &crate::mesh::DualGraph, label: &[u32], k: usize) -> Vec<Option<u32>> {
    let boundary: Vec<u32> = (0..label.len())
        .filter(|&f| g.neighbors(f).any(|(h, _)| label[h as usize] != label[f]))
        .map(|f| f as u32)
        .collect();
    let dist = g.distances_within(&boundary, label);
    let mut best: Vec<Option<(f64, u32)>> = vec![None; k];
    for (f, (&d, &l)) in dist.iter().zip(label).enumerate() {
        if d.is_finite() && best[l as usize].is_none_or(|(bd, _)| d > bd) {
            best[l as usize] = Some((d, f as u32));
        }
    }
    best.into_iter().map(|b| b.map(|(_, f)| f)).collect()
}
