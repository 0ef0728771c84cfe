//! serde's and the parsers' messages in the scene's own words: no Rust type names
//! (`RawRender`, `f64`), and a TOML bracket left open pointed at where it opens.

use std::ops::Range;

/// The schema's struct names and the scene words they stand for, a name before any name it
/// starts (`RawCameraKey` before `RawCamera`), so none is half replaced. Every `Raw` struct of
/// the schema is here: `rust_names_become_scene_words` reads the sources to check it.
const SECTIONS: [(&str, &str); 19] = [
    ("RawScene", "scene"),
    ("RawCanvas", "canvas"),
    ("RawView", "view"),
    ("RawRender", "render"),
    ("RawDensityFilter", "density_filter"),
    ("RawTimeline", "timeline"),
    ("RawCurve", "curve"),
    ("RawKeyframe", "keyframe"),
    ("RawScatter", "scatter"),
    ("RawCameraKey", "camera keyframe"),
    ("RawCamera", "camera"),
    ("RawLight", "light"),
    ("RawSun", "sun"),
    ("RawSky", "sky"),
    ("RawPhase", "phase"),
    ("RawTurbulence", "turbulence"),
    ("RawWind", "wind"),
    ("RawJob", "job"),
    ("JobSpec", "job"),
];

/// Rust's primitive types as a scene author says them.
fn type_words(ty: &str) -> Option<&'static str> {
    Some(match ty {
        "f64" | "f32" => "a number",
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number >= 0",
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number",
        "a sequence" => "a list",
        "a boolean" | "bool" => "true or false",
        _ => return None,
    })
}

/// `message` without Rust type names.
pub(super) fn plain(message: &str) -> String {
    let mut m = message.to_string();
    if let Some(rest) = m.strip_prefix("Unexpected field named ") {
        m = format!("unknown field {rest}");
    }
    for (raw, word) in SECTIONS {
        m = m.replace(&format!("`{raw}`"), &format!("`{word}`"));
        m = m.replace(&format!("struct {raw}"), &format!("a `{word}` section"));
        m = m.replace(raw, word);
    }
    // serde: "invalid type: string \"8\", expected f64" -> "expected a number, got the string \"8\"".
    if let Some(rest) = m.strip_prefix("invalid type: ")
        && let Some((found, expected)) = rest.rsplit_once(", expected ")
    {
        let expected = type_words(expected.trim()).map_or(expected.trim(), |w| w);
        let found = found.replacen("string ", "the string ", 1);
        return format!("expected {expected}, got {found}");
    }
    if m == "cannot recurse further; max recursion depth met" {
        return "brackets nested too deeply: no scene value nests this far".into();
    }
    m
}

/// A ron error in the scene's words, told by the text where it was met: `64.0` where a whole
/// number belongs makes ron ask for a comma after `64`, and `"8"` where a number belongs
/// makes it ask for a float.
pub(super) fn ron_code(code: &ron::Error, at: &str) -> Option<String> {
    use ron::Error as E;
    let what = match code {
        E::ExpectedFloat => "a number",
        E::ExpectedInteger => "a whole number",
        E::ExpectedBoolean => "true or false",
        E::ExpectedComma
            if at.starts_with('.') && at[1..].starts_with(|c: char| c.is_ascii_digit()) =>
        {
            return Some(
                "expected a whole number here (such as 64), not a decimal: drop the `.` and what follows"
                    .into(),
            );
        }
        _ => return None,
    };
    Some(match at.chars().next() {
        Some('"') => format!("expected {what}, not a string: drop the quotes"),
        Some('(' | '[') => format!("expected {what}, not a list or a section"),
        _ => format!("expected {what}"),
    })
}

/// For an unclosed `[` (TOML reports the end of the line or the next line), the span of the
/// bracket itself: the last unmatched `[` at or before `span`'s start.
pub(super) fn unclosed_bracket(text: &str, message: &str, span: Range<usize>) -> Range<usize> {
    if !message.contains("unclosed") {
        return span;
    }
    let before = &text[..span.start.min(text.len())];
    let mut depth = 0usize;
    for (i, c) in before.char_indices().rev() {
        match c {
            ']' => depth += 1,
            '[' if depth == 0 => return i..i + 1,
            '[' => depth -= 1,
            _ => {}
        }
    }
    span
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_names_become_scene_words() {
        assert_eq!(
            plain("Unexpected field named `exposur` in `RawRender`, expected one of `points`"),
            "unknown field `exposur` in `render`, expected one of `points`"
        );
        assert_eq!(
            plain("invalid type: string \"8\", expected f64"),
            "expected a number, got the string \"8\""
        );
        assert_eq!(
            plain("invalid type: floating point `1.5`, expected u32"),
            "expected a whole number >= 0, got floating point `1.5`"
        );
        assert_eq!(
            plain("expected struct RawCurve"),
            "expected a `curve` section"
        );
        assert_eq!(
            plain("unknown field `fogg` in `RawCameraKey`, expected one of `fog`"),
            "unknown field `fogg` in `camera keyframe`, expected one of `fog`"
        );
        // No struct of the schema keeps its Rust name in a message.
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/src/scene");
        for file in std::fs::read_dir(dir).unwrap() {
            let text = std::fs::read_to_string(file.unwrap().path()).unwrap();
            for name in text
                .split("struct ")
                .skip(1)
                .filter_map(|rest| rest.split(|c: char| !c.is_alphanumeric()).next())
                .filter(|n| n.starts_with("Raw"))
            {
                assert!(
                    SECTIONS.iter().any(|(raw, _)| *raw == name),
                    "{name} has no scene word"
                );
                assert!(!plain(&format!("in `{name}`")).contains("Raw"), "{name}");
            }
        }
    }

    #[test]
    fn ron_codes_are_told_by_the_text_they_met() {
        assert_eq!(
            ron_code(&ron::Error::ExpectedFloat, "\"8\"), curves").as_deref(),
            Some("expected a number, not a string: drop the quotes")
        );
        assert!(
            ron_code(&ron::Error::ExpectedComma, ".0, 32.0)")
                .unwrap()
                .contains("whole number")
        );
        assert_eq!(ron_code(&ron::Error::ExpectedComma, "x)"), None);
        assert_eq!(
            ron_code(&ron::Error::ExpectedFloat, "x").as_deref(),
            Some("expected a number")
        );
    }

    #[test]
    fn an_unclosed_bracket_is_pointed_at() {
        let text = "[timeline\nfps = 8\n";
        assert_eq!(
            unclosed_bracket(text, "unclosed table, expected `]`", 9..10),
            0..1
        );
        let text = "a = [1, [2]\nb = 1\n";
        assert_eq!(unclosed_bracket(text, "unclosed array", 12..13), 4..5);
        assert_eq!(unclosed_bracket(text, "other", 12..13), 12..13);
    }
}
