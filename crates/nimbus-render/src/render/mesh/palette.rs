//! Colours for segmentations: a greedy colouring of the segment adjacency graph, so segments
//! that share an edge never share a colour, and the highlight scheme of the paper's Figure 4
//! (one segment in a strong blue, the others in shades of pink).

use nimbus_mesh::mesh::Topology;

/// Twelve well-separated qualitative colours (sRGB, 0..1), used in order of colour index.
const QUALITATIVE: [[f32; 3]; 12] = [
    [0.894, 0.102, 0.110],
    [0.216, 0.494, 0.722],
    [0.302, 0.686, 0.290],
    [0.596, 0.306, 0.639],
    [1.000, 0.498, 0.000],
    [0.650, 0.337, 0.157],
    [0.969, 0.506, 0.749],
    [0.259, 0.808, 0.800],
    [0.800, 0.780, 0.200],
    [0.500, 0.500, 0.500],
    [0.090, 0.745, 0.812],
    [0.737, 0.741, 0.133],
];

/// The strong colour of a highlighted segment.
pub const HIGHLIGHT: [f32; 3] = [0.12, 0.33, 0.86];

/// For each segment (labels 0..k-1), its colour index, so that segments sharing an edge never
/// share an index. Segments are visited by decreasing number of neighbours (Welsh–Powell);
/// each takes, among the `available` indices its neighbours do not use, the one used least so
/// far (spreading colours over the picture), and a new index past `available` only when all
/// are taken by neighbours.
///
/// # Panics
/// When `labels` does not have one entry per face of `topology`, or a label is not below the
/// face count (labels must be a dense numbering 0..k-1).
pub fn segment_coloring(topology: &Topology, labels: &[u32], available: u32) -> Vec<u32> {
    assert_eq!(labels.len(), topology.face_count(), "one label per face");
    let k = labels.iter().max().map_or(0, |&m| m as usize + 1);
    assert!(k <= labels.len(), "labels must be numbered 0..k-1");
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); k];
    for (a, b) in topology.adjacent_face_pairs() {
        let (la, lb) = (labels[a as usize], labels[b as usize]);
        if la != lb {
            adj[la as usize].push(lb);
            adj[lb as usize].push(la);
        }
    }
    for n in &mut adj {
        n.sort_unstable();
        n.dedup();
    }
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by_key(|&s| (std::cmp::Reverse(adj[s].len()), s));
    let mut color = vec![u32::MAX; k];
    let mut used: Vec<usize> = vec![0; available.max(1) as usize];
    let mut taken = Vec::new();
    for s in order {
        taken.clear();
        taken.extend(
            adj[s]
                .iter()
                .map(|&n| color[n as usize])
                .filter(|&c| c != u32::MAX),
        );
        taken.sort_unstable();
        let free = (0..used.len() as u32)
            .filter(|c| taken.binary_search(c).is_err())
            .min_by_key(|&c| (used[c as usize], c));
        let c = free.unwrap_or_else(|| {
            // Every available index is next door: the first index no neighbour uses.
            (used.len() as u32..)
                .find(|c| taken.binary_search(c).is_err())
                .unwrap_or(u32::MAX)
        });
        if c as usize >= used.len() {
            used.resize(c as usize + 1, 0);
        }
        used[c as usize] += 1;
        color[s] = c;
    }
    color
}

/// The colour for colour index `i`: the qualitative set, then further hues spaced by the
/// golden angle so every index is distinct.
pub fn qualitative(i: u32) -> [f32; 3] {
    match QUALITATIVE.get(i as usize) {
        Some(&c) => c,
        None => {
            let hue = (i as f32 * 137.507_77) % 360.0;
            let light = 0.45 + 0.2 * ((i / 7) % 2) as f32;
            hsl(hue, 0.65, light)
        }
    }
}

/// Shade `i` of `n` of pink, from deep to pale, all distinct.
pub fn pink_shade(i: u32, n: u32) -> [f32; 3] {
    let t = if n <= 1 {
        0.5
    } else {
        i as f32 / (n - 1) as f32
    };
    hsl(340.0, 0.75, 0.55 + 0.33 * t)
}

/// HSL (degrees, 0..1, 0..1) to sRGB 0..1.
fn hsl(h: f32, s: f32, l: f32) -> [f32; 3] {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h / 60.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    [r + m, g + m, b + m]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_distinct() {
        let cs: Vec<[u32; 3]> = (0..40)
            .map(|i| qualitative(i).map(|c| (c * 255.0).round() as u32))
            .collect();
        for i in 0..cs.len() {
            for j in 0..i {
                assert_ne!(cs[i], cs[j], "{i} vs {j}");
            }
        }
        let shades: Vec<[u32; 3]> = (0..8)
            .map(|i| pink_shade(i, 8).map(|c| (c * 255.0).round() as u32))
            .collect();
        assert!(shades.windows(2).all(|w| w[0] != w[1]));
    }
}
