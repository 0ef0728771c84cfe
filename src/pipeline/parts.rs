//! One frame across machines: `render --points-shard I/N` draws share I of N of a frame's chunks
//! and writes its integer histograms as a part (`.nhist`, see `nimbus_output::output::nhist`);
//! `nimbus merge` checks that the parts make one whole set, adds them up and finishes the frame
//! as a single run does (tone map, or a lit frame's density, shading and tone), so its PNG is
//! byte for byte the single run's.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::animation::{Drawn, count_plain_frame, frame_text};
use super::light::{LitDraw, lit_counts, lit_finish};
use super::{Overrides, Reporter, frame_settings};
use crate::output::{
    BLOCK_CELLS, LayerCells, LayerSums, NHIST_FORMAT, Part, PartHeader, PngCompression,
};
use crate::render::{ChunkShare, FrameSettings, Histogram, Sketch};
use crate::scene::Scene;
use crate::{Error, Failure, Result};

/// The nimbus version parts are bound to.
const VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a merge wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    /// The PNG.
    pub path: PathBuf,
    /// The frame.
    pub frame: usize,
    /// How many parts were added.
    pub parts: usize,
    /// The scene file the parts were drawn from.
    pub scene: String,
}

/// The file name of part `index` of `count` of frame `frame` of the scene `stem`:
/// `<stem>_NNNNN.part-I-of-N.nhist`.
pub fn part_file_name(stem: &str, frame: usize, (index, count): (usize, usize)) -> String {
    format!("{stem}_{frame:05}.part-{index}-of-{count}.nhist")
}

/// A frame's histograms before its tone map (or a lit frame's shading).
enum Counted {
    Plain(Box<(Histogram, Sketch)>),
    Lit(Box<LitDraw>),
}

impl Counted {
    /// Frame `i`'s chaos game of the settings' share of its chunks.
    fn draw(scene: &Scene, s: &FrameSettings, i: usize, reporter: &dyn Reporter) -> Result<Self> {
        Ok(match &s.light {
            Some(rig) => Counted::Lit(Box::new(lit_counts(scene, s, rig, i, reporter)?)),
            None => {
                let (hist, sketch, _) = count_plain_frame(scene, s, i, reporter)?;
                Counted::Plain(Box::new((hist, sketch)))
            }
        })
    }

    fn histograms(&self) -> Vec<&Histogram> {
        match self {
            Counted::Plain(p) => vec![&p.0],
            Counted::Lit(d) => d.counts.histograms(),
        }
    }

    fn histograms_mut(&mut self) -> Vec<&mut Histogram> {
        match self {
            Counted::Plain(p) => vec![&mut p.0],
            Counted::Lit(d) => d.counts.histograms_mut(),
        }
    }

    /// The frame's image, as a single run composes it.
    fn compose(self, s: &FrameSettings) -> Result<crate::pixmap::Image> {
        let (drawn, sketch) = match self {
            Counted::Plain(p) => (Drawn::Counts(p.0), p.1),
            Counted::Lit(d) => {
                let rig = s.light.as_ref().ok_or_else(|| {
                    Error::Base(Failure::Internal("a lit frame without its light".into()))
                })?;
                let (panel, sketch) = lit_finish(*d, s, rig)?;
                (Drawn::Lit(panel), sketch)
            }
        };
        Ok(drawn.compose(&sketch, s).0)
    }
}

/// Renders part `shard` (I of N) of frame `i`: the frame's chunks of share I, as histograms in
/// `dir/<stem>_NNNNN.part-I-of-N.nhist` (written atomically). Returns the part's path.
///
/// # Errors
/// [`Failure::Usage`] for a scene without a source file (one assembled in code); the errors of
/// the frame's chaos game; [`Failure::Write`] when the part cannot be written.
pub fn render_part(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    shard: (usize, usize),
    dir: &Path,
    reporter: &dyn Reporter,
) -> Result<PathBuf> {
    let Some(source) = scene.source() else {
        return Err(Error::Base(Failure::Usage(
            "a part needs a scene file: a merge reads the scene from its parts".into(),
        )));
    };
    let share = ChunkShare {
        index: u32::try_from(shard.0).unwrap_or(u32::MAX),
        count: u32::try_from(shard.1).unwrap_or(u32::MAX),
    };
    let s = FrameSettings {
        share,
        ..settings.clone()
    };
    crate::render::check_memory(&s)?;
    crate::files::prepare_dir(dir)?;
    let counted = Counted::draw(scene, &s, i, reporter)?;
    crate::interrupt::check()?;
    let hists = counted.histograms();
    // A colour histogram goes out as each cell's count and sums.
    let sums: Vec<Option<Sums<'_>>> = hists.iter().map(|h| h.colour().map(Sums)).collect();
    let layers: Vec<(u32, u32, LayerCells<'_>)> = hists
        .iter()
        .zip(&sums)
        .map(|(h, sums)| {
            let (w, hh) = h.size();
            let cells = match sums {
                Some(s) => LayerCells::Colour(s),
                None => LayerCells::Counts(h.counts()),
            };
            (w, hh, cells)
        })
        .collect();
    let header = PartHeader {
        format: NHIST_FORMAT,
        nimbus: VERSION.into(),
        scene_path: scene.path().display().to_string(),
        scene_sha256: source.sha256().into(),
        scene_text: source.text().to_string(),
        frame: i,
        width: s.width,
        height: s.height,
        points: s.points,
        seed: s.seed,
        part: share.index,
        parts: share.count,
        layers: Vec::new(),
    };
    let path = dir.join(part_file_name(&scene.stem(), i, shard));
    crate::output::write_part(&path, header, &layers)?;
    Ok(path)
}

/// A colour histogram's sums as the cells a part writes.
struct Sums<'a>(&'a crate::render::ColourSums);

impl crate::output::ColourCells for Sums<'_> {
    fn cells(&self) -> usize {
        self.0.len()
    }
    fn for_each_in(&self, range: std::ops::Range<usize>, f: &mut dyn FnMut([u64; 4])) {
        range.for_each(|i| f(self.0.total(i)));
    }
}

/// Adds up the parts among `inputs` (part files, or directories whose `.nhist` files are read)
/// and writes the frame as a PNG to `out` (or, when `out` is a directory, to its usual frame
/// name there), byte for byte what a single `render --frame F` of the same settings writes.
///
/// # Errors
/// [`Failure::Usage`] naming the file: no parts, parts of different sets (scene, frame, size,
/// points, seed, part count, nimbus or format version), a part missing or given twice, a
/// truncated or damaged part, a scene that no longer parses. The PNG is written atomically
/// and only when everything succeeded.
pub fn merge_parts(
    inputs: &[PathBuf],
    out: &Path,
    compression: PngCompression,
    reporter: &dyn Reporter,
) -> Result<MergeReport> {
    let files = part_files(inputs)?;
    let parts: Vec<Part> = files
        .iter()
        .map(|p| Part::read(p).map_err(Error::from))
        .collect::<Result<_>>()?;
    check_set(&parts)?;
    let first = &parts[0].header;
    let scene = embedded_scene(&parts[0])?;
    let overrides = Overrides {
        seed: Some(first.seed),
        points: Some(first.points),
        size: Some((first.width, first.height)),
        ..Overrides::default()
    };
    // The frame's geometry, sketch and light with empty histograms (no chunk is drawn), which
    // the parts' sums then fill.
    let settings = FrameSettings {
        share: ChunkShare::NONE,
        ..frame_settings(&scene, &overrides)?
    };
    crate::render::check_memory(&settings)?;
    let mut counted = Counted::draw(&scene, &settings, first.frame, reporter)?;
    let shapes: Vec<(u32, u32, bool)> = counted
        .histograms()
        .iter()
        .map(|h| (h.size().0, h.size().1, h.colour().is_some()))
        .collect();
    let theirs: Vec<(u32, u32, bool)> = first
        .layers
        .iter()
        .map(|l| (l.width, l.height, l.colour))
        .collect();
    if shapes != theirs {
        return Err(usage(format!(
            "{}: its histograms ({theirs:?}) do not fit the frame of its scene ({shapes:?}); \
             render the parts again with this nimbus",
            parts[0].path.display()
        )));
    }
    for (l, slot) in counted.histograms_mut().into_iter().enumerate() {
        crate::interrupt::check()?;
        *slot = sum_layer(&parts, l)?;
    }
    crate::interrupt::check()?;
    let image = counted.compose(&settings)?;
    let path = if out.is_dir() {
        out.join(crate::output::frame_file_name(&scene.stem(), first.frame))
    } else {
        out.to_path_buf()
    };
    let mut bytes = Vec::new();
    let text = frame_text(&first.scene_sha256, first.seed, first.frame);
    crate::output::encode_image(&mut bytes, &path, &image, compression, &text)?;
    crate::interrupt::check()?;
    crate::files::write_file_atomic(&path, &bytes)?;
    Ok(MergeReport {
        path,
        frame: first.frame,
        parts: parts.len(),
        scene: first.scene_path.clone(),
    })
}

fn usage(message: String) -> Error {
    Error::Base(Failure::Usage(message))
}

/// The part files of `inputs`: files as given, directories' `.nhist` files in name order.
fn part_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for input in inputs {
        if !input.is_dir() {
            files.push(input.clone());
            continue;
        }
        let read = |source| {
            Error::Base(Failure::Read {
                path: input.clone(),
                source,
            })
        };
        let mut found: Vec<PathBuf> = std::fs::read_dir(input)
            .map_err(read)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "nhist") && p.is_file())
            .collect();
        if found.is_empty() {
            return Err(usage(format!(
                "{} holds no histogram parts (.nhist files written by render --points-shard)",
                input.display()
            )));
        }
        found.sort();
        files.extend(found);
    }
    if files.is_empty() {
        return Err(usage(
            "merge needs part files or a directory of them".into(),
        ));
    }
    Ok(files)
}

/// Checks that `parts` are one whole set: the same scene, frame, settings and versions, every
/// part of it exactly once.
fn check_set(parts: &[Part]) -> Result<()> {
    let a = &parts[0];
    if a.header.nimbus != VERSION {
        return Err(usage(format!(
            "{} was drawn by nimbus {}; this is nimbus {VERSION}: merge with the nimbus that drew \
             the parts",
            a.path.display(),
            a.header.nimbus
        )));
    }
    for b in &parts[1..] {
        if let Some(why) = difference(&a.header, &b.header) {
            return Err(usage(format!(
                "{} is not of the same set as {}: {why}",
                b.path.display(),
                a.path.display()
            )));
        }
    }
    let n = a.header.parts as usize;
    let mut seen: Vec<Option<&Path>> = vec![None; n];
    for p in parts {
        let i = p.header.part as usize;
        if i == 0 || i > n {
            return Err(usage(format!(
                "{}: its header says part {i} of {n}: it is damaged",
                p.path.display()
            )));
        }
        if let Some(other) = seen[i - 1] {
            return Err(usage(format!(
                "part {i} of {n} is given twice: {} and {}",
                other.display(),
                p.path.display()
            )));
        }
        seen[i - 1] = Some(&p.path);
    }
    let missing: Vec<String> = (1..=n)
        .filter(|i| seen[i - 1].is_none())
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        let what = if missing.len() == 1 {
            format!("part {} of {n} is", missing[0])
        } else {
            format!("parts {} of {n} are", missing.join(", "))
        };
        return Err(usage(format!(
            "{what} missing ({} of the {n} parts of frame {} of {} given); a part render may \
             not have finished",
            n - missing.len(),
            a.header.frame,
            a.header.scene_path
        )));
    }
    Ok(())
}

/// How two parts' sets differ, if they do.
fn difference(a: &PartHeader, b: &PartHeader) -> Option<String> {
    let field =
        |what: &str, x: String, y: String| (x != y).then(|| format!("its {what} is {y}, not {x}"));
    let shapes = |h: &PartHeader| {
        h.layers
            .iter()
            .map(|l| {
                format!(
                    "{}x{}{}",
                    l.width,
                    l.height,
                    if l.colour { " colour" } else { "" }
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    field("nimbus version", a.nimbus.clone(), b.nimbus.clone())
        .or_else(|| {
            field(
                "scene (SHA-256)",
                a.scene_sha256.clone(),
                b.scene_sha256.clone(),
            )
        })
        .or_else(|| field("frame", a.frame.to_string(), b.frame.to_string()))
        .or_else(|| {
            field(
                "size",
                format!("{}x{}", a.width, a.height),
                format!("{}x{}", b.width, b.height),
            )
        })
        .or_else(|| field("point count", a.points.to_string(), b.points.to_string()))
        .or_else(|| field("seed", a.seed.to_string(), b.seed.to_string()))
        .or_else(|| field("part count", a.parts.to_string(), b.parts.to_string()))
        .or_else(|| field("histograms", shapes(a), shapes(b)))
}

/// The scene a part embeds, parsed as it was, and checked against its hash.
fn embedded_scene(part: &Part) -> Result<Scene> {
    let h = &part.header;
    let path = Path::new(&h.scene_path);
    let scene = crate::scene::parse_scene(&h.scene_text, path).map_err(Error::from)?;
    // The text was kept without a byte-order mark, which the hash of the file covers.
    let hashes = |s: &Scene| s.source().is_some_and(|s| s.sha256() == h.scene_sha256);
    if hashes(&scene) {
        return Ok(scene);
    }
    let with_bom = format!("\u{feff}{}", h.scene_text);
    match crate::scene::parse_scene(&with_bom, path) {
        Ok(s) if hashes(&s) => Ok(s),
        _ => Err(usage(format!(
            "{}: the scene text it carries does not match its SHA-256: it is damaged",
            part.path.display()
        ))),
    }
}

/// The sum of layer `l` of every part, block by block in parallel.
fn sum_layer(parts: &[Part], l: usize) -> Result<Histogram> {
    let layer = &parts[0].header.layers[l];
    let n = layer.cells();
    if layer.colour {
        let mut totals = vec![[0u64; 4]; n];
        totals
            .par_chunks_mut(BLOCK_CELLS)
            .enumerate()
            .try_for_each(|(b, cells)| {
                parts
                    .iter()
                    .try_for_each(|p| p.add_block(l, b, LayerSums::Colour(&mut *cells)))
            })?;
        Ok(Histogram::from_colour_totals(
            layer.width,
            layer.height,
            &totals,
        ))
    } else {
        let mut counts = vec![0u32; n];
        counts
            .par_chunks_mut(BLOCK_CELLS)
            .enumerate()
            .try_for_each(|(b, cells)| {
                parts
                    .iter()
                    .try_for_each(|p| p.add_block(l, b, LayerSums::Counts(&mut *cells)))
            })?;
        Ok(Histogram::from_counts(layer.width, layer.height, counts))
    }
}
