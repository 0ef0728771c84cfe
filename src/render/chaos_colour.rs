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
//! A worker's private cells are four u32 (count, r, g, b) side by side, so a hit touches one
//! 16-byte cell; the colour sums could overflow after 2^32 / 255 hits, so a worker flushes
//! into the merged histogram (u64 sums) every [`ColourKernel::FLUSH_POINTS`] points.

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

/// The colour kernel of one job.
pub(super) struct ColourKernel<'a, S> {
    job: &'a ChaosJob<'a>,
    maps: &'a [PackedMap],
    colours: Vec<PackedColour>,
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
            maps,
            colours: colours.iter().map(PackedColour::new).collect(),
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
        (lanes.x[l], lanes.y[l]) = self.maps[k].apply(lanes.x[l], lanes.y[l]);
        let m = &self.colours[k];
        let c = &mut lanes.c[l];
        c[0] = m.keep * c[0] + m.add[0];
        c[1] = m.keep * c[1] + m.add[1];
        c[2] = m.keep * c[2] + m.add[2];
    }
}

/// A channel in [0, 1] rounded to 0..=255.
#[inline(always)]
pub(super) fn level(v: f32) -> u32 {
    (v * 255.0 + 0.5) as u32
}

impl<S: Select> Kernel for ColourKernel<'_, S> {
    type Local = Vec<[u32; 4]>;
    const FLUSH_POINTS: u64 = 1 << 24;

    fn local(&self) -> Vec<[u32; 4]> {
        vec![[0; 4]; self.job.width as usize * self.job.height as usize + 1]
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, hist: &mut Vec<[u32; 4]>) {
        let w = self.job.width;
        let (wf, hf) = (self.job.width as f32, self.job.height as f32);
        let dump = (hist.len() - 1) as u32;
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
        let mut colour = [0u32; LANES * BATCH_STEPS];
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
                    colour[s * LANES + l] = level(c[0]) | level(c[1]) << 8 | level(c[2]) << 16;
                }
            }
            let take = (steps * LANES).min(remaining as usize);
            for (&i, &q) in index[..take].iter().zip(&colour[..take]) {
                let cell = &mut hist[i as usize];
                cell[0] = cell[0].wrapping_add(1);
                cell[1] = cell[1].wrapping_add(q & 0xff);
                cell[2] = cell[2].wrapping_add((q >> 8) & 0xff);
                cell[3] = cell[3].wrapping_add(q >> 16);
            }
            remaining -= take as u64;
            for l in 0..LANES {
                if !(lanes.x[l].is_finite() && lanes.y[l].is_finite()) {
                    self.restart(rng, &mut lanes, l);
                }
            }
        }
    }

    fn flush(&self, merged: &mut Histogram, local: &mut Vec<[u32; 4]>) {
        flush_colour(merged, local);
    }
}

/// Adds a worker's private colour cells (count, r, g, b) into the merged histogram and clears
/// them (the last cell is the dump slot). Shared with the 3-D kernel.
pub(super) fn flush_colour(merged: &mut Histogram, local: &mut [[u32; 4]]) {
    let body = local.len() - 1;
    let sums = merged.colour.as_mut().expect("a colour histogram");
    for ((count, sum), cell) in merged.counts.iter_mut().zip(sums).zip(&local[..body]) {
        *count = count.saturating_add(cell[0]);
        for ch in 0..3 {
            sum[ch] += u64::from(cell[ch + 1]);
        }
    }
    local.fill([0; 4]);
}
