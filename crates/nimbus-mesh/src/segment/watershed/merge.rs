//! Merging adjacent watershed basins down to k, across their weakest boundaries first.

use std::collections::{BinaryHeap, HashMap};

use crate::mesh::{Topology, UnionFind};

/// Merges adjacent basins until `k` remain (or none are adjacent), cheapest first: the cost
/// of a pair is (max(0, −mean H on their boundary) + 0.05) × sqrt(smaller area / total area),
/// so shallow boundaries and small basins go first.
pub(super) fn merge_basins(t: &Topology, h: &[f64], area: &[f64], label: &mut [u32], k: usize) {
    let n = label
        .iter()
        .filter(|&&l| l != u32::MAX)
        .max()
        .map_or(0, |&m| m as usize + 1);
    if n <= k {
        return;
    }
    let mut adj = boundaries(t, h, label, n);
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
    // Each basin's stamp counts its merges: a heap entry made before a merge is stale.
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
    let mut basins = UnionFind::new(n);
    let mut alive = n;
    while alive > k {
        let Some((_, std::cmp::Reverse((a, b)), sa, sb)) = heap.pop() else {
            break;
        };
        // Skip pairs one of which was merged away, or costed before a later merge.
        if basins.find(a) != a || basins.find(b) != b {
            continue;
        }
        if stamp[a as usize] != sa || stamp[b as usize] != sb {
            continue;
        }
        // Merge b into a.
        basins.attach(b, a);
        alive -= 1;
        basin_area[a as usize] += basin_area[b as usize];
        // a inherits b's boundaries: their sums and counts add up.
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
        // Re-cost a's boundaries, in neighbour order so the heap sees the same pushes always.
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
    // Every vertex takes its basin's surviving representative.
    for l in label.iter_mut() {
        if *l != u32::MAX {
            *l = basins.find(*l);
        }
    }
}

/// Boundary statistics per pair of adjacent basins, both ways round: the sum of
/// min(H_u, H_v) over their shared edges (the pass height) and the edge count.
fn boundaries(t: &Topology, h: &[f64], label: &[u32], n: usize) -> Vec<HashMap<u32, (f64, f64)>> {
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
    adj
}
