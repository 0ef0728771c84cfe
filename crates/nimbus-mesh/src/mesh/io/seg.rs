//! The Princeton benchmark's `.seg` segmentation files: one integer label per face per line,
//! in face order. Only equality of labels matters, so reading renumbers them 0..k-1 in
//! increasing order of value (files already using 0..k-1 keep their numbers).

use std::path::Path;

use crate::mesh::{MeshError, Position};

/// Parses `.seg` text: labels renumbered 0..k-1. Blank lines at the end are tolerated.
///
/// # Errors
/// [`MeshError::Malformed`] naming the line of a value that is not an integer, or of a blank
/// line before the end; [`MeshError::Empty`] when there are no labels.
pub fn parse_seg(path: &Path, text: &str) -> Result<Vec<u32>, MeshError> {
    let mut raw = Vec::new();
    let mut blank_at = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() {
            blank_at.get_or_insert(i + 1);
            continue;
        }
        if let Some(b) = blank_at {
            return Err(MeshError::malformed(
                path,
                Position::Line(b),
                "blank line among the labels",
            ));
        }
        let v: i64 = t.parse().map_err(|_| {
            MeshError::malformed(
                path,
                Position::Line(i + 1),
                format!("label {} is not an integer", super::head::clip(t)),
            )
        })?;
        raw.push(v);
    }
    if raw.is_empty() {
        return Err(MeshError::malformed(
            path,
            Position::Line(1),
            "the label file is empty: a .seg file has one label per face, one per line",
        ));
    }
    let mut values = raw.clone();
    values.sort_unstable();
    values.dedup();
    Ok(raw
        .iter()
        .map(|v| values.binary_search(v).unwrap_or_default() as u32)
        .collect())
}

/// Reads a `.seg` file and checks it has one label per face of a mesh with `faces` faces.
///
/// # Errors
/// [`MeshError::Io`] when the file cannot be read, [`MeshError::LabelCount`] on a count
/// mismatch, and the errors of [`parse_seg`].
pub fn read_seg(path: &Path, faces: usize) -> Result<Vec<u32>, MeshError> {
    // Text, as far as the first bytes go, before the file is read whole (a gigabyte of zero
    // bytes took 45 s and 4 GB to be refused).
    let (head, _) =
        super::read_head(path, super::head::HEAD_BYTES).map_err(|e| MeshError::io(path, e))?;
    super::head::text(path, &head, "a .seg label")?;
    let text = nimbus_base::files::read_input_text(
        path,
        nimbus_base::files::MAX_TABLE_BYTES,
        "label file",
    )
    .map_err(|e| MeshError::io(path, e))?;
    let labels = parse_seg(path, &text)?;
    if labels.len() != faces {
        return Err(MeshError::LabelCount {
            path: path.to_path_buf(),
            expected: faces,
            found: labels.len(),
        });
    }
    Ok(labels)
}

/// Writes labels as a `.seg` file, atomically.
///
/// # Errors
/// [`nimbus_base::Error::Write`] when the file cannot be written.
pub fn write_seg(path: &Path, labels: &[u32]) -> nimbus_base::Result<()> {
    nimbus_base::files::write_file_atomic(path, seg_text(labels).as_bytes())
}

/// The text of a `.seg` file: one label per face, one per line.
pub fn seg_text(labels: &[u32]) -> String {
    let mut text = String::with_capacity(labels.len() * 3);
    for l in labels {
        text.push_str(&l.to_string());
        text.push('\n');
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renumbers_by_value_and_keeps_dense_labels() {
        let p = Path::new("x.seg");
        assert_eq!(parse_seg(p, "7\n-2\n7\n100\n").unwrap(), vec![1, 0, 1, 2]);
        assert_eq!(parse_seg(p, "0\n2\n1\n\n").unwrap(), vec![0, 2, 1]);
    }

    #[test]
    fn bad_label_names_its_line() {
        let e = parse_seg(Path::new("x.seg"), "0\n1\nfoo\n").unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
    }
}
