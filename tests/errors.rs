//! The rows of `docs/errors.md` that other modules do not already test: bad flags and bad
//! environments. Each checks the message and the exit code, and that nothing was written.

use std::io::Write;
use std::path::Path;

use crate::util::*;

fn stratus() -> String {
    root()
        .join("scenes/stratus.ron")
        .to_str()
        .unwrap()
        .to_string()
}

/// Runs nimbus in `dir` and returns (exit code, stderr).
fn in_dir(dir: &Path, args: &[&str]) -> (i32, String) {
    let r = nimbus().current_dir(dir).args(args).output().unwrap();
    (r.status.code().unwrap_or(-1), stderr(&r))
}

#[test]
fn bad_flags_exit_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let s = stratus();
    for (args, needle) in [
        (
            vec!["render", &s, "-o", "out", "--frames", "5..2"],
            "selects no frame",
        ),
        (
            vec!["render", &s, "-o", "out", "--shard", "1/2", "--gif"],
            "nimbus assemble",
        ),
        (
            vec!["render", &s, "-o", "out", "--resume", "--gif"],
            "nimbus assemble",
        ),
        (
            vec!["render", &s, "-o", "out", "--size", "10"],
            "expected WxH",
        ),
        (
            vec!["render", &s, "-o", "out", "--iterations", "lots"],
            "whole number of points",
        ),
        (vec!["render", &s, "-o", "out", "--time=-3"], "--time"),
        (
            vec!["render", &s, "-o", "out", "--max-disk", "1K"],
            "--max-disk",
        ),
        (
            vec!["render", &s, "-o", "out", "--max-memory", "1M"],
            "--max-memory",
        ),
    ] {
        let (code, err) = in_dir(dir.path(), &args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(!dir.path().join("out").exists() || pngs_in(&dir.path().join("out")) == 0);
}

fn pngs_in(dir: &Path) -> usize {
    entries(dir).iter().filter(|f| f.ends_with(".png")).count()
}

#[test]
fn bad_environments_exit_2_and_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("afile"), b"").unwrap();
    std::fs::create_dir(d.join("adir.ron")).unwrap();
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("loop2.ron", d.join("loop1.ron")).unwrap();
        std::os::unix::fs::symlink("loop1.ron", d.join("loop2.ron")).unwrap();
        let (code, err) = in_dir(d, &["render", "loop1.ron", "-o", "out"]);
        assert_eq!(code, 2);
        assert!(
            err.contains("loop1.ron") && err.contains("symbolic links"),
            "{err}"
        );
    }
    let s = stratus();
    let (code, err) = in_dir(d, &["render", &s, "-o", "afile/out"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("afile/out") && err.contains("Not a directory"),
        "{err}"
    );
    let (code, err) = in_dir(d, &["render", &s, "-o", "afile"]);
    assert_eq!(code, 2);
    assert!(err.contains("not a directory"), "{err}");
    let (code, err) = in_dir(d, &["render", "adir.ron", "-o", "out"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("adir.ron") && err.contains("Is a directory"),
        "{err}"
    );
    let (code, err) = in_dir(d, &["check", "missing.toml"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("missing.toml") && err.contains("No such file"),
        "{err}"
    );
    // An OS error is named once, not repeated by the chain of causes.
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}

#[test]
fn headers_announcing_gigabytes_that_are_not_there() {
    let dir = tempfile::tempdir().unwrap();
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    std::fs::write(dir.path().join("huge.ply"), ply).unwrap();
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&4_000_000_000u32.to_le_bytes());
    std::fs::write(dir.path().join("huge.stl"), stl).unwrap();
    for (file, what) in [
        ("huge.ply", "3000000000 vertices"),
        ("huge.stl", "4000000000 facets"),
    ] {
        let (code, err) = in_dir(dir.path(), &["info", file]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("truncated") && err.contains(what), "{err}");
    }
}

/// A writer that accepts `left` bytes, then fails like a full disk.
struct FailAfter {
    left: usize,
}

impl Write for FailAfter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.left == 0 {
            return Err(std::io::Error::other("no space left on device (injected)"));
        }
        let n = buf.len().min(self.left);
        self.left -= n;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_write_failing_midway_is_an_internal_error_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("frame.png");
    let pixels = vec![128u8; 64 * 64];
    let err = nimbus::files::write_atomic(&target, |w| {
        // Copy through a writer that fails after 100 bytes, as a full disk would.
        let mut failing = FailAfter { left: 100 };
        nimbus::output::encode_png(
            &mut failing,
            &target,
            &pixels,
            64,
            64,
            1,
            nimbus::output::PngCompression::Fast,
        )?;
        w.write_all(b"unreachable")
            .map_err(|source| nimbus_base::Error::Write {
                path: target.clone(),
                source,
                user_fixable: false,
            })
    })
    .unwrap_err();
    assert_eq!(err.exit_code(), 1);
    assert!(err.to_string().contains("injected"), "{err}");
    assert!(
        entries(dir.path()).is_empty(),
        "left behind: {:?}",
        entries(dir.path())
    );
}

#[test]
fn check_reports_the_histogram_memory_the_budget_checks() {
    // Side by side, the histograms cover the cloud panel only: check used to report the whole
    // canvas, twice the figure the budget refuses.
    let scene = crate::util::root().join("scenes/stratus.ron");
    let o = crate::util::run(&["check", "--json", scene.to_str().unwrap()]);
    assert!(o.status.success());
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Bytes in JSON; the message says them as the text does.
    let reported = nimbus::render::human_bytes(summary["histogram_memory"].as_u64().unwrap());
    let dir = tempfile::tempdir().unwrap();
    let o = crate::util::run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.path().to_str().unwrap(),
        "--frame",
        "0",
        "--max-memory",
        "1K",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = crate::util::stderr(&o);
    assert!(
        e.contains(&format!("needs about {reported},")),
        "{reported}: {e}"
    );
}
