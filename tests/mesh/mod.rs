//! Mesh tests: known shapes, readers and writers, bad input, the shared real data, rendering
//! and the `info`/`view` commands.

mod bad_input;
mod cli;
mod data;
mod io;
mod render;
mod shapes;

use std::path::PathBuf;

/// The shared data folder `$NIMBUS_DATA/<sub>`, or `None` (with a visible skip message) when
/// it is not there. With `CI` set a missing folder fails the test instead: CI must not pass by
/// skipping.
pub fn data_dir(sub: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("NIMBUS_DATA").map(|d| PathBuf::from(d).join(sub));
    match dir {
        Some(d) if d.is_dir() => Some(d),
        _ => {
            let msg = format!(
                "NIMBUS_DATA is unset or has no {sub}/ (got {:?})",
                std::env::var_os("NIMBUS_DATA")
            );
            if std::env::var_os("CI").is_some() {
                panic!("{msg}, and CI is set");
            }
            eprintln!("SKIPPED: {msg}; set NIMBUS_DATA=../shared/data to run this test");
            None
        }
    }
}
