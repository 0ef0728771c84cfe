//! OBJ through `tobj`. Polygons come back untriangulated (so `info` can count them) and are
//! fanned by the builder; objects and groups are merged into one mesh.
//!
//! tobj reports an error kind but no place. Parse errors surface while it reads a line, so a
//! line-counting reader gives their line; index errors surface only after the whole file is
//! read, so on that path a short scan of the `f` lines finds the offending face.

use std::io::{BufRead, Read};
use std::path::Path;

use crate::mesh::builder::MeshBuilder;
use crate::mesh::{MeshError, Position};

/// Counts the lines its consumer has taken, so an error can be placed.
struct LineCounter<'b> {
    inner: &'b [u8],
    lines: usize,
}

impl Read for LineCounter<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.len().min(buf.len());
        buf[..n].copy_from_slice(&self.inner[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for LineCounter<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        Ok(self.inner)
    }

    fn consume(&mut self, amt: usize) {
        self.lines += self.inner[..amt].iter().filter(|&&b| b == b'\n').count();
        self.inner = &self.inner[amt..];
    }
}

/// Reads an OBJ file.
pub(super) fn read(path: &Path, bytes: &[u8]) -> Result<MeshBuilder, MeshError> {
    let opts = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ignore_points: false,
        ignore_lines: false,
    };
    let mut counter = LineCounter {
        inner: bytes,
        lines: 0,
    };
    // Material libraries are irrelevant to geometry; a missing one must not fail the load.
    let loaded = tobj::load_obj_buf(&mut counter, &opts, |_| Ok(Default::default()));
    let models = match loaded {
        Ok((models, _)) => models,
        Err(tobj::LoadError::FaceVertexOutOfBounds) => return Err(locate_bad_index(path, bytes)),
        Err(e) => {
            return Err(MeshError::malformed(
                path,
                Position::Line(counter.lines),
                e.to_string(),
            ));
        }
    };
    let total_v: usize = models.iter().map(|m| m.mesh.positions.len() / 3).sum();
    let mut builder = MeshBuilder::new(path, total_v, 0);
    let lines = face_lines(bytes);
    let face_line = |n: usize| lines.get(n).map_or(Position::File, |&l| Position::Line(l));
    let mut face_no = 0usize;
    for model in &models {
        let m = &model.mesh;
        let base = builder.vertex_count();
        for p in m.positions.chunks_exact(3) {
            builder.push_vertex([p[0], p[1], p[2]].map(f64::from), Position::File)?;
        }
        let limit = builder.vertex_count();
        let shift = |i: &u32| (base + *i as usize) as i64;
        if m.face_arities.is_empty() {
            for tri in m.indices.chunks_exact(3) {
                builder.push_polygon(tri.iter().map(shift), limit, face_line(face_no))?;
                face_no += 1;
            }
        } else {
            let mut next = 0usize;
            for &arity in &m.face_arities {
                let end = next + arity as usize;
                let corners = m.indices.get(next..end).unwrap_or_default();
                builder.push_polygon(corners.iter().map(shift), limit, face_line(face_no))?;
                next = end;
                face_no += 1;
            }
        }
    }
    if models.len() > 1 {
        builder.weld_exact();
    }
    Ok(builder)
}

/// The 1-based line of every face statement (`f`, or `l`, which tobj reads alike), in file
/// order, which is also the order tobj returns faces in.
fn face_lines(bytes: &[u8]) -> Vec<usize> {
    bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .filter(|(_, l)| {
            let l = l.trim_ascii_start();
            (l.starts_with(b"f") || l.starts_with(b"l"))
                && l.get(1).is_some_and(u8::is_ascii_whitespace)
        })
        .map(|(i, _)| i + 1)
        .collect()
}

/// Finds the first face whose vertex index is out of range, by a direct scan of the `v` and
/// `f` statements (OBJ indices are 1-based; negative ones count back from the last vertex).
fn locate_bad_index(path: &Path, bytes: &[u8]) -> MeshError {
    let text = String::from_utf8_lossy(bytes);
    let mut vertices = 0usize;
    let mut face = 0usize;
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => vertices += 1,
            Some("f") | Some("l") => {
                for w in words {
                    let Some(Ok(i)) = w.split('/').next().map(str::parse::<i64>) else {
                        continue;
                    };
                    let resolved = if i < 0 { vertices as i64 + i } else { i - 1 };
                    if resolved < 0 || resolved as usize >= vertices {
                        let why = if i == 0 {
                            format!(
                                "face {face} uses vertex index 0, but OBJ indices are 1-based \
                                 (1..={vertices} here, or negative to count from the end)"
                            )
                        } else {
                            format!(
                                "face {face} refers to vertex {i}, but there are only {vertices} \
                                 vertices (OBJ indices are 1-based; negative ones count from the end)"
                            )
                        };
                        return MeshError::malformed(path, Position::Line(line_no + 1), why);
                    }
                }
                face += 1;
            }
            _ => {}
        }
    }
    MeshError::malformed(
        path,
        Position::File,
        "a face refers to a vertex that does not exist",
    )
}
