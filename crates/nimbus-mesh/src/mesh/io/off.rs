//! OFF, hand-written (no maintained crate reads it): `OFF`, then `nV nF nE`, then nV lines
//! `x y z`, then nF lines `n i1 .. in`, 0-based. `#` starts a comment; blank lines are
//! skipped; extra values after a vertex or face (colours) are ignored. The counts may share
//! the `OFF` line, and the `COFF`/`NOFF`/`CNOFF` variants are accepted.

use std::path::Path;

use crate::mesh::builder::MeshBuilder;
use crate::mesh::{MeshError, Position};

/// Splits the file into (line number, tokens) for lines with content.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(i, line)| {
        let line = line.split('#').next().unwrap_or_default();
        let words: Vec<&str> = line.split_whitespace().collect();
        (!words.is_empty()).then_some((i + 1, words))
    })
}

/// Parses a token, naming the element and line on failure.
fn number<T: std::str::FromStr>(
    path: &Path,
    line: usize,
    token: Option<&&str>,
    what: &str,
) -> Result<T, MeshError> {
    let at = Position::Line(line);
    let token =
        token.ok_or_else(|| MeshError::malformed(path, at, format!("{what} is missing")))?;
    token.parse().map_err(|_| {
        let token = super::head::clip(token);
        MeshError::malformed(path, at, format!("{what}: {token} is not a number"))
    })
}

/// Reads an OFF file.
pub(super) fn read(path: &Path, bytes: &[u8]) -> Result<MeshBuilder, MeshError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        MeshError::malformed(
            path,
            Position::Byte(e.valid_up_to() as u64),
            "not UTF-8 text",
        )
    })?;
    let mut lines = content_lines(text);
    let (first_line, mut words) = lines.next().ok_or_else(|| MeshError::Empty {
        path: path.to_path_buf(),
        what: "no OFF header".into(),
    })?;
    let keyword = words.remove(0);
    if !matches!(keyword, "OFF" | "COFF" | "NOFF" | "CNOFF") {
        return Err(MeshError::malformed(
            path,
            Position::Line(first_line),
            format!("expected \"OFF\", found {}", super::head::clip(keyword)),
        ));
    }
    let (count_line, counts) = if words.is_empty() {
        lines.next().ok_or_else(|| MeshError::Truncated {
            path: path.to_path_buf(),
            at: Position::Line(first_line + 1),
            element: "the counts line".into(),
            kind: "counts".into(),
            expected: 3,
        })?
    } else {
        (first_line, words)
    };
    let nv: usize = number(path, count_line, counts.first(), "the vertex count")?;
    let nf: usize = number(path, count_line, counts.get(1), "the face count")?;
    let mut builder = MeshBuilder::new(path, nv, nf);
    let end = Position::Line(text.lines().count() + 1);
    let truncated = |kind: &str, plural: &str, index: usize, expected: usize| {
        MeshError::truncated(path, end, format!("{kind} {index}"), plural, expected)
    };
    for v in 0..nv {
        let (line, w) = lines
            .next()
            .ok_or_else(|| truncated("vertex", "vertices", v, nv))?;
        let mut p = [0.0; 3];
        for (axis, slot) in p.iter_mut().enumerate() {
            *slot = number(
                path,
                line,
                w.get(axis),
                &format!("vertex {v} coordinate {axis}"),
            )?;
        }
        builder.push_vertex(p, Position::Line(line))?;
    }
    for f in 0..nf {
        let (line, w) = lines
            .next()
            .ok_or_else(|| truncated("face", "faces", f, nf))?;
        let n: usize = number(path, line, w.first(), &format!("face {f} vertex count"))?;
        let mut indices = Vec::with_capacity(n.min(64));
        for k in 0..n {
            indices.push(number::<i64>(
                path,
                line,
                w.get(1 + k),
                &format!("face {f} index {k}"),
            )?);
        }
        builder.push_polygon(indices, nv, Position::Line(line))?;
    }
    Ok(builder)
}
