//! The watershed's markers: thresholded heights cleaned by morphology and split into
//! components, the threshold picked among quantiles for a target k, or persistent peaks.

use rayon::prelude::*;

use crate::mesh::Topology;
use crate::segment::peaks::Peak;

/// Per-vertex marker component and the area of each component.
pub(super) type Markers = (Vec<u32>, Vec<f64>);

/// Sentinel for "visited, dropped" during [`components`].
const DROPPED: u32 = u32::MAX - 1;

/// What cleaning a threshold's marker set needs.
pub(super) struct Cleaner<'a> {
    pub(super) t: &'a Topology,
    pub(super) h: &'a [f64],
    pub(super) used: &'a [bool],
    pub(super) area: &'a [f64],
    pub(super) min_area: f64,
    pub(super) morphology: usize,
}

impl Cleaner<'_> {
    /// The marker components of the vertices above `th`, after an opening and a closing of
    /// `morphology` rings, without those under `min_area`.
    pub(super) fn clean(&self, th: f64) -> Markers {
        let (t, used) = (self.t, self.used);
        let nv = self.h.len();
        let mut m: Vec<bool> = (0..nv).map(|v| used[v] && self.h[v] > th).collect();
        for _ in 0..self.morphology {
            m = erode(t, &m);
        }
        for _ in 0..self.morphology {
            m = dilate(t, &m, used);
        }
        for _ in 0..self.morphology {
            m = dilate(t, &m, used);
        }
        for _ in 0..self.morphology {
            m = erode(t, &m);
        }
        components(t, &m, self.area, self.min_area)
    }

    /// The threshold whose k-th largest marker is largest: k substantial convex regions rather
    /// than k specks (when no quantile gives k: the one with the most markers; with `merge`,
    /// the one with the most markers). The 24 quantiles are tried in parallel.
    pub(super) fn best_quantile(&self, k: usize, merge: bool) -> (f64, Markers) {
        let nv = self.h.len();
        let mut sorted: Vec<f64> = (0..nv)
            .filter(|&v| self.used[v])
            .map(|v| self.h[v])
            .collect();
        sorted.sort_unstable_by(f64::total_cmp);
        let steps = 24;
        let candidates: Vec<(f64, Markers)> = (0..steps)
            .into_par_iter()
            .map(|i| {
                let q = 0.02 + 0.96 * i as f64 / (steps - 1) as f64;
                let th = sorted[((sorted.len() - 1) as f64 * q) as usize];
                (th, self.clean(th))
            })
            .collect();
        let mut best: Option<((usize, f64), f64, Markers)> = None;
        for (th, res) in candidates {
            let mut areas = res.1.clone();
            areas.sort_unstable_by(|a, b| b.total_cmp(a));
            let score = if merge {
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
        best.unwrap_or_else(|| (0.0, self.clean(0.0)))
    }
}

/// The flood's seeds for the persistence rule: one vertex per peak (the markers are filled in
/// after the flood by [`peak_regions`]), and the lowest saddle as the reported threshold.
pub(super) fn peak_seeds(peaks: &[Peak], h: &[f64]) -> (f64, Markers) {
    let mut comp = vec![u32::MAX; h.len()];
    for (i, pk) in peaks.iter().enumerate() {
        comp[pk.vertex as usize] = i as u32;
    }
    (lowest_saddle(peaks, h), (comp, vec![0.0; peaks.len()]))
}

/// Keeps the `k` largest markers of `comp` (renumbered in their order), returning how many
/// remain.
pub(super) fn keep_largest(comp: &mut [u32], comp_area: &[f64], k: usize) -> usize {
    let mut marker_ids: Vec<u32> = (0..comp_area.len() as u32).collect();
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
    marker_ids.len()
}

/// Each peak's marker is its region above its saddle, which is exactly what its basin floods
/// before meeting another; a survivor's, above the highest saddle of the others.
pub(super) fn peak_regions(peaks: &[Peak], h: &[f64], vertex_label: &[u32], comp: &mut [u32]) {
    let high = peaks
        .iter()
        .map(|p| p.saddle)
        .filter(|s| s.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    comp.fill(u32::MAX);
    for v in 0..h.len() {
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

/// The lowest finite saddle of `peaks` (the threshold reported for the persistence rule), or
/// the highest peak's H when none is finite.
fn lowest_saddle(peaks: &[Peak], h: &[f64]) -> f64 {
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

fn erode(t: &Topology, m: &[bool]) -> Vec<bool> {
    (0..m.len())
        .map(|v| m[v] && t.vertex_neighbors(v).iter().all(|&u| m[u as usize]))
        .collect()
}

fn dilate(t: &Topology, m: &[bool], used: &[bool]) -> Vec<bool> {
    (0..m.len())
        .map(|v| used[v] && (m[v] || t.vertex_neighbors(v).iter().any(|&u| m[u as usize])))
        .collect()
}

/// Connected components of the marked vertices, numbered in order of their first vertex,
/// dropping those with less than `min_area`; returns per-vertex component (`u32::MAX` when
/// unmarked) and each kept component's area.
fn components(t: &Topology, m: &[bool], area: &[f64], min_area: f64) -> (Vec<u32>, Vec<f64>) {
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
