//! Dirichlet normal energy (molaR's `DNE`): the bending energy of the vertex-normal field,
//! split into convex and concave parts by the sign of a per-face curvature estimate.

use glam::DVec3;

use super::MeasureError;
use super::surface::{BoundaryDiscard, Surface, quantile7};

nimbus_base::names::named_enum!(
    /// Which faces the outlier quantile is taken over (molaR's `oex`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum OutlierScope("outlier scope") {
        /// One quantile over all faces (`oex = 'c'`, the default).
        #[default]
        Combined = "c",
        /// A quantile within the convex and within the concave faces (`oex = 's'`).
        Split = "s",
    }
);

/// How a face's curvature sign (kappa) is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum KappaRule {
    /// molaR's index table: edge (a, b) twice, (c, a) once, (b, c) never (the quirk).
    #[default]
    Molar,
    /// The mean over the three edges.
    ThreeEdges,
}

/// What a vertex used by a single face gets as its energy normal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoneVertexNormal {
    /// The zero vector, as molaR's `Equal_Vertex_Normals` leaves it (the quirk).
    #[default]
    Zero,
    /// The normal of its one face.
    Face,
}

/// The parameters of DNE, named as molaR's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DneParams {
    /// Percentage of the highest energy densities dropped (molaR's `outliers`, 0.1).
    pub outliers: f64,
    /// Curvature threshold between concave (≤) and convex (>) faces, in scaled units (0).
    pub kappa: f64,
    /// Faces whose energy is set to zero at the boundary.
    pub boundary: BoundaryDiscard,
    /// Where the outlier quantile is taken.
    pub scope: OutlierScope,
    /// Kappa's edge rule.
    pub kappa_rule: KappaRule,
    /// The energy normal of a vertex with one face.
    pub lone_normal: LoneVertexNormal,
}

/// DNE's share of [`super::Params::default`], so each default is written once.
impl Default for DneParams {
    fn default() -> Self {
        super::Params::default().dne()
    }
}

/// DNE of a mesh: the pinned JSON object.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Dne {
    /// Σ e_f a_f over all faces after the boundary and outlier zeros.
    pub total: f64,
    /// The same over the faces with kappa above the threshold.
    pub convex: f64,
    /// The same over the other faces.
    pub concave: f64,
    /// The area of the convex faces (all of them, discarded ones included).
    pub convex_area: f64,
    /// The area of the concave faces.
    pub concave_area: f64,
    /// Faces zeroed by the boundary discard.
    pub boundary_faces: usize,
    /// Faces zeroed as outliers.
    pub outlier_faces: usize,
}

/// DNE with its per-face values, for maps.
#[derive(Debug, Clone)]
pub struct DneFaces {
    /// The totals.
    pub summary: Dne,
    /// Energy density per face in the mesh's own units (1/length²), zero where discarded.
    pub density: Vec<f64>,
    /// Whether each face counts as convex.
    pub convex: Vec<bool>,
}

/// Computes DNE on `surface`.
///
/// # Errors
/// [`MeasureError::SplitScopeOneSided`] when the split outlier scope meets an empty convex or
/// concave group.
pub fn dne(surface: &Surface<'_>, params: &DneParams) -> Result<DneFaces, MeasureError> {
    let mesh = surface.mesh();
    let k = surface.scale();
    let q: Vec<DVec3> = mesh.positions().iter().map(|&p| p * k).collect();
    let energy_normals = equal_weight_normals(surface, params.lone_normal);
    let stored = crate::mesh::vertex_normals(mesh);
    let nf = mesh.face_count();
    let mut e = vec![0.0; nf];
    let mut a = vec![0.0; nf];
    let mut kappa = vec![0.0; nf];
    for (f, &[ia, ib, ic]) in mesh.faces().iter().enumerate() {
        let (ia, ib, ic) = (ia as usize, ib as usize, ic as usize);
        let u = q[ib] - q[ia];
        let w = q[ic] - q[ia];
        let s = energy_normals[ib] - energy_normals[ia];
        let t = energy_normals[ic] - energy_normals[ia];
        let (uu, uw, ww) = (u.dot(u), u.dot(w), w.dot(w));
        let det = uu * ww - uw * uw;
        a[f] = 0.5 * det.max(0.0).sqrt();
        // molaR zeroes the energy of an ill-conditioned first fundamental form (1-norm
        // condition number above 1e5); a singular one is the limit of that.
        let norm1 = (uu + uw.abs()).max(uw.abs() + ww);
        if det > 0.0 && norm1 * norm1 / det <= 1e5 {
            e[f] = (ww * s.dot(s) - 2.0 * uw * s.dot(t) + uu * t.dot(t)) / det;
        }
        let pair = |j: usize, l: usize| {
            let d = q[j] - q[l];
            (stored[j] - stored[l]).dot(d) / d.length_squared()
        };
        kappa[f] = match params.kappa_rule {
            KappaRule::Molar => (2.0 * pair(ib, ia) + pair(ic, ia)) / 3.0,
            KappaRule::ThreeEdges => (pair(ib, ia) + pair(ic, ib) + pair(ia, ic)) / 3.0,
        };
    }
    let convex: Vec<bool> = kappa.iter().map(|&kf| kf > params.kappa).collect();
    let mut boundary_faces = 0;
    for (f, ef) in e.iter_mut().enumerate() {
        if surface.discarded(params.boundary, f) {
            *ef = 0.0;
            boundary_faces += 1;
        }
    }
    let keep = (100.0 - params.outliers) / 100.0;
    let outlier_faces = match params.scope {
        OutlierScope::Combined => zero_above_quantile(&mut e, |_| true, keep),
        OutlierScope::Split => {
            if convex.iter().all(|&c| c) || convex.iter().all(|&c| !c) {
                return Err(MeasureError::SplitScopeOneSided);
            }
            zero_above_quantile(&mut e, |f| convex[f], keep)
                + zero_above_quantile(&mut e, |f| !convex[f], keep)
        }
    };
    let mut summary = Dne {
        total: 0.0,
        convex: 0.0,
        concave: 0.0,
        convex_area: 0.0,
        concave_area: 0.0,
        boundary_faces,
        outlier_faces,
    };
    for f in 0..nf {
        let energy = e[f] * a[f];
        summary.total += energy;
        if convex[f] {
            summary.convex += energy;
            summary.convex_area += surface.areas()[f];
        } else {
            summary.concave += energy;
            summary.concave_area += surface.areas()[f];
        }
    }
    // Densities were computed on the copy scaled by k: in the mesh's units they are k² larger.
    let density = e.iter().map(|&ef| ef * k * k).collect();
    Ok(DneFaces {
        summary,
        density,
        convex,
    })
}

/// Zeroes the values of the faces in `group` that lie strictly above the group's type-7
/// quantile at `p`; returns how many were zeroed.
fn zero_above_quantile(e: &mut [f64], group: impl Fn(usize) -> bool, p: f64) -> usize {
    let values: Vec<f64> = (0..e.len()).filter(|&f| group(f)).map(|f| e[f]).collect();
    let threshold = quantile7(&values, p);
    let mut zeroed = 0;
    for (f, ef) in e.iter_mut().enumerate() {
        if group(f) && *ef > threshold {
            *ef = 0.0;
            zeroed += 1;
        }
    }
    zeroed
}

/// The normalised unweighted mean of the unit normals of each vertex's faces.
fn equal_weight_normals(surface: &Surface<'_>, lone: LoneVertexNormal) -> Vec<DVec3> {
    let nv = surface.mesh().vertex_count();
    let mut sum = vec![DVec3::ZERO; nv];
    let mut count = vec![0u32; nv];
    for (f, face) in surface.mesh().faces().iter().enumerate() {
        for &v in face {
            sum[v as usize] += surface.normals()[f];
            count[v as usize] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| {
            if c == 1 && lone == LoneVertexNormal::Zero {
                DVec3::ZERO
            } else {
                s.normalize_or_zero()
            }
        })
        .collect()
}
