//! Output files: atomic writes (a temporary file in the destination's directory, renamed over
//! the target, so that a reader (an image viewer, a CI job, a resumed render) never sees half a
//! file) and the output directory they go into.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::{Error, Result};

/// Prefix of the temporary files nimbus writes next to its outputs (watchers ignore them).
const TEMP_PREFIX: &str = ".nimbus-";
/// Suffix of the temporary files.
const TEMP_SUFFIX: &str = ".tmp";

/// The temporary files this process is writing, so that the interrupt backstop can remove them
/// before it exits (a process that exits skips destructors).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes every temporary file this process is writing and keeps the list locked, so that no
/// new one is created: for the last moments of a process that exits without unwinding.
pub fn remove_live_temp_files() {
    let guard = live();
    for p in guard.iter() {
        let _ = std::fs::remove_file(p);
    }
    std::mem::forget(guard);
}

/// The process that owns temporary file `path` (its name is `.nimbus-<pid>-XXXXXX.tmp`).
fn temp_owner(path: &Path) -> Option<u32> {
    let name = path.file_name()?.to_str()?;
    let rest = name.strip_prefix(TEMP_PREFIX)?;
    rest.split_once('-')?.0.parse().ok()
}

/// Whether `path` is a nimbus temporary file that is provably abandoned: its owner process no
/// longer runs. Files of running processes (another render writing into the same directory)
/// and files whose owner cannot be told are never stale.
pub fn is_stale_temp_file(path: &Path) -> bool {
    if !is_temp_file(path) {
        return false;
    }
    let Some(pid) = temp_owner(path) else {
        return false;
    };
    let proc = Path::new("/proc");
    pid != std::process::id() && proc.join("self").exists() && !proc.join(pid.to_string()).exists()
}

/// Removes the stale temporary files (see [`is_stale_temp_file`]) in `dir`; returns how many.
pub fn remove_stale_temp_files(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .filter(|e| is_stale_temp_file(&e.path()) && std::fs::remove_file(e.path()).is_ok())
        .count()
}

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
    path: PathBuf,
    tmp: Option<tempfile::NamedTempFile>,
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
        if path.is_dir() {
            return Err(Error::Write {
                path: path.to_path_buf(),
                source: std::io::Error::other("is a directory; nimbus writes a file there"),
                user_fixable: true,
            });
        }
        // Created and listed under one lock: the interrupt backstop sees every temporary file.
        let mut live = live();
        let tmp = tempfile::Builder::new()
            .prefix(&format!("{TEMP_PREFIX}{}-", std::process::id()))
            .suffix(TEMP_SUFFIX)
            .tempfile_in(dir)
            .map_err(|source| Error::Write {
                path: dir.to_path_buf(),
                source,
                user_fixable: true,
            })?;
        live.push(tmp.path().to_path_buf());
        drop(live);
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
            tmp: Some(tmp),
        })
    }

    /// The destination path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file's path, for a child process that writes the content itself.
    pub fn temp_path(&self) -> &Path {
        self.tmp
            .as_ref()
            .expect("an AtomicFile holds its temporary file until commit")
            .path()
    }

    /// The temporary file to write into.
    pub fn file(&mut self) -> &mut std::fs::File {
        self.tmp
            .as_mut()
            .expect("an AtomicFile holds its temporary file until commit")
            .as_file_mut()
    }

    /// Flushes and renames the temporary file over the destination.
    ///
    /// # Errors
    /// [`Error::Write`] when the flush or the rename fails.
    pub fn commit(mut self) -> Result<()> {
        let path = self.path.clone();
        self.file().flush().map_err(|source| Error::Write {
            path: path.clone(),
            source,
            user_fixable: false,
        })?;
        let Some(tmp) = self.tmp.take() else {
            return Ok(());
        };
        let mut live = live();
        let tmp_path = tmp.path().to_path_buf();
        live.retain(|p| *p != tmp_path);
        let user_fixable = path.is_dir();
        tmp.persist(&path).map_err(|e| Error::Write {
            path,
            source: e.error,
            user_fixable,
        })?;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(tmp) = self.tmp.take() {
            let mut live = live();
            let tmp_path = tmp.path().to_path_buf();
            live.retain(|p| *p != tmp_path);
            drop(tmp);
        }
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
    filled(path, fill)?.commit()
}

/// A temporary file beside `path` holding what `fill` wrote, flushed, not yet renamed.
fn filled<F>(path: &Path, fill: F) -> Result<AtomicFile>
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
    Ok(file)
}

/// Outputs that belong together (a segmentation's labels, coloured mesh, picture and summary):
/// each is written whole into its own temporary file by [`StagedFiles::stage`], and only
/// [`StagedFiles::commit`], once every one is complete, renames them over their destinations,
/// one right after the other. A failure or an interrupt before the commit leaves every
/// destination as it was (dropping the set removes its temporary files), so a set is never
/// half new and half old.
#[derive(Debug, Default)]
pub struct StagedFiles {
    files: Vec<AtomicFile>,
}

impl StagedFiles {
    /// Writes `path`'s content (with `fill`) into a temporary file, kept until the commit.
    ///
    /// # Errors
    /// As [`write_atomic`]; the outputs staged so far stay uncommitted.
    pub fn stage<F>(&mut self, path: &Path, fill: F) -> Result<()>
    where
        F: FnOnce(&mut dyn Write) -> Result<()>,
    {
        self.files.push(filled(path, fill)?);
        Ok(())
    }

    /// [`StagedFiles::stage`] of bytes already in memory.
    ///
    /// # Errors
    /// As [`StagedFiles::stage`].
    pub fn stage_bytes(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        self.stage(path, |w| {
            w.write_all(bytes).map_err(|source| Error::Write {
                path: path.to_path_buf(),
                source,
                user_fixable: false,
            })
        })
    }

    /// Renames every staged file over its destination, in the order they were staged.
    ///
    /// # Errors
    /// [`Error::Write`] when a rename fails (the ones before it are done).
    pub fn commit(self) -> Result<()> {
        self.files.into_iter().try_for_each(AtomicFile::commit)
    }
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

/// The largest scene file nimbus reads.
pub const MAX_SCENE_BYTES: u64 = 64 << 20;
/// The largest mesh file nimbus reads.
pub const MAX_MESH_BYTES: u64 = 4 << 30;
/// The largest label (`.seg`) or manifest file nimbus reads.
pub const MAX_TABLE_BYTES: u64 = 1 << 30;

/// Reads an input file whole, refusing what cannot be a file of nimbus's: after following
/// symlinks it must be a regular file (a directory, a FIFO, a device such as `/dev/zero` or a
/// socket is refused without blocking) of at most `limit` bytes (`what` names the kind in the
/// message). The one reader of scenes, meshes, label files and manifests.
///
/// # Errors
/// The OS error, or an error of kind `IsADirectory`, `InvalidInput` (not a regular file) or
/// `FileTooLarge` with a message saying what is wrong.
pub fn read_input(path: &Path, limit: u64, what: &str) -> std::io::Result<Vec<u8>> {
    use std::io::{Error as IoError, ErrorKind, Read};
    let refuse = |meta: &std::fs::Metadata| -> std::io::Result<()> {
        if meta.is_dir() {
            return Err(IoError::new(ErrorKind::IsADirectory, "Is a directory"));
        }
        if !meta.is_file() {
            return Err(IoError::new(
                ErrorKind::InvalidInput,
                format!(
                    "is not a regular file (a FIFO, a device or a socket): a {what} must be a file"
                ),
            ));
        }
        if meta.len() > limit {
            return Err(IoError::new(
                ErrorKind::FileTooLarge,
                format!(
                    "is {}, over the {} nimbus reads for a {what}",
                    human_size(meta.len()),
                    human_size(limit)
                ),
            ));
        }
        Ok(())
    };
    refuse(&std::fs::metadata(path)?)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        // Opening a FIFO that replaced the file since the check must not block.
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    refuse(&meta)?;
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    // The file may grow while it is read: never past the limit.
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(IoError::new(
            ErrorKind::FileTooLarge,
            format!(
                "grew past the {} nimbus reads for a {what}",
                human_size(limit)
            ),
        ));
    }
    Ok(bytes)
}

/// Reads a text input (see [`read_input`]).
///
/// # Errors
/// As [`read_input`], and `InvalidData` when the file is not UTF-8.
pub fn read_input_text(path: &Path, limit: u64, what: &str) -> std::io::Result<String> {
    String::from_utf8(read_input(path, limit, what)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "is not UTF-8 text (byte offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

fn human_size(b: u64) -> String {
    match b {
        b if b >= 1 << 30 => format!("{:.1} GiB", b as f64 / f64::from(1u32 << 30)),
        b if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / f64::from(1u32 << 20)),
        b => format!("{b} bytes"),
    }
}

/// Checks that `path` can be written (its directory exists and takes a new file, and `path` is
/// not a directory) by creating and removing a temporary file beside it: for outputs written
/// only after a long render, so a bad path fails before the work.
///
/// # Errors
/// As [`AtomicFile::create`].
pub fn check_writable(path: &Path) -> Result<()> {
    AtomicFile::create(path).map(drop)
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
        assert_eq!(temp_owner(Path::new("/x/.nimbus-42-abc123.tmp")), Some(42));
        assert_eq!(temp_owner(Path::new("/x/.nimbus-abc123.tmp")), None);
        assert!(!is_temp_file(Path::new("/x/stratus_00000.png")));
    }
}
