//! Bottom-up merging (paper Section III-A, after Garland et al.).
//!
//! Every face starts as its own segment; pairs of adjacent faces are merged, flattest first,
//! with a union-find (the paper relabels by scanning the whole array at each merge, which is
//! quadratic).
//!
//! **Deviation from the paper's text.** Steps 4-7 sort the scores 1 - n_i·n_j in *decreasing*
//! order and stop below s_min, which would merge the sharpest creases first; the paper itself
//! calls the score a measure of flatness. We implement the intended reading: merge in
//! *increasing* score order and stop when the next score exceeds `threshold` (an upper bound on
//! 1 - n_i·n_j, in [0, 2]) or when `k` segments remain, whichever comes first.
//!
//! Two scorings ([`Score`]):
//! - [`Score::Normal`], the paper's: 1 - n_i·n_j per adjacent face pair, fixed in advance.
//!   Normals are taken consistently across each edge (a pair whose windings disagree uses
//!   -n_j), so a mesh with a few flipped faces is scored as if oriented. A degenerate face has
//!   a zero normal, hence score 1 with every neighbour (as for a right angle).
//! - [`Score::PlaneFit`], Garland's: merging two clusters costs the (area fraction weighted)
//!   plane-fit error of the union plus a compactness penalty, kept in a priority queue and
//!   re-evaluated as clusters grow. Plain normal-score linkage at a target k leaves one giant
//!   segment and k-1 slivers; this cost grows with cluster size, so clusters grow evenly.
//!
//! Merges never cross components, so a mesh with c components ends with at least c segments.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::{DMat3, DVec3};

use super::{Result, SegmentError, SegmentMesh, Segmentation, check_range};
use crate::mesh::UnionFind;

nimbus_base::names::named_enum!(
    /// How a merge is scored.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Score("score") {
        /// The paper's 1 - n_i·n_j between adjacent faces.
        #[default]
        Normal = "normal",
        /// Garland's plane-fit error of the merged cluster plus a compactness term.
        PlaneFit = "plane-fit",
    }
);

/// Parameters of [`segment`].
#[derive(Debug, Clone, PartialEq)]
pub struct BottomUpParams {
    /// Stop when this many segments remain.
    pub k: Option<usize>,
    /// Stop when the next merge would score above this ([`Score::Normal`]: 0..=2;
    /// [`Score::PlaneFit`]: any non-negative cost).
    pub threshold: Option<f64>,
    /// The scoring.
    pub score: Score,
    /// Weight of the compactness penalty of [`Score::PlaneFit`] (default
    /// [`DEFAULT_COMPACTNESS`]).
    pub compactness: f64,
}

/// The default weight of the plane-fit cost's compactness term.
pub const DEFAULT_COMPACTNESS: f64 = 0.1;

/// The threshold used when neither `k` nor `threshold` is given to the normal score: pairs
/// within about 26 degrees merge.
pub const DEFAULT_NORMAL_THRESHOLD: f64 = 0.1;

impl Default for BottomUpParams {
    fn default() -> Self {
        BottomUpParams {
            k: None,
            threshold: None,
            score: Score::Normal,
            compactness: DEFAULT_COMPACTNESS,
        }
    }
}

/// Segments `sm` bottom-up.
///
/// With neither `k` nor `threshold`, the normal score stops at
/// [`DEFAULT_NORMAL_THRESHOLD`] and the plane-fit cost requires one of them.
///
/// # Errors
/// [`SegmentError::BadK`] for k outside 1..=faces, [`SegmentError::OutOfRange`] for a
/// threshold outside its range or a negative compactness, [`SegmentError::Invalid`] for a
/// plane-fit run with neither stopping rule.
pub fn segment(sm: &SegmentMesh<'_>, p: &BottomUpParams) -> Result<Segmentation> {
    if let Some(k) = p.k {
        sm.check_k(k)?;
    }
    p.validate()?;
    match p.score {
        Score::Normal => {
            let threshold = match (p.k, p.threshold) {
                (None, None) => Some(DEFAULT_NORMAL_THRESHOLD),
                (_, t) => t,
            };
            Ok(normal_score(sm, p.k.unwrap_or(1), threshold))
        }
        Score::PlaneFit => Ok(plane_fit(sm, p.k.unwrap_or(1), p.threshold, p.compactness)),
    }
}

impl BottomUpParams {
    /// Checks what does not depend on the mesh: the threshold's and the compactness's ranges,
    /// and that the plane-fit score has a stopping rule.
    ///
    /// # Errors
    /// [`SegmentError::OutOfRange`] or [`SegmentError::Invalid`], as [`segment`].
    pub fn validate(&self) -> Result<()> {
        match self.score {
            Score::Normal => {
                if let Some(t) = self.threshold {
                    check_range("threshold", t, 0.0, 2.0, "0..=2 (a bound on 1 - n_i·n_j)")?;
                }
            }
            Score::PlaneFit => {
                if let Some(t) = self.threshold {
                    check_range("threshold", t, 0.0, f64::MAX, "a non-negative merge cost")?;
                }
                check_range(
                    "compactness",
                    self.compactness,
                    0.0,
                    1e6,
                    "a non-negative weight",
                )?;
                if self.k.is_none() && self.threshold.is_none() {
                    return Err(SegmentError::Invalid(
                        "the plane-fit score needs k or a threshold".into(),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The bits of a non-negative score or threshold, which order like the numbers. A threshold of
/// −0 is 0: its sign bit would otherwise make it the largest of all and merge everything.
fn score_bits(t: f64) -> u64 {
    if t == 0.0 { 0 } else { t.to_bits() }
}

/// The paper's scores: one per adjacent face pair (each pair of faces on an edge).
pub fn pair_scores(sm: &SegmentMesh<'_>) -> Vec<(f64, u32, u32)> {
    let t = sm.topology();
    let n = sm.normals();
    let mut pairs = Vec::with_capacity(t.edge_count());
    for e in 0..t.edge_count() {
        let fs = t.edge_faces(e);
        if fs.len() < 2 {
            continue;
        }
        let dirs = t.edge_face_directions(e);
        for i in 0..fs.len() {
            for j in i + 1..fs.len() {
                let (a, b) = (fs[i], fs[j]);
                let dot = n[a as usize].dot(n[b as usize]);
                // Consistent windings walk the shared edge in opposite directions.
                let dot = if dirs[i] != dirs[j] { dot } else { -dot };
                pairs.push(((1.0 - dot).clamp(0.0, 2.0), a, b));
            }
        }
    }
    pairs
}

fn normal_score(sm: &SegmentMesh<'_>, k: usize, threshold: Option<f64>) -> Segmentation {
    let mut pairs: Vec<(u64, u32, u32)> = pair_scores(sm)
        .into_iter()
        .map(|(s, a, b)| (s.to_bits(), a, b))
        .collect();
    // Non-negative f64 bits sort like the numbers; face indices break ties deterministically.
    pairs.sort_unstable();
    let limit = threshold.map(score_bits);
    let mut uf = UnionFind::new(sm.face_count());
    let mut segments = sm.face_count();
    for (s, a, b) in pairs {
        if segments <= k || limit.is_some_and(|l| s > l) {
            break;
        }
        if uf.union(a, b) {
            segments -= 1;
        }
    }
    Segmentation::from_labels(uf.labels())
}

/// Moments of a cluster of triangles.
#[derive(Debug, Clone, Copy)]
struct Cluster {
    area: f64,
    /// ∫ x dA.
    first: DVec3,
    /// ∫ x xᵀ dA.
    second: DMat3,
    perimeter: f64,
}

impl Cluster {
    fn merge(&self, o: &Cluster, shared: f64) -> Cluster {
        Cluster {
            area: self.area + o.area,
            first: self.first + o.first,
            second: self.second + o.second,
            perimeter: (self.perimeter + o.perimeter - 2.0 * shared).max(0.0),
        }
    }

    /// Mean squared distance of the cluster's surface to its best-fitting plane (the smallest
    /// eigenvalue of the area covariance).
    fn fit(&self) -> f64 {
        if self.area <= 0.0 {
            return 0.0;
        }
        let mu = self.first / self.area;
        let c = self.second * (1.0 / self.area) - outer(mu, mu);
        smallest_eigenvalue(c).max(0.0)
    }
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The smallest eigenvalue of a symmetric 3×3 matrix (closed form, trigonometric).
pub(crate) fn smallest_eigenvalue(m: DMat3) -> f64 {
    let (a, b, c) = (m.x_axis.x, m.y_axis.y, m.z_axis.z);
    let (d, e, f) = (m.y_axis.x, m.z_axis.y, m.z_axis.x);
    let p1 = d * d + e * e + f * f;
    let q = (a + b + c) / 3.0;
    if p1 <= 1e-30 * (a * a + b * b + c * c).max(f64::MIN_POSITIVE) {
        return a.min(b).min(c);
    }
    let p2 = (a - q).powi(2) + (b - q).powi(2) + (c - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let bm = (m - DMat3::from_diagonal(DVec3::splat(q))) * (1.0 / p);
    let r = (bm.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
}

/// Garland-style greedy clustering with a priority queue of cluster pairs.
fn plane_fit(sm: &SegmentMesh<'_>, k: usize, threshold: Option<f64>, alpha: f64) -> Segmentation {
    let mesh = sm.mesh();
    let t = sm.topology();
    let nf = sm.face_count();
    let total_area: f64 = sm.areas().iter().sum::<f64>().max(f64::MIN_POSITIVE);
    // The radius of a sphere with the mesh's area: makes the fit error dimensionless.
    let r2 = total_area / (4.0 * std::f64::consts::PI);
    let edge_len: Vec<f64> = t
        .edges()
        .iter()
        .map(|&[a, b]| mesh.positions()[a as usize].distance(mesh.positions()[b as usize]))
        .collect();
    let mut clusters: Vec<Cluster> = (0..nf)
        .map(|f| {
            let [p0, p1, p2] = mesh.triangle(f);
            let a = sm.areas()[f];
            let s = p0 + p1 + p2;
            let second = (outer(p0, p0) + outer(p1, p1) + outer(p2, p2) + outer(s, s)) * (a / 12.0);
            let perimeter = t
                .face_edges(f)
                .iter()
                // u32::MAX marks a corner pair with no edge (a degenerate face).
                .filter(|&&e| e != u32::MAX)
                .map(|&e| edge_len[e as usize])
                .sum();
            Cluster {
                area: a,
                first: s * (a / 3.0),
                second,
                perimeter,
            }
        })
        .collect();
    // Neighbour lists per cluster: (neighbour, shared boundary length), sorted by neighbour.
    let mut adj: Vec<Vec<(u32, f64)>> = (0..nf)
        .map(|f| {
            let mut row: Vec<(u32, f64)> = t
                .face_neighbors(f)
                .iter()
                .zip(t.face_neighbor_edges(f))
                .map(|(&g, &e)| (g, edge_len[e as usize]))
                .collect();
            merge_row(&mut row);
            row
        })
        .collect();
    let cost = |c: &Cluster| -> f64 {
        let frac = c.area / total_area;
        let shape = if c.area > 0.0 {
            c.perimeter * c.perimeter / (4.0 * std::f64::consts::PI * c.area)
        } else {
            0.0
        };
        frac * (c.fit() / r2 + alpha * shape)
    };
    let mut stamp = vec![0u32; nf];
    let mut alive = vec![true; nf];
    let mut heap: BinaryHeap<Reverse<PairEntry>> = BinaryHeap::new();
    for a in 0..nf {
        for &(b, shared) in &adj[a] {
            if (b as usize) > a {
                let c = cost(&clusters[a].merge(&clusters[b as usize], shared));
                heap.push(Reverse((c.to_bits(), a as u32, b, 0, 0)));
            }
        }
    }
    let limit = threshold.map(score_bits);
    let mut segments = nf;
    let mut uf = UnionFind::new(nf);
    while segments > k {
        let Some(Reverse((c, a, b, sa, sb))) = heap.pop() else {
            break;
        };
        let (au, bu) = (a as usize, b as usize);
        if !alive[au] || !alive[bu] || stamp[au] != sa || stamp[bu] != sb {
            continue;
        }
        if limit.is_some_and(|l| c > l) {
            break;
        }
        // Merge b into a. Neighbour rows may name clusters that have since been merged
        // away; they are resolved through the union-find when read.
        let mut row = std::mem::take(&mut adj[au]);
        row.extend(std::mem::take(&mut adj[bu]));
        for r in row.iter_mut() {
            r.0 = uf.find(r.0);
        }
        let (ra, rb) = (uf.find(a), uf.find(b));
        let shared: f64 = row
            .iter()
            .filter(|&&(n, _)| n == rb || n == ra)
            .map(|&(_, s)| s)
            .sum::<f64>()
            * 0.5;
        clusters[au] = clusters[au].merge(&clusters[bu], shared);
        alive[bu] = false;
        uf.union(a, b);
        // Keep the merged cluster's data under the union-find root.
        let root = uf.find(a) as usize;
        if root != au {
            clusters[root] = clusters[au];
            alive[au] = false;
            alive[root] = true;
        }
        row.retain(|&(n, _)| n != ra && n != rb);
        merge_row(&mut row);
        stamp[root] += 1;
        for &(n, s) in &row {
            let nu = n as usize;
            let c = cost(&clusters[root].merge(&clusters[nu], s));
            let r = root as u32;
            let (lo, hi) = if r < n { (r, n) } else { (n, r) };
            let (slo, shi) = (stamp[lo as usize], stamp[hi as usize]);
            heap.push(Reverse((c.to_bits(), lo, hi, slo, shi)));
        }
        adj[root] = row;
        segments -= 1;
    }
    Segmentation::from_labels(uf.labels())
}

/// A queued merge: (cost bits, cluster a, cluster b, a's stamp, b's stamp).
type PairEntry = (u64, u32, u32, u32, u32);

/// Sorts a neighbour row by neighbour and sums the shared lengths of repeated neighbours.
fn merge_row(row: &mut Vec<(u32, f64)>) {
    row.sort_unstable_by_key(|&(n, _)| n);
    let mut out: Vec<(u32, f64)> = Vec::with_capacity(row.len());
    for &(n, s) in row.iter() {
        match out.last_mut() {
            Some(last) if last.0 == n => last.1 += s,
            _ => out.push((n, s)),
        }
    }
    *row = out;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalue_of_diagonal_and_rotated() {
        let m = DMat3::from_diagonal(DVec3::new(3.0, 1.0, 2.0));
        assert!((smallest_eigenvalue(m) - 1.0).abs() < 1e-12);
        let r = DMat3::from_rotation_y(0.3) * DMat3::from_rotation_x(0.7);
        let m2 = r * m * r.transpose();
        assert!((smallest_eigenvalue(m2) - 1.0).abs() < 1e-9);
    }
}
