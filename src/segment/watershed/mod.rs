//! Curvature watershed (paper Section III-C, after Page et al.).
//!
//! 1. Principal curvatures per vertex ([`crate::mesh::curvature::tensor`]); the height thresholded and
//!    flooded is by default the **minimum principal curvature** k2 ([`Height`]; the mean
//!    curvature H = (k1 + k2) / 2 is the alternative), positive where the surface is convex
//!    with respect to the outward normal (on a closed mesh wound inward, the sign is corrected
//!    per component; an open mesh such as a tooth cap keeps its winding's sign). It is made
//!    dimensionless as k2·R, R = sqrt(area / 4π) (the radius of a sphere with the mesh's
//!    area; a sphere has k2·R = H·R = 1), so thresholds do not depend on the mesh's units.
//!    Optionally smoothed first: `smoothing` rounds of replacing each vertex's value by the
//!    mean over itself and its neighbours.
//! 2. Markers: vertices with a height above the threshold.
//! 3. Mathematical morphology on the vertex graph: an opening (erode, dilate) removes thin
//!    spurs and isolated vertices, a closing (dilate, erode) fills pinholes; marker
//!    components smaller than `min_marker` (a fraction of the total area) are dropped.
//! 4. A priority flood: basins grow from the markers, the most convex unlabelled vertex next
//!    (highest H first), until every vertex is labelled; each face takes the majority label of
//!    its corners (ties to the lowest label).
//!
//! With `k` and no threshold, by default ([`MarkerRule::Persistence`]) the k most persistent
//! maxima of the height seed the flood ([`super::peaks`]): the convex regions that stand highest above
//! the concave valleys separating them from more convex ones, among those reaching a minimum
//! area; each marker is then the peak's region above its saddle. With
//! [`MarkerRule::Threshold`], the threshold is chosen among 24 quantiles of the height: the one whose
//! k-th largest cleaned marker component is largest (k substantial convex regions rather
//! than k specks; when no quantile gives k, the one with most markers), and then only the k
//! largest marker components (by area) seed basins. With [`WatershedParams::merge`], the
//! finest marker set floods instead and basins are merged down to k (see `merge_basins`).
//! Without k or a threshold, the threshold is 0 (the paper's "regions of positive
//! curvature").
//!
//! The curvature is Rusinkiewicz's 1-ring estimate by default; [`CurvatureEstimate::Quadric`]
//! uses the k-ring quadric fit of [`crate::mesh::curvature::fit`] instead (for the markers, the flood
//! or both).
//!
//! A component of the mesh with no marker gets one basin, seeded at its most convex vertex;
//! a mesh with no marker at all is one segment per component.

use std::collections::BinaryHeap;

use rayon::prelude::*;

use super::{Result, SegmentMesh, Segmentation, check_range};
use crate::mesh::curvature::{Curvature, principal_curvatures, quadric_curvatures};

/// Parameters of [`segment`].
#[derive(Debug, Clone, PartialEq)]
pub struct WatershedParams {
    /// Target number of basins (picks the threshold when `threshold` is `None`).
    pub k: Option<usize>,
    /// Markers are vertices with a height (k2·R or H·R) above this (see the module docs).
    pub threshold: Option<f64>,
    /// Rounds of neighbour averaging of the height before thresholding (default 0: on the benchmark
    /// meshes the raw Rusinkiewicz estimate scores best).
    pub smoothing: usize,
    /// Opening and closing radius in vertex rings (0 disables the morphology).
    pub morphology: usize,
    /// Marker components with less than this fraction of the total area are dropped.
    pub min_marker: f64,
    /// With `k`: flood from the finest marker set, then merge adjacent basins across their
    /// weakest (least concave) boundary until k remain, instead of keeping the k largest
    /// markers.
    pub merge: bool,
    /// The curvature estimate behind the markers.
    pub curvature: CurvatureEstimate,
    /// The curvature estimate the flood follows (`None`: the markers' one).
    pub flood_curvature: Option<CurvatureEstimate>,
    /// How markers are chosen for a given k (ignored with a threshold or without k).
    pub markers: MarkerRule,
    /// The height: mean or minimum principal curvature.
    pub height: Height,
}

/// Which per-vertex curvature the watershed uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurvatureEstimate {
    /// Rusinkiewicz's 1-ring tensor ([`crate::mesh::curvature::tensor`]).
    Tensor,
    /// A quadric fitted over the given number of vertex rings ([`crate::mesh::curvature::fit`]).
    Quadric(usize),
}

impl CurvatureEstimate {
    /// This estimate on `sm`.
    pub fn compute(self, sm: &SegmentMesh<'_>) -> Curvature {
        match self {
            CurvatureEstimate::Tensor => principal_curvatures(sm.mesh()),
            CurvatureEstimate::Quadric(rings) => {
                quadric_curvatures(sm.mesh(), sm.topology(), rings)
            }
        }
    }
}

/// The per-vertex height the watershed thresholds and floods (dimensionless, times R).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Height {
    /// The mean curvature H = (k1 + k2) / 2.
    Mean,
    /// The minimum principal curvature k2: the minima rule (Hoffman and Richards) puts part
    /// boundaries along lines of negative minimum curvature, and k2 is near 0 along a limb
    /// (a cylinder) but strongly negative at the crease where it joins the body, so basins
    /// stop at creases rather than in the shallow valleys of H on a body's flank.
    MinCurvature,
}

impl Height {
    /// This height of `c` times `r`, with the curvature of the vertices in `flip` negated
    /// (negating swaps the principal curvatures: the minimum becomes −k1).
    fn of(self, c: &Curvature, flip: &[bool], r: f64) -> Vec<f64> {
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

/// How the watershed picks its markers for a target k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarkerRule {
    /// The threshold (of 24 quantiles) whose k-th largest cleaned marker is largest, then
    /// the k largest markers.
    Threshold,
    /// The k most persistent maxima of the height, each a one-vertex marker ([`super::peaks`]);
    /// maxima whose region, where it merges with a more convex one, has less than
    /// `min_area` (a fraction of the total area) come last.
    Persistence {
        /// The smallest part, as a fraction of the area.
        min_area: f64,
    },
}

impl Default for WatershedParams {
    fn default() -> Self {
        WatershedParams {
            k: None,
            threshold: None,
            smoothing: 0,
            morphology: 1,
            min_marker: 0.001,
            merge: false,
            curvature: CurvatureEstimate::Tensor,
            flood_curvature: None,
            markers: MarkerRule::Persistence { min_area: 0.02 },
            height: Height::MinCurvature,
        }
    }
}

/// A watershed run: the basins, the markers and the curvature behind them.
#[derive(Debug, Clone)]
pub struct WatershedResult {
    /// Face labels (the catchment basins).
    pub segmentation: Segmentation,
    /// Per vertex: the marker component (0..m-1) or `u32::MAX` when not a marker.
    pub vertex_markers: Vec<u32>,
    /// Per face: 0 when not a marker face, else 1 + marker component of its corners' majority;
    /// canonical. For drawing the paper's Figure 6.
    pub face_markers: Segmentation,
    /// The threshold used (on the height; with the persistence rule, the lowest saddle).
    pub threshold: f64,
    /// The number of markers that seeded basins.
    pub markers: usize,
    /// The (smoothed, dimensionless) height per vertex: k2·R by default, H·R with
    /// [`Height::Mean`].
    pub mean_curvature: Vec<f64>,
}

/// Segments `sm` by a curvature watershed.
///
/// # Errors
/// [`super::SegmentError::BadK`] for k outside 1..=faces; [`super::SegmentError::OutOfRange`]
/// for a non-finite threshold or `min_marker` outside 0..1.
pub fn segment(sm: &SegmentMesh<'_>, p: &WatershedParams) -> Result<WatershedResult> {
    if let Some(k) = p.k {
        sm.check_k(k)?;
    }
    if let Some(t) = p.threshold {
        check_range("threshold", t, -1e12, 1e12, "a finite value of k2·R or H·R")?;
    }
    check_range("min-marker", p.min_marker, 0.0, 1.0, "a fraction in 0..1")?;
    let curv = p.curvature.compute(sm);
    let flood_curv = p
        .flood_curvature
        .filter(|&c| c != p.curvature)
        .map(|c| c.compute(sm));
    Ok(segment_with(sm, &curv, flood_curv.as_ref(), p))
}

/// [`segment`] with the curvature already computed (parameters already checked): `curv` for
/// the markers, `flood_curv` (default `curv`) for the flood order.
pub fn segment_with(
    sm: &SegmentMesh<'_>,
    curv: &Curvature,
    flood_curv: Option<&Curvature>,
    p: &WatershedParams,
) -> WatershedResult {
    let t = sm.topology();
    let nv = sm.mesh().vertex_count();
    let total_area: f64 = sm.areas().iter().sum();
    let r = (total_area / (4.0 * std::f64::consts::PI)).sqrt();
    let flip = inward_vertices(sm);
    let mut h = p.height.of(curv, &flip, r);
    let used = used_vertices(sm);
    for _ in 0..p.smoothing {
        h = (0..nv)
            .map(|v| {
                let nb = t.vertex_neighbors(v);
                (h[v] + nb.iter().map(|&u| h[u as usize]).sum::<f64>()) / (1 + nb.len()) as f64
            })
            .collect();
    }
    let area = &curv.point_areas;
    let min_area = p.min_marker * total_area;
    let clean = |th: f64| -> (Vec<u32>, Vec<f64>) {
        let mut m: Vec<bool> = (0..nv).map(|v| used[v] && h[v] > th).collect();
        for _ in 0..p.morphology {
            m = erode(t, &m);
        }
        for _ in 0..p.morphology {
            m = dilate(t, &m, &used);
        }
        for _ in 0..p.morphology {
            m = dilate(t, &m, &used);
        }
        for _ in 0..p.morphology {
            m = erode(t, &m);
        }
        components(t, &m, area, min_area)
    };
    let peaks = match (p.threshold, p.k, p.markers) {
        (None, Some(k), MarkerRule::Persistence { min_area: part }) if !p.merge => {
            Some(super::peaks::persistent_peaks(
                &h,
                area,
                &used,
                |v| t.vertex_neighbors(v),
                k,
                part * total_area,
            ))
        }
        _ => None,
    };
    let (threshold, (mut comp, comp_area)) = match (p.threshold, p.k) {
        _ if peaks.is_some() => {
            // The flood starts from the peak vertices; the markers are filled in after it.
            let peaks = peaks.as_deref().unwrap_or_default();
            let mut comp = vec![u32::MAX; nv];
            for (i, pk) in peaks.iter().enumerate() {
                comp[pk.vertex as usize] = i as u32;
            }
            (lowest_saddle(peaks, &h), (comp, vec![0.0; peaks.len()]))
        }
        (Some(th), _) => (th, clean(th)),
        (None, None) => (0.0, clean(0.0)),
        (None, Some(k)) => {
            let mut sorted: Vec<f64> = (0..nv).filter(|&v| used[v]).map(|v| h[v]).collect();
            sorted.sort_unstable_by(f64::total_cmp);
            // The threshold whose k-th largest marker is largest: k substantial convex
            // regions rather than k specks (when no quantile gives k: the one with the most
            // markers). The quantiles are tried in parallel.
            let steps = 24;
            let candidates: Vec<(f64, Markers)> = (0..steps)
                .into_par_iter()
                .map(|i| {
                    let q = 0.02 + 0.96 * i as f64 / (steps - 1) as f64;
                    let th = sorted[((sorted.len() - 1) as f64 * q) as usize];
                    (th, clean(th))
                })
                .collect();
            let mut best: Option<((usize, f64), f64, Markers)> = None;
            for (th, res) in candidates {
                let mut areas = res.1.clone();
                areas.sort_unstable_by(|a, b| b.total_cmp(a));
                let score = if p.merge {
                    (1, areas.len() as f64)
                } else if areas.len() >= k {
                    (1, areas[k - 1])
                } else {
                    (0, areas.len() as f64)
                };
                if best
                    .as_ref()
                    .is_none_or(|b| score.0 > b.0.0 || (score.0 == b.0.0 && score.1 > b.0.1))
                {
                    best = Some((score, th, res));
                }
            }
            let best = best.map(|(_, th, res)| (th, res));
            best.unwrap_or_else(|| (0.0, clean(0.0)))
        }
    };
    // Keep the k largest markers.
    let mut marker_ids: Vec<u32> = (0..comp_area.len() as u32).collect();
    if let Some(k) = p.k.filter(|_| !p.merge) {
        if marker_ids.len() > k {
            marker_ids.sort_by(|&a, &b| {
                comp_area[b as usize]
                    .total_cmp(&comp_area[a as usize])
                    .then(a.cmp(&b))
            });
            marker_ids.truncate(k);
            marker_ids.sort_unstable();
            let mut remap = vec![u32::MAX; comp_area.len()];
            for (i, &m) in marker_ids.iter().enumerate() {
                remap[m as usize] = i as u32;
            }
            for c in comp.iter_mut() {
                if *c != u32::MAX {
                    *c = remap[*c as usize];
                }
            }
        }
    }
    let markers = marker_ids.len();
    let hf = flood_curv.map(|c| p.height.of(c, &flip, r));
    let hf = hf.as_ref().unwrap_or(&h);
    let mut vertex_label = flood(t, hf, &comp, &used, markers as u32);
    if let Some(peaks) = &peaks {
        // Each peak's marker is its region above its saddle, which is exactly what its basin
        // floods before meeting another; a survivor's, above the highest saddle of the others.
        let high = peaks
            .iter()
            .map(|p| p.saddle)
            .filter(|s| s.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        comp.fill(u32::MAX);
        for v in 0..nv {
            let l = vertex_label[v];
            if let Some(pk) = peaks.get(l as usize) {
                let level = if pk.saddle.is_finite() {
                    pk.saddle
                } else {
                    high
                };
                if h[v] > level || v == pk.vertex as usize {
                    comp[v] = l;
                }
            }
        }
    }
    if let Some(k) = p.k.filter(|_| p.merge) {
        merge_basins(t, hf, area, &mut vertex_label, k);
    }
    let faces = sm.mesh().faces();
    let majority = |l: [u32; 3]| -> u32 {
        if l[0] == l[1] || l[0] == l[2] {
            l[0]
        } else if l[1] == l[2] {
            l[1]
        } else {
            l[0].min(l[1]).min(l[2])
        }
    };
    let labels: Vec<u32> = faces
        .iter()
        .map(|f| majority(f.map(|v| vertex_label[v as usize])))
        .collect();
    let face_markers: Vec<u32> = faces
        .iter()
        .map(|f| {
            let m = majority(f.map(|v| comp[v as usize]));
            if m == u32::MAX { 0 } else { m + 1 }
        })
        .collect();
    WatershedResult {
        segmentation: Segmentation::from_labels(labels),
        vertex_markers: comp,
        face_markers: Segmentation::from_labels(face_markers),
        threshold,
        markers,
        mean_curvature: h,
    }
}

/// The lowest finite saddle of `peaks` (the threshold reported for the persistence rule), or
/// the highest peak's H when none is finite.
fn lowest_saddle(peaks: &[super::peaks::Peak], h: &[f64]) -> f64 {
    let finite = peaks.iter().map(|p| p.saddle).filter(|s| s.is_finite());
    let low = finite.fold(f64::INFINITY, f64::min);
    if low.is_finite() {
        low
    } else {
        peaks
            .iter()
            .map(|p| h[p.vertex as usize])
            .fold(0.0, f64::max)
    }
}

/// Merges adjacent basins until `k` remain (or none are adjacent), cheapest first: the cost
/// of a pair is (max(0, −mean H on their boundary) + 0.05) × sqrt(smaller area / total area),
/// so shallow boundaries and small basins go first.
fn merge_basins(t: &crate::mesh::Topology, h: &[f64], area: &[f64], label: &mut [u32], k: usize) {
    use std::collections::HashMap;
    let n = label
        .iter()
        .filter(|&&l| l != u32::MAX)
        .max()
        .map_or(0, |&m| m as usize + 1);
    if n <= k {
        return;
    }
    // Boundary statistics per basin pair: sum of min(H_u, H_v) over edges, edge count.
    let mut adj: Vec<HashMap<u32, (f64, f64)>> = vec![HashMap::new(); n];
    for &[u, v] in t.edges() {
        let (a, b) = (label[u as usize], label[v as usize]);
        if a == b || a == u32::MAX || b == u32::MAX {
            continue;
        }
        let pass = h[u as usize].min(h[v as usize]);
        for (x, y) in [(a, b), (b, a)] {
            let e = adj[x as usize].entry(y).or_insert((0.0, 0.0));
            e.0 += pass;
            e.1 += 1.0;
        }
    }
    let mut basin_area = vec![0.0; n];
    for (v, &l) in label.iter().enumerate() {
        if l != u32::MAX {
            basin_area[l as usize] += area[v];
        }
    }
    let total: f64 = basin_area.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let (expo, delta) = (0.5, 0.05);
    // The lower the cost, the sooner the merge: shallow boundaries between small basins.
    let cost = |mean_pass: f64, a: f64, b: f64| -> f64 {
        ((-mean_pass).max(0.0) + delta) * (a.min(b) / total).powf(expo)
    };
    let key = |x: f64| -> u64 {
        // Max-heap on the negated cost.
        let x = -x;
        let b = x.to_bits();
        if b >> 63 == 1 { !b } else { b | (1 << 63) }
    };
    let mut stamp = vec![0u32; n];
    let mut heap = BinaryHeap::new();
    for a in 0..n {
        for (&b, &(s, c)) in &adj[a] {
            if (b as usize) > a {
                let c = cost(s / c, basin_area[a], basin_area[b as usize]);
                heap.push((key(c), std::cmp::Reverse((a as u32, b)), 0u32, 0u32));
            }
        }
    }
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let mut alive = n;
    while alive > k {
        let Some((_, std::cmp::Reverse((a, b)), sa, sb)) = heap.pop() else {
            break;
        };
        if parent[a as usize] != a || parent[b as usize] != b {
            continue;
        }
        if stamp[a as usize] != sa || stamp[b as usize] != sb {
            continue;
        }
        // Merge b into a.
        parent[b as usize] = a;
        alive -= 1;
        basin_area[a as usize] += basin_area[b as usize];
        let nb = std::mem::take(&mut adj[b as usize]);
        adj[a as usize].remove(&b);
        for (c, (s, cnt)) in nb {
            if c == a {
                continue;
            }
            let e = adj[a as usize].entry(c).or_insert((0.0, 0.0));
            e.0 += s;
            e.1 += cnt;
            let row = &mut adj[c as usize];
            row.remove(&b);
            let e2 = row.entry(a).or_insert((0.0, 0.0));
            e2.0 += s;
            e2.1 += cnt;
        }
        stamp[a as usize] += 1;
        let mut row: Vec<(u32, f64)> = adj[a as usize]
            .iter()
            .map(|(&c, &(s, cnt))| (c, s / cnt))
            .collect();
        row.sort_unstable_by_key(|r| r.0);
        for (c, m) in row {
            let (lo, hi) = if a < c { (a, c) } else { (c, a) };
            heap.push((
                key(cost(m, basin_area[a as usize], basin_area[c as usize])),
                std::cmp::Reverse((lo, hi)),
                stamp[lo as usize],
                stamp[hi as usize],
            ));
        }
    }
    let find = |mut x: u32| {
        while parent[x as usize] != x {
            x = parent[x as usize];
        }
        x
    };
    for l in label.iter_mut() {
        if *l != u32::MAX {
            *l = find(*l);
        }
    }
}

/// On a closed mesh, the winding decides the sign of the curvature. The vertices of a closed
/// component whose faces wind inward (negative enclosed volume) are marked, so that their
/// curvature is negated and "convex" always means convex with respect to the outward normal.
/// Open meshes keep their winding's sign.
fn inward_vertices(sm: &SegmentMesh<'_>) -> Vec<bool> {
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

fn used_vertices(sm: &SegmentMesh<'_>) -> Vec<bool> {
    let mut used = vec![false; sm.mesh().vertex_count()];
    for f in sm.mesh().faces() {
        for &v in f {
            used[v as usize] = true;
        }
    }
    used
}

fn erode(t: &crate::mesh::Topology, m: &[bool]) -> Vec<bool> {
    (0..m.len())
        .map(|v| m[v] && t.vertex_neighbors(v).iter().all(|&u| m[u as usize]))
        .collect()
}

fn dilate(t: &crate::mesh::Topology, m: &[bool], used: &[bool]) -> Vec<bool> {
    (0..m.len())
        .map(|v| used[v] && (m[v] || t.vertex_neighbors(v).iter().any(|&u| m[u as usize])))
        .collect()
}

/// Connected components of the marked vertices, numbered in order of their first vertex,
/// dropping those with less than `min_area`; returns per-vertex component (`u32::MAX` when
/// unmarked) and each kept component's area.
fn components(
    t: &crate::mesh::Topology,
    m: &[bool],
    area: &[f64],
    min_area: f64,
) -> (Vec<u32>, Vec<f64>) {
    let n = m.len();
    let mut comp = vec![u32::MAX; n];
    let mut areas = Vec::new();
    let mut stack = Vec::new();
    let mut members = Vec::new();
    for s in 0..n {
        if !m[s] || comp[s] != u32::MAX {
            continue;
        }
        let id = areas.len() as u32;
        members.clear();
        comp[s] = id;
        stack.push(s as u32);
        let mut a = 0.0;
        while let Some(v) = stack.pop() {
            members.push(v);
            a += area[v as usize];
            for &u in t.vertex_neighbors(v as usize) {
                if m[u as usize] && comp[u as usize] == u32::MAX {
                    comp[u as usize] = id;
                    stack.push(u);
                }
            }
        }
        if a < min_area || a <= 0.0 {
            for &v in &members {
                comp[v as usize] = DROPPED;
            }
        } else {
            areas.push(a);
        }
    }
    for c in comp.iter_mut() {
        if *c == DROPPED {
            *c = u32::MAX;
        }
    }
    (comp, areas)
}

/// Per-vertex marker component and the area of each component.
type Markers = (Vec<u32>, Vec<f64>);

/// Sentinel for "visited, dropped" during [`components`].
const DROPPED: u32 = u32::MAX - 1;

/// Priority flood from the markers, highest H first; components without a marker get a basin
/// from their highest vertex. Returns a label per vertex (`u32::MAX` for unused vertices).
fn flood(
    t: &crate::mesh::Topology,
    h: &[f64],
    markers: &[u32],
    used: &[bool],
    count: u32,
) -> Vec<u32> {
    let n = h.len();
    let mut label: Vec<u32> = markers.to_vec();
    // Max-heap on H (order-preserving integer key); among equal H the earliest push wins, so
    // a vertex goes to the basin that reached it first (a seed's neighbours to the seed).
    let key = |x: f64| -> u64 {
        let b = x.to_bits();
        if b >> 63 == 1 { !b } else { b | (1 << 63) }
    };
    let mut heap: BinaryHeap<(u64, std::cmp::Reverse<u64>, u32, u32)> = BinaryHeap::new();
    let mut seq = 0u64;
    let mut push_neighbors = |v: usize, label: &[u32], heap: &mut BinaryHeap<_>| {
        for &u in t.vertex_neighbors(v) {
            if label[u as usize] == u32::MAX {
                heap.push((key(h[u as usize]), std::cmp::Reverse(seq), u, label[v]));
                seq += 1;
            }
        }
    };
    for v in 0..n {
        if label[v] != u32::MAX {
            push_neighbors(v, &label, &mut heap);
        }
    }
    let mut next = count;
    // Vertices by decreasing H, to seed components the markers never reach.
    let mut order: Vec<u32> = (0..n as u32).filter(|&v| used[v as usize]).collect();
    order.sort_unstable_by(|&a, &b| h[b as usize].total_cmp(&h[a as usize]).then(a.cmp(&b)));
    let mut cursor = 0;
    loop {
        while let Some((_, _, v, l)) = heap.pop() {
            if label[v as usize] != u32::MAX {
                continue;
            }
            label[v as usize] = l;
            push_neighbors(v as usize, &label, &mut heap);
        }
        while cursor < order.len() && label[order[cursor] as usize] != u32::MAX {
            cursor += 1;
        }
        if cursor == order.len() {
            break;
        }
        let s = order[cursor] as usize;
        label[s] = next;
        next += 1;
        push_neighbors(s, &label, &mut heap);
    }
    label
}
