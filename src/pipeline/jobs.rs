//! Running segmentation jobs: load the mesh, segment it, write `.seg`, `.ply`, `.png` and
//! `.json` (and the watershed's `.markers.png`). The job schema and its output names are in
//! [`crate::scene::JobSpec`].

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::files::StagedFiles;
use crate::mesh::{Mesh, PlyWriteOptions, Topology, encode_ply, load_mesh, seg_text, synthetic};
use crate::output::{PngCompression, encode_image};
use crate::render::mesh::{MeshScene, MeshStyle, RenderSettings, View, face_colors};
use crate::scene::{Job, JobSpec, MeshSource, MethodName, Scene};
use crate::segment::watershed;
use crate::segment::{Method, SegmentMesh, Segmentation};

/// What a job wrote.
#[derive(Debug, Clone)]
pub struct JobReport {
    /// The output tag.
    pub tag: String,
    /// The files written.
    pub outputs: Vec<PathBuf>,
    /// The number of segments.
    pub segments: usize,
    /// Segmentation time (loading and files excluded).
    pub runtime: Duration,
}

/// Per-segment summary in the JSON output.
#[derive(Debug, Serialize)]
struct SegmentSummary {
    label: u32,
    faces: usize,
    area: f64,
    centroid: [f64; 3],
}

/// The JSON summary.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    mesh: &'a str,
    faces: usize,
    vertices: usize,
    method: &'a str,
    /// Every parameter the method ran with, defaults filled in.
    parameters: serde_json::Value,
    /// The nimbus version that wrote it.
    nimbus_version: &'static str,
    segments: usize,
    runtime_ms: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    watershed: Option<WatershedSummary>,
    per_segment: Vec<SegmentSummary>,
}

#[derive(Debug, Serialize)]
struct WatershedSummary {
    threshold: f64,
    markers: usize,
}

/// Loads a job's mesh.
///
/// # Errors
/// [`crate::Error::Mesh`] when the file cannot be read.
pub fn load_job_mesh(job: &Job) -> crate::Result<Mesh> {
    match job.mesh() {
        MeshSource::Molar => Ok(synthetic::molar(&Default::default())),
        MeshSource::File(p) => Ok(load_mesh(p)?.mesh),
    }
}

/// Checks every job of `scene` against its mesh (loaded, or generated): a `k` above the
/// mesh's face count is an error naming the scene file, line and column, and a measure job's
/// mesh must parse, all found before any frame is rendered (and by `nimbus check`). Returns
/// the segmentation meshes' face counts.
///
/// # Errors
/// The errors of [`load_job_mesh`]; [`crate::Error::Scene`] for a `k` out of range.
pub fn check_jobs(scene: &Scene) -> crate::Result<Vec<usize>> {
    let mut faces = Vec::with_capacity(scene.jobs().len());
    for (i, job) in scene.jobs().iter().enumerate() {
        crate::interrupt::check()?;
        let n = load_job_mesh(job)?.face_count();
        if let Some(k) = job.spec().k.map(|k| k.0).filter(|&k| k > n) {
            let path = scene.path();
            let text = scene
                .source()
                .map_or_else(|| "".into(), |s| s.text().clone());
            let specs: Vec<JobSpec> = scene.jobs().iter().map(|j| j.spec().clone()).collect();
            return Err(crate::scene::job_error(
                path,
                text,
                &specs,
                i,
                "k",
                format!("k = {k} exceeds the {n} faces of mesh {}", job.spec().mesh),
            )
            .into());
        }
        faces.push(n);
    }
    for job in scene.measure_jobs() {
        crate::interrupt::check()?;
        if let MeshSource::File(p) = job.mesh() {
            load_mesh(p)?;
        }
    }
    Ok(faces)
}

/// Runs one job on its already loaded mesh and writes its outputs into `out_dir` (which must
/// exist). The job's mesh file is never overwritten.
///
/// # Errors
/// [`crate::Error::Segment`] for parameters the mesh cannot satisfy, [`crate::Failure::Usage`]
/// when an output would overwrite the input, write errors.
pub fn run_job(job: &Job, mesh: &Mesh, out_dir: &Path) -> crate::Result<JobReport> {
    run_job_with_views(job, mesh, out_dir, &DEFAULT_JOB_VIEWS)
}

/// The views of a job's `.png` unless told otherwise: occlusal and oblique, as the paper's
/// Figure 4.
pub const DEFAULT_JOB_VIEWS: [View; 2] = [View::TOP, View::ISO];

/// [`run_job`] with the views of the `.png` (side by side, 600x600 each).
///
/// # Errors
/// As [`run_job`].
pub fn run_job_with_views(
    job: &Job,
    mesh: &Mesh,
    out_dir: &Path,
    views: &[View],
) -> crate::Result<JobReport> {
    let spec = job.spec();
    let method = job.method();
    let tag = spec.tag();
    let stem = format!("{}.{tag}", spec.mesh_stem());
    let path = |ext: &str| out_dir.join(format!("{stem}.{ext}"));
    let mut outputs = vec![path("seg"), path("ply"), path("png"), path("json")];
    if spec.method == MethodName::Watershed {
        outputs.push(path("markers.png"));
    }
    if let Some(input) = job.mesh_path() {
        let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        let inp = canon(input);
        if let Some(o) = outputs.iter().find(|o| canon(o) == inp) {
            return Err(crate::Error::Base(crate::Failure::Usage(format!(
                "{} would overwrite the input mesh; choose another output directory",
                o.display()
            ))));
        }
    }
    let topology = Topology::new(mesh);
    let sm = SegmentMesh::with_topology(mesh, topology);
    let start = Instant::now();
    let (seg, ws): (Segmentation, Option<watershed::WatershedResult>) = match method {
        Method::Watershed(p) => {
            let r = watershed::segment(&sm, p)?;
            (r.segmentation.clone(), Some(r))
        }
        m => (m.run(&sm)?, None),
    };
    let runtime = start.elapsed();
    // A segmentation the interrupt cut short is never written.
    crate::interrupt::check()?;
    // The outputs describe one segmentation: they replace the previous ones all together, once
    // every one is written, or not at all.
    let mut staged = StagedFiles::default();
    staged.stage_bytes(&outputs[0], seg_text(seg.labels()).as_bytes())?;
    let colors = face_colors(sm.topology(), seg.labels(), None)?;
    staged.stage(&outputs[1], |w| {
        let opts = PlyWriteOptions {
            face_colors: Some(&colors),
            ..Default::default()
        };
        encode_ply(w, mesh, &opts).map_err(|source| crate::Failure::Write {
            path: outputs[1].clone(),
            user_fixable: source.kind() == std::io::ErrorKind::InvalidInput,
            source,
        })
    })?;
    stage_png(
        &mut staged,
        &outputs[2],
        mesh,
        sm.topology(),
        seg.labels(),
        views,
    )?;
    if let Some(w) = &ws {
        let markers = w.face_markers.labels();
        stage_png(
            &mut staged,
            &outputs[4],
            mesh,
            sm.topology(),
            markers,
            views,
        )?;
    }
    let summary = Summary {
        mesh: &spec.mesh,
        faces: mesh.face_count(),
        vertices: mesh.vertex_count(),
        method: spec.method.as_str(),
        parameters: effective_parameters(method, ws.as_ref().map(|w| w.threshold)),
        nimbus_version: env!("CARGO_PKG_VERSION"),
        segments: seg.count(),
        runtime_ms: runtime.as_secs_f64() * 1e3,
        watershed: ws.as_ref().map(|w| WatershedSummary {
            threshold: w.threshold,
            markers: w.markers,
        }),
        per_segment: segment_summaries(&sm, &seg),
    };
    let json = serde_json::to_string_pretty(&summary).expect("summary serializes") + "\n";
    staged.stage_bytes(&outputs[3], json.as_bytes())?;
    crate::interrupt::check()?;
    staged.commit()?;
    Ok(JobReport {
        tag,
        outputs,
        segments: seg.count(),
        runtime,
    })
}

fn segment_summaries(sm: &SegmentMesh<'_>, seg: &Segmentation) -> Vec<SegmentSummary> {
    let mut out: Vec<SegmentSummary> = (0..seg.count() as u32)
        .map(|label| SegmentSummary {
            label,
            faces: 0,
            area: 0.0,
            centroid: [0.0; 3],
        })
        .collect();
    let mut weighted = vec![glam::DVec3::ZERO; seg.count()];
    for (f, &l) in seg.labels().iter().enumerate() {
        let s = &mut out[l as usize];
        s.faces += 1;
        s.area += sm.areas()[f];
        weighted[l as usize] += sm.centroids()[f] * sm.areas()[f];
    }
    for (s, w) in out.iter_mut().zip(weighted) {
        let c = if s.area > 0.0 { w / s.area } else { w };
        s.centroid = c.to_array();
    }
    out
}

/// The parameters a method ran with, every default filled in (the watershed's threshold as
/// the markers used it).
fn effective_parameters(method: &Method, watershed_threshold: Option<f64>) -> serde_json::Value {
    use serde_json::json;
    match method {
        // A job always sets k or a threshold (k defaults on a job), so none is left open.
        Method::BottomUp(p) => json!({"k": p.k, "threshold": p.threshold, "score": p.score,
            "compactness": p.compactness}),
        Method::TopDown(p) => json!({"k": p.k, "distance": p.distance, "seed": p.seed}),
        Method::Watershed(p) => json!({"k": p.k,
            "threshold": watershed_threshold.or(p.threshold), "smoothing": p.smoothing}),
        Method::Lloyd(p) => json!({"k": p.k, "distance": p.distance,
            "iterations": p.iterations, "init": p.init, "centre": p.centre, "seed": p.seed}),
    }
}

/// The views side by side, 600x600 each, staged at `path`.
fn stage_png(
    staged: &mut StagedFiles,
    path: &Path,
    mesh: &Mesh,
    topology: &Topology,
    labels: &[u32],
    views: &[View],
) -> crate::Result<()> {
    let scene = MeshScene::new(
        mesh,
        topology,
        &MeshStyle {
            labels: Some(labels),
            ..Default::default()
        },
    )?;
    let tiles = views.len().max(1) as u32;
    let img = scene.render_views(views, 600 * tiles, 600, &RenderSettings::default());
    Ok(staged.stage(path, |w| {
        encode_image(w, path, &img, PngCompression::Small, &[])
    })?)
}

/// Runs `jobs` (a scene's, whose meshes are resolved against the scene file's folder),
/// writing into `out_dir` (created if missing). Consecutive jobs on the same mesh share one
/// load.
///
/// # Errors
/// The first job's failure (reading its mesh, its parameters, writing).
pub fn run_jobs(jobs: &[Job], out_dir: &Path) -> crate::Result<Vec<JobReport>> {
    run_jobs_with_views(jobs, out_dir, &DEFAULT_JOB_VIEWS)
}

/// [`run_jobs`] with the views of each job's `.png`.
///
/// # Errors
/// As [`run_jobs`].
pub fn run_jobs_with_views(
    jobs: &[Job],
    out_dir: &Path,
    views: &[View],
) -> crate::Result<Vec<JobReport>> {
    if jobs.is_empty() {
        return Ok(Vec::new());
    }
    crate::files::prepare_dir(out_dir)?;
    let mut cache: Option<(&MeshSource, Mesh)> = None;
    let mut reports = Vec::with_capacity(jobs.len());
    for job in jobs {
        if cache.as_ref().is_none_or(|(m, _)| *m != job.mesh()) {
            cache = Some((job.mesh(), load_job_mesh(job)?));
        }
        let (_, mesh) = cache.as_ref().expect("loaded above");
        reports.push(run_job_with_views(job, mesh, out_dir, views)?);
    }
    Ok(reports)
}
