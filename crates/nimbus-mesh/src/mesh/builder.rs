//! The common back end of the readers: collects vertices and polygons, checks each as it
//! arrives (so the error can say where it is) and fan-triangulates polygons.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::{Mesh, MeshError, Position};

/// Accumulates a mesh while a reader walks a file.
pub(crate) struct MeshBuilder {
    path: PathBuf,
    positions: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
    /// Polygons read from the file (before triangulation).
    polygons: usize,
    /// Polygons with more than three vertices, which were split into a fan.
    split: usize,
}

/// The number of elements to reserve for a count announced by a header: the file may lie, so
/// a huge claim must not allocate gigabytes before the first element fails to arrive.
pub(crate) fn reserve_hint(announced: usize) -> usize {
    announced.min(1 << 20)
}

impl MeshBuilder {
    /// A builder for the file at `path`, reserving room for the announced counts.
    pub(crate) fn new(path: &Path, vertices: usize, faces: usize) -> Self {
        MeshBuilder {
            path: path.to_path_buf(),
            positions: Vec::with_capacity(reserve_hint(vertices)),
            faces: Vec::with_capacity(reserve_hint(faces)),
            polygons: 0,
            split: 0,
        }
    }

    /// Vertices so far.
    pub(crate) fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Adds a vertex, rejecting NaN and infinite coordinates.
    pub(crate) fn push_vertex(&mut self, p: [f64; 3], at: Position) -> Result<(), MeshError> {
        if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
            return Err(MeshError::NonFinite {
                path: self.path.clone(),
                at,
                vertex: self.positions.len(),
                value,
            });
        }
        // Faces store u32 indices.
        if self.positions.len() > u32::MAX as usize {
            return Err(MeshError::malformed(
                &self.path,
                at,
                "more than 2^32 vertices; nimbus indexes vertices with 32 bits",
            ));
        }
        self.positions.push(DVec3::from_array(p));
        Ok(())
    }

    /// Adds a polygon given by vertex indices, checked against `vertex_limit` (the number of
    /// vertices the file has or announces); polygons with more than three corners become a fan
    /// around the first corner.
    pub(crate) fn push_polygon<I>(
        &mut self,
        indices: I,
        vertex_limit: usize,
        at: Position,
    ) -> Result<(), MeshError>
    where
        I: IntoIterator<Item = i64>,
    {
        let face = self.polygons;
        // Triangles go straight into the face list and are rolled back on error, so the common
        // case allocates nothing per polygon.
        let start = self.faces.len();
        let mut count = 0usize;
        let mut first = 0u32;
        let mut prev = 0u32;
        for index in indices {
            if index < 0 || index as u64 >= vertex_limit as u64 || index > i64::from(u32::MAX) {
                self.faces.truncate(start);
                return Err(MeshError::IndexOutOfRange {
                    path: self.path.clone(),
                    at,
                    face,
                    index,
                    vertices: vertex_limit,
                });
            }
            let v = index as u32;
            match count {
                0 => first = v,
                1 => {}
                _ => self.faces.push([first, prev, v]),
            }
            prev = v;
            count += 1;
        }
        if count < 3 {
            self.faces.truncate(start);
            return Err(MeshError::ShortFace {
                path: self.path.clone(),
                at,
                face,
                count,
            });
        }
        if count > 3 {
            self.split += 1;
        }
        self.polygons += 1;
        Ok(())
    }

    /// Adds a triangle whose indices the caller knows are in range (STL welding).
    pub(crate) fn push_triangle_unchecked(&mut self, f: [u32; 3]) {
        self.faces.push(f);
        self.polygons += 1;
    }

    /// Merges vertices with bit-identical coordinates (after mapping -0 to +0), so faces that
    /// a format stores with separate corners share them.
    pub(crate) fn weld_exact(&mut self) {
        let key = |p: &DVec3| p.to_array().map(|c| (c + 0.0).to_bits());
        let mut first: std::collections::HashMap<[u64; 3], u32> =
            std::collections::HashMap::with_capacity(self.positions.len());
        let mut remap = Vec::with_capacity(self.positions.len());
        let mut kept = Vec::with_capacity(self.positions.len());
        for p in &self.positions {
            let next = kept.len() as u32;
            let id = *first.entry(key(p)).or_insert(next);
            if id == next {
                kept.push(*p);
            }
            remap.push(id);
        }
        for f in &mut self.faces {
            *f = f.map(|v| remap[v as usize]);
        }
        self.positions = kept;
    }

    /// Finishes the mesh: rejects an empty one and re-checks indices against the final vertex
    /// count (a file may announce more vertices than it holds, or list faces first).
    pub(crate) fn finish(self) -> Result<(Mesh, usize, usize), MeshError> {
        if self.positions.is_empty() || self.faces.is_empty() {
            let what = match (self.positions.len(), self.faces.len()) {
                (0, 0) => "no vertices and no faces",
                (0, _) => "no vertices",
                _ => "no faces",
            };
            return Err(MeshError::Empty {
                path: self.path,
                what: what.into(),
            });
        }
        super::validate(&self.path, &self.positions, &self.faces)?;
        Ok((
            Mesh::from_valid(self.positions, self.faces),
            self.polygons,
            self.split,
        ))
    }
}
