//! Top-down k representatives (paper Section III-B, after Katz and Tal).
//!
//! 1. The first representative minimises the sum of distances to all faces.
//! 2. Each next one maximises its minimum distance to those already chosen (farthest point).
//! 3. Every face joins its nearest representative (ties to the earlier one).
//!
//! Distances are [`Distance::Geometric`] (centroid to centroid) or [`Distance::Geodesic`]
//! (shortest paths on the dual graph, edge weight = centroid distance).
//!
//! **The first pick.** Done exactly it is quadratic (F distance sums; for geodesic F Dijkstra
//! runs). Meshes with at most [`TopDownParams::exact_max_faces`] faces get the exact pick.
//! Larger ones get an estimate: every face's sum is estimated by a quadrature over `samples`
//! well-spread target faces (farthest-point samples by centroid distance from a seeded
//! start, each weighted by the number of faces nearest to it; for geodesic distance one
//! Dijkstra per target, by symmetry of the distance),
//! and the `candidates` faces with the best estimates are evaluated exactly; the best of
//! those wins. The bench reports how far this lands from the exact pick.
//!
//! **Several components.** Geometric distance spans components. Geodesic distance is
//! infinite between them: the first pick is made in the largest component (sums over the
//! faces it reaches), and the farthest-point rule then picks an unreached component first
//! (its distance is infinite). With k below the number of components, faces of components
//! without a representative join the geometrically nearest representative.

use rayon::prelude::*;

use super::{Distance, Result, SegmentMesh, Segmentation};
use nimbus_base::rng::WyRand;

/// Parameters of [`segment`].
#[derive(Debug, Clone, PartialEq)]
pub struct TopDownParams {
    /// The number of representatives (segments).
    pub k: usize,
    /// Geometric or geodesic distance.
    pub distance: Distance,
    /// Meshes up to this many faces get the exact first pick.
    pub exact_max_faces: usize,
    /// Target faces sampled to estimate distance sums on larger meshes.
    pub samples: usize,
    /// Best-estimated faces whose sums are then computed exactly.
    pub candidates: usize,
    /// Seed of the sampling.
    pub seed: u64,
}

impl TopDownParams {
    /// Defaults for `k` segments with `distance`.
    pub fn new(k: usize, distance: Distance) -> Self {
        TopDownParams {
            k,
            distance,
            exact_max_faces: 2000,
            samples: 24,
            candidates: 6,
            seed: 0,
        }
    }
}

/// The chosen representative faces and the segmentation.
#[derive(Debug, Clone)]
pub struct TopDownResult {
    /// Representatives in the order chosen; segment of `reps[i]` is the segment it represents.
    pub representatives: Vec<u32>,
    /// Whether the first pick was exact.
    pub exact_first: bool,
    /// The labelling.
    pub segmentation: Segmentation,
}

/// Segments `sm` into `p.k` segments.
///
/// # Errors
/// [`super::SegmentError::BadK`] for k outside 1..=faces.
pub fn segment(sm: &SegmentMesh<'_>, p: &TopDownParams) -> Result<Segmentation> {
    run(sm, p).map(|r| r.segmentation)
}

/// Like [`segment`], also returning the representatives.
///
/// # Errors
/// As [`segment`].
pub fn run(sm: &SegmentMesh<'_>, p: &TopDownParams) -> Result<TopDownResult> {
    sm.check_k(p.k)?;
    let exact = sm.face_count() <= p.exact_max_faces;
    let first = first_pick(sm, p.distance, exact, p.samples, p.candidates, p.seed);
    let (reps, labels) = match p.distance {
        Distance::Geometric => geometric(sm, first, p.k),
        graph => geodesic(sm, graph, first, p.k),
    };
    Ok(TopDownResult {
        representatives: reps,
        exact_first: exact,
        segmentation: Segmentation::from_labels(labels),
    })
}

/// The sum of `distance` from face `f` to every face it reaches (the quantity the first pick
/// minimises); `buf` is scratch space for the shortest-path distances.
pub fn distance_sum(sm: &SegmentMesh<'_>, distance: Distance, f: u32, buf: &mut Vec<f64>) -> f64 {
    match sm.graph_for(distance) {
        None => {
            let c = sm.centroids();
            let cf = c[f as usize];
            c.iter().map(|&g| cf.distance(g)).sum()
        }
        Some(g) => g.distance_sum(f, buf).0,
    }
}

/// The face minimising the sum of distances to all faces: exactly, or estimated from samples
/// then refined over the best candidates (see the module docs). Ties go to the lowest index.
pub fn first_pick(
    sm: &SegmentMesh<'_>,
    distance: Distance,
    exact: bool,
    samples: usize,
    candidates: usize,
    seed: u64,
) -> u32 {
    let nf = sm.face_count();
    let c = sm.centroids();
    // Geodesic sums are restricted to the largest component.
    let comp = sm.topology().face_components();
    let largest = largest_component(comp, sm.topology().component_count());
    let in_scope = |f: usize| distance == Distance::Geometric || comp[f] == largest;
    let scope: Vec<u32> = (0..nf as u32).filter(|&f| in_scope(f as usize)).collect();
    let exact_sum = |f: u32, buf: &mut Vec<f64>| distance_sum(sm, distance, f, buf);
    let best = |cands: &[u32]| -> u32 {
        let sums: Vec<(f64, u32)> = cands
            .par_iter()
            .map_init(Vec::new, |buf, &f| (exact_sum(f, buf), f))
            .collect();
        sums.iter()
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map_or(0, |&(_, f)| f)
    };
    if exact || scope.len() <= samples.max(candidates) {
        return best(&scope);
    }
    // Estimate: a quadrature of the distance sum over well-spread targets. The targets are
    // farthest-point samples (the first drawn with the seed) and each is weighted by the
    // number of faces nearest to it, so the estimate is Σ_s |cell(s)|·d(f, s).
    let mut rng = WyRand::new(seed ^ 0x7d0f_5eed);
    let first_target = scope[(rng.next_u64() % scope.len() as u64) as usize];
    let (targets, weights) = spread_samples(sm, first_target, samples.max(1), &scope);
    let est: Vec<f64> = match distance {
        Distance::Geometric => (0..nf)
            .into_par_iter()
            .map(|f| {
                targets
                    .iter()
                    .zip(&weights)
                    .map(|(&t, &w)| w * c[f].distance(c[t as usize]))
                    .sum()
            })
            .collect(),
        graph => {
            let g = sm.graph_for(graph).expect("a graph distance");
            let runs: Vec<Vec<f64>> = targets
                .par_iter()
                .map(|&t| g.distances_from(&[t]))
                .collect();
            (0..nf)
                .map(|f| runs.iter().zip(&weights).map(|(d, w)| w * d[f]).sum())
                .collect()
        }
    };
    let mut order: Vec<u32> = scope.clone();
    order.sort_unstable_by(|&a, &b| est[a as usize].total_cmp(&est[b as usize]).then(a.cmp(&b)));
    order.truncate(candidates.max(1));
    best(&order)
}

/// `n` farthest-point samples of `scope` (by centroid distance, which is cheap and spreads
/// samples as well on the surface), starting at `first`, and the number of faces of `scope`
/// nearest to each (its quadrature weight).
fn spread_samples(
    sm: &SegmentMesh<'_>,
    first: u32,
    n: usize,
    scope: &[u32],
) -> (Vec<u32>, Vec<f64>) {
    let c = sm.centroids();
    let pts: Vec<glam::DVec3> = scope.iter().map(|&f| c[f as usize]).collect();
    let mut reps = vec![first];
    let mut label = vec![0u32; pts.len()];
    let cf = c[first as usize];
    let mut mind: Vec<f64> = pts.iter().map(|p| p.distance_squared(cf)).collect();
    while reps.len() < n.min(pts.len()) {
        let (i, &d) = mind
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .expect("scope is not empty");
        if d <= 0.0 {
            break;
        }
        let id = reps.len() as u32;
        reps.push(scope[i]);
        let ci = pts[i];
        for ((m, l), p) in mind.iter_mut().zip(label.iter_mut()).zip(&pts) {
            let d = p.distance_squared(ci);
            if d < *m {
                *m = d;
                *l = id;
            }
        }
    }
    let mut w = vec![0.0; reps.len()];
    for &l in &label {
        w[l as usize] += 1.0;
    }
    (reps, w)
}

fn largest_component(comp: &[u32], count: usize) -> u32 {
    let mut sizes = vec![0usize; count.max(1)];
    for &c in comp {
        sizes[c as usize] += 1;
    }
    // The first of the largest.
    let mut best = 0;
    for (i, &s) in sizes.iter().enumerate() {
        if s > sizes[best] {
            best = i;
        }
    }
    best as u32
}

/// `n` distinct items of `pool` (Floyd's algorithm, so deterministic for a seed), in draw order.
pub(crate) fn sample_distinct(pool: &[u32], n: usize, rng: &mut WyRand) -> Vec<u32> {
    let m = pool.len();
    let n = n.min(m);
    let mut chosen = std::collections::HashSet::with_capacity(n);
    let mut out = Vec::with_capacity(n);
    for j in m - n..m {
        let t = (rng.next_u64() % (j as u64 + 1)) as usize;
        let pick = if chosen.insert(t) {
            t
        } else {
            chosen.insert(j);
            j
        };
        out.push(pool[pick]);
    }
    out
}

/// Farthest-point picks and nearest assignment with centroid distances.
fn geometric(sm: &SegmentMesh<'_>, first: u32, k: usize) -> (Vec<u32>, Vec<u32>) {
    let c = sm.centroids();
    let nf = c.len();
    let mut reps = vec![first];
    let mut label = vec![0u32; nf];
    let mut mind: Vec<f64> = c.iter().map(|&x| x.distance(c[first as usize])).collect();
    while reps.len() < k {
        let next = argmax_unchosen(&mind, &reps);
        let id = reps.len() as u32;
        reps.push(next);
        let cn = c[next as usize];
        mind.par_iter_mut()
            .zip(label.par_iter_mut())
            .zip(c.par_iter())
            .for_each(|((m, l), &x)| {
                let d = x.distance(cn);
                if d < *m {
                    *m = d;
                    *l = id;
                }
            });
        // The representative itself is always in its own segment.
        label[next as usize] = id;
        mind[next as usize] = 0.0;
    }
    (reps, label)
}

/// The face of largest `mind` not yet chosen (ties to the lowest index).
fn argmax_unchosen(mind: &[f64], reps: &[u32]) -> u32 {
    let mut best: Option<(f64, u32)> = None;
    for (f, &d) in mind.iter().enumerate() {
        if best.is_none_or(|(bd, _)| d > bd) && !reps.contains(&(f as u32)) {
            best = Some((d, f as u32));
        }
    }
    best.map_or(0, |(_, f)| f)
}

/// Farthest-point picks and nearest assignment with dual-graph distances (geodesic or
/// angular).
fn geodesic(
    sm: &SegmentMesh<'_>,
    distance: Distance,
    first: u32,
    k: usize,
) -> (Vec<u32>, Vec<u32>) {
    let g = sm.graph_for(distance).expect("a graph distance");
    let (mut dist, mut label) = g.nearest_sources(&[first]);
    let mut reps = vec![first];
    while reps.len() < k {
        // Unreached faces (other components) have infinite distance and come first.
        let next = argmax_unchosen(&dist, &reps);
        let id = reps.len() as u32;
        reps.push(next);
        g.add_source(next, id, &mut dist, &mut label);
    }
    fill_unreached(sm, &reps, &mut label);
    (reps, label)
}

/// Gives faces no source reached (components without a representative) the geometrically
/// nearest source.
pub(crate) fn fill_unreached(sm: &SegmentMesh<'_>, sources: &[u32], label: &mut [u32]) {
    let c = sm.centroids();
    for (f, l) in label.iter_mut().enumerate() {
        if *l == u32::MAX {
            let mut best = (f64::INFINITY, 0u32);
            for (i, &s) in sources.iter().enumerate() {
                let d = c[f].distance(c[s as usize]);
                if d < best.0 {
                    best = (d, i as u32);
                }
            }
            *l = best.1;
        }
    }
}
