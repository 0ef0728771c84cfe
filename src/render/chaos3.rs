//! The 3-D chaos game: walkers in R³, projected by a camera into the same histograms as the 2-D
//! kernel (density is emission along the line of sight), with or without colour.
//!
//! The maps are conjugated into the camera's homogeneous pixel space (see
//! [`crate::geom::camera::Projection`]) and packed as f32, so a step is twelve multiply-adds,
//! plus one reciprocal for a perspective camera. Chunks, streams, lanes, the colour part
//! c -> (1 - s) c + s C and the integer merge are those of the 2-D kernels ([`super::chaos`],
//! [`super::chaos_colour`]), so a frame is byte-identical for any thread count.
//!
//! Fog: a point at depth z is drawn with probability 2^(-(z - reference) / halving) (capped at 1),
//! decided by one more draw from the chunk's stream and computed with basic arithmetic only, so
//! fogged frames stay byte-identical too.

use glam::DAffine3;

use super::cells::Cells;
use super::chaos::{
    Alias, BATCH_STEPS, Kernel, Raster, Select, Uniform, counts_histogram, flush_counts, run_with,
};
use super::chaos_colour::{PackedColour, colour_histogram, flush_colour, level};
use super::colour_sums::ColourSums;
use super::{Histogram, LANES, Progress};
use crate::geom::camera::Projection;
use crate::geom::space::fixed_point3;
use crate::geom::{ColourMap, is_uniform};
use crate::rng::WyRand;
use crate::{Error, Result};

/// Depth fog: the weight of a point halves every `halving` world units beyond `reference`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fog {
    /// Depth (along the view direction) at which points have full weight.
    pub reference: f64,
    /// Distance over which the weight halves (> 0).
    pub halving: f64,
}

/// Everything the 3-D chaos game needs for one frame.
#[derive(Debug, Clone)]
pub struct ChaosJob3<'a> {
    /// The maps in world coordinates.
    pub maps: &'a [DAffine3],
    /// Their selection probabilities.
    pub probabilities: &'a [f64],
    /// The camera's projection onto this raster.
    pub projection: Projection,
    /// Optional depth fog.
    pub fog: Option<Fog>,
    /// Raster width in pixels (supersampling included).
    pub width: u32,
    /// Raster height in pixels.
    pub height: u32,
    /// Points to plot (after warm-up).
    pub points: u64,
    /// Steps each walker discards before plotting.
    pub warmup: u32,
    /// The scene's seed.
    pub seed: u64,
    /// Frame index.
    pub frame: u64,
    /// Worker threads.
    pub threads: usize,
    /// The colour part of each map (same order as `maps`), or `None` for counts only.
    pub colours: Option<&'a [ColourMap]>,
}

/// One affine map of R³ packed as f32: (x, y, z) -> M (x, y, z) + t.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(64))]
pub struct PackedMap3 {
    m: [f32; 9],
    t: [f32; 3],
}

impl PackedMap3 {
    /// Packs a map (already in the camera's pixel space) as f32.
    pub fn from_affine(a: &DAffine3) -> Self {
        Self {
            m: a.matrix3.to_cols_array().map(|v| v as f32),
            t: a.translation.to_array().map(|v| v as f32),
        }
    }

    #[inline(always)]
    fn apply(&self, p: [f32; 3]) -> [f32; 3] {
        let (m, [x, y, z]) = (&self.m, p);
        [
            m[0] * x + m[3] * y + m[6] * z + self.t[0],
            m[1] * x + m[4] * y + m[7] * z + self.t[1],
            m[2] * x + m[5] * y + m[8] * z + self.t[2],
        ]
    }
}

/// A walker's starting state: the fixed point of one map (in the camera's pixel space) and
/// that map's colour, a point of the joint attractor.
#[derive(Debug, Clone, Copy)]
struct Start {
    p: [f32; 3],
    colour: [f32; 3],
}

/// Runs the 3-D chaos game and returns the merged histogram (with colour sums when the job has
/// colours).
///
/// # Errors
/// [`Error::Interrupted`] on cancellation, [`Error::Usage`] for an empty raster or no maps.
pub fn run_chaos3(job: &ChaosJob3<'_>, progress: &dyn Progress) -> Result<Histogram> {
    if job.width == 0 || job.height == 0 || job.maps.is_empty() {
        return Err(Error::Usage("empty raster or no maps".into()));
    }
    let to_clip = job.projection.to_clip;
    let from_clip = to_clip.inverse();
    let maps: Vec<PackedMap3> = job
        .maps
        .iter()
        .map(|m| PackedMap3::from_affine(&(to_clip * *m * from_clip)))
        .collect();
    let colour_of = |i: usize| {
        job.colours
            .and_then(|c| c.get(i))
            .map_or([1.0; 3], |c| c.colour.map(|v| v as f32))
    };
    let mut starts: Vec<Start> = job
        .maps
        .iter()
        .enumerate()
        .filter_map(|(i, m)| {
            let p = to_clip.transform_point3(fixed_point3(m)?);
            p.is_finite().then(|| Start {
                p: p.to_array().map(|v| v as f32),
                colour: colour_of(i),
            })
        })
        .collect();
    if starts.is_empty() {
        starts.push(Start {
            p: [0.0; 3],
            colour: colour_of(0),
        });
    }
    let colours: Vec<PackedColour> = job
        .colours
        .map_or_else(Vec::new, |c| c.iter().map(PackedColour::new).collect());
    let raster = Raster {
        width: job.width,
        height: job.height,
        points: job.points,
        seed: job.seed,
        frame: job.frame,
        threads: job.threads,
        colour: job.colours.is_some(),
    };
    let (maps, colours, starts) = (&maps[..], &colours[..], &starts[..]);
    if is_uniform(job.probabilities) {
        let sel = Uniform {
            n: maps.len() as u64,
        };
        walk(job, maps, colours, starts, &sel, &raster, progress)
    } else {
        let sel = Alias::new(job.probabilities);
        walk(job, maps, colours, starts, &sel, &raster, progress)
    }
}

/// Runs the walkers of `job` with the map selector `sel`.
fn walk<S: Select>(
    job: &ChaosJob3<'_>,
    maps: &[PackedMap3],
    colours: &[PackedColour],
    starts: &[Start],
    sel: &S,
    raster: &Raster,
    progress: &dyn Progress,
) -> Result<Histogram> {
    Walk {
        job,
        maps,
        colours,
        starts,
        sel,
    }
    .dispatch(raster, progress)
}

/// The walkers of one job; `run` is specialised for the projection, the fog and the colour.
struct Walk<'a, S> {
    job: &'a ChaosJob3<'a>,
    maps: &'a [PackedMap3],
    colours: &'a [PackedColour],
    starts: &'a [Start],
    sel: &'a S,
}

/// The counting kernel (`COLOUR` false) or the colour kernel, for one projection and fog.
struct Kernel3<'a, S, const P: bool, const F: bool, const C: bool>(&'a Walk<'a, S>);

impl<S: Select> Walk<'_, S> {
    fn dispatch(&self, raster: &Raster, progress: &dyn Progress) -> Result<Histogram> {
        macro_rules! go {
            ($p:literal, $f:literal) => {
                if raster.colour {
                    run_with(raster, &Kernel3::<S, $p, $f, true>(self), progress)
                } else {
                    run_with(raster, &Kernel3::<S, $p, $f, false>(self), progress)
                }
            };
        }
        match (self.job.projection.perspective, self.job.fog.is_some()) {
            (false, false) => go!(false, false),
            (false, true) => go!(false, true),
            (true, false) => go!(true, false),
            (true, true) => go!(true, true),
        }
    }

    /// Draws `n` points of one chunk, handing each batch of pixel indices (the dump slot for
    /// points outside) and packed colour increments (see [`ColourSums`]) to `hits`.
    #[inline(always)]
    fn run<const PERSPECTIVE: bool, const FOG: bool, const COLOUR: bool>(
        &self,
        rng: &mut WyRand,
        n: u64,
        dump: u32,
        mut hits: impl FnMut(&[u32], &[u64]),
    ) {
        let job = self.job;
        let w = job.width;
        let (wf, hf) = (job.width as f32, job.height as f32);
        let near = job.projection.near.max(-f64::from(f32::MAX)) as f32;
        let (fog_ref, fog_rate) = job.fog.map_or((0.0, 0.0), |f| {
            (f.reference as f32, (1.0 / f.halving) as f32)
        });
        let mut p = [[0f32; 3]; LANES];
        let mut c = [[0f32; 3]; LANES];
        let restart = |rng: &mut WyRand, p: &mut [f32; 3], c: &mut [f32; 3]| {
            let s = self.starts[(rng.next_u64() % self.starts.len() as u64) as usize];
            (*p, *c) = (s.p, s.colour);
        };
        let step = |rng: &mut WyRand, p: &mut [f32; 3], c: &mut [f32; 3]| {
            let k = self.sel.pick(rng.next_u64());
            *p = self.maps[k].apply(*p);
            if COLOUR {
                let m = &self.colours[k];
                *c = [0, 1, 2].map(|i| m.keep * c[i] + m.add[i]);
            }
        };
        for l in 0..LANES {
            restart(rng, &mut p[l], &mut c[l]);
        }
        for _ in 0..job.warmup {
            for l in 0..LANES {
                step(rng, &mut p[l], &mut c[l]);
            }
        }
        let mut index = [0u32; LANES * BATCH_STEPS];
        let mut colour = [0u64; LANES * BATCH_STEPS];
        let mut remaining = n;
        while remaining > 0 {
            let steps = (remaining as usize).div_ceil(LANES).min(BATCH_STEPS);
            for s in 0..steps {
                for l in 0..LANES {
                    step(rng, &mut p[l], &mut c[l]);
                    let [x, y, z] = p[l];
                    let (px, py) = if PERSPECTIVE {
                        let inv = 1.0 / z;
                        (x * inv, y * inv)
                    } else {
                        (x, y)
                    };
                    // NaN fails every comparison, so a non-finite point goes to the dump slot.
                    let mut inside = px >= 0.0 && px < wf && py >= 0.0 && py < hf;
                    if PERSPECTIVE {
                        inside &= z > near;
                    }
                    if FOG && inside {
                        inside = rng.next_f32() < exp2_neg((z - fog_ref) * fog_rate);
                    }
                    index[s * LANES + l] = if inside {
                        (py as u32) * w + (px as u32)
                    } else {
                        dump
                    };
                    if COLOUR {
                        let q = c[l];
                        colour[s * LANES + l] =
                            1 | level(q[0]) << 16 | level(q[1]) << 32 | level(q[2]) << 48;
                    }
                }
            }
            let take = (steps * LANES).min(remaining as usize);
            hits(&index[..take], &colour[..take]);
            remaining -= take as u64;
            for l in 0..LANES {
                if !p[l].iter().all(|v| v.is_finite()) {
                    restart(rng, &mut p[l], &mut c[l]);
                }
            }
        }
    }
}

impl<S: Select, const P: bool, const F: bool> Kernel for Kernel3<'_, S, P, F, false> {
    type Local = Cells<u32>;
    // A private u32 histogram cannot overflow before it has seen u32::MAX points.
    const FLUSH_POINTS: u64 = u32::MAX as u64;

    fn local(&self) -> Cells<u32> {
        Cells::zeroed(self.0.job.width as usize * self.0.job.height as usize + 1)
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, hist: &mut Cells<u32>) {
        let hist: &mut [u32] = hist;
        let dump = (hist.len() - 1) as u32;
        self.0.run::<P, F, false>(rng, n, dump, |index, _| {
            for &i in index {
                let c = &mut hist[i as usize];
                *c = c.wrapping_add(1);
            }
        });
    }

    fn flush(&self, merged: &mut Histogram, local: Cells<u32>) {
        flush_counts(merged, &local);
    }

    fn first(&self, raster: &Raster, local: Cells<u32>) -> Histogram {
        counts_histogram(raster, local)
    }
}

impl<S: Select, const P: bool, const F: bool> Kernel for Kernel3<'_, S, P, F, true> {
    type Local = ColourSums;
    // Colour sums spill before they could overflow (see `colour_sums.rs`): no flush until the end.
    const FLUSH_POINTS: u64 = u64::MAX;

    fn local(&self) -> ColourSums {
        ColourSums::zeroed(self.0.job.width as usize * self.0.job.height as usize)
    }

    #[inline(never)]
    fn run_chunk(&self, rng: &mut WyRand, n: u64, sums: &mut ColourSums) {
        let dump = sums.len() as u32;
        self.0
            .run::<P, F, true>(rng, n, dump, |index, colour| sums.hits(index, colour));
    }

    fn flush(&self, merged: &mut Histogram, local: ColourSums) {
        flush_colour(merged, &local);
    }

    fn first(&self, raster: &Raster, local: ColourSums) -> Histogram {
        colour_histogram(raster, local)
    }
}

/// 2^(-d), 1 for d <= 0: the fog weight from basic IEEE arithmetic only (a platform's `log2` or
/// `exp2` may round differently, which would break byte-identical frames across machines).
/// Relative error below 2e-5, far under the coin's resolution that matters for a weight.
#[inline(always)]
fn exp2_neg(d: f32) -> f32 {
    if d.is_nan() || d >= 126.0 {
        return 0.0;
    }
    if d <= 0.0 {
        return 1.0;
    }
    let k = d as u32;
    let x = (d - k as f32) * std::f32::consts::LN_2;
    // e^(-x) on [0, ln 2] by its Taylor polynomial to degree 6, in Estrin's form: the terms
    // pair up and the powers are shared, so the chain of dependent operations is four deep
    // instead of Horner's twelve.
    let x2 = x * x;
    let x4 = x2 * x2;
    let p = (1.0 - x)
        + x2 * (0.5 - x * (1.0 / 6.0))
        + x4 * ((1.0 / 24.0 - x * (1.0 / 120.0)) + x2 * (1.0 / 720.0));
    p * f32::from_bits((127 - k) << 23)
}

#[cfg(test)]
mod tests {
    use glam::{DVec2, DVec3};

    use super::*;
    use crate::geom::ColourMap;
    use crate::geom::camera::Camera;
    use crate::geom::space::{Ifs3, SpaceCurve, SpaceCurveSpec};
    use crate::geom::{CurveSpec, Ifs, QuadBezier};
    use crate::render::{ChaosJob, NoProgress, ViewWindow, run_chaos};

    fn cubic(name: &str, p: [[f64; 3]; 4]) -> SpaceCurveSpec {
        SpaceCurveSpec {
            name: name.into(),
            curve: SpaceCurve::Cubic(p.map(DVec3::from)),
            u: 0.45,
            weight: 1.0,
            colours: [[1.0; 3]; 2],
            blend: 0.5,
        }
    }

    fn cloud() -> Ifs3 {
        Ifs3::pool(&[
            cubic(
                "a",
                [
                    [-5.0, 0.0, 0.0],
                    [-2.0, 3.0, 2.0],
                    [2.0, -1.0, 3.0],
                    [5.0, 0.0, 0.0],
                ],
            ),
            cubic(
                "b",
                [
                    [-5.0, 0.0, 4.0],
                    [-1.0, -2.0, 1.0],
                    [1.0, 3.0, 0.0],
                    [5.0, 0.0, 4.0],
                ],
            ),
            cubic(
                "c",
                [
                    [-5.0, 0.0, 0.0],
                    [0.0, 1.0, 1.0],
                    [0.0, -1.0, 3.0],
                    [5.0, 0.0, 4.0],
                ],
            ),
        ])
        .unwrap()
    }

    fn camera(fov: f64) -> Camera {
        Camera {
            target: DVec3::new(0.0, 0.0, 2.0),
            azimuth: 30.0,
            elevation: 20.0,
            distance: 25.0,
            fov,
            width: 14.0,
        }
    }

    fn job<'a>(ifs: &'a Ifs3, cam: &Camera, points: u64, threads: usize) -> ChaosJob3<'a> {
        ChaosJob3 {
            maps: ifs.maps(),
            probabilities: ifs.probabilities(),
            projection: cam.projection(96, 64),
            fog: None,
            colours: None,
            width: 96,
            height: 64,
            points,
            warmup: 40,
            seed: 3,
            frame: 0,
            threads,
        }
    }

    #[test]
    fn same_histogram_for_any_thread_count() {
        let ifs = cloud();
        for fov in [0.0, 35.0] {
            let cam = camera(fov);
            let one = run_chaos3(&job(&ifs, &cam, 600_000, 1), &NoProgress).unwrap();
            let two = run_chaos3(&job(&ifs, &cam, 600_000, 2), &NoProgress).unwrap();
            let three = run_chaos3(&job(&ifs, &cam, 600_000, 3), &NoProgress).unwrap();
            assert_eq!(one, two);
            assert_eq!(one, three);
            assert!(one.total() > 500_000, "fov {fov}: {} inside", one.total());
            let mut j = job(&ifs, &cam, 600_000, 1);
            j.frame = 1;
            assert_ne!(run_chaos3(&j, &NoProgress).unwrap(), one);
        }
    }

    #[test]
    fn colour_sums_are_the_same_for_any_thread_count_and_carry_the_maps_colours() {
        let ifs = cloud();
        let colours: Vec<ColourMap> = (0..ifs.maps().len())
            .map(|i| {
                ColourMap::new(
                    if i % 2 == 0 {
                        [1.0, 0.0, 0.0]
                    } else {
                        [0.0, 0.0, 1.0]
                    },
                    1.0,
                )
            })
            .collect();
        let cam = camera(35.0);
        let mut j = job(&ifs, &cam, 400_000, 1);
        j.colours = Some(&colours);
        let one = run_chaos3(&j, &NoProgress).unwrap();
        j.threads = 3;
        assert_eq!(run_chaos3(&j, &NoProgress).unwrap(), one);
        // Counts match the counting kernel's; with blend 1 every hit is pure red or pure blue.
        j.colours = None;
        let counts = run_chaos3(&j, &NoProgress).unwrap();
        assert_eq!(counts.counts, one.counts);
        let sums = one.colour.as_ref().unwrap();
        let sums: Vec<[u64; 3]> = sums.iter().collect();
        let (r, b): (u64, u64) = sums.iter().fold((0, 0), |(r, b), s| (r + s[0], b + s[2]));
        assert_eq!(sums.iter().map(|s| s[1]).sum::<u64>(), 0);
        assert_eq!(r + b, 255 * one.total());
        assert!(r > one.total() * 255 / 4 && b > one.total() * 255 / 4);
    }

    #[test]
    fn one_curve_stays_within_a_pixel_of_its_projection() {
        let spec = cubic(
            "one",
            [
                [-4.0, 1.0, 0.0],
                [-1.0, 5.0, 3.0],
                [2.0, -3.0, 4.0],
                [4.0, 0.0, 1.0],
            ],
        );
        let ifs = Ifs3::pool(std::slice::from_ref(&spec)).unwrap();
        for fov in [0.0, 40.0] {
            let cam = camera(fov);
            let j = job(&ifs, &cam, 200_000, 1);
            let h = run_chaos3(&j, &NoProgress).unwrap();
            let polyline: Vec<DVec2> = (0..=4000)
                .map(|i| {
                    j.projection
                        .project(spec.curve.eval(f64::from(i) / 4000.0))
                        .unwrap()
                })
                .collect();
            assert!(h.hit_pixels() > 50);
            for (i, &c) in h.counts.iter().enumerate() {
                if c == 0 {
                    continue;
                }
                let centre = DVec2::new((i % 96) as f64 + 0.5, (i / 96) as f64 + 0.5);
                let d = polyline
                    .iter()
                    .map(|q| q.distance(centre))
                    .fold(f64::INFINITY, f64::min);
                // A point within a pixel of the curve lands in a pixel whose centre is at most
                // 1 + sqrt(2)/2 away (plus the polyline's sampling error, far below that).
                assert!(
                    d < 1.0 + std::f64::consts::FRAC_1_SQRT_2,
                    "fov {fov}: pixel {i} is {d} px off"
                );
            }
        }
    }

    #[test]
    fn a_2d_cloud_at_z_0_seen_face_on_lights_the_2d_pixels() {
        let flat = |p: [(f64, f64); 3], name: &str| CurveSpec {
            name: name.into(),
            curve: QuadBezier::new(p[0].into(), p[1].into(), p[2].into()),
            u: 0.5,
            weight: 1.0,
            colours: [[1.0; 3]; 2],
            blend: 0.5,
        };
        let curves = [
            flat([(-10.0, 0.0), (0.0, 1.0), (10.0, 0.0)], "top"),
            flat([(-10.0, -3.0), (0.0, -4.0), (10.0, -3.0)], "bottom"),
            flat([(-10.0, 0.0), (0.0, -1.5), (10.0, -3.0)], "fall"),
            flat([(-10.0, -3.0), (0.0, -1.5), (10.0, 0.0)], "rise"),
        ];
        let two = Ifs::pool(&curves).unwrap();
        let lifted: Vec<SpaceCurveSpec> = curves
            .iter()
            .map(|c| SpaceCurveSpec {
                name: c.name.clone(),
                curve: SpaceCurve::Quadratic(c.curve.points().map(|p| p.extend(0.0))),
                u: c.u,
                weight: c.weight,
                colours: c.colours,
                blend: c.blend,
            })
            .collect();
        let three = Ifs3::pool(&lifted).unwrap();
        let (w, h) = (160, 64);
        let view = ViewWindow::from_centre_width(DVec2::new(0.0, -1.5), 24.0, w, h);
        let h2 = run_chaos(
            &ChaosJob {
                maps: two.maps(),
                probabilities: two.probabilities(),
                world_to_pixel: view.world_to_pixel(w, h),
                width: w,
                height: h,
                points: 400_000,
                warmup: 40,
                seed: 5,
                frame: 0,
                threads: 1,
                colours: None,
            },
            &NoProgress,
        )
        .unwrap();
        let cam = Camera {
            target: DVec3::new(0.0, -1.5, 0.0),
            azimuth: 0.0,
            elevation: 90.0,
            distance: 10.0,
            fov: 0.0,
            width: 24.0,
        };
        let h3 = run_chaos3(
            &ChaosJob3 {
                maps: three.maps(),
                probabilities: three.probabilities(),
                projection: cam.projection(w, h),
                fog: None,
                colours: None,
                width: w,
                height: h,
                points: 400_000,
                warmup: 40,
                seed: 5,
                frame: 0,
                threads: 1,
            },
            &NoProgress,
        )
        .unwrap();
        assert_eq!(h2.total(), h3.total());
        let lit = |hist: &Histogram| hist.counts.iter().map(|&c| c > 0).collect::<Vec<_>>();
        let (a, b) = (lit(&h2), lit(&h3));
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        let both = a.iter().filter(|&&x| x).count();
        // Same lit pixels, up to f32 rounding of walkers near pixel edges.
        assert!(differ * 200 <= both, "{differ} of {both} lit pixels differ");
    }

    #[test]
    fn fog_weight_halves_per_halving_distance() {
        for d in [0.0f32, 0.3, 1.0, 2.5, 7.9, 20.0] {
            let want = (-d).exp2();
            assert!((exp2_neg(d) - want).abs() <= 2e-5 * want, "d {d}");
        }
        assert_eq!(exp2_neg(-3.0), 1.0);
        assert_eq!(exp2_neg(200.0), 0.0);
        assert_eq!(exp2_neg(f32::NAN), 0.0);
    }

    #[test]
    fn fog_thins_far_points_only() {
        let ifs = cloud();
        let cam = camera(35.0);
        let plain = run_chaos3(&job(&ifs, &cam, 400_000, 1), &NoProgress).unwrap();
        let mut j = job(&ifs, &cam, 400_000, 2);
        j.fog = Some(Fog {
            reference: 20.0,
            halving: 3.0,
        });
        let fogged = run_chaos3(&j, &NoProgress).unwrap();
        j.threads = 1;
        assert_eq!(run_chaos3(&j, &NoProgress).unwrap(), fogged);
        assert!(fogged.total() < plain.total() * 9 / 10);
        assert!(fogged.total() > plain.total() / 10);
    }
}
