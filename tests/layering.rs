//! The layer rule. Between layers it is Cargo's: each layer group is a crate of the workspace
//! (`crates/`), so an import from a higher layer does not build. Two things Cargo cannot see are
//! checked here: that no crate's manifest names a crate of a higher (or a sibling) layer, and
//! that the modules inside one crate import each other only as the table below allows. Run
//! `cargo test layering -- --nocapture` to print what each module imports.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Each crate with the nimbus crates its manifest may depend on (lowest layers first).
const CRATES: &[(&str, &[&str])] = &[
    ("nimbus-base", &[]),
    ("nimbus-geom", &["nimbus-base"]),
    ("nimbus-mesh", &["nimbus-base"]),
    ("nimbus-output", &["nimbus-base"]),
    (
        "nimbus-render",
        &["nimbus-base", "nimbus-geom", "nimbus-mesh"],
    ),
    (
        "nimbus-scene",
        &["nimbus-base", "nimbus-geom", "nimbus-mesh"],
    ),
];

/// Within one crate: (crate, module, the crate's own modules it may import).
const MODULES: &[(&str, &str, &[&str])] = &[
    // The leaves import almost nothing of each other: an image is pixels of the style's
    // colours, colours are chosen by name, and every leaf may fail with the shared error.
    ("nimbus-base", "error", &["interrupt"]),
    ("nimbus-base", "files", &["error"]),
    ("nimbus-base", "interrupt", &["error"]),
    ("nimbus-base", "names", &[]),
    ("nimbus-base", "rng", &[]),
    ("nimbus-base", "style", &["names", "error"]),
    ("nimbus-base", "pixmap", &["style", "error"]),
    // Keyframes and geometry are siblings.
    ("nimbus-geom", "timeline", &[]),
    ("nimbus-geom", "geom", &[]),
    // Segmentation and measures work on meshes and never on each other.
    ("nimbus-mesh", "mesh", &[]),
    ("nimbus-mesh", "segment", &["mesh"]),
    ("nimbus-mesh", "measure", &["mesh"]),
    ("nimbus-render", "render", &[]),
    ("nimbus-output", "output", &[]),
    ("nimbus-scene", "scene", &[]),
    // The program: wiring, then the live preview, then the command line over both.
    ("nimbus-clouds", "error", &[]),
    ("nimbus-clouds", "pipeline", &["error"]),
    ("nimbus-clouds", "watch", &["pipeline", "error"]),
    ("nimbus-clouds", "cli", &["watch", "pipeline", "error"]),
    ("nimbus-clouds", "main", &["cli"]),
];

/// Names a crate-root path may start with that are items, not modules (re-exported errors).
fn module_of(ident: &str) -> Option<&str> {
    match ident {
        "Error" | "Result" | "Budget" | "Setting" => Some("error"),
        "self" | "" => None,
        other => Some(other),
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The first identifier of `s`.
fn ident(s: &str) -> &str {
    let s = s.trim_start();
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// The body of the brace group that `s` starts with (`s` starts after the `{`), balanced.
fn group(s: &str) -> &str {
    let mut depth = 1;
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return &s[..i];
                }
            }
            _ => {}
        }
    }
    s
}

/// The top-level items of a use group, split at commas outside nested braces.
fn items(body: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in body.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&body[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&body[start..]);
    out
}

/// The crate-root modules that `code` names through `crate::` paths, with their line numbers:
/// plain paths, and groups (`crate::{a::X, b::{Y, Z}}`) spread over any number of lines and
/// nested to any depth. Line comments are left out.
fn crate_imports(code: &str) -> Vec<(usize, String)> {
    let code: String = code
        .lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n");
    let line_of = |at: usize| code[..at].matches('\n').count() + 1;
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(i) = code[from..].find("crate::") {
        let at = from + i;
        let rest = &code[at + "crate::".len()..];
        from = at + "crate::".len();
        // `$crate::` in a macro and `nimbus_crate::` are not this crate's root.
        let before = code[..at].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
            continue;
        }
        if let Some(body) = rest.strip_prefix('{') {
            for item in items(group(body)) {
                if let Some(m) = module_of(ident(item)) {
                    found.push((line_of(at), m.to_string()));
                }
            }
        } else if let Some(m) = module_of(ident(rest)) {
            found.push((line_of(at), m.to_string()));
        }
    }
    found
}

/// The nimbus crates named in a manifest's `[dependencies]` table.
fn nimbus_dependencies(manifest: &str) -> Vec<String> {
    let mut deps = Vec::new();
    let mut in_deps = false;
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
        } else if in_deps && line.starts_with("nimbus-") {
            deps.push(ident(&line.replace('-', "_")).replace('_', "-"));
        }
    }
    deps
}

#[test]
fn layering_no_crate_depends_on_a_higher_or_sibling_layer() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (krate, allowed) in CRATES {
        let path = root.join("crates").join(krate).join("Cargo.toml");
        let manifest = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        for dep in nimbus_dependencies(&manifest) {
            assert!(
                allowed.contains(&dep.as_str()),
                "{} depends on {dep}, which is not below it in the layer table",
                path.display()
            );
        }
    }
    let mut listed: Vec<String> = std::fs::read_dir(root.join("crates"))
        .expect("crates/")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let mut known: Vec<String> = CRATES.iter().map(|(c, _)| c.to_string()).collect();
    known.sort();
    assert_eq!(
        listed, known,
        "every crate of crates/ is in the layer table"
    );
}

#[test]
fn layering_modules_inside_a_crate_follow_the_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut table: BTreeMap<(String, String), BTreeSet<String>> = BTreeMap::new();
    let mut broken = Vec::new();
    let mut krates: Vec<&str> = MODULES.iter().map(|(c, _, _)| *c).collect();
    krates.dedup();
    for krate in krates {
        let src = if krate == "nimbus-clouds" {
            root.join("src")
        } else {
            root.join("crates").join(krate).join("src")
        };
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let own: Vec<&str> = MODULES
            .iter()
            .filter(|(c, _, _)| *c == krate)
            .map(|(_, m, _)| *m)
            .collect();
        for file in &files {
            let rel = file.strip_prefix(&src).expect("under src");
            let first = rel.components().next().expect("a path");
            let top = first.as_os_str().to_string_lossy();
            let top = top.strip_suffix(".rs").unwrap_or(&top).to_string();
            if top == "lib" {
                continue;
            }
            let Some((_, _, may)) = MODULES.iter().find(|(c, m, _)| *c == krate && *m == top)
            else {
                broken.push(format!("{krate}: module `{top}` is not in the layer table"));
                continue;
            };
            let code = std::fs::read_to_string(file).expect("readable source");
            for (line, module) in crate_imports(&code) {
                // Paths to other crates' modules re-exported at this crate's root are Cargo's
                // to check.
                if module == top || !own.contains(&module.as_str()) {
                    continue;
                }
                table
                    .entry((krate.to_string(), top.clone()))
                    .or_default()
                    .insert(module.clone());
                if !may.contains(&module.as_str()) {
                    broken.push(format!(
                        "{}:{line}: `{top}` imports crate::{module}, which the layer table does \
                         not allow",
                        file.display()
                    ));
                }
            }
        }
    }
    println!("crate / module -> modules of the same crate it imports");
    for ((krate, module), imports) in &table {
        let list: Vec<&str> = imports.iter().map(String::as_str).collect();
        println!("  {krate:<14} {module:<9} -> {}", list.join(", "));
    }
    assert!(
        table.len() >= 6,
        "only {} importing modules found",
        table.len()
    );
    assert!(
        broken.is_empty(),
        "imports that break the layer table:\n{}",
        broken.join("\n")
    );
}

#[test]
fn layering_reads_groups_over_lines_and_nested() {
    let code = "use crate::{Error, Result};\n// crate::pipeline\nuse crate::{\n    geom::{A, B},\n    pipeline::X,\n};\nlet x = crate::render::f();\nlet y = nimbus_crate::z; $crate::names::q";
    assert_eq!(
        crate_imports(code),
        vec![
            (1, "error".to_string()),
            (1, "error".to_string()),
            (3, "geom".to_string()),
            (3, "pipeline".to_string()),
            (7, "render".to_string()),
        ]
    );
    assert_eq!(
        nimbus_dependencies(
            "[dependencies]\nnimbus-base = { path = \"../nimbus-base\" }\nglam = \"1\"\n\n[dev-dependencies]\nnimbus-scene = { path = \"x\" }"
        ),
        vec!["nimbus-base".to_string()]
    );
}
