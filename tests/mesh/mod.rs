//! Mesh tests: known shapes, readers and writers, bad input, the shared real data, rendering
//! and the `info`/`view` commands.

mod bad_input;
mod cli;
mod data;
mod io;
mod render;
mod shapes;

use std::path::PathBuf;

/// The shared data folder `$NIMBUS_DATA/<sub>`, or `None` (with a skip message) when it is not
/// there. Without `NIMBUS_DATA` at build time the tests that call this are built ignored
/// (`build.rs`), so `cargo test` counts them as ignored; this message is for a folder that
/// lacks `<sub>`. With `CI` set a missing folder fails the test instead: CI must not pass by
/// skipping.
pub fn data_dir(sub: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("NIMBUS_DATA").map(|d| PathBuf::from(d).join(sub));
    match dir {
        Some(d) if d.is_dir() => Some(d),
        _ => {
            let msg = match std::env::var_os("NIMBUS_DATA") {
                Some(d) => format!(
                    "NIMBUS_DATA is {}, which has no {sub}/ folder: it must name the folder \
                     holding teeth/, psb/ and curvature/ (README, Test data)",
                    PathBuf::from(d).display()
                ),
                None => "NIMBUS_DATA is not set (README, Test data)".to_string(),
            };
            if std::env::var_os("CI").is_some() {
                panic!("{msg}, and CI is set");
            }
            eprintln!("SKIPPED: {msg}");
            None
        }
    }
}
