//! Curvature watershed (paper Section III-C, after Page et al.).
//!
//! 1. Principal curvatures per vertex ([`principal_curvatures`]); the height thresholded and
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
//! maxima of the height seed the flood (`segment::peaks`): the convex regions that stand highest above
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
//! uses the k-ring quadric fit of [`quadric_curvatures`] instead (for the markers, the flood
//! or both).
//!
//! A component of the mesh with no marker gets one basin, seeded at its most convex vertex;
//! a mesh with no marker at all is one segment per component.

mod flood;
mod height;
mod markers;
mod merge;

use super::{Result, SegmentMesh, Segmentation, check_range};
use crate::mesh::curvature::{Curvature, principal_curvatures, quadric_curvatures};

/// The most rounds of smoothing a segmentation may ask for: each round averages every vertex
/// with its neighbours, so long before this the curvature is flat.
pub const MAX_SMOOTHING: u32 = 1000;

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
    /// Rusinkiewicz's 1-ring tensor ([`principal_curvatures`]).
    Tensor,
    /// A quadric fitted over the given number of vertex rings ([`quadric_curvatures`]).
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

/// How the watershed picks its markers for a target k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarkerRule {
    /// The threshold (of 24 quantiles) whose k-th largest cleaned marker is largest, then
    /// the k largest markers.
    Threshold,
    /// The k most persistent maxima of the height, each a one-vertex marker (`segment::peaks`);
    /// maxima whose region, where it merges with a more convex one, has less than
    /// `min_area` (a fraction of the total area) come last.
    Persistence {
        /// The smallest part, as a fraction of the area.
        min_area: f64,
    },
}

impl WatershedParams {
    /// Checks what does not depend on the mesh: a finite threshold, `min_marker` in 0..1.
    ///
    /// # Errors
    /// [`super::SegmentError::OutOfRange`], as [`segment`].
    pub fn validate(&self) -> Result<()> {
        if let Some(t) = self.threshold {
            check_range("threshold", t, -1e12, 1e12, "a finite value of k2·R or H·R")?;
        }
        check_range(
            "min-marker",
            self.min_marker,
            0.0,
            1.0,
            "a fraction in 0..1",
        )
    }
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
    p.validate()?;
    let curv = p.curvature.compute(sm);
    let flood_curv = p
        .flood_curvature
        .filter(|&c| c != p.curvature)
        .map(|c| c.compute(sm));
    Ok(segment_with(sm, &curv, flood_curv.as_ref(), p))
}

/// [`segment`] with the curvature already computed (parameters already checked): `curv` for
/// the markers, `flood_curv` (default `curv`) for the flood order.
///
/// The steps: the height per vertex ([`height`]), the markers ([`markers`]: persistent peaks,
/// a threshold, or the best of 24 quantiles, then the k largest), the priority flood
/// ([`flood`]), with `merge` the basin merging ([`merge`]), and faces by majority of corners.
pub fn segment_with(
    sm: &SegmentMesh<'_>,
    curv: &Curvature,
    flood_curv: Option<&Curvature>,
    p: &WatershedParams,
) -> WatershedResult {
    let t = sm.topology();
    let total_area: f64 = sm.areas().iter().sum();
    let r = (total_area / (4.0 * std::f64::consts::PI)).sqrt();
    let flip = height::inward_vertices(sm);
    let h = height::smooth(t, p.height.of(curv, &flip, r), p.smoothing);
    let used = height::used_vertices(sm);
    let area = &curv.point_areas;
    let cleaner = markers::Cleaner {
        t,
        h: &h,
        used: &used,
        area,
        min_area: p.min_marker * total_area,
        morphology: p.morphology,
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
    let (threshold, (mut comp, comp_area)) = match (&peaks, p.threshold, p.k) {
        (Some(peaks), _, _) => markers::peak_seeds(peaks, &h),
        (None, Some(th), _) => (th, cleaner.clean(th)),
        (None, None, None) => (0.0, cleaner.clean(0.0)),
        (None, None, Some(k)) => cleaner.best_quantile(k, p.merge),
    };
    let marker_count = match p.k.filter(|_| !p.merge) {
        Some(k) => markers::keep_largest(&mut comp, &comp_area, k),
        None => comp_area.len(),
    };
    let hf = flood_curv.map(|c| p.height.of(c, &flip, r));
    let hf = hf.as_ref().unwrap_or(&h);
    let mut vertex_label = flood::flood(t, hf, &comp, &used, marker_count as u32);
    if let Some(peaks) = &peaks {
        markers::peak_regions(peaks, &h, &vertex_label, &mut comp);
    }
    if let Some(k) = p.k.filter(|_| p.merge) {
        merge::merge_basins(t, hf, area, &mut vertex_label, k);
    }
    let faces = sm.mesh().faces();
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
        markers: marker_count,
        mean_curvature: h,
    }
}

/// The label most corners of a face carry (ties to the lowest label).
fn majority(l: [u32; 3]) -> u32 {
    if l[0] == l[1] || l[0] == l[2] {
        l[0]
    } else if l[1] == l[2] {
        l[1]
    } else {
        l[0].min(l[1]).min(l[2])
    }
}
