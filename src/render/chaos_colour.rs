//! The colour chaos game: walkers on (x, y, r, g, b), the joint maps of the colour IFS.
//!
//! Each step applies a map's spatial part to the position and its colour part
//! c -> (1 - s) c + s C to the walker's linear-light colour, with the same random draw: the map
//! is one affine map of R^5 with a block-diagonal linear part. A hit adds 1 to its pixel's
//! count and the colour, rounded to 0..=255 per channel, to the pixel's three sums. Integer
//! sums do not depend on the order of addition, so the frame is the same for any thread count;
//! the rounding (at most half a level per hit, averaging out over many hits of varied colour)
//! is the price.
//!
//! Speed: a worker's private cell is one u64 holding four 16-bit fields (count, r, g, b), so a
//! hit is a single add of a packed increment into one 8-byte cell (the grey kernel's cell is
//! 4 bytes). A field cannot carry into the next while the count is at most 257 (257 x 255 =
//! 65535), so a cell that reaches 257 hits is spilled into the worker's wide cells (four u32)
//! and cleared: a rare, predictable branch kept out of line. A wide cell's sums could overflow
//! after 2^32 / 255 hits, so a wide cell that reaches [`WIDE_LIMIT`] hits is moved, as u64
//! sums, to the worker's short overflow list (at most one entry per 2^24 points). Nothing can
//! overflow before the end of the frame, so a worker flushes into the merged histogram once:
//! a flush walks the whole raster (a 4096² colour raster is 576 MB of cells), and the earlier
//! every-2^24-points flush cost a 60-million-point render at 4096² three extra walks.

use super::chaos::{BATCH_STEPS, ChaosJob, Histogram, Kernel, LANES, PackedMap, Raster, Select};
use crate::geom::{ColourMap, fixed_point};
use crate::rng::WyRand;

/// A colour map packed for the inner loop: c -> keep * c + add.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(16))]
pub(super) struct PackedColour {
    pub(super) keep: f32,
    pub(super) add: [f32; 3],
}

impl PackedColour {
    pub(super) fn new(m: &ColourMap) -> Self {
        Self {
            keep: (1.0 - m.blend) as f32,
            add: m.colour.map(|c| (m.blend * c) as f32),
        }
    }
}

/// A walker's starting state: a fixed point of one joint map (its spatial fixed point, in
/// pixels, and its colour), which lies on the joint attractor.
#[derive(Debug, Clone, Copy)]
struct Start {
    x: f32,
    y: f32,
    colour: [f32; 3],
}

/// A joint map, its spatial and colour parts side by side: one lookup per step.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct JointMap {
    spatial: PackedMap,
    colour: PackedColour,
}

/// The colour kernel of one job.
pub(super) struct ColourKernel<'a, S> {
    job: &'a ChaosJob<'a>,
    maps: Vec<JointMap>,
    starts: Vec<Start>,
    sel: &'a S,
}

impl<'a, S: Select> ColourKernel<'a, S> {
    pub(super) fn new(
        job: &'a ChaosJob<'a>,
        maps: &'a [PackedMap],
        colours: &[ColourMap],
        sel: &'a S,
    ) -> Self {
        let to_px = job.world_to_pixel;
        let mut starts: Vec<Start> = job
            .maps
            .iter()
            .zip(colours)
            .filter_map(|(m, c)| {
                let p = to_px.transform_point2(fixed_point(m)?);
                p.is_finite().then(|| Start {
                    x: p.x as f32,
                    y: p.y as f32,
                    colour: c.colour.map(|v| v as f32),
                })
            })
            .collect();
        if starts.is_empty() {
            starts.push(Start {
                x: 0.0,
                y: 0.0,
                colour: colours
                    .first()
                    .map_or([1.0; 3], |c| c.colour.map(|v| v as f32)),
            });
        }
        Self {
            job,
            maps: maps
                .iter()
                .zip(colours)
                .map(|(&spatial, c)| JointMap {
                    spatial,
                    colour: PackedColour::new(c),
                })
                .collect(),
            starts,
            sel,
        }
    }
}

/// Walker state of the interleaved lanes.
struct Lanes {
    x: [f32; LANES],
    y: [f32; LANES],
    c: [[f32; 3]; LANES],
}

impl<S: Select> ColourKernel<'_, S> {
    fn restart(&self, rng: &mut WyRand, lanes: &mut Lanes, l: usize) {
        let s = self.starts[(rng.next_u64() % self.starts.len() as u64) as usize];
        lanes.x[l] = s.x;
        lanes.y[l] = s.y;
        lanes.c[l] = s.colour;
    }

    /// One step of lane `l`.
    #[inline(always)]
    fn step(&self, rng: &mut WyRand, lanes: &mut Lanes, l: usize) {
        let k = self.sel.pick(rng.next_u64());
        let joint = &self.maps[k];
        (lanes.x[l], lanes.y[l]) = joint.spatial.apply(lanes.x[l], lanes.y[l]);
        let m = &joint.colour;
        let c = &mut lanes.c[l];
        c[0] = m.keep * c[0] + m.add[0];
        c[1] = m.keep * c[1] + m.add[1];
        c[2] = m.keep * c[2] + m.add[2];
    }
}

/// A channel in [0, 1] rounded to 0..=255 (to nearest, ties to even): adding 2^23 leaves the
/// rounded integer in the low mantissa bits, which is cheaper than a saturating float-to-int
/// cast and exact on every IEEE 754 machine.
#[inline(always)]
pub(super) fn level(v: f32) -> u64 {
    // v <= 1 (a convex combination of colours in [0, 1]), so v * 255 < 255.5.
    u64::from((v * 255.0 + 8_388_608.0).to_bits() & 0xff)
}

/// Hits after which a packed cell must be spilled: one more could carry a colour field.
const SPILL_AT: u64 = 257;

/// A worker's private histogram: packed cells (with a dump slot past the raster) and the wide
/// cells they spill into.
pub(super) struct ColourLocal {
    packed: Vec<u64>,
    wide: Vec<[u32; 4]>,
    /// Wide cells that reached [`WIDE_LIMIT`] hits: (pixel, count and sums).
    overflow: Vec<(u32, [u64; 4])>,
    /// Which blocks of [`WIDE_BLOCK`] wide cells hold anything: a flush reads only those (on a
    /// large raster few cells ever spill, and reading the rest would fault in zero pages).
    dirty: Vec<bool>,
}

/// Wide cells per dirty flag (a 16 KiB stretch).
const WIDE_BLOCK: usize = 1024;

/// Hits at which a wide cell moves to the overflow list: one more spill (at most 257 hits of
/// colour at most 255) keeps its sums below 2^32, as (2^24 + 257) x 255 < 2^32.
const WIDE_LIMIT: u32 = 1 << 24;

/// Adds a packed cell's four fields into a wide cell.
#[inline]
fn spill(cell: u64, wide: &mut [u32; 4]) {
    for (k, w) in wide.iter_mut().enumerate() {
        *w += ((cell >> (16 * k)) & 0xffff) as u32;
    }
}

impl ColourLocal {
    /// Spills a full packed cell into its wide cell (out of line: it is rare, and keeping it out
    /// of the hit loop keeps that loop small).
    #[cold]
    #[inline(never)]
    fn spill_at(&mut self, i: usize) {
        let wide = &mut self.wide[i];
        spill(std::mem::take(&mut self.packed[i]), wide);
        self.dirty[i / WIDE_BLOCK] = true;
        if wide[0] >= WIDE_LIMIT {
            self.overflow
                .push((i as u32, std::mem::take(wide).map(u64::from)));
        }
    }
}

impl<S: Select> Kernel for ColourKernel<'_, S> {
    type Local = ColourLocal;
    // Wide cells move to the overflow list before they could overflow: no flush until the end.
    const FLUSH_POINTS: u64 = u64::MAX;

    fn local(&self) -> ColourLocal {
        let n = self.job.width as usize * self.job.height as usize + 1;
        ColourLocal {
            packed: vec![0; n],
            wide: vec![[0; 4]; n],
            overflow: Vec::new(),
            dirty: vec![false; n.div_ceil(WIDE_BLOCK)],
        }
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, local: &mut ColourLocal) {
        let w = self.job.width;
        let (wf, hf) = (self.job.width as f32, self.job.height as f32);
        let dump = (local.packed.len() - 1) as u32;
        let mut lanes = Lanes {
            x: [0.0; LANES],
            y: [0.0; LANES],
            c: [[0.0; 3]; LANES],
        };
        for l in 0..LANES {
            self.restart(rng, &mut lanes, l);
        }
        for _ in 0..self.job.warmup {
            for l in 0..LANES {
                self.step(rng, &mut lanes, l);
            }
        }
        let mut index = [0u32; LANES * BATCH_STEPS];
        let mut colour = [0u64; LANES * BATCH_STEPS];
        let mut remaining = n;
        while remaining > 0 {
            let steps = (remaining as usize).div_ceil(LANES).min(BATCH_STEPS);
            for s in 0..steps {
                for l in 0..LANES {
                    self.step(rng, &mut lanes, l);
                    let (x, y) = (lanes.x[l], lanes.y[l]);
                    // NaN fails every comparison, so a non-finite point goes to the dump slot.
                    let inside = x >= 0.0 && x < wf && y >= 0.0 && y < hf;
                    index[s * LANES + l] = if inside {
                        (y as u32) * w + (x as u32)
                    } else {
                        dump
                    };
                    let c = lanes.c[l];
                    colour[s * LANES + l] =
                        1 | level(c[0]) << 16 | level(c[1]) << 32 | level(c[2]) << 48;
                }
            }
            let take = (steps * LANES).min(remaining as usize);
            for (&i, &q) in index[..take].iter().zip(&colour[..take]) {
                let cell = &mut local.packed[i as usize];
                *cell += q;
                if *cell & 0xffff == SPILL_AT {
                    local.spill_at(i as usize);
                }
            }
            remaining -= take as u64;
            for l in 0..LANES {
                if !(lanes.x[l].is_finite() && lanes.y[l].is_finite()) {
                    self.restart(rng, &mut lanes, l);
                }
            }
        }
    }

    fn flush(&self, merged: &mut Histogram, local: ColourLocal) {
        let sums = merged.colour.as_mut().expect("a colour histogram");
        local.for_each_cell(|i, total| {
            merged.counts[i] = merged.counts[i].saturating_add(total[0]);
            for ch in 0..3 {
                sums[i][ch] += u64::from(total[ch + 1]);
            }
        });
        local.add_overflow(&mut merged.counts, sums);
    }

    fn first(&self, raster: &Raster, local: ColourLocal) -> Histogram {
        into_histogram(raster, local)
    }
}

impl ColourLocal {
    /// Calls `f` with every raster cell's total (count, r, g, b) in pixel order: its packed
    /// cell plus, in a block that spilled, its wide cell. The dump slot is skipped.
    fn for_each_cell(&self, mut f: impl FnMut(usize, [u32; 4])) {
        let n = self.packed.len() - 1;
        for (b, packed) in self.packed[..n].chunks(WIDE_BLOCK).enumerate() {
            let start = b * WIDE_BLOCK;
            let wide = self.dirty[b].then(|| &self.wide[start..start + packed.len()]);
            for (k, &cell) in packed.iter().enumerate() {
                let mut total = wide.map_or([0; 4], |w| w[k]);
                spill(cell, &mut total);
                f(start + k, total);
            }
        }
    }

    /// Adds the overflow list into merged counts and sums.
    fn add_overflow(&self, counts: &mut [u32], sums: &mut [[u64; 3]]) {
        for &(i, total) in &self.overflow {
            let i = i as usize;
            if i < counts.len() {
                let count = u32::try_from(total[0]).unwrap_or(u32::MAX);
                counts[i] = counts[i].saturating_add(count);
                for ch in 0..3 {
                    sums[i][ch] += total[ch + 1];
                }
            }
        }
    }
}

/// A worker's private histogram as a merged one, written in one sequential pass into fresh
/// vectors (each of their pages is faulted in once, by a write).
fn into_histogram(raster: &Raster, local: ColourLocal) -> Histogram {
    let n = local.packed.len() - 1;
    let mut counts = Vec::with_capacity(n);
    let mut sums = Vec::with_capacity(n);
    local.for_each_cell(|_, total| {
        counts.push(total[0]);
        sums.push([1, 2, 3].map(|ch| u64::from(total[ch])));
    });
    local.add_overflow(&mut counts, &mut sums);
    Histogram {
        width: raster.width,
        height: raster.height,
        counts,
        colour: Some(sums),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wide_cell_near_overflow_moves_to_the_overflow_list_and_nothing_is_lost() {
        let n = 3;
        let mut local = ColourLocal {
            packed: vec![0; n],
            wide: vec![[0; 4]; n],
            overflow: Vec::new(),
            dirty: vec![false; 1],
        };
        // Pixel 1 has already spilled just under the limit; its packed cell now spills 257 more
        // hits of colour (255, 1, 0) on top.
        let before = WIDE_LIMIT - 100;
        local.wide[1] = [before, before * 255, 0, before * 3];
        local.packed[1] = SPILL_AT | (SPILL_AT * 255) << 16 | SPILL_AT << 32;
        local.packed[0] = 2 | 510 << 48;
        local.spill_at(1);
        assert_eq!(local.wide[1], [0; 4]);
        assert_eq!(local.overflow.len(), 1);
        let raster = Raster {
            width: 2,
            height: 1,
            points: 0,
            seed: 0,
            frame: 0,
            threads: 1,
            colour: true,
        };
        let merged = into_histogram(&raster, local);
        let total = u64::from(before) + SPILL_AT;
        assert_eq!(merged.counts, [2, total as u32]);
        let sums = merged.colour.as_ref().unwrap();
        assert_eq!(sums[0], [0, 0, 510]);
        assert_eq!(sums[1], [total * 255, SPILL_AT, u64::from(before) * 3]);
    }

    #[test]
    fn levels_round_to_nearest() {
        assert_eq!(level(0.0), 0);
        assert_eq!(level(1.0), 255);
        assert_eq!(level(0.5), 128);
        assert_eq!(level(0.2 / 255.0), 0);
        assert_eq!(level(0.6 / 255.0), 1);
        assert_eq!(level(254.6 / 255.0), 255);
    }
}
