//! Histogram parts (`.nhist`): one machine's share of a frame's chaos-game histograms, which
//! `nimbus merge` adds up into the frame.
//!
//! A part file is the signature `nimbus-nhist\n`, the length of the header (u32, little-endian),
//! the header as JSON ([`PartHeader`]: what binds the part to its set) and the histograms. Each
//! histogram (a layer) is cut into blocks of [`BLOCK_CELLS`] cells, each block its cells as
//! LEB128 varints (a grey layer's count; a colour layer's count and r, g, b sums; a run of cells
//! hit by nothing as a 0 and the run's length less one) compressed as one zstd frame with its
//! content checksum. Most cells of a large frame are empty: the runs keep both the compression
//! and a merge's decoding from walking them one by one. The header lists every block's compressed length,
//! so a truncated file is found before anything is decoded, a damaged block fails its checksum,
//! and a merge decodes the blocks of all parts in parallel, each into its own range of cells.

use std::io::Write;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use nimbus_base::{Error, Result};

/// The format version this nimbus writes and reads.
pub const NHIST_FORMAT: u32 = 1;

/// Cells per compressed block.
pub const BLOCK_CELLS: usize = 1 << 20;

/// The signature every part starts with.
const MAGIC: &[u8] = b"nimbus-nhist\n";

/// The largest header nimbus reads (it holds the scene file, itself at most 64 MiB).
const MAX_HEADER: u64 = 80 << 20;

/// The zstd level: the quickest (a part's compression adds to the farm's CPU time).
const LEVEL: i32 = 1;

/// What a part is: its set (scene, frame, settings, versions), which part of the set it is,
/// and the shape of its histograms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartHeader {
    /// The file format, [`NHIST_FORMAT`].
    pub format: u32,
    /// The nimbus version that drew the part.
    pub nimbus: String,
    /// The scene file as it was named on the command line.
    pub scene_path: String,
    /// The SHA-256 of the scene file.
    pub scene_sha256: String,
    /// The scene file's text, so a merge needs nothing but the parts.
    pub scene_text: String,
    /// The frame, 0-based.
    pub frame: usize,
    /// The image size, pixels.
    pub width: u32,
    /// The image height, pixels.
    pub height: u32,
    /// The frame's points (all parts together).
    pub points: u64,
    /// The seed.
    pub seed: u64,
    /// Which part, 1-based.
    pub part: u32,
    /// Of how many.
    pub parts: u32,
    /// The histograms.
    pub layers: Vec<LayerHeader>,
}

/// One histogram of a part: its raster and its blocks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LayerHeader {
    /// Raster width, cells.
    pub width: u32,
    /// Raster height, cells.
    pub height: u32,
    /// Whether the cells carry colour sums beside the count.
    pub colour: bool,
    /// The compressed length of each block, bytes.
    pub blocks: Vec<u64>,
}

impl LayerHeader {
    /// Cells in the raster.
    pub fn cells(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// A histogram to write: grey counts, or per cell the count and r, g, b sums.
#[derive(Clone, Copy)]
pub enum LayerCells<'a> {
    /// Hit counts, row-major.
    Counts(&'a [u32]),
    /// Count and colour sums per cell, row-major.
    Colour(&'a dyn ColourCells),
}

/// A colour histogram's cells as a part writes them, a block at a time.
pub trait ColourCells: Sync {
    /// Cells in the raster.
    fn cells(&self) -> usize;
    /// Calls `f` with the count and r, g, b sums of every cell of `range`, in order.
    fn for_each_in(&self, range: std::ops::Range<usize>, f: &mut dyn FnMut([u64; 4]));
}

impl ColourCells for Vec<[u64; 4]> {
    fn cells(&self) -> usize {
        self.len()
    }
    fn for_each_in(&self, range: std::ops::Range<usize>, f: &mut dyn FnMut([u64; 4])) {
        self[range].iter().for_each(|&t| f(t));
    }
}

/// Where a merge adds a layer's cells: grey counts (saturating) or colour totals.
#[derive(Debug)]
pub enum LayerSums<'a> {
    /// Hit counts.
    Counts(&'a mut [u32]),
    /// Count and colour sums.
    Colour(&'a mut [[u64; 4]]),
}

/// Writes a part: `header` (whose layers' blocks are filled in here) and its histograms of
/// `width` x `height` cells each, atomically.
///
/// # Errors
/// [`Error::Write`] when the file cannot be written; [`Error::Internal`] when compression fails.
pub fn write_part(
    path: &Path,
    mut header: PartHeader,
    layers: &[(u32, u32, LayerCells<'_>)],
) -> Result<()> {
    header.format = NHIST_FORMAT;
    header.layers.clear();
    let mut payload = Vec::new();
    for &(width, height, cells) in layers {
        let (n, colour) = match cells {
            LayerCells::Counts(c) => (c.len(), false),
            LayerCells::Colour(c) => (c.cells(), true),
        };
        let blocks: Vec<Vec<u8>> = (0..n.div_ceil(BLOCK_CELLS))
            .into_par_iter()
            .map(|b| {
                let range = b * BLOCK_CELLS..((b + 1) * BLOCK_CELLS).min(n);
                compress_block(cells, range)
            })
            .collect::<Result<_>>()?;
        header.layers.push(LayerHeader {
            width,
            height,
            colour,
            blocks: blocks.iter().map(|b| b.len() as u64).collect(),
        });
        for b in blocks {
            payload.extend_from_slice(&b);
        }
    }
    let json = serde_json::to_vec(&header)
        .map_err(|e| Error::Internal(format!("the part header does not serialise: {e}")))?;
    let len = u32::try_from(json.len())
        .map_err(|_| Error::Internal("the part header is over 4 GiB".into()))?;
    nimbus_base::files::write_atomic(path, |w| {
        let io = |e: std::io::Error| Error::Write {
            path: path.to_path_buf(),
            source: e,
            user_fixable: false,
        };
        w.write_all(MAGIC).map_err(io)?;
        w.write_all(&len.to_le_bytes()).map_err(io)?;
        w.write_all(&json).map_err(io)?;
        w.write_all(&payload).map_err(io)
    })
}

/// One block of a layer as varints, zstd-compressed with a checksum.
fn compress_block(cells: LayerCells<'_>, range: std::ops::Range<usize>) -> Result<Vec<u8>> {
    let mut raw = Vec::with_capacity(range.len() / 4);
    let mut out = Cells {
        raw: &mut raw,
        zeros: 0,
    };
    match cells {
        LayerCells::Counts(c) => c[range].iter().for_each(|&v| out.push(&[u64::from(v)])),
        LayerCells::Colour(c) => c.for_each_in(range, &mut |t| out.push(&t)),
    }
    out.end_run();
    let failed = |e: std::io::Error| Error::Internal(format!("zstd compression failed: {e}"));
    let mut enc = zstd::stream::write::Encoder::new(Vec::new(), LEVEL).map_err(failed)?;
    enc.include_checksum(true).map_err(failed)?;
    enc.set_pledged_src_size(Some(raw.len() as u64))
        .map_err(failed)?;
    enc.write_all(&raw).map_err(failed)?;
    enc.finish().map_err(failed)
}

/// A block's cells as varints, empty cells as runs.
struct Cells<'a> {
    raw: &'a mut Vec<u8>,
    /// Empty cells not yet written.
    zeros: u64,
}

impl Cells<'_> {
    /// A cell: its count first (a cell whose count is 0 has nothing else).
    #[inline(always)]
    fn push(&mut self, values: &[u64]) {
        if values[0] == 0 {
            self.zeros += 1;
            return;
        }
        self.end_run();
        values.iter().for_each(|&v| varint(self.raw, v));
    }

    fn end_run(&mut self) {
        if self.zeros > 0 {
            varint(self.raw, 0);
            varint(self.raw, self.zeros - 1);
            self.zeros = 0;
        }
    }
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// A part read into memory: its header, and its blocks, checked to be all there.
#[derive(Debug)]
pub struct Part {
    /// The file.
    pub path: PathBuf,
    /// Its header.
    pub header: PartHeader,
    bytes: Vec<u8>,
    /// Per layer, per block: the byte range in `bytes`.
    blocks: Vec<Vec<std::ops::Range<usize>>>,
}

impl Part {
    /// Reads a part and checks that its blocks are all there (a truncated or extended file is
    /// refused), without decoding them.
    ///
    /// # Errors
    /// [`Error::Read`] when the file cannot be read; [`Error::Usage`] naming the file when it is
    /// not a part, of another format, truncated or damaged.
    pub fn read(path: &Path) -> Result<Part> {
        let bytes =
            nimbus_base::files::read_input(path, u64::MAX, "histogram part").map_err(|source| {
                Error::Read {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        let bad = |why: String| Error::Usage(format!("{}: {why}", path.display()));
        let damaged = || bad("the header is damaged; render the part again".into());
        if !bytes.starts_with(MAGIC) {
            let why = if MAGIC.starts_with(&bytes) {
                "is truncated: it ends inside its signature; render the part again"
            } else {
                "is not a nimbus histogram part (it does not start with `nimbus-nhist`)"
            };
            return Err(bad(why.into()));
        }
        let at = MAGIC.len();
        let Some(len) = bytes.get(at..at + 4) else {
            return Err(bad(
                "is truncated inside its header; render the part again".into()
            ));
        };
        let len = u64::from(u32::from_le_bytes([len[0], len[1], len[2], len[3]]));
        if len > MAX_HEADER {
            return Err(damaged());
        }
        let body = at + 4 + len as usize;
        let Some(json) = bytes.get(at + 4..body) else {
            return Err(bad(
                "is truncated inside its header; render the part again".into()
            ));
        };
        // The format first: a later format's header may not parse as this one's.
        let format = serde_json::from_slice::<serde_json::Value>(json)
            .ok()
            .and_then(|v| v.get("format")?.as_u64())
            .ok_or_else(damaged)?;
        if format != u64::from(NHIST_FORMAT) {
            return Err(bad(format!(
                "is in nhist format {format}; this nimbus ({}) reads format {NHIST_FORMAT}: \
                 merge it with the nimbus that drew it",
                env!("CARGO_PKG_VERSION")
            )));
        }
        let header: PartHeader = serde_json::from_slice(json).map_err(|_| damaged())?;
        let mut blocks = Vec::new();
        let mut next = body;
        for layer in &header.layers {
            if layer.blocks.len() != layer.cells().div_ceil(BLOCK_CELLS) {
                return Err(damaged());
            }
            let mut ranges = Vec::new();
            for &n in &layer.blocks {
                let end = next.saturating_add(usize::try_from(n).unwrap_or(usize::MAX));
                ranges.push(next..end);
                next = end;
            }
            blocks.push(ranges);
        }
        if next > bytes.len() {
            return Err(bad(format!(
                "is truncated: its header promises {} bytes of histograms, the file has {}; \
                 render the part again",
                next - body,
                bytes.len() - body
            )));
        }
        if next < bytes.len() {
            return Err(bad(format!(
                "has {} bytes past its histograms: it is damaged; render the part again",
                bytes.len() - next
            )));
        }
        Ok(Part {
            path: path.to_path_buf(),
            header,
            bytes,
            blocks,
        })
    }

    /// Adds block `block` of layer `layer` into `sums`, which holds that block's cells.
    ///
    /// # Errors
    /// [`Error::Usage`] naming the file when the block does not decode to its cells.
    pub fn add_block(&self, layer: usize, block: usize, sums: LayerSums<'_>) -> Result<()> {
        let damaged = |why: &str| {
            Error::Usage(format!(
                "{}: block {block} of histogram {layer} is damaged ({why}); render the part again",
                self.path.display()
            ))
        };
        let range = self.blocks[layer][block].clone();
        let raw =
            zstd::stream::decode_all(&self.bytes[range]).map_err(|e| damaged(&e.to_string()))?;
        let mut r = Varints { bytes: &raw, at: 0 };
        let ok = match sums {
            LayerSums::Counts(c) => add_cells(&mut r, c, |s, v, _| {
                *s = s.saturating_add(u32::try_from(v).unwrap_or(u32::MAX));
                Some(())
            }),
            LayerSums::Colour(c) => add_cells(&mut r, c, |s, v, r| {
                s[0] = s[0].saturating_add(v);
                for s in &mut s[1..] {
                    *s = s.saturating_add(r.next()?);
                }
                Some(())
            }),
        };
        if ok.is_none() || r.at != raw.len() {
            return Err(damaged("its cells do not match the raster"));
        }
        Ok(())
    }

    /// The compressed bytes of the part's histograms.
    pub fn histogram_bytes(&self) -> u64 {
        self.blocks.iter().flatten().map(|r| r.len() as u64).sum()
    }
}

/// Adds a block's cells into `sums`: `add` adds a cell whose count is `v` (reading the rest of
/// its numbers); a run of empty cells is skipped. `None` when the cells do not fit `sums`.
fn add_cells<T>(
    r: &mut Varints<'_>,
    sums: &mut [T],
    add: impl Fn(&mut T, u64, &mut Varints<'_>) -> Option<()>,
) -> Option<()> {
    let mut i = 0;
    while i < sums.len() {
        let v = r.next()?;
        if v == 0 {
            let run = usize::try_from(r.next()?).ok()?.checked_add(1)?;
            i = i.checked_add(run).filter(|&end| end <= sums.len())?;
        } else {
            add(&mut sums[i], v, r)?;
            i += 1;
        }
    }
    Some(())
}

/// A reader of LEB128 varints.
struct Varints<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Varints<'_> {
    #[inline(always)]
    fn next(&mut self) -> Option<u64> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let b = *self.bytes.get(self.at)?;
            self.at += 1;
            v |= u64::from(b & 0x7f) << shift;
            if b < 0x80 {
                return Some(v);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> PartHeader {
        PartHeader {
            format: 0,
            nimbus: "test".into(),
            scene_path: "s.ron".into(),
            scene_sha256: "ab".into(),
            scene_text: "()".into(),
            frame: 3,
            width: 4,
            height: 2,
            points: 10,
            seed: 1,
            part: 1,
            parts: 2,
            layers: Vec::new(),
        }
    }

    #[test]
    fn parts_round_trip_and_refuse_truncation() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.nhist");
        // More than one block, values of every varint length.
        let n = BLOCK_CELLS + 5;
        let counts: Vec<u32> = (0..n as u32)
            .map(|i| i.wrapping_mul(2_654_435_761) >> (i % 32))
            .collect();
        let mut counts = counts;
        // A long run of empty cells across the blocks' boundary.
        counts[BLOCK_CELLS - 3000..BLOCK_CELLS + 2].fill(0);
        let mut colour = vec![[0u64; 4]; 9];
        colour[1] = [3, 700, u64::MAX, 0];
        colour[8] = [1, 0, 0, 255];
        let layers = [
            (n as u32, 1, LayerCells::Counts(&counts)),
            (9, 1, LayerCells::Colour(&colour)),
        ];
        write_part(&path, header(), &layers).unwrap();
        let part = Part::read(&path).unwrap();
        assert_eq!(part.header.format, NHIST_FORMAT);
        assert_eq!(part.header.layers[0].blocks.len(), 2);
        let mut sums = vec![1u32; n];
        for b in 0..2 {
            let range = b * BLOCK_CELLS..((b + 1) * BLOCK_CELLS).min(n);
            part.add_block(0, b, LayerSums::Counts(&mut sums[range]))
                .unwrap();
        }
        let want: Vec<u32> = counts.iter().map(|c| c.saturating_add(1)).collect();
        assert_eq!(sums, want);
        let mut c = vec![[0u64; 4]; 9];
        part.add_block(1, 0, LayerSums::Colour(&mut c)).unwrap();
        assert_eq!(c, colour);
        // A block of other cells than the raster's is refused.
        let mut short = vec![[0u64; 4]; 8];
        assert!(part.add_block(1, 0, LayerSums::Colour(&mut short)).is_err());
        // Cut short, or with bytes past the end: refused, naming the file.
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        let e = Part::read(&path).unwrap_err().to_string();
        assert!(e.contains("p.nhist") && e.contains("truncated"), "{e}");
        std::fs::write(&path, [&bytes[..], b"xy"].concat()).unwrap();
        let e = Part::read(&path).unwrap_err().to_string();
        assert!(e.contains("2 bytes past"), "{e}");
        std::fs::write(&path, &bytes[..20]).unwrap();
        assert!(
            Part::read(&path)
                .unwrap_err()
                .to_string()
                .contains("truncated")
        );
        // A flipped byte inside a block fails the block's checksum when it is decoded.
        let mut flipped = bytes.clone();
        let last = flipped.len() - 12;
        flipped[last] ^= 0x55;
        std::fs::write(&path, &flipped).unwrap();
        let part = Part::read(&path).unwrap();
        let mut c = vec![[0u64; 4]; 9];
        let e = part
            .add_block(1, 0, LayerSums::Colour(&mut c))
            .unwrap_err()
            .to_string();
        assert!(e.contains("damaged"), "{e}");
        std::fs::write(&path, b"PNG other").unwrap();
        assert!(
            Part::read(&path)
                .unwrap_err()
                .to_string()
                .contains("not a nimbus histogram part")
        );
    }
}
