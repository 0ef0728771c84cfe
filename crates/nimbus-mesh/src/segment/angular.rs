//! Katz and Tal's distance between adjacent faces: a blend of the geodesic step and an angular
//! term that makes crossing a concave crease expensive and a convex one nearly free.
//!
//! For adjacent faces f, g with outward unit normals n_f, n_g and dihedral angle α:
//!
//! ```text
//! Ang(f, g) = η (1 − cos α),   η = 1 on a concave edge, `convex` (≪ 1) on a convex one
//! w(f, g)   = δ · Geod(f, g) / mean(Geod) + (1 − δ) · Ang(f, g) / mean(Ang)
//! ```
//!
//! (means over all adjacent pairs). Shortest paths in this graph stay inside a part and pay
//! to cross the concave seam where parts meet: the minima rule of part perception, which is
//! how people cut shapes into parts. Used by top-down and Lloyd through
//! [`super::Distance::Angular`].
//!
//! The normals are made consistent and outward first ([`crate::mesh::orient::analyze`]'s
//! repair), so a mesh with flipped faces or wound inward reads convex and concave the right
//! way round; an open mesh takes the orientation that flips the fewest faces. An edge is
//! convex when the normals diverge along the step between the centroids:
//! (c_g − c_f)·(n_g − n_f) > 0.

use glam::DVec3;

use super::SegmentMesh;
use crate::mesh::{DualGraph, orient};

/// The two constants of the distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngularWeights {
    /// δ: the share of the geodesic term (0..=1; 1 is the plain geodesic distance).
    pub delta: f64,
    /// η on convex edges (0..=1; concave edges have η = 1).
    pub convex: f64,
}

impl Default for AngularWeights {
    /// δ = 0.5, η_convex = 0.1 (Katz and Tal suggest η between 0.1 and 0.2 for convex
    /// edges; the δ sweep is in `docs/segmentation.md`).
    fn default() -> Self {
        AngularWeights {
            delta: 0.5,
            convex: 0.1,
        }
    }
}

/// How adjacent faces bend against each other, from consistent outward normals.
#[derive(Debug, Clone)]
pub struct Bends<'s, 'm> {
    sm: &'s SegmentMesh<'m>,
    normals: Vec<DVec3>,
}

impl<'s, 'm> Bends<'s, 'm> {
    /// Orients the normals of `sm` (see the module docs).
    pub fn new(sm: &'s SegmentMesh<'m>) -> Self {
        let flip = orient::analyze(sm.mesh(), sm.topology()).flip;
        let normals = sm
            .normals()
            .iter()
            .zip(&flip)
            .map(|(&n, &fl)| if fl { -n } else { n })
            .collect();
        Bends { sm, normals }
    }

    /// 1 − cos α of adjacent faces `f`, `g` (0 flat, 2 folded back), and whether the edge is
    /// convex.
    pub fn bend(&self, f: u32, g: u32) -> (f64, bool) {
        let (nf, ng) = (self.normals[f as usize], self.normals[g as usize]);
        let c = self.sm.centroids();
        let bend = (1.0 - nf.dot(ng)).clamp(0.0, 2.0);
        (bend, (c[g as usize] - c[f as usize]).dot(ng - nf) > 0.0)
    }
}

/// The dual graph of `sm` with Katz and Tal's weights. Both constants are clamped into 0..=1
/// (NaN counts as 0), so every weight is a finite non-negative distance.
pub fn angular_graph(sm: &SegmentMesh<'_>, w: AngularWeights) -> DualGraph {
    let unit = |x: f64| if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    let w = AngularWeights {
        delta: unit(w.delta),
        convex: unit(w.convex),
    };
    let geo = sm.graph();
    let bends = Bends::new(sm);
    // Both terms per directed entry, in the graph's row order.
    let mut steps = Vec::new();
    let mut angles = Vec::new();
    for f in 0..geo.node_count() {
        for (g, d) in geo.neighbors(f) {
            let (bend, convex) = bends.bend(f as u32, g);
            steps.push(d);
            angles.push(if convex { w.convex * bend } else { bend });
        }
    }
    let n = steps.len().max(1) as f64;
    let mean_geo = steps.iter().sum::<f64>() / n;
    let mean_ang = angles.iter().sum::<f64>() / n;
    // A flat mesh (no bend anywhere) or one with no length leaves only the other term.
    let (a, b) = match (mean_geo > 0.0, mean_ang > 0.0) {
        (true, true) => (w.delta / mean_geo, (1.0 - w.delta) / mean_ang),
        (true, false) => (1.0 / mean_geo, 0.0),
        (false, true) => (0.0, 1.0 / mean_ang),
        (false, false) => (0.0, 0.0),
    };
    let weights = steps
        .iter()
        .zip(&angles)
        .map(|(d, t)| a * d + b * t)
        .collect();
    geo.with_weights(weights)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn concave_edges_cost_more_than_convex_ones_of_the_same_angle() {
        // Flat, then up at slope 1 from x = 6 (a concave valley), then level again from
        // x = 12 (a convex ridge of the same 45° bend). The grid is wound towards +z.
        let m = shapes::grid(18, 2, |x, _| (x - 6.0).clamp(0.0, 6.0));
        let sm = SegmentMesh::new(&m);
        let g = angular_graph(&sm, AngularWeights::default());
        let c = sm.centroids();
        // The heaviest edge whose two centroids straddle x = `at`.
        let crossing = |at: f64| -> f64 {
            (0..g.node_count())
                .flat_map(|f| g.neighbors(f).map(move |(h, w)| (f, h as usize, w)))
                .filter(|&(f, h, _)| (c[f].x - at) * (c[h].x - at) < 0.0)
                .map(|(_, _, w)| w)
                .fold(0.0, f64::max)
        };
        let (valley, ridge, flat) = (crossing(6.0), crossing(12.0), crossing(3.0));
        assert!(valley > 2.0 * ridge, "valley {valley}, ridge {ridge}");
        assert!(ridge > flat, "ridge {ridge}, flat {flat}");
        // With δ = 1 the distance is the plain geodesic one.
        let geo = angular_graph(
            &sm,
            AngularWeights {
                delta: 1.0,
                convex: 0.1,
            },
        );
        let (a, b) = (geo.distances_from(&[0]), sm.graph().distances_from(&[0]));
        let scale = b[1] / a[1];
        for (x, y) in a.iter().zip(&b) {
            assert!((x * scale - y).abs() < 1e-9 * y.max(1.0));
        }
    }
}
