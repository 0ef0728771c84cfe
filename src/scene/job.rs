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

use serde::{Deserialize, Serialize};

use crate::segment::bottom_up::{BottomUpParams, DEFAULT_COMPACTNESS, Score};
use crate::segment::lloyd::{Centre, Init, LloydParams};
use crate::segment::top_down::TopDownParams;
use crate::segment::watershed::WatershedParams;
use crate::segment::{Distance, Method, SegmentError};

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

/// Scene files write the choice as a string in both RON and TOML (RON would otherwise want a
/// bare identifier, which cannot hold the `-` of the names).
impl TryFrom<String> for MethodName {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}
