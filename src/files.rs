//! Output files: atomic writes (a temporary file in the destination's directory, renamed over
//! the target, so that a reader (an image viewer, a CI job, a resumed render) never sees half a
//! file) and the output directory they go into.

use std::io::Write;
use std::path::Path;

use crate::{Error, Result};

/// Prefix of the temporary files nimbus writes next to its outputs (watchers ignore them).
const TEMP_PREFIX: &str = ".nimbus-";
/// Suffix of the temporary files.
const TEMP_SUFFIX: &str = ".tmp";

/// Whether `path` names one of nimbus's own temporary files.
pub fn is_temp_file(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with(TEMP_PREFIX) && n.ends_with(TEMP_SUFFIX))
}

/// A file being written atomically: content goes to a temporary file in the destination's
/// directory, which [`AtomicFile::commit`] renames over the destination. Dropping it without
/// committing removes the temporary file and leaves the destination as it was.
#[derive(Debug)]
pub struct AtomicFile {
    path: std::path::PathBuf,
    tmp: tempfile::NamedTempFile,
}

impl AtomicFile {
    /// Starts writing `path`.
    ///
    /// # Errors
    /// [`Error::Write`] (user-fixable) when the directory is missing or unwritable.
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let tmp = tempfile::Builder::new()
            .prefix(TEMP_PREFIX)
            .suffix(TEMP_SUFFIX)
            .tempfile_in(dir)
            .map_err(|source| Error::Write {
                path: dir.to_path_buf(),
                source,
                user_fixable: true,
            })?;
        // tempfile creates files readable by the owner only; outputs get the usual mode.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = tmp
                .as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644));
        }
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
        })
    }

    /// The destination path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file to write into.
    pub fn file(&mut self) -> &mut std::fs::File {
        self.tmp.as_file_mut()
    }

    /// Flushes and renames the temporary file over the destination.
    ///
    /// # Errors
    /// [`Error::Write`] when the flush or the rename fails.
    pub fn commit(mut self) -> Result<()> {
        let path = self.path.clone();
        self.tmp
            .as_file_mut()
            .flush()
            .map_err(|source| Error::Write {
                path: path.clone(),
                source,
                user_fixable: false,
            })?;
        self.tmp.persist(&path).map_err(|e| Error::Write {
            path,
            source: e.error,
            user_fixable: false,
        })?;
        Ok(())
    }
}

/// Writes `path` atomically: `fill` writes the content into a temporary file in the same
/// directory, which is flushed and renamed over `path` only if `fill` succeeds. On any failure
/// the temporary file is removed and `path` is left as it was.
///
/// # Errors
/// [`Error::Write`] when the directory is missing or unwritable (user-fixable) or a write fails
/// midway; whatever error `fill` returns.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> Result<()>,
{
    let mut file = AtomicFile::create(path)?;
    {
        let mut buffered = std::io::BufWriter::with_capacity(1 << 16, file.file());
        fill(&mut buffered)?;
        buffered.flush().map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
            user_fixable: false,
        })?;
    }
    file.commit()
}

/// Writes `bytes` to `path` atomically (see [`write_atomic`]).
///
/// # Errors
/// As [`write_atomic`].
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, |w| {
        w.write_all(bytes).map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
            user_fixable: false,
        })
    })
}

/// Creates the output directory (and parents) when missing.
///
/// # Errors
/// [`Error::Write`] (user-fixable) when it cannot be created or is not a directory.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Write {
            path: dir.to_path_buf(),
            source: std::io::Error::other("exists and is not a directory"),
            user_fixable: true,
        });
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.to_path_buf(),
        source,
        user_fixable: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_fill_leaves_no_file_and_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a.png");
        let r = write_atomic(&target, |w| {
            w.write_all(b"half").unwrap();
            Err(Error::Interrupted)
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn success_replaces_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a.txt");
        std::fs::write(&target, b"old").unwrap();
        write_file_atomic(&target, b"new").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn missing_directory_is_user_fixable() {
        let err = write_atomic(Path::new("/nonexistent-nimbus-dir/x.png"), |_| Ok(())).unwrap_err();
        assert_eq!(err.exit_code(), 2);
    }

    #[test]
    fn temp_names_are_recognised() {
        assert!(is_temp_file(Path::new("/x/.nimbus-abc123.tmp")));
        assert!(!is_temp_file(Path::new("/x/stratus_00000.png")));
    }
}
