//! The watch's segmentation jobs: re-run only those whose parameters or mesh changed.

use std::path::{Path, PathBuf};

use crate::scene::Scene;
use crate::{Error, Result};

/// What each segmentation job was last run from (a hash of its parameters and its mesh's
/// bytes), so a save re-runs only the jobs whose inputs changed.
#[derive(Debug, Default)]
pub struct JobCache {
    keys: std::collections::HashMap<String, String>,
    /// The picture each job wrote when it last ran.
    images: std::collections::HashMap<String, PathBuf>,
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
        let (mut run, mut unchanged) = (0, 0);
        for job in scene.jobs() {
            if stale() {
                return Err(Error::Base(crate::Failure::Interrupted));
            }
            let params = serde_json::to_string(job.spec()).unwrap_or_default();
            let key = input_key(&params, job.mesh_path());
            let id = job_id(job);
            if self.keys.get(&id) == Some(&key) {
                unchanged += 1;
                continue;
            }
            self.keys.remove(&id);
            let reports = crate::pipeline::run_jobs(std::slice::from_ref(job), out_dir)?;
            let mut outputs = reports.iter().flat_map(|r| &r.outputs);
            if let Some(png) = outputs.find(|p| p.extension().is_some_and(|e| e == "png")) {
                self.images.insert(id.clone(), png.clone());
            }
            self.keys.insert(id, key);
            run += 1;
        }
        for job in scene.measure_jobs() {
            if stale() {
                return Err(Error::Base(crate::Failure::Interrupted));
            }
            let key = input_key(&format!("{:?}", job.spec()), job.mesh_path());
            let id = format!("{}|measure", job.spec().mesh);
            if self.keys.get(&id) == Some(&key) {
                unchanged += 1;
                continue;
            }
            self.keys.remove(&id);
            crate::pipeline::measure::run_measure_jobs(std::slice::from_ref(job), out_dir)?;
            self.keys.insert(id, key);
            run += 1;
        }
        Ok((run, unchanged))
    }

    /// The pictures of `scene`'s jobs, as they were last written.
    pub fn images(&self, scene: &Scene) -> Vec<PathBuf> {
        let images = scene
            .jobs()
            .iter()
            .filter_map(|j| self.images.get(&job_id(j)));
        images.cloned().collect()
    }
}

/// A job's identity across saves: its mesh and its output tag.
fn job_id(job: &crate::scene::Job) -> String {
    format!("{}|{}", job.spec().mesh, job.tag())
}

/// A hash of a job's parameters and its mesh file's bytes.
fn input_key(params: &str, mesh: Option<&Path>) -> String {
    let bytes = mesh
        .map(|p| crate::files::read_input(p, u64::MAX, "mesh").unwrap_or_default())
        .unwrap_or_default();
    crate::output::sha256_hex(&[params.as_bytes(), &bytes].concat())
}
