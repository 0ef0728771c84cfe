//! A summary of a mesh, as `nimbus info` prints it.

use std::fmt;

use super::quality::{EdgeLengths, duplicate_vertices, edge_lengths, min_angles};
use super::{Aabb, Mesh, Topology, face_areas, orient};

/// Faces with a smaller angle than this (degrees) count as slivers.
pub(super) const SLIVER_DEGREES: f64 = 1.0;

/// How consistently a mesh's faces are wound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// Every manifold edge is walked in opposite directions by its two faces.
    Consistent,
    /// Some faces are wound against their neighbours, but flipping them fixes it.
    Inconsistent,
    /// Some component cannot be oriented at all.
    NonOrientable,
}

impl fmt::Display for Orientation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Orientation::Consistent => "consistent",
            Orientation::Inconsistent => "inconsistent (repairable)",
            Orientation::NonOrientable => "non-orientable",
        })
    }
}

/// Counts and properties of a mesh. Serialises to the JSON `nimbus info --json` prints.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MeshInfo {
    /// Vertices in the file.
    pub vertices: usize,
    /// Triangles after triangulation.
    pub faces: usize,
    /// Polygons in the file before triangulation.
    pub polygons: usize,
    /// Polygons with more than three corners that were split into triangles.
    pub triangulated_polygons: usize,
    /// Unique undirected edges.
    pub edges: usize,
    /// Edges with one face.
    pub boundary_edges: usize,
    /// Closed chains of boundary edges.
    pub boundary_loops: usize,
    /// Whether every edge has exactly two faces.
    pub closed: bool,
    /// Edge-connected components.
    pub components: usize,
    /// Edges with more than two faces.
    pub non_manifold_edges: usize,
    /// Vertices where separate fans of faces meet.
    pub non_manifold_vertices: usize,
    /// Faces with a repeated vertex or zero area.
    pub degenerate_faces: usize,
    /// Faces repeating an earlier face's vertices.
    pub duplicate_faces: usize,
    /// Vertices no face uses.
    pub unreferenced_vertices: usize,
    /// Vertices at exactly the position of an earlier vertex (unwelded corners).
    pub duplicate_vertices: usize,
    /// Faces whose smallest angle is below [`SLIVER_DEGREES`].
    pub sliver_faces: usize,
    /// The smallest angle of any face, in degrees.
    pub min_angle: f64,
    /// Edge length statistics.
    pub edge_length: EdgeLengths,
    /// Winding consistency.
    pub orientation: Orientation,
    /// Manifold edges whose faces wind the same way.
    pub inconsistent_edges: usize,
    /// Faces a repair would flip.
    pub faces_to_flip: usize,
    /// V − E + F.
    pub euler_characteristic: i64,
    /// Bounding box.
    pub bbox: Aabb,
    /// Total surface area.
    pub area: f64,
}

impl MeshInfo {
    /// Summarises `mesh`; `polygons` and `triangulated` come from the reader
    /// ([`super::MeshFile`]), use the face count and 0 for a mesh built in memory.
    pub fn new(mesh: &Mesh, topology: &Topology, polygons: usize, triangulated: usize) -> Self {
        let report = orient::analyze(mesh, topology);
        let orientation = if report.orientable.iter().any(|&o| !o) {
            Orientation::NonOrientable
        } else if report.is_consistent() {
            Orientation::Consistent
        } else {
            Orientation::Inconsistent
        };
        let angles = min_angles(mesh);
        MeshInfo {
            vertices: mesh.vertex_count(),
            faces: mesh.face_count(),
            polygons,
            triangulated_polygons: triangulated,
            edges: topology.edge_count(),
            boundary_edges: topology.boundary_edges().count(),
            boundary_loops: topology.boundary_loops().len(),
            closed: topology.is_closed(),
            components: topology.component_count(),
            non_manifold_edges: topology.non_manifold_edges().len(),
            non_manifold_vertices: topology.non_manifold_vertices().len(),
            degenerate_faces: topology.degenerate_faces().len(),
            duplicate_faces: topology.duplicate_faces().len(),
            unreferenced_vertices: topology.unreferenced_vertices(),
            duplicate_vertices: duplicate_vertices(mesh),
            sliver_faces: angles.iter().filter(|&&a| a < SLIVER_DEGREES).count(),
            min_angle: angles.iter().copied().fold(f64::INFINITY, f64::min),
            edge_length: edge_lengths(mesh, topology),
            orientation,
            inconsistent_edges: report.inconsistent_edges,
            faces_to_flip: report.flipped_faces(),
            euler_characteristic: topology.euler_characteristic(),
            bbox: mesh.bounds(),
            area: face_areas(mesh).iter().sum(),
        }
    }
}

impl fmt::Display for MeshInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "vertices               {}", self.vertices)?;
        write!(f, "faces                  {}", self.faces)?;
        if self.triangulated_polygons > 0 {
            write!(
                f,
                " (from {} polygons; {} with more than 3 sides were triangulated)",
                self.polygons, self.triangulated_polygons
            )?;
        }
        writeln!(f)?;
        writeln!(f, "edges                  {}", self.edges)?;
        if self.closed {
            writeln!(f, "closed                 yes")?;
        } else {
            writeln!(
                f,
                "closed                 no ({} boundary loop{}, {} boundary edges)",
                self.boundary_loops,
                if self.boundary_loops == 1 { "" } else { "s" },
                self.boundary_edges
            )?;
        }
        writeln!(f, "components             {}", self.components)?;
        writeln!(f, "non-manifold edges     {}", self.non_manifold_edges)?;
        writeln!(f, "non-manifold vertices  {}", self.non_manifold_vertices)?;
        writeln!(f, "degenerate faces       {}", self.degenerate_faces)?;
        writeln!(f, "duplicate faces        {}", self.duplicate_faces)?;
        // Always said, like the other counts: a 0 is an answer too.
        writeln!(f, "unreferenced vertices  {}", self.unreferenced_vertices)?;
        writeln!(f, "duplicate vertices     {}", self.duplicate_vertices)?;
        let label = format!("slivers (< {SLIVER_DEGREES}°)");
        writeln!(
            f,
            "{label:<23}{} (smallest angle {:.3}°)",
            self.sliver_faces, self.min_angle
        )?;
        let e = &self.edge_length;
        writeln!(
            f,
            "edge length            min {:.4}, mean {:.4}, max {:.4}",
            e.min, e.mean, e.max
        )?;
        write!(f, "orientation            {}", self.orientation)?;
        if self.orientation != Orientation::Consistent {
            write!(
                f,
                ": {} edges disagree, {} faces to flip",
                self.inconsistent_edges, self.faces_to_flip
            )?;
        }
        writeln!(f)?;
        writeln!(f, "euler characteristic   {}", self.euler_characteristic)?;
        let (lo, hi, s) = (self.bbox.min, self.bbox.max, self.bbox.size());
        writeln!(
            f,
            "bounding box           ({:.4}, {:.4}, {:.4}) .. ({:.4}, {:.4}, {:.4}), size {:.4} x {:.4} x {:.4}",
            lo.x, lo.y, lo.z, hi.x, hi.y, hi.z, s.x, s.y, s.z
        )?;
        write!(f, "surface area           {:.6}", self.area)
    }
}
