//! Scoring a whole benchmark directory, laid out like the Princeton Segmentation Benchmark
//! (`off/<id>.off`, `seg/<id>/*.seg` the human segmentations), against predictions
//! `PRED_DIR/<id>.seg` (or `<id>.<tag>.seg`, as `nimbus segment` names them): every metric per mesh and per reference, means per category and
//! overall, and optionally the human baseline (every pair of humans of a mesh, scored once).

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::mesh::{load_mesh, read_seg};
use crate::segment::metrics::{EvalMesh, RandIndex, Scores, mean_scores};
use crate::{Error, Result};

/// The PSB's categories: 20 consecutive ids each from 1 (ids 261-280 are not in the benchmark).
const PSB_CATEGORIES: [&str; 20] = [
    "Human",
    "Cup",
    "Glasses",
    "Airplane",
    "Ant",
    "Chair",
    "Octopus",
    "Table",
    "Teddy",
    "Hand",
    "Plier",
    "Fish",
    "Bird",
    "Spring",
    "Armadillo",
    "Bust",
    "Mech",
    "Bearing",
    "Vase",
    "Fourleg",
];

/// The PSB category of a mesh id (`other` outside 1..=400).
pub fn psb_category(id: &str) -> &'static str {
    match id.parse::<usize>() {
        Ok(n @ 1..=400) => PSB_CATEGORIES[(n - 1) / 20],
        _ => "other",
    }
}

/// One reference's scores.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceScores {
    /// The reference file name.
    pub reference: String,
    /// Every metric.
    #[serde(flatten)]
    pub scores: Scores,
}

/// One mesh's evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct MeshEvaluation {
    /// The mesh id (file stem).
    pub id: String,
    /// Its category.
    pub category: String,
    /// Face count.
    pub faces: usize,
    /// How many references it was scored against.
    pub reference_count: usize,
    /// Every metric, the mean over the references.
    pub mean: Scores,
    /// Every metric per reference.
    pub per_reference: Vec<ReferenceScores>,
    /// The humans against each other (when asked for).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub human: Option<Scores>,
}

/// Means over the meshes of a category (or all of them).
#[derive(Debug, Clone, Serialize)]
pub struct GroupMean {
    /// The category (or `overall`).
    pub name: String,
    /// Meshes with a prediction.
    pub meshes: usize,
    /// Every metric, the mean over the meshes.
    pub mean: Scores,
    /// The human baseline, the mean over the same meshes (when asked for).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub human: Option<Scores>,
}

/// A whole benchmark's evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetEvaluation {
    /// Per mesh with a prediction, by id.
    pub meshes: Vec<MeshEvaluation>,
    /// Per category, by name.
    pub categories: Vec<GroupMean>,
    /// Over every mesh with a prediction.
    pub overall: Option<GroupMean>,
    /// Ids of meshes with no prediction.
    pub missing: Vec<String>,
}

/// Scores the predictions in `predictions` against the benchmark in `dataset`.
///
/// # Errors
/// [`crate::Failure::Usage`] when `dataset` has no `off/` folder of `.off` meshes, a mesh has no
/// reference, no mesh has a prediction, or a mesh has two; [`crate::Failure::Read`] for unreadable folders; [`Error::Mesh`] for a mesh or a `.seg`
/// that does not read or does not match the mesh's face count.
pub fn evaluate_dataset(
    dataset: &Path,
    predictions: &Path,
    ri: RandIndex,
    human: bool,
) -> Result<DatasetEvaluation> {
    let ids = mesh_ids(dataset)?;
    let names = file_names(predictions)?;
    let mut meshes = Vec::new();
    let mut missing = Vec::new();
    for id in &ids {
        let Some(prediction) = prediction_of(id, &names, predictions)? else {
            missing.push(id.clone());
            continue;
        };
        meshes.push(evaluate_mesh(dataset, id, &prediction, ri, human)?);
    }
    if meshes.is_empty() {
        return Err(Error::Base(crate::Failure::Usage(format!(
            "{} holds a prediction for none of the {} meshes of {} (expected <id>.seg or              <id>.<method>...seg as `nimbus segment` writes, for ids such as {}): nothing to score",
            predictions.display(),
            ids.len(),
            dataset.join("off").display(),
            ids.iter().take(5).cloned().collect::<Vec<_>>().join(", ")
        ))));
    }
    let mut names: Vec<String> = meshes.iter().map(|m| m.category.clone()).collect();
    names.sort();
    names.dedup();
    let categories = names
        .into_iter()
        .map(|name| {
            let of: Vec<&MeshEvaluation> = meshes.iter().filter(|m| m.category == name).collect();
            group(name, &of)
        })
        .collect();
    let all: Vec<&MeshEvaluation> = meshes.iter().collect();
    let overall = (!all.is_empty()).then(|| group("overall".into(), &all));
    Ok(DatasetEvaluation {
        meshes,
        categories,
        overall,
        missing,
    })
}

/// The entry names of the predictions folder.
fn file_names(dir: &Path) -> Result<Vec<String>> {
    let entries = std::fs::read_dir(dir).map_err(|source| {
        Error::Base(crate::Failure::Read {
            path: dir.to_path_buf(),
            source,
        })
    })?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    names.sort();
    Ok(names)
}

/// The prediction of mesh `id`: `<id>.seg`, or `<id>.<tag>.seg` as `nimbus segment` names its
/// output (the tag starts with the method's name), so a folder of `segment -o PRED` runs is
/// scored as it is. A name that matches but is not a regular file is kept, so its reader says
/// what it is rather than the mesh passing as missing.
///
/// # Errors
/// [`crate::Failure::Usage`] when more than one file matches (two methods' outputs in one folder).
fn prediction_of(id: &str, names: &[String], dir: &Path) -> Result<Option<PathBuf>> {
    let matches: Vec<&String> = names
        .iter()
        .filter(|name| {
            let Some(stem) = name.strip_suffix(".seg") else {
                return false;
            };
            stem == id
                || stem
                    .strip_prefix(id)
                    .and_then(|rest| rest.strip_prefix('.'))
                    .is_some_and(|tag| {
                        crate::scene::MethodName::NAMES
                            .iter()
                            .any(|m| tag == *m || tag.starts_with(&format!("{m}-")))
                    })
        })
        .collect();
    match matches.as_slice() {
        [] => Ok(None),
        [one] => Ok(Some(dir.join(one))),
        several => Err(Error::Base(crate::Failure::Usage(format!(
            "{} holds {} predictions for mesh {id}: {}; keep one method's files per folder",
            dir.display(),
            several.len(),
            several
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )))),
    }
}

fn group(name: String, of: &[&MeshEvaluation]) -> GroupMean {
    let means: Vec<Scores> = of.iter().map(|m| m.mean).collect();
    let humans: Option<Vec<Scores>> = of.iter().map(|m| m.human).collect();
    GroupMean {
        name,
        meshes: of.len(),
        mean: mean_scores(&means),
        human: humans.filter(|h| !h.is_empty()).map(|h| mean_scores(&h)),
    }
}

/// The ids of `dataset/off/*.off`, numerically when they are numbers.
fn mesh_ids(dataset: &Path) -> Result<Vec<String>> {
    let off = dataset.join("off");
    let entries = std::fs::read_dir(&off).map_err(|source| {
        Error::Base(crate::Failure::Read {
            path: off.clone(),
            source,
        })
    })?;
    let mut ids: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let p = e.path();
            let is_off = p.extension().is_some_and(|x| x.eq_ignore_ascii_case("off"));
            is_off.then(|| p.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    if ids.is_empty() {
        return Err(Error::Base(crate::Failure::Usage(format!(
            "{} holds no .off meshes (a benchmark directory has off/<id>.off and seg/<id>/*.seg)",
            off.display()
        ))));
    }
    ids.sort_by_key(|id| (id.parse::<u64>().unwrap_or(u64::MAX), id.clone()));
    Ok(ids)
}

fn evaluate_mesh(
    dataset: &Path,
    id: &str,
    prediction: &Path,
    ri: RandIndex,
    human: bool,
) -> Result<MeshEvaluation> {
    let mesh = load_mesh(&dataset.join("off").join(format!("{id}.off")))?.mesh;
    let n = mesh.face_count();
    let computed = read_seg(prediction, n)?;
    let refs = references(&dataset.join("seg").join(id))?;
    let labels: Vec<Vec<u32>> = refs
        .iter()
        .map(|p| read_seg(p, n))
        .collect::<Result<_, _>>()?;
    let eval = EvalMesh::new(&mesh);
    let per_reference: Vec<ReferenceScores> = refs
        .iter()
        .zip(&labels)
        .map(|(p, r)| ReferenceScores {
            reference: p
                .file_name()
                .map_or_else(String::new, |f| f.to_string_lossy().into()),
            scores: eval.score(&computed, r, ri),
        })
        .collect();
    let mean = mean_scores(&per_reference.iter().map(|r| r.scores).collect::<Vec<_>>());
    let human = (human && labels.len() > 1).then(|| human_baseline(&eval, &labels, ri));
    Ok(MeshEvaluation {
        id: id.to_string(),
        category: psb_category(id).to_string(),
        faces: n,
        reference_count: labels.len(),
        mean,
        per_reference,
        human,
    })
}

/// The `.seg` files of one mesh, sorted by name.
fn references(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|source| {
        Error::Base(crate::Failure::Read {
            path: dir.to_path_buf(),
            source,
        })
    })?;
    let mut refs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "seg"))
        .collect();
    refs.sort();
    if refs.is_empty() {
        return Err(Error::Base(crate::Failure::Usage(format!(
            "{} holds no reference .seg files",
            dir.display()
        ))));
    }
    Ok(refs)
}

/// Every unordered pair of humans scored once, averaged; the missing and false-alarm rates
/// of one direction are each other's in the other, so both are reported as their mean (the
/// Hamming distance), as the benchmark's Human row does.
fn human_baseline(eval: &EvalMesh, humans: &[Vec<u32>], ri: RandIndex) -> Scores {
    let mut pairs = Vec::new();
    for (i, a) in humans.iter().enumerate() {
        for b in &humans[i + 1..] {
            let mut s = eval.score(a, b, ri);
            s.rm = s.hd;
            s.rf = s.hd;
            pairs.push(s);
        }
    }
    mean_scores(&pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psb_ids_map_to_their_categories() {
        assert_eq!(psb_category("1"), "Human");
        assert_eq!(psb_category("20"), "Human");
        assert_eq!(psb_category("21"), "Cup");
        assert_eq!(psb_category("381"), "Fourleg");
        assert_eq!(psb_category("401"), "other");
        assert_eq!(psb_category("tooth"), "other");
    }
}
