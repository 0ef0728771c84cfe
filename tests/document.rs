//! The scene as a self-contained document (issue 21): a render reads the scene file once, and
//! its hash and every diagnostic, divergence included, come from the text it parsed, located
//! by curve index, so that curve names with quotes in them are located like any other.

use std::path::Path;

use nimbus::output::PngCompression;
use nimbus::pipeline::{
    FrameSelection, OutputOptions, Overrides, Silent, frame_settings, render_animation, summarize,
};
use nimbus::scene::load_scene;

use crate::util::*;

/// Two curves each contracting alone whose pooled IFS diverges (the known divergent pair),
/// named `first` and `second`, in RON.
fn divergent_ron(first: &str, second: &str) -> String {
    let curves = format!(
        "        (name: {first}, keyframes: [(time: 0, p0: (0, 0), p1: (3, 1), p2: (1, 0))]),\n        \
         (name: {second}, keyframes: [(time: 0, p0: (0, 0), p1: (1, 3), p2: (0, 1))]),"
    );
    ron_scene("", &curves)
}

/// The same pair in TOML.
fn divergent_toml(first: &str, second: &str) -> String {
    format!(
        "[canvas]\nsize = [64, 32]\nsupersample = 1\n\n[render]\npoints = 20000\nseed = 3\n\n\
         [[curves]]\nname = {first}\n[[curves.keyframes]]\ntime = 0\np0 = [0, 0]\np1 = [3, 1]\n\
         p2 = [1, 0]\n\n[[curves]]\nname = {second}\n[[curves.keyframes]]\ntime = 0\n\
         p0 = [0, 0]\np1 = [1, 3]\np2 = [0, 1]\n"
    )
}

/// 1-based line and column (in characters) of the first occurrence of `needle` in `text`.
fn line_col_of(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).unwrap();
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (
        text[..at].matches('\n').count() + 1,
        text[line_start..at].chars().count() + 1,
    )
}

/// `check` and `render` of a divergent scene: exit 2, the error at the first blamed curve's
/// name literal, both curves blamed by their own names.
fn assert_divergence_located(name: &str, text: &str, literal: &str, names: [&str; 2]) {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), name, text);
    let (line, col) = line_col_of(text, literal);
    for cmd in ["check", "render"] {
        let out = dir.path().join("o");
        let mut args = vec![cmd, p.to_str().unwrap()];
        if cmd == "render" {
            args.extend(["-o", out.to_str().unwrap()]);
        }
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.starts_with(&format!("error: {}:{line}:{col}: ", p.display())),
            "{cmd}: {err}"
        );
        assert!(
            err.contains(&format!(" of '{}' (norm ", names[0])),
            "{cmd}: {err}"
        );
        assert!(
            err.contains(&format!(
                "the curves blamed: '{}', '{}'",
                names[0], names[1]
            )) || err.contains(&format!(
                "the curves blamed: '{}', '{}'",
                names[1], names[0]
            )),
            "{cmd}: {err}"
        );
        assert!(entries(&out).is_empty(), "{cmd}");
    }
}

#[test]
fn divergence_is_located_by_curve_index_in_ron_whatever_the_names_hold() {
    // The baseline, then names a search for `'name'` or `"name"` in the text gets wrong.
    assert_divergence_located(
        "plain.ron",
        &divergent_ron(r#""wide""#, r#""tall""#),
        r#""wide""#,
        ["wide", "tall"],
    );
    let text = divergent_ron(r#""o'brien""#, r#""say \"hi\"""#);
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "quotes.ron", &text);
    // Which curve is blamed first depends on the norms; the span follows it.
    let first = blamed_first(&p);
    let (literal, other) = if first == "o'brien" {
        (r#""o'brien""#, r#"say "hi""#)
    } else {
        (r#""say \"hi\"""#, "o'brien")
    };
    assert_divergence_located("quotes.ron", &text, literal, [&first, other]);
}

#[test]
fn divergence_is_located_by_curve_index_in_toml_whatever_the_names_hold() {
    let text = divergent_toml(r#""o'brien""#, r#"'say "hi"'"#);
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "quotes.toml", &text);
    let first = blamed_first(&p);
    let (literal, other) = if first == "o'brien" {
        (r#""o'brien""#, r#"say "hi""#)
    } else {
        (r#"'say "hi"'"#, "o'brien")
    };
    assert_divergence_located("quotes.toml", &text, literal, [&first, other]);
    // A basic string with escapes says the same name.
    let text = divergent_toml(r#""o'brien""#, r#""say \"hi\"""#);
    let literal = if first == "o'brien" {
        r#""o'brien""#
    } else {
        r#""say \"hi\"""#
    };
    assert_divergence_located("escaped.toml", &text, literal, [&first, other]);
}

/// The name of the curve the divergence of the scene at `path` blames first, from the library.
fn blamed_first(path: &Path) -> String {
    let scene = load_scene(path).unwrap();
    let Err(nimbus::Error::Scene(e)) = summarize(&scene) else {
        panic!("expected a located divergence");
    };
    let help = e.help().unwrap();
    let rest = help.strip_prefix("the curves blamed: '").unwrap();
    // Both names are known: the first one listed is one of them.
    ["o'brien", r#"say "hi""#]
        .into_iter()
        .find(|n| rest.starts_with(&format!("{n}'")))
        .unwrap()
        .to_string()
}

#[test]
fn a_render_reads_the_scene_once_and_keeps_its_hash_and_diagnostics() {
    let dir = tempfile::tempdir().unwrap();
    // A scene whose file is replaced after loading: the frames carry the hash of the text
    // loaded, not of what the file holds now.
    let curve = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;
    let text = ron_scene("", curve);
    let p = write(dir.path(), "once.ron", &text);
    let scene = load_scene(&p).unwrap();
    std::fs::write(&p, ron_scene("    timeline: (fps: 12),", curve)).unwrap();
    let settings = frame_settings(&scene, &Overrides::default()).unwrap();
    let out = dir.path().join("o");
    let options = OutputOptions::new(&out, true, false, PngCompression::Fast);
    render_animation(&scene, &settings, FrameSelection::All, &options, &Silent).unwrap();
    let sha = nimbus::output::sha256_hex(text.as_bytes());
    assert_eq!(scene.source().map(|s| s.sha256()), Some(sha.as_str()));
    assert_eq!(
        png_text(&out.join("once_00000.png"), "nimbus-scene-sha256"),
        Some(sha)
    );

    // A divergent scene whose file is gone after loading: still located at its curve's name
    // (its view is given, so that the frames, not the view's fit, meet the divergence).
    let text = divergent_ron(r#""wide""#, r#""tall""#).replace(
        "\n    curves:",
        "    view: (centre: (0, 0), width: 4),\n    curves:",
    );
    let p = write(dir.path(), "gone.ron", &text);
    let scene = load_scene(&p).unwrap();
    std::fs::remove_file(&p).unwrap();
    let (line, col) = line_col_of(&text, r#""wide""#);
    let settings = frame_settings(&scene, &Overrides::default()).unwrap();
    let options = OutputOptions::new(dir.path().join("g"), true, false, PngCompression::Fast);
    let checked = summarize(&scene).map(|_| ());
    let rendered =
        render_animation(&scene, &settings, FrameSelection::All, &options, &Silent).map(|_| ());
    for result in [checked, rendered] {
        let Err(nimbus::Error::Scene(e)) = result else {
            panic!("expected a located divergence, got {result:?}");
        };
        assert_eq!(e.line_col(), Some((line, col)), "{e}");
        assert_eq!(e.help(), Some("the curves blamed: 'wide', 'tall'"), "{e}");
        assert!(e.render(false).contains(r#"(name: "wide""#), "{e}");
    }
}

/// The text chunk `keyword` of the PNG at `path`.
fn png_text(path: &Path, keyword: &str) -> Option<String> {
    let file = std::fs::File::open(path).unwrap();
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|c| c.keyword == keyword)
        .map(|c| c.text.clone())
}

#[test]
fn validation_points_at_curve_names_and_copies_with_quotes_in_them() {
    let key = r#"keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]"#;
    let escaped = r#""say \"hi\"""#;
    // A name used twice: the error is at its second use.
    let twice = ron_scene(
        "",
        &format!("        (name: {escaped}, {key}),\n        (name: {escaped}, {key}),"),
    );
    let second = twice.rfind(escaped).unwrap();
    // A copy of a curve that does not exist: the error is at the copied name.
    let missing = ron_scene(
        "",
        &format!("        (name: \"o'brien\", copy: {escaped}, {key}),"),
    );
    let toml_missing = "[[curves]]\nname = \"o'brien\"\ncopy = 'say \"hi\"'\n[[curves.keyframes]]\n\
                        time = 0\np0 = [0, 0]\np1 = [1, 2]\np2 = [2, 0]\n";
    let dir = tempfile::tempdir().unwrap();
    for (name, text, at, message) in [
        ("twice.ron", twice.as_str(), second, "is used twice"),
        (
            "missing.ron",
            &missing,
            missing.find(escaped).unwrap(),
            "which does not exist",
        ),
        (
            "missing.toml",
            toml_missing,
            toml_missing.find("'say").unwrap(),
            "which does not exist",
        ),
    ] {
        let p = write(dir.path(), name, text);
        let line = text[..at].matches('\n').count() + 1;
        let col = text[..at].rsplit('\n').next().unwrap().chars().count() + 1;
        let o = run(&["check", p.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.starts_with(&format!("error: {}:{line}:{col}: ", p.display())),
            "{name}: {err}"
        );
        assert!(err.contains(message), "{name}: {err}");
    }
}
