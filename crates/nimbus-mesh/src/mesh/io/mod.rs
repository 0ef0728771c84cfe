//! Mesh files: format detection and the readers and writers for each format.
//!
//! | format | read | write | how |
//! |---|---|---|---|
//! | PLY (ascii, binary LE/BE) | yes | yes | reading through `ply-rs-bw`; writing by hand (a header and flat arrays) |
//! | OBJ | yes | no | `tobj` |
//! | STL (ascii, binary) | yes | no | `stl_io`, coincident corners welded here |
//! | OFF | yes | no | by hand (no maintained crate) |
//! | `.seg` labels | yes | yes | by hand (one integer per line) |

mod head;
mod obj;
mod off;
mod ply;
mod ply_write;
mod seg;
mod stl;

use std::path::Path;

pub use ply_write::{PlyEncoding, PlyWriteOptions, encode_ply, write_ply};
pub use seg::{parse_seg, read_seg, seg_text, write_seg};

use super::{Mesh, MeshError};

/// The file formats nimbus reads meshes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshFormat {
    /// Stanford polygon file.
    Ply,
    /// Wavefront OBJ.
    Obj,
    /// Stereolithography, ascii or binary.
    Stl,
    /// Object File Format (the Princeton benchmark's).
    Off,
}

impl MeshFormat {
    /// The format a file name's extension names, if any (case-insensitive).
    pub fn from_extension(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "ply" => MeshFormat::Ply,
            "obj" => MeshFormat::Obj,
            "stl" => MeshFormat::Stl,
            "off" => MeshFormat::Off,
            _ => return None,
        })
    }

    /// The format announced by a file's first bytes, for files without a known extension.
    fn sniff(bytes: &[u8]) -> Option<Self> {
        if bytes.starts_with(b"ply") {
            Some(MeshFormat::Ply)
        } else if bytes.starts_with(b"OFF") {
            Some(MeshFormat::Off)
        } else {
            None
        }
    }
}

/// A mesh as read from a file, with what the reader learned on the way.
#[derive(Debug, Clone)]
pub struct MeshFile {
    /// The triangle mesh.
    pub mesh: Mesh,
    /// The format it was read from.
    pub format: MeshFormat,
    /// Polygons in the file (before triangulation; STL facets).
    pub polygons: usize,
    /// Polygons with more than three corners, split into fans of triangles.
    pub triangulated: usize,
}

/// Reads a mesh, choosing the reader by extension (or by the first bytes when the extension
/// is unknown).
///
/// # Errors
/// A [`MeshError`] naming the file and, where there is one, the line, byte offset, vertex or
/// face at fault: the file is missing, a directory or unreadable; the format is unknown; the
/// data is malformed or truncated; an index is out of range; a face has fewer than three
/// vertices; a coordinate is not finite; the mesh is empty.
pub fn load_mesh(path: &Path) -> Result<MeshFile, MeshError> {
    // Every format's header is checked on the first bytes and the size, before the file is
    // read whole: a large file that is not a mesh, or announces more than it holds, fails now.
    let (head, len) = read_head(path, head::HEAD_BYTES).map_err(|e| MeshError::io(path, e))?;
    let format = MeshFormat::from_extension(path)
        .or_else(|| MeshFormat::sniff(&head))
        .ok_or_else(|| MeshError::UnknownFormat {
            path: path.to_path_buf(),
            ext: path
                .extension()
                .map(|e| e.to_string_lossy().into_owned())
                .unwrap_or_default(),
        })?;
    head::check(path, format, &head, len)?;
    let bytes = nimbus_base::files::read_input(path, nimbus_base::files::MAX_MESH_BYTES, "mesh")
        .map_err(|e| MeshError::io(path, e))?;
    parse_mesh(path, &bytes, format)
}

/// The first `n` bytes of a regular file (fewer when it is shorter) and its size.
fn read_head(path: &Path, n: u64) -> std::io::Result<(Vec<u8>, u64)> {
    use std::io::Read;
    // The same checks as the whole read (a FIFO or a device is refused without blocking).
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        nimbus_base::files::read_input(path, 0, "mesh")?;
    }
    let mut head = Vec::new();
    std::fs::File::open(path)?.take(n).read_to_end(&mut head)?;
    Ok((head, meta.len()))
}

/// Parses a mesh from bytes already in memory; `path` only labels errors.
///
/// # Errors
/// As [`load_mesh`], except for opening the file.
pub fn parse_mesh(path: &Path, bytes: &[u8], format: MeshFormat) -> Result<MeshFile, MeshError> {
    let builder = match format {
        MeshFormat::Ply => ply::read(path, bytes)?,
        MeshFormat::Obj => obj::read(path, bytes)?,
        MeshFormat::Stl => stl::read(path, bytes)?,
        MeshFormat::Off => off::read(path, bytes)?,
    };
    let (mesh, polygons, triangulated) = builder.finish()?;
    Ok(MeshFile {
        mesh,
        format,
        polygons,
        triangulated,
    })
}
