//! Measure jobs: molaR's dental topography measures on one mesh, written as
//! `DIR/<mesh-stem>.measure.json` (the row `nimbus measure --json` prints). In a scene's
//! `jobs` list a measure job has `measure = ["dne", "opc", ...]` instead of `method`, and
//! fields named like `nimbus measure`'s flags:
//!
//! ```toml
//! [[jobs]]
//! mesh = "molar.ply"
//! measure = ["dne", "rfi", "opc"]
//! alpha = 0.08
//! boundary_discard = "leg"
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::job::{Finite, JobSpec, MeshSource, MethodName, SegmentCount};
use nimbus_base::names::UnknownName;
use nimbus_mesh::measure::{
    BoundaryDiscard, Fixes, MeasureError, MeasureName, OutlierScope, Params, PatchRule,
};
use nimbus_mesh::segment::Distance;
use nimbus_mesh::segment::bottom_up::Score;
use nimbus_mesh::segment::lloyd::{Centre, Init};

/// Why a measure job's fields cannot be used; the message starts with the field's name.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeasureJobError {
    /// `boundary_discard` or `oex` names no choice.
    #[error("{field} {source}")]
    UnknownName {
        /// The field, as written in the scene.
        field: &'static str,
        /// The name and the choices.
        source: UnknownName,
    },
    /// `fix` names an unknown fix.
    #[error("fix {0}")]
    Fix(#[source] MeasureError),
    /// A parameter is out of range (its message names it as the command line does).
    #[error("{0}")]
    Params(#[from] MeasureError),
}

impl MeasureJobError {
    /// The field the error is about, for pointing at it in the scene; `None` for an error
    /// that is not about one field. A parameter out of range is named in the command line's
    /// spelling (`min-area`, `step-size`), as its message names it.
    pub fn field(&self) -> Option<&'static str> {
        match self {
            MeasureJobError::UnknownName { field, .. } => Some(field),
            MeasureJobError::Fix(_) => Some("fix"),
            MeasureJobError::Params(e) => e.parameter(),
        }
    }
}

/// One measure job as written in a scene file.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct MeasureJobSpec {
    /// The mesh file (relative to the scene file), or `synthetic:molar`.
    pub mesh: String,
    /// The measures to compute (empty: all six).
    pub measure: Vec<MeasureName>,
    // An absent field takes `Params::default()`'s value (see `params`), so no default is
    // repeated here.
    /// DNE: percentage of outliers dropped.
    pub outliers: Option<Finite>,
    /// DNE: kappa threshold.
    pub kappa: Option<Finite>,
    /// DNE and ARC: `vertex`, `leg` or `none`.
    pub boundary_discard: Option<String>,
    /// DNE: `c` or `s`.
    pub oex: Option<String>,
    /// RFI: α.
    pub alpha: Option<Finite>,
    /// OPC: minimum faces per patch.
    pub min_faces: Option<u32>,
    /// OPC: minimum patch area as a fraction of the total.
    pub min_area: Option<Finite>,
    /// OPC: rotation in degrees.
    pub rotation: Option<Finite>,
    /// OPCR: rotations.
    pub steps: Option<u32>,
    /// OPCR: degrees between rotations.
    pub step_size: Option<Finite>,
    /// Corrected quirks: `size`, `kappa`, `lone-normal`, `slope` or `all`.
    pub fix: Vec<String>,
}

impl MeasureJobSpec {
    /// The measure parameters, molaR's defaults ([`Params::default`]) where a field is absent.
    ///
    /// # Errors
    /// A [`MeasureJobError`] naming the field that is unknown or out of range.
    pub fn params(&self) -> Result<Params, MeasureJobError> {
        let d = Params::default();
        let unknown = |field| move |source| MeasureJobError::UnknownName { field, source };
        let boundary = self
            .boundary_discard
            .as_deref()
            .map_or(Ok(d.boundary), str::parse::<BoundaryDiscard>)
            .map_err(unknown("boundary_discard"))?;
        let scope = self
            .oex
            .as_deref()
            .map_or(Ok(d.scope), str::parse::<OutlierScope>)
            .map_err(unknown("oex"))?;
        let fixes = Fixes::named(&self.fix).map_err(MeasureJobError::Fix)?;
        let or = |v: Option<Finite>, default: f64| v.map_or(default, |f| f.0);
        let params = Params {
            outliers: or(self.outliers, d.outliers),
            kappa: or(self.kappa, d.kappa),
            boundary,
            scope,
            alpha: or(self.alpha, d.alpha),
            patches: PatchRule {
                min_faces: self.min_faces.map_or(d.patches.min_faces, |m| m as usize),
                min_area: or(self.min_area, d.patches.min_area),
            },
            rotation: or(self.rotation, d.rotation),
            steps: self.steps.unwrap_or(d.steps),
            step_size: or(self.step_size, d.step_size),
            arc_range: d.arc_range,
            fixes,
        };
        params.validate()?;
        Ok(params)
    }

    /// Checks the parameters and resolves the mesh against `base` (the scene's folder).
    ///
    /// # Errors
    /// As [`MeasureJobSpec::params`].
    pub fn resolve(self, base: &Path) -> Result<MeasureJob, MeasureJobError> {
        let params = self.params()?;
        let which = if self.measure.is_empty() {
            MeasureName::ALL.to_vec()
        } else {
            MeasureName::ALL
                .into_iter()
                .filter(|m| self.measure.contains(m))
                .collect()
        };
        let mesh = MeshSource::resolve(&self.mesh, base);
        Ok(MeasureJob {
            spec: self,
            params,
            which,
            mesh,
        })
    }
}

/// A checked measure job.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureJob {
    spec: MeasureJobSpec,
    params: Params,
    which: Vec<MeasureName>,
    mesh: MeshSource,
}

impl MeasureJob {
    /// The job as written.
    pub fn spec(&self) -> &MeasureJobSpec {
        &self.spec
    }

    /// The measure parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The measures, in their JSON order.
    pub fn which(&self) -> &[MeasureName] {
        &self.which
    }

    /// The mesh it reads.
    pub fn mesh(&self) -> &MeshSource {
        &self.mesh
    }

    /// The mesh file, `None` for the synthetic molar.
    pub fn mesh_path(&self) -> Option<&Path> {
        self.mesh.path()
    }

    /// The stem of the output file name.
    pub fn mesh_stem(&self) -> String {
        super::job::mesh_stem(&self.spec.mesh)
    }
}

/// An entry of a scene's `jobs` list: a segmentation (with `method`) or a measure job (with
/// `measure`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawJob")]
pub enum JobEntry {
    /// A segmentation job.
    Segment(JobSpec),
    /// A measure job.
    Measure(MeasureJobSpec),
}

/// Every field either kind of job may have, so one unknown-field check covers both.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJob {
    mesh: String,
    method: Option<MethodName>,
    measure: Option<Vec<MeasureName>>,
    k: Option<SegmentCount>,
    distance: Option<Distance>,
    iterations: Option<u32>,
    threshold: Option<Finite>,
    seed: Option<u64>,
    score: Option<Score>,
    smoothing: Option<u32>,
    init: Option<Init>,
    centre: Option<Centre>,
    outliers: Option<Finite>,
    kappa: Option<Finite>,
    boundary_discard: Option<String>,
    oex: Option<String>,
    alpha: Option<Finite>,
    min_faces: Option<u32>,
    min_area: Option<Finite>,
    rotation: Option<Finite>,
    steps: Option<u32>,
    step_size: Option<Finite>,
    #[serde(default)]
    fix: Vec<String>,
}

impl TryFrom<RawJob> for JobEntry {
    type Error = String;
    fn try_from(r: RawJob) -> Result<Self, String> {
        let segment_fields = [
            ("k", r.k.is_some()),
            ("distance", r.distance.is_some()),
            ("iterations", r.iterations.is_some()),
            ("threshold", r.threshold.is_some()),
            ("seed", r.seed.is_some()),
            ("score", r.score.is_some()),
            ("smoothing", r.smoothing.is_some()),
            ("init", r.init.is_some()),
            ("centre", r.centre.is_some()),
        ];
        let measure_fields = [
            ("outliers", r.outliers.is_some()),
            ("kappa", r.kappa.is_some()),
            ("boundary_discard", r.boundary_discard.is_some()),
            ("oex", r.oex.is_some()),
            ("alpha", r.alpha.is_some()),
            ("min_faces", r.min_faces.is_some()),
            ("min_area", r.min_area.is_some()),
            ("rotation", r.rotation.is_some()),
            ("steps", r.steps.is_some()),
            ("step_size", r.step_size.is_some()),
            ("fix", !r.fix.is_empty()),
        ];
        let stray = |fields: &[(&str, bool)], kind: &str| {
            fields
                .iter()
                .find(|(_, set)| *set)
                .map(|(name, _)| format!("`{name}` does not apply to a {kind} job"))
        };
        match (r.method, r.measure) {
            (Some(_), Some(_)) => {
                Err("a job has either `method` (segmentation) or `measure`, not both".into())
            }
            (None, None) => {
                Err("a job needs `method` (a segmentation) or `measure` (dental measures)".into())
            }
            (Some(method), None) => match stray(&measure_fields, "segmentation") {
                Some(e) => Err(e),
                None => Ok(JobEntry::Segment(JobSpec {
                    mesh: r.mesh,
                    method,
                    k: r.k,
                    distance: r.distance,
                    iterations: r.iterations,
                    threshold: r.threshold,
                    seed: r.seed,
                    score: r.score,
                    smoothing: r.smoothing,
                    init: r.init,
                    centre: r.centre,
                })),
            },
            (None, Some(measure)) => match stray(&segment_fields, "measure") {
                Some(e) => Err(e),
                None => Ok(JobEntry::Measure(MeasureJobSpec {
                    mesh: r.mesh,
                    measure,
                    outliers: r.outliers,
                    kappa: r.kappa,
                    boundary_discard: r.boundary_discard,
                    oex: r.oex,
                    alpha: r.alpha,
                    min_faces: r.min_faces,
                    min_area: r.min_area,
                    rotation: r.rotation,
                    steps: r.steps,
                    step_size: r.step_size,
                    fix: r.fix,
                })),
            },
        }
    }
}
