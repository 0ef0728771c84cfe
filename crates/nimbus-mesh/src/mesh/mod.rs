//! Triangle meshes: reading and writing real scans, topology, orientation and summaries.
//!
//! The stages are: [`load_mesh`] reads a file (PLY, OBJ, STL, OFF) into a validated [`Mesh`]
//! (triangles only, indices in range, finite coordinates); [`Topology`] derives edges, face
//! adjacency, boundary loops, components and defects; [`DualGraph`] is the face graph with
//! centroid distances the segmentation algorithms walk; [`orient`] checks and repairs winding;
//! [`MeshInfo`] is what `nimbus info` prints.

mod builder;
pub mod curvature;
mod dual;
mod error;
mod geometry;
mod info;
mod io;
pub mod orient;
mod quality;
pub mod shapes;
pub mod synthetic;
mod topology;
mod union_find;

pub use dual::DualGraph;
pub use error::{MeshError, Position};
pub use geometry::{Aabb, face_areas, face_centroids, face_normals, vertex_normals};
pub use info::{MeshInfo, Orientation};
pub use io::{
    MeshFile, MeshFormat, PlyEncoding, PlyWriteOptions, encode_ply, load_mesh, parse_mesh,
    parse_seg, read_seg, seg_text, write_ply, write_seg,
};
pub use quality::EdgeLengths;
pub use topology::{NO_EDGE, Topology};
pub use union_find::UnionFind;

use glam::DVec3;

/// A triangle mesh: vertex positions and faces as triples of vertex indices.
///
/// Construction checks that every index is in range and every coordinate is finite, so code
/// that takes a `Mesh` can index without checks. Degenerate and duplicate faces are allowed
/// (real scans have them); [`Topology`] counts them.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    positions: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
}

impl Mesh {
    /// Builds a mesh from positions and triangles.
    ///
    /// # Errors
    /// [`MeshError::IndexOutOfRange`], [`MeshError::NonFinite`] or [`MeshError::Empty`] (with the
    /// path `<memory>`) when the parts do not make a valid mesh.
    pub fn new(positions: Vec<DVec3>, faces: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        let path = std::path::Path::new("<memory>");
        validate(path, &positions, &faces)?;
        Ok(Mesh { positions, faces })
    }

    /// Builds a mesh whose parts the caller has already validated.
    pub(crate) fn from_valid(positions: Vec<DVec3>, faces: Vec<[u32; 3]>) -> Self {
        debug_assert!(validate(std::path::Path::new("<debug>"), &positions, &faces).is_ok());
        Mesh { positions, faces }
    }

    /// The vertex positions.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// The triangles, each three indices into [`Mesh::positions`].
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The number of triangles.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// The three corner positions of face `f`.
    ///
    /// # Panics
    /// When `f` is not a face index.
    pub fn triangle(&self, f: usize) -> [DVec3; 3] {
        self.faces[f].map(|v| self.positions[v as usize])
    }

    /// The axis-aligned bounding box of the vertices.
    pub fn bounds(&self) -> Aabb {
        Aabb::of_points(&self.positions)
    }

    /// The same mesh with the winding of the faces marked in `flip` reversed.
    ///
    /// # Panics
    /// When `flip` is shorter than the face list.
    pub fn with_flipped(&self, flip: &[bool]) -> Mesh {
        let faces = self
            .faces
            .iter()
            .zip(flip)
            .map(|(&[a, b, c], &fl)| if fl { [a, c, b] } else { [a, b, c] })
            .collect();
        Mesh::from_valid(self.positions.clone(), faces)
    }
}

/// Checks indices and coordinates; `path` only labels the errors.
fn validate(
    path: &std::path::Path,
    positions: &[DVec3],
    faces: &[[u32; 3]],
) -> Result<(), MeshError> {
    if faces.is_empty() {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
            what: "no faces".into(),
        });
    }
    for (i, p) in positions.iter().enumerate() {
        if let Some(&value) = p.to_array().iter().find(|c| !c.is_finite()) {
            return Err(MeshError::NonFinite {
                path: path.to_path_buf(),
                at: Position::File,
                vertex: i,
                value,
            });
        }
    }
    for (face, f) in faces.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&v| v as usize >= positions.len()) {
            return Err(MeshError::IndexOutOfRange {
                path: path.to_path_buf(),
                at: Position::File,
                face,
                index: i64::from(index),
                vertices: positions.len(),
            });
        }
    }
    Ok(())
}
