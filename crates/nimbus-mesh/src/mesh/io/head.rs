//! The first check of every mesh file, on its first bytes and its size before the rest is read:
//! a file that is not of its format, or whose header announces more elements than its size
//! can hold, fails at once instead of after reading (and copying) gigabytes. A 1 GB file of
//! zero bytes named `.off` took a minute and 1.7 GB before this.
//!
//! The element sizes are the least any writer can use, so a real file never fails here: an
//! ascii vertex needs three numbers and their separators ("0 0 0\n", 6 bytes), an ascii
//! triangle "3 0 1 2\n" (8); a binary PLY property at least one byte.

use std::path::Path;

use crate::mesh::{MeshError, Position};

use super::MeshFormat;

/// How many of the first bytes the check reads.
pub(super) const HEAD_BYTES: u64 = 64 * 1024;

/// Checks `head` (the first [`HEAD_BYTES`] of a file of `len` bytes) against `format`.
///
/// # Errors
/// [`MeshError::Malformed`] when the head is not of the format or announces more than `len`
/// bytes can hold; [`MeshError::Empty`] for a binary STL announcing no facets.
pub(super) fn check(
    path: &Path,
    format: MeshFormat,
    head: &[u8],
    len: u64,
) -> Result<(), MeshError> {
    match format {
        MeshFormat::Ply => ply(path, head, len),
        MeshFormat::Off => off(path, head, len),
        MeshFormat::Obj => text(path, head, "an OBJ"),
        MeshFormat::Stl => stl(path, head),
    }
}

/// A few characters of a token for a message (a token may be megabytes long).
pub(super) fn clip(token: &str) -> String {
    let mut out: String = token.chars().take(24).collect();
    if out.len() < token.len() {
        out.push_str("...");
    }
    format!("{out:?}")
}

/// `n` and the noun, plural unless `n` is 1 ("1 face", "3 vertices").
fn count(n: u64, one: &str) -> String {
    match (n, one) {
        (1, _) => format!("1 {one}"),
        (_, "vertex") => format!("{n} vertices"),
        _ => format!("{n} {one}s"),
    }
}

/// Refuses a count of elements whose least size is more than twice the file's: not a file cut
/// short (the reader names the element it stops in) but a header no file of this size can
/// hold, refused before the file is read.
fn fits(path: &Path, at: Position, what: &str, needed: u128, len: u64) -> Result<(), MeshError> {
    if needed > 2 * u128::from(len) {
        return Err(MeshError::malformed(
            path,
            at,
            format!(
                "file is truncated: the header announces {what}, which need at least \
                 {needed} bytes, but the file has {len}"
            ),
        ));
    }
    Ok(())
}

/// A text format: no NUL byte and valid UTF-8 in the head (a character cut by the end of the
/// head is fine).
pub(super) fn text(path: &Path, head: &[u8], format: &str) -> Result<(), MeshError> {
    if let Some(at) = head.iter().position(|&b| b == 0) {
        return Err(MeshError::malformed(
            path,
            Position::Byte(at as u64),
            format!("not {format} file: it holds a NUL byte (binary data)"),
        ));
    }
    if let Err(e) = std::str::from_utf8(head)
        && e.error_len().is_some()
    {
        return Err(MeshError::malformed(
            path,
            Position::Byte(e.valid_up_to() as u64),
            format!("not {format} file: not UTF-8 text"),
        ));
    }
    Ok(())
}

/// The head's lines with content (comments after `#` removed), numbered from 1.
fn content_lines(head: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    head.lines().enumerate().filter_map(|(i, line)| {
        let words: Vec<&str> = line
            .split('#')
            .next()
            .unwrap_or_default()
            .split_whitespace()
            .collect();
        (!words.is_empty()).then_some((i + 1, words))
    })
}

/// OFF: the keyword first, then counts the size can hold.
fn off(path: &Path, head: &[u8], len: u64) -> Result<(), MeshError> {
    text(path, head, "an OFF")?;
    let head = match std::str::from_utf8(head) {
        Ok(s) => s,
        Err(e) => std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or_default(),
    };
    let mut lines = content_lines(head);
    let Some((line, mut words)) = lines.next() else {
        // Blank or comments only, as far as the head goes: the reader says what is missing.
        return Ok(());
    };
    let keyword = words.remove(0);
    if !matches!(keyword, "OFF" | "COFF" | "NOFF" | "CNOFF") {
        return Err(MeshError::malformed(
            path,
            Position::Line(line),
            format!("expected \"OFF\", found {}", clip(keyword)),
        ));
    }
    let (line, counts) = if words.is_empty() {
        match lines.next() {
            Some(l) => l,
            None => return Ok(()),
        }
    } else {
        (line, words)
    };
    let number = |i: usize| counts.get(i).and_then(|w| w.parse::<u64>().ok());
    if let (Some(nv), Some(nf)) = (number(0), number(1)) {
        let needed = u128::from(nv) * 6 + u128::from(nf) * 8;
        let what = format!("{} and {}", count(nv, "vertex"), count(nf, "face"));
        // The last line may go without its newline.
        fits(
            path,
            Position::Line(line),
            &what,
            needed.saturating_sub(1),
            len,
        )?;
    }
    Ok(())
}

/// PLY: `ply` first, then element counts the size can hold (a property takes at least one
/// byte in any encoding, with its separator in ascii).
fn ply(path: &Path, head: &[u8], len: u64) -> Result<(), MeshError> {
    if !head.starts_with(b"ply") {
        return Err(MeshError::malformed(
            path,
            Position::Byte(0),
            "not a PLY file: it must start with `ply`",
        ));
    }
    let Some(end) = head.windows(10).position(|w| w == b"end_header") else {
        // A header longer than the head, or none: the reader decides.
        return Ok(());
    };
    let header = String::from_utf8_lossy(&head[..end]);
    // (name, count, properties) of each element.
    let mut elements: Vec<(String, u64, u128)> = Vec::new();
    for line in header.lines() {
        match line.split_whitespace().collect::<Vec<_>>().as_slice() {
            ["element", name, n] => {
                elements.push((name.to_string(), n.parse().unwrap_or(0), 0));
            }
            ["property", ..] => {
                if let Some(e) = elements.last_mut() {
                    e.2 += 1;
                }
            }
            _ => {}
        }
    }
    // A value with its separator in ascii ("0 "), one byte at least in binary.
    let per = if header.contains("format ascii") {
        2
    } else {
        1
    };
    let needed: u128 = elements
        .iter()
        .map(|(_, n, props)| u128::from(*n) * props * per)
        .sum();
    let what: Vec<String> = elements
        .iter()
        .filter(|e| e.1 > 0)
        .map(|(name, n, _)| count(*n, name))
        .collect();
    fits(
        path,
        Position::Byte(end as u64),
        &what.join(" and "),
        needed,
        len,
    )
}

/// STL: a binary file (not starting with `solid` and saying `facet` soon after) announces
/// its facet count in bytes 80..84; a count of 0 is no mesh.
fn stl(path: &Path, head: &[u8]) -> Result<(), MeshError> {
    let ascii = head.trim_ascii_start().starts_with(b"solid")
        && head[..head.len().min(1024)]
            .windows(5)
            .any(|w| w == b"facet");
    if ascii || head.len() < 84 {
        // The reader handles ascii files and files too short for a binary header.
        return Ok(());
    }
    // A count past the size is left to the reader, which names the facet it stops in; its
    // reading is bounded by the file's own size.
    let n = u32::from_le_bytes([head[80], head[81], head[82], head[83]]);
    if n == 0 {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
            what: "the binary STL header announces no facets".into(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(format: MeshFormat, head: &[u8], len: u64) -> Result<(), String> {
        check(Path::new("m"), format, head, len).map_err(|e| e.to_string())
    }

    #[test]
    fn zero_bytes_fail_every_format_on_the_head() {
        let zeros = vec![0u8; HEAD_BYTES as usize];
        for format in [
            MeshFormat::Ply,
            MeshFormat::Off,
            MeshFormat::Obj,
            MeshFormat::Stl,
        ] {
            let e = run(format, &zeros, 1 << 30).unwrap_err();
            assert!(e.len() < 200, "{format:?}: {e}");
        }
    }

    #[test]
    fn counts_past_the_size_fail_and_real_headers_pass() {
        let off = b"OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3";
        assert_eq!(run(MeshFormat::Off, off, off.len() as u64), Ok(()));
        // Cut short: left to the reader, which names the vertex it stops in.
        let cut = b"OFF\n3 1 0\n0 0 0\n1 0 0\n";
        assert_eq!(run(MeshFormat::Off, cut, cut.len() as u64), Ok(()));
        let big = b"OFF\n1000000000 1 0\n0 0 0\n";
        let e = run(MeshFormat::Off, big, big.len() as u64).unwrap_err();
        assert!(
            e.contains("m: line 2: file is truncated: the header announces 1000000000 vertices"),
            "{e}"
        );
        let e = run(MeshFormat::Off, b"# x\n\nMESH 1 1\n", 20).unwrap_err();
        assert!(e.contains("line 3") && e.contains("\"MESH\""), "{e}");

        let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n\
            property float x\nproperty float y\nproperty float z\nend_header\n";
        let e = run(MeshFormat::Ply, ply, 200).unwrap_err();
        assert!(
            e.contains("4000000000 vertices") && e.contains("12000000000 bytes"),
            "{e}"
        );
        assert_eq!(run(MeshFormat::Ply, ply, 6_000_000_000), Ok(()));

        let mut stl = vec![b' '; 80];
        stl.extend_from_slice(&0u32.to_le_bytes());
        assert!(
            run(MeshFormat::Stl, &stl, 1 << 30)
                .unwrap_err()
                .contains("no facets")
        );
        let ascii = b"solid t\nfacet normal 0 0 1\n";
        assert_eq!(run(MeshFormat::Stl, ascii, 1 << 30), Ok(()));

        assert_eq!(run(MeshFormat::Obj, "v 0 0 0 # é\n".as_bytes(), 12), Ok(()));
        // A character cut by the end of the head is no error.
        assert_eq!(run(MeshFormat::Obj, &"v é".as_bytes()[..3], 12), Ok(()));
        assert!(run(MeshFormat::Obj, b"v \xff\n", 4).is_err());
    }

    #[test]
    fn long_tokens_are_clipped_in_messages() {
        let long = "x".repeat(100_000);
        assert_eq!(clip(&long).len(), 24 + 3 + 2);
        assert_eq!(clip("OFF"), "\"OFF\"");
    }
}
