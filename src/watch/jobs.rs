//! The watch's segmentation jobs: re-run only those whose parameters or mesh changed.

use std::path::Path;

use crate::scene::Scene;
use crate::{Error, Result};

/// What each segmentation job was last run from (a hash of its parameters and its mesh's
/// bytes), so a save re-runs only the jobs whose inputs changed.
#[derive(Debug, Default)]
pub struct JobCache {
    keys: std::collections::HashMap<String, String>,
}

impl JobCache {
    /// Runs the jobs of `scene` whose inputs changed since they last ran; returns (run, unchanged).
    ///
    /// # Errors
    /// The first failing job's error (the others still count as changed next time).
    pub fn run_changed(
        &mut self,
        scene: &Scene,
        out_dir: &Path,
        stale: &dyn Fn() -> bool,
    ) -> Result<(usize, usize)> {
        let base = scene.path.parent().unwrap_or(Path::new("."));
        let (mut run, mut unchanged) = (0, 0);
        for job in &scene.jobs {
            if stale() {
                return Err(Error::Interrupted);
            }
            let params = serde_json::to_string(job).unwrap_or_default();
            let mesh = job
                .mesh_path(base)
                .map(|p| std::fs::read(p).unwrap_or_default())
                .unwrap_or_default();
            let key = crate::output::manifest::sha256_hex(&[params.as_bytes(), &mesh].concat());
            let id = format!("{}|{}", job.mesh, job.tag());
            if self.keys.get(&id) == Some(&key) {
                unchanged += 1;
                continue;
            }
            self.keys.remove(&id);
            crate::pipeline::run_specs(std::slice::from_ref(job), base, out_dir)?;
            self.keys.insert(id, key);
            run += 1;
        }
        Ok((run, unchanged))
    }
}
