//! STL through `stl_io` (ascii or binary, detected by the crate). STL stores every facet with
//! its own three corners; corners with identical coordinates are welded here, so the mesh is
//! connected and its topology means something.

use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;

use crate::mesh::builder::MeshBuilder;
use crate::mesh::{MeshError, Position};

/// Size of a binary STL header (80 bytes of text, then a u32 facet count).
const BINARY_HEADER: u64 = 84;
/// Size of one binary facet: normal and three corners as f32, then a u16 attribute.
const BINARY_FACET: u64 = 50;

/// Reads an STL file.
pub(super) fn read(path: &Path, bytes: &[u8]) -> Result<MeshBuilder, MeshError> {
    // Only used to say where an error is: an ascii file starts with "solid" and says "facet"
    // soon after; a binary one may also start with "solid", but its size matches its count.
    let ascii = bytes.trim_ascii_start().starts_with(b"solid")
        && bytes.len() as u64 != binary_size(bytes).unwrap_or(u64::MAX)
        && bytes[..bytes.len().min(1024)]
            .windows(5)
            .any(|w| w == b"facet");
    let position = |facet: usize| {
        if ascii {
            facet_line(bytes, facet)
        } else {
            Position::Byte(BINARY_HEADER + BINARY_FACET * facet as u64)
        }
    };
    let announced = if ascii {
        0
    } else {
        binary_size(bytes).map_or(0, |_| facet_count(bytes) as usize)
    };
    let mut cursor = Cursor::new(bytes);
    let triangles = stl_io::create_stl_reader(&mut cursor).map_err(|e| {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            MeshError::Truncated {
                path: path.to_path_buf(),
                at: Position::Byte(bytes.len() as u64),
                element: "the header".into(),
                kind: "bytes".into(),
                expected: BINARY_HEADER as usize,
            }
        } else {
            MeshError::malformed(path, Position::File, format!("not an STL file: {e}"))
        }
    })?;
    let mut builder = MeshBuilder::new(path, announced / 2, announced);
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    for (facet, t) in triangles.enumerate() {
        let t = t.map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                MeshError::Truncated {
                    path: path.to_path_buf(),
                    at: position(facet),
                    element: format!("facet {facet}"),
                    kind: "facets".into(),
                    expected: facet_count(bytes) as usize,
                }
            } else {
                MeshError::malformed(path, position(facet), format!("facet {facet}: {e}"))
            }
        })?;
        let mut corners = [0u32; 3];
        for (slot, v) in corners.iter_mut().zip(t.vertices.iter()) {
            // -0.0 and +0.0 are the same point; adding 0.0 maps the former to the latter.
            let key = v.0.map(|c| (c + 0.0).to_bits());
            let next = builder.vertex_count() as u32;
            let id = *index.entry(key).or_insert(next);
            if id == next {
                builder.push_vertex(v.0.map(f64::from), position(facet))?;
            }
            *slot = id;
        }
        builder.push_triangle_unchecked(corners);
    }
    Ok(builder)
}

/// The line where ascii facet `facet` starts (the `facet`-th line beginning with "facet"), or
/// the line after the last one when the file ends before it. Only used on error paths.
fn facet_line(bytes: &[u8], facet: usize) -> Position {
    let mut seen = 0;
    let mut lines = 0;
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        lines = i + 1;
        if line.trim_ascii_start().starts_with(b"facet") {
            if seen == facet {
                return Position::Line(i + 1);
            }
            seen += 1;
        }
    }
    Position::Line(lines)
}

/// The facet count a binary header announces (garbage for ascii files).
fn facet_count(bytes: &[u8]) -> u32 {
    bytes
        .get(80..84)
        .map_or(0, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// The size a binary file with the announced count would have.
fn binary_size(bytes: &[u8]) -> Option<u64> {
    (bytes.len() >= BINARY_HEADER as usize)
        .then(|| BINARY_HEADER + BINARY_FACET * u64::from(facet_count(bytes)))
}
