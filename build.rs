//! Records the git commit the binary is built from (`nimbus --version`), as `NIMBUS_GIT_COMMIT`;
//! "unknown" when git or the repository is missing (a source tarball, a registry install).

use std::path::PathBuf;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let commit = git(&["rev-parse", "--short=12", "HEAD"]);
    if commit.is_some() {
        // Rebuild when HEAD moves: the worktree's HEAD file and the branch's ref (loose or
        // packed). Only this branch's ref, so commits on other branches cause no rebuild.
        if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
            println!(
                "cargo:rerun-if-changed={}",
                PathBuf::from(dir).join("HEAD").display()
            );
        }
        if let (Some(common), Some(head)) = (
            git(&["rev-parse", "--git-common-dir"]),
            git(&["symbolic-ref", "-q", "HEAD"]),
        ) {
            let common = PathBuf::from(common);
            let loose = common.join(&head);
            if loose.exists() {
                println!("cargo:rerun-if-changed={}", loose.display());
            }
            println!(
                "cargo:rerun-if-changed={}",
                common.join("packed-refs").display()
            );
        }
    }
    // No "-modified" mark: the script reruns only when HEAD moves, so it would go stale.
    let commit = commit.unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=NIMBUS_GIT_COMMIT={commit}");
    shared_data();
}

/// `cfg(nimbus_data)` when the shared test data is there (or under CI, where its absence must
/// fail the tests rather than skip them): without it the tests that need the data are built
/// `#[ignore]`d, so `cargo test` lists them as ignored, with the reason, in its summary.
fn shared_data() {
    println!("cargo:rustc-check-cfg=cfg(nimbus_data)");
    println!("cargo:rerun-if-env-changed=NIMBUS_DATA");
    println!("cargo:rerun-if-env-changed=CI");
    let data = std::env::var_os("NIMBUS_DATA").map(PathBuf::from);
    if let Some(d) = data.as_ref().filter(|d| d.is_dir()) {
        println!("cargo:rerun-if-changed={}", d.display());
    }
    if std::env::var_os("CI").is_some() || data.is_some_and(|d| d.is_dir()) {
        println!("cargo:rustc-cfg=nimbus_data");
    }
}
