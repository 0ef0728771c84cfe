//! Segmentation jobs: one algorithm run on one mesh, with its outputs. `nimbus segment` runs
//! one; a scene file's `jobs` list runs several (`nimbus render SCENE -o DIR` runs them after
//! the frames).
//!
//! Outputs, in the output directory, named `<mesh-stem>.<tag>` where the tag is the method,
//! then `-<distance>` (top-down, Lloyd), `-plane-fit` (bottom-up with that score), `-k<K>` when
//! k is given, and `-n<N>` for Lloyd (so the paper's N = 1 and N = 4 runs do not collide),
//! followed for Lloyd by `-kmeans++` / `-farthest` for a non-random start and `-snap` for
//! snapped centres; a watershed with smoothing gets `-s<N>` after k:
//!
//! - `.seg`: the labels, one per face per line (canonical: 0..k-1 by first face);
//! - `.ply`: the mesh with per-face colours (`red green blue`);
//! - `.png`: two views side by side (`top` and `iso`), as the paper's Figure 4;
//! - `.json`: a summary (parameters, runtime, per segment: faces, area, centroid);
//! - watershed only, `.markers.png`: the cleaned marker set (the paper's Figure 6).
//!
//! A job's mesh is a file path (relative to the scene file in a scene) or `synthetic:molar`,
//! the generated crown of [`crate::mesh::synthetic::molar`], so bundled scenes need no scans.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::bottom_up::{BottomUpParams, DEFAULT_COMPACTNESS, Score};
use super::lloyd::{Centre, Init, LloydParams};
use super::top_down::TopDownParams;
use super::watershed::{self, WatershedParams};
use super::{Distance, Method, SegmentError, SegmentMesh, Segmentation};
use crate::files::write_atomic;
use crate::mesh::{Mesh, PlyWriteOptions, Topology, load_mesh, synthetic, write_ply, write_seg};
use crate::output::{PngCompression, write_png};
use crate::render::mesh::{MeshScene, MeshStyle, RenderSettings, View, palette};

/// The mesh name that selects the generated molar instead of a file.
pub const SYNTHETIC_MOLAR: &str = "synthetic:molar";

/// The four algorithms, by their command-line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", try_from = "String")]
pub enum MethodName {
    /// Bottom-up merging.
    BottomUp,
    /// Top-down k representatives.
    TopDown,
    /// Curvature watershed.
    Watershed,
    /// Lloyd's k-means.
    Lloyd,
}

impl MethodName {
    /// The command-line name.
    pub fn as_str(self) -> &'static str {
        match self {
            MethodName::BottomUp => "bottom-up",
            MethodName::TopDown => "top-down",
            MethodName::Watershed => "watershed",
            MethodName::Lloyd => "lloyd",
        }
    }
}

impl std::str::FromStr for MethodName {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "bottom-up" => Ok(MethodName::BottomUp),
            "top-down" => Ok(MethodName::TopDown),
            "watershed" => Ok(MethodName::Watershed),
            "lloyd" => Ok(MethodName::Lloyd),
            _ => Err(format!(
                "unknown method {s:?} (expected bottom-up, top-down, watershed or lloyd)"
            )),
        }
    }
}

/// A segment count of at least 1 (checked when a scene file is read).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "u64", into = "u64")]
pub struct SegmentCount(pub usize);

impl TryFrom<u64> for SegmentCount {
    type Error = String;
    fn try_from(v: u64) -> Result<Self, String> {
        if v == 0 || v > u64::from(u32::MAX) {
            Err(format!("k = {v}: a segment count must be at least 1"))
        } else {
            Ok(SegmentCount(v as usize))
        }
    }
}

impl From<SegmentCount> for u64 {
    fn from(k: SegmentCount) -> u64 {
        k.0 as u64
    }
}

/// A finite number (checked when a scene file is read).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Finite(pub f64);

impl TryFrom<f64> for Finite {
    type Error = String;
    fn try_from(v: f64) -> Result<Self, String> {
        if v.is_finite() {
            Ok(Finite(v))
        } else {
            Err(format!("{v} is not a finite number"))
        }
    }
}

impl From<Finite> for f64 {
    fn from(v: Finite) -> f64 {
        v.0
    }
}

/// One segmentation job, as written in a scene file's `jobs` list; the fields are named like
/// `nimbus segment`'s flags.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobSpec {
    /// The mesh file (relative to the scene file), or `synthetic:molar`.
    pub mesh: String,
    /// The algorithm.
    pub method: MethodName,
    /// The number of segments (required by top-down and Lloyd).
    pub k: Option<SegmentCount>,
    /// Distance for top-down and Lloyd (default geometric).
    pub distance: Option<Distance>,
    /// Lloyd refinement rounds N (default 10).
    pub iterations: Option<u32>,
    /// Bottom-up: stop above this score; watershed: the marker threshold on k2·R.
    pub threshold: Option<Finite>,
    /// Random seed (top-down sampling, Lloyd init; default 0).
    pub seed: Option<u64>,
    /// Bottom-up scoring: `normal` (default) or `plane-fit`.
    pub score: Option<Score>,
    /// Watershed: rounds of curvature smoothing.
    pub smoothing: Option<u32>,
    /// Lloyd initialisation: `random` (default), `kmeans++` or `farthest`.
    pub init: Option<Init>,
    /// Lloyd centre update with a graph distance: `inner` (default) or `snap`.
    pub centre: Option<Centre>,
}

impl JobSpec {
    /// A job with only the mesh and method set.
    pub fn new(mesh: impl Into<String>, method: MethodName) -> Self {
        JobSpec {
            mesh: mesh.into(),
            method,
            k: None,
            distance: None,
            iterations: None,
            threshold: None,
            seed: None,
            score: None,
            smoothing: None,
            init: None,
            centre: None,
        }
    }

    /// The algorithm and its parameters; checks which fields apply to the method.
    ///
    /// # Errors
    /// [`SegmentError::Invalid`] for a missing k (top-down, Lloyd) or a field the method does
    /// not use.
    pub fn method(&self) -> Result<Method, SegmentError> {
        let m = self.method.as_str();
        let unused = |field: &str| {
            SegmentError::Invalid(format!("{field} does not apply to the {m} method"))
        };
        let need_k = || {
            self.k
                .map(|k| k.0)
                .ok_or_else(|| SegmentError::Invalid(format!("the {m} method needs k")))
        };
        let k = self.k.map(|k| k.0);
        let seed = self.seed.unwrap_or(0);
        if self.method != MethodName::Lloyd {
            if self.iterations.is_some() {
                return Err(unused("iterations"));
            }
            if self.init.is_some() {
                return Err(unused("init"));
            }
            if self.centre.is_some() {
                return Err(unused("centre"));
            }
        }
        if self.method != MethodName::BottomUp && self.score.is_some() {
            return Err(unused("score"));
        }
        if self.method != MethodName::Watershed && self.smoothing.is_some() {
            return Err(unused("smoothing"));
        }
        if matches!(self.method, MethodName::BottomUp | MethodName::Watershed)
            && self.distance.is_some()
        {
            return Err(unused("distance"));
        }
        if matches!(self.method, MethodName::TopDown | MethodName::Lloyd)
            && self.threshold.is_some()
        {
            return Err(unused("threshold"));
        }
        Ok(match self.method {
            MethodName::BottomUp => Method::BottomUp(BottomUpParams {
                k,
                threshold: self.threshold.map(|t| t.0),
                score: self.score.unwrap_or_default(),
                compactness: DEFAULT_COMPACTNESS,
            }),
            MethodName::TopDown => Method::TopDown(TopDownParams {
                seed,
                ..TopDownParams::new(need_k()?, self.distance.unwrap_or_default())
            }),
            MethodName::Watershed => Method::Watershed(WatershedParams {
                k,
                threshold: self.threshold.map(|t| t.0),
                smoothing: self
                    .smoothing
                    .map_or(WatershedParams::default().smoothing, |s| s as usize),
                ..Default::default()
            }),
            MethodName::Lloyd => Method::Lloyd(LloydParams {
                iterations: self.iterations.unwrap_or(10) as usize,
                init: self.init.unwrap_or_default(),
                centre: self.centre.unwrap_or_default(),
                seed,
                ..LloydParams::new(need_k()?, self.distance.unwrap_or_default())
            }),
        })
    }

    /// The output tag: method, then distance / score, k and N (see the module docs).
    pub fn tag(&self) -> String {
        let mut t = self.method.as_str().to_string();
        if matches!(self.method, MethodName::TopDown | MethodName::Lloyd) {
            t.push('-');
            t.push_str(self.distance.unwrap_or_default().name());
        }
        if self.score == Some(Score::PlaneFit) {
            t.push_str("-plane-fit");
        }
        if let Some(k) = self.k {
            t.push_str(&format!("-k{}", k.0));
        }
        if let Some(n) = self.smoothing.filter(|&n| n > 0) {
            t.push_str(&format!("-s{n}"));
        }
        if self.method == MethodName::Lloyd {
            t.push_str(&format!("-n{}", self.iterations.unwrap_or(10)));
            match self.init {
                Some(Init::PlusPlus) => t.push_str("-kmeans++"),
                Some(Init::Farthest) => t.push_str("-farthest"),
                Some(Init::Random) | None => {}
            }
            if self.centre == Some(Centre::Snap) {
                t.push_str("-snap");
            }
        }
        t
    }

    /// The mesh file this job reads, resolved against `base` (the scene's folder); `None` for
    /// the synthetic molar.
    pub fn mesh_path(&self, base: &Path) -> Option<PathBuf> {
        (self.mesh != SYNTHETIC_MOLAR).then(|| base.join(&self.mesh))
    }

    /// The stem output files are named after.
    pub fn mesh_stem(&self) -> String {
        if self.mesh == SYNTHETIC_MOLAR {
            return "synthetic-molar".into();
        }
        Path::new(&self.mesh)
            .file_stem()
            .map_or_else(|| "mesh".into(), |s| s.to_string_lossy().into_owned())
    }
}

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
    let json = serde_json::to_string_pretty(&summary).expect("summary serializes");
    write_atomic(&outputs[3], |w| {
        w.write_all(json.as_bytes())
            .and_then(|()| w.write_all(b"\n"))
            .map_err(|source| crate::Error::Write {
                path: outputs[3].clone(),
                source,
                user_fixable: false,
            })
    })?;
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

/// Scene files write the choice as a string in both RON and TOML (RON would otherwise want a
/// bare identifier, which cannot hold the `-` of the names).
impl TryFrom<String> for MethodName {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}
