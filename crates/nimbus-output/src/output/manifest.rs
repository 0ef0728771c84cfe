//! Render manifests: which frames of an output directory are complete for which scene content
//! and settings, so a killed render can resume where it stopped (`render --resume`).
//!
//! `DIR/<scene-stem>.manifest.json` maps each frame file to the key of what it was rendered
//! from (a SHA-256 of the scene text, the resolved settings and the frame index) and the
//! SHA-256 of the file's bytes. A frame is skipped on resume only when its key matches and the
//! file on disk still hashes to the recorded value.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use nimbus_base::Result;

/// One completed frame.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct FrameRecord {
    /// Hash of what the frame was rendered from.
    key: String,
    /// Hash of the frame file's bytes.
    sha256: String,
}

/// The manifest of one output directory and scene.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Format version.
    version: u32,
    /// Completed frames by file name.
    frames: BTreeMap<String, FrameRecord>,
    /// The scene's frame rate (for `nimbus assemble`); absent in manifests of older versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fps: Option<f64>,
    /// The frames the render was asked for, `start..end` before any shard split: what
    /// `assemble` needs to tell a complete set of frames from the part of it one shard wrote.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    selection: Option<(usize, usize)>,
}

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

impl Manifest {
    /// The manifest's path for a scene stem (and shard, so concurrent shards sharing a directory
    /// never write the same manifest).
    pub fn path(dir: &Path, stem: &str, shard: Option<(usize, usize)>) -> PathBuf {
        match shard {
            Some((i, n)) => dir.join(format!("{stem}.shard-{i}-of-{n}.manifest.json")),
            None => dir.join(format!("{stem}.manifest.json")),
        }
    }

    /// Reads a manifest; a missing or unreadable one is empty (every frame gets rendered).
    pub fn load(path: &Path) -> Manifest {
        nimbus_base::files::read_input(path, nimbus_base::files::MAX_TABLE_BYTES, "manifest")
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .unwrap_or(Manifest {
                version: 1,
                frames: BTreeMap::new(),
                fps: None,
                selection: None,
            })
    }

    /// The manifests of `stem` in `dir` (the whole run's and each shard's), by file name: the
    /// whole run's first.
    fn own_manifests(dir: &Path, stem: &str) -> Vec<(String, Manifest)> {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Vec::new();
        };
        let mut found: Vec<(String, Manifest)> = entries
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                let rest = name.strip_prefix(stem)?.strip_suffix(".manifest.json")?;
                let own = rest.is_empty()
                    || rest.strip_prefix(".shard-").is_some_and(|r| {
                        r.bytes()
                            .all(|b| b.is_ascii_digit() || b == b'-' || b.is_ascii_lowercase())
                    });
                own.then(|| (name, Manifest::load(&e.path())))
            })
            .collect();
        // "<stem>.manifest.json" sorts before "<stem>.shard-...".
        found.sort_by(|a, b| a.0.cmp(&b.0));
        found
    }

    /// The frame rate recorded by the manifests of `stem` in `dir` (whole run or shards).
    pub fn recorded_fps(dir: &Path, stem: &str) -> Option<f64> {
        Manifest::own_manifests(dir, stem)
            .into_iter()
            .find_map(|(_, m)| m.fps)
    }

    /// The selections recorded by the manifests of `stem` in `dir` (one per shard), with the
    /// manifest's file name.
    pub fn selections(dir: &Path, stem: &str) -> Vec<(String, (usize, usize))> {
        Manifest::own_manifests(dir, stem)
            .into_iter()
            .filter_map(|(name, m)| Some((name, m.selection?)))
            .collect()
    }

    /// Records the scene's frame rate (for `nimbus assemble`).
    pub fn set_fps(&mut self, fps: f64) {
        self.fps = Some(fps);
    }

    /// Records the frames the render was asked for, `start..end` before any shard split.
    pub fn set_selection(&mut self, start: usize, end: usize) {
        self.selection = Some((start, end));
    }

    /// Whether `file` in `dir` is complete for `key`.
    pub fn is_complete(&self, dir: &Path, file: &str, key: &str) -> bool {
        self.frames.get(file).is_some_and(|r| {
            r.key == key
                && nimbus_base::files::read_input(&dir.join(file), u64::MAX, "frame")
                    .is_ok_and(|bytes| sha256_hex(&bytes) == r.sha256)
        })
    }

    /// Records a completed frame.
    pub fn record(&mut self, file: &str, key: String, bytes_sha256: String) {
        self.version = 1;
        self.frames.insert(
            file.to_string(),
            FrameRecord {
                key,
                sha256: bytes_sha256,
            },
        );
    }

    /// Writes the manifest atomically.
    ///
    /// # Errors
    /// As [`nimbus_base::files::write_atomic`].
    pub fn save(&self, path: &Path) -> Result<()> {
        nimbus_base::files::write_atomic(path, |w| {
            serde_json::to_writer_pretty(&mut *w, self).map_err(|e| nimbus_base::Error::Encode {
                path: path.to_path_buf(),
                message: e.to_string(),
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_matches_a_known_vector() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn complete_only_when_key_and_bytes_match() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.png"), b"frame").unwrap();
        let mut m = Manifest::default();
        m.record("a.png", "k1".into(), sha256_hex(b"frame"));
        let path = Manifest::path(dir.path(), "a", None);
        m.save(&path).unwrap();
        let m = Manifest::load(&path);
        assert!(m.is_complete(dir.path(), "a.png", "k1"));
        assert!(!m.is_complete(dir.path(), "a.png", "k2"));
        std::fs::write(dir.path().join("a.png"), b"fram").unwrap();
        assert!(!m.is_complete(dir.path(), "a.png", "k1"));
        assert!(
            Manifest::load(&dir.path().join("missing.json"))
                .frames
                .is_empty()
        );
    }
}
