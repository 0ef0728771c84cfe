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
//! and cleared: a rare, predictable branch. Wide sums could overflow after 2^32 / 255 hits, so a
//! worker flushes into the merged histogram (u64 sums) every [`ColourKernel::FLUSH_POINTS`]
//! points.

use super::chaos::{BATCH_STEPS, ChaosJob, Histogram, Kernel, LANES, PackedMap, Select};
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
    /// Which blocks of [`WIDE_BLOCK`] wide cells hold anything: a flush reads only those (on a
    /// large raster few cells ever spill, and reading the rest would fault in zero pages).
    dirty: Vec<bool>,
}

/// Wide cells per dirty flag (a 16 KiB stretch).
const WIDE_BLOCK: usize = 1024;

/// Adds a packed cell's four fields into a wide cell.
#[inline]
fn spill(cell: u64, wide: &mut [u32; 4]) {
    for (k, w) in wide.iter_mut().enumerate() {
        *w += ((cell >> (16 * k)) & 0xffff) as u32;
    }
}

impl<S: Select> Kernel for ColourKernel<'_, S> {
    type Local = ColourLocal;
    const FLUSH_POINTS: u64 = 1 << 24;

    fn local(&self) -> ColourLocal {
        let n = self.job.width as usize * self.job.height as usize + 1;
        ColourLocal {
            packed: vec![0; n],
            wide: vec![[0; 4]; n],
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
                    spill(*cell, &mut local.wide[i as usize]);
                    local.dirty[i as usize / WIDE_BLOCK] = true;
                    *cell = 0;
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

    fn flush(&self, merged: &mut Histogram, local: &mut ColourLocal) {
        let sums = merged.colour.as_mut().expect("a colour histogram");
        let n = merged.counts.len();
        let blocks = merged
            .counts
            .chunks_mut(WIDE_BLOCK)
            .zip(sums.chunks_mut(WIDE_BLOCK));
        for (b, (counts, sums)) in blocks.enumerate() {
            let start = b * WIDE_BLOCK;
            let packed = &mut local.packed[start..(start + WIDE_BLOCK).min(n)];
            let dirty = std::mem::take(&mut local.dirty[b]);
            for (k, ((count, sum), cell)) in counts.iter_mut().zip(sums).zip(packed).enumerate() {
                let mut total = [0u32; 4];
                if dirty {
                    total = std::mem::take(&mut local.wide[start + k]);
                }
                spill(std::mem::take(cell), &mut total);
                *count = count.saturating_add(total[0]);
                for ch in 0..3 {
                    sum[ch] += u64::from(total[ch + 1]);
                }
            }
        }
        // The dump slot past the raster.
        local.packed[n] = 0;
        if let Some(d) = local.dirty.last_mut() {
            *d = false;
        }
        local.wide[n] = [0; 4];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
