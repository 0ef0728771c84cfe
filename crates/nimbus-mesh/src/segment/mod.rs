//! Mesh segmentation: the paper's four algorithms (Section III) and the Princeton Segmentation
//! Benchmark's metrics. (Jobs in scene files are `nimbus_scene::scene::JobSpec`; running them is
//! [`crate::pipeline`]'s.)
//!
//! Every algorithm takes a [`SegmentMesh`] (a mesh with the per-face data the algorithms share:
//! topology, normals, areas, centroids, and on demand the dual graph) and plain parameters, and
//! returns a [`Segmentation`] whose labels are canonical: 0..k-1 in order of first appearance
//! by face index ([`labels::canonicalize`]), so outputs compare byte for byte.
//!
//! - [`bottom_up`]: merging adjacent faces, flattest pairs first (after Garland et al.), with
//!   the paper's normal score or Garland's plane-fit-plus-compactness cost;
//! - [`top_down`]: k representatives (after Katz and Tal), geometric, geodesic or Katz and
//!   Tal's angular distance ([`angular`]);
//! - [`watershed`]: curvature markers and a priority flood (after Page et al.), on the
//!   per-vertex curvature of [`crate::mesh::curvature`] (1-ring tensor or k-ring fit);
//! - [`lloyd`]: Lloyd's k-means, geometric, geodesic or angular;
//! - [`metrics`]: Rand index, cut discrepancy, Hamming distance and consistency errors, as
//!   the benchmark's `segEval` computes them.

pub mod angular;
pub mod bottom_up;
mod labels;
pub mod lloyd;
pub mod metrics;
mod peaks;
pub mod top_down;
pub mod watershed;

use std::sync::OnceLock;

use glam::DVec3;

use crate::mesh::{DualGraph, Mesh, Topology, face_areas, face_centroids, face_normals};

pub use labels::{canonicalize, is_canonical};

/// A segmentation request that cannot be carried out; always the caller's input at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SegmentError {
    /// The requested number of segments is below 1 or above the number of faces.
    #[error("k = {k} is out of range: it must be between 1 and the number of faces ({faces})")]
    BadK {
        /// The requested count.
        k: usize,
        /// The mesh's face count.
        faces: usize,
    },
    /// A numeric parameter is outside its documented range (or not finite).
    #[error("{name} = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// The parameter, named as on the command line.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A required parameter is missing, or parameters conflict.
    #[error("{0}")]
    Invalid(String),
}

/// Result with [`SegmentError`].
pub type Result<T, E = SegmentError> = std::result::Result<T, E>;

/// A face labelling: `labels[f]` is the segment of face `f`, canonical (0..count-1 in order of
/// first appearance).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Segmentation {
    /// One label per face.
    labels: Vec<u32>,
    /// The number of segments (the largest label + 1).
    count: usize,
}

impl Segmentation {
    /// Canonicalizes `labels` and wraps them.
    pub fn from_labels(mut labels: Vec<u32>) -> Self {
        let count = labels::canonicalize(&mut labels);
        Segmentation { labels, count }
    }

    /// One label per face, canonical: labels number the segments 0, 1, ... in order of first
    /// appearance.
    #[must_use]
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    /// The labels, taken out of the segmentation.
    #[must_use]
    pub fn into_labels(self) -> Vec<u32> {
        self.labels
    }

    /// The number of segments (the largest label + 1).
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }
}

nimbus_base::names::named_enum!(
    /// How two faces' distance is measured (top-down and Lloyd).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Distance("distance") {
        /// Straight-line distance between face centroids.
        #[default]
        Geometric = "geometric",
        /// Shortest paths on the dual graph (centroid to centroid across shared edges).
        Geodesic = "geodesic",
        /// Shortest paths on the dual graph with Katz and Tal's weights: geodesic steps blended
        /// with an angular term that makes concave creases expensive to cross ([`angular`]).
        Angular = "angular",
    }
);

/// A mesh with the per-face quantities the algorithms share, computed once.
///
/// The dual graph ([`DualGraph`]) is built on first use, so algorithms that do not walk it do
/// not pay for it.
#[derive(Debug)]
pub struct SegmentMesh<'a> {
    mesh: &'a Mesh,
    topology: Topology,
    normals: Vec<DVec3>,
    areas: Vec<f64>,
    centroids: Vec<DVec3>,
    graph: OnceLock<DualGraph>,
    angular_weights: angular::AngularWeights,
    angular_graph: OnceLock<DualGraph>,
}

impl<'a> SegmentMesh<'a> {
    /// Derives topology, face normals, areas and centroids of `mesh`.
    pub fn new(mesh: &'a Mesh) -> Self {
        Self::with_topology(mesh, Topology::new(mesh))
    }

    /// Like [`SegmentMesh::new`] with a topology already built from `mesh`.
    ///
    /// # Panics
    /// When `topology` has a different face count than `mesh`.
    pub fn with_topology(mesh: &'a Mesh, topology: Topology) -> Self {
        assert_eq!(
            topology.face_count(),
            mesh.face_count(),
            "topology of another mesh"
        );
        SegmentMesh {
            mesh,
            topology,
            normals: face_normals(mesh),
            areas: face_areas(mesh),
            centroids: face_centroids(mesh),
            graph: OnceLock::new(),
            angular_weights: angular::AngularWeights::default(),
            angular_graph: OnceLock::new(),
        }
    }

    /// The mesh.
    pub fn mesh(&self) -> &'a Mesh {
        self.mesh
    }

    /// Its topology.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Unit face normals (zero for degenerate faces).
    pub fn normals(&self) -> &[DVec3] {
        &self.normals
    }

    /// Face areas.
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// Face centroids.
    pub fn centroids(&self) -> &[DVec3] {
        &self.centroids
    }

    /// The number of faces.
    pub fn face_count(&self) -> usize {
        self.areas.len()
    }

    /// The dual graph with centroid-distance weights (built on first call).
    pub fn graph(&self) -> &DualGraph {
        self.graph
            .get_or_init(|| DualGraph::from_centroids(&self.topology, &self.centroids))
    }

    /// Uses `w` instead of the default constants for [`Distance::Angular`].
    pub fn with_angular_weights(mut self, w: angular::AngularWeights) -> Self {
        self.angular_weights = w;
        self.angular_graph = OnceLock::new();
        self
    }

    /// The dual graph whose shortest paths are `distance`: centroid steps for geodesic, Katz
    /// and Tal's weights for angular (each built on first call); `None` for geometric.
    pub fn graph_for(&self, distance: Distance) -> Option<&DualGraph> {
        match distance {
            Distance::Geometric => None,
            Distance::Geodesic => Some(self.graph()),
            Distance::Angular => Some(
                self.angular_graph
                    .get_or_init(|| angular::angular_graph(self, self.angular_weights)),
            ),
        }
    }

    /// Checks a segment count against the face count.
    ///
    /// # Errors
    /// [`SegmentError::BadK`] when `k` is 0 or above the face count.
    pub fn check_k(&self, k: usize) -> Result<()> {
        if k == 0 || k > self.face_count() {
            return Err(SegmentError::BadK {
                k,
                faces: self.face_count(),
            });
        }
        Ok(())
    }
}

/// Any of the four algorithms with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum Method {
    /// Bottom-up merging.
    BottomUp(bottom_up::BottomUpParams),
    /// Top-down k representatives.
    TopDown(top_down::TopDownParams),
    /// Curvature watershed.
    Watershed(watershed::WatershedParams),
    /// Lloyd's k-means.
    Lloyd(lloyd::LloydParams),
}

impl Method {
    /// The method's command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            Method::BottomUp(_) => "bottom-up",
            Method::TopDown(_) => "top-down",
            Method::Watershed(_) => "watershed",
            Method::Lloyd(_) => "lloyd",
        }
    }

    /// Checks the parameters that do not depend on the mesh (ranges, stopping rules), so a
    /// scene file can be rejected before any mesh is read. A mesh may still reject k.
    ///
    /// # Errors
    /// The method's [`SegmentError`].
    pub fn validate(&self) -> Result<()> {
        match self {
            Method::BottomUp(p) => p.validate(),
            Method::Watershed(p) => p.validate(),
            Method::TopDown(_) | Method::Lloyd(_) => Ok(()),
        }
    }

    /// Runs the method on `sm`.
    ///
    /// # Errors
    /// The method's [`SegmentError`] for parameters the mesh cannot satisfy.
    pub fn run(&self, sm: &SegmentMesh<'_>) -> Result<Segmentation> {
        match self {
            Method::BottomUp(p) => bottom_up::segment(sm, p),
            Method::TopDown(p) => top_down::segment(sm, p),
            Method::Watershed(p) => watershed::segment(sm, p).map(|w| w.segmentation),
            Method::Lloyd(p) => lloyd::segment(sm, p),
        }
    }
}

/// Checks that `value` is finite and within `lo..=hi`.
pub(crate) fn check_range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<()> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(SegmentError::OutOfRange {
            name,
            value,
            expected,
        })
    }
}
