//! Running segmentation jobs: load the mesh, segment it, write `.seg`, `.ply`, `.png` and
//! `.json` (and the watershed's `.markers.png`). The job schema and its output names are in
//! [`crate::scene::job`].

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::files::write_file_atomic;
use crate::mesh::{Mesh, PlyWriteOptions, Topology, load_mesh, synthetic, write_ply, write_seg};
use crate::output::{PngCompression, write_png};
use crate::render::mesh::{MeshScene, MeshStyle, RenderSettings, View, palette};
use crate::scene::{JobSpec, MethodName};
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
    parameters: &'a JobSpec,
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
pub fn load_job_mesh(spec: &JobSpec, base: &Path) -> crate::Result<Mesh> {
    match spec.mesh_path(base) {
        None => Ok(synthetic::molar(&Default::default())),
        Some(p) => Ok(load_mesh(&p)?.mesh),
    }
}

/// Runs one job on an already loaded mesh and writes its outputs into `out_dir` (which must
/// exist). `input` is the mesh file, never overwritten.
///
/// # Errors
/// [`crate::Error::Segment`] for parameters the mesh cannot satisfy, [`crate::Error::Usage`]
/// when an output would overwrite the input, write errors.
pub fn run_job(
    spec: &JobSpec,
    mesh: &Mesh,
    input: Option<&Path>,
    out_dir: &Path,
) -> crate::Result<JobReport> {
    let method = spec.method()?;
    let tag = spec.tag();
    let stem = format!("{}.{tag}", spec.mesh_stem());
    let path = |ext: &str| out_dir.join(format!("{stem}.{ext}"));
    let mut outputs = vec![path("seg"), path("ply"), path("png"), path("json")];
    if spec.method == MethodName::Watershed {
        outputs.push(path("markers.png"));
    }
    if let Some(input) = input {
        let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        let inp = canon(input);
        if let Some(o) = outputs.iter().find(|o| canon(o) == inp) {
            return Err(crate::Error::Usage(format!(
                "{} would overwrite the input mesh; choose another output directory",
                o.display()
            )));
        }
    }
    let topology = Topology::new(mesh);
    let sm = SegmentMesh::with_topology(mesh, topology);
    let start = Instant::now();
    let (seg, ws): (Segmentation, Option<watershed::WatershedResult>) = match &method {
        Method::Watershed(p) => {
            let r = watershed::segment(&sm, p)?;
            (r.segmentation.clone(), Some(r))
        }
        m => (m.run(&sm)?, None),
    };
    let runtime = start.elapsed();
    write_seg(&outputs[0], &seg.labels)?;
    let colors = face_colors(sm.topology(), &seg.labels);
    write_ply(
        &outputs[1],
        mesh,
        &PlyWriteOptions {
            face_colors: Some(&colors),
            ..Default::default()
        },
    )?;
    render_png(&outputs[2], mesh, sm.topology(), &seg.labels)?;
    if let Some(w) = &ws {
        render_png(&outputs[4], mesh, sm.topology(), &w.face_markers.labels)?;
    }
    let summary = Summary {
        mesh: &spec.mesh,
        faces: mesh.face_count(),
        vertices: mesh.vertex_count(),
        method: spec.method.as_str(),
        parameters: spec,
        segments: seg.count,
        runtime_ms: runtime.as_secs_f64() * 1e3,
        watershed: ws.as_ref().map(|w| WatershedSummary {
            threshold: w.threshold,
            markers: w.markers,
        }),
        per_segment: segment_summaries(&sm, &seg),
    };
    let json = serde_json::to_string_pretty(&summary).expect("summary serializes") + "\n";
    write_file_atomic(&outputs[3], json.as_bytes())?;
    Ok(JobReport {
        tag,
        outputs,
        segments: seg.count,
        runtime,
    })
}

fn segment_summaries(sm: &SegmentMesh<'_>, seg: &Segmentation) -> Vec<SegmentSummary> {
    let mut out: Vec<SegmentSummary> = (0..seg.count as u32)
        .map(|label| SegmentSummary {
            label,
            faces: 0,
            area: 0.0,
            centroid: [0.0; 3],
        })
        .collect();
    let mut weighted = vec![glam::DVec3::ZERO; seg.count];
    for (f, &l) in seg.labels.iter().enumerate() {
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

/// Per-face colours matching the PNG (adjacent segments differ).
fn face_colors(topology: &Topology, labels: &[u32]) -> Vec<[u8; 3]> {
    let coloring = palette::segment_coloring(topology, labels, 12);
    labels
        .iter()
        .map(|&l| palette::qualitative(coloring[l as usize]).map(|c| (c * 255.0).round() as u8))
        .collect()
}

/// Two views side by side: the occlusal view and an oblique one.
fn render_png(path: &Path, mesh: &Mesh, topology: &Topology, labels: &[u32]) -> crate::Result<()> {
    let scene = MeshScene::new(
        mesh,
        topology,
        &MeshStyle {
            labels: Some(labels),
            ..Default::default()
        },
    )?;
    let img = scene.render_views(
        &[View::TOP, View::ISO],
        1200,
        600,
        &RenderSettings::default(),
    );
    write_png(
        path,
        &img.pixels,
        img.width,
        img.height,
        3,
        PngCompression::Small,
    )
}

/// Runs every job of `scene`, meshes resolved against the scene file's folder, writing into
/// `out_dir` (created if missing). Jobs on the same mesh share one load.
///
/// # Errors
/// The first job's failure (reading its mesh, its parameters, writing).
pub fn run_jobs(scene: &crate::scene::Scene, out_dir: &Path) -> crate::Result<Vec<JobReport>> {
    let base = scene.path.parent().unwrap_or(Path::new("."));
    run_specs(&scene.jobs, base, out_dir)
}

/// [`run_jobs`] for a list of job specs.
///
/// # Errors
/// As [`run_jobs`].
pub fn run_specs(jobs: &[JobSpec], base: &Path, out_dir: &Path) -> crate::Result<Vec<JobReport>> {
    if jobs.is_empty() {
        return Ok(Vec::new());
    }
    crate::files::prepare_dir(out_dir)?;
    let mut cache: Option<(String, Mesh)> = None;
    let mut reports = Vec::with_capacity(jobs.len());
    for job in jobs {
        if cache.as_ref().is_none_or(|(m, _)| *m != job.mesh) {
            cache = Some((job.mesh.clone(), load_job_mesh(job, base)?));
        }
        let (_, mesh) = cache.as_ref().expect("loaded above");
        let input = job.mesh_path(base);
        reports.push(run_job(job, mesh, input.as_deref(), out_dir)?);
    }
    Ok(reports)
}
