//! The layer rule, read from the code: every `crate::<module>` path in `src/**/*.rs` must name
//! a module the table below lets the file's top-level module import. Run
//! `cargo test layering -- --nocapture` to print the table of top-level modules and the
//! modules each one imports.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Layers, lowest first. A module may import modules of lower layers only, except where
/// [`RESTRICTED`] narrows it further and where [`SAME_LAYER`] allows a sibling.
const LAYERS: &[(&str, u8)] = &[
    // L0 leaves: atomic files, the RNG, style types, the image type, and the error hub.
    ("error", 0),
    ("names", 0),
    ("files", 0),
    ("interrupt", 0),
    ("rng", 0),
    ("style", 0),
    ("pixmap", 0),
    // L1 maths and data.
    ("timeline", 1),
    ("geom", 1),
    ("mesh", 1),
    // L2 algorithms, siblings that never import each other.
    ("render", 2),
    ("segment", 2),
    ("measure", 2),
    // L3 encoders, L4 the document, L5 the wiring, L6 live.
    ("output", 3),
    ("scene", 4),
    ("pipeline", 5),
    ("watch", 6),
];

/// Imports within one layer that the table allows (importer, imported).
const SAME_LAYER: &[(&str, &str)] = &[
    // An image is pixels of the style's colours.
    ("pixmap", "style"),
    // Colours and layouts are chosen by name.
    ("style", "names"),
    // A mesh's geometry may use the plane geometry helpers.
    ("mesh", "geom"),
];

/// Modules that may import less than their layer allows: (module, the only modules it may
/// import besides `error`).
const RESTRICTED: &[(&str, &[&str])] = &[
    (
        "output",
        &["names", "files", "interrupt", "rng", "style", "pixmap"],
    ),
    // scene builds the parameters of segmentation and measure jobs when a scene is read.
    (
        "scene",
        &[
            "names", "files", "rng", "style", "pixmap", "timeline", "geom", "segment", "measure",
        ],
    ),
];

/// `error` aggregates every stage's error type: the one hub whose own imports are not checked.
const HUB: &str = "error";

fn layer(module: &str) -> Option<u8> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|&(_, l)| l)
}

/// Whether `from` may import `to` under the table, or why not.
fn allowed(from: &str, to: &str) -> Result<(), String> {
    if from == to || to == HUB || from == HUB {
        return Ok(());
    }
    let (Some(lf), Some(lt)) = (layer(from), layer(to)) else {
        return Err(format!(
            "`{from}` or `{to}` is not in the layer table (tests/layering.rs): add it"
        ));
    };
    if let Some((_, only)) = RESTRICTED.iter().find(|(m, _)| *m == from) {
        if !only.contains(&to) {
            return Err(format!("`{from}` may import only {}", only.join(", ")));
        }
    }
    if lt < lf || SAME_LAYER.contains(&(from, to)) {
        Ok(())
    } else if lt == lf {
        Err(format!("`{from}` and `{to}` are siblings in layer L{lf}"))
    } else {
        Err(format!(
            "`{from}` (L{lf}) imports `{to}` (L{lt}) from above"
        ))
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

/// The top-level modules named by the `crate::` paths of `code` (comments left out). A path
/// to a crate-root item (`crate::Error`, `crate::{Error, Result}`) names `error`, which the
/// root re-exports.
fn crate_imports(code: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in code.lines().enumerate() {
        let line = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                group[..end].split(',').collect()
            } else {
                vec![rest]
            };
            for name in names {
                let ident: String = name
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if ident.is_empty() || ident == "self" {
                    continue;
                }
                let module = if ident.starts_with(char::is_uppercase) {
                    HUB.to_string()
                } else {
                    ident
                };
                found.push((n + 1, module));
            }
        }
    }
    found
}

#[test]
fn layering_every_import_follows_the_table() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut table: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut broken = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).expect("under src");
        let first = rel.components().next().expect("a path");
        let top = first.as_os_str().to_string_lossy();
        let top = top.strip_suffix(".rs").unwrap_or(&top).to_string();
        // The binary (main.rs, cli/) sits above every layer; lib.rs only declares modules.
        if matches!(top.as_str(), "main" | "cli" | "lib") {
            continue;
        }
        let code = std::fs::read_to_string(file).expect("readable source");
        let imports = table.entry(top.clone()).or_default();
        for (line, module) in crate_imports(&code) {
            if module != top {
                imports.insert(module.clone());
            }
            if let Err(why) = allowed(&top, &module) {
                broken.push(format!(
                    "src/{}:{line}: imports crate::{module}: {why}",
                    rel.display()
                ));
            }
        }
    }
    println!("top-level module -> modules it imports (`error` is the hub)");
    let mut rows: Vec<_> = table.iter().collect();
    rows.sort_by_key(|(m, _)| (layer(m).unwrap_or(u8::MAX), m.as_str()));
    for (module, imports) in rows {
        let layer = layer(module).map_or("?".into(), |l| format!("L{l}"));
        let list: Vec<&str> = imports.iter().map(String::as_str).collect();
        println!("  {layer} {module:<9} -> {}", list.join(", "));
    }
    assert!(
        table.len() >= 10,
        "only {} modules found under {}",
        table.len(),
        src.display()
    );
    assert!(
        broken.is_empty(),
        "imports that break the layer table:\n{}",
        broken.join("\n")
    );
}

#[test]
fn layering_table_rejects_upward_and_sibling_imports() {
    assert!(allowed("render", "pipeline").is_err());
    assert!(allowed("render", "segment").is_err());
    assert!(allowed("output", "render").is_err());
    assert!(allowed("scene", "render").is_err());
    assert!(allowed("mesh", "output").is_err());
    assert!(allowed("geom", "mesh").is_err());
    assert!(allowed("pipeline", "scene").is_ok());
    assert!(allowed("segment", "rng").is_ok());
    assert!(allowed("scene", "segment").is_ok());
    assert_eq!(
        crate_imports(
            "use crate::{Error, Result};\n// crate::pipeline\nuse crate::geom::Ifs; let x = crate::render::f();"
        ),
        vec![
            (1, "error".to_string()),
            (1, "error".to_string()),
            (3, "geom".to_string()),
            (3, "render".to_string())
        ]
    );
}
