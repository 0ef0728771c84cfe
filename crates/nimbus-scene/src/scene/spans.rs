//! The span index of a scene's source: where each curve's `name` and `copy` are written, found
//! once at parse time from the syntax itself (RON tokens, the TOML parser's own spans). A
//! diagnostic found after validation (a divergent frame) then points into the document by curve
//! index: searching the text for a name fails for a name with a quote or an escape in it, and
//! re-reading the file may find another file.

use std::ops::Range;

/// Byte spans into a scene's source text, by what they locate.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SpanIndex {
    /// The span of each curve's `name` value (quotes included), by curve index.
    curve_names: Vec<Option<Range<usize>>>,
    /// The span of each curve's `copy` value, by curve index.
    curve_copies: Vec<Option<Range<usize>>>,
}

impl SpanIndex {
    /// Where curve `curve` (in file order, which is pool order) writes its name: the string
    /// value, quotes included.
    pub fn curve_name(&self, curve: usize) -> Option<Range<usize>> {
        self.curve_names.get(curve).cloned().flatten()
    }

    /// Where curve `curve` names the curve it copies, when it copies one.
    pub fn curve_copy(&self, curve: usize) -> Option<Range<usize>> {
        self.curve_copies.get(curve).cloned().flatten()
    }

    /// The index of a TOML document, from the spans its parser keeps.
    pub(super) fn toml(root: &toml::de::DeTable<'_>) -> SpanIndex {
        let curves = root
            .get("curves")
            .and_then(|c| c.get_ref().as_array())
            .map_or(&[][..], |a| &a[..]);
        let field = |key: &str| -> Vec<Option<Range<usize>>> {
            curves
                .iter()
                .map(|c| Some(c.get_ref().as_table()?.get(key)?.span()))
                .collect()
        };
        SpanIndex {
            curve_names: field("name"),
            curve_copies: field("copy"),
        }
    }

    /// The index of a RON document (one ron has accepted): ron keeps no spans, so its tokens
    /// are walked for `curves: [ (name: "...", copy: "..."), ... ]` directly inside the
    /// top-level struct.
    pub(super) fn ron(text: &str) -> SpanIndex {
        let tokens = ron_tokens(text);
        let mut index = SpanIndex::default();
        let mut depth = 0usize;
        // The depth of the curve list's elements while inside it.
        let mut list: Option<usize> = None;
        let ident = |j: usize, word: &str| {
            matches!(tokens.get(j), Some(Tok::Ident(r))
                if text[r.clone()].strip_prefix("r#").unwrap_or(&text[r.clone()]) == word)
        };
        for i in 0..tokens.len() {
            match &tokens[i] {
                Tok::Open(_) => {
                    depth += 1;
                    // An element of the curve list opens (after its optional struct name).
                    if list == Some(depth - 1) {
                        index.curve_names.push(None);
                        index.curve_copies.push(None);
                    }
                }
                Tok::Close => {
                    depth = depth.saturating_sub(1);
                    if list.is_some_and(|l| depth < l) {
                        break;
                    }
                }
                Tok::Ident(_)
                    if depth == 1
                        && list.is_none()
                        && ident(i, "curves")
                        && tokens.get(i + 1) == Some(&Tok::Colon)
                        && tokens.get(i + 2) == Some(&Tok::Open(b'[')) =>
                {
                    list = Some(2);
                }
                Tok::Ident(_)
                    if list.is_some_and(|l| depth == l + 1)
                        && tokens.get(i + 1) == Some(&Tok::Colon) =>
                {
                    let slots = if ident(i, "name") {
                        &mut index.curve_names
                    } else if ident(i, "copy") {
                        &mut index.curve_copies
                    } else {
                        continue;
                    };
                    if let (Some(Tok::Str(r)), Some(slot @ None)) =
                        (tokens.get(i + 2), slots.last_mut())
                    {
                        *slot = Some(r.clone());
                    }
                }
                _ => {}
            }
        }
        index
    }
}

/// A RON token, as far as the index needs one.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Tok {
    /// `(`, `[` or `{`.
    Open(u8),
    /// `)`, `]` or `}`.
    Close,
    Colon,
    /// An identifier (a raw one keeps its `r#`).
    Ident(Range<usize>),
    /// A string, byte string or character literal, quotes and prefix included.
    Str(Range<usize>),
    /// Anything else: numbers, commas, signs.
    Other,
}

/// The tokens of RON text: comments (nested block comments too) and whitespace dropped.
fn ron_tokens(text: &str) -> Vec<Tok> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let start = i;
        match c {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = b[i..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(b.len(), |n| i + n);
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = block_comment_end(b, i);
                continue;
            }
            b'(' | b'[' | b'{' => out.push(Tok::Open(c)),
            b')' | b']' | b'}' => out.push(Tok::Close),
            b':' => out.push(Tok::Colon),
            b'"' | b'\'' => {
                i = quoted_end(b, i, c);
                out.push(Tok::Str(start..i));
                continue;
            }
            _ if c.is_ascii_whitespace() => {}
            _ if c == b'_' || c.is_ascii_alphabetic() || c >= 0x80 => {
                // A prefixed string (`r"..."`, `r#"..."#`, `b"..."`, `br"..."`) or a word.
                let mut j = i;
                if b[j] == b'b' {
                    j += 1;
                }
                if b.get(j) == Some(&b'r') {
                    let hashes = b[j + 1..].iter().take_while(|&&c| c == b'#').count();
                    if b.get(j + 1 + hashes) == Some(&b'"') {
                        i = raw_end(b, j + 1 + hashes, hashes);
                        out.push(Tok::Str(start..i));
                        continue;
                    }
                }
                if (b[i] == b'b') && matches!(b.get(i + 1), Some(b'"' | b'\'')) {
                    i = quoted_end(b, i + 1, b[i + 1]);
                    out.push(Tok::Str(start..i));
                    continue;
                }
                if b[i] == b'r' && b.get(i + 1) == Some(&b'#') {
                    i += 2;
                }
                while i < b.len() && (b[i] == b'_' || b[i].is_ascii_alphanumeric() || b[i] >= 0x80)
                {
                    i += 1;
                }
                out.push(Tok::Ident(start..i));
                continue;
            }
            _ => out.push(Tok::Other),
        }
        i += 1;
    }
    out
}

/// The end of a string or character literal opening with `quote` at `i`: past its closing quote
/// (or the end of the text); a backslash escapes the next byte.
fn quoted_end(b: &[u8], mut i: usize, quote: u8) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            c if c == quote => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

/// The end of a raw string whose opening quote is at `i`, closed by a quote and `hashes` `#`.
fn raw_end(b: &[u8], mut i: usize, hashes: usize) -> usize {
    i += 1;
    while i < b.len() {
        if b[i] == b'"'
            && b[i + 1..]
                .iter()
                .take(hashes)
                .filter(|&&c| c == b'#')
                .count()
                == hashes
        {
            return i + 1 + hashes;
        }
        i += 1;
    }
    b.len()
}

/// The end of a block comment opening at `i`; RON's block comments nest.
fn block_comment_end(b: &[u8], mut i: usize) -> usize {
    let mut open = 0usize;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            open += 1;
            i += 2;
        } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
            open -= 1;
            i += 2;
            if open == 0 {
                return i;
            }
        } else {
            i += 1;
        }
    }
    b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(index: &SpanIndex, text: &str) -> Vec<Option<String>> {
        (0..index.curve_names.len())
            .map(|i| index.curve_name(i).map(|r| text[r].to_string()))
            .collect()
    }

    #[test]
    fn ron_names_by_curve_index_whatever_they_contain() {
        let text = r##"#![enable(implicit_some)]
// curves: [(name: "not this")]
Scene(
    render: (seed: 1, name_like: "x"),
    /* a /* nested */ comment: curves: [(name: "nor this")] */
    curves: [
        (keyframes: [(time: 0, name: "inner")], name: "o'brien"),
        Curve(name: "say \"hi\"", copy: "o'brien"),
        (name: r#"raw "one""#, weight: 1e-3),
        (weight: 2),
    ],
    jobs: [(name: "a job")],
)"##;
        let index = SpanIndex::ron(text);
        assert_eq!(
            names(&index, text),
            [
                Some("\"o'brien\"".into()),
                Some(r#""say \"hi\"""#.into()),
                Some(r##"r#"raw "one""#"##.into()),
                None,
            ]
        );
        assert_eq!(index.curve_name(4), None);
        assert_eq!(index.curve_copy(0), None);
        assert_eq!(index.curve_copy(1).map(|r| &text[r]), Some(r#""o'brien""#));
    }

    #[test]
    fn toml_names_by_curve_index() {
        let text = "[render]\nseed = 1\n\n[[curves]]\nname = \"o'brien\"\n\n[[curves.keyframes]]\n\
                    time = 0\n\n[[curves]]\nweight = 2\ncopy = 'o'\nname = 'say \"hi\"'\n";
        let root = toml::de::DeTable::parse(text).unwrap();
        let index = SpanIndex::toml(root.get_ref());
        assert_eq!(index.curve_copy(0), None);
        assert_eq!(index.curve_copy(1).map(|r| &text[r]), Some("'o'"));
        assert_eq!(
            names(&index, text),
            [Some("\"o'brien\"".into()), Some("'say \"hi\"'".into())]
        );
        let inline = "curves = [{ name = \"a\" }, { name = \"\"\"b\"\"\" }]\n";
        let root = toml::de::DeTable::parse(inline).unwrap();
        let index = SpanIndex::toml(root.get_ref());
        assert_eq!(
            names(&index, inline),
            [Some("\"a\"".into()), Some("\"\"\"b\"\"\"".into())]
        );
    }
}
