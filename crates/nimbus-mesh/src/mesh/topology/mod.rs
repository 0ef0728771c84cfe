//! Connectivity derived from a [`Mesh`]: unique edges with their faces, face adjacency across
//! edges and vertex adjacency (compressed sparse rows), boundary loops, edge-connected
//! components and defects (non-manifold edges and vertices, degenerate and duplicate faces).
//!
//! Nothing here assumes a closed or manifold mesh: an edge may have one face (boundary), two
//! (manifold) or more (non-manifold), and every count is reported rather than rejected.

mod boundary;
mod defects;

use super::Mesh;
use boundary::boundary_loops;
use defects::{components, degenerate_faces, duplicate_faces, non_manifold_vertices};

/// Marks a face corner whose edge joins a vertex to itself (a degenerate face): no edge.
pub const NO_EDGE: u32 = u32::MAX;

/// Connectivity of a mesh. Build it once with [`Topology::new`]; it does not keep the mesh.
#[derive(Debug, Clone)]
pub struct Topology {
    vertex_count: usize,
    /// Unique undirected edges, smaller vertex first.
    edges: Vec<[u32; 2]>,
    /// CSR offsets into `edge_faces`, one per edge plus one.
    edge_face_offsets: Vec<u32>,
    /// Faces using each edge.
    edge_faces: Vec<u32>,
    /// Parallel to `edge_faces`: whether that face walks the edge from its smaller vertex to
    /// its larger one (orientation checks compare these).
    edge_face_forward: Vec<bool>,
    /// For face `f`, corner `i`: the edge from corner `i` to corner `i + 1`, or [`NO_EDGE`].
    face_edges: Vec<[u32; 3]>,
    /// CSR offsets into `adj_faces` / `adj_edges`, one per face plus one.
    adj_offsets: Vec<u32>,
    /// Faces sharing an edge with each face (all others on a non-manifold edge).
    adj_faces: Vec<u32>,
    /// Parallel to `adj_faces`: the shared edge.
    adj_edges: Vec<u32>,
    /// CSR offsets into `vert_adj`, one per vertex plus one.
    vert_adj_offsets: Vec<u32>,
    /// Vertices sharing an edge with each vertex.
    vert_adj: Vec<u32>,
    boundary_loops: Vec<Vec<u32>>,
    component_of: Vec<u32>,
    component_count: usize,
    non_manifold_edges: Vec<u32>,
    non_manifold_vertices: Vec<u32>,
    degenerate_faces: Vec<u32>,
    duplicate_faces: Vec<u32>,
    unreferenced_vertices: usize,
}

/// One directed face edge, filed under its smaller vertex while edges are being built.
#[derive(Clone, Copy)]
struct HalfEdge {
    hi: u32,
    face: u32,
    corner: u8,
    forward: bool,
}

impl Topology {
    /// Derives the connectivity of `mesh` in time linear in its size.
    pub fn new(mesh: &Mesh) -> Self {
        let nv = mesh.vertex_count();
        let faces = mesh.faces();
        let (edges, edge_face_offsets, edge_faces, edge_face_forward, face_edges) =
            build_edges(nv, faces);
        let mut t = Topology {
            vertex_count: nv,
            edges,
            edge_face_offsets,
            edge_faces,
            edge_face_forward,
            face_edges,
            adj_offsets: Vec::new(),
            adj_faces: Vec::new(),
            adj_edges: Vec::new(),
            vert_adj_offsets: Vec::new(),
            vert_adj: Vec::new(),
            boundary_loops: Vec::new(),
            component_of: Vec::new(),
            component_count: 0,
            non_manifold_edges: Vec::new(),
            non_manifold_vertices: Vec::new(),
            degenerate_faces: Vec::new(),
            duplicate_faces: Vec::new(),
            unreferenced_vertices: 0,
        };
        t.build_face_adjacency(faces.len());
        t.build_vertex_adjacency();
        t.non_manifold_edges = (0..t.edges.len() as u32)
            .filter(|&e| t.edge_faces(e as usize).len() > 2)
            .collect();
        t.boundary_loops = boundary_loops(&t);
        let (component_of, component_count) = components(&t, faces.len());
        t.component_of = component_of;
        t.component_count = component_count;
        t.degenerate_faces = degenerate_faces(mesh);
        t.duplicate_faces = duplicate_faces(&t, faces);
        t.non_manifold_vertices = non_manifold_vertices(&t, faces);
        let mut used = vec![false; nv];
        for f in faces {
            for &v in f {
                used[v as usize] = true;
            }
        }
        t.unreferenced_vertices = used.iter().filter(|&&u| !u).count();
        t
    }

    /// Face adjacency: every face pair sharing an edge, listed under both faces.
    fn build_face_adjacency(&mut self, nf: usize) {
        let mut degree = vec![0u32; nf + 1];
        let ne = self.edges.len();
        for e in 0..ne {
            let fs = self.edge_faces(e);
            for &a in fs {
                degree[a as usize] += fs.iter().filter(|&&b| b != a).count() as u32;
            }
        }
        let offsets = exclusive_prefix(&degree[..nf]);
        let total = offsets[nf] as usize;
        let mut cursor = offsets.clone();
        let mut adj_faces = vec![0u32; total];
        let mut adj_edges = vec![0u32; total];
        for e in 0..ne {
            let fs = self.edge_faces(e);
            for &a in fs {
                for &b in fs.iter().filter(|&&b| b != a) {
                    let slot = cursor[a as usize] as usize;
                    adj_faces[slot] = b;
                    adj_edges[slot] = e as u32;
                    cursor[a as usize] += 1;
                }
            }
        }
        self.adj_offsets = offsets;
        self.adj_faces = adj_faces;
        self.adj_edges = adj_edges;
    }

    /// Vertex adjacency from the unique edges.
    fn build_vertex_adjacency(&mut self) {
        let nv = self.vertex_count;
        let mut degree = vec![0u32; nv];
        for &[a, b] in &self.edges {
            degree[a as usize] += 1;
            degree[b as usize] += 1;
        }
        let offsets = exclusive_prefix(&degree);
        let mut cursor = offsets.clone();
        let mut adj = vec![0u32; offsets[nv] as usize];
        for &[a, b] in &self.edges {
            adj[cursor[a as usize] as usize] = b;
            cursor[a as usize] += 1;
            adj[cursor[b as usize] as usize] = a;
            cursor[b as usize] += 1;
        }
        self.vert_adj_offsets = offsets;
        self.vert_adj = adj;
    }

    /// The number of vertices of the mesh this was built from.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// The number of faces.
    pub fn face_count(&self) -> usize {
        self.face_edges.len()
    }

    /// The number of unique undirected edges (degenerate self-edges excluded).
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// The unique edges as vertex pairs, smaller index first.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// The faces that use edge `e`.
    ///
    /// # Panics
    /// When `e` is not an edge index.
    pub fn edge_faces(&self, e: usize) -> &[u32] {
        let r = self.edge_face_offsets[e] as usize..self.edge_face_offsets[e + 1] as usize;
        &self.edge_faces[r]
    }

    /// Parallel to [`Topology::edge_faces`]: whether each face walks edge `e` from its smaller
    /// vertex to its larger one. Two faces on a manifold edge are consistently oriented when
    /// these differ.
    pub fn edge_face_directions(&self, e: usize) -> &[bool] {
        let r = self.edge_face_offsets[e] as usize..self.edge_face_offsets[e + 1] as usize;
        &self.edge_face_forward[r]
    }

    /// The edges of face `f`: entry `i` joins corners `i` and `i + 1` (mod 3); [`NO_EDGE`] where
    /// the two corners are the same vertex.
    pub fn face_edges(&self, f: usize) -> [u32; 3] {
        self.face_edges[f]
    }

    /// The faces sharing an edge with face `f` (on a non-manifold edge: all the others).
    pub fn face_neighbors(&self, f: usize) -> &[u32] {
        &self.adj_faces[self.adj_offsets[f] as usize..self.adj_offsets[f + 1] as usize]
    }

    /// Parallel to [`Topology::face_neighbors`]: the edge shared with each neighbour.
    pub fn face_neighbor_edges(&self, f: usize) -> &[u32] {
        &self.adj_edges[self.adj_offsets[f] as usize..self.adj_offsets[f + 1] as usize]
    }

    /// Unordered pairs of faces sharing an edge, each pair once (`a < b`). On a closed
    /// manifold mesh there are 3N/2 of them.
    pub fn adjacent_face_pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (0..self.face_count()).flat_map(move |a| {
            self.face_neighbors(a)
                .iter()
                .filter(move |&&b| b as usize > a)
                .map(move |&b| (a as u32, b))
        })
    }

    /// The vertices sharing an edge with vertex `v`.
    pub fn vertex_neighbors(&self, v: usize) -> &[u32] {
        &self.vert_adj[self.vert_adj_offsets[v] as usize..self.vert_adj_offsets[v + 1] as usize]
    }

    /// Edges with exactly one face.
    pub fn boundary_edges(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.edges.len()).filter(|&e| self.edge_faces(e).len() == 1)
    }

    /// Closed chains of boundary edges, each as its vertex sequence (first vertex not
    /// repeated). A chain that cannot be closed (odd boundary degree at a non-manifold spot)
    /// is still listed, open.
    pub fn boundary_loops(&self) -> &[Vec<u32>] {
        &self.boundary_loops
    }

    /// Whether every edge has exactly two faces (no boundary, nothing non-manifold).
    pub fn is_closed(&self) -> bool {
        (0..self.edges.len()).all(|e| self.edge_faces(e).len() == 2)
    }

    /// The number of edge-connected components of faces.
    pub fn component_count(&self) -> usize {
        self.component_count
    }

    /// The component of each face, numbered from 0 in order of their first face.
    pub fn face_components(&self) -> &[u32] {
        &self.component_of
    }

    /// Edges with more than two faces.
    pub fn non_manifold_edges(&self) -> &[u32] {
        &self.non_manifold_edges
    }

    /// Vertices whose faces form more than one edge-connected fan (e.g. two cones touching at
    /// a tip).
    pub fn non_manifold_vertices(&self) -> &[u32] {
        &self.non_manifold_vertices
    }

    /// Faces with a repeated vertex or collinear corners (zero area up to rounding).
    pub fn degenerate_faces(&self) -> &[u32] {
        &self.degenerate_faces
    }

    /// Faces on the same three vertices as an earlier face (any order): every face but the
    /// first of each group.
    pub fn duplicate_faces(&self) -> &[u32] {
        &self.duplicate_faces
    }

    /// Vertices no face uses.
    pub fn unreferenced_vertices(&self) -> usize {
        self.unreferenced_vertices
    }

    /// V − E + F over the referenced vertices (2 for a sphere, 1 for a disc).
    pub fn euler_characteristic(&self) -> i64 {
        (self.vertex_count - self.unreferenced_vertices) as i64 - self.edges.len() as i64
            + self.face_count() as i64
    }
}

/// Offsets for CSR rows of the given lengths (one more entry than rows).
pub(super) fn exclusive_prefix(counts: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(counts.len() + 1);
    let mut acc = 0u32;
    out.push(0);
    for &c in counts {
        acc += c;
        out.push(acc);
    }
    out
}

type EdgeTables = (Vec<[u32; 2]>, Vec<u32>, Vec<u32>, Vec<bool>, Vec<[u32; 3]>);

/// Unique edges by a counting sort of the directed face edges on their smaller vertex, then a
/// small sort inside each vertex's bucket: linear time, no hashing.
fn build_edges(nv: usize, faces: &[[u32; 3]]) -> EdgeTables {
    let mut count = vec![0u32; nv];
    for f in faces {
        for i in 0..3 {
            let (u, v) = (f[i], f[(i + 1) % 3]);
            if u != v {
                count[u.min(v) as usize] += 1;
            }
        }
    }
    let offsets = exclusive_prefix(&count);
    let mut cursor = offsets.clone();
    let placeholder = HalfEdge {
        hi: 0,
        face: 0,
        corner: 0,
        forward: false,
    };
    let mut half = vec![placeholder; offsets[nv] as usize];
    for (fi, f) in faces.iter().enumerate() {
        for i in 0..3 {
            let (u, v) = (f[i], f[(i + 1) % 3]);
            if u != v {
                let lo = u.min(v) as usize;
                half[cursor[lo] as usize] = HalfEdge {
                    hi: u.max(v),
                    face: fi as u32,
                    corner: i as u8,
                    forward: u < v,
                };
                cursor[lo] += 1;
            }
        }
    }
    let mut edges = Vec::with_capacity(half.len() / 2 + 1);
    let mut edge_face_offsets = Vec::with_capacity(half.len() / 2 + 2);
    let mut edge_faces = Vec::with_capacity(half.len());
    let mut edge_face_forward = Vec::with_capacity(half.len());
    let mut face_edges = vec![[NO_EDGE; 3]; faces.len()];
    edge_face_offsets.push(0);
    for lo in 0..nv {
        let bucket = &mut half[offsets[lo] as usize..offsets[lo + 1] as usize];
        bucket.sort_unstable_by_key(|h| (h.hi, h.face));
        let mut i = 0;
        while i < bucket.len() {
            let hi = bucket[i].hi;
            let e = edges.len() as u32;
            edges.push([lo as u32, hi]);
            while i < bucket.len() && bucket[i].hi == hi {
                let h = bucket[i];
                face_edges[h.face as usize][h.corner as usize] = e;
                edge_faces.push(h.face);
                edge_face_forward.push(h.forward);
                i += 1;
            }
            edge_face_offsets.push(edge_faces.len() as u32);
        }
    }
    (
        edges,
        edge_face_offsets,
        edge_faces,
        edge_face_forward,
        face_edges,
    )
}
