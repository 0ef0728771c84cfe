//! The watershed's priority flood from the markers.

use std::collections::BinaryHeap;

use crate::mesh::Topology;

/// Priority flood from the markers, highest H first; components without a marker get a basin
/// from their highest vertex. Returns a label per vertex (`u32::MAX` for unused vertices).
pub(super) fn flood(
    t: &Topology,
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
