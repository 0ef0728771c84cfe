//! Relief index (molaR's `RFI`): half the log of the 3-D surface area over the area of the
//! occlusal footprint, the footprint being the polygon through the chords of the α-hull of
//! every vertex's (x, y), fanned from the vertex centroid.

use std::collections::HashSet;

use glam::{DVec2, DVec3};

use super::MeasureError;
use super::alpha_hull::{HullArc, hull_arcs};
use super::surface::Surface;

/// RFI of a mesh: the pinned JSON object.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Rfi {
    /// ln(sqrt(area_3d) / sqrt(area_2d)).
    pub rfi: f64,
    /// The surface area.
    pub area_3d: f64,
    /// The footprint area.
    pub area_2d: f64,
    /// molaR's `Alpha_Warning`: an arc end lies inside a fan triangle, so the footprint is
    /// overestimated (`molaR_Batch` reports no RFI then).
    pub alpha_warning: bool,
}

/// RFI with the footprint's chords, for pictures.
#[derive(Debug, Clone)]
pub struct RfiFootprint {
    /// The values.
    pub summary: Rfi,
    /// The footprint's chords as pairs of vertex indices (the centroid is not among them).
    pub chords: Vec<[usize; 2]>,
}

/// Computes RFI with α the radius of the hull's empty discs in units of molaR's scaled copy.
///
/// # Errors
/// Where molaR stops: [`MeasureError::ClosedSurface`] (no footprint), [`MeasureError::Hull`]
/// (a degenerate footprint, an α that needs adjusting), [`MeasureError::DegenerateFan`].
pub fn rfi(surface: &Surface<'_>, alpha: f64) -> Result<RfiFootprint, MeasureError> {
    if !surface.has_boundary() {
        return Err(MeasureError::ClosedSurface);
    }
    let positions = surface.mesh().positions();
    let k = surface.scale();
    let centred = |ps: &mut dyn Iterator<Item = DVec3>| -> Vec<DVec2> {
        let ps: Vec<DVec3> = ps.collect();
        let mean = ps.iter().copied().sum::<DVec3>() / ps.len() as f64;
        let mut xy: Vec<DVec2> = ps.iter().map(|p| (*p - mean).truncate()).collect();
        xy.push(DVec2::ZERO);
        xy
    };
    let original = centred(&mut positions.iter().copied());
    let scaled = centred(&mut positions.iter().map(|&p| p * k));
    let kept = molar_unique(&scaled);
    let p: Vec<DVec2> = kept.iter().map(|&i| original[i]).collect();
    let q: Vec<DVec2> = kept.iter().map(|&i| scaled[i]).collect();
    let arcs = hull_arcs(&q, alpha)?;
    let area_2d: f64 = arcs
        .iter()
        .map(|a| 0.5 * p[a.end1].perp_dot(p[a.end2]).abs())
        .sum();
    let alpha_warning = alpha_warning(&q, &arcs)?;
    let area_3d = surface.area();
    // The appended centroid has index n (when the filter kept it).
    let n = positions.len();
    let chords = arcs
        .iter()
        .map(|a| [kept[a.end1], kept[a.end2]])
        .filter(|c| c[0] != n && c[1] != n)
        .collect();
    Ok(RfiFootprint {
        summary: Rfi {
            rfi: (area_3d.sqrt() / area_2d.sqrt()).ln(),
            area_3d,
            area_2d,
            alpha_warning,
        },
        chords,
    })
}

/// molaR's duplicate filter: a point goes when its x equals some earlier point's x and its y
/// some earlier point's y (not necessarily the same point's). Returns the kept indices.
fn molar_unique(points: &[DVec2]) -> Vec<usize> {
    let mut xs = HashSet::with_capacity(points.len());
    let mut ys = HashSet::with_capacity(points.len());
    let mut kept = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        // -0.0 and 0.0 are equal in R; compare their bits after adding zero.
        let (x, y) = ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits());
        let seen = xs.contains(&x) && ys.contains(&y);
        xs.insert(x);
        ys.insert(y);
        if !seen {
            kept.push(i);
        }
    }
    kept
}

/// Whether some arc end lies strictly inside some fan triangle (centroid, end1, end2).
///
/// # Errors
/// [`MeasureError::DegenerateFan`]: R's test meets a NaN there and stops.
fn alpha_warning(q: &[DVec2], arcs: &[HullArc]) -> Result<bool, MeasureError> {
    let origin = DVec2::ZERO;
    let ends: Vec<DVec2> = arcs.iter().flat_map(|a| [q[a.end1], q[a.end2]]).collect();
    for a in arcs {
        let (b, c) = (q[a.end1] - origin, q[a.end2] - origin);
        let det = b.perp_dot(c);
        if det == 0.0 {
            return Err(MeasureError::DegenerateFan);
        }
        let (lo, hi) = (b.min(c).min(DVec2::ZERO), b.max(c).max(DVec2::ZERO));
        for &e in &ends {
            let x = e - origin;
            if x.cmplt(lo).any() || x.cmpgt(hi).any() {
                continue;
            }
            let s = x.perp_dot(c) / det;
            let t = b.perp_dot(x) / det;
            if s > 0.0 && t > 0.0 && 1.0 - s - t > 0.0 {
                return Ok(true);
            }
        }
    }
    Ok(false)
}
