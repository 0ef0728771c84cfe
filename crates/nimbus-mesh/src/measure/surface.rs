//! What every measure reads: the mesh's faces with their normals and areas, the boundary
//! faces under each discard rule, and molaR's size normalisation.

use glam::DVec3;

use crate::mesh::{Mesh, Topology};

/// How the size `S` behind molaR's `100/S` rescaling is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SizeRule {
    /// molaR's `cSize(vb[-4,])`: each vertex centred on the mean of its own three coordinates,
    /// so `S` changes when the mesh moves (the quirk; molaR 6.0's numbers).
    #[default]
    Molar,
    /// The true centroid size `sqrt(Σ|p_i − p̄|²)`, independent of where the mesh sits.
    Centroid,
}

nimbus_base::names::named_enum!(
    /// Which faces a boundary discard zeroes (molaR's `BoundaryDiscard`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum BoundaryDiscard("boundary discard") {
        /// Every face with at least one boundary vertex (molaR's default since 4.5).
        #[default]
        Vertex = "vertex",
        /// Every face with a boundary edge.
        Leg = "leg",
        /// Nothing.
        None = "none",
    }
);

/// A mesh prepared for measuring: per-face geometry, boundary sets and the size `S`.
#[derive(Debug, Clone)]
pub struct Surface<'a> {
    /// The mesh as read (or as cleaned by the caller).
    mesh: &'a Mesh,
    /// Unnormalised face normals `(b − a) × (c − a)` (length twice the area).
    cross: Vec<DVec3>,
    /// Unit face normals following the winding (zero for a degenerate face).
    normals: Vec<DVec3>,
    /// Face areas in the mesh's units.
    areas: Vec<f64>,
    /// Faces with at least one boundary vertex.
    vertex_boundary: Vec<bool>,
    /// Faces with at least one boundary edge.
    edge_boundary: Vec<bool>,
    /// Whether the mesh has any boundary edge.
    has_boundary: bool,
    /// The size `S` of [`SizeRule`]; coordinates are rescaled by `100/S`.
    size: f64,
    /// The mesh's edges (smaller vertex first) with the faces that use each one.
    topology: &'a Topology,
}

impl<'a> Surface<'a> {
    /// Derives everything the measures share from `mesh` and its `topology`.
    pub fn new(mesh: &'a Mesh, topology: &'a Topology, size_rule: SizeRule) -> Self {
        let cross: Vec<DVec3> = mesh
            .faces()
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| mesh.positions()[v as usize]);
                (b - a).cross(c - a)
            })
            .collect();
        let normals = cross.iter().map(|c| c.normalize_or_zero()).collect();
        let areas = cross.iter().map(|c| 0.5 * c.length()).collect();
        let mut boundary_vertex = vec![false; mesh.vertex_count()];
        let mut edge_boundary = vec![false; mesh.face_count()];
        let mut has_boundary = false;
        for e in topology.boundary_edges() {
            has_boundary = true;
            for v in topology.edges()[e] {
                boundary_vertex[v as usize] = true;
            }
            for &f in topology.edge_faces(e) {
                edge_boundary[f as usize] = true;
            }
        }
        let vertex_boundary = mesh
            .faces()
            .iter()
            .map(|f| f.iter().any(|&v| boundary_vertex[v as usize]))
            .collect();
        let size = match size_rule {
            SizeRule::Molar => molar_size(mesh.positions()),
            SizeRule::Centroid => centroid_size(mesh.positions()),
        };
        Surface {
            mesh,
            cross,
            normals,
            areas,
            vertex_boundary,
            edge_boundary,
            has_boundary,
            size,
            topology,
        }
    }

    /// The mesh as read (or as cleaned by the caller).
    #[must_use]
    pub fn mesh(&self) -> &'a Mesh {
        self.mesh
    }

    /// Unnormalised face normals `(b − a) × (c − a)` (length twice the area).
    #[must_use]
    pub fn cross(&self) -> &[DVec3] {
        &self.cross
    }

    /// Unit face normals following the winding (zero for a degenerate face).
    #[must_use]
    pub fn normals(&self) -> &[DVec3] {
        &self.normals
    }

    /// Face areas in the mesh's units.
    #[must_use]
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// Whether the mesh has any boundary edge.
    #[must_use]
    pub fn has_boundary(&self) -> bool {
        self.has_boundary
    }

    /// The size `S` of [`SizeRule`]; coordinates are rescaled by `100/S`.
    #[must_use]
    pub fn size(&self) -> f64 {
        self.size
    }

    /// The mesh's edges (smaller vertex first) with the faces that use each one.
    #[must_use]
    pub fn topology(&self) -> &'a Topology {
        self.topology
    }

    /// The factor `100/S` molaR rescales a copy of the mesh by.
    pub fn scale(&self) -> f64 {
        100.0 / self.size
    }

    /// Whether face `f` is discarded under `rule`.
    pub fn discarded(&self, rule: BoundaryDiscard, f: usize) -> bool {
        match rule {
            BoundaryDiscard::Vertex => self.vertex_boundary[f],
            BoundaryDiscard::Leg => self.edge_boundary[f],
            BoundaryDiscard::None => false,
        }
    }

    /// The total surface area in the mesh's units.
    pub fn area(&self) -> f64 {
        self.areas.iter().sum()
    }
}

/// molaR's size: the root of the summed squared distances of the vertices from the line
/// through the origin along (1, 1, 1) (R's `scale()` centres each vertex's own coordinates).
pub(crate) fn molar_size(positions: &[DVec3]) -> f64 {
    positions
        .iter()
        .map(|p| {
            let m = (p.x + p.y + p.z) / 3.0;
            (p.x - m).powi(2) + (p.y - m).powi(2) + (p.z - m).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

/// The centroid size: the root of the summed squared distances from the vertex mean.
pub(crate) fn centroid_size(positions: &[DVec3]) -> f64 {
    let mean = positions.iter().copied().sum::<DVec3>() / positions.len().max(1) as f64;
    positions
        .iter()
        .map(|p| p.distance_squared(mean))
        .sum::<f64>()
        .sqrt()
}

/// R's default (type 7) quantile of `values` at `p` in [0, 1]; `NaN` when empty.
pub(crate) fn quantile7(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    let g = h - lo as f64;
    (1.0 - g) * sorted[lo] + g * sorted[hi.min(sorted.len() - 1)]
}

/// Rounds to the nearest integer, halves to even (R's `round`).
pub(crate) fn round_half_even(x: f64) -> f64 {
    let r = x.round();
    if (x - x.trunc()).abs() == 0.5 {
        2.0 * (x / 2.0).round()
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_matches_r_type_7() {
        // R: quantile(c(1, 2, 3, 4), 0.3) = 1.9
        assert!((quantile7(&[4.0, 2.0, 1.0, 3.0], 0.3) - 1.9).abs() < 1e-12);
        assert_eq!(quantile7(&[5.0], 0.999), 5.0);
    }

    #[test]
    fn rounding_is_half_even() {
        assert_eq!(round_half_even(2.5), 2.0);
        assert_eq!(round_half_even(3.5), 4.0);
        assert_eq!(round_half_even(-2.5), -2.0);
        assert_eq!(round_half_even(2.4), 2.0);
    }

    #[test]
    fn molar_size_moves_with_the_mesh_and_centroid_size_does_not() {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let moved: Vec<DVec3> = p.iter().map(|q| *q + DVec3::new(5.0, 0.0, 0.0)).collect();
        assert!((centroid_size(&p) - centroid_size(&moved)).abs() < 1e-12);
        assert!((molar_size(&p) - molar_size(&moved)).abs() > 1.0);
        // Along (1, 1, 1) molaR's size does not change.
        let diag: Vec<DVec3> = p.iter().map(|q| *q + DVec3::splat(3.0)).collect();
        assert!((molar_size(&p) - molar_size(&diag)).abs() < 1e-12);
    }
}
