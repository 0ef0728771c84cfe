//! Orientation patch count (molaR's `OPC` and `OPCr`): faces binned into eight 45° sectors
//! by the xy-direction of their normals, edge-connected same-bin faces joined into patches,
//! and the patches above a size threshold counted.

use std::f64::consts::PI;

use super::MeasureError;
use super::surface::{Surface, round_half_even};
use crate::mesh::UnionFind;

/// When a patch counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchRule {
    /// With `min_area == 0`: a patch counts when it has at least this many faces (3).
    pub min_faces: usize,
    /// When positive: a patch counts when its area exceeds this fraction of the total area
    /// (and `min_faces` is ignored), as in molaR.
    pub min_area: f64,
}

impl Default for PatchRule {
    fn default() -> Self {
        PatchRule {
            min_faces: 3,
            min_area: 0.0,
        }
    }
}

/// OPC of a mesh: the pinned JSON object.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Opc {
    /// Counted patches.
    pub patches: usize,
    /// Counted patches per bin, bins 1 to 8 from (−180°, −135°] on.
    pub per_bin: [usize; 8],
}

/// OPC with its per-face bins and patches, for maps.
#[derive(Debug, Clone)]
pub struct OpcFaces {
    /// The counts.
    pub summary: Opc,
    /// The bin of each face, 0 to 7.
    pub bin: Vec<u8>,
    /// The patch of each face (patches numbered from 0).
    pub patch: Vec<u32>,
    /// Whether each patch counted.
    pub counted: Vec<bool>,
}

/// OPCR: OPC at `steps` rotations `step_size` degrees apart, and their mean.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Opcr {
    /// The mean patch count, rounded to two decimals as molaR does.
    pub mean: f64,
    /// The patch count of each rotation.
    pub runs: Vec<usize>,
}

/// OPC with the normals rotated `rotation` degrees counter-clockwise about +z.
///
/// # Errors
/// [`MeasureError::NoDirection`] when no face has a defined direction (every normal vertical
/// or degenerate).
pub fn opc(
    surface: &Surface<'_>,
    rotation: f64,
    rule: &PatchRule,
) -> Result<OpcFaces, MeasureError> {
    let bin = bins(surface, rotation)?;
    let (patch, patch_count) = patches(surface, &bin);
    let mut faces = vec![0usize; patch_count];
    let mut area = vec![0.0; patch_count];
    let mut patch_bin = vec![0u8; patch_count];
    for (f, &p) in patch.iter().enumerate() {
        faces[p as usize] += 1;
        area[p as usize] += surface.areas()[f];
        patch_bin[p as usize] = bin[f];
    }
    let total_area = surface.area();
    let counted: Vec<bool> = (0..patch_count)
        .map(|p| {
            if rule.min_area == 0.0 {
                faces[p] >= rule.min_faces
            } else {
                area[p] > rule.min_area * total_area
            }
        })
        .collect();
    let mut per_bin = [0usize; 8];
    for p in (0..patch_count).filter(|&p| counted[p]) {
        per_bin[patch_bin[p] as usize] += 1;
    }
    Ok(OpcFaces {
        summary: Opc {
            patches: per_bin.iter().sum(),
            per_bin,
        },
        bin,
        patch,
        counted,
    })
}

/// OPCR over `steps` rotations of `step_size` degrees.
///
/// # Errors
/// As [`opc`].
pub fn opcr(
    surface: &Surface<'_>,
    steps: u32,
    step_size: f64,
    rule: &PatchRule,
) -> Result<Opcr, MeasureError> {
    let runs = (0..steps)
        .map(|j| opc(surface, f64::from(j) * step_size, rule).map(|o| o.summary.patches))
        .collect::<Result<Vec<_>, _>>()?;
    let mean = runs.iter().sum::<usize>() as f64 / runs.len().max(1) as f64;
    Ok(Opcr {
        mean: round_half_even(mean * 100.0) / 100.0,
        runs,
    })
}

/// The bin (0 to 7) of each face; a face whose direction is undefined (NaN or exactly −180°)
/// takes the bin of the next defined face, wrapping from the last face to the second as
/// molaR's loop does.
fn bins(surface: &Surface<'_>, rotation: f64) -> Result<Vec<u8>, MeasureError> {
    let theta = rotation * PI / 180.0;
    let (sin, cos) = theta.sin_cos();
    let breaks: Vec<f64> = (0..=8)
        .map(|k| match k {
            0 => -PI,
            8 => PI,
            _ => -PI + f64::from(k) * (2.0 * PI / 8.0),
        })
        .collect();
    let raw: Vec<Option<u8>> = surface
        .normals()
        .iter()
        .map(|n| {
            let (x, y) = if rotation == 0.0 {
                (n.x, n.y)
            } else {
                (n.x * cos - n.y * sin, n.x * sin + n.y * cos)
            };
            let phi = y.atan2(x);
            if phi.is_nan() || phi <= breaks[0] {
                return None;
            }
            // The first right-closed break at or above phi; the estimate from the angle is
            // corrected against the breaks themselves so values on a break bin as R does.
            let mut k = (((phi + PI) / (PI / 4.0)).ceil() as usize).clamp(1, 8);
            while k > 1 && phi <= breaks[k - 1] {
                k -= 1;
            }
            while k < 8 && phi > breaks[k] {
                k += 1;
            }
            Some((k - 1) as u8)
        })
        .collect();
    let n = raw.len();
    if raw.iter().all(Option::is_none) {
        return Err(MeasureError::NoDirection);
    }
    Ok((0..n)
        .map(|f| {
            let mut g = f;
            loop {
                if let Some(b) = raw[g] {
                    return b;
                }
                g = if g + 1 >= n { 1.min(n - 1) } else { g + 1 };
            }
        })
        .collect())
}

/// Patches: faces of one bin joined across an edge that exactly two faces of that bin use
/// (a union-find over the edges' face pairs). Returns each face's patch, numbered in order of
/// each patch's first face, and the patch count.
fn patches(surface: &Surface<'_>, bin: &[u8]) -> (Vec<u32>, usize) {
    let t = surface.topology();
    let nf = bin.len();
    let mut sets = UnionFind::new(nf);
    let mut join = |f: u32, g: u32| {
        sets.union(f, g);
    };
    for e in 0..t.edge_count() {
        match *t.edge_faces(e) {
            [] | [_] => {}
            [f, g] => {
                if bin[f as usize] == bin[g as usize] {
                    join(f, g);
                }
            }
            ref faces => {
                // A non-manifold edge links two faces only when no third face of their bin
                // shares it.
                for b in 0..8u8 {
                    let mut same = faces.iter().filter(|&&f| bin[f as usize] == b);
                    if let (Some(&f), Some(&g), None) = (same.next(), same.next(), same.next()) {
                        join(f, g);
                    }
                }
            }
        }
    }
    let roots = sets.labels();
    let mut number = vec![u32::MAX; nf];
    let mut count = 0u32;
    let patch = roots
        .iter()
        .map(|&r| {
            if number[r as usize] == u32::MAX {
                number[r as usize] = count;
                count += 1;
            }
            number[r as usize]
        })
        .collect();
    (patch, count as usize)
}
