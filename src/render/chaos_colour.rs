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
//! Speed: a worker's private histogram is a [`ColourSums`]: one u64 per pixel holding four
//! 16-bit fields (count, r, g, b), so a hit is a single add of a packed increment into one
//! 8-byte cell (the grey kernel's cell is 4 bytes), spilled into wide cells when it fills (see
//! `colour_sums.rs`). Nothing can overflow before the end of the frame, so each worker merges
//! once, and the first to finish hands its sums over as the merged histogram's.

use super::chaos::{BATCH_STEPS, ChaosJob, Histogram, Kernel, LANES, PackedMap, Raster, Select};
use super::colour_sums::ColourSums;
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

impl<S: Select> Kernel for ColourKernel<'_, S> {
    type Local = ColourSums;
    // Wide cells move to the overflow list before they could overflow: no flush until the end.
    const FLUSH_POINTS: u64 = u64::MAX;

    fn local(&self) -> ColourSums {
        ColourSums::zeroed(self.job.width as usize * self.job.height as usize)
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, local: &mut ColourSums) {
        let w = self.job.width;
        let (wf, hf) = (self.job.width as f32, self.job.height as f32);
        let dump = local.len() as u32;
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
            local.hits(&index[..take], &colour[..take]);
            remaining -= take as u64;
            for l in 0..LANES {
                if !(lanes.x[l].is_finite() && lanes.y[l].is_finite()) {
                    self.restart(rng, &mut lanes, l);
                }
            }
        }
    }

    fn flush(&self, merged: &mut Histogram, local: ColourSums) {
        flush_colour(merged, &local);
    }

    fn first(&self, raster: &Raster, local: ColourSums) -> Histogram {
        colour_histogram(raster, local)
    }
}

/// Adds a worker's colour sums (and their counts) into the merged histogram. Shared with the 3-D
/// kernel.
pub(super) fn flush_colour(merged: &mut Histogram, local: &ColourSums) {
    let sums = merged.colour.as_mut().expect("a colour histogram");
    sums.merge(local, &mut merged.counts);
}

/// A worker's colour sums as the merged histogram: its counts are read out, its sums kept as they
/// are. Shared with the 3-D kernel.
pub(super) fn colour_histogram(raster: &Raster, local: ColourSums) -> Histogram {
    Histogram {
        width: raster.width,
        height: raster.height,
        counts: local.counts(),
        colour: Some(local),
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
