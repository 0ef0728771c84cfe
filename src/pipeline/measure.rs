//! `nimbus measure`: reading meshes, running the molaR measures on each (several at once),
//! and writing the rows as JSON or CSV. A mesh that cannot be read or measured gets an error
//! in its row; the batch goes on.

use std::path::{Path, PathBuf};

mod map;
pub use map::{MapKind, write_map};

use rayon::prelude::*;

use crate::measure::{self, Fixes, MeasureName, Measures, Params, Surface};
use crate::mesh::{Mesh, Topology, load_mesh, synthetic};
use crate::scene::{MeasureJob, MeshSource, SYNTHETIC_MOLAR};
use crate::{Error, Result};

/// The parameters a row was computed with, in JSON.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ParamsReport {
    /// DNE's outlier percentage.
    pub outliers: f64,
    /// DNE's kappa threshold.
    pub kappa: f64,
    /// The boundary discard of DNE and ARC.
    pub boundary_discard: measure::BoundaryDiscard,
    /// DNE's outlier scope.
    pub oex: measure::OutlierScope,
    /// RFI's α.
    pub alpha: f64,
    /// OPC's minimum patch size in faces.
    pub min_faces: usize,
    /// OPC's minimum patch area as a fraction of the total.
    pub min_area: f64,
    /// OPCR's rotation count.
    pub steps: u32,
    /// OPCR's rotation step in degrees.
    pub step_size: f64,
}

impl From<&Params> for ParamsReport {
    fn from(p: &Params) -> Self {
        ParamsReport {
            outliers: p.outliers,
            kappa: p.kappa,
            boundary_discard: p.boundary,
            oex: p.scope,
            alpha: p.alpha,
            min_faces: p.patches.min_faces,
            min_area: p.patches.min_area,
            steps: p.steps,
            step_size: p.step_size,
        }
    }
}

/// One mesh's measures: the JSON object of `nimbus measure --json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MeasureRow {
    /// The mesh file.
    pub mesh: PathBuf,
    /// Faces measured (after zero-area faces were dropped).
    pub faces: usize,
    /// Vertices measured.
    pub vertices: usize,
    /// Which variant of each quirk was used ("molar" everywhere by default).
    pub mode: Fixes,
    /// The parameters.
    pub params: ParamsReport,
    /// Things the user should know (orientation, dropped faces, settings molaR rejects).
    pub warnings: Vec<String>,
    /// The measures.
    #[serde(flatten)]
    pub measures: Measures,
}

/// A row of a batch: the measures, or why the mesh could not be measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum BatchRow {
    /// Measured (individual measures may still hold errors).
    Measured(Box<MeasureRow>),
    /// Not readable or not measurable.
    Failed {
        /// The mesh file.
        mesh: PathBuf,
        /// The message, naming the file.
        error: String,
    },
}

impl BatchRow {
    /// The mesh file of the row.
    pub fn mesh(&self) -> &Path {
        match self {
            BatchRow::Measured(r) => &r.mesh,
            BatchRow::Failed { mesh, .. } => mesh,
        }
    }
}

/// Reads `path` and runs the measures in `which`.
///
/// # Errors
/// [`Error::Mesh`] when the file cannot be read, [`Error::Measure`] when it holds no
/// measurable mesh.
pub fn measure_file(path: &Path, params: &Params, which: &[MeasureName]) -> Result<MeasureRow> {
    let file = load_mesh(path)?;
    measure_mesh(path, &file.mesh, params, which)
}

/// Runs the measures in `which` on `mesh`; `label` names it in the row and in errors.
///
/// # Errors
/// [`Error::Measure`] when no face has area.
pub fn measure_mesh(
    label: &Path,
    mesh: &Mesh,
    params: &Params,
    which: &[MeasureName],
) -> Result<MeasureRow> {
    let cleaned = measure::clean(mesh).map_err(|source| Error::Measure {
        mesh: label.to_path_buf(),
        source,
    })?;
    let mesh = &cleaned.mesh;
    let topology = Topology::new(mesh);
    let surface = Surface::new(mesh, &topology, params.fixes.size);
    let mut warnings = Vec::new();
    if cleaned.zero_area_faces > 0 {
        warnings.push(format!(
            "{} zero-area faces were dropped before measuring, as molaR's cleaning does",
            cleaned.zero_area_faces
        ));
    }
    if measure::faces_mostly_down(&surface) {
        warnings.push(
            "most face normals point down (-z): molaR expects the occlusal surface towards +z \
             and normals out of the enamel; RFI, OPC, slope and the DNE split assume it"
                .into(),
        );
    }
    if which.contains(&MeasureName::Arc) && params.boundary == measure::BoundaryDiscard::None {
        warnings.push(
            "ARC with boundary discard none: molaR 6.0 stops here; the value is nimbus's".into(),
        );
    }
    Ok(MeasureRow {
        mesh: label.to_path_buf(),
        faces: mesh.face_count(),
        vertices: mesh.vertex_count(),
        mode: params.fixes,
        params: ParamsReport::from(params),
        warnings,
        measures: measure::measure(&surface, params, which),
    })
}

/// Runs a scene's measure jobs, writing `out_dir/<mesh-stem>.measure.json` for each (the
/// directory is created if missing); returns the files written.
///
/// # Errors
/// The first job whose mesh cannot be read or measured, two jobs writing the same file, or a
/// write error.
pub fn run_measure_jobs(jobs: &[MeasureJob], out_dir: &Path) -> Result<Vec<PathBuf>> {
    if jobs.is_empty() {
        return Ok(Vec::new());
    }
    let outputs: Vec<PathBuf> = jobs
        .iter()
        .map(|j| out_dir.join(format!("{}.measure.json", j.mesh_stem())))
        .collect();
    for (i, o) in outputs.iter().enumerate() {
        if outputs[..i].contains(o) {
            return Err(Error::Base(crate::Failure::Usage(format!(
                "two measure jobs would both write {}: measure one mesh once, or use \
                 meshes with different names",
                o.display()
            ))));
        }
    }
    crate::files::prepare_dir(out_dir)?;
    for (job, out) in jobs.iter().zip(&outputs) {
        let (label, mesh) = match job.mesh() {
            MeshSource::Molar => (
                PathBuf::from(SYNTHETIC_MOLAR),
                synthetic::molar(&Default::default()),
            ),
            MeshSource::File(p) => (p.clone(), load_mesh(p)?.mesh),
        };
        let row = measure_mesh(&label, &mesh, job.params(), job.which())?;
        let json = serde_json::to_string_pretty(&row).map_err(|e| {
            Error::Base(crate::Failure::Encode {
                path: out.clone(),
                message: e.to_string(),
            })
        })?;
        crate::files::write_file_atomic(out, json.as_bytes())?;
    }
    Ok(outputs)
}

/// Measures every file, several at once (rayon's pool), in the order given; `done` is called
/// after each file.
pub fn measure_batch(
    files: &[PathBuf],
    params: &Params,
    which: &[MeasureName],
    done: &(dyn Fn(&BatchRow) + Sync),
) -> Vec<BatchRow> {
    files
        .par_iter()
        .map(|path| {
            let row = match measure_file(path, params, which) {
                Ok(r) => BatchRow::Measured(Box::new(r)),
                Err(e) => BatchRow::Failed {
                    mesh: path.clone(),
                    error: e.to_string(),
                },
            };
            done(&row);
            row
        })
        .collect()
}

/// The files to measure: each argument as given when it is a file, and the .ply, .obj, .stl
/// and .off files under it (recursively, symlinks followed, sorted) when it is a directory.
///
/// # Errors
/// [`crate::Failure::Read`] when an argument does not exist or a directory cannot be listed.
pub fn collect_inputs(args: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for arg in args {
        let meta = std::fs::metadata(arg).map_err(|source| {
            Error::Base(crate::Failure::Read {
                path: arg.clone(),
                source,
            })
        })?;
        if meta.is_dir() {
            let mut found = Vec::new();
            walk(arg, &mut found, &mut Vec::new())?;
            found.sort();
            files.extend(found);
        } else {
            files.push(arg.clone());
        }
    }
    Ok(files)
}

/// Collects mesh files under `dir`; `visiting` holds the canonical directories on the current
/// path, so a symlink loop is walked once.
fn walk(dir: &Path, found: &mut Vec<PathBuf>, visiting: &mut Vec<PathBuf>) -> Result<()> {
    let read_err = |source| {
        Error::Base(crate::Failure::Read {
            path: dir.to_path_buf(),
            source,
        })
    };
    let canonical = dir.canonicalize().map_err(read_err)?;
    if visiting.contains(&canonical) {
        return Ok(());
    }
    visiting.push(canonical);
    for entry in std::fs::read_dir(dir).map_err(read_err)? {
        let path = entry.map_err(read_err)?.path();
        // metadata() follows symlinks; a dangling one is skipped.
        let Ok(meta) = std::fs::metadata(&path) else {
            continue;
        };
        if meta.is_dir() {
            walk(&path, found, visiting)?;
        } else if is_mesh_file(&path) {
            found.push(path);
        }
    }
    visiting.pop();
    Ok(())
}

fn is_mesh_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["ply", "obj", "stl", "off"].contains(&e.to_ascii_lowercase().as_str()))
}

/// The CSV columns of each measure, in order.
fn columns(m: MeasureName, params: &Params) -> Vec<String> {
    let names: Vec<String> = match m {
        MeasureName::Dne => [
            "total",
            "convex",
            "concave",
            "convex_area",
            "concave_area",
            "boundary_faces",
            "outlier_faces",
        ]
        .map(String::from)
        .to_vec(),
        MeasureName::Rfi => ["rfi", "area_3d", "area_2d", "alpha_warning"]
            .map(String::from)
            .to_vec(),
        MeasureName::Opc => std::iter::once("patches".to_string())
            .chain((1..=8).map(|b| format!("bin{b}")))
            .collect(),
        MeasureName::Opcr => std::iter::once("mean".to_string())
            .chain((1..=params.steps).map(|r| format!("run{r}")))
            .collect(),
        MeasureName::Slope => vec!["mean".into()],
        MeasureName::Arc => ["mean", "positive", "negative"].map(String::from).to_vec(),
    };
    names
        .iter()
        .map(|n| format!("{}_{n}", m.as_str()))
        .collect()
}

/// One measure's cells (empty when it failed or was not asked for).
fn cells(m: MeasureName, measures: &Measures, width: usize) -> Vec<String> {
    let f = |x: f64| format!("{x}");
    let values: Option<Vec<String>> = match m {
        MeasureName::Dne => measures.dne.as_ref().and_then(|o| o.value()).map(|d| {
            vec![
                f(d.total),
                f(d.convex),
                f(d.concave),
                f(d.convex_area),
                f(d.concave_area),
                d.boundary_faces.to_string(),
                d.outlier_faces.to_string(),
            ]
        }),
        MeasureName::Rfi => measures.rfi.as_ref().and_then(|o| o.value()).map(|r| {
            vec![
                f(r.rfi),
                f(r.area_3d),
                f(r.area_2d),
                r.alpha_warning.to_string(),
            ]
        }),
        MeasureName::Opc => measures.opc.as_ref().and_then(|o| o.value()).map(|o| {
            std::iter::once(o.patches.to_string())
                .chain(o.per_bin.iter().map(ToString::to_string))
                .collect()
        }),
        MeasureName::Opcr => measures.opcr.as_ref().and_then(|o| o.value()).map(|o| {
            std::iter::once(f(o.mean))
                .chain(o.runs.iter().map(ToString::to_string))
                .collect()
        }),
        MeasureName::Slope => measures
            .slope
            .as_ref()
            .and_then(|o| o.value())
            .map(|s| vec![f(s.mean)]),
        MeasureName::Arc => measures
            .arc
            .as_ref()
            .and_then(|o| o.value())
            .map(|a| vec![f(a.mean), f(a.positive), f(a.negative)]),
    };
    values.unwrap_or_else(|| vec![String::new(); width])
}

/// Quotes a CSV cell when it needs it.
fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The CSV text of a batch: one header row, one row per mesh; a failed mesh has its message
/// in `error` and empty measure cells, a failed measure empty cells.
pub fn to_csv(rows: &[BatchRow], params: &Params, which: &[MeasureName]) -> String {
    let mut header = vec![
        "mesh".to_string(),
        "faces".into(),
        "vertices".into(),
        "error".into(),
    ];
    for &m in which {
        header.extend(columns(m, params));
    }
    let mut out = header.join(",") + "\n";
    for row in rows {
        let mut line = vec![row.mesh().display().to_string()];
        match row {
            BatchRow::Measured(r) => {
                line.extend([r.faces.to_string(), r.vertices.to_string()]);
                let errors: Vec<String> = measure_errors(&r.measures);
                line.push(errors.join("; "));
                for &m in which {
                    line.extend(cells(m, &r.measures, columns(m, params).len()));
                }
            }
            BatchRow::Failed { error, .. } => {
                line.extend([String::new(), String::new(), error.clone()]);
                for &m in which {
                    line.extend(vec![String::new(); columns(m, params).len()]);
                }
            }
        }
        out += &line
            .iter()
            .map(|c| csv_cell(c))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
    }
    out
}

/// "measure: message" for each measure that failed.
pub fn measure_errors(m: &Measures) -> Vec<String> {
    let mut out = Vec::new();
    let mut note = |name: &str, e: Option<&str>| {
        if let Some(e) = e {
            out.push(format!("{name}: {e}"));
        }
    };
    note("dne", failed(m.dne.as_ref()));
    note("rfi", failed(m.rfi.as_ref()));
    note("opc", failed(m.opc.as_ref()));
    note("opcr", failed(m.opcr.as_ref()));
    note("slope", failed(m.slope.as_ref()));
    note("arc", failed(m.arc.as_ref()));
    out
}

fn failed<T>(o: Option<&measure::Outcome<T>>) -> Option<&str> {
    match o {
        Some(measure::Outcome::Failed { error }) => Some(error),
        _ => None,
    }
}
