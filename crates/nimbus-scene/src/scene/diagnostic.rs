//! Scene diagnostics: an error with the file, a byte span into its text and an optional hint,
//! built from the spans ron and toml report, and rendered as a snippet with ariadne.

use nimbus_base::names::{HINT_MARK, suggest};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A scene file that failed to parse or validate.
#[derive(Debug, Clone)]
pub struct SceneError {
    /// The scene file.
    path: PathBuf,
    /// Its text (shared, for the snippet).
    text: Arc<str>,
    /// Byte range of the offending text, when known.
    span: Option<Range<usize>>,
    /// What is wrong.
    message: String,
    /// What to do about it ("did you mean ...").
    help: Option<String>,
}

impl SceneError {
    /// The scene file.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its text (shared, for the snippet).
    #[must_use]
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Byte range of the offending text in [`text`](SceneError::text), when known.
    #[must_use]
    pub fn span(&self) -> Option<Range<usize>> {
        self.span.clone()
    }

    /// What is wrong.
    #[must_use]
    pub fn message(&self) -> &str {
        &self.message
    }

    /// What to do about it ("did you mean ...").
    #[must_use]
    pub fn help(&self) -> Option<&str> {
        self.help.as_deref()
    }

    /// An error at `span` of `text`.
    pub fn new(
        path: &Path,
        text: Arc<str>,
        span: Option<Range<usize>>,
        message: impl Into<String>,
    ) -> Self {
        let span = span.map(|s| clamp_span(&text, s));
        Self {
            path: path.to_path_buf(),
            text,
            span,
            message: capped(nimbus_base::error::compact_numbers(&message.into())),
            help: None,
        }
    }

    /// Adds a hint.
    pub fn with_help(mut self, help: Option<String>) -> Self {
        self.help = help.map(capped);
        self
    }

    /// 1-based line and column (in characters) of the start of the span.
    pub fn line_col(&self) -> Option<(usize, usize)> {
        self.span.as_ref().map(|s| line_col(&self.text, s.start))
    }

    /// The diagnostic as a snippet: file, line and column, the offending line with the span
    /// underlined, and the hint.
    pub fn render(&self, colour: bool) -> String {
        use ariadne::{Color, Config, Label, Report, ReportKind, Source};
        let name = self.path.display().to_string();
        let span = self.span.clone().unwrap_or(0..0);
        if let Some(snippet) = self.long_line_snippet(&span) {
            return snippet;
        }
        let config = Config::default()
            .with_color(colour)
            .with_index_type(ariadne::IndexType::Byte);
        // `error:` like every other message of the command line (ariadne's own kind says
        // `Error:`).
        let kind = ReportKind::Custom("error", Color::Red);
        let mut report = Report::build(kind, (name.clone(), span.clone()))
            .with_config(config)
            .with_message(self.to_string());
        // The header says what is wrong; the label only marks where (the message printed
        // twice was noise).
        if self.span.is_some() {
            report = report.with_label(Label::new((name.clone(), span)).with_message("here"));
        }
        if let Some(help) = &self.help {
            report = report.with_help(help);
        }
        let mut out = Vec::new();
        let written = report
            .finish()
            .write((name, Source::from(&*self.text)), &mut out);
        match written {
            // ariadne writes a custom kind's colour even with colour off.
            Ok(()) if !colour => strip_ansi(&String::from_utf8_lossy(&out)),
            Ok(()) => String::from_utf8_lossy(&out).into_owned(),
            Err(_) => self.to_string(),
        }
    }
}

/// The longest source line a diagnostic echoes whole, in characters; a longer one (a minified
/// or generated one-line scene) is shown as a window around the error.
const MAX_ECHOED_LINE: usize = 200;

/// The longest message shown whole (a message may quote a token of the file).
const MAX_MESSAGE: usize = 400;

impl SceneError {
    /// A plain snippet for an error on a line longer than [`MAX_ECHOED_LINE`]: the message and
    /// at most [`MAX_ECHOED_LINE`] characters around the span, underlined.
    fn long_line_snippet(&self, span: &Range<usize>) -> Option<String> {
        let text = &*self.text;
        let line_start = text[..span.start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[span.start..]
            .find('\n')
            .map_or(text.len(), |i| span.start + i);
        let line = &text[line_start..line_end];
        if line.chars().count() <= MAX_ECHOED_LINE {
            return None;
        }
        let half = MAX_ECHOED_LINE / 2;
        let boundary = |mut i: usize, up: bool| {
            i = i.clamp(line_start, line_end);
            while !text.is_char_boundary(i) {
                i = if up { i + 1 } else { i - 1 };
            }
            i
        };
        let from = boundary(span.start.saturating_sub(half), false);
        let to = boundary(span.start.saturating_add(half), true);
        let lead = if from > line_start { "..." } else { "" };
        let tail = if to < line_end { "..." } else { "" };
        let offset = lead.len() + text[from..span.start].chars().count();
        let width = text[span.start..span.end.min(to)].chars().count().max(1);
        let (line_no, _) = line_col(text, span.start);
        let mut out = format!(
            "error: {self}\n {line_no} | {lead}{}{tail}\n {:w$} | {}{}\n",
            &text[from..to],
            "",
            " ".repeat(offset),
            "^".repeat(width),
            w = line_no.to_string().len()
        );
        if let Some(help) = &self.help {
            out += &format!("help: {help}\n");
        }
        Some(out)
    }
}

/// `message`, cut to [`MAX_MESSAGE`] characters.
fn capped(message: String) -> String {
    if message.chars().count() <= MAX_MESSAGE {
        return message;
    }
    let cut: String = message.chars().take(MAX_MESSAGE).collect();
    format!("{cut}... (message cut)")
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line_col() {
            Some((line, col)) => {
                write!(f, "{}:{line}:{col}: {}", self.path.display(), self.message)
            }
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for SceneError {}

/// `text` without ANSI colour sequences (`ESC [ ... m`).
fn strip_ansi(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d == 'm' {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// Keeps a span inside the text and on character boundaries, at least one character wide when
/// the text allows (so the snippet underlines something).
fn clamp_span(text: &str, s: Range<usize>) -> Range<usize> {
    let fix = |mut i: usize| {
        i = i.min(text.len());
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let start = fix(s.start);
    let mut end = fix(s.end.max(start));
    if end == start {
        end = text[start..]
            .chars()
            .next()
            .map_or(start, |c| start + c.len_utf8());
    }
    start..end
}

/// 1-based line and character column of byte offset `at`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// Byte offset of a 1-based line and character column (as ron reports them).
pub(super) fn byte_offset(text: &str, line: usize, col: usize) -> usize {
    let mut offset = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            return offset
                + l.char_indices()
                    .nth(col.saturating_sub(1))
                    .map_or(l.len(), |(b, _)| b);
        }
        offset += l.len();
    }
    text.len()
}

/// Converts a ron error, with its structured variants giving the "did you mean".
pub(super) fn from_ron(path: &Path, text: Arc<str>, err: &ron::error::SpannedError) -> SceneError {
    let start = byte_offset(&text, err.span.start.line, err.span.start.col);
    let end = byte_offset(&text, err.span.end.line, err.span.end.col);
    let help = match &err.code {
        ron::Error::NoSuchStructField {
            expected, found, ..
        } => suggest(found, expected.iter().copied()),
        ron::Error::NoSuchEnumVariant {
            expected, found, ..
        } => suggest(found, expected.iter().copied()),
        ron::Error::Message(m) => hint_in_message(m),
        _ => None,
    };
    let message = match &err.code {
        ron::Error::Message(m) => super::plain_words::plain(strip_hint(m)),
        other => super::plain_words::ron_code(other, text.get(start..).unwrap_or("").trim_start())
            .unwrap_or_else(|| super::plain_words::plain(&other.to_string())),
    };
    SceneError::new(path, text, Some(start..end), message).with_help(help)
}

/// Converts a toml error; serde's fixed "unknown field `x`, expected one of ..." message gives
/// the "did you mean".
pub(super) fn from_toml(path: &Path, text: Arc<str>, err: &toml::de::Error) -> SceneError {
    let raw = err.message().trim().to_string();
    let help = unknown_field_hint(&raw).or_else(|| hint_in_message(&raw));
    let span = err
        .span()
        .map(|s| super::plain_words::unclosed_bracket(&text, &raw, s));
    let message = super::plain_words::plain(strip_hint(&raw));
    SceneError::new(path, text, span, message).with_help(help)
}

fn hint_in_message(m: &str) -> Option<String> {
    m.split_once(HINT_MARK).map(|(_, h)| h.trim().to_string())
}

fn strip_hint(m: &str) -> &str {
    m.split_once(HINT_MARK).map_or(m, |(msg, _)| msg)
}

fn unknown_field_hint(msg: &str) -> Option<String> {
    let rest = msg.strip_prefix("unknown field `")?;
    let (found, rest) = rest.split_once('`')?;
    let expected: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
    suggest(found, expected.iter().copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_round_trip_with_non_ascii() {
        let text = "ab\nfougère x\n";
        let off = byte_offset(text, 2, 9);
        assert_eq!(&text[off..off + 1], "x");
        assert_eq!(line_col(text, off), (2, 9));
    }

    #[test]
    fn suggestions_find_typos_only() {
        assert_eq!(
            suggest("spilt", ["split", "time"]).as_deref(),
            Some("did you mean `split`?")
        );
        assert_eq!(suggest("zzzzzz", ["split", "time"]), None);
        assert_eq!(
            suggest("fsp", ["fps", "duration"]).as_deref(),
            Some("did you mean `fps`?")
        );
    }

    #[test]
    fn toml_unknown_field_gets_a_hint() {
        let h = unknown_field_hint("unknown field `colr`, expected one of `color`, `size`");
        assert_eq!(h.as_deref(), Some("did you mean `color`?"));
    }

    #[test]
    fn rendered_snippet_names_file_line_and_shows_the_line() {
        let text: Arc<str> = "a = 1\nbad = 2\n".into();
        let e = SceneError::new(Path::new("s.toml"), text, Some(6..9), "unknown field `bad`")
            .with_help(Some("did you mean `bat`?".into()));
        assert_eq!(e.to_string(), "s.toml:2:1: unknown field `bad`");
        let r = e.render(false);
        assert!(r.contains("s.toml:2:1"), "{r}");
        assert!(r.contains("bad = 2"));
        assert!(r.contains("did you mean `bat`?"));
    }
}
