//! Watershed markers by persistence: the k maxima of the height h (the watershed's k2·R or
//! H·R) whose convex regions survive longest.
//!
//! Sweep a level down from the highest h: the vertices above it form regions (superlevel
//! sets) that are born at local maxima and merge at saddles. When two regions meet, the one
//! with the lower peak dies there (the elder rule), and its **persistence** is its peak's h
//! minus the saddle's h: how far it stands above the valley separating it from a more convex
//! region. A limb or handle rises from its body across a concave neck, so it persists; a
//! bump on a flank or faceting noise merges almost at once. The peaks that never die (one per
//! mesh component) persist forever. The k most persistent peaks seed the flood, so the
//! flood's basins are the k regions that stay separate for the largest range of levels.
//!
//! One union-find sweep over the vertices sorted by h: O(n log n).

use crate::mesh::UnionFind;

/// A selected maximum: its vertex and the level of the saddle where its region merged with
/// a more convex one (`-inf` for the highest peak of a mesh component).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peak {
    /// The vertex at the top.
    pub(crate) vertex: u32,
    /// The height at the saddle where it dies.
    pub(crate) saddle: f64,
}

/// The `k` most persistent local maxima of `h` over the vertex graph given by `neighbors`
/// (`used` marks the vertices in some face), most persistent first; ties go to the higher
/// peak, then to the lower vertex. `area` is each vertex's area: a region whose area at its
/// death is under `min_area` (a spike too small to be a part) is only taken when fewer than
/// `k` regions reach it, and then the largest such regions go first (on a noisy scan the
/// most persistent specks are single vertices, whose basins would hold no face).
pub(crate) fn persistent_peaks<'a>(
    h: &[f64],
    area: &[f64],
    used: &[bool],
    neighbors: impl Fn(usize) -> &'a [u32],
    k: usize,
    min_area: f64,
) -> Vec<Peak> {
    let n = h.len();
    let mut order: Vec<u32> = (0..n as u32).filter(|&v| used[v as usize]).collect();
    order.sort_unstable_by(|&a, &b| h[b as usize].total_cmp(&h[a as usize]).then(a.cmp(&b)));
    // Union-find over the swept vertices. The younger root always joins the elder, so a root
    // is its region's peak (the region's first vertex in the sweep). Per root: the area.
    let mut regions = UnionFind::new(n);
    let mut active = vec![false; n];
    let mut region_area = vec![0.0f64; n];
    // (large enough, persistence or for small ones area, peak, saddle) of every peak that
    // died, and the survivors.
    let mut candidates: Vec<(bool, f64, u32, f64)> = Vec::new();
    // The elder of two peaks: the higher, ties to the lower vertex (the sweep's order).
    let elder = |a: u32, b: u32| -> bool {
        h[a as usize] > h[b as usize] || (h[a as usize] == h[b as usize] && a < b)
    };
    for &v in &order {
        active[v as usize] = true;
        region_area[v as usize] = area[v as usize];
        let level = h[v as usize];
        for &u in neighbors(v as usize) {
            if !active[u as usize] {
                continue;
            }
            let (ru, rv) = (regions.find(u), regions.find(v));
            if ru == rv {
                continue;
            }
            let (old, young) = if elder(ru, rv) { (ru, rv) } else { (rv, ru) };
            // The younger region dies at this saddle, unless it is only `v` itself joining.
            if young != v {
                let a = region_area[young as usize];
                let rank = if a >= min_area {
                    h[young as usize] - level
                } else {
                    a
                };
                candidates.push((a >= min_area, rank, young, level));
            }
            regions.attach(young, old);
            region_area[old as usize] += region_area[young as usize];
        }
    }
    for &v in &order {
        if regions.find(v) == v {
            candidates.push((true, f64::INFINITY, v, f64::NEG_INFINITY));
        }
    }
    candidates.sort_unstable_by(|a, b| {
        b.0.cmp(&a.0)
            .then(b.1.total_cmp(&a.1))
            .then(h[b.2 as usize].total_cmp(&h[a.2 as usize]))
            .then(a.2.cmp(&b.2))
    });
    candidates.truncate(k);
    candidates
        .into_iter()
        .map(|c| Peak {
            vertex: c.2,
            saddle: c.3,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path graph 0 - 1 - ... - n-1.
    fn path(n: usize) -> Vec<Vec<u32>> {
        (0..n)
            .map(|v| {
                let mut nb = Vec::new();
                if v > 0 {
                    nb.push(v as u32 - 1);
                }
                if v + 1 < n {
                    nb.push(v as u32 + 1);
                }
                nb
            })
            .collect()
    }

    fn vertices<'a>(
        h: &[f64],
        area: &[f64],
        used: &[bool],
        nb: impl Fn(usize) -> &'a [u32],
        k: usize,
        min_area: f64,
    ) -> Vec<u32> {
        let p = persistent_peaks(h, area, used, nb, k, min_area);
        p.iter().map(|p| p.vertex).collect()
    }

    #[test]
    fn two_tall_peaks_beat_a_higher_bump() {
        // Local maxima: 1 (H 5, 5 above the valley at 2), 4 (H 6, but only 0.5 above the
        // saddle at 5 next to the global maximum 6) and 8 (H 4, 5 above the valley at 7).
        let h = [1.0, 5.0, 0.0, 5.0, 6.0, 5.5, 6.5, -1.0, 4.0];
        let g = path(h.len());
        let used = vec![true; h.len()];
        let area = vec![1.0; h.len()];
        let nb = |v: usize| g[v].as_slice();
        // The global max (6) persists forever; then 1 and 8 (both 5 above their valleys: the
        // higher peak, 1, first), then 4 (6 − 5.5 = 0.5).
        assert_eq!(vertices(&h, &area, &used, nb, 1, 0.0), vec![6]);
        assert_eq!(vertices(&h, &area, &used, nb, 3, 0.0), vec![6, 1, 8]);
        assert_eq!(vertices(&h, &area, &used, nb, 9, 0.0), vec![6, 1, 8, 4]);
        // The saddles: 1 dies at 0 (vertex 2), 4 at 5.5; 6 never does.
        let p = persistent_peaks(&h, &area, &used, nb, 9, 0.0);
        let saddles: Vec<f64> = p.iter().map(|p| p.saddle).collect();
        assert_eq!(saddles, vec![f64::NEG_INFINITY, 0.0, -1.0, 5.5]);
        // Areas at death (saddle included): 1 has 3, 4 has 2, 8 has 1. With a minimum of 2,
        // 8 comes last; with 4, all are small and go by area.
        assert_eq!(vertices(&h, &area, &used, nb, 3, 2.0), vec![6, 1, 4]);
        assert_eq!(vertices(&h, &area, &used, nb, 4, 4.0), vec![6, 1, 4, 8]);
    }
}
