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
//! the generated crown of [`nimbus_mesh::mesh::synthetic::molar`], so bundled scenes need no scans.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use nimbus_mesh::segment::bottom_up::{BottomUpParams, DEFAULT_COMPACTNESS, Score};
use nimbus_mesh::segment::lloyd::{Centre, Init, LloydParams};
use nimbus_mesh::segment::top_down::TopDownParams;
use nimbus_mesh::segment::watershed::WatershedParams;
use nimbus_mesh::segment::{Distance, Method, SegmentError};

/// The mesh name that selects the generated molar instead of a file.
pub const SYNTHETIC_MOLAR: &str = "synthetic:molar";

nimbus_base::names::named_enum!(
    /// The four algorithms, by their command-line names.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum MethodName("method") {
        /// Bottom-up merging.
        BottomUp = "bottom-up",
        /// Top-down k representatives.
        TopDown = "top-down",
        /// Curvature watershed.
        Watershed = "watershed",
        /// Lloyd's k-means.
        Lloyd = "lloyd",
    }
);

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

/// Bottom-up's segment count when a job gives neither `k` nor `threshold`.
pub const DEFAULT_BOTTOM_UP_K: usize = 10;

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
        let max = nimbus_mesh::segment::watershed::MAX_SMOOTHING;
        if let Some(n) = self.smoothing.filter(|&n| n > max) {
            return Err(SegmentError::Invalid(format!(
                "smoothing = {n} rounds is over the limit of {max}: each round \
                 averages over neighbours, so by then the curvature is flat"
            )));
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
                // Without k or a threshold, k segments: no single threshold suits a tooth (on
                // the generated molar 0.05 leaves one segment and 0.02 already 73).
                k: k.or(self.threshold.is_none().then_some(DEFAULT_BOTTOM_UP_K)),
                threshold: self.threshold.map(|t| t.0),
                score: self.bottom_up_score(),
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

    /// The score bottom-up merges by: as given, else the paper's normal score when a threshold
    /// stops the merging (the paper's algorithm), and Garland's plane-fit cost when it stops at
    /// k segments: single linkage on the normal score, stopped at k, leaves one giant segment
    /// and k - 1 slivers on any smooth surface (9,978 of a tooth's 9,999 faces in one).
    pub fn bottom_up_score(&self) -> Score {
        self.score.unwrap_or(if self.threshold.is_some() {
            Score::Normal
        } else {
            Score::PlaneFit
        })
    }

    /// The output tag: method, then distance / score, k and N (see the module docs).
    pub fn tag(&self) -> String {
        let mut t = self.method.as_str().to_string();
        if matches!(self.method, MethodName::TopDown | MethodName::Lloyd) {
            t.push('-');
            t.push_str(self.distance.unwrap_or_default().as_str());
        }
        if self.method == MethodName::BottomUp && self.bottom_up_score() == Score::PlaneFit {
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

    /// Checks the job (which fields apply to its method, the method's parameter ranges) and
    /// resolves its mesh against `base` (the scene's folder).
    ///
    /// # Errors
    /// As [`JobSpec::method`] and [`Method::validate`].
    pub fn resolve(self, base: &Path) -> Result<Job, SegmentError> {
        let method = self.method()?;
        method.validate()?;
        let mesh = MeshSource::resolve(&self.mesh, base);
        Ok(Job {
            spec: self,
            method,
            mesh,
        })
    }

    /// The stem output files are named after.
    pub fn mesh_stem(&self) -> String {
        mesh_stem(&self.mesh)
    }
}

/// Where a job's mesh comes from.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum MeshSource {
    /// The generated crown of [`nimbus_mesh::mesh::synthetic::molar`].
    Molar,
    /// A mesh file (resolved against the scene's folder).
    File(PathBuf),
}

impl MeshSource {
    /// The source a job's `mesh` field names, a file resolved against `base`.
    pub fn resolve(mesh: &str, base: &Path) -> MeshSource {
        if mesh == SYNTHETIC_MOLAR {
            MeshSource::Molar
        } else {
            MeshSource::File(base.join(mesh))
        }
    }

    /// The mesh file, `None` for the synthetic molar.
    pub fn path(&self) -> Option<&Path> {
        match self {
            MeshSource::Molar => None,
            MeshSource::File(p) => Some(p),
        }
    }
}

/// The stem output files of a job on `mesh` (its `mesh` field) are named after.
pub(crate) fn mesh_stem(mesh: &str) -> String {
    if mesh == SYNTHETIC_MOLAR {
        return "synthetic-molar".into();
    }
    Path::new(mesh)
        .file_stem()
        .map_or_else(|| "mesh".into(), |s| s.to_string_lossy().into_owned())
}

/// A checked job: its spec as written, the method built from it, and its mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    spec: JobSpec,
    method: Method,
    mesh: MeshSource,
}

impl Job {
    /// The job as written.
    pub fn spec(&self) -> &JobSpec {
        &self.spec
    }

    /// The algorithm with its parameters.
    pub fn method(&self) -> &Method {
        &self.method
    }

    /// The mesh it reads.
    pub fn mesh(&self) -> &MeshSource {
        &self.mesh
    }

    /// The mesh file, `None` for the synthetic molar.
    pub fn mesh_path(&self) -> Option<&Path> {
        self.mesh.path()
    }

    /// The output tag (see the module docs).
    pub fn tag(&self) -> String {
        self.spec.tag()
    }
}
